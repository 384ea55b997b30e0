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
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from nopath.cspace.bitmap import BLOCKED, FREE, UNKNOWN, Bitmap
from nopath.proof.collision import LinkwiseChecker
from nopath.exceptions import GridTooLargeError, OptionsError
from nopath.proof.flood import FloodPair
from nopath.cspace.grid import Grid
from nopath.proof.ends import check_ends
from nopath.proof.sampling import CobstacleSampler
from nopath.proof.segmentation import RunSegmenter, grid_path, scipy_connected
from nopath.proof.sheet import SheetTracer
from nopath.proof.surface import SurfaceTracer
from nopath.verdict import Result, Verdict

__all__ = ["Detector", "Options", "STRATEGIES"]

log = logging.getLogger(__name__)

#: Strategy name -> what it does.
STRATEGIES = {
    "default": "a sweep of the small first-k-joints grids, then random C-obstacle sampling with "
               "SpeedUp, lazy floods from start and goal, surface and sheet tracing along the known "
               "C-obstacle, link groups' answers remembered per joint prefix, first-k-joints bitmaps, "
               "run-length union-find connectivity (numba) on a schedule; grids of at most 2^15 cells "
               "are checked in full",
    "paper": "the paper's Algorithms 1-3: random sampling, SpeedUp, full scipy relabel every iteration",
}


@dataclass(frozen=True)
class Options:
    """Parameters of Algorithm 1.

    Attributes:
        ns: C-obstacle samples per iteration (paper: 100; the default strategy draws a
            quarter of them, :attr:`Detector.RANDOM_SHARE`).
        d: Random neighbours checked around each colliding sample (paper: 5).
        seed: Seed of the ``numpy.random.Generator``.
        timeout: Time budget (s); the verdict is ``unknown`` past it.
        strategy: One of :data:`STRATEGIES`.
        threads: Threads for batch collision checks (default: all cores).
        speedup: Apply SpeedUp (Algorithm 3).
    """

    ns: int = 100
    d: int = 5
    seed: int = 0
    timeout: float = 60.0
    strategy: str = "default"
    threads: int | None = None
    speedup: bool = True

    def __post_init__(self) -> None:
        if int(self.ns) != self.ns or self.ns < 1:
            raise OptionsError(f"ns must be a positive integer, got {self.ns!r}", field="ns", value=self.ns)
        if int(self.d) != self.d or self.d < 0:
            raise OptionsError(f"d must be a non-negative integer, got {self.d!r}", field="d", value=self.d)
        if not self.timeout > 0:
            raise OptionsError(f"timeout must be positive (s), got {self.timeout!r}", field="timeout",
                               value=self.timeout)
        if self.strategy not in STRATEGIES:
            raise OptionsError(f"unknown strategy '{self.strategy}'; choose one of: {', '.join(STRATEGIES)}",
                               field="strategy", value=self.strategy)


