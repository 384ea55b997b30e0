"""What both delta* estimates set up first: the chain's kinematics, ``w_obs`` and ``d_gap``
of every obstacle (paper, eq. delta_star), and the box the links can sweep."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nopath.exceptions import ResolutionError
from nopath.resolution.geometry import checked_thickness, obstacle_gaps
from nopath.resolution.ik import ChainKinematics
from nopath.resolution.report import DeltaOptions

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["prepare", "workspace_box"]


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
