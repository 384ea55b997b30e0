"""nopath's default strategy (its tuning, :class:`DefaultTuning`, is in :mod:`nopath.proof.options`).

Before Algorithm 1's loop it sweeps the small first-``k``-joints grids (SpeedUp on
each of their cells, :meth:`DefaultStrategy.prepare`) and checks grids of at most
:attr:`DefaultTuning.complete_cells` cells in full. In the loop it draws a share of
the paper's ``ns`` random samples (:attr:`DefaultTuning.random_share`), lets lazy
floods from start and goal (:mod:`nopath.proof.flood`), a surface tracer and a sheet
tracer (:mod:`nopath.proof.surface`) choose most cells, checks the first-``k``-joints
bitmaps every iteration and the full bitmap on a budget schedule, with the
run-length union-find (:class:`~nopath.proof.segmentation.RunSegmenter`).
"""

from __future__ import annotations

import logging
import math
import time
from typing import TYPE_CHECKING, Callable

import numpy as np

from nopath.cspace.bitmap import FREE, UNKNOWN
from nopath.proof.flood import FloodPair
from nopath.proof.options import STRATEGIES, DefaultTuning
from nopath.proof.sampling import SampleStats
from nopath.proof.segmentation import RunSegmenter, grid_distances
from nopath.proof.strategies.base import RunState, Strategy
from nopath.proof.sheet import SheetTracer
from nopath.proof.surface import SurfaceTracer
from nopath.verdict import Result, Verdict

if TYPE_CHECKING:  # pragma: no cover - type hints only
    from nopath.proof.detector import Detector

__all__ = ["DefaultStrategy", "DefaultTuning"]

log = logging.getLogger(__name__)

#: Cells per batch of the complete check of a small grid.
_COMPLETE_BATCH = 1 << 14
#: Seconds per cell of a full segmentation before one was measured (20 ns: a 36^5 grid in 1.2 s
#: on a loaded 2-core machine).
SEGMENT_S_PER_CELL = 20e-9
#: The full segmentation reserved for the end of the budget starts this long before it could
#: end exactly at the deadline (s): room for the iteration that runs meanwhile.
CLOSING_MARGIN_S = 0.1
#: Longest expected full segmentation still run once the deadline has passed (s).
END_SEGMENT_S = 0.2


