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

import numpy as np

from .bitmap import FREE, Bitmap
from .grid import Grid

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
        self.target = target
        self._target_cell = None if target is None else grid.unravel(np.array([target]))[0]
        self.ends = np.asarray(ends, dtype=np.int64)  # start and goal cells: always passable
        self.owner = owner
        self.mark = np.int8(mark)
        self.frontier = np.array([seed], dtype=np.int64)
        self.filled = 1
        self.met = owner[seed] not in (0, mark)
        owner[seed] = mark if owner[seed] == 0 else owner[seed]
        offsets = grid.neighbour_offsets()
        self._offsets = offsets
        self._strides = np.array([int(np.prod(grid.shape[i + 1:])) for i in range(grid.ndim)], dtype=np.int64)

    def _distance(self, flat: np.ndarray) -> np.ndarray:
        """Chebyshev distance in cells (wrap-around taken the short way) to the target seed."""
        d = np.abs(self.grid.unravel(flat) - self._target_cell)
        shape = np.asarray(self.grid.shape)
        d = np.where(self.grid.wraps, np.minimum(d, shape - d), d)
        return d.max(axis=1)

    @property
    def closed(self) -> bool:
        return self.frontier.size == 0 and not self.met

    def _neighbours(self, flat: np.ndarray) -> np.ndarray:
        cells = self.grid.unravel(flat)
        nb, valid = self.grid.shift(cells[:, None, :], self._offsets[None, :, :])
        return np.unique(nb[valid] @ self._strides)

    def step(self, bitmap: Bitmap, check, budget: int) -> int:
        """Grow by up to about ``budget`` checks.

        Args:
            bitmap: The bitmap (read for known cells).
            check: ``check(flat)`` checks cell centres and records them in ``bitmap``.
            budget: Checks this step may make (at least one frontier cell is expanded).

        Returns:
            The number of cells checked.
        """
        checked = 0
        state = bitmap.state.reshape(-1)
        per_cell = len(self._offsets)
        while self.frontier.size and not self.met and checked < budget:
            take = max(1, min(self.frontier.size, (budget - checked) // per_cell + 1))
            if self.target is not None and self.frontier.size > take:
                # best first: the frontier cells nearest the other seed grow first
                order = np.argsort(self._distance(self.frontier), kind="stable")
                self.frontier = self.frontier[order]
            batch, self.frontier = self.frontier[:take], self.frontier[take:]
            nb = self._neighbours(batch)
            unknown = nb[state[nb] == 0]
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
            self.frontier = np.concatenate([self.frontier, new])
        return checked


class FloodPair:
    """The floods from the start and the goal cells, sharing one ``owner`` array.

    Args:
        grid: The grid.
        start: Flat index of the start cell.
        goal: Flat index of the goal cell.
    """

    BYTES_PER_CELL = 1

    def __init__(self, grid: Grid, start: int, goal: int):
        self.owner = np.zeros(grid.size, dtype=np.int8)
        self.start = LazyFlood(grid, self.owner, 1, start, (start, goal), target=goal)
        self.goal = LazyFlood(grid, self.owner, 2, goal, (start, goal), target=start)
        self.met = self.goal.met

    def step(self, bitmap: Bitmap, check, budget: int) -> int:
        """Grow each open flood by about ``budget`` checks; returns the cells checked."""
        checked = 0
        for flood in (self.start, self.goal):
            if not flood.closed and not self.met:
                checked += flood.step(bitmap, check, budget)
                self.met = self.met or flood.met
        return checked

    @property
    def separated(self) -> bool:
        """A flood closed without meeting the other: start and goal are disconnected."""
        return not self.met and (self.start.closed or self.goal.closed)
