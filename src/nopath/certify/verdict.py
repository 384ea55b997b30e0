"""Certify a bitmap verdict for the continuous C-space (issue 12, items 2, 3 and 6).

:func:`certify_verdict` takes what a proof ended with and asks whether it also holds
for the real robot:

* ``infeasible``: is there a layer of certified-blocked cells between start and goal
  (:func:`~nopath.certify.separation.certify_separation`)? Then no continuous path
  exists (with a clearance ``EPS`` > 0: none that keeps ``EPS`` from every obstacle);
* ``feasible``: does the witness pass the segment test
  (:func:`~nopath.certify.segment.certify_path`)? Then it is collision-free in the
  continuous C-space, not only every half cell;
* ``unknown``: nothing to certify.

A verdict that cannot be certified stays what it was; :class:`Certification` says
why not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import numpy.typing as npt

from nopath.certify.distance import PairDistances
from nopath.certify.segment import certify_path
from nopath.certify.separation import certify_separation
from nopath.cspace.grid import Grid
from nopath.model.obstacles import Obstacle
from nopath.model.robot import Robot
from nopath.verdict import Result, Verdict

__all__ = ["Certification", "certify_verdict"]


@dataclass(frozen=True)
class Certification:
    """Whether a verdict holds in the continuous C-space.

    Attributes:
        certified: It does (see the module docstring).
        reason: What was certified, or why not.
        finest_width: Widths (rad / m) of the finest cells the proof used, per joint of
            its level (infeasible), or the largest joint step of a certified path's segments.
        distance_queries: Pair distances measured.
        clearance_m: The clearance ``EPS`` (m) a certified ``infeasible`` is about (0: collision).
        level: The first ``level`` joints carry a certified ``infeasible``.
        path: A certified path's waypoints (rad / m), bisection points included.
        time_s: Wall time (s).
        grid_lower: Lower corner (rad / m) of the cell grid a certified ``infeasible`` holds on,
            per joint of its level.
        grid_shape: Cells per joint of that grid (the bitmap's, projected onto the level).
        blocked: ``(m, level)`` indices of its certified-blocked cells, which separate start and
            goal (:mod:`nopath.certify.certificate` writes them out for ``nopath verify``); cell
            ``m`` lies on the grid of depth ``blocked_depth[m]``.
        grid_step: Cell widths (rad / m) of that grid, per joint of the level.
        blocked_depth: ``(m,)`` depth of each blocked cell: its widths are ``grid_step / 2^depth``
            (``None``: all 0).
        proved_clearance_m: An ``infeasible`` that could not be certified: the smallest clearance
            ``EPS`` (m) for which "no path keeps ``EPS`` from every obstacle" was proved instead
            (``None``: none was).
    """

    certified: bool
    reason: str
    finest_width: tuple[float, ...] = ()
    distance_queries: int = 0
    clearance_m: float = 0.0
    level: int | None = None
    path: npt.NDArray[np.float64] | None = None
    time_s: float = 0.0
    grid_lower: tuple[float, ...] = ()
    grid_shape: tuple[int, ...] = ()
    blocked: npt.NDArray[np.int64] | None = None
    grid_step: tuple[float, ...] = ()
    blocked_depth: npt.NDArray[np.int64] | None = None
    proved_clearance_m: float | None = None

    def apply(self, result: Result) -> None:
        """Write this certification into ``result``'s certification fields."""
        result.certified = self.certified
        result.certify_reason = self.reason
        result.finest_cell_width = self.finest_width
        result.distance_queries = self.distance_queries
        if self.certified:
            result.clearance_bound_m = self.clearance_m if self.clearance_m > 0 else None
        else:  # only a clearance verdict was proved: "every path comes within EPS of an obstacle"
            result.clearance_bound_m = self.proved_clearance_m


def certify_verdict(robot: Robot, obstacles: Sequence[Obstacle], grid: Grid, result: Result,
                    state: npt.NDArray[np.uint8] | None, *, clearance: float = 0.0,
                    deadline: float | None = None, distances: PairDistances | None = None) -> Certification:
    """Certify ``result`` (see the module docstring).

    Args:
        robot, obstacles: The problem.
        grid: The grid ``state`` lives on: the full grid, or the quotient-ladder level
            (the robot's first ``grid.ndim`` joints) that proved ``infeasible``.
        result: The proof's result.
        state: The bitmap the proof ended with (needed for ``infeasible``).
        clearance: ``EPS`` (m) for the clearance verdict; 0 for collision.
        deadline: ``time.perf_counter()`` value at which to give up.
        distances: Pair distances to reuse (default: built here).
    """
    import time

    t0 = time.perf_counter()
    if not (math.isfinite(clearance) and clearance >= 0):
        raise ValueError(f"clearance must be a finite distance >= 0 (m), got {clearance!r}")
    if not result.verdict.decided:
        return Certification(False, "the verdict is unknown: nothing to certify")
    distances = distances or PairDistances(robot, obstacles)
    before = distances.queries
    if result.verdict == Verdict.INFEASIBLE:
        if state is None:
            return Certification(False, "no bitmap to certify the proof on")
        if not (result.start_cell and result.goal_cell):
            return Certification(False, "the result names no start and goal cells")
        k = grid.ndim  # a ladder level's cells are the full grid's on its first k joints
        start_cell, goal_cell = tuple(result.start_cell[:k]), tuple(result.goal_cell[:k])
        cert = certify_separation(distances, grid, state, start_cell, goal_cell, clearance=clearance,
                                  deadline=deadline)
        return Certification(cert.certified, cert.reason, cert.widths or cert.proved_widths,
                             distances.queries - before, clearance, cert.level, None, time.perf_counter() - t0,
                             cert.lower, cert.shape, cert.blocked, cert.step, cert.depths, cert.proved_clearance_m)
    if result.path is None:
        return Certification(False, "feasible without a path: nothing to certify")
    path = certify_path(distances, result.path)
    if not path.certified:
        return Certification(False, f"the path's segment {path.failed_segment} fails the segment test "
                             "even after bisection: it may touch an obstacle between its points",
                             (), distances.queries - before, 0.0, None, None, time.perf_counter() - t0)
    steps = np.abs(np.diff(path.waypoints, axis=0)).max(axis=0) if len(path.waypoints) > 1 else np.zeros(grid.ndim)
    return Certification(True, f"the path's {len(path.waypoints) - 1} straight segments are "
                         "collision-free in the continuous C-space (segment test)",
                         tuple(float(s) for s in steps), distances.queries - before, 0.0, None, path.waypoints,
                         time.perf_counter() - t0)
