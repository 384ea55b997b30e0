"""The ``nopath`` command line: JSON contract, exit codes, and one-line errors for bad input."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from nopath.cli import main

ROOT = Path(__file__).resolve().parents[1]
TORUS = str(ROOT / "data" / "scenes" / "two_link_torus.yaml")
JSON_KEYS = {"verdict", "reason", "resolution", "cells", "collision_checks", "iterations", "time_s",
             "segmentation_time_s", "seed"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_contract(capsys):
    code, out, _ = run(capsys, "check", TORUS, "--json", "--seed", "4")
    assert code == 0
    data = json.loads(out)
    assert JSON_KEYS <= set(data)
    assert data["verdict"] == "infeasible"
    assert data["resolution"] == [36, 36]
    assert data["cells"] == 36 * 36
    assert data["seed"] == 4
    assert 0 < data["collision_checks"] <= data["cells"]


def test_feasible_at_coarse_resolution_returns_a_path(capsys):
    # The paper's Fig. 2e: at 30 deg the bitmap wrongly joins the three components.
    code, out, _ = run(capsys, "check", TORUS, "--resolution", "12", "--json")
    data = json.loads(out)
    assert code == 0 and data["verdict"] == "feasible"
    assert len(data["path"]) >= 2


def test_text_output_and_step(capsys):
    code, out, _ = run(capsys, "check", TORUS, "--step", "5")
    assert code == 0
    assert "INFEASIBLE" in out and "72x72" in out


def test_unknown_exit_code_on_timeout(tmp_path, capsys):
    # S4 needs more than one iteration of Algorithm 1; the budget ends the first
    code, out, _ = run(capsys, "check", str(ROOT / "data" / "scenes" / "s4.yaml"), "--timeout", "0.001", "--json")
    assert code == 3
    data = json.loads(out)
    assert data["verdict"] == "unknown" and "time budget" in data["reason"]


def _scene(tmp_path, text):
    p = tmp_path / "scene.yaml"
    p.write_text(text)
    return str(p)


GOOD = Path(TORUS).read_text()


@pytest.mark.parametrize("text,needle", [
    ("robot: [unclosed\n", "is not valid YAML at line"),
    (GOOD.replace("type: planar_chain", "type: hovercraft"), "unknown robot type 'hovercraft'"),
    (GOOD.replace("start: [1.0472, 0.5]", "start: [1.0472, 0.5, 0.1]"), "field 'start'"),
    (GOOD.replace("goal: [3.1416, -0.5]", "goal: [3.1416]"), "field 'goal'"),
    (GOOD.replace("resolution: 36", "resolution: 0"), "whole numbers from 1"),
    (GOOD.replace("resolution: 36", "resolution: -4"), "whole numbers from 1"),
    (GOOD.replace("shape: cylinder", "shape: donut"), "unknown shape 'donut'"),
    (GOOD.replace("size: [0.16, 0.16], position: [0.6, 0.0]", "size: [0.16, -1], position: [0.6, 0.0]"), "obstacles[0].size"),
    (GOOD + "joints: {bounds: {elbow: [0, 1]}}\n", "unknown joint 'elbow'"),
    (GOOD.replace("start: [1.0472, 0.5]", "start: [0.0, 0.0]"),
     "start configuration is in collision (link1 against obstacle 'post_0') at start = [0, 0]"),
])
def test_bad_scene_gives_one_line_error(tmp_path, capsys, text, needle):
    code, out, err = run(capsys, "check", _scene(tmp_path, text))
    assert code == 2, err
    assert "Traceback" not in err
    lines = [l for l in err.splitlines() if l.startswith("nopath: error")]
    assert len(lines) == 1 and needle in lines[0], err


def test_goal_outside_joint_limits(tmp_path, capsys):
    text = GOOD + "joints: {bounds: {joint2: [-0.4, 1.0]}}\n"
    code, _, err = run(capsys, "check", _scene(tmp_path, text))
    assert code == 2 and "goal[1] ('joint2') = -0.5 lies outside the joint's limits [-0.4, 1]" in err
    assert err.strip().endswith("(scene file '" + str(tmp_path / "scene.yaml") + "')")


def test_missing_file_and_bad_flags(tmp_path, capsys):
    code, _, err = run(capsys, "check", str(tmp_path / "nope.yaml"))
    assert code == 2 and "does not exist" in err
    code, _, err = run(capsys, "check", TORUS, "--ns", "0")
    assert code == 2 and "ns must be a positive integer" in err
    code, _, err = run(capsys, "check", TORUS, "--timeout", "-1")
    assert code == 2 and "timeout must be positive" in err
    code, _, err = run(capsys, "check", TORUS, "--resolution", "0")
    assert code == 2 and "--resolution" in err


def test_grid_too_large_is_refused(capsys):
    code, _, err = run(capsys, "check", TORUS, "--resolution", "10000000")
    assert code == 2
    assert "GB" in err and "use fewer cells per joint" in err


def test_unknown_robot_name(tmp_path, capsys):
    text = """
robot: {type: example_robot_data, name: r2d2}
start: [0]
goal: [0]
"""
    code, _, err = run(capsys, "check", _scene(tmp_path, text))
    assert code == 2 and "unknown robot 'r2d2'" in err and "kinova" in err


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "nopath.cli", "check", TORUS, "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["verdict"] == "infeasible"


def test_errors_about_the_scene_name_its_file(tmp_path, capsys):
    path = _scene(tmp_path, GOOD.replace("start: [1.0472, 0.5]", "start: [0.0, 0.0]"))
    code, _, err = run(capsys, "check", path, "--no-delta-check")
    assert code == 2
    assert err.strip() == (f"nopath: error: start configuration is in collision (link1 against obstacle 'post_0') "
                           f"at start = [0, 0]; give a collision-free start (rad / m, one value per active joint) "
                           f"(scene file '{path}')")
    code, _, err = run(capsys, "check", TORUS, "--resolution", "10000000", "--no-delta-check")
    assert code == 2 and err.startswith(f"nopath: error: {TORUS}: the C-space bitmap at --resolution 10000000 ")
    code, _, err = run(capsys, "check", TORUS, "--step", "1e-300")
    assert code == 2 and err.startswith(f"nopath: error: {TORUS}: field '--step': a step of 1e-300 deg")


def test_solve_json_reports_the_ladders_proved_at_and_levels(capsys):
    """Issue 14: `solve --json` carries the detector's `proved_at` and `levels` at the top,
    as `check --json` does (a 7-DOF Panda variant that link 1 alone proves infeasible)."""
    scene = str(ROOT / "data" / "scenes" / "mbm_infeasible" / "panda_table_post.yaml")
    code, out, _ = run(capsys, "solve", scene, "--json", "--time-limit", "30")
    data = json.loads(out)
    assert code == 0 and data["verdict"] == "infeasible" and data["winner"] == "nopath"
    assert data["proved_at"] == 1 and [lv["k"] for lv in data["levels"]] == [1]
    assert data["levels"][0]["verdict"] == "infeasible" and data["levels"][0]["checks"] > 0
    code, out, _ = run(capsys, "solve", scene, "--time-limit", "30")
    assert code == 0 and "ladder:        k = 1 infeasible (proved at k = 1)" in out


def test_solve_json_has_no_ladder_fields_without_the_ladder(capsys):
    code, out, _ = run(capsys, "solve", TORUS, "--json", "--time-limit", "10")
    data = json.loads(out)
    assert code == 0 and "proved_at" not in data and "levels" not in data
