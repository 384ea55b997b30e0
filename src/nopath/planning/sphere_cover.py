"""A conservative sphere cover of a robot: which collision pairs a configuration *may* hit.

RRT-Connect on an arm with meshes spends its time in the exact narrow phase (mesh
against box, about 2 us a pair, 100 pairs on a Panda in a cage). Most of its states
are far from most obstacles, and a few spheres per link show that at once. A
:class:`SphereCover` replaces each robot geometry by spheres that enclose it and each
obstacle by its primitive (a mesh obstacle by its bounding box), and computes, for a
batch of configurations in one call (forward kinematics included), every collision
pair whose covers touch.

**Conservative.** Each sphere holds every vertex of the triangles assigned to it, so
(a ball being convex) the whole triangles; a primitive is cut into slabs, each inside
its sphere. So when no cover of a pair touches, the exact geometry of that pair does
not touch either: a configuration with no flagged pair is collision-free, and the
exact check of any other needs only its flagged pairs
(:meth:`~nopath.model.collision.LinkwiseChecker.pairs_collide`). A flagged pair proves
nothing: the exact check decides. Radii are padded by :data:`PAD` (m) against
rounding.

Joints: revolute and prismatic joints of any axis (bounded or continuous), which
covers every arm and planar robot nopath loads; :func:`sphere_cover` returns ``None``
for a model with any other joint (a free-flyer, a mimic joint), and a robot geometry
with no cover (a shape other than mesh, box, sphere, cylinder, capsule) flags each of
its pairs always.

**Kernels.** The flags come from compiled kernels (:mod:`nopath.planning.cover_kernels`,
numba) when numba is already loaded in the process (a detector runs here, or an earlier
query loaded them), and otherwise from NumPy (:mod:`nopath.planning.cover_numpy`): numba's
import and first call cost about 0.8 s of a cold process, which a cold ``nopath solve``
on a 6/7-joint arm (its detector runs in another process) would pay before planning.
Once the NumPy kernels have taken :data:`SWITCH_S` in the process, the compiled ones are
loaded (so a long run pays at most about twice the better choice). Both give the same flags.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.model.collision import LinkwiseChecker
from nopath.cache import cached_balls, mesh_key
from nopath.planning.cover_numpy import (ALWAYS as _ALWAYS, BOX as _BOX, CAPSULE as _CAPSULE, CYLINDER as _CYLINDER,
                                         OBSTACLE_PAIR as _OBSTACLE_PAIR, PRISMATIC as _PRISMATIC,
                                         REVOLUTE as _REVOLUTE, REVOLUTE_UNBOUNDED as _REVOLUTE_UNBOUNDED,
                                         SELF_PAIR as _SELF_PAIR, SPHERE as _SPHERE, kinematics, pair_tables,
                                         world_points)

__all__ = ["COVER_FORMAT", "KERNELS", "MAX_SPHERES", "PAD", "SWITCH_S", "SphereCover", "mesh_spheres",
           "primitive_spheres", "sphere_cover"]

log = logging.getLogger(__name__)

#: Padding added to every cover radius (m), against rounding in the exact check.
PAD = 1e-4
#: Most spheres per robot geometry.
MAX_SPHERES = 8
#: Time (s) the NumPy kernels may take in a process before the compiled ones are loaded:
#: about what loading numba costs a cold process here.
SWITCH_S = 0.25
#: The kernels :meth:`SphereCover.flags` may be asked for: automatic choice, or one of the two.
KERNELS = ("auto", "numpy", "numba")
_numpy_s = 0.0  # time the NumPy kernels took in this process (s)
_flag_pairs: Any = None  # the compiled kernel, once loaded

FloatArray = npt.NDArray[np.float64]
Spheres = tuple[FloatArray, FloatArray]  # (k, 3) centres (m), (k,) radii (m)


def _nearest(points: FloatArray, centres: FloatArray) -> npt.NDArray[np.int64]:
    """Index of the nearest centre of each point."""
    d = (centres ** 2).sum(axis=1)[None, :] - 2.0 * points @ centres.T
    out: npt.NDArray[np.int64] = np.argmin(d, axis=1).astype(np.int64)
    return out


def _kmeans_spheres(points: FloatArray, triangles: npt.NDArray[np.int64], k: int, seed: int = 0) -> Spheres:
    """``k`` spheres that each hold every vertex of the triangles assigned to them."""
    corners = points[triangles]  # (t, 3, 3)
    centroids = corners.mean(axis=1)
    rng = np.random.default_rng(seed)
    k = min(k, len(centroids))
    sample = centroids[rng.choice(len(centroids), size=min(len(centroids), 1500), replace=False)]
    centres = sample[rng.choice(len(sample), size=k, replace=False)]
    for _ in range(10):  # Lloyd's iterations on a sample of the triangle centroids
        label = _nearest(sample, centres)
        sums = np.zeros_like(centres)
        np.add.at(sums, label, sample)
        counts = np.bincount(label, minlength=k)
        centres = np.where(counts[:, None] > 0, sums / np.maximum(counts, 1)[:, None], centres)
    label = _nearest(centroids, centres)
    lo = np.full((k, 3), np.inf)
    hi = np.full((k, 3), -np.inf)
    np.minimum.at(lo, label, corners.min(axis=1))
    np.maximum.at(hi, label, corners.max(axis=1))
    used = np.isfinite(lo[:, 0])
    centre = np.where(used[:, None], 0.5 * (lo + hi), 0.0)
    far = np.sqrt(((corners - centre[label][:, None, :]) ** 2).sum(axis=2)).max(axis=1)
    radius = np.zeros(k)
    np.maximum.at(radius, label, far)
    return centre[used], radius[used] + PAD


def _subdivide(vertices: FloatArray, triangles: npt.NDArray[np.int64], edge: float
               ) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    """The same surface with every triangle split (in four, repeatedly) until no edge is longer
    than ``edge`` (m): the small triangles cover exactly the big ones."""
    verts = [np.asarray(vertices, dtype=float)]
    count = len(verts[0])
    tris = np.asarray(triangles, dtype=np.int64)
    for _ in range(8):
        p = np.vstack(verts)
        e = np.stack([np.linalg.norm(p[tris[:, i]] - p[tris[:, (i + 1) % 3]], axis=1) for i in range(3)], axis=1)
        long = e.max(axis=1) > edge
        if not long.any():
            break
        big = tris[long]
        mids = [0.5 * (p[big[:, i]] + p[big[:, (i + 1) % 3]]) for i in range(3)]  # edges 01, 12, 20
        ids = [count + np.arange(len(big)) + i * len(big) for i in range(3)]
        verts.extend(mids)
        count += 3 * len(big)
        a, b, c = big[:, 0], big[:, 1], big[:, 2]
        m01, m12, m20 = ids
        tris = np.vstack([tris[~long], np.column_stack([a, m01, m20]), np.column_stack([m01, b, m12]),
                          np.column_stack([m20, m12, c]), np.column_stack([m01, m12, m20])])
    return np.vstack(verts), tris


def mesh_spheres(vertices: FloatArray, triangles: npt.NDArray[np.int64], max_spheres: int = MAX_SPHERES) -> Spheres:
    """Spheres (geometry frame, m) that enclose every triangle of a mesh.

    Long triangles are split first (no edge longer than a fifth of the mesh's middle
    bounding-box side), so that no sphere has to hold a long sliver. The small triangles
    are clustered (k-means on their centroids; ``k`` is twice the ratio of the mesh's
    longest to its middle bounding-box side, at most ``max_spheres``), and each cluster
    gets the sphere about its bounding box's centre that holds its vertices.

    More spheres hardly help: on the Panda in a MotionBenchMaker cage, 4 spheres per
    link leave as many pairs flagged in vain as 64 do (0.26 against 0.18 robot/obstacle
    pairs per random state; most of the rest are self-collision pairs of links that
    are always within a few centimetres), and each sphere costs time in every check.
    """
    vertices = np.asarray(vertices, dtype=float)
    triangles = np.asarray(triangles, dtype=np.int64)
    if len(triangles) == 0:
        return np.zeros((0, 3)), np.zeros(0)
    sides = np.sort(vertices.max(axis=0) - vertices.min(axis=0))
    k = int(np.clip(math.ceil(2.0 * sides[2] / max(sides[1], 1e-9)), 2, max_spheres))
    points, small = _subdivide(vertices, triangles, max(0.2 * sides[1], 1e-4))
    return _kmeans_spheres(points, small, k)


def _slabs(half: float, radius: float, extra_along: float) -> Spheres:
    """Spheres along z that cover a solid of cross-section radius ``radius`` and half-length ``half``."""
    k = int(np.clip(math.ceil(half / max(radius, 1e-9)), 1, MAX_SPHERES))
    a = half / k
    z = -half + a * (2 * np.arange(k) + 1)
    centres = np.column_stack([np.zeros(k), np.zeros(k), z])
    return centres, np.full(k, math.hypot(radius, a) + extra_along + PAD)


def primitive_spheres(geometry: Any) -> Spheres | None:
    """Spheres (geometry frame, m) enclosing a coal primitive, or ``None`` for another shape.

    A sphere is itself; a cylinder or a box is cut into slabs along its longest axis,
    each inside the sphere about its centre; a capsule into slabs of its segment,
    whose spheres grow by its radius.
    """
    name = type(geometry).__name__
    if name == "Sphere":
        return np.zeros((1, 3)), np.array([float(geometry.radius) + PAD])
    if name == "Cylinder":
        return _slabs(float(geometry.halfLength), float(geometry.radius), 0.0)
    if name == "Capsule":
        centres, radii = _slabs(float(geometry.halfLength), 0.0, 0.0)
        k = len(radii)
        return centres, np.full(k, float(geometry.radius) + float(geometry.halfLength) / k + PAD)
    if name == "Box":
        half = np.asarray(geometry.halfSide, dtype=float)
        axis = int(np.argmax(half))
        others = np.delete(half, axis)
        centres, radii = _slabs(float(half[axis]), float(np.hypot(*others)), 0.0)
        perm = np.roll(np.arange(3), axis - 2)  # put the slab axis (z) onto ``axis``
        return centres[:, perm], radii
    return None


#: Bumped whenever the covers' construction changes, so that no cached cover outlives it.
COVER_FORMAT = 1


def _mesh_key(obj: Any) -> str | None:
    """Cache key of a robot mesh's cover: its file (path, size, modification time), scale,
    vertices and triangle count, and the cover's method; ``None`` for a mesh from no file."""
    return mesh_key(obj, [COVER_FORMAT, MAX_SPHERES, PAD])


