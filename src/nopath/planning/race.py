"""Plan and prove at once: RRT-Connect against Algorithm 1 (paper, Algorithm 6).

:func:`race` runs OMPL's RRT-Connect in this process and the infeasibility detector
in a :class:`~nopath.planning.worker.DetectorWorker` process, concurrently, and returns the
first decisive answer:

* a path from RRT-Connect, accepted only after it is re-checked collision-free every
  half cell (the motion-validator resolution), or
* the detector's ``infeasible`` verdict, or its ``feasible`` grid witness when that
  path passes the same check.

RRT-Connect's collision checks feed the detector: each state it finds in collision
sends its cell to the worker, which checks that cell's centre ahead of random
samples. RRT-Connect stops within about a millisecond once the detector answers
(its termination condition polls a pipe); the detector stops between two batches of
checks (about 40 ms) once RRT-Connect wins, and is killed if it has not stopped
within 100 ms. Every process and shared-memory block is released on every exit path.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from nopath.cspace.grid import Grid
from nopath.model.scene import Scene
from nopath.planning.ompl_planner import quiet_ompl
from nopath.planning.ompl_space import JointSpace
from nopath.planning.worker import DetectorWorker, is_decisive
from nopath.model.collision import LinkwiseChecker
from nopath.proof.detector import Options
from nopath.proof.ends import check_ends
from nopath.verdict import Result, Verdict

__all__ = ["NOPATH", "RRT", "RaceResult", "race", "rrt_connect"]

log = logging.getLogger(__name__)

#: Longest time limit handed to OMPL's timer (s); longer ones (``inf`` too) are clamped.
OMPL_MAX_TIME = 1e9

#: Winners of a race.
RRT, NOPATH = "rrt_connect", "nopath"

#: Seconds the race waits for the detector's answer beyond the time limit.
ANSWER_SLACK = 0.5
#: Seconds the losing detector gets to stop before its process is restarted.
STOP_GRACE = 0.1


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
            "path": None if self.path is None else np.asarray(self.path).tolist(),
            "detector": None if self.detector is None else {k: v for k, v in self.detector.to_dict().items() if k != "path"},
        }


_OMPL_SEEDED: list[int] = []


def _seed_ompl(seed: int) -> None:
    """OMPL's seed is global and may be set once per process, before any sampling."""
    if not _OMPL_SEEDED:
        from ompl import util as ou

        ou.RNG.setSeed(int(seed) + 1)
        _OMPL_SEEDED.append(int(seed))
    elif _OMPL_SEEDED[0] != int(seed):
        log.info("OMPL's seed was set to %d earlier in this process; it cannot change", _OMPL_SEEDED[0])


def _verified(joint_space: JointSpace, checker: LinkwiseChecker, configs: np.ndarray) -> bool:
    """Whether a path is collision-free at every half cell along it."""
    return not checker.in_collision(joint_space.densify(configs)).any()


def _termination(time_limit: float, stop: Callable[[], bool] | None) -> ob.PlannerTerminationCondition:
    """``time_limit`` (s), or ``stop`` returning true, whichever comes first.

    OMPL's timer takes a finite duration: a limit above :data:`OMPL_MAX_TIME` (or
    ``inf``) is clamped to it, about 31 years.
    """
    ptc = ob.timedPlannerTerminationCondition(min(float(time_limit), OMPL_MAX_TIME))
    if stop is not None:
        ptc = ob.plannerOrTerminationCondition(ptc, ob.PlannerTerminationCondition(stop))
    return ptc


