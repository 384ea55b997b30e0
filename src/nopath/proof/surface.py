"""Surface tracing: check the cells along the boundary of the known C-obstacle.

A separation of start and goal is a closed surface of BLOCKED cells, and when both
sides are huge (the ``wall4`` scene) the lazy floods of :mod:`nopath.proof.flood` would
check every cell of one side before closing. The tracer checks only around the
surface instead (the issue's "neighbours of known obstacle cells"; it feeds the
bitmap that Algorithm 1's ``SegmentCB`` / ``SegmentCheck`` reads):

* A **boundary cell** is a BLOCKED cell with a FREE neighbour (full ``3^n``
  neighbourhood, with wrap-around).
* **Expanding** a boundary cell checks every UNKNOWN neighbour of it. Each newly
  checked cell is then looked at: a BLOCKED one with a FREE neighbour is a new
  boundary cell; a FREE one makes its BLOCKED neighbours boundary cells.
* Expansion grows a **piece** breadth-first from its seeds: when the piece's queue
  runs empty, every boundary cell it reached has all its neighbours known, so a
  smooth separating surface it lies on is complete. That is the moment a
  segmentation of the bitmap can find the separation (:attr:`SurfaceTracer.closed_pieces`).
* Seeds come from every other check (random C-obstacle samples, their neighbours,
  the floods): boundary cells they reveal wait in a pool until a piece starts.

The tracer only chooses which cells to check; it never marks a cell itself. Every
cell it checks is recorded by the caller's ``check`` function, so the bitmap keeps
its invariant (a cell is BLOCKED only when its centre collides) and whatever the
tracer does, a separation found in the bitmap is a true one. Its cost is about the
surface's cells and their neighbours, not the volume on either side.
"""

from __future__ import annotations

import logging
from typing import Callable

import numba
import numpy as np

from nopath.cspace.bitmap import Bitmap, lazy_zeros
from nopath.cspace.grid import Grid
from nopath.cspace.kernels import append, collect_neighbours, neighbour, neighbourhood, unravel_into

__all__ = ["SurfaceTracer"]

log = logging.getLogger(__name__)

#: Marks in :attr:`SurfaceTracer.mark` (one byte per cell).
_POOL = np.uint8(1)  # a boundary cell waiting as a seed
_PIECE = np.uint8(2)  # a boundary cell in (or expanded by) a piece
_SEEN = np.uint8(4)  # scratch: neighbour already collected in this batch


@numba.njit(cache=True)
def _new_boundary(checked, state, mark, level, nbh):
    """Boundary cells revealed by the cells ``checked``; they get mark ``level`` (1 or 2).

    A checked BLOCKED cell with a FREE neighbour, and the BLOCKED neighbours of a
    checked FREE cell, are boundary cells; those already marked ``level`` or above
    are skipped.
    """
    idx = np.zeros(nbh.shape.shape[0], dtype=np.int64)
    out = np.empty(16, dtype=np.int64)
    k = 0
    for i in range(checked.shape[0]):
        c = checked[i]
        s = state[c]
        if s == 0:
            continue
        if s == 2 and (mark[c] & 3) >= level:
            continue
        unravel_into(c, nbh.shape, idx)
        for o in range(nbh.offsets.shape[0]):
            nb = neighbour(nbh, idx, o)
            if nb < 0:
                continue
            if s == 2:
                if state[nb] == 1:
                    cand = c
                else:
                    continue
            elif state[nb] == 2 and (mark[nb] & 3) < level:
                cand = nb
            else:
                continue
            if (mark[cand] & 3) >= level:
                continue
            mark[cand] = (mark[cand] & 252) | level
            out = append(out, k, cand)
            k += 1
            if s == 2:
                break
    return out[:k]


class _Fifo:
    """A first-in first-out queue of flat cell indices, stored as a list of arrays."""

    def __init__(self) -> None:
        self._parts: list[np.ndarray] = []
        self._head = 0
        self.size = 0

    def push(self, flat: np.ndarray) -> None:
        if flat.size:
            self._parts.append(flat)
            self.size += int(flat.size)

    def push_front(self, flat: np.ndarray) -> None:
        if flat.size:
            if self._parts and self._head:
                self._parts[0] = self._parts[0][self._head:]
                self._head = 0
            self._parts.insert(0, flat)
            self.size += int(flat.size)

    def pop(self, k: int) -> np.ndarray:
        out = []
        while k > 0 and self._parts:
            part = self._parts[0]
            take = part[self._head:self._head + k]
            out.append(take)
            k -= take.size
            self._head += take.size
            if self._head >= part.size:
                self._parts.pop(0)
                self._head = 0
        got = np.concatenate(out) if out else np.empty(0, dtype=np.int64)
        self.size -= int(got.size)
        return got


