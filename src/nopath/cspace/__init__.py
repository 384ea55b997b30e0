"""The C-space bitmap: the grid of active joints and the per-cell states."""
