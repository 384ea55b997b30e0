"""Lazy floods from the start and the goal: check a cell only when a fill reaches it.

A flood is a best-first fill of the free cells reachable from its seed cell (cells
nearest the other seed grow first). It
checks the centres of its frontier's unknown neighbours (full ``3^n`` neighbourhood,
with wrap-around), in batches, and grows into those found free. Two things can end
it, and both are proofs:

* **closed** — the frontier is empty: every neighbour of every filled cell is known
  blocked, so the filled cells are the seed's whole free component. If the other
  seed is not among them, start and goal are separated: infeasible.
* **met** — it reached a cell filled by the other flood: the two fills are paths of
  cells whose centres were checked free, so a grid path joins start and goal:
  feasible, with a witness.

The flood that sits in a pocket closes after about (pocket + boundary) checks,
however large the other side is (the issue's "the smaller side proves it").
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from nopath.cspace.bitmap import FREE, Bitmap, lazy_zeros
from nopath.cspace.grid import Grid
from nopath.cspace.kernels import chebyshev_to, collect_neighbours, neighbourhood

__all__ = ["LazyFlood", "FloodPair"]


class LazyFlood:
    """One flood.

    Args:
        grid: The grid.
        owner: Shared ``int8`` array (flat, one per cell): which flood filled a cell
            (0 = none).
        mark: This flood's mark in ``owner`` (1 or 2).
        seed: Flat index of the seed cell (it counts as filled even when its centre
            collides: it stands for the start or goal configuration itself).
        ends: Flat indices of the start and goal cells, which count as free for the same
            reason.
        target: The other flood's seed: frontier cells nearest to it grow first (the
            order changes how soon floods meet, never what a closed flood proves).
    """

    def __init__(self, grid: Grid, owner: np.ndarray, mark: int, seed: int, ends: tuple[int, int] = (),
                 target: int | None = None):
        self.grid = grid
        self._nbh = neighbourhood(grid.shape, grid.wraps)
        self.target = target
        self._target_cell = None if target is None else grid.unravel(np.array([target]))[0]
        self.ends = np.asarray(ends, dtype=np.int64)  # start and goal cells: always passable
        self.owner = owner
        self.mark = np.int8(mark)
        # frontier: a bucket queue by distance to the target (one bucket when there is none)
        self._buckets: list[list[np.ndarray]] = [[] for _ in range(max(grid.shape) + 1)]
        self._size = 0
        self._guide: tuple[np.ndarray, int] | None = None
        self._push(np.array([seed], dtype=np.int64))
        self.filled = 1
        self.met = owner[seed] not in (0, mark)
        owner[seed] = mark if owner[seed] == 0 else owner[seed]
        self._ratio = float(len(self._nbh.offsets)) / 2  # unknown neighbours per expanded cell
        self._seen: np.ndarray | None = None

    def _distance(self, flat: np.ndarray) -> np.ndarray:
        """Distance in cells to the target seed: the Chebyshev distance (wrap-around taken
        the short way), or with a :meth:`guide`, the larger of the guide's distance of
        the cell's first ``k`` joints and the Chebyshev distance on the other joints."""
        if self._guide is None:
            return chebyshev_to(flat, self._target_cell, self._nbh.shape, self._nbh.wraps)
        table, k = self._guide
        tail = int(np.prod(self._nbh.shape[k:]))
        rest = chebyshev_to(flat % tail, self._target_cell[k:], self._nbh.shape[k:], self._nbh.wraps[k:])
        return np.maximum(table[flat // tail], rest)

    def guide(self, distances: np.ndarray) -> None:
        """Order the frontier by shortest-path distances on a first-``k``-joints bitmap.

        Args:
            distances: ``int`` array of the first ``k`` joints' grid shape: steps of a
                shortest path of passable cells of that bitmap from the target's cell
                (``-1``: none). A path of ``L`` steps in the full grid projects to a path
                of at most ``L`` steps there, so the guided distance is still a lower bound
                of the steps to the target, but one that goes round the blocked parts of
                the bitmap instead of straight at the target: on a wrapping joint blocked
                the short way (``longway4``), the flood heads the long way at once.
        """
        k = distances.ndim
        if not 1 <= k < self.grid.ndim or distances.shape != self.grid.shape[:k]:
            raise ValueError(f"distances must be a first-k-joints grid of shape {self.grid.shape[:-1]} or "
                             f"shorter, got {distances.shape}")
        if self._target_cell is None:
            raise ValueError("a flood without a target has no distance to guide")
        table = np.asarray(distances, dtype=np.int64).reshape(-1)
        far = int(table.max(initial=0)) + max(self.grid.shape) + 1
        table = np.where(table < 0, far, table)  # unreachable: blocked, the flood never goes there
        frontier = self.frontier
        self._guide = (table, k)
        self._buckets = [[] for _ in range(far + 1)]
        self._size = 0
        self._push(frontier)

    def _push(self, flat: np.ndarray) -> None:
        if flat.size == 0:
            return
        self._size += int(flat.size)
        if self._target_cell is None:
            self._buckets[0].append(flat)
            return
        dist = self._distance(flat)
        order = np.argsort(dist, kind="stable")
        flat, dist = flat[order], dist[order]
        cuts = np.flatnonzero(np.diff(dist)) + 1
        for part, d in zip(np.split(flat, cuts), dist[np.r_[0, cuts]]):
            self._buckets[int(d)].append(part)

    def _pop(self, k: int) -> np.ndarray:
        """Up to ``k`` frontier cells, nearest the target first."""
        out = []
        for bucket in self._buckets:
            while bucket and k > 0:
                part = bucket[-1]
                if part.size <= k:
                    out.append(bucket.pop())
                    k -= part.size
                else:
                    out.append(part[-k:])
                    bucket[-1] = part[:-k]
                    k = 0
            if k == 0:
                break
        got = np.concatenate(out) if out else np.empty(0, dtype=np.int64)
        self._size -= int(got.size)
        return got

    @property
    def frontier(self) -> np.ndarray:
        """The frontier cells (flat indices)."""
        parts = [p for b in self._buckets for p in b]
        return np.concatenate(parts) if parts else np.empty(0, dtype=np.int64)

    @property
    def front_size(self) -> int:
        """Cells on the frontier (not yet popped)."""
        return self._size

    @property
    def closed(self) -> bool:
        return self._size == 0 and not self.met

    def step(self, bitmap: Bitmap, check, budget: int, should_stop: Callable[[], bool] | None = None,
             max_batch: int = 8192) -> int:
        """Grow by up to about ``budget`` checks.

        Args:
            bitmap: The bitmap (read for known cells).
            check: ``check(flat)`` checks cell centres and records them in ``bitmap``.
            budget: Checks this step may make (at least one frontier cell is expanded).
            should_stop: Polled between batches; a true answer ends the step.
            max_batch: Most cells expanded into one call of ``check``, about.

        Returns:
            The number of cells checked.
        """
        checked = 0
        state = bitmap.state.reshape(-1)
        first = True
        while self._size and not self.met and (first or checked < budget):
            if not first and should_stop is not None and should_stop():
                break
            first = False
            want = min(max(budget - checked, 1), max_batch)
            take = int(np.clip(want / max(self._ratio, 0.05), 1, self._size))
            batch = self._pop(take)
            if self._seen is None:
                self._seen = lazy_zeros(self.grid.size, np.uint8)  # lazily mapped pages
            nb = collect_neighbours(batch, state, self._seen, np.uint8(1), False, self._nbh)
            unknown = nb[state[nb] == 0]
            self._ratio = 0.5 * self._ratio + 0.5 * unknown.size / batch.size
            if unknown.size:
                check(unknown)
                checked += unknown.size
            nb = nb[(state[nb] == FREE) | np.isin(nb, self.ends)]
            others = self.owner[nb]
            if np.any((others != 0) & (others != self.mark)):
                self.met = True
                break
            new = nb[others == 0]
            self.owner[new] = self.mark
            self.filled += new.size
            self._push(new)
        return checked


class FloodPair:
    """The floods from the start and the goal cells, sharing one ``owner`` array.

    Args:
        grid: The grid.
        start: Flat index of the start cell.
        goal: Flat index of the goal cell.
    """

    BYTES_PER_CELL = 2  # owner, and scratch shared by both floods

    def __init__(self, grid: Grid, start: int, goal: int):
        self.owner = lazy_zeros(grid.size, np.int8)
        self.start = LazyFlood(grid, self.owner, 1, start, (start, goal), target=goal)
        self.goal = LazyFlood(grid, self.owner, 2, goal, (start, goal), target=start)
        self.start._seen = self.goal._seen = lazy_zeros(grid.size, np.uint8)
        self.met = self.goal.met

    def step(self, bitmap: Bitmap, check, budget: int, should_stop: Callable[[], bool] | None = None) -> int:
        """Grow each open flood by about ``budget`` checks; returns the cells checked."""
        checked = 0
        for flood in (self.start, self.goal):
            if not flood.closed and not self.met:
                checked += flood.step(bitmap, check, budget, should_stop)
                self.met = self.met or flood.met
        return checked

    @property
    def separated(self) -> bool:
        """A flood closed without meeting the other: start and goal are disconnected."""
        return not self.met and (self.start.closed or self.goal.closed)
