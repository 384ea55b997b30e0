"""nopath as an OMPL planner: :class:`InfeasibilityPlanner`.

``solve(ptc)`` runs Algorithm 1 on the problem definition's start and goal until a
verdict or until ``ptc`` fires, and answers with OMPL's statuses:

=============================  ==========================================================
nopath verdict                 ``PlannerStatus``
=============================  ==========================================================
infeasible                     ``INFEASIBLE``
feasible                       ``EXACT_SOLUTION``, with the witness path (validated every
                               half cell) added to the problem definition
feasible, witness unverified   ``APPROXIMATE_SOLUTION``, the grid path added as approximate
unknown (ptc fired)            ``TIMEOUT``
start / goal invalid           ``INVALID_START`` / ``INVALID_GOAL`` (out of limits or in
                               collision: :attr:`ConfigurationError.which <nopath.exceptions.ConfigurationError>`)
goal not a ``GoalState``       ``UNRECOGNIZED_GOAL_TYPE``
=============================  ==========================================================

OMPL's ``PlannerStatus.asString()`` prints ``INFEASIBLE`` as "Unknown status" and
Planner Arena does the same; :class:`BenchmarkRecorder` records nopath's own run
properties (infeasibility proven, collision checks, bitmap cells, iterations) in a
``tools.Benchmark`` log.

**Certified answers** (``certify=True``, issue 12, item 6): after the proof, the planner
asks whether the verdict also holds in the continuous C-space
(:func:`~nopath.certify.verdict.certify_verdict`, within ``options.timeout``). The status
does not change (``INFEASIBLE`` stays ``INFEASIBLE``); the certificate's level goes into
the run properties (``nopath certified``, ``nopath certify reason``, ...). A certified
``feasible`` answer's solution path is the certified waypoints (the witness with the
segment test's bisection points): every straight segment of it is collision-free in the
continuous C-space, which OMPL's discrete motion validator cannot say. ``ptc`` ends the
proof and is looked at once more before the certification, which only
``options.timeout`` bounds: give a finite one when certifying (the default is 1e9 s).
"""

from __future__ import annotations

import logging
import math
import time
from typing import Any, Callable, Sequence

import numpy as np
from ompl import base as ob

from nopath.certify.distance import PairDistances
from nopath.certify.verdict import Certification, certify_verdict
from nopath.cspace.bitmap import lazy_zeros
from nopath.cspace.grid import Grid
from nopath.exceptions import ConfigurationError, OptionsError
from nopath.model.obstacles import Obstacle
from nopath.model.robot import Robot
from nopath.planning.ompl_log import quiet_ompl
from nopath.planning.ompl_space import JointSpace
from nopath.model.collision import LinkwiseChecker
from nopath.proof.detector import Options
from nopath.prove import check_memory, prove_problem, uses_ladder
from nopath.quotient import sub_grid
from nopath.verdict import Result, Verdict

__all__ = ["BenchmarkRecorder", "InfeasibilityPlanner", "PLANNER_NAME", "STATUS_OF_VERDICT", "check_clearance",
           "prove_certified", "quiet_ompl", "run_properties"]

log = logging.getLogger(__name__)

#: Default planner name in OMPL's logs and benchmarks.
PLANNER_NAME = "NoPath"

#: nopath verdict -> OMPL status name.
STATUS_OF_VERDICT: dict[Verdict, str] = {
    Verdict.INFEASIBLE: "INFEASIBLE",
    Verdict.FEASIBLE: "EXACT_SOLUTION",
    Verdict.UNKNOWN: "TIMEOUT",
}

#: nopath verdict -> the ``nopath verdict INTEGER`` run property.
_VERDICT_CODE: dict[Verdict, str] = {Verdict.INFEASIBLE: "0", Verdict.FEASIBLE: "1", Verdict.UNKNOWN: "2"}


class _UnsupportedGoal(Exception):
    """The problem definition's goal is not a single goal state."""


def _status(name: str) -> ob.PlannerStatus:
    return ob.PlannerStatus(getattr(ob.PlannerStatus, name))


def check_clearance(clearance: float) -> float:
    """``clearance`` (m) as a float, or :class:`~nopath.exceptions.OptionsError` unless finite and >= 0."""
    value = float(clearance)
    if not (math.isfinite(value) and value >= 0):
        raise OptionsError(f"clearance must be a finite distance >= 0 (m), got {clearance!r}", field="clearance",
                           value=clearance)
    return value


