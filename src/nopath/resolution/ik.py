"""Links as segments, and damped-least-squares IK of a partial chain R_1:m (paper, Algorithm 4).

Every body that an active joint moves is modelled as a *link segment* (paper, Section
"Computing delta*": "the parametric link segment"): it starts at its joint's origin and
ends at its *far end*,

* the origin of its farthest child joint (active or locked), when it has one that is
  not at its own origin;
* otherwise (a leaf body such as a planar chain's last link) the tip of its collision
  geometry: the centre of the geometry's bounding box pushed outwards, along the line
  from the joint origin, by the box's half extent in that direction. For a planar
  chain's box link of length ``L`` this is ``(L, 0, 0)`` in the joint frame.

Its *radius* is the distance from the segment to the farthest corner of the body's
collision bounding boxes: a point counts as touched when it lies that close to the
segment.

Inverse kinematics (Algorithm 4, lines 5 and 7) moves only the first ``m`` active joints
(the others keep the values of the initial configuration) so that the segment of active
link ``m`` passes through the target: the unknowns are the ``m`` joint angles (rad) and
the point's position ``s in [0, 1]`` along the segment. The body point ``x_r`` is the
point of the segment at the target. The step is damped least squares on Pinocchio's frame
Jacobian of that point (``getFrameJacobian`` with a placement on the joint,
``LOCAL_WORLD_ALIGNED``). Targets IK cannot bring within the tolerance are reported as
not reached, with their residual (m); they are never dropped silently.

An estimate can be bounded in time: :attr:`IKOptions.stop` is polled before every DLS
iteration, and a true answer raises :class:`EstimateStopped` out of the estimate (IK is
where Algorithm 4 spends nearly all of its time; ``nopath check`` uses this to keep the
delta* comparison inside ``--timeout``).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Callable, cast

import numpy as np
import pinocchio as pin

from nopath.exceptions import ResolutionError
from nopath.model.robot import Robot

__all__ = ["ChainKinematics", "EstimateStopped", "IKOptions", "IKResult", "LinkSegment", "wrapped_difference"]

log = logging.getLogger(__name__)

_EPS = 1e-12


class EstimateStopped(Exception):
    """Raised out of IK (and so out of a delta* estimate) when :attr:`IKOptions.stop` returns true."""


@dataclass(frozen=True)
class IKOptions:
    """Damped-least-squares parameters.

    Attributes:
        max_iterations: DLS iterations per attempt.
        tolerance: Residual (m) at which an attempt stops early.
        damping: Damping ``lambda`` (m) of ``J^T (J J^T + lambda^2 I)^-1``.
        max_step: Largest change of one joint per iteration (rad).
        restarts: Extra attempts from random configurations (seeded) when the first one
            does not reach the target.
        stop: Polled before every DLS iteration (one iteration is about 0.2 ms); a true
            answer raises :class:`EstimateStopped`. ``None``: never stop. It does not take
            part in comparisons, so it never changes what an estimate is keyed on.
    """

    max_iterations: int = 100
    tolerance: float = 1e-6
    damping: float = 1e-3
    max_step: float = 0.3
    restarts: int = 5
    stop: Callable[[], bool] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.max_iterations < 1:
            raise ResolutionError(f"IKOptions.max_iterations must be at least 1, got {self.max_iterations}")
        if not self.tolerance > 0:
            raise ResolutionError(f"IKOptions.tolerance must be positive (m), got {self.tolerance}")
        if not self.damping >= 0:
            raise ResolutionError(f"IKOptions.damping must be >= 0 (m), got {self.damping}")
        if not self.max_step > 0:
            raise ResolutionError(f"IKOptions.max_step must be positive (rad), got {self.max_step}")
        if self.restarts < 0:
            raise ResolutionError(f"IKOptions.restarts must be >= 0, got {self.restarts}")


@dataclass(frozen=True)
class IKResult:
    """Outcome of one IK solve.

    Attributes:
        config: Active configuration (rad), all ``n`` joints; joints after ``m`` unchanged.
        s: Position of the body point along link ``m``'s segment (0 = joint, 1 = far end).
        point: The body point in the world (m).
        residual: Distance from the body point to the target (m).
        iterations: DLS iterations over all attempts.
        reached: Whether ``residual`` is within the reach tolerance.
    """

    config: np.ndarray
    s: float
    point: np.ndarray
    residual: float
    iterations: int
    reached: bool


@dataclass(frozen=True)
class LinkSegment:
    """One moving body as a segment from its joint origin to its far end.

    Attributes:
        name: Joint name in the model (the body is that joint's child body).
        joint_id: Pinocchio joint index.
        far_end: Far end in the joint frame (m).
        radius: Largest distance from the segment to the body's collision geometry (m).
        axes: Active axes (positions in ``Robot.joints``) that move the body.
    """

    name: str
    joint_id: int
    far_end: np.ndarray
    radius: float
    axes: frozenset[int]

    @property
    def length(self) -> float:
        """Segment length (m)."""
        return float(np.linalg.norm(self.far_end))


def wrapped_difference(a: np.ndarray, b: np.ndarray, wraps: np.ndarray) -> np.ndarray:
    """``|a - b|`` per joint (rad), the shorter way round on joints that wrap."""
    d = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))
    return cast(np.ndarray, np.where(wraps, np.minimum(d % (2 * math.pi), 2 * math.pi - d % (2 * math.pi)), d))


def _segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """Distance (m) from ``p`` to segment ``ab`` and the parameter of the nearest point."""
    ab = b - a
    L2 = float(ab @ ab)
    s = 0.0 if L2 < _EPS else float(np.clip((p - a) @ ab / L2, 0.0, 1.0))
    return float(np.linalg.norm(a + s * ab - p)), s


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def _geometry_corners(g: pin.GeometryObject) -> np.ndarray:
    """The 8 corners (m, in its joint's frame) of a collision geometry's local bounding box."""
    geom = g.geometry
    geom.computeLocalAABB()
    box = _box_corners(np.asarray(geom.aabb_local.min_), np.asarray(geom.aabb_local.max_))
    return cast(np.ndarray, box @ g.placement.rotation.T + g.placement.translation)


def _far_end(kids: list[np.ndarray], corners: list[np.ndarray]) -> np.ndarray:
    """A link segment's far end (m, joint frame): the farthest child joint origin, else the geometry's tip.

    The tip of one bounding box is its centre pushed outwards, along the line from the
    joint origin, by the box's half extent in that direction (see the module docstring).
    """
    if kids:
        return max(kids, key=lambda t: float(np.linalg.norm(t)))
    best = None
    for c in corners:
        centre = 0.5 * (c.min(axis=0) + c.max(axis=0))
        half = 0.5 * (c.max(axis=0) - c.min(axis=0))
        norm = float(np.linalg.norm(centre))
        if norm > 1e-9:
            u = centre / norm
            tip = centre + u * float(np.abs(u) @ half)
        else:
            tip = c[np.argmax(np.linalg.norm(c, axis=1))]
        if best is None or np.linalg.norm(tip) > np.linalg.norm(best):
            best = tip
    return np.zeros(3) if best is None else best


class ChainKinematics:
    """Link segments, point Jacobians and partial-chain IK of a robot's active joints.

    Args:
        robot: The robot. Only revolute active joints are supported (delta* is an
            angle); prismatic ones raise :class:`ResolutionError`.
    """

    def __init__(self, robot: Robot) -> None:
        prismatic = [j.name for j in robot.joints if j.prismatic]
        if prismatic:
            raise ResolutionError(
                f"delta* is a joint angle (paper, eq. delta_star), but robot '{robot.name}' has "
                f"prismatic active joint(s) {prismatic}; give such scenes an explicit resolution "
                f"(cells per joint) instead of one derived from delta*"
            )
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.n = robot.ndim
        self.v_idx = np.array([self.model.joints[j.joint_id].idx_v for j in robot.joints], dtype=int)
        self.lower = np.array([j.lower for j in robot.joints])
        self.upper = np.array([j.upper for j in robot.joints])
        self.wraps = np.array([j.wraps for j in robot.joints], dtype=bool)
        self.segments: tuple[LinkSegment, ...] = self._make_segments()
        by_joint = {s.joint_id: i for i, s in enumerate(self.segments)}
        #: Index in :attr:`segments` of the body of each active joint.
        self.active_segment = tuple(by_joint[j.joint_id] for j in robot.joints)

    # -- construction -----------------------------------------------------------------------
    def _make_segments(self) -> tuple[LinkSegment, ...]:
        model, robot = self.model, self.robot
        children: dict[int, list[int]] = {}
        for j in range(1, model.njoints):
            children.setdefault(int(model.parents[j]), []).append(j)
        geoms: dict[int, list[pin.GeometryObject]] = {}
        for g in robot.geometry.geometryObjects:
            geoms.setdefault(int(g.parentJoint), []).append(g)
        out = []
        for jid in range(1, model.njoints):
            axes = robot.ancestors(jid)
            if not axes:
                continue
            corners = [_geometry_corners(g) for g in geoms.get(jid, [])]
            kids = [model.jointPlacements[c].translation for c in children.get(jid, [])]
            kids = [np.asarray(t, dtype=float) for t in kids if np.linalg.norm(t) > 1e-9]
            far = _far_end(kids, corners)
            radius = 0.0
            for c in corners:
                for p in c:
                    radius = max(radius, _segment_point_distance(np.zeros(3), far, p)[0])
            out.append(LinkSegment(str(model.names[jid]), jid, np.asarray(far, dtype=float), radius, axes))
        return tuple(out)

    # -- kinematics -------------------------------------------------------------------------
    def _q(self, config: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(self.robot.to_q(np.asarray(config, dtype=float)[None, :])[:, 0])

    def forward(self, config: np.ndarray) -> None:
        """Forward kinematics and joint Jacobians at ``config`` (rad) into the internal data."""
        pin.computeJointJacobians(self.model, self.data, self._q(config))

    def segment_ends(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """World ends ``(a, b)`` (m) of segment ``index`` after :meth:`forward`."""
        seg = self.segments[index]
        M = self.data.oMi[seg.joint_id]
        return np.array(M.translation), np.array(M.act(seg.far_end))

    def all_segment_ends(self, config: np.ndarray) -> np.ndarray:
        """``(n_segments, 2, 3)`` world ends (m) of every segment at ``config`` (rad)."""
        pin.forwardKinematics(self.model, self.data, self._q(config))
        out = np.empty((len(self.segments), 2, 3))
        for i, seg in enumerate(self.segments):
            M = self.data.oMi[seg.joint_id]
            out[i, 0] = M.translation
            out[i, 1] = M.act(seg.far_end)
        return out

    def point_jacobian(self, index: int, local_point: np.ndarray, m: int | None = None) -> np.ndarray:
        """Linear Jacobian ``(3, m)`` (m/rad) of a body point of segment ``index``.

        Columns are the first ``m`` active joints (all of them by default); call
        :meth:`forward` first. This is ``J(q, x_r)`` of the paper's eq. delta_star.
        """
        seg = self.segments[index]
        J6 = pin.getFrameJacobian(
            self.model, self.data, seg.joint_id, pin.SE3(np.eye(3), np.asarray(local_point, dtype=float)),
            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
        )
        J6 = np.asarray(J6).reshape(6, self.model.nv)  # a 1-DOF model's Jacobian comes back 1-D
        cols = self.v_idx if m is None else self.v_idx[:m]
        return np.array(J6[:3, cols])

    def joint_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear and angular columns ``(3, n)`` of every segment's joint Jacobian after :meth:`forward`.

        Returns ``(v, w)`` stacked per segment: shapes ``(n_segments, 3, n)`` each, in world
        axes at the joint origin (``LOCAL_WORLD_ALIGNED``).
        """
        v = np.empty((len(self.segments), 3, self.n))
        w = np.empty((len(self.segments), 3, self.n))
        for i, seg in enumerate(self.segments):
            J6 = pin.getJointJacobian(self.model, self.data, seg.joint_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            J6 = np.asarray(J6).reshape(6, self.model.nv)
            v[i] = J6[:3, self.v_idx]
            w[i] = J6[3:, self.v_idx]
        return v, w

    def random_configs(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """``(count, n)`` configurations uniform within the joint bounds (rad)."""
        return cast(np.ndarray, self.lower + rng.random((count, self.n)) * (self.upper - self.lower))

    # -- IK ---------------------------------------------------------------------------------
    def _attempt(self, target: np.ndarray, m: int, config: np.ndarray, options: IKOptions,
                 fixed_s: float | None) -> tuple[tuple[float, np.ndarray, float, np.ndarray], int]:
        """One DLS attempt from ``config`` (rad): ``((residual (m), config, s, point (m)), iterations)``, the best seen."""
        index = self.active_segment[m - 1]
        seg = self.segments[index]
        jid = seg.joint_id
        cfg = np.array(config, dtype=float)
        self.forward(cfg)
        a, b = self.segment_ends(index)
        s = _segment_point_distance(a, b, target)[1] if fixed_s is None else float(fixed_s)
        best = (math.inf, cfg.copy(), s, a)
        stall = 0
        iterations = 0
        stop = options.stop
        for it in range(options.max_iterations):
            if stop is not None and stop():
                raise EstimateStopped("IK stopped: IKOptions.stop returned true")
            iterations = it + 1
            M = self.data.oMi[jid]
            local = s * seg.far_end
            x = np.array(M.act(local))
            e = target - x
            r = float(np.linalg.norm(e))
            if r < best[0] - 1e-12:
                if r < best[0] * (1 - 1e-6) - 1e-10:
                    stall = 0
                else:
                    stall += 1
                best = (r, cfg.copy(), s, x)
            else:
                stall += 1
            if r <= options.tolerance or stall >= 8:
                break
            s = self._dls_step(index, m, cfg, s, e, options, fixed_s is None)
            self.forward(cfg)
        else:
            M = self.data.oMi[jid]
            x = np.array(M.act(s * seg.far_end))
            r = float(np.linalg.norm(target - x))
            if r < best[0]:
                best = (r, cfg.copy(), s, x)
        return best, iterations

    def _dls_step(self, index: int, m: int, cfg: np.ndarray, s: float, e: np.ndarray, options: IKOptions,
                  slide: bool) -> float:
        """One damped-least-squares step towards residual ``e`` (m): updates ``cfg`` (rad) in place, returns ``s``.

        The unknowns are joints ``1..m`` and, when ``slide``, the body point's position
        ``s`` along the segment; each joint moves at most ``options.max_step`` (rad).
        """
        seg = self.segments[index]
        M = self.data.oMi[seg.joint_id]
        Jq = self.point_jacobian(index, s * seg.far_end, m)
        if slide:
            Js = np.asarray(M.rotation) @ seg.far_end
            J = np.hstack([Jq, Js[:, None]])
        else:
            J = np.hstack([Jq, np.zeros((3, 1))])
        dz = J.T @ np.linalg.solve(J @ J.T + options.damping ** 2 * np.eye(3), e)
        dq = dz[:m]
        biggest = float(np.max(np.abs(dq))) if m else 0.0
        scale = min(1.0, options.max_step / biggest) if biggest > 0 else 1.0
        cfg[:m] += scale * dq
        lim = ~self.wraps[:m]
        cfg[:m][lim] = np.clip(cfg[:m][lim], self.lower[:m][lim], self.upper[:m][lim])
        return float(np.clip(s + scale * dz[m], 0.0, 1.0))

    def solve(
        self,
        target: np.ndarray,
        m: int,
        initial: np.ndarray,
        options: IKOptions,
        rng: np.random.Generator,
        reach_tolerance: float,
        fixed_s: float | None = None,
    ) -> IKResult:
        """Move joints ``1..m`` so that link ``m``'s segment passes through ``target``.

        Args:
            target: World point (m).
            m: Length of the partial chain R_1:m (1-based, ``1 <= m <= n``).
            initial: Start of the first attempt (rad); joints after ``m`` keep its values.
            options: DLS parameters.
            rng: Seeded generator for the restarts.
            reach_tolerance: Residual (m) up to which the target counts as reached.
            fixed_s: If given, the body point is fixed at this fraction of the segment
                (the IK moves that one point ``x_r`` to the target) instead of sliding.

        Returns:
            The best attempt; ``reached`` says whether it is within ``reach_tolerance``.

        Raises:
            EstimateStopped: ``options.stop`` returned true.
        """
        if not 1 <= m <= self.n:
            raise ResolutionError(f"partial chain length m must be in 1..{self.n}, got {m}")
        target = np.asarray(target, dtype=float)
        (r, cfg, s, x), its = self._attempt(target, m, initial, options, fixed_s)
        total = its
        for _ in range(options.restarts):
            if r <= reach_tolerance:
                break
            guess = np.array(initial, dtype=float)
            guess[:m] = self.random_configs(1, rng)[0, :m]
            (r2, cfg2, s2, x2), its = self._attempt(target, m, guess, options, fixed_s)
            total += its
            if r2 < r:
                r, cfg, s, x = r2, cfg2, s2, x2
        return IKResult(cfg, s, np.asarray(x), r, total, r <= reach_tolerance)
