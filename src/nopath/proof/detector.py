"""Motion-planning infeasibility detection (paper, Algorithm 1) and its result.

:func:`check` builds the bitmap for a scene, alternates C-obstacle sampling
(Algorithm 2) with a start/goal connectivity check (``SegmentCB`` /
``SegmentCheck``), and stops with one of three verdicts:

* ``infeasible`` — start and goal lie in different free components of the bitmap,
  where unchecked cells count as free. Since a cell is only ever blocked when its
  centre collides, no path of free cells joins them in the complete bitmap either:
  the problem is infeasible at this resolution.
* ``feasible`` — every cell is known and start and goal are connected; the result
  carries the grid path as a witness.
* ``unknown`` — the time budget ran out (or a stop was requested).

The start and goal cells always count as free: they stand for the start and goal
configurations themselves, which are checked collision-free, even where a cell's
centre collides. That only adds free cells to the bitmap, so it never turns a
connected bitmap into a separated one; it keeps a start near an obstacle from
being lost to a coarse grid (the paper's equivalence conditions 3 and 4).

Which cells an iteration checks and how connectivity is checked is the strategy's
(:mod:`nopath.proof.strategies`): ``Options.strategy`` names one of :data:`STRATEGIES`.
:class:`Options`, :class:`DefaultTuning` and :data:`STRATEGIES` live in
:mod:`nopath.proof.options` (which imports none of this machinery) and are re-exported here.
"""

from __future__ import annotations

import logging
import time
from typing import Callable

import numpy as np
import numpy.typing as npt

from nopath.cspace.bitmap import BLOCKED, Bitmap
from nopath.cspace.grid import Grid
from nopath.exceptions import GridTooLargeError
from nopath.model.collision import LinkwiseChecker
from nopath.proof.ends import check_ends
from nopath.proof.sampling import CobstacleSampler, SampleStats
from nopath.proof.options import STRATEGIES, DefaultTuning, Options
from nopath.proof.options import check_timeout as _check_timeout
from nopath.proof.strategies import RunState, Strategy, strategy_class
from nopath.proof.witness import RepairLimits, witness_path
from nopath.verdict import Result, Verdict

__all__ = ["DefaultTuning", "Detector", "Options", "STRATEGIES"]

log = logging.getLogger(__name__)


#: The default strategy's former ``Detector`` class constants -> their
#: :class:`DefaultTuning` fields. Setting one on a detector is an error, not a no-op.
_MOVED_TO_TUNING = {"STEADY_ITERATIONS": "steady_iterations", "BUDGET_GROWTH": "budget_growth",
                    "SCHEDULE_CELLS": "schedule_cells", "FULL_SEGMENT_CELLS": "full_segment_cells",
                    "MAX_SHEET_LINES": "max_sheet_lines", "MAX_BUDGET": "max_budget",
                    "PREFIX_SWEEP_CELLS": "prefix_sweep_cells", "RANDOM_SHARE": "random_share",
                    "COMPLETE_CELLS": "complete_cells", "SHARE_EXPONENT": "share_exponent"}


