"""nopath inside OMPL: state space, status mapping, ptc cancellation, SimpleSetup and Benchmark."""

import logging
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot

import nopath
from nopath import load_scene
from nopath.planning.ompl_planner import BenchmarkRecorder, InfeasibilityPlanner, quiet_ompl, run_properties
from nopath.planning.ompl_space import JointSpace

ROOT = Path(__file__).resolve().parents[1]
TORUS = ROOT / "data" / "scenes" / "two_link_torus.yaml"
S1 = ROOT / "data" / "scenes" / "s1.yaml"
SAME_COMPONENT_GOAL = [1.2, -0.5]
#: On the torus at 14 cells per joint, the grid witness to SAME_COMPONENT_GOAL joins free
#: cell centres but one of its segments clips a post (checked in the test that uses it).
COARSE_UNVERIFIED = 14


def _setup(scene, grid, start=None, goal=None, **planner_kwargs):
    """SimpleSetup with nopath's planner; returns everything that must stay alive."""
    quiet_ompl()
    checker = scene.checker()
    js = JointSpace(grid)
    si, validity = js.space_information(checker)
    ss = js.simple_setup(si, scene.start if start is None else start, scene.goal if goal is None else goal)
    planner = InfeasibilityPlanner(si, js, checker, **planner_kwargs)
    ss.setPlanner(planner)
    return ss, planner, js, si, validity, checker


def _status(ss, seconds=5.0) -> str:
    return ss.solve(seconds).getStatus().name


def test_verdicts_map_to_statuses_and_agree_with_prove():
    scene = load_scene(TORUS)
    ss, planner, *_keep = _setup(scene, scene.grid())
    assert _status(ss) == "INFEASIBLE"
    assert planner.last_result.verdict == nopath.prove(scene).verdict == nopath.Verdict.INFEASIBLE
    assert not ss.haveSolutionPath()

    ss2, planner2, js, *_keep2 = _setup(scene, scene.grid(), goal=SAME_COMPONENT_GOAL)
    assert _status(ss2) == "EXACT_SOLUTION"
    assert planner2.last_result.verdict == nopath.Verdict.FEASIBLE and planner2.last_result.path_verified
    assert ss2.haveExactSolutionPath()
    path = js.path_to_array(ss2.getSolutionPath())
    assert np.allclose(path, planner2.last_result.path)


def test_second_solve_reads_the_new_query():
    scene = load_scene(TORUS)
    ss, planner, js, si, *_keep = _setup(scene, scene.grid())
    assert _status(ss) == "INFEASIBLE"
    s, g = si.allocState(), si.allocState()
    js.fill(s, scene.start)
    js.fill(g, SAME_COMPONENT_GOAL)
    ss.setStartAndGoalStates(s, g)
    assert _status(ss) == "EXACT_SOLUTION"


def _outside(scene, which):
    """The scene's start and goal with ``which`` moved past the first joint's upper limit."""
    grid = scene.grid()
    ends = {"start": np.array(scene.start, dtype=float), "goal": np.array(scene.goal, dtype=float)}
    assert not grid.wraps[0]
    ends[which][0] = grid.upper[0] + 1.0
    return ends


@pytest.mark.parametrize("case, expected", [
    ("start in collision", "INVALID_START"),
    ("goal in collision", "INVALID_GOAL"),
    ("start outside limits", "INVALID_START"),
    ("goal outside limits", "INVALID_GOAL"),
])
def test_invalid_start_and_goal_get_their_own_status(case, expected, caplog):
    if case.endswith("in collision"):
        scene = load_scene(TORUS)
        ends = {"start": scene.start, "goal": scene.goal, case.split()[0]: [0.0, 0.0]}  # link 1 on post_0
    else:
        scene = load_scene(S1)
        ends = _outside(scene, case.split()[0])
    ss, planner, *_keep = _setup(scene, scene.grid(), start=ends["start"], goal=ends["goal"])
    with caplog.at_level(logging.WARNING, logger="nopath.planning.ompl_planner"):
        assert _status(ss) == expected
    assert planner.last_result is None and not ss.haveSolutionPath()
    if case == "goal in collision":  # the structured error names the colliding links
        assert any("goal configuration is in collision (link1" in r.getMessage() for r in caplog.records)


