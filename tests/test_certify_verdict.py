"""nopath.certify.verdict through prove(..., certify=True) and ``nopath check --certify``: what a
certified verdict says on bundled scenes whose truth is known."""

import json

import pytest

import nopath
from bundled import TORUS
from nopath.cli import main
from nopath.model.scenes import bundled_scene


def test_s2_is_certified_infeasible_by_joint_one_alone():
    res = nopath.prove(nopath.load_scene(bundled_scene("s2")), certify=True)
    assert res.verdict == "infeasible" and res.certified is True
    assert len(res.finest_cell_width) == 1 and res.distance_queries > 0


def test_the_torus_at_10_degrees_is_certified_infeasible():
    res = nopath.prove(nopath.load_scene(TORUS), certify=True)
    assert res.verdict == "infeasible" and res.certified is True


def test_the_torus_at_30_degrees_is_not_certified_feasible():
    """At 12 cells the bitmap joins the torus's components (a wrong `feasible`): its path cannot
    pass the segment test, so the verdict is not certified (issue 12's target)."""
    scene = nopath.load_scene(TORUS)
    res = nopath.prove(scene, grid=scene.grid(12), certify=True)
    assert res.verdict == "feasible" and res.certified is False


def test_a_feasible_witness_is_certified_continuously_collision_free():
    res = nopath.prove(nopath.load_scene(bundled_scene("sphere_delta")), certify=True)
    assert res.verdict == "feasible" and res.path_verified and res.certified is True


def test_without_certify_the_json_is_unchanged():
    res = nopath.prove(nopath.load_scene(bundled_scene("s2")))
    assert res.certified is None and "certified" not in res.to_dict()


def test_check_certify_json_and_text(capsys):
    path = str(bundled_scene("s2"))
    assert main(["check", path, "--certify", "--no-delta-check", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["certified"] is True and d["distance_queries"] > 0 and d["clearance_bound_m"] is None
    assert main(["check", path, "--certify", "--clearance", "0.01", "--no-delta-check", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["certified"] is True and d["clearance_bound_m"] == pytest.approx(0.01)
    assert main(["check", path, "--certify", "--no-delta-check"]) == 0
    assert "certified:        yes" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [["--clearance", "0.01"], ["--certify", "--clearance", "-1"],
                                  ["--certify", "--clearance", "nan"]])
def test_bad_clearance_is_refused(capsys, argv):
    assert main(["check", str(bundled_scene("s2")), "--no-delta-check", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nopath: error:") and "--clearance" in err and len(err.strip().splitlines()) == 1
