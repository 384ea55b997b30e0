"""The C-space bitmap CB and the SpeedUp rule (paper, Algorithm 1 line 1 and Algorithm 3).

Each cell is UNKNOWN (not checked yet; segmentation counts it as free, as the paper
initialises ``CB`` to true), FREE (its centre was checked collision-free) or BLOCKED
(its centre collides, checked directly or implied by SpeedUp). Only BLOCKED cells
can separate start from goal, and a cell is only BLOCKED when its centre truly
collides, so a separation in this bitmap is a separation in the fully-known one.
"""

from __future__ import annotations

import mmap
from typing import Any

import numpy as np
import numpy.typing as npt

from nopath.cspace.grid import BLOCKED, FREE, UNKNOWN, Grid

__all__ = ["Bitmap", "UNKNOWN", "FREE", "BLOCKED", "lazy_zeros"]


def lazy_zeros(shape: int | tuple[int, ...], dtype: npt.DTypeLike = np.uint8) -> np.ndarray:
    """A zero array whose memory is only used where it is written.

    Anonymous memory is mapped lazily, page by page, but transparent huge pages would
    make every scattered write (random samples, a flood's front) claim 2 MB; this
    mapping asks for small pages, so a 72^5 bitmap (1.9 GB) costs only the pages its
    checked cells and SpeedUp boxes lie on. Falls back to ``np.zeros`` where
    ``mmap.madvise`` is missing.
    """
    dtype = np.dtype(dtype)
    n = int(np.prod(shape)) * dtype.itemsize
    if n < (1 << 22) or not hasattr(mmap, "MADV_NOHUGEPAGE"):
        return np.zeros(shape, dtype=dtype)
    mm = mmap.mmap(-1, n, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    mm.madvise(mmap.MADV_NOHUGEPAGE)
    array: np.ndarray = np.frombuffer(mm, dtype=dtype).reshape(shape)
    return array


class Bitmap:
    """Cell states of a :class:`~nopath.cspace.grid.Grid`, with counters.

    Attributes:
        state: ``uint8`` array of the grid's shape.
        unknown: Number of UNKNOWN cells.
        speedup_blocked: Cells blocked by SpeedUp without a collision check of their own.
    """

    BYTES_PER_CELL = 1

    def __init__(self, grid: Grid, state: np.ndarray | None = None):
        """Args:
            grid: The grid.
            state: An existing ``uint8`` state array of the grid's shape to work on (for
                example one in shared memory, or one an earlier query filled); a fresh
                all-UNKNOWN array when ``None``.
        """
        self.grid = grid
        fresh = state is None
        if state is None:
            grid.check_fits(self.BYTES_PER_CELL)
            state = lazy_zeros(grid.shape, np.uint8)
        elif state.shape != grid.shape or state.dtype != np.uint8:
            raise ValueError(f"state must be a uint8 array of shape {grid.shape}, got {state.dtype} {state.shape}")
        self.state = state
        # a fresh array is all UNKNOWN; counting it would touch every (lazily mapped) page
        self.unknown = grid.size if fresh else self.count(UNKNOWN)
        self.speedup_blocked = 0
        self._boxes: set[tuple[Any, ...]] = set()
        #: SpeedUp boxes that are not link-prefix boxes and span more than this many
        #: cells are kept aside instead of written (``None``: always written). Such a box
        #: (a self-collision group on the last joints, say) is strided across the state
        #: array: a few of them make every page of a 72^5 bitmap resident. Leaving
        #: cells UNKNOWN is always sound; :meth:`materialise` writes them.
        self.defer_cells: int | None = None
        self._deferred: list[tuple[Any, ...]] = []
        # prefix[k - 1][q_1..q_k] is True when every cell (q_1..q_k, *) is known blocked
        self.prefix = [np.zeros(grid.shape[:k], dtype=bool) for k in range(1, grid.ndim)]
        if grid.ndim > 1 and not fresh and self.unknown < grid.size:
            for i in range(grid.shape[0]):  # one slab at a time: no boolean copy of the whole grid
                self.prefix[-1][i] |= np.all(state[i] == BLOCKED, axis=-1)

    def count(self, value: np.uint8) -> int:
        """Cells in state ``value``, counted in slabs (no temporary of the grid's size)."""
        flat = self.state.reshape(-1)
        step = 1 << 24
        return int(sum(np.count_nonzero(flat[i:i + step] == value) for i in range(0, flat.size, step)))

    @property
    def blocked_mask(self) -> np.ndarray:
        mask: np.ndarray = self.state == BLOCKED
        return mask

    def passable(self) -> np.ndarray:
        """Cells segmentation treats as free: FREE or UNKNOWN."""
        mask: np.ndarray = self.state != BLOCKED
        return mask

    def set_free(self, flat: np.ndarray) -> None:
        """Mark cells (flat indices) whose centres were checked collision-free."""
        view = self.state.reshape(-1)
        flat = flat[view[flat] == UNKNOWN]
        view[flat] = FREE
        self.unknown -= int(flat.size)

    def set_blocked(self, flat: np.ndarray) -> None:
        """Mark cells (flat indices) whose centres were checked in collision."""
        view = self.state.reshape(-1)
        flat = flat[view[flat] == UNKNOWN]
        view[flat] = BLOCKED
        self.unknown -= int(flat.size)
        if self.prefix and flat.size:
            # a line along the last joint that is now blocked throughout blocks its prefix cell
            n = self.grid.shape[-1]
            lines = np.unique(flat // n)
            full = np.all(self.state.reshape(-1, n)[lines] == BLOCKED, axis=1)
            self.prefix[-1].reshape(-1)[lines[full]] = True

    def block_box(self, cell: np.ndarray, axes: tuple[int, ...]) -> int:
        """SpeedUp (Algorithm 3): block every cell that shares ``cell``'s values on ``axes``.

        For a serial arm whose link ``j`` collides, ``axes`` are the first ``j`` joints;
        for a self-collision of links ``i`` and ``j``, the joints between them; for the
        rotation-axis rule of a mobile robot, ``(x, y)``.

        Returns:
            The number of cells newly blocked, besides ``cell`` itself.
        """
        if len(axes) == self.grid.ndim:
            return 0
        key = (axes, tuple(int(cell[a]) for a in axes))
        if key in self._boxes:
            return 0
        self._boxes.add(key)
        index = tuple(int(cell[i]) if i in axes else slice(None) for i in range(self.grid.ndim))
        j = len(axes)
        if (self.defer_cells is not None and axes != tuple(range(j))
                and self.grid.size // int(np.prod([self.grid.shape[a] for a in axes])) > self.defer_cells):
            self._deferred.append(index)
            return 0
        return self._write_box(index, axes, cell)

    def _write_box(self, index: tuple[Any, ...], axes: tuple[int, ...], cell: np.ndarray | None) -> int:
        box = self.state[index]
        unknown = box == UNKNOWN
        new = int(np.count_nonzero(unknown))
        box[unknown] = BLOCKED
        # FREE cells in the box keep their checked result: a grazing self-contact may
        # differ by round-off between two cells, and a passable cell is always safe.
        self.unknown -= new
        self.speedup_blocked += new
        j = len(axes)
        if cell is not None and axes == tuple(range(j)) and not np.any(box == FREE):
            head = tuple(int(c) for c in cell[:j])
            for k in range(j, self.grid.ndim):
                self.prefix[k - 1][head] = True
        return new

    def block_prefix_cells(self, k: int, heads: np.ndarray, write_state: bool = True) -> int:
        """Mark whole boxes ``(q_1..q_k, *)`` blocked: a group that only the first ``k``
        joints move collided at each of ``heads`` (flat indices into the first-``k``-joints
        grid), so every cell below each head collides (SpeedUp, Algorithm 3).

        The first-``k``-joints bitmaps (levels ``k`` and up) always record it; the state
        only when ``write_state`` (a box of a 72^5 grid holds 72^3 cells at ``k = 2``, and
        cells left UNKNOWN are always sound). Returns the cells newly blocked in the state.
        """
        if not 1 <= k < self.grid.ndim:
            raise ValueError(f"k must be 1..{self.grid.ndim - 1} (a first-k-joints grid), got {k}")
        heads = np.asarray(heads, dtype=np.int64).reshape(-1)
        size = int(np.prod(self.grid.shape[:k]))
        if heads.size and (heads.min() < 0 or heads.max() >= size):
            raise ValueError(f"heads must be flat indices 0..{size - 1} of the first {k} joints' grid")
        if heads.size == 0:
            return 0
        index = np.unravel_index(heads, self.grid.shape[:k])
        for level in range(k, self.grid.ndim):
            self.prefix[level - 1][index] = True
        if not write_state:
            return 0
        view = self.state.reshape(int(np.prod(self.grid.shape[:k])), -1)
        boxes = view[heads]
        unknown = boxes == UNKNOWN
        new = int(np.count_nonzero(unknown))
        boxes[unknown] = BLOCKED
        view[heads] = boxes
        self.unknown -= new
        self.speedup_blocked += new
        return new

    @property
    def deferred(self) -> int:
        """SpeedUp boxes kept aside (see :attr:`defer_cells`), not yet in :attr:`state`."""
        return len(self._deferred)

    def materialise(self) -> int:
        """Write the boxes kept aside into :attr:`state`; returns the cells newly blocked."""
        new = 0
        for index in self._deferred:
            axes = tuple(i for i, x in enumerate(index) if not isinstance(x, slice))
            new += self._write_box(index, axes, None)
        self._deferred.clear()
        return new

    def prefix_passable(self, k: int) -> np.ndarray:
        """Cells of the first-``k``-joints grid whose box ``(q_1..q_k, *)`` is not known blocked.

        Separation of start and goal here implies separation in the full bitmap: a path
        of passable cells projects onto a path of cells whose boxes each hold a
        passable cell. Levels fill from SpeedUp boxes of link prefixes, and each level
        also counts a cell blocked when all its children one level up are.
        """
        for lvl in range(len(self.prefix) - 1, k - 1, -1):
            self.prefix[lvl - 1] |= np.all(self.prefix[lvl], axis=-1)
        return ~self.prefix[k - 1]
