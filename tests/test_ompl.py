"""nopath inside OMPL: state space, status mapping, ptc latency, SimpleSetup and Benchmark."""

import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot

from nopath import load_scene
from nopath.planning.ompl_planner import STATUS_OF_VERDICT, BenchmarkRecorder, InfeasibilityPlanner, quiet_ompl
from nopath.planning.ompl_space import JointSpace

ROOT = Path(__file__).resolve().parents[1]
TORUS = ROOT / "data" / "scenes" / "two_link_torus.yaml"
SAME_COMPONENT_GOAL = [1.2, -0.5]


def _setup(scene, grid, goal=None):
    """SimpleSetup with nopath's planner; returns everything that must stay alive."""
    quiet_ompl()
    checker = scene.checker()
    js = JointSpace(grid)
    si, validity = js.space_information(checker)
    ss = js.simple_setup(si, scene.start, scene.goal if goal is None else goal)
    planner = InfeasibilityPlanner(si, js, checker)
    ss.setPlanner(planner)
    return ss, planner, js, si, validity, checker


def test_status_mapping():
    assert STATUS_OF_VERDICT == {"infeasible": "INFEASIBLE", "feasible": "EXACT_SOLUTION", "unknown": "TIMEOUT"}
    scene = load_scene(TORUS)
    ss, planner, *_keep = _setup(scene, scene.grid())
    assert ss.solve(5.0).getStatus().name == "INFEASIBLE"
    assert planner.last_result.verdict == "infeasible"
    ss2, planner2, *_keep2 = _setup(scene, scene.grid(), goal=SAME_COMPONENT_GOAL)
    assert ss2.solve(5.0).getStatus().name == "EXACT_SOLUTION"
    assert ss2.haveExactSolutionPath()
    path = ss2.getSolutionPath()
    assert path.getStateCount() >= 2


def test_second_solve_reads_the_new_query():
    scene = load_scene(TORUS)
    ss, planner, js, si, *_keep = _setup(scene, scene.grid())
    assert ss.solve(5.0).getStatus().name == "INFEASIBLE"
    s, g = si.allocState(), si.allocState()
    js.fill(s, scene.start)
    js.fill(g, SAME_COMPONENT_GOAL)
    ss.setStartAndGoalStates(s, g)
    assert ss.solve(5.0).getStatus().name == "EXACT_SOLUTION"


def test_ptc_cancellation_latency():
    # one component and 9 million cells: only ptc can end this solve
    scene = load_scene(TORUS)
    ss, *_keep = _setup(scene, scene.grid(3000), goal=SAME_COMPONENT_GOAL)
    t0 = time.perf_counter()
    status = ss.solve(0.3)
    elapsed = time.perf_counter() - t0
    assert status.getStatus().name == "TIMEOUT"
    assert elapsed < 0.3 + 0.2, elapsed


def test_state_space_matches_grid():
    scene = load_scene(ROOT / "data" / "scenes" / "s1.yaml")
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


def test_benchmark_log_has_nopath_properties(tmp_path):
    scene = load_scene(TORUS)
    ss, planner, js, si, validity, checker = _setup(scene, scene.grid())
    bench = ot.Benchmark(ss, "torus")
    bench.addPlanner(InfeasibilityPlanner(si, js, checker))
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
    rows = sqlite3.connect(db).execute(
        "select plannerConfigs.name, runs.status, runs.infeasibility_proven, runs.nopath_bitmap_cells "
        "from runs join plannerConfigs on runs.plannerid = plannerConfigs.id").fetchall()
    nopath_rows = [r for r in rows if "NoPath" in r[0]]
    rrt_rows = [r for r in rows if "RRTConnect" in r[0]]
    assert len(nopath_rows) == 2 and all(r[2] == 1 and r[3] == 36 * 36 for r in nopath_rows)
    assert len(rrt_rows) == 2 and all(r[2] == 0 for r in rrt_rows)
    # RRT-Connect cannot decide an infeasible query: it never reports an exact solution
    assert all(r[1] != 6 for r in rrt_rows)