class DefaultStrategy(Strategy):
    """Prefix sweep, complete check of small grids, floods, surface and sheet tracers, a
    budget schedule for the full segmentation and first-``k``-joints bitmaps.

    Attributes:
        tuning: The :class:`DefaultTuning` of the detector's options.
        floods: The floods from the start and goal cells.
        tracer: The surface tracer.
        sheet: The sheet tracer, or ``None`` for a 1-joint grid or one with more than
            :attr:`DefaultTuning.max_sheet_lines` lines.
        separated_at: The first-``k``-joints level that proved infeasibility, if any.
    """

    name = "default"
    description = STRATEGIES[name]
    #: The floods' bytes plus one byte each for the surface and the sheet tracers' marks
    #: and one for the union-find's scratch.
    BYTES_PER_CELL = 1 + FloodPair.BYTES_PER_CELL + SurfaceTracer.BYTES_PER_CELL + SheetTracer.BYTES_PER_CELL
    remember = True

    def __init__(self, detector: Detector):
        super().__init__(detector)
        grid = detector.grid
        self.tuning: DefaultTuning = detector.options.tuning
        self._segmenter = RunSegmenter(grid.shape, grid.wraps)
        self.floods = FloodPair(grid, int(grid.ravel(np.array([detector.start_cell]))[0]),
                                int(grid.ravel(np.array([detector.goal_cell]))[0]))
        self.tracer = SurfaceTracer(grid, detector.bitmap)
        if grid.size > self.tuning.full_segment_cells:
            # on a big grid, SpeedUp boxes other than link-prefix ones (strided across
            # the state array) wait until a full segmentation needs them
            detector.bitmap.defer_cells = 0
        self.sheet = (SheetTracer(grid, detector.bitmap)
                      if 1 < grid.ndim and grid.size // grid.shape[-1] <= self.tuning.max_sheet_lines else None)
        detector.sampler.on_checked = self._on_checked
        self._prefix_segmenters = [RunSegmenter(grid.shape[:k], grid.wraps[:k]) for k in range(1, grid.ndim)]
        self.separated_at: int | None = None
        self._reset_schedule()

    def _reset_schedule(self) -> None:
        opts = self.det.options
        self._budget = opts.ns * (1 + opts.d)  # checks per flood and for the tracer, this iteration
        self._checks_at_full = 0  # collision checks when the full bitmap was last segmented
        self._closed_seen = 0
        self._closing_done = False  # the full segmentation reserved for the budget's end has run
        self._segment_s_per_cell: float | None = None  # measured by the last full segmentation

    def _full_segment_s(self) -> float:
        """Expected seconds of a full segmentation of this grid (measured, or a prior)."""
        per_cell = self._segment_s_per_cell if self._segment_s_per_cell is not None else SEGMENT_S_PER_CELL
        return per_cell * self.det.grid.size

    @property
    def _big(self) -> bool:
        return self.det.grid.size > self.tuning.full_segment_cells

    # -- before the loop ----------------------------------------------------------------------
    def prepare(self, run: RunState) -> Result | None:
        """The prefix sweep (:meth:`sweep_prefixes`) and the first-``k``-joints bitmaps'
        verdict, the start and goal cells, then the complete check of a small grid
        (:meth:`complete`)."""
        self._reset_schedule()
        self.sweep_prefixes()
        if not self.connected(full=False):
            run.res.sampling_time_s = time.perf_counter() - run.t0
            k = self.separated_at
            joints = "joint 1" if k == 1 else f"joints 1-{k}"
            return self.det.finish(run, Verdict.INFEASIBLE,
                                   f"the bitmap of {joints} alone separates start and goal (every cell of it "
                                   f"checked with the links {'that joint moves' if k == 1 else 'those joints move'})")
        self.det.check_end_cells(run)
        if self.det.grid.size <= self.tuning.complete_cells:
            return self.complete(run)
        self.guide_floods()
        return None

    def guide_floods(self) -> None:
        """Order the floods by shortest-path distances on a first-``k``-joints bitmap
        (:meth:`~nopath.proof.flood.LazyFlood.guide`), the deepest one of at most
        :attr:`DefaultTuning.guide_cells` cells, when some cell of it is known blocked
        (else its distances are the Chebyshev distances the floods use anyway).

        After the prefix sweep those bitmaps hold every collision of the first links:
        a post beside the base that blocks joint 1's short way round (``longway4``)
        sends both floods the long way from the start, instead of filling the dead end
        next to the post first.
        """
        det, grid = self.det, self.det.grid
        levels = [k for k in range(1, grid.ndim) if int(np.prod(grid.shape[:k])) <= self.tuning.guide_cells]
        if not levels:
            return
        k = levels[-1]
        free = det.bitmap.prefix_passable(k)
        if free.all():
            return
        s, g = det.start_cell[:k], det.goal_cell[:k]
        free[s] = free[g] = True
        self.floods.start.guide(grid_distances(free, grid.wraps[:k], g))
        self.floods.goal.guide(grid_distances(free, grid.wraps[:k], s))
        log.debug("floods guided by the first-%d-joints bitmap's distances", k)

    def sweep_prefixes(self) -> None:
        """SpeedUp on every cell of the small first-``k``-joints grids.

        For ``k = 1, 2, ...`` while ``N_1 ... N_k`` is at most
        :attr:`DefaultTuning.prefix_sweep_cells` or the square root of the grid's cells
        (so the sweep never costs more than a vanishing share of the grid: 144^2 cells
        of a 144^4 grid), each cell of the first-``k``-joints grid that is not yet known
        blocked is checked with only the groups whose axes lie among the first ``k``
        joints (the first links, their self-collisions). A hit blocks every cell below
        it, whatever the other joints do, exactly as SpeedUp (Algorithm 3) does for a
        random sample. When an early link causes the infeasibility, the
        first-``k``-joints bitmap then separates start and goal at ``N^k`` cheap checks:
        the quotient-space idea of :mod:`nopath.quotient`, applied to the small ``k`` of
        every grid.
        """
        det, grid = self.det, self.det.grid
        groups = det.checker.groups
        sweep = self.tuning.prefix_sweep_cells
        limit = max(sweep, math.isqrt(grid.size)) if sweep > 0 else 0
        for k in range(1, grid.ndim):
            size = int(np.prod(grid.shape[:k]))
            if size > limit:
                break
            sel = [gi for gi, g in enumerate(groups) if g.axes and g.axes[-1] < k]
            if not sel:
                continue
            heads = np.flatnonzero(~det.bitmap.prefix[k - 1].reshape(-1))
            if heads.size == 0:
                continue
            cells = np.tile(np.asarray(det.start_cell, dtype=np.int64), (heads.size, 1))
            cells[:, :k] = np.stack(np.unravel_index(heads, grid.shape[:k]), axis=1)
            hit = det.checker.first_hits_cells(grid, cells, sel) >= 0
            det.bitmap.block_prefix_cells(k, heads[hit], write_state=not self._big)
            log.debug("prefix sweep, first %d joints: %d of %d cells blocked", k, int(hit.sum()), heads.size)

    def complete(self, run: RunState) -> Result:
        """Check every cell still unknown, in a few large batches (SpeedUp applied between
        them), then segment once: the grid has at most :attr:`DefaultTuning.complete_cells`
        cells. On such a grid a proof checks most cells anyway, and large batches keep
        both cores busy without the loop's bookkeeping; the verdict is the complete bitmap's."""
        det, res = self.det, run.res
        t0 = time.perf_counter()
        stopped = self._check_all_unknown(run)
        res.sampling_time_s += time.perf_counter() - t0
        if stopped is not None:
            return det.finish(run, Verdict.UNKNOWN, stopped)
        state = det.bitmap.state.reshape(-1)
        if np.any(state == UNKNOWN):  # pragma: no cover - the loop above leaves none
            raise RuntimeError("internal error: a cell was left unchecked by the complete check")
        t1 = time.perf_counter()
        connected = det.connected(full=True)
        res.segmentation_time_s += time.perf_counter() - t1
        if not connected:
            return det.finish(run, Verdict.INFEASIBLE,
                              "every cell checked: start and goal lie in different free components")
        res.collision_checks = det.checker.checks - run.checks0
        if det.BUILDS_WITNESS:  # the mask of a 6-D level is gigabytes: not built for a level with no witness
            det.witness(res, state.reshape(det.grid.shape) == FREE, should_stop=run.should_stop,
                       deadline=run.deadline)
        return det.finish(run, Verdict.FEASIBLE, "every cell is known and a path of free cells joins start and goal")

    def _check_all_unknown(self, run: RunState) -> str | None:
        """Check unknown cells in batches until none is left; the reason to stop when the
        budget ran out or a stop was requested first, else ``None``."""
        state = self.det.bitmap.state.reshape(-1)
        stop = run.stop
        while True:
            flat = np.flatnonzero(state == UNKNOWN)
            if flat.size == 0:
                return None
            run.res.iterations += 1
            for lo in range(0, flat.size, _COMPLETE_BATCH):
                if time.perf_counter() >= run.deadline or (stop is not None and stop()):
                    return "stopped before a verdict" if stop is not None and stop() else run.out_of_time()
                part = flat[lo:lo + _COMPLETE_BATCH]
                self.det.sampler.check_cells(part[state[part] == UNKNOWN], notify=False)

    # -- the loop -----------------------------------------------------------------------------
    def random_samples(self) -> int:
        """:attr:`DefaultTuning.random_share` of ``ns`` (at least one): the floods and
        tracers choose most cells; random samples seed them and find SpeedUp boxes."""
        return max(1, int(self.det.options.ns * self.tuning.random_share))

    def grow(self, run: RunState, stats: SampleStats) -> None:
        """Grow the floods and tracers by the iteration's budget (:meth:`grow_fronts`);
        after :attr:`DefaultTuning.steady_iterations` the budget grows."""
        if stats.stopped:
            return
        self.grow_fronts(self._budget, run.should_stop)
        if run.res.iterations >= self.tuning.steady_iterations:
            self._budget = min(int(self._budget * self.tuning.budget_growth), self.tuning.max_budget)

    def grow_fronts(self, budget: int, should_stop: Callable[[], bool]) -> None:
        """Grow the two floods and the surface and sheet tracers by ``2 budget`` checks.

        The share of each is inversely proportional to the square of the size of its
        open front (a flood's frontier, the tracer's queue, the sheet's active lines;
        :attr:`DefaultTuning.share_exponent`): a flood in a pocket keeps a small frontier
        and gets most of the checks, while on a scene like ``wall4``, where both sides
        are huge, the sheet tracer does. Squaring the sizes sharpens the choice: with
        plain inverse sizes the two floods of ``wall4`` took a quarter of all checks.
        Shares depend on counts only, so a seed always gives the same run.
        """
        shares = self._shares(budget)
        if shares is None:
            return
        floods, check = self.floods, self.det.sampler.check_cells
        for flood, share in zip((floods.start, floods.goal), shares[:2]):
            if not flood.closed and not floods.met and share > 0:
                flood.step(self.det.bitmap, check, int(share), should_stop)
                floods.met = floods.met or flood.met
        quiet = lambda flat: check(flat, notify=False)  # noqa: E731
        if not (floods.met or floods.separated):
            self.tracer.step(quiet, int(shares[2]), should_stop)
            if self.sheet is not None:
                self.sheet.step(quiet, int(shares[3]), should_stop)

    def _shares(self, budget: int) -> np.ndarray | None:
        """Checks for the start flood, the goal flood, the tracer and the sheet tracer;
        ``None`` when none of them has anything to do."""
        floods = self.floods
        # a closed flood, an idle tracer or sheet tracer has nothing to do: no share
        sizes = [f.front_size if not f.closed else 0 for f in (floods.start, floods.goal)] + [
            self.tracer.front_size] + ([self.sheet.front_size] if self.sheet is not None else [])
        weights = np.array([0.0 if n <= 0 else (1.0 + n) ** -self.tuning.share_exponent for n in sizes])
        if weights.sum() == 0:
            return None
        weights /= weights.sum()
        shares: np.ndarray = np.maximum((2 * budget * weights).astype(np.int64), 1)
        return shares

    def decided(self, run: RunState) -> Result | None:
        """``feasible`` when the floods met, ``infeasible`` when one of them closed alone."""
        det, floods = self.det, self.floods
        if floods.met:
            run.res.collision_checks = det.checker.checks - run.checks0
            if det.BUILDS_WITNESS:  # the mask of a 6-D level is gigabytes: not built for a level with no witness
                det.witness(run.res, det.bitmap.state == FREE, should_stop=run.should_stop, deadline=run.deadline)
            return det.finish(run, Verdict.FEASIBLE,
                              "the floods from start and goal met: a path of cells checked free joins them")
        if floods.separated:
            side = "start" if floods.start.closed else "goal"
            return det.finish(run, Verdict.INFEASIBLE,
                              f"the {side}'s free component is closed (every neighbour of it is blocked) "
                              f"and does not hold the {'goal' if side == 'start' else 'start'}")
        return None

    def schedule(self, run: RunState, stats: SampleStats) -> tuple[bool, bool]:
        """During the first :attr:`DefaultTuning.steady_iterations` of a grid of at most
        :attr:`DefaultTuning.schedule_cells` cells, or once every cell is known: segment
        the full bitmap. After them, only when a traced surface or sheet closed, or when
        the checks doubled since the last time: at most ``log2(checks)`` full
        segmentations; on a grid above :attr:`DefaultTuning.full_segment_cells` cells
        only after a grid-sized share of checks, and a run ending there gives up."""
        det, opts, tuning = self.det, self.det.options, self.tuning
        checks = det.checker.checks - run.checks0
        full, give_up = True, False
        if det.bitmap.unknown > 0 and (run.res.iterations > tuning.steady_iterations
                                       or det.grid.size > tuning.schedule_cells):
            big = self._big
            gap = checks - self._checks_at_full
            min_gap = max(opts.ns * (1 + opts.d), det.grid.size // 4096)
            closed = self._closures() > self._closed_seen and gap >= min_gap
            now = time.perf_counter()
            ending = stats.stopped or stats.timed_out or now >= run.deadline
            # a full segmentation must not overrun the budget: a periodic one runs only if it
            # can end by the deadline, the last one before the deadline starts while it can
            # still end by it (or within END_SEGMENT_S of it: a run that reaches that moment
            # later, or whose budget is shorter than one segmentation, skips it), and one after
            # the deadline runs only if it takes a moment (else the run answers unknown)
            expected = self._full_segment_s()
            closing = (not ending and not big and not self._closing_done
                       and run.deadline - expected - CLOSING_MARGIN_S <= now <= run.deadline - expected + END_SEGMENT_S)
            self._closing_done |= closing
            periodic = closed or (checks >= 2 * self._checks_at_full and gap >= (min_gap if big else 0))
            fits = not ending and now + expected <= run.deadline
            full = (periodic and fits) or closing or (ending and not big and expected <= END_SEGMENT_S)
            give_up = ending and (big or not full)
        if full:
            self._checks_at_full = checks
            self._closed_seen = self._closures()
        return full, give_up

    def _closures(self) -> int:
        """Surface pieces closed plus sheet waves ended: moments a separation may be complete."""
        return self.tracer.closed_pieces + (self.sheet.waves if self.sheet is not None else 0)

    def _on_checked(self, flat: np.ndarray) -> None:
        self.tracer.notify(flat)
        if self.sheet is not None and self.sheet.front_size == 0:
            # one wave at a time, from one seed: seeds on the traced surface's edge
            # (most of what the floods and the tracer find) make runs that cannot meet
            self.sheet.seed(flat, limit=1)

    # -- connectivity -------------------------------------------------------------------------
    def connected(self, full: bool = True) -> bool:
        """SegmentCB + SegmentCheck, first on the bitmaps of the first ``k`` joints
        (:meth:`~nopath.cspace.bitmap.Bitmap.prefix_passable`), smallest first: they are
        ``N^(n-k)`` times smaller, and a separation there is a separation here.

        Args:
            full: Also segment the full bitmap. With ``False`` only the
                first-``k``-joints bitmaps are segmented, and ``True`` means "not
                shown separated yet".
        """
        if not self._prefixes_connected():
            return False
        if not full:
            return True
        det = self.det
        t0 = time.perf_counter()
        det.bitmap.materialise()
        # reads the state directly (start and goal passable): no boolean mask of the grid's size
        joined = self._segmenter.connected_state(det.bitmap.state, det.start_cell, det.goal_cell)
        self._segment_s_per_cell = (time.perf_counter() - t0) / det.grid.size
        return joined

    def _prefixes_connected(self) -> bool:
        det = self.det
        for k in range(1, det.grid.ndim):
            if not det.bitmap.prefix[k - 1].any():
                continue
            free = det.bitmap.prefix_passable(k)
            s, g = det.start_cell[:k], det.goal_cell[:k]
            free[s] = free[g] = True
            if not self._prefix_segmenters[k - 1].connected(free, s, g):
                self.separated_at = k
                return False
        return True

    def finish(self) -> None:
        """Write deferred SpeedUp boxes into the state, unless the grid is above
        :attr:`DefaultTuning.full_segment_cells` cells (then they stay aside, logged)."""
        det = self.det
        if not self._big:
            det.bitmap.materialise()  # state == BLOCKED holds every known blocked cell
        elif det.bitmap.deferred:
            log.info("%d SpeedUp boxes strided across the whole %s bitmap were not written into "
                     "its state (their cells stay UNKNOWN, which is always sound)",
                     det.bitmap.deferred, "x".join(map(str, det.grid.shape)))
