"""nopath as an OMPL planner: :class:`InfeasibilityPlanner`.

``solve(ptc)`` runs Algorithm 1 on the problem definition's start and goal until a
verdict or until ``ptc`` fires, and answers with OMPL's statuses:

========================  ==========================================================
nopath verdict            ``PlannerStatus``
========================  ==========================================================
infeasible                ``Verdict.INFEASIBLE``
feasible                  ``EXACT_SOLUTION``, with the witness path (validated every
                          half cell) added to the problem definition
unknown (ptc fired)       ``TIMEOUT``
start / goal in collision ``INVALID_START`` / ``INVALID_GOAL``
========================  ==========================================================

OMPL's ``PlannerStatus.asString()`` prints ``Verdict.INFEASIBLE`` as "Unknown status" and
Planner Arena does the same; :class:`BenchmarkRecorder` records nopath's own run
properties (infeasibility proven, collision checks, bitmap cells, iterations) in a
``tools.Benchmark`` log through :class:`BenchmarkRecorder`.
"""

from __future__ import annotations

import logging

import numpy as np
from ompl import base as ob
from ompl import util as ou

from nopath.proof.collision import LinkwiseChecker
from nopath.proof.detector import Options
from nopath.verdict import Result, Verdict
from nopath.exceptions import ConfigurationError
from nopath.cspace.grid import Grid
from nopath.planning.ompl_space import JointSpace

__all__ = ["BenchmarkRecorder", "InfeasibilityPlanner", "STATUS_OF_VERDICT", "quiet_ompl", "run_properties"]

log = logging.getLogger(__name__)

PLANNER_NAME = "NoPath"

#: nopath verdict -> OMPL status name.
STATUS_OF_VERDICT = {
    Verdict.INFEASIBLE: "INFEASIBLE",
    Verdict.FEASIBLE: "EXACT_SOLUTION",
    "unknown": "TIMEOUT",
}


def quiet_ompl() -> None:
    """Silence OMPL's info messages (warnings and errors still print)."""
    ou.setLogLevel(ou.LogLevel.LOG_WARN)


def _status(name: str) -> ob.PlannerStatus:
    return ob.PlannerStatus(getattr(ob.PlannerStatus, name))