def _mesh_cover(geometry: Any) -> Spheres:
    tri = geometry.tri_indices
    triangles = np.array([(t[0], t[1], t[2]) for t in map(tri, range(int(geometry.num_tris)))],
                         dtype=np.int64).reshape(-1, 3)
    return mesh_spheres(np.asarray(geometry.vertices(), dtype=float), triangles)


def _geometry_spheres(obj: Any) -> Spheres | None:
    """Spheres enclosing a robot geometry object's shape: a mesh's triangles (its cover is
    kept in nopath's cache, :func:`nopath.cache.cache_dir`, keyed by
    :func:`_mesh_key`: reading a triangle list from coal costs about 10 us a triangle),
    or a primitive."""
    geometry = obj.geometry
    if hasattr(geometry, "tri_indices") and hasattr(geometry, "num_tris"):
        return cached_balls("covers", _mesh_key(obj), lambda: _mesh_cover(geometry))
    return primitive_spheres(geometry)


def _obstacle_primitive(geometry: Any, placement: pin.SE3) -> tuple[int, FloatArray, FloatArray, FloatArray]:
    """``(kind, rotation, translation, parameters)`` of an obstacle for the compiled tests: a box,
    sphere, cylinder or capsule as it is, any other shape as its bounding box."""
    rot, trans = np.array(placement.rotation), np.array(placement.translation)
    name = type(geometry).__name__
    if name == "Box":
        return _BOX, rot, trans, np.asarray(geometry.halfSide, dtype=float)
    if name == "Sphere":
        return _SPHERE, rot, trans, np.array([float(geometry.radius), 0.0, 0.0])
    if name in ("Cylinder", "Capsule"):
        kind = _CYLINDER if name == "Cylinder" else _CAPSULE
        return kind, rot, trans, np.array([float(geometry.radius), float(geometry.halfLength), 0.0])
    if hasattr(geometry, "vertices"):
        verts = np.asarray(geometry.vertices(), dtype=float)
        lo, hi = verts.min(axis=0), verts.max(axis=0)
    else:  # any other coal shape: its local bounding box
        geometry.computeLocalAABB()
        box = geometry.aabb_local
        lo, hi = np.asarray(box.min_, dtype=float), np.asarray(box.max_, dtype=float)
    return _BOX, rot, rot @ (0.5 * (lo + hi)) + trans, 0.5 * (hi - lo)


