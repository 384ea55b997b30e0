"""Obstacle geometry for delta* (paper, eq. delta_star): ``w_obs``, ``d_gap`` and chords.

* :func:`obstacle_thickness`: ``w_obs``, an obstacle's thinnest dimension (m).
* :func:`obstacle_gaps`: ``d_gap``, its smallest positive distance to another obstacle (m)
  (requirement R_2). Touching or overlapping obstacles form one obstacle and have no gap.
* :func:`chord_parameters`: where link segments lie inside an obstacle (the numerical
  method's "entry and exit points").
* :func:`outside_note`: whether an obstacle lies wholly outside the box the links sweep.
* :func:`segments_touch`: whether link segments meet an obstacle (the reach test's evidence).
"""

from __future__ import annotations

import math
from typing import cast

import coal
import numpy as np

from nopath.exceptions import ResolutionError
from nopath.model.obstacles import SHAPES, Obstacle

__all__ = [
    "box_frame",
    "checked_thickness",
    "chord_parameters",
    "obstacle_gaps",
    "obstacle_thickness",
    "outside_note",
    "perpendicular",
    "segments_touch",
]

_TOUCH = 1e-9  # m: obstacles closer than this touch (no gap between them)

# Obstacle checks on construction that its shape's parameters are set (a sphere's radius, a
# cylinder's radius and length...): cast(float, o.radius) states that for the type checker.


def box_frame(o: Obstacle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre (m), rotation and edge lengths (m) of a box, or of a mesh's local bounding box."""
    M = o.placement()
    R = np.asarray(M.rotation)
    if o.shape == "box":
        return np.asarray(o.position, dtype=float), R, np.asarray(o.size, dtype=float)
    g = o.collision_geometry()
    g.computeLocalAABB()
    lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
    return np.asarray(o.position, dtype=float) + R @ (0.5 * (lo + hi)), R, hi - lo


def obstacle_thickness(o: Obstacle) -> float:
    """``w_obs`` of eq. delta_star: an obstacle's thinnest dimension (m).

    Box: its shortest edge; sphere: its diameter; cylinder: ``min(diameter, length)``;
    capsule: its diameter; mesh: the shortest edge of its local bounding box.

    Raises:
        ResolutionError: An unknown shape (the message lists the valid ones).
    """
    if o.shape in ("box", "mesh"):
        return float(np.min(box_frame(o)[2]))
    if o.shape == "sphere":
        return 2.0 * float(cast(float, o.radius))
    if o.shape == "cylinder":
        return min(2.0 * float(cast(float, o.radius)), float(cast(float, o.length)))
    if o.shape == "capsule":
        return 2.0 * float(cast(float, o.radius))
    if o.shape == "cone":
        raise ResolutionError(f"obstacle '{o.name}' is a cone: its tip has no thickness, so delta* (eq. delta_star) "
                              f"would be 0 rad; give the grid instead (--resolution N or --step DEG)")
    raise ResolutionError(f"obstacle '{o.name}': unknown shape '{o.shape}'; valid: {', '.join(SHAPES)}")


def checked_thickness(obstacles: tuple[Obstacle, ...], min_thickness: float) -> dict[str, float]:
    """``w_obs`` (m) per obstacle name.

    Raises:
        ResolutionError: An obstacle thinner than ``min_thickness`` (m): its delta* would
            be (nearly) 0 rad.
    """
    out = {}
    for o in obstacles:
        w = obstacle_thickness(o)
        if not (math.isfinite(w) and w >= min_thickness):
            dims = {"box": f"size {list(o.size or ())}", "sphere": f"radius {o.radius}",
                    "cylinder": f"radius {o.radius}, length {o.length}", "capsule": f"radius {o.radius}"}.get(o.shape, o.shape)
            raise ResolutionError(
                f"obstacle '{o.name}' ({o.shape}, {dims} m) is {w:.3g} m thick at its thinnest; delta* "
                f"scales with the thickness, so it would be (nearly) 0 rad. Give every obstacle a "
                f"thickness of at least DeltaOptions.min_thickness = {min_thickness:g} m, or remove it"
            )
        out[o.name] = w
    return out


def obstacle_gaps(obstacles: tuple[Obstacle, ...]) -> dict[str, tuple[float | None, str | None]]:
    """``d_gap`` per obstacle (requirement R_2): its smallest positive distance (m) to another one, and which.

    Obstacles closer than 1e-9 m touch or overlap; they form one obstacle, and the pair has
    no gap (None when an obstacle has no positive gap to any other).
    """
    geoms = [(o.collision_geometry(), o.placement()) for o in obstacles]
    tfs = [coal.Transform3s(np.asarray(M.rotation), np.asarray(M.translation)) for _, M in geoms]
    best: dict[str, tuple[float | None, str | None]] = {o.name: (None, None) for o in obstacles}
    for i in range(len(obstacles)):
        for j in range(i + 1, len(obstacles)):
            req, res = coal.DistanceRequest(), coal.DistanceResult()
            d = float(coal.distance(geoms[i][0], tfs[i], geoms[j][0], tfs[j], req, res))
            if d <= _TOUCH:
                continue
            for a, b in ((i, j), (j, i)):
                cur = best[obstacles[a].name][0]
                if cur is None or d < cur:
                    best[obstacles[a].name] = (d, obstacles[b].name)
    return best


# -- chords -----------------------------------------------------------------------------------
def _slab(lo: float, hi: float, Ai: np.ndarray, Di: np.ndarray, t0: np.ndarray,
          t1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``[t0, t1]`` narrowed to where ``Ai + t Di`` lies in ``[lo, hi]``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (lo - Ai) / Di
        tb = (hi - Ai) / Di
    flat = np.abs(Di) < 1e-15
    inside = (Ai >= lo) & (Ai <= hi)
    lo_t = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(ta, tb))
    hi_t = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(ta, tb))
    return np.maximum(t0, lo_t), np.minimum(t1, hi_t)


