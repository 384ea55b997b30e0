"""The ``mbm`` suite (issue 14): nopath on MotionBenchMaker's feasible problems, Panda and UR5.

    nopath bench --suite mbm [--quick] [--data DIR] [--trials N] [--timeout T] [--modes race,rrt,...]

Every problem (:func:`nopath.model.mbm.iter_mbm_problems`) is written as a nopath scene
YAML (:func:`nopath.model.moveit.moveit_scene_spec`, absolute robot paths) into a temporary
folder, then run in four ways, one after the other, each in a fresh process:

* ``race``: a cold ``python -m nopath.cli solve SCENE --time-limit T --json`` (interpreter
  start, imports, scene loading and the race's worker included), wall seconds from just
  before the spawn to its exit;
* ``rrt``: RRT-Connect alone as the race runs it (:func:`nopath.planning.race.rrt_connect`,
  ``validator="default"``), in a fresh child of the bench's fork server
  (:func:`nopath.bench.child.in_child`: imports done, scene loading and OMPL's set-up timed);
* ``rrt baseline``: the same RRT-Connect with ``validator="baseline"``: one Python callback
  per state into the scene's :class:`~nopath.model.collision.LinkwiseChecker`, as the race
  checked states before issue 14 (:func:`rrt_baseline`), measured in the same run;
* ``check``: a cold ``python -m nopath.cli check SCENE --timeout T --json`` (the detector
  alone).

Every problem of MotionBenchMaker is feasible: an ``infeasible`` answer is wrong, and is
counted in a column of its own and marked ``WRONG`` in bold, with a line above the table.

Modes (:data:`MBM_PLANS`): ``tiny`` one Panda problem with a 2 s budget (the test suite's
``--tiny`` run); ``quick`` 5 problems per family and robot (70), ``full`` all 1,400, each
with 30 s per problem. ``--trials N`` sets the problems per family, ``--timeout T`` the
budget (s). The data folder is ``--data DIR``, else ``$NOPATH_MBM_DATA``, else
``../shared/motionbenchmaker`` beside the repository (:func:`nopath.model.mbm.default_mbm_data_dir`).
``--modes race,rrt,rrt-baseline,check`` (:func:`mbm_modes`; the harness passes it on in
``$NOPATH_MBM_MODES``) runs only some of the four ways: ``--modes race`` gives the race
column of the 70 quick problems in minutes, where ``check`` alone takes up to the budget
per problem.

Targets (issue 14, 2-core machine, quick mode): the race solves every problem with zero
``infeasible``; the median cold race wall time at most :data:`RACE_MEDIAN_TARGET_S`;
RRT-Connect alone at least :data:`RRT_SPEEDUP_TARGET` times faster than the baseline
validator on the ``cage`` family (ratio of the medians of its planning time).
"""

from __future__ import annotations

import json
import logging
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any
import numpy as np
import yaml

from nopath.bench import tables as tb
from nopath.bench.child import BenchError
from nopath.bench.plan import PLANS, Plan, SuiteResult
from nopath.bench.trials import trial
from nopath.exceptions import NopathError, SceneError
from nopath.model.mbm import MBM_DATA_ENV, MBM_FAMILIES, MBM_ROBOTS, default_mbm_data_dir, iter_mbm_problems, mbm_robot
from nopath.model.moveit import moveit_scene_spec

__all__ = ["MBM_BUDGET_S", "MBM_MODES_ENV", "MBM_PLANS", "MODES", "MODE_NAMES", "MbmPlan", "RACE_MEDIAN_TARGET_S", "RRT_SPEEDUP_TARGET",
           "VALIDATORS", "cold_cli", "mbm_data_dir", "mbm_modes", "mbm_plan", "mbm_table", "rrt_baseline", "run_mbm",
           "suite_mbm", "task_rrt_alone", "write_scenes"]

log = logging.getLogger(__name__)

