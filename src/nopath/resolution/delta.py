"""delta*: the largest C-space step that keeps the bitmap equivalent to the C-space.

Two estimates of the paper's eq. delta_star (Section "Choosing a resolution for CB"),

    delta* = inf_{q, x_r} min(w_obs, d_gap) / ||J(q, x_r)||,

are implemented on Pinocchio (``J`` is the linear Jacobian, m/rad, of body point ``x_r``
with respect to the active joints, and ``||.||`` its spectral norm):

* :func:`algorithm4` -- the paper's Algorithm 4 ("Estimation of delta*"). For each
  obstacle ``O_j`` and partial chain ``R_1:m``: a reference point ``p_l`` on the face of
  the obstacle's thinnest dimension and ``S`` points ``p_u`` on the opposite face; IK
  (:mod:`nopath.resolution.ik`) for each; ``Delta c = |c_u - c_l|``; the weighted displacements
  ``Delta c(k) ||J_avg(:, k)||`` with ``J_avg = (J_l + J_u) / 2``, joined over the joints
  ``k``; then min over the samples, max over ``m``, min over obstacles.
* :func:`numerical_delta` -- the paper's direct evaluation of eq. delta_star: random
  configurations, the link segments that cross an obstacle, ``chord_points`` points along
  each chord inside it, and the largest ``||J(q, x_r)||`` there.

Choices this module makes where the paper leaves room (each is documented where it is
made):

* Units and aggregation over joints. The paper's terms ``Delta c(k) ||J_avg(:, k)||``
  (line 10) are lengths (m), but delta* is an angle; and taking their minimum over the
  joints ``k`` collapses to ~0 whenever IK shares the crossing among joints (a joint that
  barely moves gives a ~0 term; measured 0.5 deg on ``two_link_torus``'s far post, where
  eq. delta_star gives 7.5 deg). Each sample's entry is therefore the 2-norm of the
  vector of those terms divided by ``||J_avg||_2``,

      e = || (Delta c(k) ||J_avg(:, k)||)_k ||_2 / ||J_avg||_2   (rad),

  the discrete counterpart of ``w / ||J||`` that the paper's footnote describes: for a
  single joint it is exactly ``Delta c``, the angle that carries the link across the
  obstacle. ``delta_{O_j, m}`` is the minimum of the entries over the ``S`` samples of
  chain ``R_1:m`` (line 12), ``delta_{O_j} = max_m delta_{O_j, m}`` over the chains that
  reach the obstacle (line 14) and ``delta* = min_j delta_{O_j}`` (line 16).
* Faces. ``p_l`` is the centre of the face *facing the sweep* of the first joint: of
  the obstacle's thinnest face pairs (ties broken this way; spheres and cylinders have
  one face pair per direction) the one whose normal is closest to
  ``axis_1 x (centre - origin_1)`` at the start. Points the links can never touch
  (outside the box the link segments sweep, e.g. above a planar robot's plane) are not
  sampled.
* Body point. IK for ``p_l`` lets the contact slide along link ``m`` (the body point
  ``x_r`` is wherever the link touches ``p_l``); IK for ``p_u`` then carries that same
  point ``x_r`` to ``p_u``, so it crosses the obstacle's interior. A single joint cannot
  move one point across a face, so chain ``R_1:1`` lets the contact slide (a lone link
  sweeps perpendicular to itself); there, pairs whose ``p_u`` the link already touches at
  ``c_l`` (it pierces both faces at once, no sweep) are skipped and counted as ``pierced``.
* R_2. The inter-obstacle gap enters both methods as in eq. delta_star: the thickness
  ``w`` of obstacle ``O_j`` is replaced by ``min(w, d_gap)``, where ``d_gap`` is its
  smallest positive distance to another obstacle (touching or overlapping obstacles form
  one obstacle and have no gap). Algorithm 4 scales ``delta_{O_j}`` by
  ``min(w, d_gap) / w`` (joint displacements are, to first order, proportional to the
  Cartesian distance crossed).
* Reach. An obstacle no chain touches cannot change the C-space's connectivity; it is
  reported with the reason and left out of the minimum. When *no* obstacle is reached,
  :class:`ResolutionError` says why (out of reach, or IK failure) instead of returning a
  meaningless value.

:func:`auto_cells` turns delta* into cells per joint with a safety factor, so the step is
at most ``safety * delta*`` (the paper requires ``delta < delta*`` strictly).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import time
from pathlib import Path
from dataclasses import asdict, dataclass

import coal
import numpy as np

from nopath.exceptions import ResolutionError
from nopath.resolution.ik import ChainKinematics, IKOptions, wrapped_difference
from nopath.model.obstacles import Obstacle

__all__ = [
    "DEFAULT_SAFETY",
    "METHODS",
    "PAPER_DELTA_STAR_DEG",
    "PAPER_SPHERE",
    "DeltaOptions",
    "DeltaReport",
    "ObstacleDelta",
    "add_arguments",
    "algorithm4",
    "auto_cells",
    "chord_parameters",
    "delta_star",
    "numerical_delta",
    "obstacle_gaps",
    "obstacle_thickness",
    "run",
]

log = logging.getLogger(__name__)

#: The grid step is at most this fraction of delta* (paper: ``delta < delta*``). 0.9 also
#: covers Algorithm 4's optimism on the paper's sphere (7.54 deg vs 6.97 deg numerically).
DEFAULT_SAFETY = 0.9
METHODS = ("algorithm4", "numerical")
#: The paper's sphere scene (Fig. 3): method -> (delta* in deg, runtime in s).
PAPER_SPHERE: dict[str, tuple[float, float]] = {"algorithm4": (7.54, 15.0), "numerical": (6.97, 170.0)}
#: The paper's delta* from Algorithm 4 for its scenes S2-S6 (deg).
PAPER_DELTA_STAR_DEG: dict[str, float] = {"s2": 41.79, "s3": 15.44, "s4": 15.25, "s5": 23.51, "s6": 16.72}
_TOUCH = 1e-9  # m: obstacles closer than this touch (no gap between them)


@dataclass(frozen=True)
class DeltaOptions:
    """Parameters of both delta* estimates.

    Attributes:
        samples: ``S``, points sampled on the opposite face per obstacle (Algorithm 4).
        configs: Random configurations of the numerical method (the paper uses 80,000).
        chord_points: Points sampled along each chord inside an obstacle (paper: 50).
        seed: Seed of the ``numpy.random.Generator`` for every random draw.
        ik: Damped-least-squares parameters of the partial-chain IK.
        safety: The grid step is at most ``safety * delta*`` (0 < safety <= 1).
        reach_tolerance: Distance (m) from a link segment up to which a point counts as
            touched by IK; ``None`` takes the link's own radius (its collision geometry's
            distance from the segment), capped at a quarter of the obstacle's thickness
            (so that no single pose touches both faces), and at least ``ik.tolerance``.
        min_thickness: Obstacles thinner than this (m) are refused: their delta* would be
            (nearly) zero.
        workspace_samples: Random configurations that bound the box the links sweep.
    """

    samples: int = 200
    configs: int = 80_000
    chord_points: int = 50
    seed: int = 0
    ik: IKOptions = IKOptions()
    safety: float = DEFAULT_SAFETY
    reach_tolerance: float | None = None
    min_thickness: float = 1e-6
    workspace_samples: int = 512

    def __post_init__(self) -> None:
        for name, low in (("samples", 1), ("configs", 1), ("chord_points", 2), ("workspace_samples", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ResolutionError(f"DeltaOptions.{name} must be an integer >= {low}, got {v!r}")
        if not (0 < self.safety <= 1):
            raise ResolutionError(f"DeltaOptions.safety must be in (0, 1], got {self.safety}")
        if self.reach_tolerance is not None and not self.reach_tolerance > 0:
            raise ResolutionError(f"DeltaOptions.reach_tolerance must be positive (m) or None, got {self.reach_tolerance}")
        if not self.min_thickness > 0:
            raise ResolutionError(f"DeltaOptions.min_thickness must be positive (m), got {self.min_thickness}")


@dataclass
class ObstacleDelta:
    """delta for one obstacle.

    Attributes:
        name: Obstacle name.
        thickness: ``w_obs``, its thinnest dimension (m).
        gap: ``d_gap``, its smallest positive distance to another obstacle (m), or None.
        gap_to: The obstacle at that distance.
        delta: Its delta (rad); None when no link reaches it (see ``note``).
        per_chain: Algorithm 4's ``delta_{O, m}`` for ``m = 1..n`` (rad, before the gap
            scaling); None where chain ``R_1:m`` reaches no sample.
        points: Sample points tried (Algorithm 4: ``p_l`` and the ``p_u``, for every chain).
        unreachable: Of those, the points IK could not bring within the reach tolerance.
        pierced: Algorithm 4 pairs skipped because link ``m`` touches ``p_u`` already at ``c_l``.
        hits: Numerical method: configurations whose link segments cross the obstacle.
        max_jacobian: Numerical method: the largest ``||J(q, x_r)||`` on a chord (m/rad).
        note: Why ``delta`` is None, or empty.
    """

    name: str
    thickness: float
    gap: float | None = None
    gap_to: str | None = None
    delta: float | None = None
    per_chain: tuple[float | None, ...] = ()
    points: int = 0
    unreachable: int = 0
    pierced: int = 0
    hits: int = 0
    max_jacobian: float | None = None
    note: str = ""

    @property
    def width(self) -> float:
        """``min(w_obs, d_gap)`` (m)."""
        return self.thickness if self.gap is None else min(self.thickness, self.gap)


@dataclass
class DeltaReport:
    """Result of one delta* estimate.

    Attributes:
        method: ``"algorithm4"`` or ``"numerical"``.
        delta: delta* (rad): the minimum over the reached obstacles.
        limiting: The obstacle that sets delta*.
        obstacles: Per-obstacle results, in scene order.
        samples: ``S`` (Algorithm 4) or the number of random configurations (numerical).
        runtime_s: Wall time of the estimate (s).
        safety: Safety factor of the implied grid.
        cells: Cells per joint of the implied grid (step <= safety * delta*).
        memory_bytes: Bytes of that grid's bitmap (one byte per cell).
    """

    method: str
    delta: float
    limiting: str
    obstacles: tuple[ObstacleDelta, ...]
    samples: int
    runtime_s: float
    safety: float = DEFAULT_SAFETY
    cells: tuple[int, ...] = ()
    memory_bytes: int = 0

    @property
    def delta_deg(self) -> float:
        """delta* in degrees."""
        return math.degrees(self.delta)

    @property
    def unreached(self) -> tuple[str, ...]:
        """Obstacles no link reaches (left out of the minimum)."""
        return tuple(o.name for o in self.obstacles if o.delta is None)

    def to_dict(self) -> dict:
        """JSON-ready dict (angles in rad and deg, lengths in m)."""
        d = asdict(self)
        d["delta_deg"] = self.delta_deg
        for o in d["obstacles"]:
            o["delta_deg"] = None if o["delta"] is None else math.degrees(o["delta"])
            o["per_chain"] = list(o["per_chain"])
        d["cells"] = list(self.cells)
        return d


# -- obstacle geometry ------------------------------------------------------------------------
def _box_frame(o: Obstacle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
    """``w_obs``: an obstacle's thinnest dimension (m).

    Box: its shortest edge; sphere: its diameter; cylinder: ``min(diameter, length)``;
    capsule: its diameter; mesh: the shortest edge of its local bounding box.
    """
    if o.shape in ("box", "mesh"):
        return float(np.min(_box_frame(o)[2]))
    if o.shape == "sphere":
        return 2.0 * float(o.radius)
    if o.shape == "cylinder":
        return min(2.0 * float(o.radius), float(o.length))
    if o.shape == "capsule":
        return 2.0 * float(o.radius)
    raise ResolutionError(f"obstacle '{o.name}': unknown shape '{o.shape}'; valid: box, sphere, cylinder, capsule, mesh")


def _check_thickness(obstacles: tuple[Obstacle, ...], options: DeltaOptions) -> dict[str, float]:
    out = {}
    for o in obstacles:
        w = obstacle_thickness(o)
        if not (math.isfinite(w) and w >= options.min_thickness):
            dims = {"box": f"size {list(o.size or ())}", "sphere": f"radius {o.radius}",
                    "cylinder": f"radius {o.radius}, length {o.length}", "capsule": f"radius {o.radius}"}.get(o.shape, o.shape)
            raise ResolutionError(
                f"obstacle '{o.name}' ({o.shape}, {dims} m) is {w:.3g} m thick at its thinnest; delta* "
                f"scales with the thickness, so it would be (nearly) 0 rad. Give every obstacle a "
                f"thickness of at least DeltaOptions.min_thickness = {options.min_thickness:g} m, or remove it"
            )
        out[o.name] = w
    return out


def obstacle_gaps(obstacles: tuple[Obstacle, ...]) -> dict[str, tuple[float | None, str | None]]:
    """``d_gap`` per obstacle: its smallest positive distance (m) to another one, and which.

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
    """
    M = o.placement()
    R = np.asarray(M.rotation)
    if o.shape in ("box", "mesh"):
        centre, R, size = _box_frame(o)
    else:
        centre = np.asarray(o.position, dtype=float)
    A = (np.asarray(a) - centre) @ R
    D = (np.asarray(b) - np.asarray(a)) @ R
    k = A.shape[0]
    t0 = np.zeros(k)
    t1 = np.ones(k)

    def slab(lo, hi, Ai, Di, t0, t1):
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (lo - Ai) / Di
            tb = (hi - Ai) / Di
        flat = np.abs(Di) < 1e-15
        inside = (Ai >= lo) & (Ai <= hi)
        lo_t = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(ta, tb))
        hi_t = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(ta, tb))
        return np.maximum(t0, lo_t), np.minimum(t1, hi_t)

    def ball(Ac, Dc, r):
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

    if o.shape in ("box", "mesh"):
        for i in range(3):
            t0, t1 = slab(-size[i] / 2, size[i] / 2, A[:, i], D[:, i], t0, t1)
    elif o.shape == "sphere":
        lo, hi = ball(A, D, float(o.radius))
        t0, t1 = np.maximum(t0, lo), np.minimum(t1, hi)
    elif o.shape in ("cylinder", "capsule"):
        r, half = float(o.radius), float(o.length) / 2
        A2, D2 = A.copy(), D.copy()
        A2[:, 2] = 0.0
        D2[:, 2] = 0.0
        lo, hi = ball(A2, D2, r)
        c0, c1 = slab(-half, half, A[:, 2], D[:, 2], np.maximum(t0, lo), np.minimum(t1, hi))
        if o.shape == "cylinder":
            t0, t1 = c0, c1
        else:
            starts, ends = [np.where(c1 >= c0, c0, np.inf)], [np.where(c1 >= c0, c1, -np.inf)]
            for z in (-half, half):
                Az = A.copy()
                Az[:, 2] -= z
                lo, hi = ball(Az, D, r)
                s0, s1 = np.maximum(t0, lo), np.minimum(t1, hi)
                starts.append(np.where(s1 >= s0, s0, np.inf))
                ends.append(np.where(s1 >= s0, s1, -np.inf))
            t0, t1 = np.min(starts, axis=0), np.max(ends, axis=0)
    else:
        raise ResolutionError(f"obstacle '{o.name}': unknown shape '{o.shape}'")
    hit = t1 >= t0
    return np.where(hit, t0, 0.0), np.where(hit, t1, 0.0), hit


def _perpendicular(v: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Unit vector perpendicular to unit ``v``, as close to ``d`` as possible."""
    p = d - (d @ v) * v
    if np.linalg.norm(p) < 1e-9:
        p = np.cross(v, [1.0, 0.0, 0.0])
        if np.linalg.norm(p) < 1e-9:
            p = np.cross(v, [0.0, 1.0, 0.0])
    return p / np.linalg.norm(p)


