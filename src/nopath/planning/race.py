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

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from nopath.proof.detector import Options
from nopath.verdict import Result, Verdict
from nopath.cspace.grid import Grid
from nopath.planning.ompl_planner import quiet_ompl
from nopath.planning.ompl_space import JointSpace
from nopath.planning.worker import DetectorWorker

__all__ = ["RaceResult", "race", "rrt_connect"]

log = logging.getLogger(__name__)

RRT, NOPATH = "rrt_connect", "nopath"


@dataclass
class RaceResult:
    """Outcome of a race.

    Attributes:
        verdict: ``"feasible"``, ``"infeasible"`` or ``"unknown"``.
        winner: ``"rrt_connect"``, ``"nopath"`` or ``None`` (nobody decided in time).
        time_s: Wall time to the answer (s).
        path: Configurations (rad / m) of the winning path, when feasible.
        detector: The detector's result, when it answered (or was stopped in time).
        rrt_status: RRT-Connect's final status name.
        rrt_time_s: Time RRT-Connect ran (s).
        hints: Colliding RRT-Connect states whose cells were sent to the detector.
        stop_latency_s: Time from the winner's answer until the other side stopped (s).
    """

    verdict: str
    winner: str | None
    time_s: float
    path: np.ndarray | None = field(default=None, repr=False)
    detector: Result | None = None
    rrt_status: str = ""
    rrt_time_s: float = 0.0
    hints: int = 0
    stop_latency_s: float = 0.0

    def to_dict(self) -> dict:
        return {
            "verdict": self.verdict,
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


def _verified(joint_space: JointSpace, checker, configs: np.ndarray) -> bool:
    """Whether a path is collision-free at every half cell along it."""
    return not checker.in_collision(joint_space.densify(configs)).any()


def rrt_connect(scene, time_limit: float, *, grid: Grid | None = None, checker=None, goal=None, start=None,
                stop=None, on_collision=None, seed: int | None = None) -> tuple[str, np.ndarray | None, float]:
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
    planner = og.RRTConnect(si)
    ss.setPlanner(planner)
    ptc = ob.timedPlannerTerminationCondition(float(time_limit))
    if stop is not None:
        ptc = ob.plannerOrTerminationCondition(ptc, ob.PlannerTerminationCondition(stop))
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


def race(scene, time_limit: float, *, grid: Grid | None = None, options: Options = Options(),
         worker: DetectorWorker | None = None, start=None, goal=None, seed: int | None = None,
         checker=None) -> RaceResult:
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
    """
    grid = grid or scene.grid()
    start = np.asarray(scene.start if start is None else start, dtype=float)
    goal = np.asarray(scene.goal if goal is None else goal, dtype=float)
    own = worker is None
    t0 = time.perf_counter()
    checker = checker or scene.checker()
    # Validate start and goal here, so that bad input fails before any process starts.
    grid.cell_of(start, label="start")
    grid.cell_of(goal, label="goal")
    for label, q in (("start", start), ("goal", goal)):
        if not checker.is_free(q):
            from nopath.exceptions import ConfigurationError

            raise ConfigurationError(f"{label} configuration is in collision")
    if own:
        worker = DetectorWorker(scene, grid, options)
    try:
        worker.submit(start, goal, time_limit)
        status, path, rrt_time = rrt_connect(scene, time_limit, grid=grid, checker=checker, start=start, goal=goal,
                                             stop=worker.decided, on_collision=worker.push_hint, seed=seed)
        t_answer = time.perf_counter()
        if path is not None:
            stopped = worker.stop(grace=0.1)
            latency = time.perf_counter() - t_answer
            return RaceResult(Verdict.FEASIBLE, RRT, t_answer - t0, path, stopped, status, rrt_time,
                              worker.hints_sent, latency)
        remaining = max(0.0, time_limit - (time.perf_counter() - t0)) + 0.5
        res = worker.result(timeout=remaining)
        t_end = time.perf_counter()
        if res is not None and (res.verdict == Verdict.INFEASIBLE or (res.verdict == Verdict.FEASIBLE and res.path_verified)):
            return RaceResult(res.verdict, NOPATH, t_end - t0, res.path, res, status, rrt_time,
                              worker.hints_sent, max(0.0, t_end - t_answer))
        return RaceResult(Verdict.UNKNOWN, None, t_end - t0, None, res, status, rrt_time, worker.hints_sent, 0.0)
    except BaseException:
        if not own:
            worker.stop(grace=0.1)
        raise
    finally:
        if own:
            worker.close()
