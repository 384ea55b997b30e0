"""What both delta* estimates set up first: the chain's kinematics, ``w_obs`` and ``d_gap``
of every obstacle (paper, eq. delta_star), the box the links can sweep, and a bound of the
Jacobian's norm over every configuration and body point."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from nopath.exceptions import ResolutionError
from nopath.resolution.geometry import checked_thickness, obstacle_gaps
from nopath.resolution.ik import ChainKinematics
from nopath.resolution.report import DeltaOptions

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["jacobian_bound", "prepare", "workspace_box"]


def prepare(scene: Scene, options: DeltaOptions) -> tuple[ChainKinematics, dict[str, float],
                                                         dict[str, tuple[float | None, str | None]]]:
    """``(kinematics, w_obs per obstacle (m), (d_gap (m), to which obstacle) per obstacle)``.

    Raises:
        ResolutionError: The scene has no obstacles, an obstacle is thinner than
            ``options.min_thickness``, or the robot has a prismatic active joint.
    """
    if not scene.obstacles:
        raise ResolutionError(
            f"scene '{scene.name}' has no obstacles: delta* (paper, eq. delta_star) is unbounded and "
            f"any resolution keeps the (obstacle-free) C-space connected; choose the resolution directly"
        )
    thickness = checked_thickness(tuple(scene.obstacles), options.min_thickness)
    kin = ChainKinematics(scene.robot)
    gaps = obstacle_gaps(tuple(scene.obstacles))
    return kin, thickness, gaps


def workspace_box(kin: ChainKinematics, start: np.ndarray, options: DeltaOptions,
                  rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Box ``(lo, hi)`` (m) that contains every link segment in every configuration, inflated by the link radii.

    Along each world axis where ``options.workspace_samples`` random configurations (and
    the start, rad) spread the segment ends, the box is widened to joint 1's origin +- the
    sum of all segment lengths (an upper bound of the reach of a serial chain); an axis
    along which they do not spread at all (a planar robot's normal) keeps the sampled,
    flat extent.
    """
    configs = np.vstack([np.asarray(start, dtype=float)[None], kin.random_configs(options.workspace_samples, rng)])
    pts = np.concatenate([kin.all_segment_ends(c).reshape(-1, 3) for c in configs])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    origin = kin.all_segment_ends(np.asarray(start, dtype=float))[kin.active_segment[0], 0]
    reach = sum(s.length for s in kin.segments)
    spread = hi - lo > 1e-6
    lo = np.where(spread, np.minimum(lo, origin - reach), lo)
    hi = np.where(spread, np.maximum(hi, origin + reach), hi)
    pad = max([s.radius for s in kin.segments] + [options.ik.tolerance])
    return lo - pad, hi + pad


def jacobian_bound(kin: ChainKinematics) -> float:
    """An upper bound (m/rad) of ``||J(q, x_r)||_2`` over every configuration ``q`` and body point ``x_r``.

    Column ``k`` of the linear Jacobian is ``axis_k x (x_r - o_k)``, no longer than the
    distance ``R_k`` from joint ``k``'s origin to the point; ``R_k`` is at most the sum of
    the joint offsets on the way out to the point's body, plus that body's segment length and
    radius. So ``||J||_2 <= ||J||_F <= sqrt(sum_k R_k^2)`` (eq. delta_star's denominator, for
    every ``q`` at once).
    """
    model = kin.model
    total = 0.0
    for joint in kin.robot.joints:
        radius = 0.0
        for seg in kin.segments:
            j = seg.joint_id
            if joint.joint_id not in _path_to_root(model, j):
                continue
            d = seg.length + seg.radius
            while j != joint.joint_id:
                d += float(np.linalg.norm(model.jointPlacements[j].translation))
                j = int(model.parents[j])
            radius = max(radius, d)
        total += radius * radius
    return math.sqrt(total)


def _path_to_root(model: pin.Model, joint_id: int) -> set[int]:
    """Joint ids from ``joint_id`` up to the root (Pinocchio's ``model.parents``)."""
    out = set()
    j = joint_id
    while j > 0:
        out.add(j)
        j = int(model.parents[j])
    return out
