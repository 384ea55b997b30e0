"""delta* by the paper's Algorithm 4 ("Estimation of delta*"), with Pinocchio's Jacobians.

For each obstacle ``O_j`` and partial chain ``R_1:m``: a reference point ``p_l`` on the
face of the obstacle's thinnest dimension and ``S`` points ``p_u`` on the opposite face
(line 4, :mod:`nopath.resolution.faces`); IK (:mod:`nopath.resolution.ik`) for each
(lines 5 and 7); ``Delta c = |c_u - c_l|`` (line 8); the weighted displacements
``Delta c(k) ||J_avg(:, k)||`` with ``J_avg = (J_l + J_u) / 2`` (lines 9-10), joined over
the joints ``k``; then min over the samples (line 12), max over ``m`` (line 14), min over
obstacles (line 16). ``J`` is the linear Jacobian (m/rad) of body point ``x_r`` with
respect to the active joints, and ``||.||`` its spectral norm.

Choices this module makes where the paper leaves room:

* Units and aggregation over joints. The paper's terms ``Delta c(k) ||J_avg(:, k)||``
  (line 10) are lengths (m), but delta* is an angle; and taking their minimum over the
  joints ``k`` collapses to ~0 whenever IK shares the crossing among joints (a joint that
  barely moves gives a ~0 term; measured 0.5 deg on ``two_link_torus``'s far post, where
  eq. delta_star gives 7.5 deg). Each sample's entry is therefore the 2-norm of the
  vector of those terms divided by ``||J_avg||_2`` (:func:`weighted_displacement`),

      e = || (Delta c(k) ||J_avg(:, k)||)_k ||_2 / ||J_avg||_2   (rad),

  the discrete counterpart of ``w / ||J||`` that the paper's footnote describes: for a
  single joint it is exactly ``Delta c``, the angle that carries the link across the
  obstacle. ``delta_{O_j, m}`` is the minimum of the entries over the ``S`` samples of
  chain ``R_1:m`` (line 12), ``delta_{O_j} = max_m delta_{O_j, m}`` over the chains that
  reach the obstacle (line 14) and ``delta* = min_j delta_{O_j}`` (line 16).
* Faces. ``p_l`` is the centre of the face *facing the sweep* of the first joint: of
  the obstacle's thinnest face pairs (ties broken this way; spheres and cylinders have
  one face pair per direction) the one whose normal is closest to
  ``axis_1 x (centre - origin_1)`` at the start (:func:`sweep_direction`). Points the
  links can never touch (outside the box the link segments sweep, e.g. above a planar
  robot's plane) are not sampled.
* Body point. IK for ``p_l`` lets the contact slide along link ``m`` (the body point
  ``x_r`` is wherever the link touches ``p_l``); IK for ``p_u`` then carries that same
  point ``x_r`` to ``p_u``, so it crosses the obstacle's interior. A single joint cannot
  move one point across a face, so chain ``R_1:1`` lets the contact slide (a lone link
  sweeps perpendicular to itself); there, pairs whose ``p_u`` the link already touches at
  ``c_l`` (it pierces both faces at once, no sweep) are skipped and counted as ``pierced``.
* R_2. The thickness ``w`` of obstacle ``O_j`` is replaced by ``min(w, d_gap)`` as in
  eq. delta_star: ``delta_{O_j}`` is scaled by ``min(w, d_gap) / w`` (joint displacements
  are, to first order, proportional to the Cartesian distance crossed).
* Reach. An obstacle no link can touch cannot change the C-space's connectivity; it is
  reported with the reason and left out of the minimum. When *no* obstacle is reached,
  :class:`ResolutionError` says why (out of reach, or IK failure) instead of returning a
  meaningless value. Whether a link touches an obstacle is its own question
  (:func:`reach_witness`), not "did the crossing IK of lines 5-7 succeed": a link can
  touch an obstacle that it cannot carry one point across, when the far face lies beyond
  the reach of that point (a long tool under a thin wall, ``wall4``; a wall at the edge
  of the arm's reach, ``wall_far`` in ``s2``). Such an obstacle still cuts the C-space, so
  it is not left out: its ``delta_{O_j}`` is eq. delta_star with the Jacobian bounded
  over every configuration, ``min(w, d_gap) / sqrt(sum_k R_k^2)``
  (:func:`~nopath.resolution.workspace.jacobian_bound`), which is below the true value.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import coal
import numpy as np

from nopath.model.obstacles import Obstacle
from nopath.resolution.faces import face_points, face_samplers
from nopath.resolution.geometry import obstacle_thickness, outside_note, perpendicular, segments_touch
from nopath.resolution.ik import ChainKinematics, IKResult, LinkSegment, wrapped_difference
from nopath.resolution.report import DeltaOptions, DeltaReport, ObstacleDelta, build_report
from nopath.resolution.workspace import jacobian_bound, prepare, workspace_box

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["REACH_TARGETS", "Reach", "algorithm4", "reach_tolerance", "reach_witness", "sweep_direction",
           "weighted_displacement"]

#: Points of an obstacle's surface that :func:`reach_witness` tries to touch, nearest the base first.
REACH_TARGETS = 12


@dataclass(frozen=True)
class Reach:
    """Evidence that a link touches an obstacle.

    Attributes:
        config: The configuration (rad), all active joints.
        chain: ``m``: link ``m`` (of the partial chain ``R_1:m``) was brought to the target.
        target: The obstacle point (m) IK brought the link to.
    """

    config: np.ndarray
    chain: int
    target: np.ndarray


@dataclass(frozen=True)
class _Run:
    """What every step of one Algorithm 4 run shares."""

    kin: ChainKinematics
    options: DeltaOptions
    rng: np.random.Generator
    start: np.ndarray  # the scene's start configuration (rad): IK for p_l starts there


def algorithm4(scene: Scene, options: DeltaOptions = DeltaOptions(), *, log_level: int = logging.WARNING) -> DeltaReport:
    """delta* by the paper's Algorithm 4 ("Estimation of delta*"), in rad.

    For each obstacle and each partial chain ``R_1:m`` (``m = 1..n``): IK for ``p_l`` from
    the scene's start configuration gives ``c_l`` and ``J_l`` (line 5); IK for each ``p_u``
    from ``c_l`` gives ``c_u`` and ``J_u`` (line 7); ``Delta c = |c_u - c_l|`` (shorter way
    round on wrapping joints, line 8); ``J_avg = (J_l + J_u) / 2`` (line 9); per sample the
    entry ``||(Delta c(k) ||J_avg(:, k)||)_k||_2 / ||J_avg||_2`` (line 10, made an angle,
    see the module docstring); ``delta_{O,m}`` = their minimum over the samples (line 12),
    ``delta_O = max_m`` over the chains that reach it (line 14),
    ``delta* = min_O`` (line 16). ``J`` is the linear Jacobian (m/rad) of the body point of
    link ``m`` at the target, columns ``1..m``.

    Args:
        scene: The scene (:class:`nopath.model.scene.Scene`).
        options: Sample count ``S``, seed, IK and reach parameters.
        log_level: Level at which obstacles left out of delta* are logged (default
            ``WARNING``; the ``nopath check`` resolution check passes ``DEBUG``).

    Raises:
        ResolutionError: No obstacles, an obstacle thinner than ``options.min_thickness``,
            a prismatic active joint, or no obstacle reached by any chain (the message says
            whether it is out of reach or IK failed).
    """
    t0 = time.perf_counter()
    kin, thickness, gaps = prepare(scene, options)
    rng = np.random.default_rng(options.seed)
    start = np.asarray(scene.start, dtype=float)
    lo, hi = workspace_box(kin, start, options, rng)
    run = _Run(kin, options, rng, start)
    per = []
    for o in scene.obstacles:
        gap, gap_to = gaps[o.name]
        rec = ObstacleDelta(o.name, thickness[o.name], gap, gap_to)
        _obstacle_delta(run, o, rec, lo, hi)
        per.append(rec)
    return build_report(scene, "algorithm4", per, options.samples, t0, options, log_level)


# -- line 4: the faces ------------------------------------------------------------------------
def sweep_direction(kin: ChainKinematics, start: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """``axis_1 x (centre - origin_1)`` at the start (unit), the way joint 1 sweeps the obstacle.

    ``start`` is a configuration (rad), ``centre`` the obstacle's centre (m).
    """
    kin.forward(start)
    seg = kin.active_segment[0]
    _, w = kin.joint_frames()
    origin = kin.segment_ends(seg)[0]
    axis = w[seg][:, 0]
    d = np.cross(axis, centre - origin)
    if np.linalg.norm(d) < 1e-9:
        d = perpendicular(axis / max(np.linalg.norm(axis), 1e-12), centre - origin)
    return cast(np.ndarray, d / np.linalg.norm(d))


# -- lines 2-14: one obstacle -----------------------------------------------------------------
def _obstacle_delta(run: _Run, o: Obstacle, rec: ObstacleDelta, lo: np.ndarray, hi: np.ndarray) -> None:
    """Fill ``rec`` with ``delta_{O_j}`` (rad) of obstacle ``o``, or the reason it has none."""
    outside = outside_note(o, lo, hi)
    d = sweep_direction(run.kin, run.start, np.asarray(o.position, dtype=float))
    p_l, samples = (None, np.empty((0, 3))) if outside else face_points(o, d, lo, hi, run.options.samples, run.rng)
    if p_l is None or len(samples) == 0:
        rec.per_chain = (None,) * run.kin.n
        rec.note = outside or "out of reach: no point of its crossing faces lies in the box the links can sweep"
    else:
        chains: list[float | None] = []
        best_residual = math.inf
        for m in range(1, run.kin.n + 1):
            delta_m, residual = _chain_delta(run, m, p_l, samples, rec)
            chains.append(delta_m)
            best_residual = min(best_residual, residual)
        rec.per_chain = tuple(chains)
        _conclude(run, rec, len(samples), best_residual)
    if rec.delta is None and not outside:
        why = ("no point of its far face lies in the box the links can sweep" if p_l is None or len(samples) == 0
               else rec.note)
        _touched_but_not_crossed(run, o, rec, lo, hi, why)


def _touched_but_not_crossed(run: _Run, o: Obstacle, rec: ObstacleDelta, lo: np.ndarray, hi: np.ndarray,
                             why: str) -> None:
    """An obstacle lines 5-12 carried no link across (``why``): left out only if no link can
    touch it (:func:`reach_witness`); else ``delta_{O_j}`` is eq. delta_star with
    :func:`~nopath.resolution.workspace.jacobian_bound` (rad)."""
    witness = reach_witness(run.kin, o, run.start, run.options, run.rng, lo, hi)
    if witness is None:
        rec.note += (f"; and no link touches it (IK put no link into it at any of {REACH_TARGETS} points of its "
                     f"surface nearest the base)")
        return
    bound = jacobian_bound(run.kin)
    rec.delta = rec.width / bound
    rec.note = (f"link {witness.chain} touches it, but Algorithm 4 carries no link across it ({why}); its delta is "
                f"eq. delta_star's bound min(w, d_gap) / {bound:.3f} m/rad, the largest ||J|| anywhere")


def reach_witness(kin: ChainKinematics, o: Obstacle, start: np.ndarray, options: DeltaOptions,
                  rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray) -> Reach | None:
    """A configuration (rad) in which a link segment passes through obstacle ``o``, or None.

    The reach test of Algorithm 4 (see the module docstring). Targets are points just
    inside the obstacle (a quarter of its thickness below the surface, m): the point
    nearest joint 1's origin and the points of both crossing faces nearest it, up to
    :data:`REACH_TARGETS` of them inside the swept box ``[lo, hi]``. For each, the
    longest chain first, IK (from ``start``, then ``options.ik.restarts`` random starts)
    moves a link's segment onto it; a solution counts only when the segment then meets
    the obstacle (:func:`~nopath.resolution.geometry.segments_touch`).
    """
    centre = np.asarray(o.position, dtype=float)
    kin.forward(start)
    origin = kin.segment_ends(kin.active_segment[0])[0]
    inward = 0.125 * min(obstacle_thickness(o), 2.0)  # a quarter of the way to the centre, at most 0.25 m
    _, near, far = face_samplers(o, sweep_direction(kin, start, centre), rng)
    surface = np.vstack([near(4 * REACH_TARGETS), far(4 * REACH_TARGETS)])
    surface = surface[np.all((surface >= lo) & (surface <= hi), axis=1)]
    surface = surface[np.argsort(np.linalg.norm(surface - origin, axis=1))][:REACH_TARGETS - 1]
    candidates = [_nearest_point(o, origin)] + list(surface)
    for p in candidates:
        to_centre = centre - p
        norm = float(np.linalg.norm(to_centre))
        target = p + (inward * to_centre / norm if norm > 1e-12 else 0.0)
        for m in range(kin.n, 0, -1):
            seg = kin.segments[kin.active_segment[m - 1]]
            if seg.length <= 0:
                continue
            res = kin.solve(target, m, start, options.ik, rng, min(options.ik.tolerance * 10, 0.5 * inward))
            if res.reached and segments_touch(o, kin.all_segment_ends(res.config)):
                return Reach(res.config, m, target)
    return None


def _nearest_point(o: Obstacle, p: np.ndarray) -> np.ndarray:
    """The point of obstacle ``o`` nearest ``p`` (m), by coal's distance query (``p`` itself if inside)."""
    M = o.placement()
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    point = coal.Sphere(1e-9)
    coal.distance(o.collision_geometry(), coal.Transform3s(np.asarray(M.rotation), np.asarray(M.translation)),
                  point, coal.Transform3s(np.eye(3), np.asarray(p, dtype=float)), req, res)
    return np.asarray(res.getNearestPoint1(), dtype=float)