def _ball(Ac: np.ndarray, Dc: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Where ``Ac + t Dc`` lies within ``r`` (m) of the origin (the quadratic), unbounded by ``[0, 1]``."""
    qa = np.einsum("ij,ij->i", Dc, Dc)
    qb = 2 * np.einsum("ij,ij->i", Ac, Dc)
    qc = np.einsum("ij,ij->i", Ac, Ac) - r * r
    disc = qb * qb - 4 * qa * qc
    ok = (disc >= 0) & (qa > 1e-30)
    sq = np.sqrt(np.where(ok, disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(ok, (-qb - sq) / (2 * qa), np.inf)
        hi = np.where(ok, (-qb + sq) / (2 * qa), -np.inf)
    point = qa <= 1e-30
    lo = np.where(point & (qc <= 0), -np.inf, lo)
    hi = np.where(point & (qc <= 0), np.inf, hi)
    return lo, hi


def _round_chords(o: Obstacle, A: np.ndarray, D: np.ndarray, t0: np.ndarray,
                  t1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Chords of a cylinder (side and caps), or of a capsule (the union with its end spheres)."""
    r, half = float(cast(float, o.radius)), float(cast(float, o.length)) / 2
    A2, D2 = A.copy(), D.copy()
    A2[:, 2] = 0.0
    D2[:, 2] = 0.0
    lo, hi = _ball(A2, D2, r)
    c0, c1 = _slab(-half, half, A[:, 2], D[:, 2], np.maximum(t0, lo), np.minimum(t1, hi))
    if o.shape == "cylinder":
        return c0, c1
    starts, ends = [np.where(c1 >= c0, c0, np.inf)], [np.where(c1 >= c0, c1, -np.inf)]
    for z in (-half, half):
        Az = A.copy()
        Az[:, 2] -= z
        lo, hi = _ball(Az, D, r)
        s0, s1 = np.maximum(t0, lo), np.minimum(t1, hi)
        starts.append(np.where(s1 >= s0, s0, np.inf))
        ends.append(np.where(s1 >= s0, s1, -np.inf))
    return np.min(starts, axis=0), np.max(ends, axis=0)


def chord_parameters(o: Obstacle, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where segments ``a + t (b - a)``, ``t in [0, 1]``, lie inside an obstacle.

    Analytic: slabs for boxes (and a mesh's bounding box), the quadratic for spheres,
    quadratic plus end caps for cylinders, and for capsules the union of the cylinder's and
    the two end spheres' chords (a capsule is convex, so that union is one interval).

    Args:
        o: The obstacle.
        a, b: ``(k, 3)`` segment ends in the world (m).

    Returns:
        ``(t0, t1, hit)``: the chord's parameters and whether the segment meets the obstacle.

    Raises:
        ResolutionError: An unknown shape (the message lists the valid ones).
    """
    M = o.placement()
    R = np.asarray(M.rotation)
    if o.shape in ("box", "mesh"):
        centre, R, size = box_frame(o)
    else:
        centre = np.asarray(o.position, dtype=float)
    A = (np.asarray(a) - centre) @ R
    D = (np.asarray(b) - np.asarray(a)) @ R
    k = A.shape[0]
    t0 = np.zeros(k)
    t1 = np.ones(k)
    if o.shape in ("box", "mesh"):
        for i in range(3):
            t0, t1 = _slab(-size[i] / 2, size[i] / 2, A[:, i], D[:, i], t0, t1)
    elif o.shape == "sphere":
        lo, hi = _ball(A, D, float(cast(float, o.radius)))
        t0, t1 = np.maximum(t0, lo), np.minimum(t1, hi)
    elif o.shape in ("cylinder", "capsule"):
        t0, t1 = _round_chords(o, A, D, t0, t1)
    else:
        raise ResolutionError(f"obstacle '{o.name}': unknown shape '{o.shape}'; valid: {', '.join(SHAPES)}")
    hit = t1 >= t0
    return np.where(hit, t0, 0.0), np.where(hit, t1, 0.0), hit


# -- placement --------------------------------------------------------------------------------
def perpendicular(v: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Unit vector perpendicular to unit ``v``, as close to ``d`` as possible."""
    p = d - (d @ v) * v
    if np.linalg.norm(p) < 1e-9:
        p = np.cross(v, [1.0, 0.0, 0.0])
        if np.linalg.norm(p) < 1e-9:
            p = np.cross(v, [0.0, 1.0, 0.0])
    return cast(np.ndarray, p / np.linalg.norm(p))


def outside_note(o: Obstacle, lo: np.ndarray, hi: np.ndarray) -> str | None:
    """A message when the obstacle lies wholly outside the swept box ``[lo, hi]`` (m), else None."""
    g = o.collision_geometry()
    g.computeLocalAABB()
    M = o.placement()
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    gl, gh = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
    world = (gl + corners * (gh - gl)) @ np.asarray(M.rotation).T + np.asarray(M.translation)
    olo, ohi = world.min(axis=0), world.max(axis=0)
    if np.all(ohi >= lo) and np.all(olo <= hi):
        return None
    return (f"out of reach: it lies outside the box the links can sweep, "
            f"[{', '.join(f'{v:.3f}' for v in lo)}] to [{', '.join(f'{v:.3f}' for v in hi)}] m")


def segments_touch(o: Obstacle, ends: np.ndarray) -> bool:
    """Whether any of the segments ``ends`` (``(k, 2, 3)``, m) meets obstacle ``o`` (analytic,
    :func:`chord_parameters`): then a link is *in* the obstacle, which therefore bounds the
    C-space there. Zero-length segments count too (a point inside the obstacle).
    """
    ends = np.asarray(ends, dtype=float).reshape(-1, 2, 3)
    return bool(np.any(chord_parameters(o, ends[:, 0], ends[:, 1])[2]))
