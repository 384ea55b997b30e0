"""What the verifier measures, written on its own: displacement bounds, signed distances, coal distances.

Nothing here comes from :mod:`nopath.certify`; only the scene's model is shared.

* :func:`lever_arms`: ``R[g, k]`` (m per rad, or 1 per m for a prismatic joint), an
  upper bound on the distance of every point of robot geometry ``g`` from the axis of
  active joint ``k`` over all configurations: the distance from ``k``'s origin to
  ``g``'s frame, summed link by link (triangle inequality), plus how far ``g`` reaches
  from its frame. Within a box of half-widths ``h/2`` every point of ``g`` stays within
  ``M_g = sum_k (h_k / 2) R[g, k]`` (m) of where it is at the centre (issue 12, item 1).
* :func:`signed_distance`: closed-form signed distance (m, negative inside) of a point
  to a box, sphere, cylinder or capsule (1-Lipschitz, so a point moving by at most
  ``M`` changes it by at most ``M``).
* :func:`holds_ball`: whether a ball lies in a geometry (a primitive's solid, or a
  mesh's vertex with radius 0).
* :func:`distance`: coal's distance between two placed shapes (m).
"""

from __future__ import annotations

import math

import coal
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.exceptions import NopathError
from nopath.model.robot import Robot

__all__ = ["PRIMITIVES", "distance", "holds_ball", "hull", "lever_arms", "shape_points", "shape_radius", "signed_distance"]

FloatArray = npt.NDArray[np.float64]

#: Shapes with a closed-form signed distance.
PRIMITIVES = (coal.Box, coal.Sphere, coal.Cylinder, coal.Capsule)


def shape_points(shape: coal.CollisionGeometry) -> FloatArray:
    """A mesh's vertices or a convex shape's points (m, local frame), else an empty ``(0, 3)`` array."""
    if isinstance(shape, coal.BVHModelBase):
        return np.array([shape.vertex(i) for i in range(shape.num_vertices)], dtype=float).reshape(-1, 3)
    if isinstance(shape, coal.ConvexBase):
        return np.array([shape.point(i) for i in range(shape.num_points)], dtype=float).reshape(-1, 3)
    return np.zeros((0, 3))


def shape_radius(shape: coal.CollisionGeometry) -> float:
    """Upper bound (m) on the distance of any point of ``shape`` from its frame's origin."""
    if isinstance(shape, coal.Sphere):
        return float(shape.radius)
    if isinstance(shape, coal.Capsule):
        return float(shape.halfLength + shape.radius)
    if isinstance(shape, (coal.Cylinder, coal.Cone)):
        return math.hypot(float(shape.radius), float(shape.halfLength))
    if isinstance(shape, coal.Box):
        return float(np.linalg.norm(np.asarray(shape.halfSide, dtype=float)))
    points = shape_points(shape)
    if len(points):
        return float(np.linalg.norm(points, axis=1).max())
    shape.computeLocalAABB()  # any other shape lies in its local box
    corner = np.maximum(np.abs(np.asarray(shape.aabb_local.min_)), np.abs(np.asarray(shape.aabb_local.max_)))
    return float(np.linalg.norm(corner))


def lever_arms(robot: Robot) -> FloatArray:
    """``(geometries, active joints)``: ``R[g, k]`` (see the module docstring)."""
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, robot.q_template)  # locked joints at their values
    axis = {j.joint_id: k for k, j in enumerate(robot.joints)}
    geoms = robot.geometry.geometryObjects
    out = np.zeros((len(geoms), robot.ndim))
    for g, obj in enumerate(geoms):
        reach = float(np.linalg.norm(obj.placement.translation)) + shape_radius(obj.geometry)
        joint = int(obj.parentJoint)
        while joint > 0:
            k = axis.get(joint)
            offset = float(np.linalg.norm(model.jointPlacements[joint].translation))
            if k is None:  # locked: a fixed transform
                link = float(np.linalg.norm(data.liMi[joint].translation))
            elif robot.joints[k].prismatic:
                out[g, k] = 1.0
                link = offset + max(abs(robot.joints[k].lower), abs(robot.joints[k].upper))
            elif str(model.joints[joint].shortname()).startswith("JointModelR"):
                out[g, k] = reach
                link = offset  # the joint's origin lies on its axis
            else:
                raise NopathError(f"joint '{robot.joints[k].name}' ({model.joints[joint].shortname()}): "
                                  "the verifier bounds revolute and prismatic joints only")
            reach += link
            joint = int(model.parents[joint])
    return out