class SurfaceTracer:
    """Grows pieces of the C-obstacle's boundary by checking their cells' neighbours.

    Args:
        grid: The grid.
        bitmap: The bitmap (read only: the caller's ``check`` records results).

    Attributes:
        mark: ``uint8`` per cell (flat): 1 = waiting seed, 2 = in a piece.
        closed_pieces: Pieces whose queue ran empty (each a candidate closed surface).
        closed_checks: Checks made by the most recently closed piece.
        checks: Checks this tracer made.
    """

    BYTES_PER_CELL = 1
    #: Most seeds that wait in the pool; :meth:`notify` adds none beyond.
    MAX_POOL = 1 << 16

    def __init__(self, grid: Grid, bitmap: Bitmap):
        self.grid = grid
        self.bitmap = bitmap
        # np.zeros maps pages lazily: only the pages around the surface become resident
        self.mark = lazy_zeros(grid.size, np.uint8)
        self._nbh = neighbourhood(grid.shape, grid.wraps)
        self._pool = _Fifo()
        self._piece = _Fifo()
        self._piece_open = False
        self._piece_checks = 0
        self._ratio = float(len(self._nbh.offsets)) / 2  # unknown neighbours per expanded cell
        self.closed_pieces = 0
        self.closed_checks = 0
        self.checks = 0

    def notify(self, flat: np.ndarray) -> None:
        """Look at cells just checked by someone else: boundary cells among them become seeds.

        Skipped while :attr:`MAX_POOL` seeds wait already: a piece grows from at most
        4096 of them, and looking costs a pass over every neighbour of every cell.
        """
        flat = np.asarray(flat, dtype=np.int64)
        if flat.size and self._pool.size < self.MAX_POOL:
            # blocked cells only: a free cell's blocked neighbours were looked at when
            # they were checked, or will be when the tracer expands them
            flat = flat[self.bitmap.state.reshape(-1)[flat] == 2]
            self._pool.push(_new_boundary(flat, self.bitmap.state.reshape(-1), self.mark, 1, self._nbh))

    @property
    def front_size(self) -> int:
        """Cells waiting in the open piece's queue (the pool's seeds when none is open)."""
        return self._piece.size if self._piece_open else self._pool.size

    @property
    def idle(self) -> bool:
        """No piece is open and no seed waits."""
        return not self._piece_open and self._pool.size == 0

    def _next_seed(self, k: int = 4096) -> bool:
        """Open a piece from up to ``k`` waiting seeds (one piece per seed would mean one
        tiny batch of checks each)."""
        while self._pool.size:
            seeds = self._pool.pop(k)
            seeds = seeds[(self.mark[seeds] & 3) == _POOL]
            if seeds.size:
                self.mark[seeds] = (self.mark[seeds] & 252) | _PIECE
                self._piece.push(seeds)
                self._piece_open = True
                self._piece_checks = 0
                return True
        return False

    def step(self, check: Callable[[np.ndarray], np.ndarray], budget: int,
             should_stop: Callable[[], bool] | None = None, max_batch: int = 8192) -> int:
        """Expand boundary cells until about ``budget`` cells were checked.

        Args:
            check: ``check(flat)`` checks cell centres and records them in the bitmap.
            budget: Checks this step may make.
            should_stop: Polled between batches; a true answer ends the step.
            max_batch: Most cells per call of ``check``.

        Returns:
            The number of cells checked.
        """
        state = self.bitmap.state.reshape(-1)
        checked = 0
        while checked < budget:
            if not self._piece_open and not self._next_seed():
                break
            if self._piece.size == 0:
                self._piece_open = False
                self.closed_pieces += 1
                self.closed_checks = self._piece_checks
                log.debug("surface piece closed after %d checks", self._piece_checks)
                continue
            if should_stop is not None and should_stop():
                break
            want = min(budget - checked, max_batch)
            take = int(np.clip(want / max(self._ratio, 0.05), 1, self._piece.size))
            cells = self._piece.pop(take)
            unknown = collect_neighbours(cells, state, self.mark, np.uint8(_SEEN), True, self._nbh)
            self._ratio = 0.5 * self._ratio + 0.5 * unknown.size / cells.size
            for lo in range(0, unknown.size, max_batch):
                part = unknown[lo:lo + max_batch]
                check(part)
                self._piece.push(_new_boundary(part, state, self.mark, 2, self._nbh))
            checked += unknown.size
            self._piece_checks += unknown.size
        self.checks += checked
        return checked
