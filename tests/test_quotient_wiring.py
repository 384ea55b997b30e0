"""The quotient ladder behind `nopath check`, the OMPL planner, the race and the oracle (6/7-DOF)."""

import json
from pathlib import Path

import numpy as np
import pytest

import nopath
from nopath import load_scene
from nopath.cli import main
from nopath.resolution.check import compare
from nopath.planning.ompl_planner import InfeasibilityPlanner, quiet_ompl
from nopath.planning.ompl_space import JointSpace
from nopath.planning.oracle import Oracle
from nopath.quotient import LadderOptions, ladder_problem, project_cells, sub_grid
from nopath.planning.race import race
from nopath.planning.worker import warm_up
from nopath.proof.detector import Options

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"
S7, S8 = str(SCENES / "s7.yaml"), str(SCENES / "s8.yaml")
TORUS = str(SCENES / "two_link_torus.yaml")


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _same_as_prove(d, scene_file, **kwargs):
    """The CLI's JSON agrees with :func:`nopath.prove` on the same problem (the CLI's default options)."""
    scene = load_scene(scene_file)
    res = nopath.prove(scene, options=Options(timeout=60.0), **kwargs)
    assert res.ladder and d["verdict"] == res.verdict.value and d["proved_at"] == res.proved_at
    assert d["resolution"] == list(scene.grid().shape) == list(res.resolution)
    assert [(lv["k"], lv["verdict"]) for lv in d["levels"]] == [(lv.k, str(lv.verdict)) for lv in res.levels]
    return res


def test_check_uses_the_ladder_above_five_joints(capsys):
    code, out, _ = _run(capsys, "check", S7, "--json", "--no-delta-check")
    d = json.loads(out)
    res = _same_as_prove(d, S7)  # no ladder asked for: six joints run it
    assert code == 0 and res.verdict == nopath.Verdict.INFEASIBLE
    assert [lv["k"] for lv in d["levels"]] == list(range(1, res.proved_at + 1))
    assert d["collision_checks"] == sum(lv["checks"] for lv in d["levels"])
    assert d["levels"][-1]["resolution"] == d["resolution"][:res.proved_at]


def test_max_k_bounds_the_ladder(capsys):
    code, out, _ = _run(capsys, "check", S8, "--max-k", "2", "--json", "--no-delta-check")
    d = json.loads(out)
    res = _same_as_prove(d, S8, max_k=2)
    assert code == (0 if res.decided else 3)
    assert [lv["k"] for lv in d["levels"]] == [1, 2]
    full = nopath.prove(load_scene(S8), options=Options(timeout=60.0))
    assert full.proved_at is not None and full.proved_at > 2  # so k <= 2 cannot prove it
    assert res.verdict == nopath.Verdict.UNKNOWN and res.proved_at is None


@pytest.mark.parametrize("argv, needle", [
    (("--max-k", "8"), "--max-k must be from 1 to 7"),
    (("--max-k", "0"), "--max-k must be from 1 to 7"),
    (("--max-k", "3", "--no-ladder"), "cannot be combined"),
])
def test_bad_max_k(capsys, argv, needle):
    code, _, err = _run(capsys, "check", S8, *argv)
    assert code == 2 and needle in err and "Traceback" not in err


def test_ladder_on_a_small_robot_on_request(capsys):
    # the 2-joint torus: link 1 alone already meets the posts on the way round
    code, out, _ = _run(capsys, "check", TORUS, "--max-k", "2", "--json", "--no-delta-check")
    d = json.loads(out)
    code_full, out_full, _ = _run(capsys, "check", TORUS, "--json", "--no-delta-check")
    assert code == code_full == 0 and d["verdict"] == json.loads(out_full)["verdict"] == "infeasible"
    assert d["proved_at"] in (1, 2) and d["levels"][-1]["k"] == d["proved_at"]


def test_delta_check_warns_on_a_coarse_grid(capsys):
    code, out, err = _run(capsys, "check", TORUS, "--resolution", "12", "--json")
    d = json.loads(out)
    assert code == 0 and "coarser than delta*" in err
    assert d["coarser_than_delta_star"] == ["joint1", "joint2"] and 0 < d["delta_star_deg"] < 30
    scene = load_scene(TORUS)
    fine = compare(scene, scene.grid(step_deg=0.9 * d["delta_star_deg"]))
    assert fine is not None and not fine.too_coarse and fine.cached  # second use comes from the cache


def test_project_cells_matches_the_sub_grid():
    scene = load_scene(S7)
    grid = scene.grid()
    rng = np.random.default_rng(0)
    idx = rng.integers(0, 36, size=(50, 6))
    flat = grid.ravel(idx)
    sub = sub_grid(grid, 3)
    assert np.array_equal(project_cells(flat, grid, 3), sub.ravel(idx[:, :3]))


def test_level_states_are_reused_across_queries():
    scene = load_scene(S7)
    states = {}
    first = ladder_problem(scene.robot, scene.obstacles, scene.grid(), scene.start, scene.goal,
                           LadderOptions(), states=states)
    second = ladder_problem(scene.robot, scene.obstacles, scene.grid(), scene.start, scene.goal,
                            LadderOptions(), states=states)
    assert first.proved_at == second.proved_at == 3
    assert sorted(states) == [1, 2, 3]
    # levels 1 and 2 know their cells now: far fewer checks there
    assert second.levels[1].checks < first.levels[1].checks / 5


def test_ompl_planner_reduces_a_7dof_space():
    quiet_ompl()
    scene = load_scene(S8)
    grid = scene.grid()
    checker = scene.checker()
    js = JointSpace(grid)
    si, validity = js.space_information(checker)
    ss = js.simple_setup(si, scene.start, scene.goal)
    planner = InfeasibilityPlanner(si, js, checker)
    ss.setPlanner(planner)
    assert planner.reduce
    assert ss.solve(30.0).getStatus().name == "INFEASIBLE"
    assert planner.last_result.ladder and planner.last_result.proved_at == nopath.prove(scene).proved_at
    assert planner.last_result.cells == grid.size and planner.last_result.collision_checks > 0
    del validity


def test_race_and_oracle_reduce_internally():
    warm_up()
    scene = load_scene(S8)
    res = race(scene, 30.0, seed=0)
    assert res.verdict == "infeasible" and res.winner == "nopath"
    assert res.detector.resolution == (36,) * 7
    feasible = load_scene(SCENES / "s8_feasible.yaml")
    res = race(feasible, 30.0, seed=0)
    assert res.verdict == "feasible" and res.winner == "rrt_connect"
    with Oracle(scene) as oracle:
        a = oracle.query(scene.start, scene.goal, 30.0)
        b = oracle.query(scene.start, scene.goal, 30.0)
        assert a.verdict == b.verdict == "infeasible"
        assert oracle.state is None  # no full 7-D bitmap anywhere
