"""Quotient-space reduction to the first ``k`` active joints, and the automatic ladder.

Paper, Section "Scaling to Higher Dimensions" (Table 4, Fig. higherd): infeasibility
of a manipulator problem is often caused by one of its first links, so it can be
proven in the C-space of the first ``k`` joints only, a quotient of the full C-space
(Orthey et al.). The paper proves its 6- and 7-DOF scenes S7 and S8 in the 3-D
C-space of joints 1-3; :func:`ladder` finds such a ``k`` on its own.

**The reduction** (:func:`reduce_robot`, :func:`subchain_checker`). The sub-chain of
level ``k`` keeps exactly the collision pairs whose outcome depends on active axes
``0..k-1`` alone: every geometry whose pose depends on no joint beyond ``k``
(links ``1..k`` of a serial arm) against the obstacles, and the self-collision pairs
among those geometries. Every other geometry is dropped, never approximated (its
joints are not locked at some value; it is simply not there). On a branching robot
a pair of two objects that both move with a later joint is dropped too, even when
their relative pose depends on joints ``1..k`` only: dropping pairs only frees
cells, so it can cost a proof but never make one unsound.

**Soundness.** Let ``P`` be a collision-free path of the full robot from ``q_s`` to
``q_g``. Its projection onto joints ``1..k`` is a continuous path from the projected
start to the projected goal, and it is collision-free for the sub-chain: the
sub-chain's geometry is a subset of the robot's geometry, and its pose (and so each
of its collision checks) depends only on joints ``1..k``, so at every point of the
projection it is exactly the part of the robot's geometry that was already free at
the corresponding point of ``P``. Hence, if the projected start and goal are
disconnected in the sub-chain's C-space, no ``P`` exists: the full problem is
infeasible. The same holds on the grid. Level ``k``'s grid is the full grid's first
``k`` axes, so the centre of cell ``(c_1..c_k)`` is the projection of the centre of
every full cell ``(c_1..c_k, *)``; a path of free full cells therefore projects onto
a path of free (equal or neighbouring) level-``k`` cells, and the start and goal
cells, which Algorithm 1 always counts as free, project onto the level's start and
goal cells. A separation at level ``k`` is thus a separation of the full bitmap:
the problem is infeasible at the full grid's resolution.

**The ladder** (:func:`ladder`) tries ``k = 1, 2, ..., max_k`` within one time budget
and stops at the first level that proves infeasibility. Only ``k = n`` can report
``feasible``; a connected lower level is "not proven at ``k``" and the ladder goes
on. Work is reused across levels: every joint keeps the same cells at every level,
so a cell ``(c_1..c_k)`` blocked at level ``k`` (its centre collides with a pair that
depends on joints ``1..k`` only) implies that every ``(c_1..c_k, c_{k+1})`` is blocked
at level ``k+1``: the same pair collides at those centres, whose first ``k``
coordinates are the same. Level ``k+1``'s bitmap starts with those cells blocked
(the level's free cells are not carried over: link ``k+1`` may collide there). A
level whose sub-chain cannot touch any obstacle and has no self-collision pair
cannot block a single cell, let alone prove anything; it is skipped after a
bounding-sphere test (:func:`can_collide`).

Each level is one run of :class:`~nopath.proof.detector.Detector` on the level's grid,
with the level's own memory check. **Memory**: when the first level that can block a
cell does not fit, nothing can run and the request is refused up front
(:class:`~nopath.exceptions.GridTooLargeError`, ``nopath check`` exit 2). The levels that
fit are known before the first one runs (:func:`highest_fitting_level`; each level adds
a joint's cells, so they are the levels up to some ``top``): when level ``top + 1`` does
not fit, the ladder can prove infeasibility at best, and it stops with ``unknown`` as
soon as level ``top`` is done ("level k does not fit in memory", with the GB; exit 3),
and a budget that runs out first says so too. **A grid path is not a motion**: level
``n`` answers ``feasible`` only with a witness path that is collision-free every half
cell (:meth:`Detector.witness <nopath.proof.detector.Detector.witness>`); a path of free
cells without one (its search does not fit in memory on a 6-D grid, or the repair gave
up) is ``unknown``, and the reason says which. A level below
``n`` builds no witness path (its connection proves nothing). With the ``default`` strategy its floods from
the start and goal cells (:mod:`nopath.proof.flood`) close a small pocket of free space
around either end (the goals of S7 and S8 sit in one) after about (pocket +
boundary) checks, where uniform sampling would have to check nearly every cell to
complete the pocket's wall; when they meet at a level ``k < n``, that level is not
proven and the ladder goes on at once.

**Modules.** The reduction, the bounding-sphere test, the memory checks and the ladder's
options and reports are in :mod:`nopath.levels`, which does not import the detector (the
race's parent checks a request's first level and reads the worker's level reports with it);
this module runs the levels and re-exports all of them.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from nopath.cspace.bitmap import BLOCKED
from nopath.cspace.grid import Grid, available_memory_bytes
from nopath.exceptions import GridTooLargeError, QuotientError
from nopath.levels import (LEVEL_BYTES_PER_CELL, NOT_PROVEN, SKIPPED, TOO_LARGE, LadderOptions, LadderResult,
                           LevelReport, LevelVerdict, can_collide, first_level, highest_fitting_level, project,
                           project_cells, reduce_robot, reduced_scene, sub_grid, subchain_checker, top_level)
from nopath.model.collision import LinkwiseChecker
from nopath.model.obstacles import Obstacle
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.proof.detector import Detector
from nopath.proof.ends import check_ends
from nopath.verdict import Result, Verdict

# the levels' reduction, options and reports live in nopath.levels (light to import); they are
# part of this module's API too
__all__ = [
    "LevelVerdict",
    "LadderOptions",
    "LEVEL_BYTES_PER_CELL",
    "LEVEL_SETUP_NS_PER_CELL",
    "LadderResult",
    "LevelReport",
    "NOT_PROVEN",
    "SKIPPED",
    "TOO_LARGE",
    "can_collide",
    "first_level",
    "highest_fitting_level",
    "ladder",
    "ladder_problem",
    "project",
    "project_cells",
    "reduce_robot",
    "reduced_scene",
    "sub_grid",
    "subchain_checker",
    "top_level",
]

log = logging.getLogger(__name__)

#: Expected set-up time of a level per cell (ns): allocating and seeding its state and
#: building its detector, which no deadline interrupts. Measured on the 2-core
#: development machine: 1.1-1.4 s for the 24^6 = 191M cells of S8's level 6 (6-7 ns).
#: A level is not started with less of the budget left than its cells times this.
LEVEL_SETUP_NS_PER_CELL = 8.0


# -- the ladder ------------------------------------------------------------------------------------
def _validated_grid(scene: Scene, options: LadderOptions, grid: Grid | None) -> Grid:
    full = grid if grid is not None else scene.grid(options.cells)
    names = scene.robot.joint_names
    if full.names != names:
        raise QuotientError(f"the grid's joints {list(full.names)} are not the scene's active joints {list(names)}")
    return full


def ladder(scene: Scene, options: LadderOptions = LadderOptions(), *, grid: Grid | None = None,
           progress: Callable[[LevelReport], None] | None = None,
           iteration: Callable[[Result], None] | None = None,
           stop: Callable[[], bool] | None = None) -> LadderResult:
    """Try levels ``k = min_k .. max_k`` within one time budget; stop at the first proof.

    Args:
        scene: The full problem (start and goal with one value per active joint).
        options: Levels, resolution, budget and Algorithm 1 parameters.
        grid: The full grid to slice levels from (overrides ``options.cells``), for
            example ``scene.grid(step_deg=...)``.
        progress: Called with each level's report when the level ends.
        iteration: Called with the running detector result after every iteration of
            Algorithm 1 (the same callback :meth:`Detector.run` takes).
        stop: Polled between collision-check batches; a true answer ends the ladder
            with verdict ``unknown``.

    Raises:
        QuotientError: ``max_k`` or ``min_k`` above the number of active joints, or a
            grid for other joints.
        ConfigurationError: Start or goal out of limits or in collision (full robot).
        GridTooLargeError: The first level that can block a cell does not fit in memory
            (:func:`first_level`), so no level can run; raised before any work. A later
            level that does not fit ends the ladder with ``unknown`` instead (the levels
            below it ran, and did not prove infeasibility).
    """
    return ladder_problem(scene.robot, scene.obstacles, _validated_grid(scene, options, grid), scene.start,
                          scene.goal, options, progress=progress, iteration=iteration, stop=stop)


def ladder_problem(robot: Robot, obstacles: Sequence[Obstacle], full_grid: Grid, start: np.ndarray, goal: np.ndarray,
                   options: LadderOptions = LadderOptions(), *,
                   states: dict[int, np.ndarray] | None = None,
                   hints: Callable[[], np.ndarray] | None = None,
                   progress: Callable[[LevelReport], None] | None = None,
                   iteration: Callable[[Result], None] | None = None,
                   stop: Callable[[], bool] | None = None,
                   checker: LinkwiseChecker | None = None) -> LadderResult:
    """:func:`ladder` on a robot, obstacles and full grid (the OMPL planner and the race use it).

    Args:
        checker: A link-wise checker of the full robot and ``obstacles`` for the
            start/goal check (default: a new one); each level builds its sub-chain's own.
        states: Level bitmaps kept between calls with the same robot, obstacles and
            grid (``k -> uint8 array``), filled in and reused: what a level learned
            about its cells (blocked or free for links ``1..k``) holds for every
            query. Clear it when the obstacles change.
        hints: Returns flat cells of ``full_grid`` where some check (RRT-Connect's)
            found a collision; each level checks the projected cell's centre next.
        Others: as :func:`ladder` (which also lists what it raises).
    """
    t0 = time.perf_counter()
    max_k = top_level(robot, full_grid, options)
    first_level(robot, obstacles, full_grid, options, states)  # refuse up front when no level can run
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if checker is None:
        checker = LinkwiseChecker(robot, obstacles, options.detector.threads)
    check_ends(checker, full_grid, start, goal)
    run = _Ladder(robot, obstacles, full_grid, start, goal, options, {} if states is None else states, hints,
                  progress, iteration, stop, t0)
    return run.climb(max_k)


class _LevelDetector(Detector):
    """The detector of a level ``k < n``: start and goal joined there prove nothing about
    the full robot, so it builds no witness path (a search over the whole level bitmap,
    seconds on a 6-D level that no deadline can interrupt), nor the mask of free cells
    that search would take (2 GB on a 36^6 level)."""

    BUILDS_WITNESS = False

    def witness(self, res: Result, free: np.ndarray | None = None, *,
                should_stop: Callable[[], bool] | None = None, deadline: float | None = None) -> None:
        """No witness: see the class docstring."""


@dataclass
class _Level:
    """One level being set up: its sub-chain, grid and bitmap state."""

    k: int
    tk: float  # time.perf_counter() at the level's start
    sub: Robot
    grid: Grid
    state: np.ndarray | None = None
    fresh: bool = False  # the state was created for this call
    seeded: int = 0

    @property
    def dims(self) -> str:
        return "x".join(map(str, self.grid.shape))

    def report(self, verdict: str, reason: str, checks: int = 0, result: Result | None = None, *,
               seeded: bool = True) -> LevelReport:
        """The level's report; ``seeded=False`` reports no seeded cells (a level that never ran)."""
        return LevelReport(self.k, self.grid, verdict, reason, time.perf_counter() - self.tk, checks,
                           self.seeded if seeded else 0, result)


@dataclass
class _Ladder:
    """One call of :func:`ladder_problem`: levels ``min_k..max_k`` within one budget."""

    robot: Robot
    obstacles: Sequence[Obstacle]
    full_grid: Grid
    start: np.ndarray
    goal: np.ndarray
    options: LadderOptions
    states: dict[int, np.ndarray]
    hints: Callable[[], np.ndarray] | None
    progress: Callable[[LevelReport], None] | None
    iteration: Callable[[Result], None] | None
    stop: Callable[[], bool] | None
    t0: float
    levels: list[LevelReport] = field(default_factory=list)
    prev_state: np.ndarray | None = None  # the state of the last level that ran
    too_large: Grid | None = None  # the grid of the first level that does not fit in memory, if any

    @property
    def n(self) -> int:
        return self.robot.ndim

    def left(self) -> float:
        """What is left of the budget (s)."""
        return self.options.timeout - (time.perf_counter() - self.t0)

    def climb(self, max_k: int) -> LadderResult:
        """Levels ``min_k..max_k`` in order, up to the first that decides.

        The levels that fit in memory are known before the first one runs
        (:func:`highest_fitting_level`): when level ``top + 1`` does not fit, the ladder
        can at best prove infeasibility, and it stops as soon as level ``top`` is done
        instead of climbing on to find out.
        """
        top, too_large = highest_fitting_level(self.full_grid, self.options.min_k, max_k, self.states)
        self.too_large = None if too_large is None else sub_grid(self.full_grid, top + 1)
        if too_large is not None:
            log.info("ladder: level %d does not fit in memory, so levels up to %d can run and only prove "
                     "infeasibility: %s", top + 1, top, too_large)
        for k in range(self.options.min_k, top + 1):
            done = self.level(k)
            if done is not None:
                return done
        if too_large is not None:
            lv = _Level(top + 1, time.perf_counter(), reduce_robot(self.robot, top + 1),
                        sub_grid(self.full_grid, top + 1))
            self.report(lv.report(TOO_LARGE, str(too_large), seeded=False))
            return self.finish(Verdict.UNKNOWN, f"level {top + 1} ({lv.dims} cells) does not fit in memory "
                               f"({_gb(lv.grid)})" + _not_proven_suffix(self.levels))
        return self.finish(Verdict.UNKNOWN, f"no level up to k = {max_k} proved infeasibility"
                           + ("" if max_k == self.n else f" (levels above {max_k} were not tried)"))

    def finish(self, verdict: Verdict, reason: str, proved_at: int | None = None) -> LadderResult:
        res = LadderResult(verdict, reason, proved_at, self.levels, time.perf_counter() - self.t0, self.n)
        log.info("ladder: %s after %.3f s: %s", verdict, res.time_s, reason)
        return res

    def stopped(self, reason: str) -> LadderResult:
        """``unknown``, for ``reason``, naming the levels that did not prove it (and the
        first level that would not have fitted in memory, when one would not)."""
        tail = ""
        if self.too_large is not None:
            tail = (f"; level {self.too_large.ndim} would not fit in memory ({_gb(self.too_large)}), "
                    "so the ladder could only have proved infeasibility")
        return self.finish(Verdict.UNKNOWN, reason + _not_proven_suffix(self.levels) + tail)

    def report(self, report: LevelReport) -> None:
        _report(self.levels, report, self.progress)

    def level(self, k: int) -> LadderResult | None:
        """Set up, seed and run level ``k``; the ladder's result when it ends here, else ``None``."""
        tk = time.perf_counter()
        if self.options.timeout - (tk - self.t0) <= 0:
            return self.stopped(f"time budget of {self.options.timeout:g} s ran out before level {k}")
        if self.stop is not None and self.stop():
            return self.stopped(f"stopped before level {k}")
        sub = reduce_robot(self.robot, k)
        lv = _Level(k, tk, sub, sub_grid(self.full_grid, k))
        if self.options.skip_untouched and not can_collide(sub, self.obstacles):
            self.report(lv.report(SKIPPED, f"links 1..{k} cannot touch any obstacle and have no "
                                  "self-collision pair, so no cell can be blocked"))
            return None
        if not self.level_state(lv):  # checks the memory and allocates (lazily: no pages touched yet)
            return self.stopped(f"level {k} ({lv.dims} cells) does not fit in memory")
        setup = lv.grid.size * LEVEL_SETUP_NS_PER_CELL * 1e-9
        if setup > self.left():
            self.report(lv.report(Verdict.UNKNOWN, f"not started: setting it up takes about {setup:.1f} s, "
                                  f"more than the {max(self.left(), 0.0):.2f} s left of the budget", seeded=False))
            return self.stopped(f"time budget of {self.options.timeout:g} s would run out while setting up "
                                f"level {k} ({lv.dims} cells)")
        self.seed(lv)
        return self.run_level(lv)

    def level_state(self, lv: _Level) -> bool:
        """Set ``lv.state`` (kept from an earlier call, or a new one); ``False`` (and a
        ``too_large`` report) when a new one does not fit in memory."""
        state = self.states.get(lv.k)
        if state is not None and state.shape == lv.grid.shape:
            lv.state, lv.fresh = state, False
            return True
        try:
            lv.grid.check_fits(LEVEL_BYTES_PER_CELL, what=f"level {lv.k} bitmap")
        except GridTooLargeError as exc:
            self.report(lv.report(TOO_LARGE, str(exc)))
            return False
        lv.state = self.states[lv.k] = np.zeros(lv.grid.shape, dtype=np.uint8)
        lv.fresh = True
        return True

    def seed(self, lv: _Level) -> None:
        """Block the cells the previous level's blocked cells imply (``lv.seeded`` counts them).

        The new axes are trailing: every ``(c_1..c_j, *)`` of a cell blocked at level
        ``j`` is blocked here too (the same pair collides at the same first ``j``
        coordinates), and none of them can be FREE at this level, so the write never
        overwrites knowledge.
        """
        if self.prev_state is None or not self.options.reuse:
            return
        assert lv.state is not None  # set by level_state(), which runs before seed()
        blocked = self.prev_state == BLOCKED
        boxes = lv.state.reshape(blocked.shape + (-1,))
        if lv.fresh:  # nothing blocked yet: no pass over the whole level to count
            boxes[blocked] = BLOCKED
            lv.seeded = int(np.count_nonzero(blocked)) * boxes.shape[-1]
        else:
            before = int(np.count_nonzero(lv.state == BLOCKED))
            boxes[blocked] = BLOCKED
            lv.seeded = int(np.count_nonzero(lv.state == BLOCKED)) - before

    def detector(self, lv: _Level) -> Detector:
        """The level's detector on its seeded state (its budget is given to :meth:`Detector.run`).

        Raises:
            GridTooLargeError: The detector's structures do not fit in memory.
        """
        k, hints = lv.k, self.hints
        checker = LinkwiseChecker(lv.sub, self.obstacles, self.options.detector.threads)
        level_hints = None if hints is None else (lambda: project_cells(hints(), self.full_grid, k))
        cls = Detector if k == self.n else _LevelDetector
        return cls(checker, lv.grid, self.start[:k], self.goal[:k], self.options.detector, state=lv.state,
                   hints=level_hints)

    def run_level(self, lv: _Level) -> LadderResult | None:
        """Build the level's detector, run it on what is left of the budget, report."""
        try:
            det = self.detector(lv)
        except GridTooLargeError as exc:
            self.report(lv.report(TOO_LARGE, str(exc), seeded=False))
            return self.stopped(f"level {lv.k} ({lv.dims} cells) does not fit in memory")
        # the level's setup (seeding, the detector's pass over a seeded state) counts
        # against the budget too
        left = self.left()
        timeout = self.options.timeout
        if left <= 0:
            self.report(lv.report(Verdict.UNKNOWN, f"time budget of {timeout:g} s ran out while setting up this level"))
            return self.stopped(f"time budget of {timeout:g} s ran out at level {lv.k}")
        result = det.run(progress=self.iteration, stop=self.stop, timeout=left)
        self.prev_state = lv.state  # its blocked cells seed the next level, once that level fits
        return self.level_done(lv, result, det)

    def level_done(self, lv: _Level, result: Result, det: Detector | None = None) -> LadderResult | None:
        """Report the level's result; the ladder's result when it decides, else ``None``.

        At ``k = n`` a ``feasible`` detector result stands only with a witness path that is
        collision-free every half cell (``det.witness_note`` says why there is none);
        without one the ladder answers ``unknown``.
        """
        k, n = lv.k, self.n
        verdict: Verdict | LevelVerdict = result.verdict
        reason = result.reason
        if verdict == Verdict.FEASIBLE and k < n:
            verdict = NOT_PROVEN
            reason = f"joints 1..{k}: {reason}; that proves nothing about the full robot"
        elif verdict == Verdict.FEASIBLE and not (result.path is not None and result.path_verified):
            # a grid path is not a motion: without a verified witness the ladder does not say feasible
            verdict = Verdict.UNKNOWN
            why = getattr(det, "witness_note", "") or "no witness path was verified"
            reason = f"{reason}, but {why}"
        self.report(lv.report(verdict, reason, result.collision_checks, result))
        if verdict == Verdict.INFEASIBLE:
            return self.finish(Verdict.INFEASIBLE, f"joints 1..{k} alone cannot join start and goal ({lv.dims} "
                               f"cells): the {n}-joint problem is infeasible at this resolution", k)
        if verdict == Verdict.FEASIBLE:
            return self.finish(Verdict.FEASIBLE, f"the full {lv.dims} grid: {reason}; its witness path is "
                               "collision-free every half cell")
        if verdict == Verdict.UNKNOWN and k == n and result.verdict == Verdict.FEASIBLE:
            return self.finish(Verdict.UNKNOWN, f"the full {lv.dims} grid: {reason}; a grid path is not a "
                               "verified motion, so the answer is unknown")
        if verdict == Verdict.UNKNOWN:
            return self.stopped(f"level {k}: {reason}")
        return None


def _gb(grid: Grid) -> str:
    """``"its bitmap needs about 313.46 GB, 21.95 GB is available"``: a level's memory."""
    return (f"its bitmap needs about {grid.memory_bytes(LEVEL_BYTES_PER_CELL) / 1e9:.2f} GB, "
            f"{available_memory_bytes() / 1e9:.2f} GB is available")


def _not_proven_suffix(levels: list[LevelReport]) -> str:
    done = [lv.k for lv in levels if lv.verdict in (NOT_PROVEN, SKIPPED)]
    return f"; levels {', '.join(map(str, done))} did not prove infeasibility" if done else ""


def _report(levels: list[LevelReport], report: LevelReport, progress: Callable[[LevelReport], None] | None) -> None:
    levels.append(report)
    log.info("level %d (%s cells): %s in %.3f s, %d checks, %d cells seeded: %s",
             report.k, "x".join(map(str, report.grid.shape)), report.verdict, report.time_s, report.checks,
             report.seeded_cells, report.reason)
    if progress is not None:
        progress(report)