class InfeasibilityPlanner(ob.Planner):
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

    Attributes:
        last_result: The :class:`~nopath.proof.detector.Result` of the latest ``solve`` (for
            the ladder, its summary over the levels).
        last_ladder: The :class:`~nopath.quotient.LadderResult` of the latest ``solve``
            when the ladder ran, else ``None``.
    """

    def __init__(self, si: ob.SpaceInformation, joint_space: JointSpace, checker: LinkwiseChecker,
                 options: Options = Options(timeout=1e9), name: str = PLANNER_NAME, reduce: bool | None = None):
        super().__init__(si, name)
        from nopath.prove import uses_ladder

        self.joint_space = joint_space
        self.checker = checker
        self.options = options
        self.reduce = uses_ladder(joint_space.grid.ndim, reduce)
        self.last_result: Result | None = None
        self.last_ladder = None

    @property
    def grid(self) -> Grid:
        return self.joint_space.grid

    def _ends(self) -> tuple[np.ndarray, np.ndarray]:
        pis = self.getPlannerInputStates()
        pis.restart()  # a second solve() on a new query reads its start again
        start = pis.nextStart()
        if start is None:
            raise ConfigurationError("the problem definition has no valid start state")
        start = self.joint_space.to_array(start)
        goal_state = self.getProblemDefinition().getGoal().getState()
        return start, self.joint_space.to_array(goal_state)

    def solve(self, ptc) -> ob.PlannerStatus:  # noqa: D401 - OMPL's signature
        """Run Algorithm 1 until a verdict or until ``ptc`` fires."""
        self.last_result = self.last_ladder = None
        try:
            start, goal = self._ends()
        except ConfigurationError as exc:
            log.warning("%s", exc)
            return _status("INVALID_START")
        except AttributeError:
            log.warning("nopath needs a single goal state (GoalState)")
            return _status("UNRECOGNIZED_GOAL_TYPE")
        try:
            res = self._run(start, goal, lambda: bool(ptc()))
        except ConfigurationError as exc:
            log.warning("%s", exc)
            return _status("INVALID_GOAL" if str(exc).startswith("goal") else "INVALID_START")
        self.last_result = res
        if res.verdict == Verdict.FEASIBLE and res.path is not None:
            if not res.path_verified:
                # The grid path joins free cell centres, but a segment between two of them
                # clips an obstacle: a witness at this resolution, not a valid motion.
                log.warning("grid witness path collides between cell centres; reporting APPROXIMATE_SOLUTION")
                self.getProblemDefinition().addSolutionPath(
                    self.joint_space.path_from_array(self.getSpaceInformation(), res.path), True, -1.0, self.getName())
                return _status("APPROXIMATE_SOLUTION")
            path = self.joint_space.path_from_array(self.getSpaceInformation(), res.path)
            self.getProblemDefinition().addSolutionPath(path, False, -1.0, self.getName())
        return _status(STATUS_OF_VERDICT[res.verdict])


    def _run(self, start: np.ndarray, goal: np.ndarray, stop) -> Result:
        from nopath.prove import prove_problem

        res = prove_problem(self.checker.robot, self.checker.obstacles, self.grid, start, goal, self.options,
                            ladder=self.reduce, checker=self.checker, stop=stop)
        self.last_ladder = res if res.ladder else None
        return res


def run_properties(res: Result | None, proved_at: int | None = None) -> dict[str, str]:
    """nopath's run properties for an OMPL benchmark log (name with type -> value).

    ``proved_at``: the quotient level ``k`` that proved infeasibility (0 when none did
    or no ladder ran).
    """
    props = {"infeasibility proven BOOLEAN": "1" if res is not None and res.verdict == Verdict.INFEASIBLE else "0"}
    if res is not None:
        props.update({
            "nopath verdict INTEGER": {"infeasible": "0", "feasible": "1", "unknown": "2"}[res.verdict],
            "nopath collision checks INTEGER": str(res.collision_checks),
            "nopath bitmap cells INTEGER": str(res.cells),
            "nopath iterations INTEGER": str(res.iterations),
            "nopath speedup blocked INTEGER": str(res.speedup_blocked),
            "nopath proved at k INTEGER": str(proved_at or 0),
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

    def post_run(self, planner: ob.Planner, run) -> None:
        ladder = getattr(planner, "last_ladder", None)
        self.runs.setdefault(planner.getName(), []).append(
            run_properties(getattr(planner, "last_result", None), None if ladder is None else ladder.proved_at))

    def save(self, benchmark, filename: str) -> None:
        """Save the benchmark's log to ``filename`` with nopath's properties added."""
        if not benchmark.saveResultsToFile(filename):
            raise OSError(f"OMPL could not write the benchmark log '{filename}'")
        with open(filename, encoding="utf-8") as fh:
            lines = fh.read().split("\n")
        out, i = [], 0
        while i < len(lines):
            line = lines[i]
            out.append(line)
            name = line.split("_", 1)[1] if line.startswith(("geometric_", "control_")) else None
            if name is None or name not in self.runs:
                i += 1
                continue
            # <name>; K common properties; K lines; M properties for each run; M lines; R runs; R rows
            i += 1
            k = int(lines[i].split()[0])
            out.extend(lines[i:i + 1 + k])
            i += 1 + k
            m = int(lines[i].split()[0])
            names = lines[i + 1:i + 1 + m]
            extra_all = sorted({key for r in self.runs[name] for key in r})
            out.append(f"{m + len(extra_all)} properties for each run")
            out.extend(names + extra_all)
            i += 1 + m
            r = int(lines[i].split()[0])
            out.append(lines[i])
            for j in range(r):
                row = lines[i + 1 + j]
                props = self.runs[name][j] if j < len(self.runs[name]) else {}
                base = row.rstrip()
                out.append((base + " " if base else "") + "".join(f"{props.get(key, '')}; " for key in extra_all))
            i += 1 + r
        with open(filename, "w", encoding="utf-8") as fh:
            fh.write("\n".join(out))