def _conclude(run: _Run, rec: ObstacleDelta, n_samples: int, best_residual: float) -> None:
    """Line 14 (``delta_{O_j} = max_m delta_{O_j, m}``, scaled for R_2), or why no chain reached ``O_j``."""
    defined = [v for v in rec.per_chain if v is not None]
    if defined:
        rec.delta = max(defined) * rec.width / rec.thickness
    elif rec.unreachable >= rec.points:
        ik = run.options.ik
        rec.note = (f"IK failed: no partial chain R_1:1..R_1:{run.kin.n} brought a link within the reach "
                    f"tolerance of any of the {1 + n_samples} points (p_l and {n_samples} on the opposite "
                    f"face); best residual {best_residual:.3g} m after up to {ik.max_iterations} "
                    f"iterations and {ik.restarts} restarts. If the links can touch it, raise "
                    f"DeltaOptions.ik.max_iterations / restarts or DeltaOptions.reach_tolerance")
    else:
        rec.note = (f"every reached pair was pierced by one link (no sweep) or degenerate "
                    f"({rec.pierced} pierced of {rec.points} points)")


def reach_tolerance(seg: LinkSegment, thickness: float, options: DeltaOptions) -> float:
    """Distance (m) from link ``seg`` within which IK counts a point as reached.

    ``options.reach_tolerance`` if given; else the link's radius, but never more than a
    quarter of the obstacle's thickness (m; otherwise one pose "reaches" both faces and
    ``Delta c`` collapses to 0), and at least ``options.ik.tolerance``.
    """
    if options.reach_tolerance is not None:
        return options.reach_tolerance
    return max(min(seg.radius, 0.25 * thickness), options.ik.tolerance)


