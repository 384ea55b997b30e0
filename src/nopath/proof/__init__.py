"""The proof engine: link-wise collision, C-obstacle sampling, segmentation, floods, tracers and the detector (paper, Algorithms 1-3)."""
