"""The bitmap's resolution: delta* (paper, Section "Choosing a resolution for CB",
eq. delta_star and Algorithm 4) and the coarse-grid check of ``nopath check``.

One concept per module:

* :mod:`~nopath.resolution.report`: :class:`DeltaOptions`, :class:`DeltaReport`,
  :class:`ObstacleDelta` and :func:`auto_cells` (the grid delta* implies);
* :mod:`~nopath.resolution.estimate`: :func:`delta_star`, either method by name;
* :mod:`~nopath.resolution.algorithm4`: the paper's Algorithm 4;
* :mod:`~nopath.resolution.numerical`: eq. delta_star evaluated numerically;
* :mod:`~nopath.resolution.geometry`: ``w_obs``, ``d_gap`` and chords of obstacles;
* :mod:`~nopath.resolution.faces`: the crossing faces of Algorithm 4, line 4;
* :mod:`~nopath.resolution.workspace`: the set-up both methods share;
* :mod:`~nopath.resolution.ik`: link segments and partial-chain IK;
* :mod:`~nopath.resolution.paper`: the paper's delta* values, transcribed;
* :mod:`~nopath.resolution.check`: the cached grid-against-delta* check.

The command line (``nopath resolution``) is :mod:`nopath.cli.resolution`.
"""

from nopath.resolution.algorithm4 import (
    REACH_TARGETS,
    Reach,
    algorithm4,
    reach_tolerance,
    reach_witness,
    sweep_direction,
    weighted_displacement,
)
from nopath.resolution.check import DELTA_CHECK_SAMPLES, ResolutionCheck, cache_dir, cache_key, cached_json, compare
from nopath.resolution.estimate import METHODS, delta_star
from nopath.resolution.faces import Sampler, face_points, face_samplers
from nopath.resolution.geometry import (
    box_frame,
    checked_thickness,
    chord_parameters,
    obstacle_gaps,
    obstacle_thickness,
    outside_note,
    perpendicular,
    segments_touch,
)
from nopath.resolution.ik import ChainKinematics, EstimateStopped, IKOptions, IKResult, LinkSegment, wrapped_difference
from nopath.resolution.numerical import Chord, chord_hits, max_jacobians, numerical_delta
from nopath.resolution.paper import PAPER_DELTA_STAR_DEG, PAPER_SPHERE, SPHERE_SCENE, paper_delta
from nopath.resolution.report import DEFAULT_SAFETY, DeltaOptions, DeltaReport, ObstacleDelta, auto_cells, build_report
from nopath.resolution.workspace import jacobian_bound, prepare, workspace_box

__all__ = [
    "DEFAULT_SAFETY",
    "DELTA_CHECK_SAMPLES",
    "METHODS",
    "PAPER_DELTA_STAR_DEG",
    "PAPER_SPHERE",
    "REACH_TARGETS",
    "SPHERE_SCENE",
    "ChainKinematics",
    "Chord",
    "DeltaOptions",
    "DeltaReport",
    "EstimateStopped",
    "IKOptions",
    "IKResult",
    "LinkSegment",
    "ObstacleDelta",
    "Reach",
    "ResolutionCheck",
    "Sampler",
    "algorithm4",
    "auto_cells",
    "box_frame",
    "build_report",
    "cache_dir",
    "cache_key",
    "cached_json",
    "checked_thickness",
    "chord_hits",
    "chord_parameters",
    "compare",
    "delta_star",
    "face_points",
    "face_samplers",
    "jacobian_bound",
    "max_jacobians",
    "numerical_delta",
    "obstacle_gaps",
    "obstacle_thickness",
    "outside_note",
    "paper_delta",
    "perpendicular",
    "prepare",
    "reach_tolerance",
    "reach_witness",
    "segments_touch",
    "sweep_direction",
    "weighted_displacement",
    "workspace_box",
    "wrapped_difference",
]