# -- lines 5-12: one partial chain ------------------------------------------------------------
def _chain_delta(run: _Run, m: int, p_l: np.ndarray, samples: np.ndarray,
                 rec: ObstacleDelta) -> tuple[float | None, float]:
    """``(delta_{O_j, m}`` (rad) or None, the best IK residual (m)) of chain ``R_1:m``; counts into ``rec``."""
    kin, options = run.kin, run.options
    seg_index = kin.active_segment[m - 1]
    seg = kin.segments[seg_index]
    tol = reach_tolerance(seg, rec.thickness, options)
    rec.points += 1 + len(samples)
    if seg.length <= 0:
        rec.unreachable += 1 + len(samples)
        return None, math.inf
    res_l = kin.solve(p_l, m, run.start, options.ik, run.rng, tol)  # line 5
    if not res_l.reached:
        rec.unreachable += 1 + len(samples)
        return None, res_l.residual
    kin.forward(res_l.config)
    ends_l = kin.segment_ends(seg_index)
    J_l = kin.point_jacobian(seg_index, res_l.s * seg.far_end, m)
    entries = []
    best_residual = res_l.residual
    for p_u in samples:
        entry, residual = _sample_entry(run, m, res_l, ends_l, J_l, p_u, tol, rec)
        best_residual = min(best_residual, residual)
        if entry is not None:
            entries.append(entry)
    return (min(entries) if entries else None), best_residual  # line 12


