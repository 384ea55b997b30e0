"""Exact signed distances (m) from points to primitive obstacles, and balls inside robot shapes.

A certified-blocked cell needs a point of the robot that stays inside an obstacle
for every configuration of the cell (issue 12, item 1, method (a)). For a ball of
radius ``rho`` inside a robot geometry, centred at ``p``, the robot overlaps the
obstacle whenever ``sd(p) < rho``, where ``sd`` is the obstacle's signed distance
(negative inside). ``sd`` is 1-Lipschitz, so when ``p`` moves by at most ``M`` within
the cell, ``sd(p(c)) + M < rho`` at the centre ``c`` proves overlap in the whole cell.

:func:`signed_distance` is closed-form for box, sphere, cylinder and capsule (their
local z axis is the cylinder's and capsule's axis, as in coal), so it is exact, not
a GJK/EPA estimate. :func:`inner_balls` gives, for each robot shape, balls that lie
inside it: the centre of a sphere, points along a capsule's or cylinder's axis, along
a box's longest axis, and a mesh's (or its convex hull's) vertices (radius 0: a vertex
is a point of the surface that coal checks).
"""

from __future__ import annotations

import coal
import numpy as np
import numpy.typing as npt

__all__ = ["AXIS_POINTS", "inner_balls", "signed_distance", "supports_sdf"]

FloatArray = npt.NDArray[np.float64]

#: Points along a capsule's, cylinder's or box's axis used as ball centres.
AXIS_POINTS = 9


def supports_sdf(shape: coal.CollisionGeometry) -> bool:
    """Whether :func:`signed_distance` is exact for ``shape``."""
    return isinstance(shape, (coal.Box, coal.Sphere, coal.Cylinder, coal.Capsule))


def signed_distance(shape: coal.CollisionGeometry, points: npt.ArrayLike) -> FloatArray:
    """Signed distance (m, negative inside) of ``(m, 3)`` points, in the shape's local frame.

    Raises:
        TypeError: ``shape`` is not a box, sphere, cylinder or capsule.
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    if isinstance(shape, coal.Sphere):
        return np.asarray(np.linalg.norm(p, axis=1) - shape.radius, dtype=float)
    if isinstance(shape, coal.Box):
        q = np.abs(p) - np.asarray(shape.halfSide, dtype=float)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        return np.asarray(outside + np.minimum(q.max(axis=1), 0.0), dtype=float)
    if isinstance(shape, coal.Cylinder):
        d = np.stack([np.hypot(p[:, 0], p[:, 1]) - shape.radius, np.abs(p[:, 2]) - shape.halfLength], axis=1)
        return np.asarray(np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0), dtype=float)
    if isinstance(shape, coal.Capsule):
        z = np.clip(p[:, 2], -shape.halfLength, shape.halfLength)
        axis_point = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1)
        return np.asarray(np.linalg.norm(p - axis_point, axis=1) - shape.radius, dtype=float)
    raise TypeError(f"no closed-form signed distance for a {type(shape).__name__}")


def _along(axis: int, half: float, radius: float) -> tuple[FloatArray, FloatArray]:
    """Centres of balls of ``radius`` spaced along local ``axis`` over ``[-half, half]``."""
    t = np.linspace(-half, half, AXIS_POINTS) if half > 0 else np.zeros(1)
    centres = np.zeros((len(t), 3))
    centres[:, axis] = t
    return centres, np.full(len(t), radius)


def inner_balls(shape: coal.CollisionGeometry) -> tuple[FloatArray, FloatArray]:
    """``(centres (m, 3), radii (m,))`` of balls inside ``shape``, in its local frame (m).

    Returns no balls for a shape this module does not know (it can then never
    certify a blocked cell, which is safe).
    """
    if isinstance(shape, coal.Sphere):
        return np.zeros((1, 3)), np.array([float(shape.radius)])
    if isinstance(shape, coal.Capsule):
        return _along(2, float(shape.halfLength), float(shape.radius))
    if isinstance(shape, coal.Cylinder):
        rho = min(float(shape.radius), float(shape.halfLength))
        return _along(2, float(shape.halfLength) - rho, rho)
    if isinstance(shape, coal.Box):
        half = np.asarray(shape.halfSide, dtype=float)
        axis = int(np.argmax(half))
        rho = float(half.min())
        return _along(axis, float(half[axis]) - rho, rho)
    if isinstance(shape, coal.BVHModelBase) and shape.num_vertices > 0:
        vertices = np.asarray([shape.vertex(i) for i in range(shape.num_vertices)], dtype=float)
        return vertices, np.zeros(len(vertices))
    if isinstance(shape, coal.ConvexBase) and shape.num_points > 0:  # a hull's points are the mesh's vertices
        points = np.asarray([shape.point(i) for i in range(shape.num_points)], dtype=float)
        return points, np.zeros(len(points))
    return np.zeros((0, 3)), np.zeros(0)
