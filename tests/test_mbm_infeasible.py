"""The infeasible MotionBenchMaker-like variants (issue 14, item 5): valid queries, each proved
infeasible at the level its written argument names.

Every scene in ``data/scenes/mbm_infeasible/`` says in its comment header why no path
exists and ends with "The ladder proves it at k = K": the test holds the ladder to it.
"""

import functools
import re
from pathlib import Path

import numpy as np
import pytest

import nopath
from nopath import load_scene
from nopath.model.scenes import bundled_scene, scenes_dir
from nopath.proof.detector import Options
from nopath.proof.ends import check_ends
from nopath.quotient import subchain_checker

FOLDER = Path(__file__).resolve().parents[1] / "data" / "scenes" / "mbm_infeasible"
VARIANTS = sorted(p.stem for p in FOLDER.glob("*.yaml"))


def _header(path: Path) -> str:
    lines = path.read_text(encoding="utf-8").splitlines()
    return " ".join(ln[1:].strip() for ln in lines if ln.startswith("#"))


@functools.lru_cache(maxsize=None)
def _scene(name: str) -> nopath.Scene:
    return load_scene(FOLDER / f"{name}.yaml")


def test_there_are_ten_panda_and_ur5_variants_with_an_argument_each():
    assert len(VARIANTS) >= 10
    robots = {_scene(name).robot.name.split("[")[0] for name in VARIANTS}
    assert len(robots) == 2, robots  # the Panda and the UR5 of example-robot-data
    for name in VARIANTS:
        head = _header(FOLDER / f"{name}.yaml")
        assert "Infeasible" in head and re.search(r"The ladder proves it at k = [123]\.", head), name


@pytest.mark.parametrize("name", VARIANTS)
def test_start_and_goal_are_within_limits_and_collision_free(name):
    scene = _scene(name)
    lower = np.array([j.lower for j in scene.robot.joints])
    upper = np.array([j.upper for j in scene.robot.joints])
    for q in (scene.start, scene.goal):
        assert np.all(lower <= q) and np.all(q <= upper), (name, q)
    check_ends(scene.checker(1), scene.grid(), scene.start, scene.goal)  # raises on a collision
    assert scene.robot.ndim in (6, 7)  # a 6- or 7-DOF arm: the ladder's case


@pytest.mark.parametrize("name", VARIANTS)
def test_each_variant_is_proved_at_the_level_its_argument_names(name):
    scene = _scene(name)
    k = int(re.search(r"The ladder proves it at k = (\d)", _header(FOLDER / f"{name}.yaml")).group(1))
    res = nopath.prove(scene, options=Options(timeout=30.0))
    assert res.verdict == nopath.Verdict.INFEASIBLE and res.proved_at == k, (name, res.reason)
    # the proof's level: links 1..k alone separate the projected start and goal
    assert res.levels[-1].k == k and res.levels[-1].verdict == nopath.Verdict.INFEASIBLE
    checker = subchain_checker(scene.robot, scene.obstacles, k, 1)
    assert checker.is_free(scene.start[:k]) and checker.is_free(scene.goal[:k])


def test_link_one_blocks_joint_one_between_start_and_goal_in_the_post_scenes():
    """The level-1 arguments rest on one fact each: link 1 alone collides at a joint-1 angle
    between the start's and the goal's (intermediate value theorem)."""
    for name, q1 in (("panda_table_post", 0.0), ("panda_shelf_post", np.pi / 2)):
        scene = _scene(name)
        assert min(scene.start[0], scene.goal[0]) < q1 < max(scene.start[0], scene.goal[0])
        assert not subchain_checker(scene.robot, scene.obstacles, 1, 1).is_free(np.array([q1])), name


def test_variants_are_found_by_name_and_do_not_join_the_bundled_list():
    path = bundled_scene("mbm_infeasible/ur5_partition")
    assert path.is_file() and path.parent.name == "mbm_infeasible"
    assert not any(p.parent.name == "mbm_infeasible" for p in scenes_dir().glob("*.yaml"))


def test_a_delta_star_finer_than_any_grid_is_still_estimated_and_cached():
    """ur5_table_hole's delta* (about 0.14 deg) asks for more cells than a grid can index; the
    estimate used to fail there and was never cached, so every `nopath check` of the scene
    spent the rest of its budget estimating it again (issue 14's 5 s target). 8 points per
    face instead of `nopath check`'s 50 (a sixth of the time) give a delta* as fine: its
    grid would still need more cells than an int64 index counts."""
    from nopath.resolution.check import compare

    scene = _scene("ur5_table_hole")
    first = compare(scene, scene.grid(), samples=8)
    assert first is not None and first.delta_deg is not None and 0 < first.delta_deg < 1.0
    assert first.too_coarse
    spans = [np.degrees(j.upper - j.lower) for j in scene.robot.joints]
    assert np.prod([np.ceil(span / first.delta_deg) for span in spans]) > 2.0**63
    again = compare(scene, scene.grid(), samples=8, deadline=0.0)  # a deadline already past reads the cache only
    assert again is not None and again.cached and again.delta_deg == first.delta_deg