def _sample_entry(run: _Run, m: int, res_l: IKResult, ends_l: tuple[np.ndarray, np.ndarray], J_l: np.ndarray,
                  p_u: np.ndarray, tol: float, rec: ObstacleDelta) -> tuple[float | None, float]:
    """Lines 7-10 for one sample ``p_u``: ``(entry (rad) or None, IK residual (m))``; counts into ``rec``."""
    kin = run.kin
    seg_index = kin.active_segment[m - 1]
    a_l, b_l = ends_l
    ab = b_l - a_l
    s = float(np.clip((p_u - a_l) @ ab / max(ab @ ab, 1e-30), 0, 1))
    if m == 1 and np.linalg.norm(a_l + s * ab - p_u) <= tol:
        rec.pierced += 1
        return None, math.inf
    # The body point x_r that touches p_l is carried to p_u. A single joint cannot move
    # one point across a face, so for m = 1 the contact slides along the link (a lone link
    # sweeps perpendicular to itself, through the obstacle).
    res_u = kin.solve(p_u, m, res_l.config, run.options.ik, run.rng, tol, fixed_s=None if m == 1 else res_l.s)
    if not res_u.reached:
        rec.unreachable += 1
        return None, res_u.residual
    kin.forward(res_u.config)
    J_u = kin.point_jacobian(seg_index, res_u.s * kin.segments[seg_index].far_end, m)
    dc = wrapped_difference(res_u.config[:m], res_l.config[:m], kin.wraps[:m])  # line 8
    return weighted_displacement(dc, J_l, J_u), res_u.residual


def weighted_displacement(dc: np.ndarray, J_l: np.ndarray, J_u: np.ndarray) -> float | None:
    """Algorithm 4, lines 9-10, as an angle (rad): ``||(Delta c(k) ||J_avg(:, k)||)_k||_2 / ||J_avg||_2``.

    ``dc`` is ``Delta c`` (rad, one per joint of the chain), ``J_l`` and ``J_u`` the
    ``(3, m)`` linear Jacobians (m/rad) at ``c_l`` and ``c_u``; ``J_avg = (J_l + J_u) / 2``.
    None when ``J_avg`` vanishes (``||J_avg||_2 <= 1e-12`` m/rad). For one joint it is
    ``Delta c`` (see the module docstring).
    """
    J_avg = 0.5 * (J_l + J_u)
    spec = float(np.linalg.norm(J_avg, 2))
    if spec <= 1e-12:
        return None
    return float(np.linalg.norm(dc * np.linalg.norm(J_avg, axis=0))) / spec