def signed_distance(shape: coal.CollisionGeometry, p: FloatArray) -> float:
    """Signed distance (m, negative inside) of point ``p`` (shape's frame, m) to a primitive ``shape``."""
    if isinstance(shape, coal.Sphere):
        return float(np.linalg.norm(p) - shape.radius)
    if isinstance(shape, coal.Box):
        q = np.abs(p) - np.asarray(shape.halfSide, dtype=float)
        return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))
    if isinstance(shape, coal.Cylinder):
        q = np.array([math.hypot(p[0], p[1]) - shape.radius, abs(p[2]) - shape.halfLength])
        return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))
    if isinstance(shape, coal.Capsule):
        z = min(max(float(p[2]), -shape.halfLength), shape.halfLength)
        return float(np.linalg.norm(p - np.array([0.0, 0.0, z])) - shape.radius)
    raise NopathError(f"no closed-form signed distance for a {type(shape).__name__}")


def holds_ball(shape: coal.CollisionGeometry, centre: FloatArray, radius: float) -> bool:
    """Whether the ball (centre in the shape's frame, m) lies in ``shape``'s solid: inside a
    primitive, (radius 0) at a vertex of a mesh or convex shape, or inside a closed mesh."""
    if isinstance(shape, PRIMITIVES):
        return signed_distance(shape, centre) <= -radius + 1e-12
    points = shape_points(shape)
    if radius == 0:
        return len(points) > 0 and float(np.linalg.norm(points - centre, axis=1).min()) <= 1e-9
    return isinstance(shape, coal.BVHModelBase) and _inside_closed_mesh(shape, points, centre) and \
        distance(coal.Sphere(1e-12), pin.SE3(np.eye(3), centre), shape, pin.SE3.Identity()) >= radius


_MESHES: dict[tuple[object, ...], npt.NDArray[np.int64] | None] = {}  # a closed mesh's triangles, else None


def _inside_closed_mesh(shape: coal.BVHModelBase, vertices: FloatArray, p: FloatArray) -> bool:
    """Whether ``p`` lies inside a closed mesh: a ray from it crosses the surface an odd number
    of times (Moller-Trumbore). A ray through an edge or a vertex, or an open mesh, says no."""
    key = (shape.num_tris, shape.num_vertices, tuple(vertices[0]), tuple(vertices[-1]))
    if key not in _MESHES:  # the same link's mesh comes back for many cells
        every = np.array([[shape.tri_indices(i)[k] for k in range(3)] for i in range(shape.num_tris)], dtype=np.int64)
        edges = np.sort(np.concatenate([every[:, [0, 1]], every[:, [1, 2]], every[:, [2, 0]]]), axis=1)
        _MESHES[key] = every if np.all(np.unique(edges, axis=0, return_counts=True)[1] == 2) else None
    tris = _MESHES[key]
    if tris is None:
        return False
    ray = np.array([0.5773, 0.5812, 0.5736])  # no axis-aligned degeneracy in CAD meshes
    a, b, c = (vertices[tris[:, i]] for i in range(3))
    e1, e2 = b - a, c - a
    h = np.cross(ray, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = p - a
    u = inv * np.einsum("ij,ij->i", s, h)
    q = np.cross(s, e1)
    v = inv * (q @ ray)
    t = inv * np.einsum("ij,ij->i", e2, q)
    eps = 1e-9
    near = ok & (t > eps) & (u > -eps) & (v > -eps) & (u + v < 1 + eps)
    if np.any(near & ((u < eps) | (v < eps) | (u + v > 1 - eps))):
        return False  # grazes an edge or a vertex: no verdict from this ray
    hits = ok & (u > 0) & (v > 0) & (u + v < 1) & (t > eps)
    return bool(hits.sum() % 2 == 1)


def hull(shape: coal.CollisionGeometry) -> coal.CollisionGeometry:
    """A mesh's convex hull, which contains it (so its distance never overstates the mesh's);
    any other shape as it is."""
    if isinstance(shape, coal.BVHModelBase):
        shape.buildConvexHull(True, "Qt")
        return shape.convex
    return shape


def _transform(pose: pin.SE3) -> coal.Transform3s:
    return coal.Transform3s(np.asarray(pose.rotation), np.asarray(pose.translation))


def distance(a: coal.CollisionGeometry, pose_a: pin.SE3, b: coal.CollisionGeometry, pose_b: pin.SE3) -> float:
    """coal's distance (m) between ``a`` and ``b`` at world poses ``pose_a`` and ``pose_b`` (zero or
    negative when they overlap)."""
    return float(coal.distance(a, _transform(pose_a), b, _transform(pose_b), coal.DistanceRequest(),
                               coal.DistanceResult()))
