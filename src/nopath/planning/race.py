"""Plan and prove at once: RRT-Connect against Algorithm 1 (paper, Algorithm 6).

:func:`race` runs OMPL's RRT-Connect in this process and the infeasibility detector
in a :class:`~nopath.planning.worker.DetectorWorker` process, concurrently, and returns the
first decisive answer:

* a path from RRT-Connect, accepted only after it is re-checked collision-free every
  half cell (the motion-validator resolution), or
* the detector's ``infeasible`` verdict, or its ``feasible`` grid witness when that
  path passes the same check.

RRT-Connect checks each motion in one call (a sphere-cover pre-check, then the exact
geometry where it flags: :class:`~nopath.planning.motion_validator.BatchMotionValidator`),
with a range of a fifth of the mean joint range (:func:`rrt_range`), and its collision
checks feed the detector: the first state of a motion found in collision (and each
single state found so) sends its cell to the worker, which checks that cell's centre
ahead of random samples. RRT-Connect stops within about a millisecond once the
detector answers (its termination condition polls a pipe). Once RRT-Connect wins, a
worker the race started itself is ended at once; a worker given to it (the oracle's)
stops between two batches of checks (about 40 ms), and is killed if it has not stopped
within 100 ms. Every process and shared-memory block is released on every exit path.

**Head start.** A new worker process takes seconds to start (the fork server imports
nopath and loads the numba kernels, then the worker rebuilds the scene), while many
proofs take a fraction of a second. So a race that starts its own worker first runs
the detector in this process for :data:`HEAD_FIRST_SLICE` s, and starts the worker
only if that did not decide (on 2 cores, the server's start-up would otherwise slow
this process down). A race given a worker that is not ready yet does the same on the
shared bitmap. Until the worker says it is ready, RRT-Connect then runs alone here;
only then is the query sent to the worker (so the bitmap never has two writers), and
RRT-Connect goes on (OMPL's RRT-Connect keeps its two trees across ``solve()`` calls,
so none of its planning is lost). The worker continues from every cell this process
checked. Robots run with the quotient ladder (no full-grid bitmap) get no head start.
More detector slices in this process while the worker starts were tried and dropped:
the detector stops only between batches of checks, so short slices overran and took
RRT-Connect's time on feasible problems.

**Failures.** A worker that refuses the query (a :class:`~nopath.exceptions.NopathError`)
makes :func:`race` raise it; one whose code raised an unexpected exception makes it
raise :class:`~nopath.planning.worker.WorkerError` with a one-line summary; one that
died (killed, out of memory) ends the race at once with ``unknown`` and the reason.
RRT-Connect's termination condition notices each of these within about a millisecond.
"""

from __future__ import annotations

import dataclasses
import logging
import time
import weakref
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from nopath.cspace.bitmap import UNKNOWN
from nopath.cspace.grid import Grid
from nopath.levels import uses_ladder
from nopath.model.scene import Scene
from nopath.planning.ompl_log import quiet_ompl
from nopath.planning.ompl_space import JointSpace
from nopath.planning.sphere_cover import SphereCover, sphere_cover
from nopath.planning.worker import DetectorWorker, WorkerError, check_bitmap_fits, is_decisive
from nopath.model.collision import LinkwiseChecker
from nopath.proof.options import Options
from nopath.proof.ends import check_ends
from nopath.verdict import Result, Verdict

__all__ = ["NOPATH", "RANGE_FRACTION", "RRT", "RaceResult", "race", "rrt_connect", "rrt_range"]

log = logging.getLogger(__name__)

#: RRT-Connect's range (its longest step) as a fraction of the mean joint range; see :func:`rrt_range`.
RANGE_FRACTION = 0.2

#: Longest time limit handed to OMPL's timer (s); longer ones (``inf`` too) are clamped.
OMPL_MAX_TIME = 1e9

#: Winners of a race.
RRT, NOPATH = "rrt_connect", "nopath"