def prove_certified(robot: Robot, obstacles: Sequence[Obstacle], grid: Grid, start: np.ndarray, goal: np.ndarray,
                    options: Options, *, clearance: float = 0.0, ladder: bool | None = None,
                    checker: LinkwiseChecker | None = None, states: dict[int, np.ndarray] | None = None,
                    stop: Callable[[], bool] | None = None, distances: PairDistances | None = None
                    ) -> tuple[Result, Certification]:
    """:func:`~nopath.prove.prove_problem`, then its certification, kept whole.

    ``prove_problem(..., certify=True)`` writes the certification's summary into the
    result and drops the rest; a planner needs the rest: a certified path's waypoints
    (with the segment test's bisection points). The certification runs on the bitmap
    the proof ended with: the full grid's, or with the quotient ladder the level that
    proved ``infeasible`` (``states``, kept between calls when given), and shares the
    proof's budget ``options.timeout`` (s).

    Args:
        clearance: ``EPS`` (m) of the clearance verdict (0: collision).
        stop: Polled by the proof; when it is true after the proof, the certification is skipped.
        distances: Pair distances of ``robot`` and ``obstacles`` to reuse.
        Others: as :func:`~nopath.prove.prove_problem`.

    Returns:
        The result, with the certification applied to it, and the certification.
    """
    t0 = time.perf_counter()
    full = not uses_ladder(grid.ndim, ladder)
    state = None
    if full:
        check_memory(robot, obstacles, grid, options, ladder=False)  # the state below, before it is made
        state = lazy_zeros(grid.shape)  # the detector fills it in place
    states = {} if not full and states is None else states
    res = prove_problem(robot, obstacles, grid, start, goal, options, ladder=not full, checker=checker,
                        state=state, states=None if full else states, stop=stop)
    if stop is not None and stop():
        cert = Certification(False, "the planner was stopped before the verdict was certified")
    else:
        k = res.proved_at
        level_grid, level_state = grid, state
        if not full:
            level_grid = grid if k is None else sub_grid(grid, k)
            level_state = None if k is None or states is None else states.get(k)
        cert = certify_verdict(robot, obstacles, level_grid, res, level_state, clearance=clearance,
                               deadline=t0 + options.timeout, distances=distances)
    cert.apply(res)
    return res, cert


