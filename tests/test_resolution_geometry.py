"""Obstacle geometry (:mod:`nopath.resolution.geometry`), the crossing faces of Algorithm 4,
line 4 (:mod:`nopath.resolution.faces`) and the swept box (:mod:`nopath.resolution.workspace`)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nopath.exceptions import ObstacleError

from nopath.exceptions import ResolutionError
from nopath.model.obstacles import Obstacle
from nopath.resolution import (
    ChainKinematics,
    DeltaOptions,
    checked_thickness,
    face_points,
    face_samplers,
    obstacle_gaps,
    obstacle_thickness,
    outside_note,
    perpendicular,
    prepare,
    workspace_box,
)
from resolution_scenes import L, W, one_link_scene, slab

BOX = Obstacle("b", "box", position=(0.5, 0.2, 0.0), size=(0.3, 0.1, 0.2))
SPHERE = Obstacle("s", "sphere", position=(0.5, 0.0, 0.0), radius=0.1)
LONG = Obstacle("c", "cylinder", position=(0.5, 0.0, 0.0), radius=0.05, length=0.4)  # side shells
FLAT = Obstacle("f", "cylinder", position=(0.5, 0.0, 0.0), radius=0.2, length=0.04)  # end caps
CAPSULE = Obstacle("k", "capsule", position=(0.5, 0.0, 0.0), radius=0.05, length=0.3)
X, Y = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])


@pytest.mark.parametrize("o, w", [(BOX, 0.1), (SPHERE, 0.2), (LONG, 0.1), (FLAT, 0.04), (CAPSULE, 0.1)])
def test_thickness_is_the_thinnest_dimension(o, w):
    assert obstacle_thickness(o) == pytest.approx(w)


def test_thickness_refuses_thin_and_unknown_obstacles():
    with pytest.raises(ResolutionError, match="at least DeltaOptions.min_thickness = 0.01 m"):
        checked_thickness((BOX, dataclasses.replace(FLAT, length=0.001)), 0.01)
    assert checked_thickness((BOX, SPHERE), 1e-6) == {"b": pytest.approx(0.1), "s": pytest.approx(0.2)}
    with pytest.raises(ObstacleError, match="shape"):  # an Obstacle refuses an unknown shape itself
        dataclasses.replace(BOX, shape="torus")
    torus = dataclasses.replace(BOX)
    object.__setattr__(torus, "shape", "torus")  # a shape added to SHAPES but not handled here
    with pytest.raises(ResolutionError, match="valid: box, sphere"):
        obstacle_thickness(torus)


def test_gaps_skip_touching_obstacles():
    a = slab("a", y=(0.0, 0.1))
    b = slab("b", y=(0.1, 0.2))  # touches a
    c = slab("c", y=(0.5, 0.6))
    gaps = obstacle_gaps((a, b, c))
    assert gaps["a"] == (pytest.approx(0.4), "c") and gaps["b"] == (pytest.approx(0.3), "c")
    assert gaps["c"] == (pytest.approx(0.3), "b")
    assert obstacle_gaps((a,)) == {"a": (None, None)}


def test_perpendicular_is_a_unit_vector_towards_d():
    p = perpendicular(np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, 5.0]))
    np.testing.assert_allclose(p, [2 ** -0.5, 2 ** -0.5, 0.0])
    p = perpendicular(np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 2.0]))  # d along v
    assert abs(p @ [0.0, 0.0, 1.0]) < 1e-12 and np.linalg.norm(p) == pytest.approx(1.0)


@pytest.mark.parametrize("o, d, near, far", [
    # box: faces across the 0.1 m edge (y); d = -y makes y = 0.25 the near face
    (BOX, -Y, lambda p: p[:, 1] == pytest.approx(0.25), lambda p: p[:, 1] == pytest.approx(0.15)),
    # sphere: the hemispheres facing -d and +d
    (SPHERE, X, lambda p: np.all(p[:, 0] <= 0.5 + 1e-12), lambda p: np.all(p[:, 0] >= 0.5 - 1e-12)),
    # cylinder longer than wide: half shells of its side
    (LONG, Y, lambda p: np.all(p[:, 1] <= 1e-12), lambda p: np.all(p[:, 1] >= -1e-12)),
    # cylinder wider than long: its end caps (z = -+ 0.02)
    (FLAT, np.array([0.0, 0.0, 1.0]), lambda p: p[:, 2] == pytest.approx(-0.02), lambda p: p[:, 2] == pytest.approx(0.02)),
])
def test_faces_are_opposite_faces_of_the_thinnest_dimension(o, d, near, far):
    centre, draw_near, draw_far = face_samplers(o, d, np.random.default_rng(1))
    assert near(centre[None])
    assert near(draw_near(50)) and far(draw_far(50))
    lo, hi = np.full(3, -5.0), np.full(3, 5.0)
    p_l, p_u = face_points(o, d, lo, hi, 30, np.random.default_rng(1))
    np.testing.assert_allclose(p_l, centre)
    assert p_u.shape == (30, 3) and far(p_u)


def test_face_points_stay_in_the_swept_box():
    """A near-face centre outside the box is replaced by the closest sampled near-face point inside it."""
    lo, hi = np.array([-5.0, -5.0, 0.05]), np.array([5.0, 5.0, 5.0])
    p_l, p_u = face_points(BOX, -Y, lo, hi, 20, np.random.default_rng(0))
    assert p_l is not None and p_l[2] >= 0.05 and np.all(p_u[:, 2] >= 0.05)
    p_l, p_u = face_points(BOX, -Y, np.full(3, 4.0), np.full(3, 5.0), 20, np.random.default_rng(0))
    assert p_l is None and p_u.shape == (0, 3)


def test_workspace_box_of_a_planar_link_is_flat_and_reaches_its_length():
    scene = one_link_scene([slab()])
    kin = ChainKinematics(scene.robot)
    lo, hi = workspace_box(kin, scene.start, DeltaOptions(), np.random.default_rng(0))
    pad = max(s.radius for s in kin.segments)
    np.testing.assert_allclose(lo[:2], -L - pad)
    np.testing.assert_allclose(hi[:2], L + pad)
    assert hi[2] - lo[2] == pytest.approx(2 * pad)
    assert outside_note(slab(), lo, hi) is None
    assert outside_note(slab(x=(4.0, 4.3)), lo, hi).startswith("out of reach")


def test_prepare_gives_kinematics_thickness_and_gaps():
    kin, thickness, gaps = prepare(one_link_scene([slab()]), DeltaOptions())
    assert kin.n == 1 and thickness == {"slab": pytest.approx(W)} and gaps == {"slab": (None, None)}
    with pytest.raises(ResolutionError, match="no obstacles"):
        prepare(one_link_scene([]), DeltaOptions())