#: Seconds the race waits for the detector's answer beyond the time limit.
ANSWER_SLACK = 0.5
#: Seconds the losing detector gets to stop before its process is restarted.
STOP_GRACE = 0.1
#: Head start (see the module docstring): the detector's budget in this process before the
#: worker process starts (s; it stops at the first batch of checks past it).
HEAD_FIRST_SLICE = 0.3


@dataclass
class RaceResult:
    """Outcome of a race.

    Attributes:
        verdict: The :class:`~nopath.verdict.Verdict`.
        winner: ``"rrt_connect"``, ``"nopath"`` or ``None`` (nobody decided in time).
        time_s: Wall time to the answer (s).
        path: Configurations (rad / m) of the winning path, when feasible.
        detector: The detector's result, when it answered (or was stopped in time).
        rrt_status: RRT-Connect's final status name.
        rrt_time_s: Time RRT-Connect ran (s).
        hints: Colliding RRT-Connect states whose cells were sent to the detector.
        stop_latency_s: Time from the winner's answer until the other side stopped (s).
        reason: Why the race ended so, in words (the winner's proof, the time limit, a
            failed detector process, ...).
        head_start_s: Time before the worker took the query (s): the detector in this process,
            then RRT-Connect alone while the worker started.
        rrt_seed: The seed OMPL's RRT-Connect ran with (``None``: OMPL's own).
    """

    verdict: Verdict
    winner: str | None
    time_s: float
    path: np.ndarray | None = field(default=None, repr=False)
    detector: Result | None = None
    rrt_status: str = ""
    rrt_time_s: float = 0.0
    hints: int = 0
    stop_latency_s: float = 0.0
    reason: str = ""
    head_start_s: float = 0.0
    rrt_seed: int | None = None

    def __post_init__(self) -> None:
        self.verdict = Verdict(self.verdict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the ``--json`` contract of ``nopath solve``); the detector's path is left out."""
        return {
            "verdict": self.verdict.value,
            "winner": self.winner,
            "time_s": self.time_s,
            "rrt_status": self.rrt_status,
            "rrt_time_s": self.rrt_time_s,
            "hints": self.hints,
            "stop_latency_s": self.stop_latency_s,
            "reason": self.reason,
            "head_start_s": self.head_start_s,
            "rrt_seed": self.rrt_seed,
            "path": None if self.path is None else np.asarray(self.path).tolist(),
            "detector": None if self.detector is None else {k: v for k, v in self.detector.to_dict().items() if k != "path"},
        }


def _seed_ompl(seed: int) -> None:
    """Seed the next RRT-Connect run: every random generator OMPL creates from now on (a run
    makes new ones: its planner's and its samplers') draws from ``seed`` (OMPL gets
    ``seed + 1``: it refuses 0).

    OMPL's seed is global to the process, and OMPL logs an error when it is set again after
    sampling has started, because generators made before keep their streams. No run shares
    one with another, so each run is reproducible from its own seed; the message is muted.
    """
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed) + 1)
    finally:
        quiet_ompl()


#: Sphere covers already built, per checker (building one takes a few tenths of a second).
_COVERS: "weakref.WeakKeyDictionary[LinkwiseChecker, SphereCover | None]" = weakref.WeakKeyDictionary()


def _cover(checker: LinkwiseChecker) -> SphereCover | None:
    """The checker's sphere cover (built once per checker), or ``None`` for a robot without one."""
    if checker not in _COVERS:
        _COVERS[checker] = sphere_cover(checker)
    return _COVERS[checker]


def rrt_range(grid: Grid) -> float:
    """RRT-Connect's range (its longest step, in OMPL's distance: the sum over the joints, rad / m):
    :data:`RANGE_FRACTION` of the mean joint range.

    OMPL's default is the same fraction of the space's extent, which on a compound space
    is the *sum* of the joints' ranges: a step of up to 1 rad on every joint of a 7-DOF
    arm, which in clutter nearly always collides. On the MotionBenchMaker Panda cages
    this range makes RRT-Connect several times faster (``nopath bench --suite rrt``).
    """
    return float(RANGE_FRACTION * np.mean(np.asarray(grid.upper) - np.asarray(grid.lower)))


