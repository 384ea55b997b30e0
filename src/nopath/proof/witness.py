"""A ``feasible`` verdict's witness path, collision-free every half cell.

The grid path that proves ``feasible`` (a path of cells whose centres are free, the
verdict of Algorithm 1 at the chosen resolution) may still clip the C-obstacle
between two neighbouring centres: a diagonal step in four joints cuts a corner that
no cell centre lies in. A witness is *verified* when every configuration along it,
one every half cell at most (:meth:`~nopath.cspace.grid.Grid.densify`), is
collision-free; the race takes only a verified witness as a decisive answer.

:func:`witness_path` repairs the grid path segment by segment, the way a lazy
roadmap planner does:

1. **check** each segment between consecutive path configurations (densified, every
   half cell);
2. **detour** each failing one: a shortest path on a lattice ``r`` times finer than the
   grid (``r = 2``, then ``4``, :attr:`RepairLimits.refinements`), in a box around the
   segment that reaches :attr:`RepairLimits.margin` cells beyond its two cells, with
   each lattice point's collision checked when the search first reaches it (A*,
   Chebyshev distance in lattice steps). Lattice points lie at most half a cell
   apart, so a path of free lattice points is verified;
3. **re-plan** when a segment has no detour: the grid path is searched again with
   that step between the two cells forbidden, and only the new segments are checked.

It stops at a verified path, or at a bound (:class:`RepairLimits`, the caller's stop);
then the first grid path is returned unverified. With a deadline, each search for a grid
path expands only as many cells as the time left allows (:data:`BFS_S_PER_STEP`): the
breadth-first search over a 36^5 grid can take seconds, and a witness must not overrun
the proof's budget; a first search cut short gives no path at all. Either way the verdict stays
``feasible``: it is the bitmap's, and the bitmap does not change.
"""

from __future__ import annotations

import heapq
import itertools
import logging
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from nopath.cspace.grid import Grid
from nopath.cspace.kernels import neighbour_offsets
from nopath.model.collision import LinkwiseChecker
from nopath.proof.segmentation import grid_path

__all__ = ["BFS_S_PER_CELL", "BFS_S_PER_STEP", "RepairLimits", "Witness", "witness_path"]

log = logging.getLogger(__name__)

#: Seconds per neighbour visit of the grid-path search, for its share of a deadline
#: (a cell expanded visits ``3^n - 1`` neighbours; about three times what it takes here).
BFS_S_PER_STEP = 10e-9
#: Seconds per grid cell of the search's set-up (its one byte a cell, written in full).
BFS_S_PER_CELL = 3e-9


