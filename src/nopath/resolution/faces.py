"""The crossing faces of an obstacle (paper, Algorithm 4, line 4: "Select p_l; sample {p_u}").

For primitive shapes the faces of the thinnest dimension are "relatively
straightforward to identify" (paper, Section "Computing delta*"):

* box (and a mesh's local bounding box): the pair of faces across its shortest edge; of
  tied pairs, the one whose normal is closest to the preferred crossing direction ``d``;
* sphere (and a capsule of zero length): the hemispheres facing ``-d`` and ``+d``;
* cylinder longer than its diameter, and capsule: the two half shells of the side that
  face ``-d`` and ``+d`` (across the diameter);
* cylinder shorter than its diameter: the two end caps.

``p_l`` is the centre of the *near* face (the one a sweep along ``d`` meets first) and the
``p_u`` are drawn uniformly on the *far* face. Points outside the box the links can sweep
are not used (:func:`face_points`).
"""

from __future__ import annotations

import math
from typing import Callable, cast

import numpy as np

from nopath.model.obstacles import Obstacle
from nopath.resolution.geometry import box_frame, perpendicular

__all__ = ["Sampler", "face_points", "face_samplers"]

#: ``draw(count)`` -> ``(count, 3)`` points (m) on one face.
Sampler = Callable[[int], np.ndarray]

# Obstacle checks on construction that its shape's parameters are set (a sphere's radius, a
# cylinder's radius and length...): cast(float, o.radius) states that for the type checker.


def _facing(draw: Callable[[float, int], np.ndarray]) -> tuple[Sampler, Sampler]:
    """Samplers of the near (``sign = -1``) and far (``sign = +1``) face from ``draw(sign, count)``."""
    return (lambda count: draw(-1.0, count)), (lambda count: draw(1.0, count))


def _box_faces(o: Obstacle, d: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, Sampler, Sampler]:
    c, R, size = box_frame(o)
    thin = np.flatnonzero(size <= size.min() * (1 + 1e-9))
    k = int(max(thin, key=lambda i: abs(R[:, i] @ d)))
    n = R[:, k] * (1.0 if R[:, k] @ d >= 0 else -1.0)
    e = [R[:, i] for i in range(3) if i != k]
    h = [size[i] / 2 for i in range(3) if i != k]

    def face(centre: np.ndarray) -> Sampler:
        def draw(count: int) -> np.ndarray:
            u = rng.uniform(-1, 1, (count, 2))
            return cast(np.ndarray, centre + u[:, :1] * h[0] * e[0] + u[:, 1:] * h[1] * e[1])
        return draw

    near, far = c - n * size[k] / 2, c + n * size[k] / 2
    return near, face(near), face(far)


def _sphere_faces(o: Obstacle, d: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, Sampler, Sampler]:
    c = np.asarray(o.position, dtype=float)
    r = float(cast(float, o.radius))

    def hemisphere(sign: float, count: int) -> np.ndarray:
        v = rng.normal(size=(count, 3))
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        v *= np.where(v @ d * sign >= 0, 1.0, -1.0)[:, None]
        points: np.ndarray = c + r * v
        return points

    return (c - r * d, *_facing(hemisphere))


def _shell_faces(o: Obstacle, d: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, Sampler, Sampler]:
    c = np.asarray(o.position, dtype=float)
    axis = np.asarray(o.placement().rotation)[:, 2]
    r, half = float(cast(float, o.radius)), float(cast(float, o.length)) / 2
    dp = perpendicular(axis, d)
    side = np.cross(axis, dp)

    def half_shell(sign: float, count: int) -> np.ndarray:
        phi = rng.uniform(-math.pi / 2, math.pi / 2, count)
        z = rng.uniform(-half, half, count)
        return cast(np.ndarray,
                    c + r * (sign * np.cos(phi)[:, None] * dp + np.sin(phi)[:, None] * side) + z[:, None] * axis)

    return (c - r * dp, *_facing(half_shell))


def _cap_faces(o: Obstacle, d: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, Sampler, Sampler]:
    c = np.asarray(o.position, dtype=float)
    axis = np.asarray(o.placement().rotation)[:, 2]
    r, half = float(cast(float, o.radius)), float(cast(float, o.length)) / 2
    sign = 1.0 if axis @ d >= 0 else -1.0
    u1 = perpendicular(axis, d)
    u2 = np.cross(axis, u1)

    def cap(centre: np.ndarray) -> Sampler:
        def draw(count: int) -> np.ndarray:
            rr = r * np.sqrt(rng.random(count))
            th = rng.uniform(0, 2 * math.pi, count)
            return cast(np.ndarray, centre + (rr * np.cos(th))[:, None] * u1 + (rr * np.sin(th))[:, None] * u2)
        return draw

    near, far = c - sign * half * axis, c + sign * half * axis
    return near, cap(near), cap(far)


def face_samplers(o: Obstacle, d: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, Sampler, Sampler]:
    """Reference face centre (m) and samplers of the near and far faces (Algorithm 4, line 4).

    ``d`` is the preferred crossing direction (unit): the near face is the one a sweep
    along ``d`` meets first. Every draw comes from ``rng``.
    """
    if o.shape in ("box", "mesh"):
        return _box_faces(o, d, rng)
    if o.shape == "sphere" or (o.shape == "capsule" and float(cast(float, o.length)) <= 0):
        return _sphere_faces(o, d, rng)
    if o.shape == "capsule" or 2 * float(cast(float, o.radius)) <= float(cast(float, o.length)):
        return _shell_faces(o, d, rng)
    return _cap_faces(o, d, rng)


def _inside(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return cast(np.ndarray, np.all((points >= lo - 1e-12) & (points <= hi + 1e-12), axis=1))


def _accepted(draw: Sampler, want: int, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Up to ``want`` points of ``draw`` inside ``[lo, hi]`` (m), drawing at most ``200 * want``."""
    got: list[np.ndarray] = []
    drawn = 0
    while sum(len(g) for g in got) < want and drawn < 200 * want:
        batch = draw(4 * want)
        drawn += len(batch)
        got.append(batch[_inside(batch, lo, hi)])
    pts = np.concatenate(got) if got else np.empty((0, 3))
    return pts[:want]


def face_points(o: Obstacle, d: np.ndarray, lo: np.ndarray, hi: np.ndarray, count: int,
                rng: np.random.Generator) -> tuple[np.ndarray | None, np.ndarray]:
    """``p_l`` (or None) and up to ``count`` points ``p_u`` (m) inside the workspace box ``[lo, hi]``.

    ``p_l`` is the near face's centre, or, when that lies outside the box, the sampled
    point of the near face closest to it (Algorithm 4, line 4).
    """
    near_centre, near, far = face_samplers(o, d, rng)
    samples = _accepted(far, count, lo, hi)
    ref: np.ndarray | None
    if _inside(near_centre[None], lo, hi)[0]:
        ref = near_centre
    else:
        cand = _accepted(near, count, lo, hi)
        ref = cand[np.argmin(np.linalg.norm(cand - near_centre, axis=1))] if len(cand) else None
    return ref, samples
