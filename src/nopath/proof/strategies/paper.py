"""The paper's strategy: Algorithms 1-3 as published.

Every iteration draws ``ns`` C-obstacle samples uniformly among the unknown cells
(Algorithm 2), checks ``d`` random neighbours of each colliding one, applies SpeedUp
(Algorithm 3) to every link-prefix hit, and relabels the full bitmap with scipy
(``SegmentCB`` + ``SegmentCheck``). Nothing is remembered between cells beyond the
bitmap itself.
"""

from __future__ import annotations

from nopath.proof.segmentation import scipy_connected
from nopath.proof.strategies.base import Strategy

__all__ = ["PaperStrategy"]


class PaperStrategy(Strategy):
    """Algorithm 1 with random sampling, SpeedUp and a full scipy relabel every iteration."""

    name = "paper"
    description = "the paper's Algorithms 1-3: random sampling, SpeedUp, full scipy relabel every iteration"
    #: scipy's ``int32`` labels of the full grid.
    BYTES_PER_CELL = 4
    remember = False

    def connected(self, full: bool = True) -> bool:
        """Label the passable cells (start and goal included) and compare their labels;
        ``full`` is ignored: the full bitmap is always segmented."""
        det = self.det
        return scipy_connected(det.passable(), det.grid.wraps, det.start_cell, det.goal_cell)