def _verified(joint_space: JointSpace, checker: LinkwiseChecker, configs: np.ndarray) -> bool:
    """Whether a path is collision-free at every half cell along it."""
    return not checker.in_collision(joint_space.densify(configs)).any()


def _termination(time_limit: float, stop: Callable[[], bool] | None) -> ob.PlannerTerminationCondition:
    """``time_limit`` (s), or ``stop`` returning true, whichever comes first.

    OMPL's timer takes a finite duration: a limit above :data:`OMPL_MAX_TIME` (or
    ``inf``) is clamped to it, about 31 years.
    """
    ptc = ob.timedPlannerTerminationCondition(min(max(0.0, float(time_limit)), OMPL_MAX_TIME))
    if stop is not None:
        ptc = ob.plannerOrTerminationCondition(ptc, ob.PlannerTerminationCondition(stop))
    return ptc


class _RRTConnect:
    """OMPL's RRT-Connect on one query, run in slices: its trees grow on across :meth:`solve` calls.

    Its range is :func:`rrt_range` (``range_rad``: another; ``0``: OMPL's default).
    With ``batch_motions`` (the default), motions are checked by a
    :class:`~nopath.planning.motion_validator.BatchMotionValidator` (one call per motion,
    a sphere-cover pre-check, the exact check on what it flags) when the robot has a
    sphere cover; otherwise by OMPL's validator, one Python callback per state.

    Attributes:
        status: The latest status name (``EXACT_SOLUTION`` only with a checked :attr:`path`;
            ``INVALID_PATH`` when its path failed the half-cell check, after which it stops).
        path: The path, re-checked every half cell, or ``None``.
        elapsed: Seconds spent in OMPL's ``solve`` so far.
    """

    def __init__(self, scene: Scene, grid: Grid, checker: LinkwiseChecker, start: np.ndarray, goal: np.ndarray,
                 on_collision: Callable[[int], None] | None, seed: int | None, batch_motions: bool = True,
                 range_rad: float | None = None):
        quiet_ompl()
        if seed is not None:
            _seed_ompl(seed)
        self.checker = checker
        self.joint_space = JointSpace(grid)
        cover = _cover(checker) if batch_motions else None
        self.si, self._validity = self.joint_space.space_information(checker, on_collision, cover)
        self.ss = self.joint_space.simple_setup(self.si, start, goal)
        planner = og.RRTConnect(self.si)
        step = rrt_range(grid) if range_rad is None else float(range_rad)
        if step > 0.0:
            planner.setRange(step)
        self.ss.setPlanner(planner)
        self.status = "TIMEOUT"
        self.path: np.ndarray | None = None
        self.elapsed = 0.0

    def report_collisions(self, on_collision: Callable[[int], None] | None) -> None:
        """Call ``on_collision`` with the flat cell of every colliding state from now on."""
        self._validity.on_collision = on_collision  # not a method of self: no reference cycle through OMPL

    @property
    def finished(self) -> bool:
        """Whether more slices are pointless (a path, or a path that failed its check)."""
        return self.path is not None or self.status == "INVALID_PATH"

    def solve(self, time_limit: float, stop: Callable[[], bool] | None = None) -> bool:
        """Plan on for up to ``time_limit`` s (or until ``stop``); whether a checked path was found."""
        if self.finished:
            return self.path is not None
        ptc = _termination(time_limit, stop)
        t0 = time.perf_counter()
        status = self.ss.solve(ptc)
        self.elapsed += time.perf_counter() - t0
        self.status = status.getStatus().name
        if self.status == "EXACT_SOLUTION":
            path = self.joint_space.path_to_array(self.ss.getSolutionPath())
            if _verified(self.joint_space, self.checker, path):
                self.path = path
            else:
                log.warning("RRT-Connect's path collides between its motion checks; not accepted")
                self.status = "INVALID_PATH"
        return self.path is not None


