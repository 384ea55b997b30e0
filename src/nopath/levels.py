"""The quotient ladder's levels: when a proof takes the ladder (:func:`uses_ladder`), the
reduction to the first ``k`` active joints, which levels can prove anything, what fits in
memory (:func:`check_memory`), and the ladder's options and reports.

:mod:`nopath.quotient` runs the ladder (a :class:`~nopath.proof.detector.Detector` per
level) and re-exports everything here; its docstring gives the reduction's soundness
argument (paper, Section "Scaling to Higher Dimensions"). This module imports none of the
detector's machinery, so that a process which only plans for the ladder (the race's
parent, whose detector runs in a worker process) can apply the ladder rule, check a
request's memory and read the levels' reports the worker sends back (:class:`LevelReport`,
pickled by this module's name) without loading it. :mod:`nopath.prove` re-exports the
ladder rule and the memory check.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import Any, Sequence, cast

import coal
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.cspace.bitmap import Bitmap
from nopath.cspace.grid import Grid
from nopath.exceptions import GridTooLargeError, OptionsError, QuotientError
from nopath.model.collision import LinkwiseChecker
from nopath.model.obstacles import Obstacle
from nopath.model.robot import Robot
from nopath.model.scene import Resolution, Scene
from nopath.proof.options import Options
from nopath.verdict import Result, Verdict

__all__ = [
    "LADDER_ABOVE",
    "LEVEL_BYTES_PER_CELL",
    "LadderOptions",
    "LadderResult",
    "LevelReport",
    "LevelVerdict",
    "NOT_PROVEN",
    "SKIPPED",
    "TOO_LARGE",
    "can_collide",
    "check_memory",
    "first_level",
    "highest_fitting_level",
    "project",
    "project_cells",
    "reduce_robot",
    "reduced_scene",
    "sub_grid",
    "subchain_checker",
    "top_level",
    "uses_ladder",
]


class LevelVerdict(str, enum.Enum):
    """What one level of the ladder found: a :class:`~nopath.verdict.Verdict` value
    (``feasible`` only at ``k = n``) or one of three level-only outcomes."""

    INFEASIBLE = "infeasible"
    FEASIBLE = "feasible"
    UNKNOWN = "unknown"
    #: Start and goal are connected at this level: nothing follows for the full robot.
    NOT_PROVEN = "not_proven"
    #: The sub-chain cannot touch any obstacle (:func:`can_collide`).
    SKIPPED = "skipped"
    #: The level's bitmap would not fit in memory.
    TOO_LARGE = "too_large"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return self.value.__format__(spec)


NOT_PROVEN, SKIPPED, TOO_LARGE = LevelVerdict.NOT_PROVEN, LevelVerdict.SKIPPED, LevelVerdict.TOO_LARGE

#: Working memory per cell of one level (bytes): the state array, the passable mask,
#: the segmenter's scratch and the detector's flood marks.
LEVEL_BYTES_PER_CELL = 4


# -- the reduction ------------------------------------------------------------------------------
def _check_k(k: int, n: int, what: str = "k") -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= int(k) <= n:
        raise QuotientError(f"{what} must be a whole number from 1 to {n} (the robot's active joints), got {k!r}")
    return int(k)


def reduce_robot(robot: Robot, k: int) -> Robot:
    """The sub-chain of the first ``k`` active joints (paper, "Scaling to Higher Dimensions").

    It keeps the robot's kinematic model (joints beyond ``k`` stay in the model at
    their template value, but no kept geometry depends on them), and of the
    geometry only the objects whose pose depends on active axes ``0..k-1`` alone,
    with the self-collision pairs among them. Every other object is dropped. See
    the module docstring for why an infeasibility proof for the sub-chain is one
    for the robot.

    Args:
        robot: The full robot.
        k: Number of leading active joints to keep (``1 <= k <= robot.ndim``).

    Raises:
        QuotientError: ``k`` out of range.
    """
    k = _check_k(k, robot.ndim)
    axes = frozenset(range(k))
    objects = robot.geometry.geometryObjects
    keep = [g for g in range(len(objects)) if robot.geometry_axes(g) <= axes]
    geometry = pin.GeometryModel()
    index = {g: geometry.addGeometryObject(pin.GeometryObject(objects[g])) for g in keep}
    pairs = [(index[a], index[b]) for a, b in robot.self_pairs if a in index and b in index]
    markers = frozenset(index[g] for g in robot.axis_markers if g in index)
    sub = Robot(robot.name if k == robot.ndim else f"{robot.name}[1..{k}]", robot.model, geometry,
                robot.joints[:k], robot.q_template.copy(), pairs, markers)
    return sub


def subchain_checker(robot: Robot, obstacles: Sequence[Obstacle], k: int, threads: int | None = None
                     ) -> LinkwiseChecker:
    """Link-wise checker of the first ``k`` joints' sub-chain; configurations have ``k`` values.

    For a serial arm its groups are exactly the full robot's groups whose axes are a
    subset of ``{0..k-1}``: links ``1..k`` against the obstacles, and the
    self-collision pairs among those links.
    """
    return LinkwiseChecker(reduce_robot(robot, k), obstacles, threads)


def sub_grid(grid: Grid, k: int) -> Grid:
    """The first ``k`` axes of ``grid``, unchanged: the grid of level ``k``."""
    k = _check_k(k, grid.ndim)
    return Grid(grid.names[:k], grid.lower[:k], grid.upper[:k], grid.cells[:k], grid.wraps[:k])


def project(config: npt.ArrayLike, k: int) -> np.ndarray:
    """Full-dimensional configuration(s) (rad / m, active-joint order) onto the first ``k`` joints.

    For the OMPL side: a start, a goal or a path of the full robot, as an ``(n,)``
    or ``(m, n)`` array, becomes one of the level-``k`` sub-chain (``(k,)`` or ``(m, k)``).

    Raises:
        QuotientError: ``k`` out of range for the configuration's length.
    """
    q = np.asarray(config, dtype=float)
    if q.ndim not in (1, 2) or q.shape[-1] == 0:
        raise QuotientError(f"a configuration must be an (n,) or (m, n) array, got shape {q.shape}")
    k = _check_k(k, q.shape[-1])
    return cast(np.ndarray, q[..., :k].copy())


def reduced_scene(scene: Scene, k: int) -> Scene:
    """The level-``k`` problem as a scene: the sub-chain, the same obstacles, projected start and goal.

    ``scene.grid()`` of the result is :func:`sub_grid` of the original's grid. The
    result has no ``spec`` (it cannot be rebuilt in a worker process from YAML).
    """
    k = _check_k(k, scene.robot.ndim)
    res = scene.resolution
    if res.cells is not None and len(res.cells) == scene.robot.ndim:
        res = Resolution(cells=res.cells[:k])
    return replace(scene, name=f"{scene.name}[1..{k}]", robot=reduce_robot(scene.robot, k),
                   start=project(scene.start, k), goal=project(scene.goal, k), resolution=res, spec=None)


def project_cells(flat: np.ndarray, grid: Grid, k: int) -> np.ndarray:
    """Flat cell indices of ``grid`` onto flat indices of :func:`sub_grid` ``(grid, k)``."""
    flat = np.asarray(flat, dtype=np.int64)
    if flat.size == 0:
        return flat
    idx = np.unravel_index(flat, grid.shape)
    return np.ravel_multi_index(idx[:k], grid.shape[:k]).astype(np.int64)


# -- which levels can prove anything --------------------------------------------------------------
def _revolute(model: pin.Model, joint_id: int) -> bool:
    return bool(model.joints[joint_id].shortname().startswith("JointModelR"))


def can_collide(robot: Robot, obstacles: Sequence[Obstacle]) -> bool:
    """Whether some configuration of ``robot`` might collide; ``False`` only when none can.

    ``False`` when the robot has no self-collision pair and its moving geometry
    stays, in every configuration, inside a ball that touches no obstacle. The ball
    is centred at the first active joint's origin (fixed, since no joint above it
    moves) with radius the largest, over the moving geometries, of the distances
    between the joint origins on the way from that joint to the geometry's body,
    plus the geometry's bounding sphere: revolute joints keep those distances
    whatever their angles. With a prismatic or multi-DOF joint on the way the test
    gives up and answers ``True``.
    """
    if robot.self_pairs:
        return True
    model = robot.model
    first = robot.joints[0].joint_id
    data = model.createData()
    pin.forwardKinematics(model, data, robot.q_template)
    centre = data.oMi[first].translation.copy()
    radius = 0.0
    moving = 0
    for g, obj in enumerate(robot.geometry.geometryObjects):
        if not robot.geometry_axes(g):
            continue  # static: LinkwiseChecker never checks it
        moving += 1
        reach = _reach(model, first, obj)
        if reach is None:
            return True
        radius = max(radius, reach)
    if moving == 0:
        return False
    return _ball_touches(radius, centre, obstacles)


def _reach(model: pin.Model, first: int, obj: pin.GeometryObject) -> float | None:
    """How far ``obj`` reaches from joint ``first``'s origin, whatever the revolute joints'
    angles (m); ``None`` when a non-revolute joint lies on the way."""
    reach = 0.0
    j = obj.parentJoint
    while j != first:
        if j == 0 or not _revolute(model, j):
            return None
        reach += float(np.linalg.norm(model.jointPlacements[j].translation))
        j = model.parents[j]
    if not _revolute(model, first):
        return None
    geo = obj.geometry
    geo.computeLocalAABB()
    box = geo.aabb_local
    lo, hi = np.asarray(box.min_), np.asarray(box.max_)
    scale = max(1.0, float(np.max(np.abs(obj.meshScale))))
    local_centre = obj.placement.act(0.5 * (lo + hi) * scale)
    return reach + float(np.linalg.norm(local_centre)) + 0.5 * float(np.linalg.norm(hi - lo)) * scale


def _ball_touches(radius: float, centre: np.ndarray, obstacles: Sequence[Obstacle]) -> bool:
    """Whether the ball of ``radius`` (m) around ``centre`` touches one of ``obstacles``."""
    ball = coal.Sphere(radius)
    ball_pose = coal.Transform3s(np.eye(3), centre)
    for o in obstacles:
        placement = o.placement()
        request, result = coal.CollisionRequest(), coal.CollisionResult()
        if coal.collide(ball, ball_pose, o.collision_geometry(),
                        coal.Transform3s(placement.rotation, placement.translation), request, result):
            return True
    return False


# -- the ladder's options and reports -----------------------------------------------------------
@dataclass(frozen=True)
class LadderOptions:
    """Parameters of :func:`~nopath.quotient.ladder`.

    Attributes:
        max_k: Highest level tried (default: every active joint, ``n``).
        min_k: First level tried.
        cells: Cells per joint of the full robot, one value for all joints or one per
            joint (default: the scene's resolution). Level ``k`` uses the first ``k``
            values, so every joint has the same cells at every level.
        timeout: One time budget for all levels together (s). Each level's detector
            gets what is left of it when the level starts to run (``Detector.run(timeout=...)``;
            the ``timeout`` in :attr:`detector` is ignored).
        detector: Algorithm 1 parameters for every level (ns, d, seed, strategy, threads).
        skip_untouched: Skip levels whose sub-chain cannot touch an obstacle (:func:`can_collide`).
        reuse: Seed each level's bitmap with the previous level's blocked cells.
    """

    max_k: int | None = None
    min_k: int = 1
    cells: int | tuple[int, ...] | None = None
    timeout: float = 60.0
    detector: Options = field(default_factory=Options)
    skip_untouched: bool = True
    reuse: bool = True

    def __post_init__(self) -> None:
        for name in ("max_k", "min_k"):
            v = getattr(self, name)
            if v is None and name == "max_k":
                continue
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise QuotientError(f"{name} must be a whole number of joints, at least 1, got {v!r}")
        if self.max_k is not None and self.max_k < self.min_k:
            raise QuotientError(f"max_k ({self.max_k}) must not be below min_k ({self.min_k})")
        if isinstance(self.timeout, bool) or not isinstance(self.timeout, (int, float)) or not self.timeout > 0:
            raise QuotientError(f"timeout must be a positive number of seconds, got {self.timeout!r}")
        if not isinstance(self.detector, Options):
            raise QuotientError(f"detector must be nopath.Options, got {type(self.detector).__name__}")


@dataclass
class LevelReport:
    """What one level of the ladder did.

    Attributes:
        k: The level: joints ``1..k``.
        grid: Its grid (the full grid's first ``k`` axes).
        verdict: ``"infeasible"`` (proven), ``"not_proven"`` (start and goal are
            connected at this level, through cells checked free or with every cell
            known: nothing follows for the full robot), ``"feasible"`` (only ``k = n``), ``"skipped"`` (the sub-chain cannot touch any obstacle),
            ``"too_large"`` (the bitmap would not fit in memory) or ``"unknown"``
            (time ran out, a stop was requested, or at ``k = n`` start and goal are
            joined by a grid path without a witness verified every half cell).
        reason: One sentence saying why.
        time_s: Wall time of the level, checker construction included (s).
        checks: Configurations checked for collision.
        seeded_cells: Cells blocked from the previous level before any check.
        result: The detector's result (``None`` when skipped or too large).
    """

    k: int
    grid: Grid
    verdict: str
    reason: str
    time_s: float = 0.0
    checks: int = 0
    seeded_cells: int = 0
    result: Result | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "k": self.k,
            "resolution": list(self.grid.shape),
            "cells": self.grid.size,
            "verdict": self.verdict,
            "reason": self.reason,
            "time_s": self.time_s,
            "checks": self.checks,
            "seeded_cells": self.seeded_cells,
            "detector": None if self.result is None else {k: v for k, v in self.result.to_dict().items() if k != "path"},
        }


@dataclass
class LadderResult:
    """Outcome of :func:`~nopath.quotient.ladder`.

    Attributes:
        verdict: ``"infeasible"`` (some level proved it), ``"feasible"`` (level ``n``
            joined start and goal and its witness path is collision-free every half
            cell) or ``"unknown"`` (a level above the last that fits in memory, the
            budget, a stop, or a level-``n`` grid path without a verified witness).
        reason: One sentence saying why.
        proved_at: The level that proved infeasibility, else ``None``.
        levels: Every level tried, in order.
        time_s: Total wall time (s).
        ndim: Active joints of the full robot.
    """

    verdict: Verdict
    reason: str
    proved_at: int | None
    levels: list[LevelReport]
    time_s: float
    ndim: int

    @property
    def infeasible(self) -> bool:
        return self.verdict == Verdict.INFEASIBLE

    @property
    def decided(self) -> bool:
        return self.verdict in (Verdict.INFEASIBLE, Verdict.FEASIBLE)

    def summary(self, grid: Grid, start: np.ndarray, goal: np.ndarray, options: Options) -> Result:
        """One :class:`~nopath.verdict.Result` for the full grid: counts summed over levels,
        with ``proved_at`` and ``levels`` set.

        The OMPL planner, the race and ``nopath check --json`` report it; ``path`` is
        the level-``n`` witness when the verdict is ``feasible``.
        """
        ran = [lv.result for lv in self.levels if lv.result is not None]
        total: dict[str, Any] = {key: sum(getattr(r, key) for r in ran) for key in
                 ("collision_checks", "speedup_blocked", "iterations", "sampling_time_s", "segmentation_time_s")}
        last = ran[-1] if ran else None
        feasible = self.verdict == Verdict.FEASIBLE and last is not None  # so last is a Result when feasible
        return Result(self.verdict, self.reason, tuple(grid.shape), grid.size,
                      blocked_cells=0 if last is None else last.blocked_cells, time_s=self.time_s,
                      seed=options.seed, strategy=options.strategy,
                      start_cell=tuple(grid.cell_of(start)), goal_cell=tuple(grid.cell_of(goal)),
                      path=cast(Result, last).path if feasible else None,
                      path_verified=bool(feasible and cast(Result, last).path_verified),
                      proved_at=self.proved_at, levels=list(self.levels), **total)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "verdict": self.verdict,
            "reason": self.reason,
            "proved_at": self.proved_at,
            "time_s": self.time_s,
            "ndim": self.ndim,
            "levels": [lv.to_dict() for lv in self.levels],
        }


# -- which levels run, and what fits in memory ---------------------------------------------------
def top_level(robot: Robot, full_grid: Grid, options: LadderOptions) -> int:
    """The highest level to try (``options.max_k``, default every active joint), after
    checking the levels and the grid against the robot.

    Raises:
        QuotientError: ``max_k`` or ``min_k`` above the robot's active joints, or a grid for other joints.
    """
    n = robot.ndim
    max_k = n if options.max_k is None else options.max_k
    if max_k > n:
        raise QuotientError(f"max_k = {max_k} exceeds the {n} active joints of '{robot.name}'; use 1..{n}")
    if options.min_k > max_k:
        raise QuotientError(f"min_k = {options.min_k} exceeds max_k = {max_k}; use 1..{max_k}")
    if full_grid.names != robot.joint_names:
        raise QuotientError(f"the grid's joints {list(full_grid.names)} are not the robot's active joints "
                            f"{list(robot.joint_names)}")
    return max_k


def first_level(robot: Robot, obstacles: Sequence[Obstacle], full_grid: Grid, options: LadderOptions,
                states: dict[int, np.ndarray] | None = None) -> int | None:
    """The first level the ladder would run (not skipped, :func:`can_collide`), after
    checking that its bitmap fits; ``None`` when every level up to ``max_k`` is skipped.

    Raises:
        GridTooLargeError: That level's bitmap does not fit in memory (and none is kept
            in ``states``): no level can run at all, so the request is refused up front.
        QuotientError: Levels or grid do not match the robot.
    """
    max_k = top_level(robot, full_grid, options)
    for k in range(options.min_k, max_k + 1):
        if options.skip_untouched and not can_collide(reduce_robot(robot, k), obstacles):
            continue
        kept = None if states is None else states.get(k)
        grid = sub_grid(full_grid, k)
        if kept is None or kept.shape != grid.shape:
            grid.check_fits(LEVEL_BYTES_PER_CELL, what=f"the first quotient level that can block a cell, "
                            f"k = {k}: its bitmap")
        return k
    return None


def highest_fitting_level(full_grid: Grid, min_k: int, max_k: int, states: dict[int, np.ndarray] | None = None
                          ) -> tuple[int, GridTooLargeError | None]:
    """The highest level from ``min_k`` up to ``max_k`` whose bitmap fits in memory, and why
    the next one does not (``None`` when every level up to ``max_k`` fits).

    Levels grow with ``k`` (each adds a joint's cells), so every level up to the one
    returned fits. A level kept in ``states`` fits. Returns ``min_k - 1`` when not even
    level ``min_k`` fits (:func:`first_level` refuses that case up front).
    """
    for k in range(min_k, max_k + 1):
        grid = sub_grid(full_grid, k)
        kept = None if states is None else states.get(k)
        if kept is not None and kept.shape == grid.shape:
            continue
        try:
            grid.check_fits(LEVEL_BYTES_PER_CELL, what=f"level {k} bitmap")
        except GridTooLargeError as exc:
            return k - 1, exc
    return max_k, None


# -- the ladder rule and a request's memory check ---------------------------------------------
#: Robots with more active joints than this are proved with the quotient ladder
#: (a 6-D bitmap at 36 cells per joint is 2 GB).
LADDER_ABOVE = 5


def uses_ladder(ndim: int, ladder: bool | None = None, max_k: int | None = None) -> bool:
    """Whether a proof on ``ndim`` active joints runs the quotient ladder.

    Args:
        ndim: Active joints of the robot.
        ladder: ``True`` or ``False`` forces the choice; ``None`` applies the rule
            (more than :data:`LADDER_ABOVE` joints, or a ``max_k`` given).
        max_k: Highest ladder level asked for; giving one asks for the ladder.

    Raises:
        OptionsError: ``ladder=False`` together with a ``max_k``.
    """
    if max_k is not None and ladder is False:
        raise OptionsError("max_k runs the quotient ladder; it cannot be combined with ladder=False",
                           field="max_k", value=max_k)
    if ladder is not None:
        return bool(ladder)
    return max_k is not None or ndim > LADDER_ABOVE


def check_memory(robot: Robot, obstacles: Sequence[Obstacle], grid: Grid, options: Options = Options(), *,
                 ladder: bool | None = None, max_k: int | None = None, state: np.ndarray | None = None) -> None:
    """Refuse, before any work, a proof whose first bitmap cannot be allocated.

    Without the ladder: the full grid's state (unless ``state`` is given), one passable
    mask and the strategy's structures, as :class:`~nopath.proof.detector.Detector`
    counts them. With the ladder: the first level that can block a cell
    (:func:`first_level`).

    Raises:
        GridTooLargeError: It does not fit in memory (the message names the grid and the GB).
    """
    if not uses_ladder(grid.ndim, ladder, max_k):
        from nopath.proof.strategies import strategy_class  # here: a ladder's parent needs no strategy

        state_bytes = Bitmap.BYTES_PER_CELL if state is None else 0
        grid.check_fits(state_bytes + 1 + strategy_class(options.strategy).BYTES_PER_CELL)
        return
    first_level(robot, obstacles, grid, LadderOptions(max_k=max_k, timeout=options.timeout, detector=options))