class _AnyGoal(ob.GoalRegion):
    def distanceGoal(self, state):  # noqa: N802 - OMPL's name
        return 0.0


@pytest.mark.parametrize("kind", ["region", "states"])
def test_unsupported_goal_type(kind):
    scene = load_scene(TORUS)
    ss, planner, js, si, *_keep = _setup(scene, scene.grid())
    if kind == "region":
        goal = _AnyGoal(si)
    else:
        goal = ob.GoalStates(si)
        state = si.allocState()
        goal.addState(js.fill(state, scene.goal))
    ss.setGoal(goal)
    assert _status(ss, 1.0) == "UNRECOGNIZED_GOAL_TYPE"
    assert planner.last_result is None


def test_a_repaired_grid_witness_is_an_exact_solution():
    """At 14 cells the torus's grid path clips a post between cell centres; the detector's
    repair (detours on a finer lattice) makes it collision-free every half cell."""
    scene = load_scene(TORUS)
    grid = scene.grid(COARSE_UNVERIFIED)
    ss, planner, js, si, validity, checker = _setup(scene, grid, goal=SAME_COMPONENT_GOAL)
    assert _status(ss) == "EXACT_SOLUTION"
    res = planner.last_result
    assert res.verdict == nopath.Verdict.FEASIBLE and res.path_verified
    assert not checker.in_collision(grid.densify(res.path)).any()


def test_unverified_grid_witness_is_an_approximate_solution(monkeypatch):
    import nopath.proof.detector as detector_module
    from nopath.proof.witness import RepairLimits

    # no repair: the grid path through cell centres stays as it is, and clips a post
    monkeypatch.setattr(detector_module, "RepairLimits", lambda: RepairLimits(total_checks=0, replans=0))
    scene = load_scene(TORUS)
    grid = scene.grid(COARSE_UNVERIFIED)
    ss, planner, js, si, validity, checker = _setup(scene, grid, goal=SAME_COMPONENT_GOAL)
    assert _status(ss) == "APPROXIMATE_SOLUTION"
    res = planner.last_result
    assert res.verdict == nopath.Verdict.FEASIBLE and not res.path_verified
    assert checker.in_collision(grid.densify(res.path)).any()  # why it is only approximate
    assert ss.haveSolutionPath() and not ss.haveExactSolutionPath()


def test_ptc_ends_a_solve_that_cannot_finish():
    # one component and 9 million cells: only ptc can end this solve (its latency is the harness's to time)
    scene = load_scene(TORUS)
    ss, planner, *_keep = _setup(scene, scene.grid(3000), goal=SAME_COMPONENT_GOAL)
    assert _status(ss, 0.3) == "TIMEOUT"
    assert planner.last_result.verdict == nopath.Verdict.UNKNOWN


def test_state_space_matches_grid():
    scene = load_scene(S1)
    grid = scene.grid()
    js = JointSpace(grid)
    si, validity = js.space_information(scene.checker())
    st = si.allocState()
    js.fill(st, [3.0, 4.0, 4.0])  # theta wraps: 4 rad -> 4 - 2 pi
    assert np.allclose(js.to_array(st), [3.0, 4.0, 4.0 - 2 * np.pi])
    assert js.cell_index(np.array([0.5, 0.5, -np.pi + 1e-9])) == 0
    # segments are checked every half cell at most
    step = js.motion_resolution() * js.space.getMaximumExtent()
    assert step <= 0.5 * min(grid.step) + 1e-12


def test_run_properties_carry_the_ladder_level():
    scene = load_scene(TORUS)
    recorder = BenchmarkRecorder()
    for reduce in (True, False):
        ss, planner, *_keep = _setup(scene, scene.grid(), reduce=reduce, name=f"NoPath{int(reduce)}")
        assert _status(ss) == "INFEASIBLE"
        recorder.post_run(planner, None)
    (ladder,), (full,) = recorder.runs["NoPath1"], recorder.runs["NoPath0"]
    expected = nopath.prove(scene, ladder=True).proved_at
    assert expected is not None
    assert ladder["nopath proved at k INTEGER"] == str(expected)
    assert full["nopath proved at k INTEGER"] == "0"
    assert ladder["nopath verdict INTEGER"] == full["nopath verdict INTEGER"] == "0"
    assert run_properties(None) == {"infeasibility proven BOOLEAN": "0"}