def rrt_connect(scene: Scene, time_limit: float, *, grid: Grid | None = None, checker: LinkwiseChecker | None = None,
                goal: Sequence[float] | np.ndarray | None = None, start: Sequence[float] | np.ndarray | None = None,
                stop: Callable[[], bool] | None = None, on_collision: Callable[[int], None] | None = None,
                seed: int | None = None, batch_motions: bool = True) -> tuple[str, np.ndarray | None, float]:
    """RRT-Connect alone on a scene's query.

    Args:
        scene: The scene.
        time_limit: Time budget (s).
        grid: Grid that sets the state space's bounds and motion resolution.
        checker: Collision checker (default: a new one for the scene).
        start, goal: Override the scene's start and goal (rad / m).
        stop: Extra termination condition, polled by RRT-Connect.
        on_collision: Called with the flat cell index of every colliding state.
        seed: The run's random seed (the same seed gives the same run; ``None``: OMPL's own).
        batch_motions: Check motions in one call each, with the sphere-cover pre-check
            (:class:`_RRTConnect`); ``False``: OMPL's validator, one callback per state.

    Returns:
        ``(status name, path or None, seconds)``; a path only for ``EXACT_SOLUTION``,
        re-checked every half cell.
    """
    grid = grid or scene.grid()
    planner = _RRTConnect(scene, grid, checker or scene.checker(),
                          np.asarray(scene.start if start is None else start, dtype=float),
                          np.asarray(scene.goal if goal is None else goal, dtype=float), on_collision, seed,
                          batch_motions)
    planner.solve(time_limit, stop)
    return planner.status, planner.path, planner.elapsed


@dataclass
class _Query:
    """One race's fixed inputs."""

    scene: Scene
    grid: Grid
    checker: LinkwiseChecker
    start: np.ndarray
    goal: np.ndarray
    options: Options
    time_limit: float
    t0: float

    def left(self) -> float:
        """Seconds left of the time limit."""
        return self.time_limit - (time.perf_counter() - self.t0)


def _detector_slice(q: _Query, state: np.ndarray, timeout: float, hints: Callable[[], np.ndarray] | None = None,
                    stop: Callable[[], bool] | None = None) -> Result:
    """Algorithm 1 in this process on ``state`` for up to ``timeout`` s (or until ``stop``).

    The detector is imported here, not with this module: a race on the quotient ladder runs
    none in this process (its worker does), and does not load it.
    """
    from nopath.prove import prove_problem

    return prove_problem(q.scene.robot, q.scene.obstacles, q.grid, q.start, q.goal,
                         dataclasses.replace(q.options, timeout=timeout), ladder=False, checker=q.checker,
                         state=state, hints=hints, stop=stop)


def _head_start(q: _Query, worker: DetectorWorker, planner: _RRTConnect, first: bool) -> Result | None:
    """While the worker process starts (see the module docstring): with ``first``, a detector
    slice of :data:`HEAD_FIRST_SLICE` s here on the shared bitmap; then RRT-Connect alone
    until the worker is ready.

    Returns the detector's decisive result, or ``None`` (RRT-Connect may have found a path,
    the worker is ready, it failed, or time ran out).
    """
    assert worker.state is not None  # a full-grid worker
    if first:
        res = _detector_slice(q, worker.state, min(HEAD_FIRST_SLICE, max(0.0, q.left())), worker.hints.pop_all,
                              worker.ready)
        if is_decisive(res):
            return res
    if not worker.ready() and q.left() > 0.0:
        planner.solve(q.left(), stop=lambda: worker.ready() or worker.failure() is not None)
    return None


