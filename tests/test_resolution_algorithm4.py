"""The named steps of Algorithm 4 (:mod:`nopath.resolution.algorithm4`), the numerical
method's pieces (:mod:`nopath.resolution.numerical`) and the dispatcher
(:mod:`nopath.resolution.estimate`); the end-to-end closed forms are in test_resolution.py."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from nopath.resolution import (
    METHODS,
    ChainKinematics,
    DeltaOptions,
    algorithm4,
    chord_hits,
    delta_star,
    jacobian_bound,
    max_jacobians,
    reach_tolerance,
    reach_witness,
    segments_touch,
    sweep_direction,
    weighted_displacement,
    workspace_box,
)
from nopath.resolution.ik import IKOptions
from resolution_scenes import L, R2, W, one_link_scene, slab


def test_weighted_displacement_of_one_joint_is_its_angle():
    """Line 10 made an angle: for a single joint the entry is Delta c (rad) whatever the lever arm."""
    J_l, J_u = np.array([[0.0], [0.7], [0.0]]), np.array([[0.1], [0.6], [0.0]])
    assert weighted_displacement(np.array([0.25]), J_l, J_u) == pytest.approx(0.25)
    assert weighted_displacement(np.array([0.25]), np.zeros((3, 1)), np.zeros((3, 1))) is None


def test_weighted_displacement_joins_joints_by_their_2_norm():
    J = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])  # columns of norm 1 and 2 (m/rad), ||J||_2 = 2
    assert weighted_displacement(np.array([0.3, 0.1]), J, J) == pytest.approx(math.hypot(0.3 * 1, 0.1 * 2) / 2)


def test_reach_tolerance_is_the_link_radius_within_limits():
    seg = ChainKinematics(one_link_scene([slab()]).robot).segments[0]
    assert reach_tolerance(seg, 1.0, DeltaOptions()) == pytest.approx(seg.radius)
    assert reach_tolerance(seg, 0.004, DeltaOptions()) == pytest.approx(0.001)  # a quarter of the thickness
    assert reach_tolerance(seg, 1e-9, DeltaOptions()) == IKOptions().tolerance
    assert reach_tolerance(seg, 1.0, DeltaOptions(reach_tolerance=0.3)) == 0.3


def test_sweep_direction_is_joint_1_turning_towards_the_obstacle():
    """Joint 1 about +z at the origin: axis x centre = +y for an obstacle on +x."""
    scene = one_link_scene([slab()])
    kin = ChainKinematics(scene.robot)
    np.testing.assert_allclose(sweep_direction(kin, scene.start, np.array([0.65, 0.0, 0.0])), [0.0, 1.0, 0.0], atol=1e-12)


def test_chords_and_the_largest_jacobian_of_a_link_through_a_slab():
    """The link at angle 0 crosses the slab from x = R1 to R2: max ||J|| = R2 (m/rad); at pi/2 it misses it."""
    scene = one_link_scene([slab()])
    kin = ChainKinematics(scene.robot)
    configs = np.array([[0.0], [math.pi / 2]])
    ends = np.stack([kin.all_segment_ends(c) for c in configs])
    hits, counts = chord_hits(kin, scene.obstacles, ends)
    assert list(counts) == [1] and list(hits) == [0]
    (oi, si, ta, tb), = hits[0]
    assert (oi, si) == (0, 0) and ta * L == pytest.approx(0.5) and tb * L == pytest.approx(R2)
    max_j = max_jacobians(kin, configs, ends, hits, 1, 50)
    assert max_j == pytest.approx([R2])


def test_dispatcher_and_log_level(caplog):
    scene = one_link_scene([slab(), slab("far", x=(4.0, 4.3))])
    assert METHODS == ("algorithm4", "numerical")
    with caplog.at_level(logging.DEBUG, logger="nopath.resolution"):
        rep = delta_star(scene, "numerical", DeltaOptions(configs=2000), log_level=logging.INFO)
    assert rep.method == "numerical" and rep.unreached == ("far",)
    assert [r.levelno for r in caplog.records if "left out of delta*" in r.getMessage()] == [logging.INFO]
    assert rep.delta == pytest.approx(W / math.hypot(R2, W / 2), rel=0.05)


# -- issue 13: the reach test ------------------------------------------------------------------
def _reach_setup(scene_name):
    from nopath.model.scene import load_scene
    from resolution_scenes import SCENES

    scene = load_scene(SCENES / f"{scene_name}.yaml")
    options = DeltaOptions(samples=20)
    kin = ChainKinematics(scene.robot)
    rng = np.random.default_rng(0)
    start = np.asarray(scene.start, dtype=float)
    return scene, options, kin, rng, start, workspace_box(kin, start, options, rng)


@pytest.mark.parametrize("scene_name,obstacle,touching", [
    # s2: the arm stretched out at -4.6 deg puts link 4's tip 4 cm into wall_far, whose far
    # face lies beyond the arm's reach (Algorithm 4 used to call it "out of reach")
    ("s2", "wall_far", [-0.08, 0.0, 0.0, 0.0]),
    # wall4: the tool straight up goes through the wall (Algorithm 4 used to find no link
    # that reaches it, and `nopath check` skipped the delta* comparison)
    ("wall4", "wall", [math.pi / 2, 0.0, 0.0, 0.0]),
])
def test_an_obstacle_a_link_touches_is_reached_and_bounds_delta_star(scene_name, obstacle, touching):
    scene, options, kin, rng, start, (lo, hi) = _reach_setup(scene_name)
    o = next(x for x in scene.obstacles if x.name == obstacle)
    assert segments_touch(o, kin.all_segment_ends(np.array(touching)))  # the configuration touches it
    witness = reach_witness(kin, o, start, options, rng, lo, hi)
    assert witness is not None  # the reach test says "reaches"
    assert segments_touch(o, kin.all_segment_ends(witness.config))
    report = algorithm4(scene, options)
    rec = next(x for x in report.obstacles if x.name == obstacle)
    assert obstacle not in report.unreached and rec.delta is not None, rec.note
    # not above eq. delta_star at the touching configuration: w / ||J|| of link 4's tip there
    kin.forward(np.array(touching))
    seg = kin.active_segment[-1]
    J = kin.point_jacobian(seg, kin.segments[seg].far_end)
    assert rec.delta <= rec.width / np.linalg.norm(J, 2) + 1e-12


def test_an_obstacle_no_link_touches_is_not_reached():
    from resolution_scenes import one_link_scene, slab

    scene = one_link_scene([slab(), slab("far", x=(1.05, 1.3))])  # 5 cm beyond the link's tip
    options = DeltaOptions(samples=20)
    kin = ChainKinematics(scene.robot)
    rng = np.random.default_rng(0)
    start = np.asarray(scene.start, dtype=float)
    lo, hi = workspace_box(kin, start, options, rng)
    assert reach_witness(kin, scene.obstacles[1], start, options, rng, lo, hi) is None
    assert reach_witness(kin, scene.obstacles[0], start, options, rng, lo, hi) is not None
    assert algorithm4(scene, options).unreached == ("far",)


def test_jacobian_bound_is_above_every_jacobian():
    scene, _, kin, rng, _, _ = _reach_setup("s2")
    bound = jacobian_bound(kin)
    worst = 0.0
    for q in kin.random_configs(200, rng):
        kin.forward(q)
        for i, seg in enumerate(kin.segments):
            worst = max(worst, float(np.linalg.norm(kin.point_jacobian(i, seg.far_end), 2)))
    assert worst <= bound <= 1.1 * math.sqrt(sum(s ** 2 for s in (2.8, 1.8, 1.0, 0.4))) + 0.3
