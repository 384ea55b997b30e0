"""A robot as nopath sees it: a Pinocchio model, its collision geometry, and its active joints.

Active joints are the C-space axes; every other joint is locked at a given value.
Configurations in nopath are always arrays in active-joint order (rad for revolute
joints, m for prismatic ones); :meth:`Robot.to_q` turns them into Pinocchio's ``q``
(continuous joints take ``(cos, sin)`` there).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.exceptions import RobotError

__all__ = ["ActiveJoint", "FloatArray", "Robot", "build_joints"]

log = logging.getLogger(__name__)

#: An array of configurations or joint values (rad / m).
FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class ActiveJoint:
    """One C-space axis.

    Attributes:
        name: Joint name in the model.
        joint_id: Pinocchio joint index.
        idx_q: Index of the joint in Pinocchio's ``q``.
        continuous: Whether Pinocchio stores it as ``(cos, sin)`` (``nq = 2``).
        lower: Lower bound (rad or m).
        upper: Upper bound (rad or m).
        wraps: Whether the axis has no limits and wraps around over ``[-pi, pi)``.
        prismatic: Whether the joint translates (m) rather than rotates (rad).
    """

    name: str
    joint_id: int
    idx_q: int
    continuous: bool
    lower: float
    upper: float
    wraps: bool
    prismatic: bool = False


@dataclass
class Robot:
    """Kinematics, collision geometry and active joints of one robot.

    Attributes:
        name: Display name.
        model: Pinocchio kinematic model (all joints).
        geometry: Collision geometry of the robot alone (no obstacles).
        joints: The active joints, in kinematic order.
        q_template: Pinocchio ``q`` with every locked joint at its value.
        self_pairs: Pairs of ``geometry`` indices checked for self-collision.
        axis_markers: Geometry indices that mark a mobile robot's rotation axis
            (a tiny sphere inside the body at the axis, attached before the rotation
            joint). When one hits an obstacle, every rotation at that position collides:
            the paper's rotation-axis rule.
        source: The scene file the robot was read from (``None`` if built in code);
            errors about its configurations name it.
    """

    name: str
    model: pin.Model
    geometry: pin.GeometryModel
    joints: tuple[ActiveJoint, ...]
    q_template: FloatArray
    self_pairs: list[tuple[int, int]] = field(default_factory=list)
    axis_markers: frozenset[int] = frozenset()
    source: str | None = None

    @property
    def ndim(self) -> int:
        """Number of active joints (C-space dimensions)."""
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the active joints, in kinematic order."""
        return tuple(j.name for j in self.joints)

    def to_q(self, configs: npt.ArrayLike) -> FloatArray:
        """Pinocchio configurations, ``(nq, m)`` column-major, for ``(m, n)`` active configs (rad / m).

        A continuous joint's angle goes into ``q`` as ``(cos, sin)``, so angles that differ
        by a multiple of ``2 pi`` give the same ``q``.
        """
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        m = configs.shape[0]
        q: FloatArray = np.empty((self.model.nq, m), order="F")
        q[:] = self.q_template[:, None]
        for k, j in enumerate(self.joints):
            if j.continuous:
                q[j.idx_q] = np.cos(configs[:, k])
                q[j.idx_q + 1] = np.sin(configs[:, k])
            else:
                q[j.idx_q] = configs[:, k]
        return q

    def ancestors(self, joint_id: int) -> frozenset[int]:
        """Active axes (positions in :attr:`joints`) that move the body of ``joint_id``."""
        axis_of = {j.joint_id: k for k, j in enumerate(self.joints)}
        out: set[int] = set()
        while joint_id > 0:
            if joint_id in axis_of:
                out.add(axis_of[joint_id])
            joint_id = int(self.model.parents[joint_id])
        return frozenset(out)

    def geometry_axes(self, geom_index: int) -> frozenset[int]:
        """Active axes that move geometry ``geom_index`` (its pose depends on these alone)."""
        return self.ancestors(int(self.geometry.geometryObjects[geom_index].parentJoint))

    def pair_axes(self, a: int, b: int) -> frozenset[int]:
        """Active axes that change the relative pose of geometries ``a`` and ``b``.

        The joints on the kinematic path between the two bodies: those that move exactly
        one of them (paper, Section "Sampling C-obstacle": self-collision rule).
        """
        return self.geometry_axes(a) ^ self.geometry_axes(b)


