"""Incremental C-obstacle sampling (paper, Algorithm 2 ``SampleCobstacle``).

Cells are drawn uniformly without replacement among those not yet known (the set
``SS``), their centres are checked for collision, and each colliding sample triggers
SpeedUp (Algorithm 3) and the check of ``d`` random cells of its full ``3^n``
neighbourhood. The paper checks one cell at a time; here each round draws a batch
sized from the collision rate seen so far, so that the C++ checker keeps both cores
busy, and processes the results in draw order: the first ``ns`` colliding samples
of an iteration get their ``d`` neighbours, the rest of the batch is kept as
knowledge (it was checked, so it is never checked again).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, cast

import numpy as np

from nopath.cspace.bitmap import UNKNOWN, Bitmap
from nopath.model.collision import LinkwiseChecker

__all__ = ["CobstacleSampler", "SampleStats"]

_MIN_BATCH = 64


@dataclass
class SampleStats:
    """What one call of :meth:`CobstacleSampler.sample` did."""

    drawn: int = 0
    hits: int = 0
    neighbour_checks: int = 0
    exhausted: bool = False
    timed_out: bool = False
    stopped: bool = False
    hinted: int = 0


class CobstacleSampler:
    """Algorithm 2 on a :class:`~nopath.cspace.bitmap.Bitmap`.

    Args:
        bitmap: The bitmap to fill.
        checker: Link-wise collision checker of the scene.
        rng: Seeded random generator.
        d: Neighbours checked around each colliding sample.
        speedup: Apply Algorithm 3 (disable only to measure its effect).
        hints: Optional source of cells (flat indices) to check ahead of random
            samples, e.g. the cells of configurations RRT-Connect found in collision.
        remember: Let the checker remember each group's answers per cell prefix
            (:meth:`~nopath.model.collision.LinkwiseChecker.first_hits_cells`); the paper
            strategy checks every cell afresh.
    """

    #: Most cells checked in one batch. Batches are sized from the collision rate seen so
    #: far, never from timings, so that a seed always gives the same run; a stop request
    #: is answered after at most one batch (about 40 ms at 20 us per check).
    MAX_BATCH = 2048

    def __init__(self, bitmap: Bitmap, checker: LinkwiseChecker, rng: np.random.Generator, d: int,
                 speedup: bool = True, hints: Callable[[], np.ndarray] | None = None, remember: bool = True):
        self.bitmap = bitmap
        self.remember = remember
        self.hints = hints
        self.grid = bitmap.grid
        self.checker = checker
        self.rng = rng
        self.d = int(d)
        self.speedup = speedup
        self._offsets = self.grid.neighbour_offsets()
        self._box_groups = np.array([i for i, g in enumerate(checker.groups) if len(g.axes) < self.grid.ndim],
                                    dtype=np.int64)
        self._hits = 1  # collision-rate estimate, with a weak prior of 1 in 10
        self._draws = 10
        #: Called with the flat indices of every batch :meth:`check_cells` checked (the
        #: default strategy's surface tracer looks for boundary cells among them).
        self.on_checked: Callable[[np.ndarray], None] | None = None

    # -- cells --------------------------------------------------------------------------------
    def draw_unknown(self, k: int) -> np.ndarray:
        """Up to ``k`` distinct UNKNOWN cells (flat indices), uniformly at random."""
        bm = self.bitmap
        if bm.unknown == 0 or k <= 0:
            return np.empty(0, dtype=np.int64)
        flat_state = bm.state.reshape(-1)
        frac = bm.unknown / self.grid.size
        if frac < 0.05 or k >= bm.unknown:
            cand = np.flatnonzero(flat_state == UNKNOWN)
            return self.rng.choice(cand, size=min(k, cand.size), replace=False)
        out = np.empty(0, dtype=np.int64)
        while out.size < k:
            draws = self.rng.integers(0, self.grid.size, size=int(1.3 * (k - out.size) / frac) + 16)
            draws = np.concatenate([out, draws[flat_state[draws] == UNKNOWN]])
            _, first = np.unique(draws, return_index=True)
            out = draws[np.sort(first)]
        return out[:k]

    def check_cells(self, flat: np.ndarray, notify: bool = True) -> np.ndarray:
        """Check cell centres, record the results and apply SpeedUp.

        Args:
            flat: Flat indices of the cells.
            notify: Pass the cells on to :attr:`on_checked` (when set).

        Returns:
            ``(m,)`` first colliding group per cell, ``-1`` when free.
        """
        grid = self.grid
        cells = grid.unravel(flat)
        hits = (self.checker.first_hits_cells(grid, cells) if self.remember
                else self.checker.first_hits(grid.centres(cells)))
        coll = hits >= 0
        self.bitmap.set_free(flat[~coll])
        self.bitmap.set_blocked(flat[coll])
        if self.speedup:
            groups = self.checker.groups
            # a group that depends on every joint blocks no box beyond the cell itself
            boxed = coll & np.isin(hits, self._box_groups)
            for cell, g in zip(cells[boxed], hits[boxed]):
                self.bitmap.block_box(cell, groups[g].axes)
        if notify and self.on_checked is not None:
            self.on_checked(flat)
        return hits

    def neighbours(self, flat: np.ndarray) -> np.ndarray:
        """``d`` random neighbours of each cell (flat indices), only those still UNKNOWN."""
        if self.d <= 0 or flat.size == 0:
            return np.empty(0, dtype=np.int64)
        k = min(self.d, len(self._offsets))
        keys = self.rng.random((flat.size, len(self._offsets)))
        pick = np.argpartition(keys, k - 1, axis=1)[:, :k]
        cells = self.grid.unravel(flat)
        nb, valid = self.grid.shift(cells[:, None, :], self._offsets[pick])
        nb = self.grid.ravel(nb[valid])
        _, first = np.unique(nb, return_index=True)
        nb = nb[np.sort(first)]
        return cast(np.ndarray, nb[self.bitmap.state.reshape(-1)[nb] == UNKNOWN])

    # -- Algorithm 2 --------------------------------------------------------------------------
    def _pending_hints(self) -> np.ndarray:
        if self.hints is None:
            return np.empty(0, dtype=np.int64)
        flat = np.asarray(self.hints(), dtype=np.int64)
        if flat.size == 0:
            return flat
        flat = flat[(flat >= 0) & (flat < self.grid.size)]
        flat = np.unique(flat)
        return cast(np.ndarray, flat[self.bitmap.state.reshape(-1)[flat] == UNKNOWN])

    def sample(self, ns: int, deadline: float, stop: Callable[[], bool] | None = None) -> SampleStats:
        """Check cells until ``ns`` of them collide, the bitmap is complete, or ``deadline``.

        Args:
            ns: Colliding samples wanted (the paper's ``ns``).
            deadline: ``time.perf_counter()`` value at which to stop.
            stop: Polled between batches; a true answer ends the call.
        """
        stats = SampleStats()
        while stats.hits < ns:
            if time.perf_counter() >= deadline:
                stats.timed_out = True
                break
            if stop is not None and stop():
                stats.stopped = True
                break
            need = ns - stats.hits
            rate = self._hits / self._draws
            cap = self.MAX_BATCH
            batch = int(np.clip(np.ceil(1.3 * need / max(rate, 1e-4)), _MIN_BATCH, cap))
            flat = self._pending_hints()[:cap]
            stats.hinted += flat.size
            if flat.size == 0:
                flat = self.draw_unknown(batch)
            if flat.size == 0:
                stats.exhausted = True
                break
            hits = self.check_cells(flat)
            coll = flat[hits >= 0]
            self._draws += flat.size
            self._hits += coll.size
            stats.drawn += flat.size
            expand = coll[:need]
            stats.hits += coll.size
            nb = self.neighbours(expand)
            if nb.size:
                self.check_cells(nb)
                stats.neighbour_checks += nb.size
        if self.bitmap.unknown == 0:
            stats.exhausted = True
        return stats
