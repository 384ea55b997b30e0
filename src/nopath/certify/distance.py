"""Per-pair distances and penetration margins at configurations, with their motion bounds.

:class:`PairDistances` measures the same pairs the collision checker tests (every
robot geometry that an active joint moves against every obstacle, and the robot's
self-collision pairs), at a batch of configurations:

* :meth:`~PairDistances.clearance`: coal's separation distance (m) of each pair, less
  :data:`DISTANCE_TOL` for GJK's tolerance, so it never overstates the true distance.
  Meshes are measured by their convex hulls, which contain them: the hull's distance
  is a lower bound of the mesh's, and about 500x cheaper (9 us against 5 ms for a
  Kinova link against a box);
* :meth:`~PairDistances.clearance_upper`: an upper bound (m) of each pair's distance,
  for the clearance verdict (the shapes themselves, never below 0);
* :meth:`~PairDistances.depth`: how far a ball inside one geometry reaches into the
  other's solid (m, positive when they overlap; :mod:`nopath.certify.sdf`), exact for
  primitive shapes and ``-inf`` where no closed form exists;
* :meth:`~PairDistances.motion`: how far the pair can move relative to each other
  along a joint-space motion (m; :class:`~nopath.certify.bounds.DisplacementBounds`,
  both geometries' bounds for a self-collision pair).

A pair whose clearance exceeds its motion bound cannot touch along that motion; a
pair whose depth exceeds it overlaps all along (issue 12, items 1 and 3).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence, cast

import coal
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.cache import cached_balls, mesh_key
from nopath.certify.bounds import DisplacementBounds
from nopath.certify import sdf
from nopath.certify.sdf import inner_balls, signed_distance, supports_sdf
from nopath.model.obstacles import Obstacle
from nopath.model.robot import Robot

__all__ = ["DISTANCE_TOL", "Pair", "PairDistances"]

FloatArray = npt.NDArray[np.float64]

#: Taken off every coal distance (m): GJK stops within its tolerance of the true distance.
DISTANCE_TOL = 1e-5


def _hulled(obj: pin.GeometryObject) -> pin.GeometryObject:
    """``obj`` with a mesh replaced by its convex hull (which contains it); other shapes as they are."""
    shape = obj.geometry
    if isinstance(shape, coal.BVHModelBase):
        shape.buildConvexHull(True, "Qt")
        obj.geometry = shape.convex
    return obj


@dataclass(frozen=True)
class Pair:
    """One checked pair: robot geometry ``a`` against obstacle ``b`` or, for ``self``, robot geometry ``b``."""

    a: int
    b: int
    self_pair: bool
    label: str


class PairDistances:
    """Distances of the checked pairs of a robot among obstacles (see the module docstring).

    Args:
        robot: The robot, with its active joints.
        obstacles: The scene's obstacles.

    Attributes:
        pairs: The pairs, in the order of every returned column.
        bounds: The robot's displacement bounds.
        queries: Pair distances measured so far (one per pair and configuration).
    """

    def __init__(self, robot: Robot, obstacles: Sequence[Obstacle]):
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.bounds = DisplacementBounds.of(robot)
        geoms = robot.geometry.geometryObjects
        pairs = [Pair(g, o, False, f"{geoms[g].name} vs {obstacles[o].name}")
                 for g in range(len(geoms)) if robot.geometry_axes(g) for o in range(len(self.obstacles))]
        pairs += [Pair(a, b, True, f"{geoms[a].name} vs {geoms[b].name}") for a, b in robot.self_pairs]
        self.pairs: tuple[Pair, ...] = tuple(pairs)
        self.queries = 0
        self._gm, self._obstacle_ids = self._pair_model(_hulled)
        self._robot_count = len(geoms)
        self._exact: tuple[pin.GeometryModel, pin.GeometryData] | None = None  # built by clearance_upper
        self._data = robot.model.createData()
        self._gdata = pin.GeometryData(self._gm)
        for req in self._gdata.distanceRequests:
            req.enable_signed_distance = True
        # which geometry's balls go into which geometry's solid, per pair (or None)
        self._balls = [_robot_balls(obj) for obj in geoms]  # the shapes themselves, not hulls
        self._depth_plan = [self._plan(p) for p in self.pairs]
        self._pair_a = np.array([p.a for p in self.pairs], dtype=np.int64)
        self._pair_b = np.array([p.b if p.self_pair else -1 for p in self.pairs], dtype=np.int64)

    def balls(self, geometry: int) -> tuple[FloatArray, FloatArray]:
        """``(centres, radii)`` (m, the geometry's frame) of the witness balls inside robot
        geometry ``geometry`` (:func:`~nopath.certify.sdf.inner_balls`, found once)."""
        return self._balls[geometry]

    def _pair_model(self, shape: Callable[[pin.GeometryObject], pin.GeometryObject]
                    ) -> tuple[pin.GeometryModel, list[int]]:
        """A geometry model of the robot's geometries and the obstacles, each passed through
        ``shape`` (e.g. :func:`_hulled`), holding :attr:`pairs` in order; and the obstacles' ids in it."""
        gm = pin.GeometryModel()
        for obj in self.robot.geometry.geometryObjects:
            gm.addGeometryObject(shape(pin.GeometryObject(obj)))
        ids = [int(gm.addGeometryObject(shape(o.geometry_object()))) for o in self.obstacles]
        for p in self.pairs:
            gm.addCollisionPair(pin.CollisionPair(p.a, p.b if p.self_pair else ids[p.b]))
        return gm, ids

    def _plan(self, pair: Pair) -> tuple[int, int] | None:
        """``(ball geometry, solid geometry)`` in :attr:`_gm` indices for :meth:`depth`, or ``None``."""
        b = pair.b if pair.self_pair else self._obstacle_ids[pair.b]
        shapes = self._gm.geometryObjects
        if supports_sdf(shapes[b].geometry) and len(self._balls[pair.a][1]):
            return pair.a, b
        if pair.self_pair and supports_sdf(shapes[pair.a].geometry) and len(self._balls[pair.b][1]):
            return pair.b, pair.a
        return None

    def _update(self, config: npt.ArrayLike) -> None:
        q = self.robot.to_q(np.asarray(config, dtype=float)[None])[:, 0]
        pin.computeDistances(self.robot.model, self._data, self._gm, self._gdata, q)

    def clearance(self, configs: npt.ArrayLike) -> FloatArray:
        """``(m, pairs)`` separation distances (m) at ``(m, n)`` configurations (rad / m), less
        :data:`DISTANCE_TOL`; zero or negative where a pair touches or overlaps."""
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        out = np.empty((len(configs), len(self.pairs)))
        for i, c in enumerate(configs):
            self._update(c)
            out[i] = [r.min_distance for r in self._gdata.distanceResults]
        self.queries += out.size
        return out - DISTANCE_TOL

    def clearance_upper(self, configs: npt.ArrayLike, pairs: Sequence[int] | None = None) -> FloatArray:
        """``(m, pairs)`` upper bounds (m) of each pair's separation distance at ``(m, n)``
        configurations (rad / m): coal's distance between the shapes as they are (meshes
        themselves, not their hulls), never below 0, plus :data:`DISTANCE_TOL`; ``inf`` for
        pairs left out of ``pairs`` (indices into :attr:`pairs`) when it is given.

        The clearance verdict needs these: a cell cannot keep ``EPS`` when some pair's
        distance *at most* this, plus its motion bound, stays below ``EPS``. A hull's
        distance, or a penetration estimate, would understate it.
        """
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        if self._exact is None:
            gm, _ = self._pair_model(lambda obj: obj)
            self._exact = (gm, pin.GeometryData(gm))
        gm, gdata = self._exact
        wanted = list(range(len(self.pairs))) if pairs is None else list(pairs)
        out = np.full((len(configs), len(self.pairs)), np.inf)
        for i, c in enumerate(configs):
            q = self.robot.to_q(c[None])[:, 0]
            if pairs is None:
                pin.computeDistances(self.robot.model, self._data, gm, gdata, q)
            else:  # only these pairs (a quotient level's)
                pin.forwardKinematics(self.robot.model, self._data, q)
                pin.updateGeometryPlacements(self.robot.model, self._data, gm, gdata)
                for j in wanted:
                    pin.computeDistance(gm, gdata, j)
            for j in wanted:
                out[i, j] = max(gdata.distanceResults[j].min_distance, 0.0) + DISTANCE_TOL
        self.queries += len(configs) * len(wanted)
        return out

    def _poses(self, configs: FloatArray, geoms: Sequence[int]) -> dict[int, tuple[FloatArray, FloatArray]]:
        """World rotations ``(m, 3, 3)`` and translations ``(m, 3)`` (m) of geometries ``geoms`` of
        :attr:`_gm` at ``(m, n)`` configurations (obstacles: computed once, broadcast)."""
        m = len(configs)
        robot_geoms = [g for g in geoms if g < self._robot_count]
        out: dict[int, tuple[FloatArray, FloatArray]] = {}
        for g in geoms:
            if g >= self._robot_count:
                pose = self._gm.geometryObjects[g].placement
                out[g] = (np.broadcast_to(pose.rotation, (m, 3, 3)), np.broadcast_to(pose.translation, (m, 3)))
        if robot_geoms:
            joints = sorted({int(self._gm.geometryObjects[g].parentJoint) for g in robot_geoms})
            rot, trans = np.empty((len(joints), m, 3, 3)), np.empty((len(joints), m, 3))
            q = self.robot.to_q(configs)
            for i in range(m):
                pin.forwardKinematics(self.robot.model, self._data, q[:, i])
                for j, joint in enumerate(joints):
                    pose = self._data.oMi[joint]
                    rot[j, i], trans[j, i] = pose.rotation, pose.translation
            for g in robot_geoms:
                obj = self._gm.geometryObjects[g]
                j = joints.index(int(obj.parentJoint))
                local = obj.placement
                out[g] = (rot[j] @ local.rotation, rot[j] @ local.translation + trans[j])
        return out

    def depth(self, configs: npt.ArrayLike, pairs: Sequence[int] | None = None) -> FloatArray:
        """``(m, pairs)``: the deepest reach (m) of a ball inside one geometry of each pair into
        the other's solid, ``radius - signed distance of its centre``; positive when they
        overlap, ``-inf`` for pairs without a closed-form signed distance (and for pairs
        left out of ``pairs``, indices into :attr:`pairs`, when it is given)."""
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        out = np.full((len(configs), len(self.pairs)), -np.inf)
        wanted = [j for j in (range(len(self.pairs)) if pairs is None else pairs) if self._depth_plan[j] is not None]
        if not wanted or len(configs) == 0:
            return out
        poses = self._poses(configs, sorted({g for j in wanted for g in cast(tuple[int, int], self._depth_plan[j])}))
        for j in wanted:
            ball_geom, solid = cast(tuple[int, int], self._depth_plan[j])
            centres, radii = self._balls[ball_geom]
            (rb, tb), (rs, ts) = poses[ball_geom], poses[solid]
            world = centres[None] @ rb.transpose(0, 2, 1) + tb[:, None, :]
            local = (world - ts[:, None, :]) @ rs  # R^T (x - t), row-wise
            sd = signed_distance(self._gm.geometryObjects[solid].geometry, local.reshape(-1, 3))
            out[:, j] = np.max(radii[None, :] - sd.reshape(len(configs), -1), axis=1)
        self.queries += len(configs) * len(wanted)
        return out

    def motion(self, dq: npt.ArrayLike) -> FloatArray:
        """``(m, pairs)``: how far (m) each pair's geometries can move relative to each other along
        straight joint-space motions ``dq`` (``(m, n)``, rad / m)."""
        per_geom = self.bounds.motion(dq)
        out = per_geom[:, self._pair_a].copy()
        own = self._pair_b >= 0
        out[:, own] += per_geom[:, self._pair_b[own]]
        return np.asarray(out, dtype=float)

    def cell_motion(self, widths: npt.ArrayLike) -> FloatArray:
        """``(pairs,)``: each pair's motion bound (m) within a cell of ``widths`` (rad / m) around its centre."""
        row: FloatArray = self.motion(0.5 * np.asarray(widths, dtype=float))[0]
        return row


#: Bumped whenever :func:`~nopath.certify.sdf.inner_balls` changes, so that no cached balls outlive it.
BALLS_FORMAT = 1


def _robot_balls(obj: pin.GeometryObject) -> tuple[FloatArray, FloatArray]:
    """:func:`~nopath.certify.sdf.inner_balls` of a robot geometry; a mesh's are kept in nopath's
    cache (``balls``, keyed by its file and vertices): reading its triangles from coal and the
    winding numbers take about a second for the Kinova's links."""
    geometry = obj.geometry
    if not (isinstance(geometry, coal.BVHModelBase) and geometry.num_vertices > 0):
        return inner_balls(geometry)
    key = mesh_key(obj, [BALLS_FORMAT, sdf.AXIS_POINTS, sdf.MESH_POINTS, sdf.BALL_MARGIN])
    return cached_balls("balls", key, lambda: inner_balls(geometry))