def build_joints(
    model: pin.Model,
    active: list[str] | None,
    locked: dict[str, float],
    bounds: dict[str, tuple[float, float]],
    *,
    source: str = "robot",
) -> tuple[tuple[ActiveJoint, ...], FloatArray]:
    """Resolve active and locked joints into :class:`ActiveJoint` and a ``q`` template.

    Args:
        model: Pinocchio model.
        active: Active joint names in kinematic order; ``None`` takes every 1-DOF joint
            that is not locked.
        locked: Values (rad / m) of locked joints; joints neither active nor locked stay
            at Pinocchio's neutral configuration.
        bounds: Per-joint ``[lower, upper]`` overrides (rad / m). A continuous joint with
            an override no longer wraps.
        source: Where the names came from, for error messages.

    Raises:
        RobotError: An unknown joint name, a multi-DOF joint, an order that is not
            kinematic, or an invalid bound.
    """
    names = list(model.names)
    if active is None:
        active = [n for n in _one_dof(model) if n not in locked]
    ids = _check_names(model, active, locked, bounds, source)
    joints = tuple(_active_joint(model, n, jid, bounds, source) for n, jid in zip(active, ids))
    q: FloatArray = pin.neutral(model)
    for n, v in locked.items():
        jm = model.joints[names.index(n)]
        if jm.nq == 2:
            q[jm.idx_q], q[jm.idx_q + 1] = math.cos(v), math.sin(v)
        else:
            q[jm.idx_q] = v
    return joints, q


def _one_dof(model: pin.Model) -> list[str]:
    """Names of the model's 1-DOF joints, in kinematic order."""
    names = list(model.names)
    return [names[i] for i in range(1, model.njoints) if model.joints[i].nv == 1]


def _check_names(
    model: pin.Model,
    active: list[str],
    locked: dict[str, float],
    bounds: dict[str, tuple[float, float]],
    source: str,
) -> list[int]:
    """Joint ids of ``active``, after checking every name (see :func:`build_joints`)."""
    names = list(model.names)
    for label, group in (("active", active), ("locked", list(locked)), ("bounds", list(bounds))):
        for n in group:
            if n not in names:
                raise RobotError(
                    f"{source}: unknown joint '{n}' in '{label}'; the model's 1-DOF joints are: "
                    f"{', '.join(_one_dof(model))}"
                )
            if model.joints[names.index(n)].nv != 1:
                raise RobotError(f"{source}: joint '{n}' in '{label}' is not a 1-DOF joint")
    both = set(active) & set(locked)
    if both:
        raise RobotError(f"{source}: joint(s) {sorted(both)} are both active and locked")
    if len(set(active)) != len(active):
        raise RobotError(f"{source}: 'active' lists a joint twice: {active}")
    ids = [names.index(n) for n in active]
    if ids != sorted(ids):
        raise RobotError(
            f"{source}: active joints must be listed in kinematic order; got {active}, "
            f"expected {[names[i] for i in sorted(ids)]}"
        )
    if not active:
        raise RobotError(f"{source}: no active joint; name at least one in 'active'")
    return ids


def _active_joint(
    model: pin.Model, name: str, jid: int, bounds: dict[str, tuple[float, float]], source: str
) -> ActiveJoint:
    """The C-space axis of joint ``name``: its limits (rad / m) and whether it wraps."""
    jm = model.joints[jid]
    continuous = jm.nq == 2
    if name in bounds:
        lo, hi = (float(b) for b in bounds[name])
        wraps = False
    elif continuous:
        lo, hi, wraps = -math.pi, math.pi, True
    else:
        lo = float(model.lowerPositionLimit[jm.idx_q])
        hi = float(model.upperPositionLimit[jm.idx_q])
        wraps = False
        if not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo > 1e6:
            raise RobotError(
                f"{source}: joint '{name}' has no finite limits in the model; give them under "
                f"'bounds' ([lower, upper] in rad or m)"
            )
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise RobotError(f"{source}: joint '{name}' bounds [{lo}, {hi}] must be finite with upper > lower")
    prismatic = str(jm.shortname()).startswith("JointModelP")
    return ActiveJoint(name, jid, int(jm.idx_q), continuous, lo, hi, wraps, prismatic)