def _face_samplers(o: Obstacle, d: np.ndarray, rng: np.random.Generator):
    """Reference face centre and samplers of the near and far faces (Algorithm 4, line 4).

    ``d`` is the preferred crossing direction (unit): the near face is the one a sweep
    along ``d`` meets first.
    """
    if o.shape in ("box", "mesh"):
        c, R, size = _box_frame(o)
        thin = np.flatnonzero(size <= size.min() * (1 + 1e-9))
        k = int(max(thin, key=lambda i: abs(R[:, i] @ d)))
        n = R[:, k] * (1.0 if R[:, k] @ d >= 0 else -1.0)
        e = [R[:, i] for i in range(3) if i != k]
        h = [size[i] / 2 for i in range(3) if i != k]

        def face(centre):
            def draw(count):
                u = rng.uniform(-1, 1, (count, 2))
                return centre + u[:, :1] * h[0] * e[0] + u[:, 1:] * h[1] * e[1]
            return draw

        near, far = c - n * size[k] / 2, c + n * size[k] / 2
        return near, face(near), face(far)
    c = np.asarray(o.position, dtype=float)
    if o.shape == "sphere" or (o.shape == "capsule" and float(o.length) <= 0):
        r = float(o.radius)

        def hemisphere(sign):
            def draw(count):
                v = rng.normal(size=(count, 3))
                v /= np.linalg.norm(v, axis=1, keepdims=True)
                v *= np.where(v @ d * sign >= 0, 1.0, -1.0)[:, None]
                return c + r * v
            return draw

        return c - r * d, hemisphere(-1.0), hemisphere(1.0)
    R = np.asarray(o.placement().rotation)
    axis = R[:, 2]
    r, half = float(o.radius), float(o.length) / 2
    if o.shape == "capsule" or 2 * r <= 2 * half:
        dp = _perpendicular(axis, d)
        side = np.cross(axis, dp)

        def half_shell(sign):
            def draw(count):
                phi = rng.uniform(-math.pi / 2, math.pi / 2, count)
                z = rng.uniform(-half, half, count)
                return c + r * (sign * np.cos(phi)[:, None] * dp + np.sin(phi)[:, None] * side) + z[:, None] * axis
            return draw

        return c - r * dp, half_shell(-1.0), half_shell(1.0)
    sign = 1.0 if axis @ d >= 0 else -1.0
    u1 = _perpendicular(axis, d)
    u2 = np.cross(axis, u1)

    def cap(centre):
        def draw(count):
            rr = r * np.sqrt(rng.random(count))
            th = rng.uniform(0, 2 * math.pi, count)
            return centre + (rr * np.cos(th))[:, None] * u1 + (rr * np.sin(th))[:, None] * u2
        return draw

    near, far = c - sign * half * axis, c + sign * half * axis
    return near, cap(near), cap(far)


