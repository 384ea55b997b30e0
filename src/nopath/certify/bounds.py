"""How far any point of a robot geometry can move when the configuration changes.

For revolute joint ``k`` and geometry ``g`` it moves, a point ``p`` of ``g`` moves at a
speed of at most its distance to joint ``k``'s axis per rad of ``q_k``. That distance is
bounded, over every configuration, by ``R[g, k]``: the sum of the lengths of the
links between joint ``k`` and ``g``'s frame, plus how far ``g`` reaches from its own
frame (triangle inequality). A prismatic joint moves every point it carries by exactly
``|dq_k|`` m, so its ``R`` is 1. Summed over the joints, the displacement of any point
of ``g`` along a straight joint-space motion ``dq`` is at most

    ``M_g(dq) = sum_k |dq_k| * R[g, k]``   (m),

and within a grid cell of widths ``h`` around its centre at most ``M_g(h / 2)``. These
bounds are what makes a verdict hold between cell centres (issue 12, item 1): a cell
whose centre is farther than ``M`` from every obstacle is free everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.exceptions import RobotError
from nopath.model.robot import Robot

__all__ = ["DisplacementBounds", "shape_radius"]

FloatArray = npt.NDArray[np.float64]


def shape_radius(shape: coal.CollisionGeometry) -> float:
    """Largest distance (m) of any point of ``shape`` from its local origin."""
    if isinstance(shape, coal.Sphere):
        return float(shape.radius)
    if isinstance(shape, coal.Capsule):
        return float(shape.halfLength + shape.radius)
    if isinstance(shape, coal.Cylinder):
        return float(math.hypot(shape.radius, shape.halfLength))
    if isinstance(shape, coal.Box):
        return float(np.linalg.norm(shape.halfSide))
    if isinstance(shape, coal.BVHModelBase) and shape.num_vertices > 0:
        vertices = np.asarray([shape.vertex(i) for i in range(shape.num_vertices)], dtype=float)
        return float(np.linalg.norm(vertices, axis=1).max())
    shape.computeLocalAABB()  # any other shape lies inside its local box
    lo, hi = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
    return float(np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi))))


def _link_reach(robot: Robot, data: pin.Data, joint_id: int) -> float:
    """Upper bound (m) on the distance from joint ``joint_id``'s parent frame origin to its own
    origin, over the active joints' ranges (locked joints sit at their values; ``data`` holds the
    forward kinematics at :attr:`~nopath.model.robot.Robot.q_template`)."""
    model = robot.model
    placement = np.asarray(model.jointPlacements[joint_id].translation, dtype=float)
    active = {j.joint_id: j for j in robot.joints}
    if joint_id in active:
        j = active[joint_id]
        if j.prismatic:
            return float(np.linalg.norm(placement) + max(abs(j.lower), abs(j.upper)))
        return float(np.linalg.norm(placement))  # a revolute joint turns about an axis through its origin
    return float(np.linalg.norm(data.liMi[joint_id].translation))


@dataclass(frozen=True)
class DisplacementBounds:
    """``R[g, k]``: displacement (m) of any point of robot geometry ``g`` per unit of active joint ``k``.

    Attributes:
        lever: ``(geometries, joints)``: ``R[g, k]`` in m/rad for revolute joints, 1 for a
            prismatic joint that moves ``g``, 0 for a joint that does not move ``g``.
    """

    lever: FloatArray

    @classmethod
    def of(cls, robot: Robot) -> DisplacementBounds:
        """The bounds of every geometry of ``robot`` (from its joint placements and shape radii)."""
        model = robot.model
        geoms = robot.geometry.geometryObjects
        lever = np.zeros((len(geoms), robot.ndim))
        axis_of = {j.joint_id: k for k, j in enumerate(robot.joints)}
        data = model.createData()
        pin.forwardKinematics(model, data, robot.q_template)
        for g, obj in enumerate(geoms):
            reach = float(np.linalg.norm(obj.placement.translation)) + shape_radius(obj.geometry)
            joint = int(obj.parentJoint)
            while joint > 0:  # walk to the root, adding each link's length below the joint
                k = axis_of.get(joint)
                if k is not None:
                    if robot.joints[k].prismatic:
                        lever[g, k] = 1.0
                    else:
                        jtype = str(model.joints[joint].shortname())
                        if not jtype.startswith("JointModelR"):  # e.g. helical: turns and slides
                            raise RobotError(f"joint '{robot.joints[k].name}' ({jtype}): displacement "
                                             "bounds need revolute or prismatic active joints")
                        lever[g, k] = reach
                reach += _link_reach(robot, data, joint)
                joint = int(model.parents[joint])
        return cls(lever)

    def motion(self, dq: npt.ArrayLike) -> FloatArray:
        """``M_g(dq)`` (m) for straight joint-space motions ``dq`` (rad / m), ``(m, n) -> (m, geometries)``."""
        d = np.abs(np.atleast_2d(np.asarray(dq, dtype=float)))
        return np.asarray(d @ self.lever.T, dtype=float)

    def cell(self, widths: npt.ArrayLike) -> FloatArray:
        """``M_g`` (m) over a cell of ``widths`` (rad / m per joint) around its centre, per geometry."""
        row: FloatArray = self.motion(0.5 * np.asarray(widths, dtype=float))[0]
        return row
