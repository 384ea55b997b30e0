"""Robots: example-robot-data by name, planar builders, active/locked joints, SpeedUp soundness."""

from pathlib import Path

import numpy as np
import pytest

from ground_truth import brute_force_free
from nopath import Detector, Grid, Obstacle, Options
from nopath.cspace.bitmap import BLOCKED
from nopath.model.collision import LinkwiseChecker
from nopath.exceptions import RobotError
from nopath.model.robot_models import example_robot, example_robot_data_dir, planar_chain, LinkSpec

KINOVA4 = dict(active=[f"j2s6s200_joint_{i}" for i in range(1, 5)],
               locked={"j2s6s200_joint_5": 3.0, "j2s6s200_joint_6": 0.0})


def test_data_dir_comes_from_the_installed_distribution():
    d = example_robot_data_dir()
    assert (d / "kinova_description" / "robots" / "kinova.urdf").is_file()


@pytest.mark.parametrize("name,ndim", [("kinova", 6), ("ur5", 6), ("panda", 9)])
def test_example_robots_load(name, ndim):
    robot = example_robot(name)
    assert robot.ndim == ndim
    assert robot.self_pairs  # SRDF (and adjacency) leave real self-collision pairs


def test_kinova_continuous_joints_wrap():
    robot = example_robot("kinova", **KINOVA4)
    assert [j.wraps for j in robot.joints] == [True, False, False, True]
    assert [j.continuous for j in robot.joints] == [True, False, False, True]
    q = robot.to_q(np.array([[0.5, 2.0, 1.0, -1.0]]))
    assert np.isclose(q[0, 0], np.cos(0.5)) and np.isclose(q[1, 0], np.sin(0.5))


def test_unknown_and_unordered_joints_are_refused():
    with pytest.raises(RobotError, match="unknown joint 'shoulder'"):
        example_robot("kinova", active=["shoulder"])
    with pytest.raises(RobotError, match="kinematic order"):
        example_robot("kinova", active=["j2s6s200_joint_2", "j2s6s200_joint_1"])
    with pytest.raises(RobotError, match="both active and locked"):
        example_robot("kinova", active=["j2s6s200_joint_1"], locked={"j2s6s200_joint_1": 0.0})


def _grid(robot, cells):
    j = robot.joints
    return Grid(tuple(x.name for x in j), tuple(x.lower for x in j), tuple(x.upper for x in j),
                tuple(cells), tuple(x.wraps for x in j))


def test_kinova_speedup_blocks_only_colliding_cells():
    """Every cell blocked (by a check or by SpeedUp, self-collision rule included) collides."""
    robot = example_robot("kinova", **KINOVA4)
    obstacles = [Obstacle("wall", "box", position=(0.35, 0.0, 0.3), size=(0.04, 0.5, 0.5)),
                 Obstacle("ball", "sphere", position=(-0.2, 0.3, 0.5), radius=0.12)]
    grid = _grid(robot, [8, 7, 7, 6])
    free = brute_force_free(robot, obstacles, grid)
    checker = LinkwiseChecker(robot, obstacles)
    assert {g.kind for g in checker.groups} == {"obstacle", "self"}
    cells = np.argwhere(free)
    start, goal = grid.centres(cells[[0, -1]])
    det = Detector(checker, grid, start, goal, Options(seed=1, ns=20))
    res = det.run()
    blocked = det.bitmap.state == BLOCKED
    assert res.speedup_blocked > 0
    assert not np.any(blocked & free)


def test_first_hits_reports_the_first_link():
    robot = planar_chain([LinkSpec(1.0, 0.1), LinkSpec(1.0, 0.1)])
    wall = Obstacle("wall", "box", position=(1.5, 0.0, 0.0), size=(0.2, 3.0, 1.0))  # only link 2 reaches it
    post = Obstacle("post", "box", position=(0.5, -0.5, 0.0), size=(0.1, 0.1, 1.0))  # inside link 1's reach
    checker = LinkwiseChecker(robot, [wall, post])
    configs = np.array([[0.0, 0.0], [np.pi / 2, 0.0], [-np.pi / 4, 0.0], [np.pi, 0.0]])
    hits = checker.first_hits(configs)
    labels = [checker.groups[h].label if h >= 0 else None for h in hits]
    assert labels == ["link2 vs obstacles", None, "link1 vs obstacles", None]
    assert [checker.groups[h].axes for h in hits if h >= 0] == [(0, 1), (0,)]


# -- issue 14: package:// URIs from the robot's folder and its parents ---------------------------
def test_package_uris_resolve_in_the_robot_folder_and_its_parents(tmp_path):
    from nopath.model.robot_models import package_search_dirs, resolve_uri

    mesh = tmp_path / "ws" / "arm_pkg" / "meshes" / "link.stl"
    mesh.parent.mkdir(parents=True)
    mesh.write_text("solid x\nendsolid x\n")
    urdf_dir = tmp_path / "ws" / "arm_pkg" / "urdf"
    dirs = package_search_dirs(urdf_dir)
    assert dirs[:3] == [urdf_dir, urdf_dir.parent, urdf_dir.parent.parent]
    assert resolve_uri("package://arm_pkg/meshes/link.stl", dirs) == mesh  # found from ws/
    assert resolve_uri("package://meshes/link.stl", package_search_dirs(mesh.parent.parent)) == mesh  # beside
    assert resolve_uri("package://arm_pkg/meshes/none.stl", dirs) is None
    assert resolve_uri(f"file://{mesh}", []) == mesh and resolve_uri("rel/x.stl", []) == Path("rel/x.stl")
    extra = tmp_path / "other"
    assert package_search_dirs(urdf_dir, [extra])[0] == extra