def _inside(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.all((points >= lo - 1e-12) & (points <= hi + 1e-12), axis=1)


def _face_points(o, d, lo, hi, count, rng):
    """``p_l`` (or None) and up to ``count`` points ``p_u`` inside the workspace box ``[lo, hi]``."""
    near_centre, near, far = _face_samplers(o, d, rng)

    def accepted(draw, want):
        got, drawn = [], 0
        while sum(len(g) for g in got) < want and drawn < 200 * want:
            batch = draw(4 * want)
            drawn += len(batch)
            got.append(batch[_inside(batch, lo, hi)])
        pts = np.concatenate(got) if got else np.empty((0, 3))
        return pts[:want]

    samples = accepted(far, count)
    if _inside(near_centre[None], lo, hi)[0]:
        ref = near_centre
    else:
        cand = accepted(near, count)
        ref = cand[np.argmin(np.linalg.norm(cand - near_centre, axis=1))] if len(cand) else None
    return ref, samples


# -- shared set-up --------------------------------------------------------------------------
def _prepare(scene, options: DeltaOptions):
    if not scene.obstacles:
        raise ResolutionError(
            f"scene '{scene.name}' has no obstacles: delta* (paper, eq. delta_star) is unbounded and "
            f"any resolution keeps the (obstacle-free) C-space connected; choose the resolution directly"
        )
    thickness = _check_thickness(tuple(scene.obstacles), options)
    kin = ChainKinematics(scene.robot)
    gaps = obstacle_gaps(tuple(scene.obstacles))
    return kin, thickness, gaps


def _workspace_box(kin: ChainKinematics, start: np.ndarray, options: DeltaOptions, rng) -> tuple[np.ndarray, np.ndarray]:
    """Box (m) that contains every link segment in every configuration, inflated by the link radii.

    Along each world axis where random configurations (and the start) spread the segment
    ends, the box is widened to joint 1's origin +- the sum of all segment lengths (an
    upper bound of the reach of a serial chain); an axis along which they do not spread at
    all (a planar robot's normal) keeps the sampled, flat extent.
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


def _outside_note(o: Obstacle, lo: np.ndarray, hi: np.ndarray) -> str | None:
    """A message when the obstacle lies wholly outside the swept box, else None."""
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


def _finish(scene, method, per: list[ObstacleDelta], samples: int, t0: float, options: DeltaOptions) -> DeltaReport:
    reached = [o for o in per if o.delta is not None]
    if not reached:
        lines = "; ".join(f"'{o.name}': {o.note}" for o in per)
        raise ResolutionError(
            f"{method}: no link of '{scene.robot.name}' reaches any obstacle of scene '{scene.name}', "
            f"so delta* is undefined ({lines}). Move the obstacles within the arm's reach, remove the "
            f"ones it cannot reach, or give the resolution explicitly"
        )
    for o in per:
        if o.delta is None:
            log.warning("%s: obstacle '%s' is left out of delta*: %s", method, o.name, o.note)
    lim = min(reached, key=lambda o: o.delta)
    report = DeltaReport(method, float(lim.delta), lim.name, tuple(per), samples, time.perf_counter() - t0, options.safety)
    report.cells = auto_cells(scene, report, options.safety)
    report.memory_bytes = scene.grid(report.cells).memory_bytes()
    return report


# -- Algorithm 4 ------------------------------------------------------------------------------
def _sweep_direction(kin: ChainKinematics, start: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """``axis_1 x (centre - origin_1)`` at the start (unit), the way joint 1 sweeps the obstacle."""
    kin.forward(start)
    seg = kin.active_segment[0]
    v, w = kin.joint_frames()
    origin = kin.segment_ends(seg)[0]
    axis = w[seg][:, 0]
    d = np.cross(axis, centre - origin)
    if np.linalg.norm(d) < 1e-9:
        d = _perpendicular(axis / max(np.linalg.norm(axis), 1e-12), centre - origin)
    return d / np.linalg.norm(d)


def algorithm4(scene, options: DeltaOptions = DeltaOptions()) -> DeltaReport:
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

    Raises:
        ResolutionError: No obstacles, an obstacle thinner than ``options.min_thickness``,
            a prismatic active joint, or no obstacle reached by any chain (the message says
            whether it is out of reach or IK failed).
    """
    t0 = time.perf_counter()
    kin, thickness, gaps = _prepare(scene, options)
    rng = np.random.default_rng(options.seed)
    start = np.asarray(scene.start, dtype=float)
    lo, hi = _workspace_box(kin, start, options, rng)
    per = []
    for o in scene.obstacles:
        gap, gap_to = gaps[o.name]
        rec = ObstacleDelta(o.name, thickness[o.name], gap, gap_to)
        per.append(rec)
        outside = _outside_note(o, lo, hi)
        d = _sweep_direction(kin, start, np.asarray(o.position, dtype=float))
        p_l, samples = (None, np.empty((0, 3))) if outside else _face_points(o, d, lo, hi, options.samples, rng)
        if p_l is None or len(samples) == 0:
            rec.per_chain = (None,) * kin.n
            rec.note = outside or "out of reach: no point of its crossing faces lies in the box the links can sweep"
            continue
        chains: list[float | None] = []
        best_residual = math.inf
        for m in range(1, kin.n + 1):
            seg_index = kin.active_segment[m - 1]
            seg = kin.segments[seg_index]
            # a point counts as reached within the link's radius, but never within a quarter of the
            # obstacle's thickness: otherwise one pose "reaches" both faces and Delta c collapses to 0
            tol = options.reach_tolerance if options.reach_tolerance is not None else max(
                min(seg.radius, 0.25 * rec.thickness), options.ik.tolerance)
            rec.points += 1 + len(samples)
            if seg.length <= 0:
                rec.unreachable += 1 + len(samples)
                chains.append(None)
                continue
            res_l = kin.solve(p_l, m, start, options.ik, rng, tol)
            best_residual = min(best_residual, res_l.residual)
            if not res_l.reached:
                rec.unreachable += 1 + len(samples)
                chains.append(None)
                continue
            kin.forward(res_l.config)
            a_l, b_l = kin.segment_ends(seg_index)
            J_l = kin.point_jacobian(seg_index, res_l.s * seg.far_end, m)
            entries = []
            for p_u in samples:
                ab = b_l - a_l
                s = float(np.clip((p_u - a_l) @ ab / max(ab @ ab, 1e-30), 0, 1))
                if m == 1 and np.linalg.norm(a_l + s * ab - p_u) <= tol:
                    rec.pierced += 1
                    continue
                # The body point x_r that touches p_l is carried to p_u. A single joint
                # cannot move one point across a face, so for m = 1 the contact slides along
                # the link (a lone link sweeps perpendicular to itself, through the obstacle).
                res_u = kin.solve(p_u, m, res_l.config, options.ik, rng, tol, fixed_s=None if m == 1 else res_l.s)
                best_residual = min(best_residual, res_u.residual)
                if not res_u.reached:
                    rec.unreachable += 1
                    continue
                kin.forward(res_u.config)
                J_u = kin.point_jacobian(seg_index, res_u.s * seg.far_end, m)
                dc = wrapped_difference(res_u.config[:m], res_l.config[:m], kin.wraps[:m])
                J_avg = 0.5 * (J_l + J_u)
                spec = float(np.linalg.norm(J_avg, 2))
                if spec <= 1e-12:
                    continue
                # Line 10's terms Delta c(k) ||J_avg(:, k)|| (m), joined by their 2-norm and made
                # an angle by ||J_avg||_2 (see the module docstring).
                entries.append(float(np.linalg.norm(dc * np.linalg.norm(J_avg, axis=0))) / spec)
            chains.append(min(entries) if entries else None)
        rec.per_chain = tuple(chains)
        defined = [v for v in chains if v is not None]
        if defined:
            rec.delta = max(defined) * rec.width / rec.thickness
        elif rec.unreachable >= rec.points:
            rec.note = (f"IK failed: no partial chain R_1:1..R_1:{kin.n} brought a link within the reach "
                        f"tolerance of any of the {1 + len(samples)} points (p_l and {len(samples)} on the opposite "
                        f"face); best residual {best_residual:.3g} m after up to {options.ik.max_iterations} "
                        f"iterations and {options.ik.restarts} restarts. If the links can touch it, raise "
                        f"DeltaOptions.ik.max_iterations / restarts or DeltaOptions.reach_tolerance")
        else:
            rec.note = (f"every reached pair was pierced by one link (no sweep) or degenerate "
                        f"({rec.pierced} pierced of {rec.points} points)")
    return _finish(scene, "algorithm4", per, options.samples, t0, options)


# -- the numerical definition -----------------------------------------------------------------
def numerical_delta(scene, options: DeltaOptions = DeltaOptions()) -> DeltaReport:
    """delta* by direct evaluation of eq. delta_star (paper, Section "Computing delta*"), in rad.

    ``options.configs`` configurations are drawn uniformly within the joint bounds. For each
    one, every link segment is intersected analytically with every obstacle
    (:func:`chord_parameters`); along each chord inside obstacle ``O``, ``options.chord_points``
    points ``x_r`` (entry and exit included) get ``||J(q, x_r)||_2`` from Pinocchio's joint
    Jacobians. ``delta_O = min(w_O, d_gap_O) / max ||J||`` and ``delta* = min_O delta_O``.
    Being an infimum over samples, it can only overestimate the true value, by at most
    the sampling error.

    Raises:
        ResolutionError: As :func:`algorithm4`; an obstacle no sampled configuration
            crosses is reported, and if that holds for all of them the error says so.
    """
    t0 = time.perf_counter()
    kin, thickness, gaps = _prepare(scene, options)
    rng = np.random.default_rng(options.seed)
    configs = kin.random_configs(options.configs, rng)
    nseg = len(kin.segments)
    ends = np.empty((len(configs), nseg, 2, 3))
    for i, c in enumerate(configs):
        ends[i] = kin.all_segment_ends(c)
    usable = np.array([s.length > 0 for s in kin.segments])
    A = ends[:, :, 0].reshape(-1, 3)
    B = ends[:, :, 1].reshape(-1, 3)
    hits: dict[int, list[tuple[int, int, float, float]]] = {}
    counts = np.zeros(len(scene.obstacles), dtype=int)
    for oi, o in enumerate(scene.obstacles):
        ta, tb, hit = chord_parameters(o, A, B)
        hit = hit.reshape(len(configs), nseg) & usable[None]
        counts[oi] = int(np.count_nonzero(hit.any(axis=1)))
        for ci, si in zip(*np.nonzero(hit)):
            flat = ci * nseg + si
            hits.setdefault(int(ci), []).append((oi, int(si), float(ta[flat]), float(tb[flat])))
    max_j = np.zeros(len(scene.obstacles))
    ts = np.linspace(0.0, 1.0, options.chord_points)
    for ci, items in hits.items():
        kin.forward(configs[ci])
        v, w = kin.joint_frames()
        for oi, si, ta, tb in items:
            a, b = ends[ci, si]
            pts = a + (ta + (tb - ta) * ts)[:, None] * (b - a)
            r = pts - a
            cols = v[si].T[None] + np.cross(w[si].T[None], r[:, None, :])  # (P, n, 3): column k = v_k + w_k x r
            norm = float(np.max(np.linalg.norm(cols, ord=2, axis=(1, 2))))
            max_j[oi] = max(max_j[oi], norm)
    lo, hi = None, None
    per = []
    for oi, o in enumerate(scene.obstacles):
        gap, gap_to = gaps[o.name]
        rec = ObstacleDelta(o.name, thickness[o.name], gap, gap_to, hits=int(counts[oi]))
        if counts[oi] and max_j[oi] > 0:
            rec.max_jacobian = float(max_j[oi])
            rec.delta = rec.width / rec.max_jacobian
        else:
            if lo is None:
                lo, hi = _workspace_box(kin, np.asarray(scene.start, dtype=float), options, rng)
            rec.note = _outside_note(o, lo, hi) or (
                f"none of the {len(configs):,} random configurations puts a link segment through it; "
                f"it may be reachable only from a small set of configurations: raise DeltaOptions.configs")
        per.append(rec)
    return _finish(scene, "numerical", per, options.configs, t0, options)


# -- public helpers ---------------------------------------------------------------------------
def delta_star(scene, method: str = "algorithm4", options: DeltaOptions = DeltaOptions()) -> DeltaReport:
    """delta* (rad) of a scene by ``method``: ``"algorithm4"`` or ``"numerical"``."""
    if method == "algorithm4":
        return algorithm4(scene, options)
    if method == "numerical":
        return numerical_delta(scene, options)
    raise ResolutionError(f"unknown delta* method {method!r}; valid: {', '.join(METHODS)}")


def auto_cells(scene, report: DeltaReport, safety: float | None = None) -> tuple[int, ...]:
    """Cells per active joint so that every joint's step is at most ``safety * delta*`` (rad).

    ``N_i = ceil((upper_i - lower_i) / (safety * delta*))``, at least 3 on wrapping joints.
    Memory is the caller's to check (``scene.grid(cells).check_fits(...)``).

    Args:
        scene: The scene (its active joints' bounds, rad).
        report: A delta* estimate.
        safety: In ``(0, 1]``; default ``report.safety``.
    """
    safety = report.safety if safety is None else safety
    if not (0 < safety <= 1):
        raise ResolutionError(f"safety factor must be in (0, 1], got {safety}")
    if not (math.isfinite(report.delta) and report.delta > 0):
        raise ResolutionError(f"delta* must be a positive angle (rad), got {report.delta}")
    step = safety * report.delta
    out = []
    for j in scene.robot.joints:
        if j.prismatic:
            raise ResolutionError(f"joint '{j.name}' is prismatic (m); delta* (rad) does not give its cells")
        n = max(1, math.ceil((j.upper - j.lower) / step - 1e-9))
        out.append(max(n, 3) if j.wraps else n)
    return tuple(out)


# -- CLI glue ---------------------------------------------------------------------------------
def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``nopath resolution SCENE.yaml``."""
    p.add_argument("scene", nargs="+", help="scene YAML file(s)")
    p.add_argument("--markdown", metavar="FILE", default=None,
                   help="also write a markdown table of every scene beside the paper's values")
    p.add_argument("--method", choices=("algorithm4", "numerical", "both"), default="both",
                   help="Algorithm 4, the numerical definition (eq. delta_star), or both (default)")
    p.add_argument("--samples", type=int, default=DeltaOptions.samples,
                   help=f"Algorithm 4: points on the opposite face per obstacle (default {DeltaOptions.samples})")
    p.add_argument("--configs", type=int, default=DeltaOptions.configs,
                   help=f"numerical: random configurations (default {DeltaOptions.configs:,})")
    p.add_argument("--safety", type=float, default=DEFAULT_SAFETY,
                   help=f"grid step <= SAFETY * delta* (default {DEFAULT_SAFETY})")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def _fmt_mem(n: int) -> str:
    for unit, f in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= f:
            return f"{n / f:.2f} {unit}"
    return f"{n} B"


def _print_report(path: str, scene, rep: DeltaReport) -> None:
    what = f"S = {rep.samples} points per face" if rep.method == "algorithm4" else f"{rep.samples:,} configurations"
    paper = ""
    if scene.name == "sphere_delta" and rep.method in PAPER_SPHERE:
        deg, sec = PAPER_SPHERE[rep.method]
        paper = f"   [paper: {deg:.2f} deg in {sec:.0f} s]"
    elif rep.method == "algorithm4" and scene.name in PAPER_DELTA_STAR_DEG:
        paper = f"   [paper's {scene.name.upper()}: {PAPER_DELTA_STAR_DEG[scene.name]:.2f} deg]"
    print(f"{path}: delta* = {rep.delta_deg:.2f} deg  ({rep.method}, {what}, {rep.runtime_s:.2f} s){paper}")
    print(f"  {'obstacle':<14} {'w (m)':>7} {'gap (m)':>8} {'delta (deg)':>11}  detail")
    for o in rep.obstacles:
        gap = "-" if o.gap is None else f"{o.gap:.3f}"
        dl = "-" if o.delta is None else f"{math.degrees(o.delta):.2f}"
        if rep.method == "algorithm4":
            chains = ", ".join("-" if v is None else f"{math.degrees(v):.1f}" for v in o.per_chain)
            detail = f"chains [{chains}] deg; unreachable {o.unreachable}/{o.points}, pierced {o.pierced}"
        else:
            detail = f"{o.hits:,} configs cross it" + ("" if o.max_jacobian is None else f", max ||J|| {o.max_jacobian:.3f} m/rad")
        if o.note:
            detail += f"; {o.note}"
        mark = " *" if o.name == rep.limiting else ""
        print(f"  {o.name + mark:<14} {o.thickness:>7.3f} {gap:>8} {dl:>11}  {detail}")
    dims = "x".join(str(c) for c in rep.cells)
    size = math.prod(rep.cells)
    print(f"  grid at step <= {rep.safety:g} delta* = {math.degrees(rep.safety * rep.delta):.2f} deg: "
          f"{dims} = {size:,} cells, bitmap {_fmt_mem(rep.memory_bytes)}")


def markdown_table(rows: list[tuple[str, object, list[DeltaReport]]], command: str) -> str:
    """Markdown table of delta* per scene (ours by each method, the paper's), with the command."""
    import os
    import platform

    head = ("| scene | method | delta* (deg) | limiting obstacle | samples | time (s) | implied grid | paper (deg) |\n"
            "|---|---|---|---|---|---|---|---|\n")
    lines = []
    for path, scene, reports in rows:
        for r in reports:
            paper = "-"
            if scene.name == "sphere_delta" and r.method in PAPER_SPHERE:
                paper = f"{PAPER_SPHERE[r.method][0]:.2f} (in {PAPER_SPHERE[r.method][1]:.0f} s)"
            elif r.method == "algorithm4" and scene.name in PAPER_DELTA_STAR_DEG:
                paper = f"{PAPER_DELTA_STAR_DEG[scene.name]:.2f}"
            lines.append(f"| {scene.name} | {r.method} | {r.delta_deg:.2f} | {r.limiting} | {r.samples:,} "
                         f"| {r.runtime_s:.2f} | {'x'.join(map(str, r.cells))} | {paper} |")
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    return f"Machine: {machine}. Command: `{command}`\n\n" + head + "\n".join(lines) + "\n"


def run(args) -> int:
    """``nopath resolution``: print delta* (Algorithm 4 and/or eq. delta_star) and the grid it implies."""
    from nopath.model.scene import load_scene

    if args.markdown:
        target = Path(args.markdown)
        if target.is_dir() or target.suffix.lower() != ".md":
            raise ResolutionError(f"--markdown must name a .md file to write, got '{args.markdown}'")
    options = DeltaOptions(samples=args.samples, configs=args.configs, seed=args.seed, safety=args.safety)
    methods = METHODS if args.method == "both" else (args.method,)
    rows = []
    for path in args.scene:
        scene = load_scene(path)
        reports = [delta_star(scene, m, options) for m in methods]
        rows.append((path, scene, reports))
        if args.json:
            out = {"scene": path, "name": scene.name, "reports": [r.to_dict() for r in reports]}
            if scene.name == "sphere_delta":
                out["paper"] = {m: {"delta_deg": d, "runtime_s": s} for m, (d, s) in PAPER_SPHERE.items()}
            elif scene.name in PAPER_DELTA_STAR_DEG:
                out["paper"] = {"algorithm4": {"delta_deg": PAPER_DELTA_STAR_DEG[scene.name]}}
            print(json.dumps(out))
        else:
            for r in reports:
                _print_report(path, scene, r)
    if args.markdown:
        command = (f"nopath resolution {' '.join(args.scene)} --method {args.method} --samples {args.samples} "
                   f"--configs {args.configs} --safety {args.safety:g} --seed {args.seed} --markdown {args.markdown}")
        out_path = Path(args.markdown)
        try:
            out_path.parent.mkdir(parents=True, exist_ok=True)
            out_path.write_text(markdown_table(rows, command), encoding="utf-8")
        except OSError as exc:
            raise ResolutionError(f"--markdown: cannot write '{args.markdown}': {exc.strerror or exc}") from exc
    return 0