#: Issue 14: the budget of one problem, for each mode (s).
MBM_BUDGET_S = 30.0
#: Issue 14: the median wall time of a cold ``nopath solve`` over the problems (s).
RACE_MEDIAN_TARGET_S = 1.5
#: Issue 14: RRT-Connect alone at least this many times faster than the baseline on ``cage``.
RRT_SPEEDUP_TARGET = 10.0
#: RRT-alone validity checking: ``default`` as the race runs it, ``baseline`` one Python call per state.
VALIDATORS = ("default", "baseline")
#: The four ways every problem is run, in the order they run (and the table's).
MODES = ("race", "rrt", "rrt baseline", "check")
#: ``--modes`` names of :data:`MODES` (one word each, for a comma-separated list).
MODE_NAMES = {"race": "race", "rrt": "rrt", "rrt-baseline": "rrt baseline", "check": "check"}
#: The environment variable through which ``nopath bench --modes`` reaches the suite.
MBM_MODES_ENV = "NOPATH_MBM_MODES"
#: The family of the RRT speed-up target.
_SPEEDUP_FAMILY = "cage"
#: A child that has not ended this long after its budget is stopped and reported (s).
_GRACE_S = 120.0


@dataclass(frozen=True)
class MbmPlan:
    """What the ``mbm`` suite runs.

    Attributes:
        mode: ``"tiny"``, ``"quick"`` or ``"full"`` (for the reproduce line and the targets).
        robots: Robots, from :data:`~nopath.model.mbm.MBM_ROBOTS`.
        families: Families, from :data:`~nopath.model.mbm.MBM_FAMILIES`.
        per_family: Problems 1..N of each family and robot (``None``: all 100).
        budget_s: Budget of one run (s): ``--time-limit`` of ``solve``, ``--timeout`` of
            ``check``, RRT-Connect's time limit.
        data: The MotionBenchMaker data folder (``None``: :func:`nopath.model.mbm.default_mbm_data_dir`).
        warm_up: One untimed ``solve`` and ``check`` on the first problem first (numba's disk cache;
            only the commands that ``modes`` runs).
        seed: Seed of every run (RRT-Connect's and the detector's).
        modes: The ways each problem is run, from :data:`MODES` (in their order).
    """

    mode: str
    robots: tuple[str, ...] = MBM_ROBOTS
    families: tuple[str, ...] = MBM_FAMILIES
    per_family: int | None = 5
    budget_s: float = MBM_BUDGET_S
    data: Path | None = None
    warm_up: bool = True
    seed: int = 0
    modes: tuple[str, ...] = MODES


#: Mode -> what it runs. Tiny: one easy Panda problem, ``table_pick`` 1 (the test suite's ``--tiny`` run).
MBM_PLANS: dict[str, MbmPlan] = {
    "tiny": MbmPlan("tiny", robots=("panda",), families=("table_pick",), per_family=1, budget_s=2.0,
                    warm_up=False),
    "quick": MbmPlan("quick", per_family=5),
    "full": MbmPlan("full", per_family=None),
}


def mbm_data_dir(data: str | Path | None = None) -> Path:
    """The MotionBenchMaker data folder ``data`` (default: :func:`~nopath.model.mbm.default_mbm_data_dir`),
    checked to hold every robot's URDF, SRDF and problem archive.

    Raises:
        NopathError: One line naming the folder, what is missing, and how to give another.
    """
    folder = Path(data) if data is not None else default_mbm_data_dir()
    how = f"give the folder that holds {' and '.join(r + '/' for r in MBM_ROBOTS)} with --data DIR or ${MBM_DATA_ENV}"
    if not folder.is_dir():
        raise NopathError(f"--data: MotionBenchMaker data folder '{folder}' does not exist; {how}")
    for robot in MBM_ROBOTS:
        try:
            mbm_robot(robot, folder)
        except SceneError as exc:
            raise NopathError(f"--data: '{folder}' is not a MotionBenchMaker data folder ({exc}); {how}") from None
    return folder


def mbm_modes(value: str, flag: str = "--modes") -> tuple[str, ...]:
    """The modes of a comma-separated list of :data:`MODE_NAMES` (``race,rrt,rrt-baseline,check``),
    in the order of :data:`MODES`.

    Raises:
        NopathError: An empty list or an unknown name (one line naming ``flag`` and the valid names).
    """
    names = [n.strip() for n in value.split(",") if n.strip()]
    valid = ", ".join(MODE_NAMES)
    if not names:
        raise NopathError(f"{flag}: give at least one mode; valid: {valid}")
    for n in names:
        if n not in MODE_NAMES:
            raise NopathError(f"{flag}: unknown mode '{n}'; valid: {valid}")
    chosen = {MODE_NAMES[n] for n in names}
    return tuple(m for m in MODES if m in chosen)


