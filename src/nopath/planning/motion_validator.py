"""OMPL motion validator that checks a whole motion at once, at the grid's half-cell resolution.

OMPL's ``DiscreteMotionValidator`` calls the Python validity checker once per state.
On a 7-DOF arm with meshes each call costs about 200 us (30 us of it Python), and
with the resolution set as a fraction of the compound space's extent, which OMPL
sums over the joints, it checks about ten times more states per motion than the half
cell the bitmap needs (``nopath bench --suite rrt`` prints both counts).

:class:`BatchMotionValidator` instead, in one Python call per motion:

1. takes the points of the motion every half cell at most (the same points
   :meth:`~nopath.cspace.grid.Grid.densify` gives, which the race's final check of a
   path uses);
2. computes, for all of them in one call, which collision pairs their sphere
   covers touch (:class:`~nopath.planning.sphere_cover.SphereCover`, conservative: a
   point with no flagged pair is collision-free for the exact geometry);
3. checks the flagged points with the exact geometry on their flagged pairs: the first
   :data:`PROBES` of them in bisection order (the end point first) one by one
   (:meth:`~nopath.model.collision.LinkwiseChecker.pairs_collide`), since a colliding
   motion usually collides there; then all the others in one C++ batch call, on the
   pairs any of them flags (:meth:`~nopath.model.collision.LinkwiseChecker.pairs_hits_q`).

So a motion is valid only if the exact geometry finds every one of its points free:
the validator never accepts a state that the exact check rejects. The first point
found in collision is reported, as :class:`~nopath.planning.ompl_space.BitmapValidityChecker`
reports its states, so the detector's hints keep coming.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Callable

import numpy as np
import numpy.typing as npt
from ompl import base as ob

from nopath.model.collision import LinkwiseChecker
from nopath.planning.sphere_cover import SphereCover

__all__ = ["PROBES", "BatchMotionValidator", "bisection_order", "motion_points"]

#: Flagged points of a motion checked one by one before the rest go in one batch.
PROBES = 3


def motion_points(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], half: npt.NDArray[np.float64],
                  wraps: npt.NDArray[np.bool_]) -> npt.NDArray[np.float64]:
    """The points after ``a`` up to ``b`` (included), every ``half`` at most on each joint (rad / m).

    Wrapping joints take the short way round and stay in ``[-pi, pi)``; the same points
    as :meth:`~nopath.cspace.grid.Grid.densify` on ``[a, b]``, without ``a``.
    """
    a = np.asarray(a, dtype=float)
    delta = np.asarray(b, dtype=float) - a
    delta = np.where(wraps, (delta + np.pi) % (2 * np.pi) - np.pi, delta)
    steps = max(1, math.ceil(float(np.max(np.abs(delta) / half))))
    pts = a + (np.arange(1, steps + 1) / steps)[:, None] * delta
    out: npt.NDArray[np.float64] = np.where(wraps, (pts + np.pi) % (2 * np.pi) - np.pi, pts)
    return out


@lru_cache(maxsize=4096)
def bisection_order(n: int) -> tuple[int, ...]:
    """Indices ``0..n-1`` with ``n - 1`` (the motion's end) first, then midpoints of ever
    smaller intervals: a collision anywhere along the motion is found after few checks."""
    if n <= 0:
        return ()
    order = [n - 1]
    seen = np.zeros(n, dtype=bool)
    seen[n - 1] = True
    intervals = [(-1, n - 1)]  # open intervals (lo, hi) between checked points
    while intervals:
        nxt = []
        for lo, hi in intervals:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            if not seen[mid]:
                seen[mid] = True
                order.append(mid)
            nxt.extend([(lo, mid), (mid, hi)])
        intervals = nxt
    return tuple(order)


class BatchMotionValidator(ob.MotionValidator):  # type: ignore[misc]  # OMPL ships no stubs: Any
    """Checks an OMPL motion in one call (see the module docstring).

    Args:
        si: The space information it belongs to.
        to_array: OMPL state -> joint values (rad / m).
        cell_index: Joint values -> flat cell of the bitmap, for the hints.
        checker: The exact collision checker.
        cover: Its sphere cover.
        half: Largest step along each joint (rad / m): half a cell.
        wraps: Which joints wrap around.
        on_collision: Called with the flat cell of the first colliding point of a motion.

    Attributes:
        motions: Motions checked.
        points: Points checked (flagged or not).
        exact: Points that went to the exact check.
    """

    def __init__(self, si: ob.SpaceInformation, to_array: Callable[[ob.State], npt.NDArray[np.float64]],
                 cell_index: Callable[[npt.NDArray[np.float64]], int], checker: LinkwiseChecker, cover: SphereCover,
                 half: npt.NDArray[np.float64], wraps: npt.NDArray[np.bool_],
                 on_collision: Callable[[int], None] | None = None):
        super().__init__(si)
        self._to_array = to_array
        self._cell_index = cell_index
        self.checker = checker
        self.cover = cover
        self._half = np.asarray(half, dtype=float)
        self._wraps = np.asarray(wraps, dtype=bool)
        self.on_collision = on_collision
        self.motions = self.points = self.exact = 0

    def check_points(self, points: npt.NDArray[np.float64]) -> int:
        """Index of a point found in collision, or ``-1`` when every point is collision-free."""
        q = self.checker.robot.to_q(points)
        flags = self.cover.flags_q(q)
        self.points += len(points)
        flagged: npt.NDArray[np.bool_] = np.asarray(flags.any(axis=1))
        if not flagged.any():
            return -1
        order = [i for i in bisection_order(len(points)) if flagged[i]]
        for i in order[:PROBES]:
            self.exact += 1
            if self.checker.pairs_collide_q(q[:, i], np.flatnonzero(flags[i])):
                return i
        rest = np.array(order[PROBES:], dtype=np.int64)
        if rest.size == 0:
            return -1
        self.exact += rest.size
        hit = self.checker.pairs_hits_q(q[:, rest], np.flatnonzero(flags[rest].any(axis=0)))
        return int(rest[np.argmax(hit)]) if hit.any() else -1

    def checkMotion(self, s1: ob.State, s2: ob.State, *last_valid: object) -> bool:  # noqa: N802 - OMPL's name
        """Whether the motion from ``s1`` to ``s2`` is collision-free at every half cell.

        Only the two-state form: RRT-Connect never asks for the last valid state, and a
        planner that does gets a ``TypeError`` rather than a wrong answer.
        """
        if last_valid:
            raise TypeError("BatchMotionValidator answers checkMotion(s1, s2) only, not the last-valid form")
        self.motions += 1
        points = motion_points(self._to_array(s1), self._to_array(s2), self._half, self._wraps)
        hit = self.check_points(points)
        if hit < 0:
            return True
        if self.on_collision is not None:
            self.on_collision(self._cell_index(points[hit]))
        return False
