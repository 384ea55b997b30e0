"""``nopath solve --certify`` and :mod:`nopath.planning.certified_race` (issue 12, items 3 and 6).

The race's answer is certified within its time limit: a feasible path by the segment
test (rerouted where it fails), an infeasible verdict by certified-blocked cells; a
certified answer's certificate is accepted by ``nopath verify``; a path that does not
pass the segment test is never reported certified.
"""

import json
import math

import numpy as np
import pytest

from bundled import SAME_COMPONENT_GOAL, TORUS
from nopath.certify.distance import PairDistances
from nopath.certify.segment import certify_path
from nopath.cli import main
from nopath.model.scene import load_scene
from nopath.model.scenes import bundled_scene
from nopath.planning.certified_race import certify_rerouted, race_certified

LONGWAY3 = bundled_scene("longway3")


def _solve(capsys, *argv: str) -> tuple[int, dict]:
    code = main(["solve", *argv, "--certify", "--json"])
    return code, json.loads(capsys.readouterr().out)


def _verify(capsys, path) -> tuple[int, str]:
    capsys.readouterr()
    code = main(["verify", str(path)])
    return code, capsys.readouterr().out


def test_a_feasible_answer_is_certified_and_its_certificate_accepted(tmp_path, capsys):
    cert = tmp_path / "path.json"
    code, data = _solve(capsys, str(LONGWAY3), "--time-limit", "30", "--certificate", str(cert))
    assert code == 0 and data["verdict"] == "feasible" and data["certified"] is True
    assert data["certified_side"] in ("rrt_connect", "nopath") and data["distance_queries"] > 0
    assert "segment test" in data["certify_reason"] and len(data["finest_cell_width"]) == 3
    written = json.loads(cert.read_text())
    assert written["verdict"] == "feasible"
    assert np.allclose(written["path"], data["path"])  # what is returned is what was certified
    code, out = _verify(capsys, cert)
    assert code == 0 and out.startswith("ACCEPTED")


def test_an_infeasible_answer_is_certified_and_its_certificate_accepted(tmp_path, capsys):
    cert = tmp_path / "proof.json"
    code, data = _solve(capsys, str(TORUS), "--time-limit", "30", "--certificate", str(cert))
    assert code == 0 and data["verdict"] == "infeasible" and data["certified"] is True
    assert data["certified_side"] is None and data["clearance_bound_m"] is None
    assert data["finest_cell_width"] and data["distance_queries"] > 0
    assert json.loads(cert.read_text())["blocked"]
    code, out = _verify(capsys, cert)
    assert code == 0 and out.startswith("ACCEPTED") and "no path exists" in out


def test_a_clearance_verdict_reports_its_bound(tmp_path, capsys):
    cert = tmp_path / "eps.json"
    code, data = _solve(capsys, str(TORUS), "--time-limit", "30", "--clearance", "0.05", "--certificate", str(cert))
    assert code == 0 and data["certified"] is True and data["clearance_bound_m"] == 0.05
    code, out = _verify(capsys, cert)
    assert code == 0 and "no path keeps 0.05 m of clearance" in out


def test_the_text_report_says_certified(capsys):
    assert main(["solve", str(LONGWAY3), "--time-limit", "30", "--certify"]) == 0
    out = capsys.readouterr().out
    assert "certified:     yes" in out and "segment test" in out


def test_without_certify_the_json_has_no_certification(capsys):
    assert main(["solve", str(TORUS), "--time-limit", "30", "--json"]) == 0
    assert "certified" not in json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("argv, words", [
    (["--certificate", "x.json"], "--certificate writes a certified answer's proof; give --certify"),
    (["--clearance", "0.1"], "--clearance is a certified verdict; give --certify"),
    (["--certify", "--clearance", "-1"], "--clearance must be a finite distance >= 0 (m), got -1.0"),
    (["--certify", "--clearance", "nan"], "--clearance must be a finite distance >= 0 (m), got nan"),
])
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, argv, words):
    assert main(["solve", str(TORUS), *argv]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.json").exists()


def test_race_certified_refuses_a_bad_clearance():
    from nopath.exceptions import OptionsError

    with pytest.raises(OptionsError, match="clearance"):
        race_certified(load_scene(TORUS), 1.0, clearance=math.inf)


# -- a path that fails the segment test is never certified -----------------------------------------

@pytest.fixture(scope="module")
def torus():
    scene = load_scene(TORUS)
    return scene, PairDistances(scene.robot, scene.obstacles)


def test_no_path_of_a_certified_infeasible_scene_is_certified(torus):
    """The torus's start and goal are certified separated: whatever a rerouting does to a path
    between them, it must not come out certified."""
    scene, distances = torus
    for m in (2, 5, 40):
        path = np.linspace(scene.start, scene.goal, m)
        out = certify_rerouted(distances, path, rng=np.random.default_rng(m))
        assert not out.certified and out.failed_segment is not None and "segment" in out.reason


def test_a_waypoint_moved_into_an_obstacle_fails_the_test_and_is_rerouted_around_it(torus):
    """A path whose middle waypoint lies inside an obstacle fails the plain segment test; the
    rerouted path keeps start and goal and every one of its segments passes the test on its own."""
    scene, distances = torus
    bad = np.array([1.1236, -1.0])
    assert (distances.clearance(bad) <= 0).any()
    path = np.array([scene.start, bad, SAME_COMPONENT_GOAL])
    assert not certify_path(distances, path).certified
    out = certify_rerouted(distances, path, rng=np.random.default_rng(0))
    assert out.certified and out.rerouted == 1
    wp = out.waypoints
    assert np.array_equal(wp[0], scene.start) and np.array_equal(wp[-1], SAME_COMPONENT_GOAL)
    assert not any(np.array_equal(w, bad) for w in wp)
    assert all(certify_path(distances, wp[i:i + 2], max_depth=0).certified for i in range(len(wp) - 1))


def test_a_colliding_goal_is_never_certified(torus):
    scene, distances = torus
    inside = np.array([1.1236, -1.0])
    out = certify_rerouted(distances, np.array([scene.start, inside]), rng=np.random.default_rng(0))
    assert not out.certified and out.failed_segment == 0


def test_no_time_left_certifies_nothing(torus):
    scene, distances = torus
    path = np.array([scene.start, SAME_COMPONENT_GOAL])
    assert certify_path(distances, path).certified
    out = certify_rerouted(distances, path, rng=np.random.default_rng(0), deadline=0.0)
    assert not out.certified and "time limit" in out.reason