def mbm_plan(plan: Plan, data: str | Path | None = None, modes: str | None = None) -> MbmPlan:
    """The ``mbm`` plan of a bench :class:`~nopath.bench.plan.Plan`: its mode's, with ``--trials``
    as problems per family and ``--timeout`` as the budget when they changed the mode's defaults,
    and the ``modes`` (:func:`mbm_modes`; default ``$NOPATH_MBM_MODES``, else all four)."""
    mp = replace(MBM_PLANS[plan.mode], data=None if data is None else Path(data))
    if modes is not None:
        mp = replace(mp, modes=mbm_modes(modes))
    elif os.environ.get(MBM_MODES_ENV):
        mp = replace(mp, modes=mbm_modes(os.environ[MBM_MODES_ENV], f"${MBM_MODES_ENV}"))
    base = PLANS[plan.mode]
    if plan.trials != base.trials:
        mp = replace(mp, per_family=plan.trials)
    if plan.timeout != base.timeout:
        mp = replace(mp, budget_s=plan.timeout)
    return mp


# -- problems as scene files ----------------------------------------------------------------------
def write_scenes(mp: MbmPlan, folder: Path) -> list[dict[str, Any]]:
    """Every problem of the plan as a nopath scene YAML in ``folder``.

    Returns:
        One dict per problem: ``robot``, ``family``, ``index``, ``problem`` (its name) and
        ``path`` (the scene file), in robot, family and index order.
    """
    data = mbm_data_dir(mp.data)
    indices = None if mp.per_family is None else list(range(1, mp.per_family + 1))
    out = []
    for robot in mp.robots:
        files = mbm_robot(robot, data)
        for p in iter_mbm_problems(robot, data=data, families=list(mp.families), indices=indices):
            spec = moveit_scene_spec(p.scene, p.request, str(files.urdf.resolve()), str(files.srdf.resolve()),
                                     scene_source=p.scene_source, request_source=p.request_source,
                                     base=files.folder, name=p.name)
            path = folder / f"{p.name}.yaml"
            path.write_text(yaml.safe_dump(spec, sort_keys=False, default_flow_style=None, width=120),
                            encoding="utf-8")
            out.append({"robot": robot, "family": p.family, "index": p.index, "problem": p.name, "path": str(path)})
    return out


# -- the four ways ----------------------------------------------------------------------------------
def _env() -> dict[str, str]:
    """The children's environment: this copy of nopath first on ``PYTHONPATH``."""
    src = str(Path(__file__).resolve().parents[2])
    return dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p))


def cold_cli(command: str, scene: str | Path, budget: float) -> dict[str, Any]:
    """A fresh ``python -m nopath.cli solve|check SCENE --json`` with ``budget`` (s); its wall time and answer.

    Returns:
        ``{"wall_s", "exit_code", "verdict", "time_s", "reason", ...}`` (``solve`` also
        ``winner`` and ``rrt_time_s``); ``verdict`` ``"error"`` with the last line of its
        stderr when it printed no JSON object, or when it passed the budget by
        ``_GRACE_S`` and was stopped.
    """
    flag = "--time-limit" if command == "solve" else "--timeout"
    argv = [sys.executable, "-m", "nopath.cli", command, str(scene), flag, repr(float(budget)), "--json"]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(argv, capture_output=True, text=True, env=_env(), timeout=budget + _GRACE_S,
                              check=False)
    except subprocess.TimeoutExpired:
        return {"verdict": "error", "error": f"{command} {Path(scene).stem}: passed {budget + _GRACE_S:g} s"}
    out: dict[str, Any] = {"wall_s": time.perf_counter() - t0, "exit_code": proc.returncode}
    lines = [line for line in proc.stdout.splitlines() if line.startswith("{")]
    if not lines:
        err = proc.stderr.strip().splitlines()
        return {**out, "verdict": "error",
                "error": f"{command} {Path(scene).stem}: {err[-1] if err else f'exit code {proc.returncode}'}"}
    answer = json.loads(lines[-1])
    for key in ("verdict", "time_s", "reason", "winner", "rrt_time_s", "rrt_status", "startup_s"):
        if key in answer:
            out[key] = answer[key]
    return out