def _bounding(centres: FloatArray, radii: FloatArray) -> tuple[FloatArray, float]:
    """A sphere holding every given sphere."""
    if len(radii) == 0:
        return np.zeros(3), 0.0
    c = 0.5 * (centres.min(axis=0) + centres.max(axis=0))
    return c, float((np.sqrt(((centres - c) ** 2).sum(axis=1)) + radii).max())


@dataclass(frozen=True)
class _Joints:
    """The compiled forward kinematics' view of a Pinocchio model."""

    parents: npt.NDArray[np.int64]
    rotation: FloatArray  # (nj, 3, 3) joint placement in the parent joint's frame
    translation: FloatArray  # (nj, 3) (m)
    kind: npt.NDArray[np.int64]
    axis: FloatArray  # (nj, 3) unit axis in the joint frame
    idx_q: npt.NDArray[np.int64]


def _joints(model: Any) -> _Joints | None:
    """Joint data of ``model``, or ``None`` when a joint is neither revolute nor prismatic."""
    nj = int(model.njoints)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    kind = np.zeros(nj, dtype=np.int64)
    axis = np.zeros((nj, 3))
    for i in range(1, nj):
        jm = model.joints[i]
        if jm.nv != 1 or jm.nq not in (1, 2) or "Mimic" in jm.shortname():
            return None
        s = np.asarray(data.joints[i].S, dtype=float).reshape(6)
        lin, ang = s[:3], s[3:]
        if np.linalg.norm(lin) < 1e-12 and abs(np.linalg.norm(ang) - 1.0) < 1e-9:
            kind[i], axis[i] = (_REVOLUTE if jm.nq == 1 else _REVOLUTE_UNBOUNDED), ang
        elif np.linalg.norm(ang) < 1e-12 and abs(np.linalg.norm(lin) - 1.0) < 1e-9 and jm.nq == 1:
            kind[i], axis[i] = _PRISMATIC, lin
        else:
            return None
    rot = np.array([np.array(model.jointPlacements[i].rotation) for i in range(nj)])
    trans = np.array([np.array(model.jointPlacements[i].translation) for i in range(nj)])
    return _Joints(np.array([int(p) for p in model.parents], dtype=np.int64), rot, trans, kind, axis,
                   np.array([int(model.joints[i].idx_q) if i else 0 for i in range(nj)], dtype=np.int64))