def rrt_connect(scene: Scene, time_limit: float, *, grid: Grid | None = None, checker: LinkwiseChecker | None = None,
                goal: Sequence[float] | np.ndarray | None = None, start: Sequence[float] | np.ndarray | None = None,
                stop: Callable[[], bool] | None = None, on_collision: Callable[[int], None] | None = None,
                seed: int | None = None) -> tuple[str, np.ndarray | None, float]:
    """RRT-Connect alone on a scene's query.

    Args:
        scene: The scene.
        time_limit: Time budget (s).
        grid: Grid that sets the state space's bounds and motion resolution.
        checker: Collision checker (default: a new one for the scene).
        start, goal: Override the scene's start and goal (rad / m).
        stop: Extra termination condition, polled by RRT-Connect.
        on_collision: Called with the flat cell index of every colliding state.
        seed: OMPL's random seed. It is global to OMPL and only the first seed given in a
            process takes effect.

    Returns:
        ``(status name, path or None, seconds)``; a path only for ``EXACT_SOLUTION``,
        re-checked every half cell.
    """
    quiet_ompl()
    if seed is not None:
        _seed_ompl(seed)
    grid = grid or scene.grid()
    checker = checker or scene.checker()
    joint_space = JointSpace(grid)
    si, validity = joint_space.space_information(checker, on_collision)
    ss = joint_space.simple_setup(si, scene.start if start is None else start, scene.goal if goal is None else goal)
    ss.setPlanner(og.RRTConnect(si))
    ptc = _termination(time_limit, stop)
    t0 = time.perf_counter()
    status = ss.solve(ptc)
    elapsed = time.perf_counter() - t0
    name = status.getStatus().name
    path = None
    if name == "EXACT_SOLUTION":
        path = joint_space.path_to_array(ss.getSolutionPath())
        if not _verified(joint_space, checker, path):
            log.warning("RRT-Connect's path collides between its motion checks; not accepted")
            name, path = "INVALID_PATH", None
    del validity
    return name, path, elapsed


def _run(scene: Scene, time_limit: float, grid: Grid, checker: LinkwiseChecker, worker: DetectorWorker,
         start: np.ndarray, goal: np.ndarray, seed: int | None, t0: float) -> RaceResult:
    """The race proper, on a running worker: submit, plan, then take the first decisive answer."""
    worker.submit(start, goal, time_limit)
    status, path, rrt_time = rrt_connect(scene, time_limit, grid=grid, checker=checker, start=start, goal=goal,
                                         stop=worker.decided, on_collision=worker.push_hint, seed=seed)
    t_answer = time.perf_counter()
    if path is not None:
        stopped = worker.stop(grace=STOP_GRACE)
        latency = time.perf_counter() - t_answer
        return RaceResult(Verdict.FEASIBLE, RRT, t_answer - t0, path, stopped, status, rrt_time,
                          worker.hints_sent, latency)
    remaining = min(max(0.0, time_limit - (time.perf_counter() - t0)) + ANSWER_SLACK, OMPL_MAX_TIME)
    try:
        res: Result | None = worker.result(timeout=remaining)
    except TimeoutError:
        # the detector is still starting or working past the budget: the race is undecided
        log.info("the detector did not answer within the %.3g s time limit: unknown", time_limit)
        worker.stop(grace=STOP_GRACE)
        res = None
    t_end = time.perf_counter()
    if res is not None and is_decisive(res):
        return RaceResult(res.verdict, NOPATH, t_end - t0, res.path, res, status, rrt_time,
                          worker.hints_sent, max(0.0, t_end - t_answer))
    return RaceResult(Verdict.UNKNOWN, None, t_end - t0, None, res, status, rrt_time, worker.hints_sent, 0.0)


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
        seed: Seed for OMPL (the detector uses ``options.seed``).
        checker: Collision checker for RRT-Connect (default: a new one for the scene).

    Raises:
        ConfigurationError: Start or goal out of limits or in collision (before any
            process starts; see :func:`~nopath.proof.ends.check_ends`).
    """
    grid = grid or scene.grid()
    start = np.asarray(scene.start if start is None else start, dtype=float)
    goal = np.asarray(scene.goal if goal is None else goal, dtype=float)
    own = worker is None
    t0 = time.perf_counter()
    checker = checker or scene.checker()
    check_ends(checker, grid, start, goal)  # bad input fails before any process starts
    if own:
        worker = DetectorWorker(scene, grid, options)
    assert worker is not None  # given, or started just above
    try:
        return _run(scene, time_limit, grid, checker, worker, start, goal, seed, t0)
    except BaseException:
        if not own:
            worker.stop(grace=STOP_GRACE)
        raise
    finally:
        if own:
            worker.close()
