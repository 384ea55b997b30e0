"""The C-space bitmap: the grid of active joints (grid), the per-cell states (bitmap) and the
index and neighbourhood arithmetic every grid walk shares (kernels)."""

__all__: list[str] = []
