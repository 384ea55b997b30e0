"""nopath.certify.bounds: no point of a geometry moves farther than M_g(dq), and the bound is tight
where it should be (a stretched chain turning about its base)."""

import math

import numpy as np
import pinocchio as pin
import pytest

from certify_truth import CapsuleWorld, random_world
from nopath.certify.bounds import DisplacementBounds, shape_radius
from nopath.certify.sdf import inner_balls
from nopath.model.scene import load_scene
from nopath.model.scenes import bundled_scene


def _surface_points(robot, g):
    """Points of geometry g in its local frame: every vertex of a mesh; for a primitive, its witness
    ball centres pushed out to the ball surface."""
    shape = robot.geometry.geometryObjects[g].geometry
    if hasattr(shape, "num_vertices"):
        return np.array([shape.vertex(i) for i in range(shape.num_vertices)], dtype=float).reshape(-1, 3)
    centres, radii = inner_balls(shape)
    dirs = np.eye(3)
    pts = [centres] + [centres + s * radii[:, None] * d for d in dirs for s in (-1, 1)]
    return np.concatenate(pts)


def _world(robot, q, g, local):
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.to_q(q[None])[:, 0])
    obj = robot.geometry.geometryObjects[g]
    pose = data.oMi[obj.parentJoint] * obj.placement
    return local @ pose.rotation.T + pose.translation


def _max_ratio(robot, rng, trials=40):
    """Largest |p(q + dq) - p(q)| / M_g(dq) over sampled points, configurations and motions."""
    bounds = DisplacementBounds.of(robot)
    lo = np.array([j.lower for j in robot.joints])
    hi = np.array([j.upper for j in robot.joints])
    worst = 0.0
    points = {g: _surface_points(robot, g) for g in range(len(robot.geometry.geometryObjects)) if robot.geometry_axes(g)}
    for _ in range(trials):
        q = rng.uniform(lo, hi)
        dq = rng.normal(size=robot.ndim) * 0.05 * rng.uniform(0.1, 1.0)
        q2 = np.clip(q + dq, lo, hi)
        m = bounds.motion(q2 - q)[0]
        for g, local in points.items():
            moved = np.linalg.norm(_world(robot, q2, g, local) - _world(robot, q, g, local), axis=1).max()
            worst = max(worst, moved / m[g])
    return worst


@pytest.mark.parametrize("scene", ["s1", "s2", "s3", "s7"])
def test_no_point_moves_farther_than_the_bound(scene):
    robot = load_scene(bundled_scene(scene)).robot
    assert _max_ratio(robot, np.random.default_rng(1)) <= 1.0 + 1e-9


def test_the_bound_is_tight_for_a_stretched_chain_turning_at_its_base():
    """Joint 1 turning a straight capsule chain moves the tip's far point at (sum of lengths +
    radius) per rad: the bound equals that (so a bound scaled by 0.9 fails the test above)."""
    world = CapsuleWorld((0.7, 0.5, 0.4), (0.05, 0.05, 0.05), ())
    robot = world.robot()
    bounds = DisplacementBounds.of(robot)
    assert bounds.lever[2, 0] == pytest.approx(0.7 + 0.5 + 0.4 + 0.05)
    q, dq = np.zeros(3), np.array([1e-4, 0, 0])
    local = np.array([[0.0, 0.0, 0.2 + 0.05]])  # the capsule's far end: its axis is the local z
    moved = np.linalg.norm(_world(robot, q + dq, 2, local) - _world(robot, q, 2, local))
    assert moved / bounds.motion(dq)[0, 2] > 0.999


def test_a_prismatic_joint_moves_every_point_by_its_travel():
    robot = load_scene(bundled_scene("s1")).robot  # planar body: x, y prismatic, theta revolute
    bounds = DisplacementBounds.of(robot)
    body = [g.name for g in robot.geometry.geometryObjects].index("body")
    assert bounds.lever[body, 0] == 1.0 and bounds.lever[body, 1] == 1.0
    shape = robot.geometry.geometryObjects[body].geometry
    assert bounds.lever[body, 2] == pytest.approx(shape_radius(shape))


def test_joints_that_do_not_move_a_geometry_add_nothing():
    robot = random_world(np.random.default_rng(3), 4, limits=True).robot()
    lever = DisplacementBounds.of(robot).lever
    assert np.all(np.triu(lever, 1) == 0)  # link g is moved by joints 1..g only
    assert np.all(np.diff(lever, axis=1)[np.tril_indices(4, -1)] <= 0)  # nearer joints: shorter levers


def test_shape_radius_of_primitives():
    import coal
    assert shape_radius(coal.Sphere(0.3)) == pytest.approx(0.3)
    assert shape_radius(coal.Capsule(0.1, 1.0)) == pytest.approx(0.6)
    assert shape_radius(coal.Cylinder(0.3, 0.8)) == pytest.approx(0.5)
    assert shape_radius(coal.Box(2, 2, 1)) == pytest.approx(1.5)
    assert math.isfinite(shape_radius(coal.Cone(0.2, 0.4)))