class Detector:
    """Algorithm 1 on one robot, obstacle set, start, goal and grid.

    Args:
        checker: Link-wise collision checker (robot and obstacles).
        grid: The bitmap's grid.
        start: Start configuration (rad / m, active-joint order).
        goal: Goal configuration.
        options: Parameters.
        state: An existing bitmap state array to continue from (shared memory, or the
            knowledge of earlier queries in the same scene); see :class:`~nopath.cspace.bitmap.Bitmap`.
        hints: Source of cells to check ahead of random samples (see
            :class:`~nopath.proof.sampling.CobstacleSampler`).

    Raises:
        ConfigurationError: Start or goal is out of limits or in collision.
    """

    #: Default strategy: the first iterations keep the paper's rhythm (``ns (1 + d)``
    #: checks per flood, a segmentation every iteration); most pocket proofs end there.
    STEADY_ITERATIONS = 5
    #: After those, the floods' and the tracer's budget grows by this factor per
    #: iteration, and the full bitmap is segmented only when a traced surface closed
    #: or the checks doubled, so the number of segmentations grows only with the
    #: logarithm of the checks a proof needs.
    BUDGET_GROWTH = 1.5
    #: Grids above this many cells follow the schedule from the first iteration (a
    #: 72^4 segmentation takes about 50 ms, more than most iterations' checks).
    SCHEDULE_CELLS = 1 << 22
    #: Grids above this many cells are segmented in full only after a grid-sized share
    #: of checks (a 72^5 relabel takes seconds); their first-k-joints bitmaps every iteration.
    FULL_SEGMENT_CELLS = 64_000_000
    #: Most lines (cells of the first ``n - 1`` joints) for the sheet tracer, whose
    #: per-line arrays take about 40 bytes a line; larger grids go without it.
    MAX_SHEET_LINES = 4_000_000
    #: Most checks per flood and for the tracer in one iteration.
    MAX_BUDGET = 1 << 20
    #: The default strategy first checks every cell of each first-``k``-joints grid of
    #: at most this many cells, or the square root of the grid's cells if that is more,
    #: with only the groups those joints move (see :meth:`_sweep_prefixes`).
    PREFIX_SWEEP_CELLS = 8192
    #: Share of ``ns`` the default strategy samples at random per iteration (a quarter:
    #: S4 at 72^4 then needs 22,000 checks instead of 29,000, the feasible scenes half).
    RANDOM_SHARE = 0.25
    #: Grids of at most this many cells are checked in full by the default strategy
    #: after its prefix sweep (see :meth:`_complete`).
    COMPLETE_CELLS = 1 << 15
    #: A flood's or tracer's share of an iteration's checks is ``front^-SHARE_EXPONENT``
    #: (normalised); see :meth:`_grow`.
    SHARE_EXPONENT = 2.0

    def __init__(self, checker: LinkwiseChecker, grid: Grid, start, goal, options: Options = Options(), *,
                 state: np.ndarray | None = None, hints: Callable[[], np.ndarray] | None = None):
        self.checker = checker
        self.grid = grid
        self.options = options
        self.start = np.asarray(start, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        self.start_cell, self.goal_cell = check_ends(checker, grid, self.start, self.goal)
        per_cell = (Bitmap.BYTES_PER_CELL if state is None else 0) + 1 + (
            4 if options.strategy == "paper" else 1 + FloodPair.BYTES_PER_CELL + SurfaceTracer.BYTES_PER_CELL
            + SheetTracer.BYTES_PER_CELL)
        grid.check_fits(per_cell)
        self.bitmap = Bitmap(grid, state)
        self.rng = np.random.default_rng(options.seed)
        self.sampler = CobstacleSampler(self.bitmap, checker, self.rng, options.d, options.speedup, hints,
                                        remember=options.strategy != "paper")
        self._segmenter = RunSegmenter(grid.shape, grid.wraps)
        self.floods = (FloodPair(grid, int(grid.ravel(np.array([self.start_cell]))[0]),
                                 int(grid.ravel(np.array([self.goal_cell]))[0]))
                       if options.strategy == "default" else None)
        self.tracer = SurfaceTracer(grid, self.bitmap) if options.strategy == "default" else None
        if self.tracer is not None and grid.size > self.FULL_SEGMENT_CELLS:
            # on a big grid, SpeedUp boxes other than link-prefix ones (strided across
            # the state array) wait until a full segmentation needs them
            self.bitmap.defer_cells = 0
        self.sheet = (SheetTracer(grid, self.bitmap)
                      if self.tracer is not None and 1 < grid.ndim and grid.size // grid.shape[-1] <= self.MAX_SHEET_LINES
                      else None)
        if self.tracer is not None:
            self.sampler.on_checked = self._on_checked
        self._prefix_segmenters = [RunSegmenter(grid.shape[:k], grid.wraps[:k]) for k in range(1, grid.ndim)]
        self.separated_at: int | None = None  # the prefix level that proved it, if any

    def _passable(self) -> np.ndarray:
        free = self.bitmap.passable()
        free[self.start_cell] = True
        free[self.goal_cell] = True
        return free

    def connected(self, full: bool = True) -> bool:
        """SegmentCB + SegmentCheck: are start and goal in one component of the passable cells?

        The default strategy first checks the bitmaps of the first ``k`` joints
        (:meth:`~nopath.cspace.bitmap.Bitmap.prefix_passable`), smallest first: they are
        ``N^(n-k)`` times smaller, and a separation there is a separation here.

        Args:
            full: Also segment the full bitmap (default strategy). With ``False`` only
                the first-``k``-joints bitmaps are segmented, and ``True`` means "not
                shown separated yet".
        """
        if self.options.strategy == "paper":
            return scipy_connected(self._passable(), self.grid.wraps, self.start_cell, self.goal_cell)
        for k in range(1, self.grid.ndim):
            if not self.bitmap.prefix[k - 1].any():
                continue
            free = self.bitmap.prefix_passable(k)
            s, g = self.start_cell[:k], self.goal_cell[:k]
            free[s] = free[g] = True
            if not self._prefix_segmenters[k - 1].connected(free, s, g):
                self.separated_at = k
                return False
        if not full:
            return True
        self.bitmap.materialise()
        # reads the state directly (start and goal passable): no boolean mask of the grid's size
        return self._segmenter.connected_state(self.bitmap.state, self.start_cell, self.goal_cell)

    def run(self, progress: Callable[[Result], None] | None = None,
            stop: Callable[[], bool] | None = None) -> Result:
        """Run Algorithm 1 to a verdict, the timeout, or until ``stop()`` returns true.

        Args:
            progress: Called with the running result after every iteration.
            stop: Polled between collision-check batches (about every 40 ms); a true
                answer ends the run with verdict ``unknown``.
        """
        opts = self.options
        t0 = time.perf_counter()
        deadline = t0 + opts.timeout
        checks0 = self.checker.checks
        res = Result(Verdict.UNKNOWN, "", self.grid.shape, self.grid.size, seed=opts.seed, strategy=opts.strategy,
                     start_cell=self.start_cell, goal_cell=self.goal_cell)

        def finish(verdict: str, reason: str) -> Result:
            res.verdict, res.reason = verdict, reason
            if self.grid.size <= self.FULL_SEGMENT_CELLS:
                self.bitmap.materialise()  # state == BLOCKED holds every known blocked cell
            elif self.bitmap.deferred:
                log.info("%d SpeedUp boxes strided across the whole %s bitmap were not written into "
                         "its state (their cells stay UNKNOWN, which is always sound)",
                         self.bitmap.deferred, "x".join(map(str, self.grid.shape)))
            res.collision_checks = self.checker.checks - checks0
            res.speedup_blocked = self.bitmap.speedup_blocked
            res.blocked_cells = self.bitmap.count(BLOCKED)
            res.time_s = time.perf_counter() - t0
            log.info("%s after %d iterations, %.3f s: %s", verdict, res.iterations, res.time_s, reason)
            return res

        if self.floods is not None:
            self._sweep_prefixes()
            if not self.connected(full=False):
                res.sampling_time_s = time.perf_counter() - t0
                k = self.separated_at
                joints = "joint 1" if k == 1 else f"joints 1-{k}"
                return finish(Verdict.INFEASIBLE, f"the bitmap of {joints} alone separates start and goal (every cell of it "
                                          f"checked with the links {'that joint moves' if k == 1 else 'those joints move'})")
        ends = np.array([self.start_cell, self.goal_cell])
        hits = self.sampler.check_cells(self.grid.ravel(ends))
        res.sampling_time_s += time.perf_counter() - t0
        for label, h in (("start", hits[0]), ("goal", hits[1])):
            if h >= 0:
                log.info("the centre of the %s cell collides (%s); the cell stands for the %s itself",
                         label, self.checker.describe(h), label)
        if self.floods is not None and self.grid.size <= self.COMPLETE_CELLS:
            return self._complete(res, finish, deadline, stop)
        budget = opts.ns * (1 + opts.d)  # checks per flood and for the tracer, this iteration
        checks_at_full = 0  # collision checks when the full bitmap was last segmented
        closed_seen = 0

        def should_stop() -> bool:
            return time.perf_counter() >= deadline or (stop is not None and stop())

        while True:
            res.iterations += 1
            ts = time.perf_counter()
            stats = self.sampler.sample(self._random_samples(), deadline, stop)
            if self.floods is not None and not stats.stopped:
                self._grow(budget, should_stop)
                if res.iterations >= self.STEADY_ITERATIONS:
                    budget = min(int(budget * self.BUDGET_GROWTH), self.MAX_BUDGET)
            tg = time.perf_counter()
            res.sampling_time_s += tg - ts
            if self.floods is not None and self.floods.met:
                res.collision_checks = self.checker.checks - checks0
                self._witness(res, self.bitmap.state == FREE)
                return finish(Verdict.FEASIBLE, "the floods from start and goal met: a path of cells checked free joins them")
            if self.floods is not None and self.floods.separated:
                side = "start" if self.floods.start.closed else "goal"
                return finish(Verdict.INFEASIBLE, f"the {side}'s free component is closed (every neighbour of it is blocked) "
                                          f"and does not hold the {'goal' if side == 'start' else 'start'}")
            checks = self.checker.checks - checks0
            full, give_up = True, False
            if self.tracer is not None and self.bitmap.unknown > 0:
                big = self.grid.size > self.FULL_SEGMENT_CELLS
                if res.iterations > self.STEADY_ITERATIONS or self.grid.size > self.SCHEDULE_CELLS:
                    # segment the full bitmap when a traced surface or sheet closed, or when the
                    # checks doubled since the last time: at most log2(checks) full
                    # segmentations; on a big grid, only after a grid-sized share of checks
                    gap = checks - checks_at_full
                    min_gap = max(opts.ns * (1 + opts.d), self.grid.size // 4096)
                    closed = self._closures() > closed_seen and gap >= min_gap
                    ending = stats.stopped or stats.timed_out or time.perf_counter() >= deadline
                    full = closed or (checks >= 2 * checks_at_full and gap >= (min_gap if big else 0)) \
                        or (ending and not big)
                    give_up = ending and big
            if full:
                checks_at_full = checks
                if self.tracer is not None:
                    closed_seen = self._closures()
            connected = self.connected(full)
            res.segmentation_time_s += time.perf_counter() - tg
            res.collision_checks = self.checker.checks - checks0
            res.time_s = time.perf_counter() - t0
            if progress is not None:
                progress(res)
            if not connected:
                return finish(Verdict.INFEASIBLE, "start and goal lie in different free components of the C-space bitmap")
            if give_up:
                return finish(Verdict.UNKNOWN, "stopped before a verdict" if stats.stopped else
                              f"time budget of {opts.timeout:g} s ran out before a verdict")
            if not full:
                continue
            if self.bitmap.unknown == 0:
                self._witness(res)
                return finish(Verdict.FEASIBLE, "every cell is known and a path of free cells joins start and goal")
            if stats.stopped:
                return finish(Verdict.UNKNOWN, "stopped before a verdict")
            if stats.timed_out or time.perf_counter() >= deadline:
                return finish(Verdict.UNKNOWN, f"time budget of {opts.timeout:g} s ran out before a verdict")

    def _sweep_prefixes(self) -> None:
        """Default strategy, before Algorithm 1's loop: SpeedUp on every cell of the small
        first-``k``-joints grids.

        For ``k = 1, 2, ...`` while ``N_1 ... N_k`` is at most :attr:`PREFIX_SWEEP_CELLS`
        or the square root of the grid's cells (so the sweep never costs more than a
        vanishing share of the grid: 144^2 cells of a 144^4 grid), each cell of the
        first-``k``-joints grid that is not yet known blocked is checked with only the
        groups whose axes lie among the first ``k`` joints (the first links, their
        self-collisions). A hit blocks every cell below it, whatever the other joints
        do, exactly as SpeedUp does for a random sample. When an early link causes the
        infeasibility, the first-``k``-joints bitmap then separates start and goal at
        ``N^k`` cheap checks: the quotient-space idea of :mod:`nopath.quotient`, applied
        to the small ``k`` of every grid.
        """
        groups = self.checker.groups
        write = self.grid.size <= self.FULL_SEGMENT_CELLS
        limit = max(self.PREFIX_SWEEP_CELLS, math.isqrt(self.grid.size)) if self.PREFIX_SWEEP_CELLS > 0 else 0
        for k in range(1, self.grid.ndim):
            size = int(np.prod(self.grid.shape[:k]))
            if size > limit:
                break
            sel = [gi for gi, g in enumerate(groups) if g.axes and g.axes[-1] < k]
            if not sel:
                continue
            heads = np.flatnonzero(~self.bitmap.prefix[k - 1].reshape(-1))
            if heads.size == 0:
                continue
            cells = np.tile(np.asarray(self.start_cell, dtype=np.int64), (heads.size, 1))
            cells[:, :k] = np.stack(np.unravel_index(heads, self.grid.shape[:k]), axis=1)
            hit = self.checker.first_hits_cells(self.grid, cells, sel) >= 0
            self.bitmap.block_prefix_cells(k, heads[hit], write_state=write)
            log.debug("prefix sweep, first %d joints: %d of %d cells blocked", k, int(hit.sum()), heads.size)

    def _complete(self, res: Result, finish, deadline: float, stop: Callable[[], bool] | None) -> Result:
        """Default strategy on a grid of at most :attr:`COMPLETE_CELLS` cells: check every
        cell still unknown, in a few large batches (SpeedUp applied between them), then
        segment once. On such a grid a proof checks most cells anyway, and large
        batches keep both cores busy without the loop's bookkeeping; the verdict is the
        complete bitmap's."""
        t0 = time.perf_counter()
        batch = 1 << 14
        state = self.bitmap.state.reshape(-1)
        while True:
            flat = np.flatnonzero(state == UNKNOWN)
            if flat.size == 0:
                break
            res.iterations += 1
            for lo in range(0, flat.size, batch):
                if time.perf_counter() >= deadline or (stop is not None and stop()):
                    res.sampling_time_s += time.perf_counter() - t0
                    return finish(Verdict.UNKNOWN, "stopped before a verdict" if stop is not None and stop() else
                                  f"time budget of {self.options.timeout:g} s ran out before a verdict")
                part = flat[lo:lo + batch]
                self.sampler.check_cells(part[state[part] == UNKNOWN], notify=False)
        res.sampling_time_s += time.perf_counter() - t0
        if np.any(state == UNKNOWN):  # pragma: no cover - the loop above leaves none
            raise RuntimeError("internal error: a cell was left unchecked by the complete check")
        t1 = time.perf_counter()
        connected = self.connected(full=True)
        res.segmentation_time_s += time.perf_counter() - t1
        if not connected:
            return finish(Verdict.INFEASIBLE, "every cell checked: start and goal lie in different free components")
        self._witness(res, state.reshape(self.grid.shape) == FREE)
        return finish(Verdict.FEASIBLE, "every cell is known and a path of free cells joins start and goal")

    def _random_samples(self) -> int:
        """C-obstacle samples an iteration draws (Algorithm 2's ``ns``): all of them for the
        paper strategy, :attr:`RANDOM_SHARE` of them for the default strategy, whose
        floods and tracers choose most cells (random samples seed them and find SpeedUp
        boxes)."""
        if self.floods is None:
            return self.options.ns
        return max(1, int(self.options.ns * self.RANDOM_SHARE))

    def _closures(self) -> int:
        """Surface pieces closed plus sheet waves ended: moments a separation may be complete."""
        return self.tracer.closed_pieces + (self.sheet.waves if self.sheet is not None else 0)

    def _on_checked(self, flat: np.ndarray) -> None:
        self.tracer.notify(flat)
        if self.sheet is not None and self.sheet.front_size == 0:
            # one wave at a time, from one seed: seeds on the traced surface's edge
            # (most of what the floods and the tracer find) make runs that cannot meet
            self.sheet.seed(flat, limit=1)

    def _grow(self, budget: int, should_stop: Callable[[], bool]) -> None:
        """Default strategy: grow the two floods and the surface tracer by ``2 budget`` checks.

        The share of each is inversely proportional to the square of the size of its
        open front (a flood's frontier, the tracer's queue, the sheet's active lines;
        :attr:`SHARE_EXPONENT`): a flood in a pocket keeps a small frontier and gets
        most of the checks, while on a scene like ``wall4``, where both sides are huge,
        the sheet tracer does. Squaring the sizes sharpens the choice: with plain
        inverse sizes the two floods of ``wall4`` took a quarter of all checks. Shares
        depend on counts only, so a seed always gives the same run.
        """
        floods, tracer = self.floods, self.tracer
        fronts = [floods.start, floods.goal]
        # a closed flood, an idle tracer or sheet tracer has nothing to do: no share
        sizes = [f.front_size if not f.closed else 0 for f in fronts] + [tracer.front_size] + (
            [self.sheet.front_size] if self.sheet is not None else [])
        weights = np.array([0.0 if n <= 0 else (1.0 + n) ** -self.SHARE_EXPONENT for n in sizes])
        if weights.sum() == 0:
            return
        weights /= weights.sum()
        shares = np.maximum((2 * budget * weights).astype(np.int64), 1)
        for flood, share in zip(fronts, shares[:2]):
            if not flood.closed and not floods.met and share > 0:
                flood.step(self.bitmap, self.sampler.check_cells, int(share), should_stop)
                floods.met = floods.met or flood.met
        quiet = lambda flat: self.sampler.check_cells(flat, notify=False)  # noqa: E731
        if not (floods.met or floods.separated):
            tracer.step(quiet, int(shares[2]), should_stop)
            if self.sheet is not None:
                self.sheet.step(quiet, int(shares[3]), should_stop)

    def _witness(self, res: Result, free: np.ndarray | None = None) -> None:
        try:
            self.grid.check_fits(Bitmap.BYTES_PER_CELL + 17, what="witness path search")
        except GridTooLargeError as exc:
            log.warning("feasible, but no witness path: %s", exc)
            return
        if free is None:
            free = self._passable()
        else:
            free[self.start_cell] = free[self.goal_cell] = True
        cells = grid_path(free, self.grid.wraps, self.start_cell, self.goal_cell)
        res.path = np.vstack([self.start, self.grid.centres(cells[1:-1]), self.goal])
        res.path_verified = not bool(self.checker.in_collision(self.grid.densify(res.path)).any())