def rrt_baseline(scene_path: str | Path, time_limit: float, seed: int) -> dict[str, Any]:
    """RRT-Connect with one Python callback per state (the race's validity checking before issue 14).

    The state space, bounds and motion resolution (half the smallest cell) are
    :class:`~nopath.planning.ompl_space.JointSpace`'s on the scene's own grid; each state is
    checked by :meth:`~nopath.model.collision.LinkwiseChecker.is_free` from OMPL's
    ``isValid``, and a found path is re-checked every half cell. Seeds OMPL once: run it in a
    fresh process.

    Returns:
        ``status`` (OMPL's), ``solved``, ``time_s`` (OMPL's ``solve``, s), ``setup_s`` (scene,
        checker and OMPL set-up, s) and ``validity_calls``.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    from nopath.model.scene import load_scene
    from nopath.planning.ompl_planner import quiet_ompl
    from nopath.planning.ompl_space import JointSpace

    t0 = time.perf_counter()
    quiet_ompl()
    ou.RNG.setSeed(int(seed) + 1)  # OMPL refuses 0; once per process
    scene = load_scene(scene_path)
    checker = scene.checker()
    space = JointSpace(scene.grid())

    class PerState(ob.StateValidityChecker):  # type: ignore[misc]  # OMPL ships no stubs
        calls = 0

        def isValid(self, state: ob.State) -> bool:  # noqa: N802 - OMPL's name
            PerState.calls += 1
            return bool(checker.is_free(space.to_array(state)))

    si = ob.SpaceInformation(space.space)
    validity = PerState(si)
    si.setStateValidityChecker(validity)
    si.setStateValidityCheckingResolution(space.motion_resolution())
    si.setup()
    ss = space.simple_setup(si, scene.start, scene.goal)
    ss.setPlanner(og.RRTConnect(si))
    setup_s = time.perf_counter() - t0
    t1 = time.perf_counter()
    status = ss.solve(float(time_limit)).getStatus().name
    seconds = time.perf_counter() - t1
    solved = False
    if status == "EXACT_SOLUTION":
        path = space.path_to_array(ss.getSolutionPath())
        solved = not checker.in_collision(space.densify(path)).any()
        status = status if solved else "INVALID_PATH"
    return {"status": status, "solved": solved, "time_s": seconds, "setup_s": setup_s,
            "validity_calls": PerState.calls}


def task_rrt_alone(scene_path: str, time_limit: float, seed: int, validator: str) -> list[dict[str, Any]]:
    """RRT-Connect alone on a scene file, in a child: ``validator`` ``"default"`` (as the race runs
    it, :func:`nopath.planning.race.rrt_connect`) or ``"baseline"`` (:func:`rrt_baseline`).

    Returns:
        One run: ``verdict`` (``feasible`` with a checked path, else ``unknown``), ``status``,
        ``time_s`` (planning, s) and ``wall_s`` (scene loading, checker, set-up and planning, s).
    """
    if validator not in VALIDATORS:
        raise NopathError(f"validator: unknown value {validator!r}; valid: {', '.join(VALIDATORS)}")
    t0 = time.perf_counter()
    if validator == "baseline":
        out = rrt_baseline(scene_path, time_limit, seed)
    else:
        from nopath.model.scene import load_scene
        from nopath.planning.race import rrt_connect

        scene = load_scene(scene_path)
        status, path, seconds = rrt_connect(scene, time_limit, seed=seed)
        out = {"status": status, "solved": path is not None, "time_s": seconds}
    out.update(wall_s=time.perf_counter() - t0, validator=validator,
               verdict="feasible" if out["solved"] else "unknown")
    return [out]


def _run_problem(mp: MbmPlan, problem: dict[str, Any]) -> list[dict[str, Any]]:
    """The plan's ways (of the four) on one problem, one after the other; one run each."""
    path, budget = problem["path"], mp.budget_s
    runs = []
    if "race" in mp.modes:
        runs.append({**cold_cli("solve", path, budget), "mode": "race"})
    for validator in VALIDATORS:
        mode = "rrt" if validator == "default" else "rrt baseline"
        if mode in mp.modes:
            runs += [{**r, "mode": mode} for r in trial(task_rrt_alone, path, budget, mp.seed, validator,
                                                          limit=budget + _GRACE_S, validator=validator)]
    if "check" in mp.modes:
        runs.append({**cold_cli("check", path, budget), "mode": "check"})
    info = {k: problem[k] for k in ("robot", "family", "index", "problem")}
    return [{**r, **info, "suite": "mbm", "budget_s": budget, "seed": mp.seed} for r in runs]