def _benchmark_rows(tmp_path, columns: str, **planner_options):
    """Two runs each of nopath's planner and RRT-Connect on the torus in an ``ompl.tools.Benchmark``,
    logged with :class:`BenchmarkRecorder`, turned into a Planner Arena database by
    ``ompl_benchmark_statistics``: ``(planner name, *columns)`` of every run."""
    scene = load_scene(TORUS)
    ss, planner, js, si, validity, checker = _setup(scene, scene.grid())
    bench = ot.Benchmark(ss, "torus")
    bench.addPlanner(InfeasibilityPlanner(si, js, checker, **planner_options))
    bench.addPlanner(og.RRTConnect(si))
    recorder = BenchmarkRecorder()
    bench.setPostRunEvent(recorder.post_run)
    bench.benchmark(ot.Request(0.3, 4096.0, 2, 0.05, False, False, False))
    log = tmp_path / "torus.log"
    recorder.save(bench, str(log))
    db = tmp_path / "torus.db"
    stats = Path(ot.__file__).with_name("ompl_benchmark_statistics.py")
    out = subprocess.run([sys.executable, str(stats), str(log), "-d", str(db)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return sqlite3.connect(db).execute(
        f"select plannerConfigs.name, {columns} from runs join plannerConfigs on runs.plannerid = plannerConfigs.id"
    ).fetchall()


def test_benchmark_log_has_nopath_properties(tmp_path):
    scene = load_scene(TORUS)
    rows = _benchmark_rows(tmp_path, "runs.status, runs.infeasibility_proven, runs.nopath_bitmap_cells")
    nopath_rows = [r for r in rows if "NoPath" in r[0]]
    rrt_rows = [r for r in rows if "RRTConnect" in r[0]]
    assert len(nopath_rows) == 2 and all(r[2] == 1 and r[3] == scene.grid().size for r in nopath_rows)
    assert len(rrt_rows) == 2 and all(r[2] == 0 for r in rrt_rows)
    # RRT-Connect cannot decide an infeasible query: it never reports an exact solution
    assert all(r[1] != 6 for r in rrt_rows)


# -- certified answers (issue 12, item 6) ------------------------------------------------------

S2 = ROOT / "data" / "scenes" / "s2.yaml"
SPHERE_DELTA = ROOT / "data" / "scenes" / "sphere_delta.yaml"
#: The run properties a certified run adds (and an uncertified one never has).
CERTIFIED_KEYS = {"nopath certified BOOLEAN", "nopath certify reason STRING", "nopath finest cell width REAL",
                  "nopath distance queries INTEGER", "nopath clearance bound REAL"}


@pytest.mark.parametrize("path, reduce, clearance", [
    (TORUS, False, 0.0), (TORUS, True, 0.0), (S2, None, 0.0), (TORUS, False, 0.05), (S2, None, 0.02),
])
def test_a_certified_infeasible_stays_infeasible_with_the_certificate_in_the_run_properties(path, reduce,
                                                                                             clearance):
    scene = load_scene(path)
    ss, planner, *_keep = _setup(scene, scene.grid(), reduce=reduce, certify=True, clearance=clearance)
    assert _status(ss, 60.0) == "INFEASIBLE" and not ss.haveSolutionPath()
    res = planner.last_result
    assert res.certified is True and planner.last_certification.certified
    props = run_properties(res)
    assert CERTIFIED_KEYS <= set(props)
    assert props["infeasibility proven BOOLEAN"] == props["nopath certified BOOLEAN"] == "1"
    assert float(props["nopath finest cell width REAL"]) == max(res.finest_cell_width) > 0
    assert int(props["nopath distance queries INTEGER"]) == res.distance_queries > 0
    assert props["nopath certify reason STRING"] == res.certify_reason and "no path" in res.certify_reason
    assert props["nopath clearance bound REAL"] == ("" if clearance == 0 else repr(clearance))
    # the planner certifies what prove() certifies, on the same proof
    fresh = nopath.prove(scene, ladder=planner.reduce, certify=True, clearance=clearance)
    assert (fresh.certified, fresh.finest_cell_width, fresh.clearance_bound_m) == (
        res.certified, res.finest_cell_width, res.clearance_bound_m)


def test_a_certified_path_is_the_solution_path_and_passes_the_segment_test_without_bisection():
    from nopath.certify.distance import PairDistances
    from nopath.certify.segment import certify_path

    scene = load_scene(SPHERE_DELTA)
    ss, planner, js, *_keep = _setup(scene, scene.grid(), certify=True)
    assert _status(ss, 60.0) == "EXACT_SOLUTION" and ss.haveExactSolutionPath()
    res, cert = planner.last_result, planner.last_certification
    assert res.verdict == nopath.Verdict.FEASIBLE and res.certified and cert.path is not None
    path = js.path_to_array(ss.getSolutionPath())
    assert np.allclose(path, cert.path) and np.allclose(path[[0, -1]], [scene.start, scene.goal])
    distances = PairDistances(scene.robot, scene.obstacles)
    # every straight segment OMPL is handed passes as it is; the grid witness needed bisection
    assert certify_path(distances, path, max_depth=0).certified
    assert not certify_path(distances, res.path, max_depth=0).certified
    props = run_properties(res)
    assert props["nopath certified BOOLEAN"] == "1" and props["infeasibility proven BOOLEAN"] == "0"
    assert props["nopath clearance bound REAL"] == ""


def test_without_certify_the_run_properties_and_path_are_todays():
    scene = load_scene(TORUS)
    ss, planner, js, *_keep = _setup(scene, scene.grid(), goal=SAME_COMPONENT_GOAL)
    assert _status(ss) == "EXACT_SOLUTION"
    res = planner.last_result
    assert res.certified is None and planner.last_certification is None
    assert np.allclose(js.path_to_array(ss.getSolutionPath()), res.path)  # the witness itself
    assert set(run_properties(res)) == {
        "infeasibility proven BOOLEAN", "nopath verdict INTEGER", "nopath collision checks INTEGER",
        "nopath bitmap cells INTEGER", "nopath iterations INTEGER", "nopath speedup blocked INTEGER",
        "nopath proved at k INTEGER"}


def test_certify_options_are_checked():
    from nopath.exceptions import OptionsError

    scene = load_scene(TORUS)
    for bad in (-0.01, float("nan"), float("inf")):
        with pytest.raises(OptionsError, match="clearance must be a finite distance") as info:
            _setup(scene, scene.grid(), certify=True, clearance=bad)
        assert info.value.field == "clearance"
    with pytest.raises(OptionsError, match="give certify=True"):
        _setup(scene, scene.grid(), clearance=0.05)


def test_certified_properties_reach_the_benchmark_database(tmp_path):
    rows = _benchmark_rows(tmp_path, "runs.status, runs.nopath_certified, runs.nopath_certify_reason, "
                           "runs.nopath_finest_cell_width, runs.nopath_distance_queries, runs.nopath_clearance_bound",
                           name="NoPathCertified", certify=True, clearance=0.05)
    certified = [r for r in rows if "NoPathCertified" in r[0]]
    assert len(certified) == 2
    for _, status, ok, reason, width, queries, bound in certified:
        assert ok == 1 and "no path keeps 0.05 m of clearance" in reason
        assert width > 0 and queries > 0 and bound == 0.05
    assert all(r[2] is None and r[6] is None for r in rows if "RRTConnect" in r[0])


def test_ptc_that_fired_skips_the_certification():
    scene = load_scene(TORUS)
    ss, planner, *_keep = _setup(scene, scene.grid(3000), goal=SAME_COMPONENT_GOAL, certify=True)
    assert _status(ss, 0.3) == "TIMEOUT"
    res = planner.last_result
    assert res.verdict == nopath.Verdict.UNKNOWN and res.certified is False
    assert res.certify_reason == "the planner was stopped before the verdict was certified"
    assert run_properties(res)["nopath certified BOOLEAN"] == "0"
    assert run_properties(res)["nopath finest cell width REAL"] == ""