def _rrt_won(q: _Query, worker: DetectorWorker, planner: _RRTConnect, head_s: float, seed: int | None,
             own: bool) -> RaceResult:
    """RRT-Connect's path won: stop the detector (a worker of the race's own is ended at once:
    waiting for its query to stop, up to :data:`STOP_GRACE` s, would only delay the answer)."""
    t_answer = time.perf_counter()
    if own:
        worker.close()
        stopped = None
    else:
        stopped = worker.stop(grace=STOP_GRACE)
    return RaceResult(Verdict.FEASIBLE, RRT, t_answer - q.t0, planner.path, stopped, planner.status, planner.elapsed,
                      worker.hints_sent, time.perf_counter() - t_answer,
                      "RRT-Connect found a path, collision-free every half cell", head_s, seed)


def _undecided_reason(q: _Query, planner: _RRTConnect, res: Result | None) -> str:
    if res is not None and res.verdict == Verdict.FEASIBLE:
        why = "the detector's grid path failed the half-cell check"
    else:
        why = f"neither side decided within the {q.time_limit:g} s time limit"
        if res is not None and res.verdict == Verdict.UNKNOWN and res.reason:
            why += f" (the detector: {res.reason})"
    if planner.status == "INVALID_PATH":
        why += " (RRT-Connect's path failed the half-cell check)"
    return why


def _run(q: _Query, worker: DetectorWorker, planner: _RRTConnect, seed: int | None, head_s: float = 0.0,
         rrt_first: bool = False, own: bool = False) -> RaceResult:
    """The race proper: head start while the worker starts, submit, plan, then the first decisive answer
    (``own``: the worker is the race's, closed by it)."""
    planner.report_collisions(worker.push_hint)
    res = None
    if worker.state is not None and worker.quiet and not worker.ready():
        t_head = time.perf_counter()
        res = _head_start(q, worker, planner, first=not rrt_first)
        head_s += time.perf_counter() - t_head
        if res is not None:
            t_end = time.perf_counter()
            return RaceResult(res.verdict, NOPATH, t_end - q.t0, res.path, res, planner.status, planner.elapsed,
                              worker.hints_sent, 0.0, f"the detector (in this process, while its worker started): "
                              f"{res.reason}", head_s, seed)
        if planner.path is not None:
            return _rrt_won(q, worker, planner, head_s, seed, own)
    failure = worker.failure()
    submitted = failure is None and q.left() > 0.0
    if submitted:
        worker.submit(q.start, q.goal, q.left())
        planner.solve(q.left(), stop=worker.settled)
        if planner.path is not None:
            return _rrt_won(q, worker, planner, head_s, seed, own)
    t_answer = time.perf_counter()
    failure = worker.failure()
    if failure is None and not submitted:  # the time limit passed during the head start
        return RaceResult(Verdict.UNKNOWN, None, t_answer - q.t0, None, None, planner.status, planner.elapsed,
                          worker.hints_sent, 0.0, _undecided_reason(q, planner, None), head_s, seed)
    try:
        if failure is not None:
            raise failure
        res = worker.result(timeout=min(max(0.0, q.left()) + ANSWER_SLACK, OMPL_MAX_TIME))
    except TimeoutError:
        # the detector is still starting or working past the budget: the race is undecided
        log.info("the detector did not answer within the %.3g s time limit: unknown", q.time_limit)
        worker.stop(grace=STOP_GRACE)
        res = None
    except WorkerError as exc:
        if exc.crashed:
            raise
        log.warning("%s: the race is undecided", exc)
        return RaceResult(Verdict.UNKNOWN, None, time.perf_counter() - q.t0, None, None, planner.status,
                          planner.elapsed, worker.hints_sent, 0.0, str(exc), head_s, seed)
    t_end = time.perf_counter()
    if res is not None and is_decisive(res):
        return RaceResult(res.verdict, NOPATH, t_end - q.t0, res.path, res, planner.status, planner.elapsed,
                          worker.hints_sent, max(0.0, t_end - t_answer), f"the detector: {res.reason}", head_s,
                          seed)
    return RaceResult(Verdict.UNKNOWN, None, t_end - q.t0, None, res, planner.status, planner.elapsed,
                      worker.hints_sent, 0.0, _undecided_reason(q, planner, res), head_s, seed)