@dataclass(frozen=True)
class RepairLimits:
    """Bounds of the witness repair (:func:`witness_path`).

    Attributes:
        refinements: Lattice refinements tried in turn for a failing segment (lattice
            step = cell width / r; each at least 2, so lattice points lie at most half a
            cell apart).
        margin: How far the detour's box reaches beyond the segment's two cells (cells).
        segment_checks: Most collision checks of one detour at one refinement.
        total_checks: Most collision checks of the whole repair. A narrow passage that the
            grid path crosses where no verified path of nearby cells does (``s3_feasible``
            at 36 cells per joint) is a planning problem at a finer resolution; the
            repair gives up on it at this bound.
        replans: Most re-plans of the grid path.
        share: The repair's checks are also at most this share of the proof's own
            checks (at least :attr:`segment_checks`): a witness costs a fraction of its verdict.
    """

    refinements: tuple[int, ...] = (2, 4)
    margin: float = 1.0
    segment_checks: int = 1000
    total_checks: int = 5000
    replans: int = 100
    share: float = 0.5

    def __post_init__(self) -> None:
        if not self.refinements or any(int(r) != r or r < 2 for r in self.refinements):
            raise ValueError(f"refinements must be whole numbers of at least 2, got {self.refinements!r}")
        if not self.margin >= 0:
            raise ValueError(f"margin must not be negative (cells), got {self.margin!r}")
        if not self.share >= 0:
            raise ValueError(f"share must not be negative, got {self.share!r}")
        for name in ("segment_checks", "total_checks", "replans"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must not be negative, got {getattr(self, name)!r}")


@dataclass
class Witness:
    """A witness path and how it was found.

    Attributes:
        path: ``(k, n)`` configurations (rad / m) from start to goal: cell centres,
            and lattice points of the detours.
        verified: Collision-free at every point :meth:`Grid.densify` puts along it.
        checks: Collision checks the search and repair made.
        detours: Segments replaced by a detour.
        replans: Times the grid path was searched again.
        timed_out: The deadline passed before a first grid path was found (``path`` is empty).
    """

    path: np.ndarray
    verified: bool
    checks: int = 0
    detours: int = 0
    replans: int = 0
    timed_out: bool = False


def _wrap(q: np.ndarray, wraps: np.ndarray) -> np.ndarray:
    """Angles of wrapping joints reduced to ``[-pi, pi)`` (rad); other values unchanged."""
    return np.where(wraps, (q + np.pi) % (2 * np.pi) - np.pi, q)


class _Repair:
    """State of one :func:`witness_path` call."""

    def __init__(self, checker: LinkwiseChecker, grid: Grid, limits: RepairLimits,
                 should_stop: Callable[[], bool] | None, proof_checks: int | None):
        self.checker, self.grid, self.limits = checker, grid, limits
        self.budget = limits.total_checks if proof_checks is None else min(
            limits.total_checks, max(limits.segment_checks, int(limits.share * proof_checks)))
        self.should_stop = should_stop
        self.wraps = np.asarray(grid.wraps)
        self.checks0 = checker.checks
        self.detours = 0

    @property
    def checks(self) -> int:
        return self.checker.checks - self.checks0

    def out_of_budget(self) -> bool:
        return self.checks >= self.budget or (self.should_stop is not None and self.should_stop())

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the densified segment ``a -> b`` is collision-free past ``a`` (``a`` is checked)."""
        return not bool(self.checker.in_collision(self.grid.densify(np.vstack([a, b]))[1:]).any())

    def piece(self, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        """Configurations after ``a`` up to ``b`` of a verified way from ``a`` to ``b``, or ``None``."""
        if self.segment_free(a, b):
            return b[None]
        for r in self.limits.refinements:
            if self.out_of_budget():
                return None
            way = self.detour(a, b, int(r))
            if way is not None:
                self.detours += 1
                return way
        return None

    def detour(self, a: np.ndarray, b: np.ndarray, r: int) -> np.ndarray | None:
        """A* on the lattice ``a + k h / r`` (``h`` the cell widths, ``k`` integer) from ``a``
        to a lattice point within one step of ``b``, in the box of the segment's cells
        widened by :attr:`RepairLimits.margin` cells; lattice points are checked when first
        reached. Returns the way's configurations after ``a``, ending with ``b``."""
        grid, wraps = self.grid, self.wraps
        step = grid.step / r
        target = _wrap(b - a, wraps) / step  # b in lattice steps from a (not whole for start/goal)
        reach = self.limits.margin * r
        lo = np.floor(np.minimum(target, 0.0) - reach).astype(np.int64)
        hi = np.ceil(np.maximum(target, 0.0) + reach).astype(np.int64)
        lower, upper = np.asarray(grid.lower), np.asarray(grid.upper)
        # bounded joints: stay within the joint limits
        lo = np.where(wraps, lo, np.maximum(lo, np.ceil((lower - a) / step - 1e-9).astype(np.int64)))
        hi = np.where(wraps, hi, np.minimum(hi, np.floor((upper - a) / step + 1e-9).astype(np.int64)))
        offsets = neighbour_offsets(grid.ndim)
        budget = self.checks + self.limits.segment_checks

        def h(k: tuple[int, ...]) -> float:
            return float(np.max(np.abs(np.asarray(k) - target)))

        origin = (0,) * grid.ndim
        parent: dict[tuple[int, ...], tuple[int, ...] | None] = {origin: None}
        cost = {origin: 0}
        free: dict[tuple[int, ...], bool] = {origin: True}
        tie = itertools.count()
        heap = [(h(origin), next(tie), origin)]
        closed: set[tuple[int, ...]] = set()
        while heap:
            _, _, k = heapq.heappop(heap)
            if k in closed:
                continue
            if k not in free:
                if self.checks >= budget or self.out_of_budget():
                    return None
                free[k] = not bool(self.checker.in_collision(_wrap(a + np.asarray(k) * step, wraps)[None])[0])
            if not free[k]:
                continue
            closed.add(k)
            if h(k) <= 1.0 + 1e-9:
                way = [b]
                node: tuple[int, ...] | None = k
                while node is not None and node != origin:
                    way.append(_wrap(a + np.asarray(node) * step, wraps))
                    node = parent[node]
                return np.vstack(way[::-1])
            kk = np.asarray(k)
            nbs = kk + offsets
            inside = np.all((nbs >= lo) & (nbs <= hi), axis=1)
            for nb_arr in nbs[inside]:
                nb = tuple(int(x) for x in nb_arr)
                g = cost[k] + 1
                if nb in closed or free.get(nb) is False or g >= cost.get(nb, g + 1):
                    continue
                cost[nb], parent[nb] = g, k
                heapq.heappush(heap, (g + h(nb), next(tie), nb))
        return None


def witness_path(checker: LinkwiseChecker, grid: Grid, free: np.ndarray, start_cell: tuple[int, ...],
                 goal_cell: tuple[int, ...], start: np.ndarray, goal: np.ndarray, *,
                 limits: RepairLimits = RepairLimits(),
                 should_stop: Callable[[], bool] | None = None, proof_checks: int | None = None,
                 deadline: float | None = None) -> Witness | None:
    """A witness path from ``start`` to ``goal`` through the ``free`` cells, repaired until
    it is collision-free every half cell (see the module docstring) or a bound is reached.

    Args:
        checker: The link-wise collision checker.
        grid: The grid.
        free: Boolean array of the grid's shape: the cells the path may use (start and
            goal cells must be set).
        start_cell: The start's cell.
        goal_cell: The goal's cell.
        start: Start configuration (rad / m); the path's first point.
        goal: Goal configuration (rad / m); the path's last point.
        limits: Bounds of the repair.
        should_stop: Polled between checks; a true answer ends the repair (unverified).
        proof_checks: The checks the verdict took, for :attr:`RepairLimits.share`
            (``None``: only :attr:`RepairLimits.total_checks` bounds the repair).
        deadline: ``time.perf_counter()`` value the search must end by (``None``: none).

    Returns:
        The :class:`Witness` (``timed_out`` and no path when the deadline came first), or
        ``None`` when no path of ``free`` cells joins the ends.
    """
    rep = _Repair(checker, grid, limits, should_stop, proof_checks)
    s_flat = int(np.ravel_multi_index(start_cell, grid.shape))
    g_flat = int(np.ravel_multi_index(goal_cell, grid.shape))
    forbidden: set[tuple[int, int]] = set()
    pieces: dict[tuple[int, int], np.ndarray | None] = {}
    first: np.ndarray | None = None
    replans = 0
    while True:
        steps = np.array(sorted(forbidden), dtype=np.int64).reshape(-1, 2)
        cells = grid_path(free, grid.wraps, start_cell, goal_cell, steps, _expansions(deadline, grid))
        if cells is None:  # out of time
            if first is None:
                return Witness(np.empty((0, grid.ndim)), False, rep.checks, rep.detours, replans, timed_out=True)
            break
        if cells.shape[0] == 0:
            break
        configs = np.vstack([start, grid.centres(cells[1:-1]), goal])
        if first is None:
            first = configs
        # a one-cell path is the segment from start to goal within their cell
        flat = grid.ravel(cells) if cells.shape[0] > 1 else np.array([s_flat, g_flat])
        path, failed = [configs[:1]], []
        for i in range(len(configs) - 1):
            key = (int(flat[i]), int(flat[i + 1]))
            if key not in pieces:
                if rep.out_of_budget():
                    break
                pieces[key] = rep.piece(configs[i], configs[i + 1])
            got = pieces[key]
            if got is None:
                failed.append(key)
            else:
                path.append(got)
        else:
            if not failed:
                out = np.vstack(path)
                # the repair's own bookkeeping says verified; the definitive check is the densified path
                verified = not bool(checker.in_collision(grid.densify(out)).any())
                return Witness(out, verified, rep.checks, rep.detours, replans)
        if rep.out_of_budget() or replans >= limits.replans or any(a == b for a, b in failed):
            break
        forbidden.update(failed)
        forbidden.update((b, a) for a, b in failed)
        replans += 1
    if first is None:
        return None
    log.info("witness path not verified after %d re-plans and %d checks: it clips the C-obstacle "
             "between cell centres", replans, rep.checks)
    return Witness(first, False, rep.checks, rep.detours, replans)


def _expansions(deadline: float | None, grid: Grid) -> int | None:
    """Cells a grid-path search may expand by ``deadline`` (:data:`BFS_S_PER_CELL`,
    :data:`BFS_S_PER_STEP`), or ``None`` without one."""
    if deadline is None:
        return None
    left = deadline - time.perf_counter() - BFS_S_PER_CELL * grid.size
    return max(0, int(left / (BFS_S_PER_STEP * (3 ** grid.ndim - 1))))
