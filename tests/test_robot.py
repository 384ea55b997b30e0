"""nopath.model.robot: which active axes move which geometry, joint limits, locked joints,
and joints without limits that wrap around."""

import math

import numpy as np
import pinocchio as pin
import pytest

from nopath.cspace.grid import Grid
from nopath.exceptions import ConfigurationError, RobotError
from nopath.model.robot import build_joints
from nopath.model.robot_models import LinkSpec, example_robot, planar_body, planar_chain

THREE = [LinkSpec(1.0, 0.1), LinkSpec(0.8, 0.1), LinkSpec(0.5, 0.1)]


def _grid(robot, cells: int) -> Grid:
    j = robot.joints
    return Grid(tuple(x.name for x in j), tuple(x.lower for x in j), tuple(x.upper for x in j),
                (cells,) * len(j), tuple(x.wraps for x in j))


def _tip(robot, config) -> np.ndarray:
    """World position (m) of the last joint's frame, from Pinocchio's forward kinematics."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.to_q(np.atleast_2d(config))[:, 0])
    return data.oMi[robot.model.njoints - 1].translation.copy()


# -- geometry axes -----------------------------------------------------------------------------
def test_each_link_moves_with_the_joints_before_it():
    robot = planar_chain(THREE, self_collision=True)
    assert [robot.geometry_axes(g) for g in range(3)] == [{0}, {0, 1}, {0, 1, 2}]
    # links 1 and 3: only joints 2 and 3 change their relative pose
    assert robot.self_pairs == [(0, 2)]
    assert robot.pair_axes(0, 2) == {1, 2}
    assert robot.pair_axes(1, 2) == {2}


def test_locked_joint_is_no_axis():
    robot = planar_chain(THREE, locked={"joint1": 0.3})
    assert robot.joint_names == ("joint2", "joint3")
    assert robot.ndim == 2
    assert [robot.geometry_axes(g) for g in range(3)] == [set(), {0}, {0, 1}]
    # the locked angle (rad) sits in the template as (cos, sin)
    np.testing.assert_allclose(robot.q_template[:2], [math.cos(0.3), math.sin(0.3)])
    free = planar_chain(THREE)
    tip = _tip(free, [0.3, 0.5, -0.2])
    np.testing.assert_allclose(_tip(robot, [0.5, -0.2]), tip, atol=1e-12)


def test_planar_body_rotation_axis_marker_moves_with_x_and_y_only():
    robot = planar_body(2.0, 1.0, bounds={"x": (0.0, 5.0), "y": (-1.0, 1.0)})
    (marker,) = robot.axis_markers
    assert robot.geometry.geometryObjects[marker].name == "rotation_axis"
    assert robot.geometry_axes(marker) == {0, 1}
    body = next(g for g in range(2) if g != marker)
    assert robot.geometry_axes(body) == {0, 1, 2}


# -- joint limits ------------------------------------------------------------------------------
def test_bounds_prismatic_joints_and_model_limits():
    body = planar_body(2.0, 1.0, bounds={"x": (0.0, 5.0), "y": (-1.0, 1.0)})
    assert [(j.name, j.prismatic, j.wraps) for j in body.joints] == [
        ("x", True, False), ("y", True, False), ("theta", False, True)]
    assert [(j.lower, j.upper) for j in body.joints[:2]] == [(0.0, 5.0), (-1.0, 1.0)]
    ur5 = example_robot("ur5")
    model = ur5.model
    for j in ur5.joints:  # revolute joints with limits keep the URDF's, and do not wrap
        assert (j.lower, j.upper) == (model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q])
        assert not j.wraps and not j.continuous and not j.prismatic
    assert ur5.joints[2].upper == pytest.approx(math.pi)


def test_a_bound_stops_a_joint_from_wrapping():
    robot = planar_chain(THREE, bounds={"joint2": (-1.0, 1.5)})
    j1, j2, _ = robot.joints
    assert (j1.lower, j1.upper, j1.wraps) == (-math.pi, math.pi, True)
    assert (j2.lower, j2.upper, j2.wraps) == (-1.0, 1.5, False)
    assert j2.continuous  # still (cos, sin) in Pinocchio's q


def test_missing_or_invalid_limits_are_refused():
    model = pin.Model()
    model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "slider")
    with pytest.raises(RobotError, match="'slider' has no finite limits.*'bounds'"):
        build_joints(model, None, {}, {})
    joints, _ = build_joints(model, None, {}, {"slider": (-0.5, 0.5)})
    assert (joints[0].lower, joints[0].upper, joints[0].prismatic) == (-0.5, 0.5, True)
    with pytest.raises(RobotError, match=r"bounds \[1.0, 0.0\] must be finite with upper > lower"):
        build_joints(model, None, {}, {"slider": (1.0, 0.0)})
    with pytest.raises(RobotError, match="needs bounds"):
        planar_body(2.0, 1.0, bounds={"x": (0.0, 5.0)})
    with pytest.raises(RobotError, match="no active joint"):
        planar_chain(THREE[:1], locked={"joint1": 0.0})


# -- wrap-around -------------------------------------------------------------------------------
def test_joints_without_limits_wrap_around():
    robot = planar_chain(THREE)
    assert all(j.wraps and j.continuous for j in robot.joints)
    config = np.array([2.9, -3.0, 0.4])
    turned = config + 2 * math.pi * np.array([1, -1, 3])
    np.testing.assert_allclose(robot.to_q(turned), robot.to_q(config), atol=1e-12)
    np.testing.assert_allclose(_tip(robot, turned), _tip(robot, config), atol=1e-12)
    grid = _grid(robot, 12)
    assert grid.cell_of(turned) == grid.cell_of(config)
    # the first and the last cell of a wrapping joint are neighbours across +-pi
    assert grid.cell_of([math.pi - 1e-6, 0, 0])[0] == 11
    assert grid.cell_of([-math.pi + 1e-6, 0, 0])[0] == 0


def test_joints_with_limits_do_not_wrap():
    robot = planar_chain(THREE, bounds={"joint1": (-1.0, 1.0)})
    grid = _grid(robot, 12)
    with pytest.raises(ConfigurationError):
        grid.cell_of([1.0 + 2 * math.pi, 0.0, 0.0])


def test_to_q_layout():
    robot = planar_body(2.0, 1.0, bounds={"x": (0.0, 5.0), "y": (-1.0, 1.0)})
    q = robot.to_q(np.array([[1.0, -0.5, 0.3], [2.0, 0.5, -2.0]]))
    assert q.shape == (robot.model.nq, 2) and q.flags.f_contiguous
    np.testing.assert_allclose(q[:, 1], [2.0, 0.5, math.cos(-2.0), math.sin(-2.0)])