def _race_cold(q: _Query, seed: int | None) -> RaceResult:
    """A race with a worker of its own on the full grid: the first detector slice runs here
    before the worker process starts (see the module docstring)."""
    check_bitmap_fits(q.grid, q.options, extra=1)  # this process's bitmap until the worker's is made
    planner = _RRTConnect(q.scene, q.grid, q.checker, q.start, q.goal, None, seed)
    state = np.full(q.grid.shape, UNKNOWN, dtype=np.uint8)
    t_head = time.perf_counter()
    res = _detector_slice(q, state, min(HEAD_FIRST_SLICE, max(0.0, q.left())))
    head_s = time.perf_counter() - t_head
    if is_decisive(res) or q.left() <= 0.0:
        t_end = time.perf_counter()
        decided = is_decisive(res)
        return RaceResult(res.verdict if decided else Verdict.UNKNOWN, NOPATH if decided else None, t_end - q.t0,
                          res.path if decided else None, res, planner.status, planner.elapsed, 0, 0.0,
                          f"the detector (in this process, before its worker started): {res.reason}" if decided
                          else _undecided_reason(q, planner, res), head_s, seed)
    worker = DetectorWorker(q.scene, q.grid, q.options, state=state)
    del state
    try:
        return _run(q, worker, planner, seed, head_s, rrt_first=True, own=True)
    finally:
        worker.close()


def race(scene: Scene, time_limit: float, *, grid: Grid | None = None, options: Options = Options(),
         worker: DetectorWorker | None = None, start: Sequence[float] | np.ndarray | None = None,
         goal: Sequence[float] | np.ndarray | None = None, seed: int | None = None,
         checker: LinkwiseChecker | None = None) -> RaceResult:
    """Run RRT-Connect and Algorithm 1 concurrently; return the first decisive answer.

    Args:
        scene: The scene.
        time_limit: Time budget for both sides (s).
        grid: The bitmap grid (default: the scene's resolution).
        options: Algorithm 1 parameters for the detector.
        worker: A running worker to use (the oracle keeps one per scene); by default a
            new one is started and closed before returning.
        start, goal: Override the scene's start and goal (rad / m).
        seed: Seed of RRT-Connect's run (recorded as ``rrt_seed``; the detector uses ``options.seed``).
        checker: Collision checker for RRT-Connect (default: a new one for the scene).

    Returns:
        The :class:`RaceResult`; ``unknown`` with its ``reason`` when time ran out or the
        detector process died.

    Raises:
        ConfigurationError: Start or goal out of limits or in collision (before any
            process starts; see :func:`~nopath.proof.ends.check_ends`).
        NopathError: The detector refused the query.
        WorkerError: The detector process raised an unexpected exception (``crashed``).
    """
    grid = grid or scene.grid()
    start = np.asarray(scene.start if start is None else start, dtype=float)
    goal = np.asarray(scene.goal if goal is None else goal, dtype=float)
    own = worker is None
    ladder = uses_ladder(grid.ndim)
    if own and not ladder:  # the head start runs the detector here: load it before the clock starts
        from nopath.prove import prove_problem  # noqa: F401
    t0 = time.perf_counter()
    # With the ladder only RRT-Connect checks here (the detector runs in its worker): one
    # thread, as the worker has; a second one would take the worker's core.
    checker = checker or scene.checker(1 if ladder else None)
    check_ends(checker, grid, start, goal)  # bad input fails before any process starts
    q = _Query(scene, grid, checker, start, goal, options, float(time_limit), t0)
    if own and not ladder:
        return _race_cold(q, seed)
    if own:
        worker = DetectorWorker(scene, grid, options)
    assert worker is not None  # given, or started just above
    try:
        return _run(q, worker, _RRTConnect(scene, grid, checker, start, goal, None, seed), seed, own=own)
    except BaseException:
        if not own:
            worker.stop(grace=STOP_GRACE)
        raise
    finally:
        if own:
            worker.close()
