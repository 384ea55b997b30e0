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

__all__ = ["AXIS_POINTS", "BALL_MARGIN", "MESH_POINTS", "closed", "inner_balls", "mesh_axis_balls", "signed_distance",
           "spread", "supports_sdf", "winding_number"]

FloatArray = npt.NDArray[np.float64]

#: Points along a capsule's, cylinder's or box's axis used as ball centres.
AXIS_POINTS = 9

#: Most vertices of a mesh (or of its hull) used as witness points (radius 0): a Kinova
#: link has about 1,000, and the depth test's cost grows with them.
MESH_POINTS = 64

#: Taken off a mesh axis ball's radius (m), for coal's distance tolerance.
BALL_MARGIN = 1e-5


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


def spread(points: FloatArray, count: int) -> FloatArray:
    """At most ``count`` of ``points`` (``(m, 3)``), spread out: farthest-point sampling from the
    point farthest from their centroid (deterministic). Any subset of a solid's points is
    as sound a witness as all of them; the extremes it keeps are where a link reaches
    deepest into what it hits."""
    if len(points) <= count:
        return points
    chosen = [int(np.argmax(np.linalg.norm(points - points.mean(axis=0), axis=1)))]
    gap = np.linalg.norm(points - points[chosen[0]], axis=1)
    for _ in range(count - 1):
        chosen.append(int(np.argmax(gap)))
        gap = np.minimum(gap, np.linalg.norm(points - points[chosen[-1]], axis=1))
    return points[chosen]


def _triangles(shape: coal.BVHModelBase) -> npt.NDArray[np.int64]:
    return np.array([[shape.tri_indices(i)[k] for k in range(3)] for i in range(shape.num_tris)],
                    dtype=np.int64).reshape(-1, 3)


def closed(triangles: npt.NDArray[np.int64]) -> bool:
    """Whether a triangle mesh is closed: every edge is shared by exactly two triangles."""
    if len(triangles) == 0:
        return False
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def winding_number(vertices: FloatArray, triangles: npt.NDArray[np.int64], point: FloatArray) -> float:
    """The generalised winding number of a closed mesh about ``point`` (±1 inside, 0 outside):
    the triangles' solid angles (Van Oosterom and Strackee's formula) over ``4 pi``."""
    a, b, c = (vertices[triangles[:, i]] - point for i in range(3))
    la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
    num = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", b, c) * la \
        + np.einsum("ij,ij->i", c, a) * lb
    return float(np.sum(2.0 * np.arctan2(num, den)) / (4.0 * np.pi))


def mesh_axis_balls(shape: coal.BVHModelBase, vertices: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Balls inside a closed mesh, centred on its principal axis (m, local frame).

    A link's surface points reach at most as deep into an obstacle as the obstacle is
    thick; a ball on the link's axis reaches a link radius deeper. A centre counts when
    the mesh's winding number about it is ±1; its radius is coal's distance from it to
    the surface (less :data:`BALL_MARGIN`). An open mesh gets none.
    """
    triangles = _triangles(shape)
    if not closed(triangles):
        return np.zeros((0, 3)), np.zeros(0)
    centroid = vertices.mean(axis=0)
    axis = np.linalg.svd(vertices - centroid, full_matrices=False)[2][0]
    t = (vertices - centroid) @ axis
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    centres, radii = [], []
    for s in np.linspace(0.9 * t.min(), 0.9 * t.max(), AXIS_POINTS):
        p = centroid + s * axis
        if abs(abs(winding_number(vertices, triangles, p)) - 1.0) > 1e-3:
            continue
        result.clear()
        d = coal.distance(coal.Sphere(1e-12), coal.Transform3s(np.eye(3), p), shape, coal.Transform3s(),
                          request, result)
        r = float(d) - BALL_MARGIN
        if r > 0:
            centres.append(p)
            radii.append(r)
    return np.asarray(centres, dtype=float).reshape(-1, 3), np.asarray(radii, dtype=float)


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
        centres, radii = mesh_axis_balls(shape, vertices)
        points = spread(vertices, MESH_POINTS)
        return np.vstack([centres, points]), np.concatenate([radii, np.zeros(len(points))])
    if isinstance(shape, coal.ConvexBase) and shape.num_points > 0:  # a hull's points are the mesh's vertices
        points = np.asarray([shape.point(i) for i in range(shape.num_points)], dtype=float)
        return spread(points, MESH_POINTS), np.zeros(min(len(points), MESH_POINTS))
    return np.zeros((0, 3)), np.zeros(0)
