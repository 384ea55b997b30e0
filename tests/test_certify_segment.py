"""nopath.certify.segment: a certified segment never collides (closed-form check at a dense
sampling), a segment through a thin obstacle between two free ends is never certified, and the
short way round is taken on wrapping joints."""

import math

import numpy as np

from certify_truth import CapsuleWorld, random_world
from nopath.certify.distance import PairDistances
from nopath.certify.segment import certify_path, joint_delta


def _dense(world, a, b, wraps, steps=2000):
    d = joint_delta(a, b, wraps)
    t = np.linspace(0, 1, steps)[:, None]
    return world.clearance(a + t * d)


def test_certified_segments_never_collide():
    rng = np.random.default_rng(0)
    certified = rejected = 0
    for _ in range(6):
        world = random_world(rng, 3, limits=False, self_collision=True)
        dist = PairDistances(world.robot(), world.obstacles())
        wraps = np.ones(3, dtype=bool)
        for _ in range(10):
            a = rng.uniform(-math.pi, math.pi, 3)
            b = a + rng.normal(scale=0.4, size=3)
            if world.clearance(np.array([a, b])).min() <= 0:
                continue
            cert = certify_path(dist, [a, b])
            if cert.certified:
                certified += 1
                pts = cert.waypoints
                for p, q in zip(pts[:-1], pts[1:]):
                    assert _dense(world, p, q, wraps).min() > 0
            else:
                rejected += 1
    assert certified > 10  # not vacuous


def test_a_thin_post_between_two_free_ends_is_caught():
    """A 1-link arm sweeping past a thin post: both ends free, the sweep hits the post."""
    world = CapsuleWorld((1.0,), (0.02,), ((0.0, 0.8, 0.01),))
    dist = PairDistances(world.robot(), world.obstacles())
    a, b = np.array([1.2]), np.array([1.9])  # rad: the link passes straight up (pi/2) on the way
    assert world.clearance(np.array([a, b])).min() > 0
    assert _dense(world, a, b, np.array([True])).min() < 0
    cert = certify_path(dist, [a, b])
    assert not cert.certified and cert.failed_segment == 0


def test_a_free_sweep_is_certified_with_bisection():
    world = CapsuleWorld((1.0,), (0.02,), ((0.0, 0.8, 0.01),))
    dist = PairDistances(world.robot(), world.obstacles())
    cert = certify_path(dist, [[1.9], [3.0], [-2.0]])  # the other way, across the wrap at pi
    assert cert.certified and len(cert.waypoints) > 3
    assert cert.queries > 0


def test_wrapping_joints_take_the_short_way():
    wraps = np.array([True, False])
    d = joint_delta(np.array([3.0, 0.0]), np.array([-3.0, 1.0]), wraps)
    assert np.allclose(d, [2 * math.pi - 6.0, 1.0])
    # the long way round (through 0, where the post is) would collide; the short way does not
    world = CapsuleWorld((1.0,), (0.02,), ((0.8, 0.0, 0.05),))
    dist = PairDistances(world.robot(), world.obstacles())
    assert certify_path(dist, [[3.0], [-3.0]]).certified


def test_an_end_in_collision_is_not_certified():
    world = CapsuleWorld((1.0,), (0.02,), ((0.5, 0.0, 0.05),))
    dist = PairDistances(world.robot(), world.obstacles())
    assert not certify_path(dist, [[0.0], [2.0]]).certified
    assert not certify_path(dist, [[0.0]]).certified
