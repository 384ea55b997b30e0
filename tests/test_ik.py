"""Link segments and partial-chain IK (:mod:`nopath.resolution.ik`; paper, Algorithm 4, lines 5 and 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nopath.exceptions import ResolutionError
from nopath.model.robot_models import LinkSpec, planar_chain
from nopath.resolution import ChainKinematics, IKOptions, wrapped_difference


@pytest.fixture(scope="module")
def two_link() -> ChainKinematics:
    return ChainKinematics(planar_chain([LinkSpec(1.0, 0.02), LinkSpec(0.8, 0.02)]))


def test_segments_of_a_planar_chain(two_link):
    """First link ends at the second joint (1 m); the leaf link at its box's tip, (0.8, 0, 0) m."""
    kin = two_link
    assert len(kin.segments) == 2 and kin.active_segment == (0, 1)
    np.testing.assert_allclose(kin.segments[0].far_end, [1.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(kin.segments[1].far_end, [0.8, 0.0, 0.0], atol=1e-9)
    assert [s.length for s in kin.segments] == pytest.approx([1.0, 0.8])
    assert all(0 < s.radius < 0.1 for s in kin.segments)


def test_point_jacobian_of_one_joint_is_the_lever_arm(two_link):
    """||J(q, x_r)|| of a point at distance rho (m) from joint 1, only joint 1 moving, is rho (m/rad)."""
    kin = two_link
    kin.forward(np.array([0.3, -0.4]))
    J = kin.point_jacobian(0, np.array([0.6, 0.0, 0.0]), 1)
    assert J.shape == (3, 1) and np.linalg.norm(J) == pytest.approx(0.6)


def test_ik_reaches_and_reports_unreachable(two_link):
    rng = np.random.default_rng(0)
    ok = two_link.solve(np.array([0.9, 0.9, 0.0]), 2, np.array([0.3, 0.3]), IKOptions(), rng, 1e-4)
    assert ok.reached and ok.residual < 1e-4
    far = two_link.solve(np.array([3.0, 0.0, 0.0]), 2, np.array([0.3, 0.3]), IKOptions(), rng, 1e-4)
    assert not far.reached and far.residual == pytest.approx(3.0 - 1.8, abs=1e-3)


def test_ik_with_a_fixed_body_point_moves_that_point(two_link):
    """``fixed_s`` carries one point x_r (here the middle of link 2) to the target."""
    rng = np.random.default_rng(0)
    res = two_link.solve(np.array([1.2, 0.5, 0.0]), 2, np.array([0.3, 0.3]), IKOptions(), rng, 1e-5, fixed_s=0.5)
    assert res.reached and res.s == 0.5
    a, b = (two_link.all_segment_ends(res.config)[1])
    np.testing.assert_allclose(a + 0.5 * (b - a), [1.2, 0.5, 0.0], atol=1e-5)


def test_wrapped_difference_goes_the_short_way_round():
    d = wrapped_difference(np.array([3.0, 3.0]), np.array([-3.0, -3.0]), np.array([True, False]))
    assert d == pytest.approx([2 * math.pi - 6.0, 6.0])


def test_bad_input_says_what_is_valid(two_link):
    with pytest.raises(ResolutionError, match=r"must be in 1\.\.2"):
        two_link.solve(np.zeros(3), 3, np.zeros(2), IKOptions(), np.random.default_rng(0), 1e-4)
    for kwargs, what in (({"max_iterations": 0}, "at least 1"), ({"tolerance": 0.0}, "positive"),
                         ({"damping": -1.0}, ">= 0"), ({"max_step": 0.0}, "positive"), ({"restarts": -1}, ">= 0")):
        with pytest.raises(ResolutionError, match=what):
            IKOptions(**kwargs)