# -- the tables -------------------------------------------------------------------------------------
def _p95(vals: list[float]) -> float | None:
    """The 95th percentile (linear interpolation), or ``None`` of nothing."""
    return float(np.percentile(vals, 95)) if vals else None


def _wrong(n: int) -> str:
    """The infeasible column: ``0``, or the count marked ``WRONG`` in bold."""
    return "0" if n == 0 else f"**{n} WRONG**"


def _cells(rs: list[dict[str, Any]]) -> list[Any]:
    """problems, solved, unknown, errors, infeasible, median and p95 wall of one group of runs."""
    walls = tb.values(rs, "wall_s")
    solved = sum(r.get("verdict") == "feasible" for r in rs)
    wrong = sum(r.get("verdict") == "infeasible" for r in rs)
    errors = sum(r.get("verdict") == "error" for r in rs)
    bound = "≥ " if solved < len(rs) else ""
    return [len(rs), f"{solved}/{len(rs)}", len(rs) - solved - wrong - errors, errors, _wrong(wrong),
            bound + tb.fmt(tb.median(walls)), bound + tb.fmt(_p95(walls))]


def _median_plan(rs: list[dict[str, Any]]) -> float | None:
    return tb.median(tb.values(rs, "time_s"))


def _targets(runs: list[dict[str, Any]], mp: MbmPlan) -> list[list[Any]]:
    """The targets of issue 14 that the plan's modes measure, as measured in these runs."""
    race = [r for r in runs if r.get("mode") == "race"]
    solved = sum(r.get("verdict") == "feasible" for r in race)
    wrong = sum(r.get("verdict") == "infeasible" for r in race)
    med = tb.median(tb.values(race, "wall_s"))
    rows = []
    if "race" in mp.modes:
        rows += [[f"race solves every problem ({mp.mode} mode), zero infeasible",
                  f"{solved}/{len(race)}, {_wrong(wrong)} infeasible", f"{len(race)}/{len(race)}, 0",
                  tb.met(bool(race) and solved == len(race) and wrong == 0)],
                 ["median wall of a cold `nopath solve` (s)", ("≥ " if solved < len(race) else "") + tb.fmt(med),
                  f"≤ {RACE_MEDIAN_TARGET_S:g}", tb.met(None if med is None else med <= RACE_MEDIAN_TARGET_S)]]
    cage = [r for r in runs if r.get("family") == _SPEEDUP_FAMILY]
    new = _median_plan([r for r in cage if r.get("mode") == "rrt"])
    old = _median_plan([r for r in cage if r.get("mode") == "rrt baseline"])
    if new is not None and old is not None:
        unsolved_old = any(r.get("verdict") != "feasible" for r in cage if r.get("mode") == "rrt baseline")
        unsolved_new = any(r.get("verdict") != "feasible" for r in cage if r.get("mode") == "rrt")
        ratio = old / new if new > 0 else math.inf
        rows.append([f"RRT-Connect alone on `{_SPEEDUP_FAMILY}`: median planning time, baseline / default "
                     f"({tb.fmt(old)} s / {tb.fmt(new)} s)",
                     tb.ratio(old, new, lower_bound=unsolved_old and not unsolved_new),
                     f"≥ {RRT_SPEEDUP_TARGET:g}x", tb.met(ratio >= RRT_SPEEDUP_TARGET and not unsolved_new)])
    elif {"rrt", "rrt baseline"} <= set(mp.modes):
        rows.append([f"RRT-Connect alone on `{_SPEEDUP_FAMILY}`, baseline / default", "- (no cage problem run)",
                     f"≥ {RRT_SPEEDUP_TARGET:g}x", "-"])
    return rows