class InfeasibilityPlanner(ob.Planner):  # type: ignore[misc]  # OMPL ships no stubs: ob.Planner is Any
    """OMPL planner that proves infeasibility (or finds a grid path) with Algorithm 1.

    Args:
        si: Space information, from :meth:`nopath.planning.ompl_space.JointSpace.space_information`
            for the same grid.
        joint_space: The :class:`~nopath.planning.ompl_space.JointSpace` ``si`` was made from.
        checker: Collision checker of the scene.
        options: Algorithm 1 parameters; ``options.timeout`` bounds a run as well as ``ptc``.
        name: Planner name in OMPL's logs and benchmarks.
        reduce: Run the quotient ladder (:func:`nopath.quotient.ladder_problem`: joints
            1..k for k = 1, 2, ...) instead of Algorithm 1 on the full grid. Default:
            on robots with more than :data:`~nopath.prove.LADDER_ABOVE` joints. The
            state space stays the full one; only the proof is made in a quotient.
        certify: Also certify the verdict for the continuous C-space (see the module
            docstring); the status stays what the verdict says.
        clearance: With ``certify``: prove "no path keeps this clearance (m)" instead of
            "no path" (issue 12, item 5).

    Attributes:
        last_result: The :class:`~nopath.verdict.Result` of the latest ``solve`` (for
            the ladder, its summary over the levels, with ``proved_at`` and ``levels``),
            or ``None`` when the start or goal was refused. With ``certify``, its
            ``certified`` and ``certify_reason`` say whether the verdict holds in the
            continuous C-space.
        last_certification: The latest ``solve``'s
            :class:`~nopath.certify.verdict.Certification` (``None`` without ``certify``).

    Raises:
        OptionsError: ``clearance`` is not a finite distance >= 0, or is given without ``certify``.
    """

    def __init__(self, si: ob.SpaceInformation, joint_space: JointSpace, checker: LinkwiseChecker,
                 options: Options = Options(timeout=1e9), name: str = PLANNER_NAME, reduce: bool | None = None,
                 certify: bool = False, clearance: float = 0.0):
        clearance = check_clearance(clearance)
        if clearance > 0 and not certify:
            raise OptionsError("clearance is a certified verdict; give certify=True with it", field="clearance",
                               value=clearance)
        super().__init__(si, name)
        self.joint_space = joint_space
        self.checker = checker
        self.options = options
        self.reduce = uses_ladder(joint_space.grid.ndim, reduce)
        self.certify = bool(certify)
        self.clearance = clearance
        self.last_result: Result | None = None
        self.last_certification: Certification | None = None
        self._distances: PairDistances | None = None

    @property
    def grid(self) -> Grid:
        return self.joint_space.grid

    def _start(self) -> np.ndarray:
        """The first valid start state (OMPL skips starts out of bounds or invalid), copied."""
        pis = self.getPlannerInputStates()
        pis.restart()  # a second solve() on a new query reads its start again
        start = pis.nextStart()
        if start is None:
            raise ConfigurationError("the problem definition has no valid start state", which="start")
        return self.joint_space.to_array(start)

    def _goal(self) -> np.ndarray:
        """The goal state, copied.

        Raises:
            _UnsupportedGoal: The goal is not a ``GoalState`` (a region, several states, ...).
            ConfigurationError: The ``GoalState`` holds no state.
        """
        goal = self.getProblemDefinition().getGoal()
        if not isinstance(goal, ob.GoalState):
            raise _UnsupportedGoal(type(goal).__name__)
        state = goal.getState()
        if state is None:
            raise ConfigurationError("the goal holds no state", which="goal")
        return self.joint_space.to_array(state)

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        """Run Algorithm 1 until a verdict or until ``ptc`` fires."""
        self.last_result = None
        self.last_certification = None
        robot, obstacles = self.checker.robot, self.checker.obstacles
        try:
            start = self._start()
            goal = self._goal()
            if self.certify:
                if self._distances is None:
                    self._distances = PairDistances(robot, obstacles)
                res, self.last_certification = prove_certified(
                    robot, obstacles, self.grid, start, goal, self.options, clearance=self.clearance,
                    ladder=self.reduce, checker=self.checker, stop=lambda: bool(ptc()), distances=self._distances)
            else:
                res = prove_problem(robot, obstacles, self.grid, start, goal, self.options, ladder=self.reduce,
                                    checker=self.checker, stop=lambda: bool(ptc()))
        except _UnsupportedGoal as exc:
            log.warning("nopath needs a single goal state (GoalState), got %s", exc)
            return _status("UNRECOGNIZED_GOAL_TYPE")
        except ConfigurationError as exc:
            log.warning("%s", exc)
            return _status("INVALID_GOAL" if exc.which == "goal" else "INVALID_START")
        self.last_result = res
        return self._answer(res)

    def _answer(self, res: Result) -> ob.PlannerStatus:
        """The status of a result; a witness path goes into the problem definition (a certified
        path's waypoints when the certification gave one)."""
        cert = self.last_certification
        if res.verdict == Verdict.FEASIBLE and cert is not None and cert.certified and cert.path is not None:
            path = self.joint_space.path_from_array(self.getSpaceInformation(), cert.path)
            self.getProblemDefinition().addSolutionPath(path, False, -1.0, self.getName())
            return _status("EXACT_SOLUTION")  # the segment test is stricter than the half-cell check
        if res.verdict == Verdict.FEASIBLE and res.path is not None:
            path = self.joint_space.path_from_array(self.getSpaceInformation(), res.path)
            if not res.path_verified:
                # The grid path joins free cell centres, but a segment between two of them
                # clips an obstacle: a witness at this resolution, not a valid motion.
                log.warning("grid witness path collides between cell centres; reporting APPROXIMATE_SOLUTION")
                self.getProblemDefinition().addSolutionPath(path, True, -1.0, self.getName())
                return _status("APPROXIMATE_SOLUTION")
            self.getProblemDefinition().addSolutionPath(path, False, -1.0, self.getName())
        return _status(STATUS_OF_VERDICT[res.verdict])