class SphereCover:
    """Sphere covers of a robot's geometries and the primitives of its obstacles, over the
    collision pairs of a :class:`~nopath.model.collision.LinkwiseChecker` (in the order of
    :meth:`~nopath.model.collision.LinkwiseChecker.collision_pairs`).

    Build one with :func:`sphere_cover`.

    The cover keeps the checker's robot, not the checker: a cache keyed weakly by checker
    (:func:`nopath.planning.race._cover`) must let an old checker go once the obstacles change.

    Attributes:
        robot: The robot whose geometries the spheres cover.
        sphere_count: Spheres over every robot geometry.
    """

    def __init__(self, checker: LinkwiseChecker, joints: _Joints):
        robot = checker.robot
        geoms = robot.geometry.geometryObjects
        self.robot = robot
        self._j = joints
        pairs = checker.collision_pairs()
        used = sorted({a for _, a, _ in pairs} | {b for kind, _, b in pairs if kind == "self"})
        slot: dict[int, int] = {}
        s_joint: list[int] = []
        s_centre: list[FloatArray] = []
        s_radius: list[float] = []
        g_range: list[tuple[int, int]] = []
        g_joint: list[int] = []
        g_centre: list[FloatArray] = []
        g_radius: list[float] = []
        g_ok: list[bool] = []
        for g in used:
            obj = geoms[g]
            spheres = _geometry_spheres(obj)
            slot[g] = len(g_range)
            start = len(s_radius)
            if spheres is not None:
                rot, trans = np.array(obj.placement.rotation), np.array(obj.placement.translation)
                centres = spheres[0] @ rot.T + trans  # into the parent joint's frame
                s_centre.extend(centres)
                s_radius.extend(spheres[1])
                s_joint.extend([int(obj.parentJoint)] * len(spheres[1]))
                c, r = _bounding(centres, spheres[1])
            else:
                log.debug("no sphere cover for %s (%s): its pairs are always checked exactly", obj.name,
                          type(obj.geometry).__name__)
                c, r = np.zeros(3), 0.0
            g_range.append((start, len(s_radius)))
            g_joint.append(int(obj.parentJoint))
            g_centre.append(c)
            g_radius.append(r)
            g_ok.append(spheres is not None)
        obstacles = [_obstacle_primitive(o.collision_geometry(), o.placement()) for o in checker.obstacles]
        o_centre: list[FloatArray] = []
        o_radius: list[float] = []
        for shape, _rot, trans, param in obstacles:
            reach = {_BOX: float(np.linalg.norm(param)), _SPHERE: float(param[0]),
                     _CYLINDER: math.hypot(param[0], param[1]), _CAPSULE: float(param[0] + param[1])}[shape]
            o_centre.append(trans)
            o_radius.append(reach)
        p_kind: list[int] = []
        p_a: list[int] = []
        p_b: list[int] = []
        for kind, a, b in pairs:
            ok = g_ok[slot[a]] and (kind != "self" or g_ok[slot[b]])
            p_kind.append(_ALWAYS if not ok else (_SELF_PAIR if kind == "self" else _OBSTACLE_PAIR))
            p_a.append(slot[a])
            p_b.append(slot[b] if kind == "self" else b)
        self._s = (np.array(s_joint, dtype=np.int64), np.array(s_centre, dtype=float).reshape(-1, 3),
                   np.array(s_radius, dtype=float))
        self._g = (np.array(g_range, dtype=np.int64).reshape(-1, 2), np.array(g_joint, dtype=np.int64),
                   np.array(g_centre, dtype=float).reshape(-1, 3), np.array(g_radius, dtype=float))
        self._o = (np.array([o[0] for o in obstacles], dtype=np.int64),
                   np.array([o[1] for o in obstacles], dtype=float).reshape(-1, 3, 3),
                   np.array([o[2] for o in obstacles], dtype=float).reshape(-1, 3),
                   np.array([o[3] for o in obstacles], dtype=float).reshape(-1, 3),
                   np.array(o_centre, dtype=float).reshape(-1, 3), np.array(o_radius, dtype=float))
        self._p = (np.array(p_kind, dtype=np.int64), np.array(p_a, dtype=np.int64), np.array(p_b, dtype=np.int64))
        self._tables = pair_tables(*self._p, self._g[0], self._o[0])
        self._kinematics = kinematics(joints.parents, joints.rotation, joints.translation, joints.kind, joints.axis,
                                      joints.idx_q)
        self.sphere_count = len(s_radius)

    @property
    def pair_count(self) -> int:
        """Collision pairs the cover flags (those of the checker)."""
        return len(self._p[0])

    def flags(self, configs: npt.ArrayLike, kernels: str = "auto") -> npt.NDArray[np.bool_]:
        """``(m, pairs)`` bool: the collision pairs each configuration's covers touch.

        Args:
            configs: ``(m, n)`` configurations (rad / m, active-joint order).
            kernels: ``"auto"`` (see the module docstring), ``"numpy"`` or ``"numba"``.

        A row without a flag is collision-free for the exact geometry (see the module docstring).
        """
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        return self.flags_q(self.robot.to_q(configs), kernels)

    def flags_q(self, q: FloatArray, kernels: str = "auto") -> npt.NDArray[np.bool_]:
        """:meth:`flags` of Pinocchio configurations ``q`` (``(nq, m)``, as
        :meth:`~nopath.model.robot.Robot.to_q` gives them)."""
        global _numpy_s
        if kernels not in KERNELS:
            raise ValueError(f"kernels must be one of {', '.join(KERNELS)}, got {kernels!r}")
        q = np.ascontiguousarray(q, dtype=float)
        j = self._j
        flag_pairs = _compiled(kernels)
        if flag_pairs is not None:
            out = np.zeros((q.shape[1], self.pair_count), dtype=np.bool_)
            flag_pairs(q, j.parents, j.rotation, j.translation, j.kind, j.axis, j.idx_q, *self._s, *self._g,
                       *self._o, *self._p, out)
            return out
        t0 = time.perf_counter()
        rot, trans = self._kinematics(q)
        sw = world_points(rot, trans, self._s[0], self._s[1])
        gw = world_points(rot, trans, self._g[1], self._g[2])
        flags = self._tables.flags(sw, self._s[2], gw, self._g[3], *self._o)
        if kernels == "auto":
            _numpy_s += time.perf_counter() - t0
        return flags

    def sphere_centres(self, configs: npt.ArrayLike) -> FloatArray:
        """``(m, spheres, 3)`` world centres of the cover's spheres (m), for tests and plots."""
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        rot, trans = self._kinematics(np.ascontiguousarray(self.robot.to_q(configs)))
        return np.ascontiguousarray(world_points(rot, trans, self._s[0], self._s[1]).transpose(1, 0, 2))

    @property
    def radii(self) -> FloatArray:
        """``(spheres,)`` radii of the cover's spheres (m)."""
        return self._s[2]


def sphere_cover(checker: LinkwiseChecker) -> SphereCover | None:
    """The sphere cover of a checker's robot and obstacles, or ``None`` when the robot has a
    joint that is neither revolute nor prismatic (see the module docstring)."""
    joints = _joints(checker.robot.model)
    if joints is None:
        log.info("%s: a joint is neither revolute nor prismatic: no sphere cover", checker.robot.name)
        return None
    return SphereCover(checker, joints)


def _compiled(kernels: str) -> Any:
    """The compiled ``flag_pairs`` when :meth:`SphereCover.flags_q` takes it: asked for, or
    (``"auto"``) numba is loaded in this process already, or the NumPy kernels have taken
    :data:`SWITCH_S` here; else ``None``."""
    global _flag_pairs
    if _flag_pairs is None and (kernels == "numba" or (
            kernels == "auto" and ("numba" in sys.modules or _numpy_s >= SWITCH_S))):
        from nopath.planning.cover_kernels import flag_pairs

        _flag_pairs = flag_pairs
    return None if kernels == "numpy" else _flag_pairs
