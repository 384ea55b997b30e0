"""nopath.prove: the one entry point (the ladder rule, the start/goal checks, the budget),
and the Verdict / Result types it returns."""

import dataclasses
import json

import numpy as np
import pytest

import nopath
from nopath import ConfigurationError, Options, OptionsError, SceneError, Verdict
from nopath.model.scenes import bundled_scene


def test_the_ladder_rule():
    assert not nopath.uses_ladder(nopath.LADDER_ABOVE)
    assert nopath.uses_ladder(nopath.LADDER_ABOVE + 1)
    assert nopath.uses_ladder(2, max_k=1) and nopath.uses_ladder(2, True)
    assert not nopath.uses_ladder(7, False)


def test_max_k_without_the_ladder_is_refused():
    with pytest.raises(OptionsError, match="cannot be combined with ladder=False") as info:
        nopath.uses_ladder(7, False, 3)
    assert info.value.field == "max_k" and info.value.value == 3


def test_prove_applies_the_ladder_by_the_number_of_joints():
    small = nopath.prove(nopath.load_scene(bundled_scene("two_link_torus")))
    assert small.verdict is Verdict.INFEASIBLE and not small.ladder and "levels" not in small.to_dict()
    big = nopath.prove(nopath.load_scene(bundled_scene("s7")))
    assert big.ladder and big.proved_at is not None and big.to_dict()["proved_at"] == big.proved_at
    assert big.verdict is Verdict.INFEASIBLE and len(big.levels) >= big.proved_at - 1


def test_bad_start_and_goal_say_which_joint_and_why():
    scene = nopath.load_scene(bundled_scene("s1"))  # x, y within bounds
    x = scene.robot.joints[0]
    off = np.array(scene.start, dtype=float)
    off[0] = x.upper + 1.0
    with pytest.raises(ConfigurationError) as info:
        nopath.prove(dataclasses.replace(scene, start=off))
    err = info.value
    assert err.which == "start" and err.joint == x.name and err.value == pytest.approx(x.upper + 1.0)
    assert err.limits == (pytest.approx(x.lower), pytest.approx(x.upper))
    with pytest.raises(ConfigurationError) as info:
        nopath.prove(dataclasses.replace(scene, goal=np.asarray(scene.goal)[:1]))
    assert info.value.which == "goal" and "expected" in str(info.value)


def test_a_goal_in_collision_names_the_pair():
    scene = nopath.load_scene(bundled_scene("two_link_torus"))
    grid = scene.grid()
    cells = grid.unravel(np.arange(grid.size))
    hits = scene.checker().first_hits(grid.centres(cells))
    bad = grid.centres(cells[hits >= 0][:1])[0]
    with pytest.raises(ConfigurationError) as info:
        nopath.prove(dataclasses.replace(scene, goal=bad))
    assert info.value.which == "goal" and info.value.collision and info.value.collision in str(info.value)


def test_the_budget_is_an_option():
    with pytest.raises(OptionsError) as info:
        Options(timeout=0.0)
    assert info.value.field == "timeout"


def test_verdicts_print_and_serialise_as_their_values():
    assert str(Verdict.FEASIBLE) == "feasible" and f"{Verdict.UNKNOWN:>8}" == " unknown"
    assert json.dumps({"v": Verdict.INFEASIBLE}) == '{"v": "infeasible"}'
    assert Verdict("infeasible") is Verdict.INFEASIBLE and Verdict.INFEASIBLE.decided
    assert not Verdict.UNKNOWN.decided
    with pytest.raises(ValueError):
        Verdict("maybe")


def test_an_unknown_bundled_scene_lists_the_bundled_ones():
    with pytest.raises(SceneError, match="no bundled scene 'nope'; bundled: .*s2"):
        bundled_scene("nope")
    assert bundled_scene("s2.yaml") == bundled_scene("s2") == nopath.scenes_dir() / "s2.yaml"
