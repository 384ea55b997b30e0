"""The segment test: a straight joint-space motion that provably never collides (issue 12, item 3).

Along the motion from ``a`` to ``b`` (rad / m; a wrapping joint goes the short way
round, as OMPL's SO(2) interpolation does), the two geometries of a pair move
relative to each other by at most ``M(a, b)``
(:meth:`~nopath.certify.distance.PairDistances.motion`). To touch at some point
``t``, they must close the distance ``d(a)`` from ``a`` to ``t`` and ``d(b)`` from ``t``
to ``b``, so

    ``d(a) > 0``, ``d(b) > 0`` and ``d(a) + d(b) > M(a, b)`` for every pair

proves the whole segment collision-free, in the continuous C-space. A segment that
fails is bisected, and each half tested again, down to :data:`MAX_DEPTH` halvings.
OMPL's discrete motion validator only checks states a fixed step apart; this test
leaves no gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from nopath.certify.distance import PairDistances

__all__ = ["MAX_DEPTH", "PathCertificate", "certify_path", "joint_delta"]

FloatArray = npt.NDArray[np.float64]

#: Most halvings of one segment of a path before it is given up as not certified.
MAX_DEPTH = 12


def joint_delta(a: FloatArray, b: FloatArray, wraps: npt.NDArray[np.bool_]) -> FloatArray:
    """``b - a`` (rad / m), taking the short way round on wrapping joints (in ``[-pi, pi)``)."""
    d: FloatArray = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    d[..., wraps] = (d[..., wraps] + math.pi) % (2 * math.pi) - math.pi
    return d


def _wrapped(q: FloatArray, wraps: npt.NDArray[np.bool_]) -> FloatArray:
    out = np.array(q, dtype=float)
    out[wraps] = (out[wraps] + math.pi) % (2 * math.pi) - math.pi
    return out


@dataclass(frozen=True)
class PathCertificate:
    """Outcome of :func:`certify_path`.

    Attributes:
        certified: Every segment passed the test (after bisection).
        waypoints: The path with the bisection points inserted (rad / m); each consecutive
            pair passes the test when ``certified``.
        failed_segment: Index of the first input segment that could not be certified, else ``None``.
        queries: Pair distances measured.
    """

    certified: bool
    waypoints: FloatArray
    failed_segment: int | None
    queries: int


def certify_path(distances: PairDistances, path: npt.ArrayLike, *, max_depth: int = MAX_DEPTH) -> PathCertificate:
    """Certify a piecewise-straight path (``(m, n)`` configurations, rad / m) collision-free.

    Each segment is tested, and bisected where it fails, up to ``max_depth`` halvings.
    A waypoint whose own clearance is not positive ends the test for that segment.
    """
    path = np.atleast_2d(np.asarray(path, dtype=float))
    wraps = np.array([j.wraps for j in distances.robot.joints], dtype=bool)
    before = distances.queries
    clear_at = distances.clearance(path)
    if len(path) == 1 and (clear_at[0] <= 0).any():
        return PathCertificate(False, path.copy(), 0, distances.queries - before)
    waypoints = list(path[:1])
    for s in range(len(path) - 1):
        pieces = _certify_segment(distances, path[s], path[s + 1], clear_at[s], clear_at[s + 1], wraps, max_depth)
        if pieces is None:
            return PathCertificate(False, np.asarray(waypoints), s, distances.queries - before)
        waypoints.extend(pieces)
    return PathCertificate(True, np.asarray(waypoints), None, distances.queries - before)


def _certify_segment(distances: PairDistances, a: FloatArray, b: FloatArray, da: FloatArray | None,
                     db: FloatArray | None, wraps: npt.NDArray[np.bool_], depth: int) -> list[FloatArray] | None:
    """The points after ``a`` (``b`` last) of a bisection of ``a -> b`` whose every piece passes, or ``None``."""
    stack = [(a, b, da, db, depth)]
    done: list[FloatArray] = []
    while stack:
        a, b, da, db, depth = stack.pop()
        if da is None:
            da = distances.clearance(a)[0]
        if db is None:
            db = distances.clearance(b)[0]
        if (da <= 0).any() or (db <= 0).any():
            return None
        delta = joint_delta(a, b, wraps)
        if np.all(da + db > distances.motion(delta)[0]):
            done.append(b)
            continue
        if depth == 0:
            return None
        m = _wrapped(a + 0.5 * delta, wraps)
        dm = distances.clearance(m)[0]
        stack.append((m, b, dm, db, depth - 1))  # popped second: the far half
        stack.append((a, m, da, dm, depth - 1))
    return done