def mbm_table(runs: list[dict[str, Any]], mp: MbmPlan) -> str:
    """The suite's markdown: a WRONG banner when any run answered ``infeasible``, one row per robot,
    family and mode (and per robot and mode over its families), then the targets."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in runs:
        groups.setdefault((str(r.get("robot")), str(r.get("family"))), []).append(r)
    head = ["robot", "family", "mode", "problems", "solved", "unknown", "errors", "infeasible (wrong)",
            "median wall (s)", "p95 wall (s)"]
    rows = []
    robots = list(dict.fromkeys(str(r.get("robot")) for r in runs))
    for robot in robots:
        fams = [f for (rb, f) in groups if rb == robot]
        for family in fams:
            for mode in MODES:
                rs = [r for r in groups[(robot, family)] if r.get("mode") == mode]
                if rs:
                    rows.append([robot, family, mode, *_cells(rs)])
        if len(fams) > 1:
            for mode in MODES:
                rs = [r for r in runs if r.get("robot") == robot and r.get("mode") == mode]
                if rs:
                    rows.append([robot, "**all**", mode, *_cells(rs)])
    wrong = [r for r in runs if r.get("verdict") == "infeasible"]
    md = ""
    if wrong:
        md += (f"**WRONG: {len(wrong)} `infeasible` answer(s) on feasible problems**: "
               + ", ".join(f"{r.get('problem')} ({r.get('mode')})" for r in wrong) + "\n\n")
    md += tb.table(head, rows)
    md += (f"\n{mp.budget_s:g} s per run, seed {mp.seed}. *race*: a cold `python -m nopath.cli solve SCENE "
           "--time-limit T --json`, wall seconds from the spawn to its exit (start-up included); *check*: the same "
           "with `check --timeout T` (the detector alone); *rrt*: RRT-Connect alone as the race runs it, *rrt "
           "baseline*: with one Python callback per state (the race's validity checking before issue 14), each in "
           "a fresh child of the bench's fork server (imports done; wall = scene loading, collision checker, OMPL "
           "set-up and planning). `≥`: some runs did not solve, so the time is a lower bound. Every "
           "MotionBenchMaker problem is feasible: an `infeasible` answer is wrong.\n")
    targets = _targets(runs, mp)
    if targets:  # none when only the detector alone ran
        md += "\n**Targets (issue 14)**\n\n" + tb.table(["what", "measured", "target", "met"], targets)
    return md


# -- the suite --------------------------------------------------------------------------------------
def run_mbm(mp: MbmPlan) -> SuiteResult:
    """Run the plan's problems in the four ways and tabulate them."""
    runs: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="nopath-mbm-") as tmp:
        problems = write_scenes(mp, Path(tmp))
        if not problems:
            raise BenchError(f"mbm: no problem matches robots {mp.robots}, families {mp.families}")
        if mp.warm_up:  # numba's disk cache warm for the commands timed (untimed)
            if "race" in mp.modes:
                cold_cli("solve", problems[0]["path"], 2.0)
            if "check" in mp.modes:
                cold_cli("check", problems[0]["path"], 2.0)
        for i, problem in enumerate(problems):
            rs = _run_problem(mp, problem)
            log.info("mbm %d/%d %s: %s", i + 1, len(problems), problem["problem"],
                     ", ".join(f"{r['mode']} {r.get('verdict')} {r.get('wall_s', float('nan')):.2f} s" for r in rs))
            runs += rs
    per = "all" if mp.per_family is None else str(mp.per_family)
    only = "" if mp.modes == MODES else f"; modes {', '.join(mp.modes)}"
    return SuiteResult("mbm", "MotionBenchMaker: race, RRT-Connect alone and the detector alone (issue 14)",
                       f"seed {mp.seed}; {per} problem(s) per family and robot{only}", mbm_table(runs, mp), runs)


def suite_mbm(plan: Plan, out: Path | None) -> SuiteResult:
    """The ``mbm`` suite of ``nopath bench``; a table saying so (and no runs but one note) when the
    data folder is missing (``nopath bench --suite mbm`` refuses that before any suite runs)."""
    mp = mbm_plan(plan)
    try:
        mbm_data_dir(mp.data)
    except NopathError as exc:
        return SuiteResult("mbm", "MotionBenchMaker (skipped: no data)", "-",
                           tb.table(["suite", "skipped because"], [["mbm", str(exc)]]),
                           [{"suite": "mbm", "skipped": str(exc)}])
    return run_mbm(mp)