def run_properties(res: Result | None) -> dict[str, str]:
    """nopath's run properties for an OMPL benchmark log (name with type -> value).

    ``nopath proved at k`` is the quotient level that proved infeasibility
    (``res.proved_at``), 0 when none did or no ladder ran.

    A certified run (``res.certified`` set) adds

    * ``nopath certified BOOLEAN``: the verdict holds in the continuous C-space;
    * ``nopath certify reason STRING``: what was certified, or why not (``;`` becomes
      ``,``: the log separates values by ``"; "``);
    * ``nopath finest cell width REAL``: the widest side (rad / m) of the finest cells
      the certified proof used, or the largest joint step of a certified path's
      segments; empty (NULL in the database) when nothing was certified;
    * ``nopath distance queries INTEGER``: pair distances the certification measured;
    * ``nopath clearance bound REAL``: the clearance (m) a certified ``infeasible`` is
      about, empty when none was asked or it was not certified.
    """
    props = {"infeasibility proven BOOLEAN": "1" if res is not None and res.verdict == Verdict.INFEASIBLE else "0"}
    if res is not None:
        props.update({
            "nopath verdict INTEGER": _VERDICT_CODE[res.verdict],
            "nopath collision checks INTEGER": str(res.collision_checks),
            "nopath bitmap cells INTEGER": str(res.cells),
            "nopath iterations INTEGER": str(res.iterations),
            "nopath speedup blocked INTEGER": str(res.speedup_blocked),
            "nopath proved at k INTEGER": str(res.proved_at or 0),
        })
        if res.certified is not None:
            width = max(res.finest_cell_width) if res.certified and res.finest_cell_width else None
            props.update({
                "nopath certified BOOLEAN": "1" if res.certified else "0",
                "nopath certify reason STRING": " ".join(res.certify_reason.replace(";", ",").split()),
                "nopath finest cell width REAL": "" if width is None else repr(float(width)),
                "nopath distance queries INTEGER": str(res.distance_queries),
                "nopath clearance bound REAL": ("" if res.clearance_bound_m is None
                                                else repr(float(res.clearance_bound_m))),
            })
    return props


class BenchmarkRecorder:
    """Adds nopath's run properties to an ``ompl.tools.Benchmark`` log.

    The Python bindings hand the post-run event a copy of the run's properties, so
    what it writes there is lost. The recorder keeps each run's properties itself and
    writes them into the log file after ``saveResultsToFile``::

        recorder = BenchmarkRecorder()
        benchmark.setPostRunEvent(recorder.post_run)
        benchmark.benchmark(request)
        recorder.save(benchmark, "runs.log")

    Every planner's runs get ``infeasibility proven`` (0 for planners that cannot
    prove it), so Planner Arena shows the column for all of them.
    """

    def __init__(self) -> None:
        self.runs: dict[str, list[dict[str, str]]] = {}

    def post_run(self, planner: ob.Planner, run: Any) -> None:
        """``Benchmark``'s post-run event: keep the run's properties (``run`` is OMPL's copy)."""
        self.runs.setdefault(planner.getName(), []).append(run_properties(getattr(planner, "last_result", None)))

    def save(self, benchmark: Any, filename: str) -> None:
        """Save the benchmark's log to ``filename`` with nopath's properties added."""
        if not benchmark.saveResultsToFile(filename):
            raise OSError(f"OMPL could not write the benchmark log '{filename}'")
        with open(filename, encoding="utf-8") as fh:
            lines = fh.read().split("\n")
        with open(filename, "w", encoding="utf-8") as fh:
            fh.write("\n".join(self._with_properties(lines)))

    def _with_properties(self, lines: list[str]) -> list[str]:
        """The log's lines with each recorded planner's properties appended to its runs."""
        out: list[str] = []
        i = 0
        while i < len(lines):
            line = lines[i]
            out.append(line)
            i += 1
            name = line.split("_", 1)[1] if line.startswith(("geometric_", "control_")) else None
            if name is not None and name in self.runs:
                i = self._planner_block(lines, i, self.runs[name], out)
        return out

    @staticmethod
    def _planner_block(lines: list[str], i: int, runs: list[dict[str, str]], out: list[str]) -> int:
        """Copy one planner's block (from line ``i``, after its name) into ``out`` with ``runs``'
        properties added; returns the index of the line after the block.

        The block: K common properties; K lines; M properties for each run; M lines; R runs; R rows.
        """
        k = int(lines[i].split()[0])
        out.extend(lines[i:i + 1 + k])
        i += 1 + k
        m = int(lines[i].split()[0])
        names = lines[i + 1:i + 1 + m]
        extra = sorted({key for r in runs for key in r})
        out.append(f"{m + len(extra)} properties for each run")
        out.extend(names + extra)
        i += 1 + m
        r = int(lines[i].split()[0])
        out.append(lines[i])
        for j in range(r):
            base = lines[i + 1 + j].rstrip()
            props = runs[j] if j < len(runs) else {}
            out.append((base + " " if base else "") + "".join(f"{props.get(key, '')}; " for key in extra))
        return i + 1 + r