class Detector:
    """Algorithm 1 on one robot, obstacle set, start, goal and grid.

    Args:
        checker: Link-wise collision checker (robot and obstacles).
        grid: The bitmap's grid.
        start: Start configuration (rad / m, active-joint order).
        goal: Goal configuration.
        options: Parameters; ``options.strategy`` selects the :attr:`strategy`.
        state: An existing bitmap state array to continue from (shared memory, or the
            knowledge of earlier queries in the same scene); see :class:`~nopath.cspace.bitmap.Bitmap`.
        hints: Source of cells to check ahead of random samples (see
            :class:`~nopath.proof.sampling.CobstacleSampler`).

    Attributes:
        strategy: The :class:`~nopath.proof.strategies.Strategy` that chooses the
            checks and checks connectivity.
        witness_limits: Bounds of the repair of a ``feasible`` verdict's witness path
            (:class:`~nopath.proof.witness.RepairLimits`).

    Raises:
        ConfigurationError: Start or goal is out of limits or in collision.
        GridTooLargeError: The bitmap and the strategy's structures would not fit in memory.
    """

    #: Whether a ``feasible`` verdict gets a witness path (:meth:`witness`). ``False`` for
    #: a quotient-ladder level below ``n``, whose connection proves nothing: then no
    #: strategy builds the mask of free cells a witness search takes (gigabytes on a 6-D level).
    BUILDS_WITNESS = True

    def __init__(self, checker: LinkwiseChecker, grid: Grid, start: npt.ArrayLike, goal: npt.ArrayLike,
                 options: Options = Options(), *, state: np.ndarray | None = None,
                 hints: Callable[[], np.ndarray] | None = None) -> None:
        self.checker = checker
        self.grid = grid
        self.options = options
        self.start = np.asarray(start, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        self.start_cell, self.goal_cell = check_ends(checker, grid, self.start, self.goal)
        cls = strategy_class(options.strategy)
        # the state array (unless given), one passable mask, the strategy's own structures
        grid.check_fits((Bitmap.BYTES_PER_CELL if state is None else 0) + 1 + cls.BYTES_PER_CELL)
        self.bitmap = Bitmap(grid, state)
        self.rng = np.random.default_rng(options.seed)
        self.sampler = CobstacleSampler(self.bitmap, checker, self.rng, options.d, options.speedup, hints,
                                        remember=cls.remember)
        self.strategy: Strategy = cls(self)
        self.witness_limits = RepairLimits()
        #: Why the last :meth:`witness` left ``res.path`` missing or unverified (``""``: it is verified).
        self.witness_note = ""

    def __setattr__(self, name: str, value: object) -> None:
        if name in _MOVED_TO_TUNING:
            raise AttributeError(f"Detector.{name} is no longer a setting; pass "
                                 f"Options(tuning=DefaultTuning({_MOVED_TO_TUNING[name]}=...)) instead")
        super().__setattr__(name, value)

    def passable(self) -> np.ndarray:
        """The bitmap's passable cells (not known blocked), start and goal cells included."""
        free = self.bitmap.passable()
        free[self.start_cell] = True
        free[self.goal_cell] = True
        return free

    def connected(self, full: bool = True) -> bool:
        """SegmentCB + SegmentCheck: are start and goal in one component of the passable cells?

        The strategy's check (:meth:`~nopath.proof.strategies.Strategy.connected`); a
        subclass may replace it (:class:`~nopath.bench.baselines.AStarDetector`).

        Args:
            full: Also segment the full bitmap (default strategy). With ``False`` only
                the first-``k``-joints bitmaps are segmented, and ``True`` means "not
                shown separated yet".
        """
        return self.strategy.connected(full)

    # -- Algorithm 1 ----------------------------------------------------------------------------
    def run(self, progress: Callable[[Result], None] | None = None,
            stop: Callable[[], bool] | None = None, *, timeout: float | None = None) -> Result:
        """Run Algorithm 1 to a verdict, the timeout, or until ``stop()`` returns true.

        Args:
            progress: Called with the running result after every iteration.
            stop: Polled between collision-check batches (about every 40 ms); a true
                answer ends the run with verdict ``unknown``.
            timeout: Time budget of this run (s), in place of ``options.timeout`` (the
                quotient ladder passes what is left of its one budget).

        Raises:
            OptionsError: ``timeout`` is not positive.
        """
        run = self._start(progress, stop, timeout)
        done = self.strategy.prepare(run)
        while done is None:
            done = self._iterate(run)
        return done

    def _start(self, progress: Callable[[Result], None] | None, stop: Callable[[], bool] | None,
               timeout: float | None) -> RunState:
        opts = self.options
        if timeout is None:
            timeout = opts.timeout
        else:
            _check_timeout(timeout)
        t0 = time.perf_counter()
        res = Result(Verdict.UNKNOWN, "", self.grid.shape, self.grid.size, seed=opts.seed, strategy=opts.strategy,
                     start_cell=self.start_cell, goal_cell=self.goal_cell)
        return RunState(res, t0, timeout, t0 + timeout, self.checker.checks, progress, stop)

    def check_end_cells(self, run: RunState) -> None:
        """Check the centres of the start and goal cells (they count as free whatever the answer)."""
        ends = np.array([self.start_cell, self.goal_cell])
        hits = self.sampler.check_cells(self.grid.ravel(ends))
        run.res.sampling_time_s += time.perf_counter() - run.t0
        for label, h in (("start", hits[0]), ("goal", hits[1])):
            if h >= 0:
                log.info("the centre of the %s cell collides (%s); the cell stands for the %s itself",
                         label, self.checker.describe(h), label)

    def _iterate(self, run: RunState) -> Result | None:
        """One iteration: sampling (Algorithm 2) and the strategy's own checks, then the
        connectivity check; the final result, or ``None`` to go on."""
        res, strategy = run.res, self.strategy
        res.iterations += 1
        ts = time.perf_counter()
        stats = self.sampler.sample(strategy.random_samples(), run.deadline, run.stop)
        strategy.grow(run, stats)
        tg = time.perf_counter()
        res.sampling_time_s += tg - ts
        done = strategy.decided(run)
        if done is not None:
            return done
        full, give_up = strategy.schedule(run, stats)
        connected = self.connected(full)
        res.segmentation_time_s += time.perf_counter() - tg
        res.collision_checks = self.checker.checks - run.checks0
        res.time_s = time.perf_counter() - run.t0
        if run.progress is not None:
            run.progress(res)
        return self._verdict(run, stats, connected, full, give_up)

    def _verdict(self, run: RunState, stats: SampleStats, connected: bool, full: bool,
                 give_up: bool) -> Result | None:
        """The end of an iteration: the final result, or ``None`` to go on."""
        if not connected:
            return self.finish(run, Verdict.INFEASIBLE,
                               "start and goal lie in different free components of the C-space bitmap")
        if give_up:
            return self.finish(run, Verdict.UNKNOWN, "stopped before a verdict" if stats.stopped else run.out_of_time())
        if not full:
            return None
        if self.bitmap.unknown == 0:
            self.witness(run.res, should_stop=run.should_stop, deadline=run.deadline)
            return self.finish(run, Verdict.FEASIBLE, "every cell is known and a path of free cells joins start and goal")
        if stats.stopped:
            return self.finish(run, Verdict.UNKNOWN, "stopped before a verdict")
        if stats.timed_out or time.perf_counter() >= run.deadline:
            return self.finish(run, Verdict.UNKNOWN, run.out_of_time())
        return None

    def finish(self, run: RunState, verdict: Verdict, reason: str) -> Result:
        """Set the run's verdict, reason and final counts; returns its result."""
        res = run.res
        res.verdict, res.reason = verdict, reason
        self.strategy.finish()
        res.collision_checks = self.checker.checks - run.checks0
        res.speedup_blocked = self.bitmap.speedup_blocked
        res.blocked_cells = self.bitmap.count(BLOCKED)
        res.time_s = time.perf_counter() - run.t0
        log.info("%s after %d iterations, %.3f s: %s", verdict, res.iterations, res.time_s, reason)
        return res

    def witness(self, res: Result, free: np.ndarray | None = None, *,
                should_stop: Callable[[], bool] | None = None, deadline: float | None = None) -> None:
        """Set ``res.path`` to a witness path from start to goal and ``res.path_verified``.

        The path is a grid path of free cells (``free``: the cells that may carry it,
        default :meth:`passable`), repaired until it is collision-free every half cell
        (:func:`~nopath.proof.witness.witness_path`: detours on a finer lattice around
        failing segments, re-plans without the steps that have none), within
        :attr:`witness_limits` and until ``should_stop()`` is true, and the searches for a
        grid path within the time left before ``deadline`` (a ``time.perf_counter()`` value;
        past it, no witness is searched). The verdict does not depend on it: an unverified
        witness, or none, still stands for a path of free cells.
        """
        if deadline is not None and time.perf_counter() >= deadline:
            self.witness_note = "no witness path was searched: the time budget had run out"
            log.info("feasible, but no witness path: the time budget had run out")
            return
        try:
            self.grid.check_fits(Bitmap.BYTES_PER_CELL + 17, what="witness path search")
        except GridTooLargeError as exc:
            log.warning("feasible, but no witness path: %s", exc)
            self.witness_note = f"no witness path was searched: {exc}"
            return
        if free is None:
            free = self.passable()
        else:
            free[self.start_cell] = free[self.goal_cell] = True
        found = witness_path(self.checker, self.grid, free, self.start_cell, self.goal_cell, self.start, self.goal,
                             limits=self.witness_limits, should_stop=should_stop,
                             proof_checks=res.collision_checks, deadline=deadline)
        if found is None:  # pragma: no cover - a feasible verdict always has a path of free cells
            log.warning("feasible, but no path of free cells was found for the witness")
            self.witness_note = "no path of free cells was found for the witness"
            return
        if found.timed_out:
            log.info("feasible, but no witness path: the time budget ran out during its search")
            self.witness_note = "no witness path: the time budget ran out during its search"
            return
        res.path, res.path_verified = found.path, found.verified
        self.witness_note = "" if found.verified else (
            f"its grid path of {len(found.path)} configurations clips the C-obstacle between cell centres, and the "
            f"repair found no collision-free detour within its bounds ({found.checks:,} checks)")
        log.info("witness path: %d configurations, %s (%d checks, %d detours, %d re-plans)", len(found.path),
                 "collision-free every half cell" if found.verified else "NOT verified between cell centres",
                 found.checks, found.detours, found.replans)
