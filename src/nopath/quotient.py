"""Quotient-space reduction to the first ``k`` active joints, and the automatic ladder.

Paper, Section "Scaling to Higher Dimensions" (Table 4, Fig. higherd): infeasibility
of a manipulator problem is often caused by one of its first links, so it can be
proven in the C-space of the first ``k`` joints only, a quotient of the full C-space
(Orthey et al.). The paper proves its 6- and 7-DOF scenes S7 and S8 in the 3-D
C-space of joints 1-3; :func:`ladder` finds such a ``k`` on its own.

**The reduction** (:func:`reduce_robot`, :func:`subchain_checker`). The sub-chain of
level ``k`` keeps exactly the collision pairs whose outcome depends on active axes
``0..k-1`` alone: every geometry whose pose depends on no joint beyond ``k``
(links ``1..k`` of a serial arm) against the obstacles, and the self-collision pairs
among those geometries. Every other geometry is dropped, never approximated (its
joints are not locked at some value; it is simply not there). On a branching robot
a pair of two objects that both move with a later joint is dropped too, even when
their relative pose depends on joints ``1..k`` only: dropping pairs only frees
cells, so it can cost a proof but never make one unsound.

**Soundness.** Let ``P`` be a collision-free path of the full robot from ``q_s`` to
``q_g``. Its projection onto joints ``1..k`` is a continuous path from the projected
start to the projected goal, and it is collision-free for the sub-chain: the
sub-chain's geometry is a subset of the robot's geometry, and its pose (and so each
of its collision checks) depends only on joints ``1..k``, so at every point of the
projection it is exactly the part of the robot's geometry that was already free at
the corresponding point of ``P``. Hence, if the projected start and goal are
disconnected in the sub-chain's C-space, no ``P`` exists: the full problem is
infeasible. The same holds on the grid. Level ``k``'s grid is the full grid's first
``k`` axes, so the centre of cell ``(c_1..c_k)`` is the projection of the centre of
every full cell ``(c_1..c_k, *)``; a path of free full cells therefore projects onto
a path of free (equal or neighbouring) level-``k`` cells, and the start and goal
cells, which Algorithm 1 always counts as free, project onto the level's start and
goal cells. A separation at level ``k`` is thus a separation of the full bitmap:
the problem is infeasible at the full grid's resolution.

**The ladder** (:func:`ladder`) tries ``k = 1, 2, ..., max_k`` within one time budget
and stops at the first level that proves infeasibility. Only ``k = n`` can report
``feasible``; a connected lower level is "not proven at ``k``" and the ladder goes
on. Work is reused across levels: every joint keeps the same cells at every level,
so a cell ``(c_1..c_k)`` blocked at level ``k`` (its centre collides with a pair that
depends on joints ``1..k`` only) implies that every ``(c_1..c_k, c_{k+1})`` is blocked
at level ``k+1``: the same pair collides at those centres, whose first ``k``
coordinates are the same. Level ``k+1``'s bitmap starts with those cells blocked
(the level's free cells are not carried over: link ``k+1`` may collide there). A
level whose sub-chain cannot touch any obstacle and has no self-collision pair
cannot block a single cell, let alone prove anything; it is skipped after a
bounding-sphere test (:func:`can_collide`).

Each level is one run of :class:`~nopath.proof.detector.Detector` on the level's grid,
with the level's own memory check. **Memory**: when the first level that can block a
cell does not fit, nothing can run and the request is refused up front
(:class:`~nopath.exceptions.GridTooLargeError`, ``nopath check`` exit 2). The levels that
fit are known before the first one runs (:func:`highest_fitting_level`; each level adds
a joint's cells, so they are the levels up to some ``top``): when level ``top + 1`` does
not fit, the ladder can prove infeasibility at best, and it stops with ``unknown`` as
soon as level ``top`` is done ("level k does not fit in memory", with the GB; exit 3),
and a budget that runs out first says so too. **A grid path is not a motion**: level
``n`` answers ``feasible`` only with a witness path that is collision-free every half
cell (:meth:`Detector.witness <nopath.proof.detector.Detector.witness>`); a path of free
cells without one (its search does not fit in memory on a 6-D grid, or the repair gave
up) is ``unknown``, and the reason says which. A level below
``n`` builds no witness path (its connection proves nothing). With the ``default`` strategy its floods from
the start and goal cells (:mod:`nopath.proof.flood`) close a small pocket of free space
around either end (the goals of S7 and S8 sit in one) after about (pocket +
boundary) checks, where uniform sampling would have to check nearly every cell to
complete the pocket's wall; when they meet at a level ``k < n``, that level is not
proven and the ladder goes on at once.
"""

from __future__ import annotations

import enum
import logging
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Sequence, cast

import coal
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.cspace.bitmap import BLOCKED
from nopath.model.collision import LinkwiseChecker
from nopath.proof.detector import Detector, Options
from nopath.proof.ends import check_ends
from nopath.verdict import Result, Verdict
from nopath.exceptions import GridTooLargeError, QuotientError
from nopath.cspace.grid import Grid, available_memory_bytes
from nopath.model.obstacles import Obstacle
from nopath.model.robot import Robot
from nopath.model.scene import Resolution, Scene

__all__ = [
    "LevelVerdict",
    "LadderOptions",
    "LEVEL_SETUP_NS_PER_CELL",
    "LadderResult",
    "LevelReport",
    "NOT_PROVEN",
    "SKIPPED",
    "TOO_LARGE",
    "can_collide",
    "first_level",
    "highest_fitting_level",
    "ladder",
    "ladder_problem",
    "project",
    "project_cells",
    "reduce_robot",
    "reduced_scene",
    "sub_grid",
    "subchain_checker",
]

log = logging.getLogger(__name__)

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
#: Expected set-up time of a level per cell (ns): allocating and seeding its state and
#: building its detector, which no deadline interrupts. Measured on the 2-core
#: development machine: 1.1-1.4 s for the 24^6 = 191M cells of S8's level 6 (6-7 ns).
#: A level is not started with less of the budget left than its cells times this.
LEVEL_SETUP_NS_PER_CELL = 8.0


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


# -- the ladder ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LadderOptions:
    """Parameters of :func:`ladder`.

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
    """Outcome of :func:`ladder`.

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
        total = {key: sum(getattr(r, key) for r in ran) for key in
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


def _validated_grid(scene: Scene, options: LadderOptions, grid: Grid | None) -> Grid:
    full = grid if grid is not None else scene.grid(options.cells)
    names = scene.robot.joint_names
    if full.names != names:
        raise QuotientError(f"the grid's joints {list(full.names)} are not the scene's active joints {list(names)}")
    return full


def ladder(scene: Scene, options: LadderOptions = LadderOptions(), *, grid: Grid | None = None,
           progress: Callable[[LevelReport], None] | None = None,
           iteration: Callable[[Result], None] | None = None,
           stop: Callable[[], bool] | None = None) -> LadderResult:
    """Try levels ``k = min_k .. max_k`` within one time budget; stop at the first proof.

    Args:
        scene: The full problem (start and goal with one value per active joint).
        options: Levels, resolution, budget and Algorithm 1 parameters.
        grid: The full grid to slice levels from (overrides ``options.cells``), for
            example ``scene.grid(step_deg=...)``.
        progress: Called with each level's report when the level ends.
        iteration: Called with the running detector result after every iteration of
            Algorithm 1 (the same callback :meth:`Detector.run` takes).
        stop: Polled between collision-check batches; a true answer ends the ladder
            with verdict ``unknown``.

    Raises:
        QuotientError: ``max_k`` or ``min_k`` above the number of active joints, or a
            grid for other joints.
        ConfigurationError: Start or goal out of limits or in collision (full robot).
        GridTooLargeError: The first level that can block a cell does not fit in memory
            (:func:`first_level`), so no level can run; raised before any work. A later
            level that does not fit ends the ladder with ``unknown`` instead (the levels
            below it ran, and did not prove infeasibility).
    """
    return ladder_problem(scene.robot, scene.obstacles, _validated_grid(scene, options, grid), scene.start,
                          scene.goal, options, progress=progress, iteration=iteration, stop=stop)


def project_cells(flat: np.ndarray, grid: Grid, k: int) -> np.ndarray:
    """Flat cell indices of ``grid`` onto flat indices of :func:`sub_grid` ``(grid, k)``."""
    flat = np.asarray(flat, dtype=np.int64)
    if flat.size == 0:
        return flat
    idx = np.unravel_index(flat, grid.shape)
    return np.ravel_multi_index(idx[:k], grid.shape[:k]).astype(np.int64)


def ladder_problem(robot: Robot, obstacles: Sequence[Obstacle], full_grid: Grid, start: np.ndarray, goal: np.ndarray,
                   options: LadderOptions = LadderOptions(), *,
                   states: dict[int, np.ndarray] | None = None,
                   hints: Callable[[], np.ndarray] | None = None,
                   progress: Callable[[LevelReport], None] | None = None,
                   iteration: Callable[[Result], None] | None = None,
                   stop: Callable[[], bool] | None = None,
                   checker: LinkwiseChecker | None = None) -> LadderResult:
    """:func:`ladder` on a robot, obstacles and full grid (the OMPL planner and the race use it).

    Args:
        checker: A link-wise checker of the full robot and ``obstacles`` for the
            start/goal check (default: a new one); each level builds its sub-chain's own.
        states: Level bitmaps kept between calls with the same robot, obstacles and
            grid (``k -> uint8 array``), filled in and reused: what a level learned
            about its cells (blocked or free for links ``1..k``) holds for every
            query. Clear it when the obstacles change.
        hints: Returns flat cells of ``full_grid`` where some check (RRT-Connect's)
            found a collision; each level checks the projected cell's centre next.
        Others: as :func:`ladder` (which also lists what it raises).
    """
    t0 = time.perf_counter()
    max_k = _checked_levels(robot, full_grid, options)
    first_level(robot, obstacles, full_grid, options, states)  # refuse up front when no level can run
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if checker is None:
        checker = LinkwiseChecker(robot, obstacles, options.detector.threads)
    check_ends(checker, full_grid, start, goal)
    run = _Ladder(robot, obstacles, full_grid, start, goal, options, {} if states is None else states, hints,
                  progress, iteration, stop, t0)
    return run.climb(max_k)


def _checked_levels(robot: Robot, full_grid: Grid, options: LadderOptions) -> int:
    """The highest level to try, after checking the levels and the grid against the robot."""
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


class _LevelDetector(Detector):
    """The detector of a level ``k < n``: start and goal joined there prove nothing about
    the full robot, so it builds no witness path (a search over the whole level bitmap,
    seconds on a 6-D level that no deadline can interrupt), nor the mask of free cells
    that search would take (2 GB on a 36^6 level)."""

    BUILDS_WITNESS = False

    def witness(self, res: Result, free: np.ndarray | None = None, *,
                should_stop: Callable[[], bool] | None = None) -> None:
        """No witness: see the class docstring."""


def first_level(robot: Robot, obstacles: Sequence[Obstacle], full_grid: Grid, options: LadderOptions,
                states: dict[int, np.ndarray] | None = None) -> int | None:
    """The first level the ladder would run (not skipped, :func:`can_collide`), after
    checking that its bitmap fits; ``None`` when every level up to ``max_k`` is skipped.

    Raises:
        GridTooLargeError: That level's bitmap does not fit in memory (and none is kept
            in ``states``): no level can run at all, so the request is refused up front.
        QuotientError: Levels or grid do not match the robot.
    """
    max_k = _checked_levels(robot, full_grid, options)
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


@dataclass
class _Level:
    """One level being set up: its sub-chain, grid and bitmap state."""

    k: int
    tk: float  # time.perf_counter() at the level's start
    sub: Robot
    grid: Grid
    state: np.ndarray | None = None
    fresh: bool = False  # the state was created for this call
    seeded: int = 0

    @property
    def dims(self) -> str:
        return "x".join(map(str, self.grid.shape))

    def report(self, verdict: str, reason: str, checks: int = 0, result: Result | None = None, *,
               seeded: bool = True) -> LevelReport:
        """The level's report; ``seeded=False`` reports no seeded cells (a level that never ran)."""
        return LevelReport(self.k, self.grid, verdict, reason, time.perf_counter() - self.tk, checks,
                           self.seeded if seeded else 0, result)


@dataclass
class _Ladder:
    """One call of :func:`ladder_problem`: levels ``min_k..max_k`` within one budget."""

    robot: Robot
    obstacles: Sequence[Obstacle]
    full_grid: Grid
    start: np.ndarray
    goal: np.ndarray
    options: LadderOptions
    states: dict[int, np.ndarray]
    hints: Callable[[], np.ndarray] | None
    progress: Callable[[LevelReport], None] | None
    iteration: Callable[[Result], None] | None
    stop: Callable[[], bool] | None
    t0: float
    levels: list[LevelReport] = field(default_factory=list)
    prev_state: np.ndarray | None = None  # the state of the last level that ran
    too_large: Grid | None = None  # the grid of the first level that does not fit in memory, if any

    @property
    def n(self) -> int:
        return self.robot.ndim

    def left(self) -> float:
        """What is left of the budget (s)."""
        return self.options.timeout - (time.perf_counter() - self.t0)

    def climb(self, max_k: int) -> LadderResult:
        """Levels ``min_k..max_k`` in order, up to the first that decides.

        The levels that fit in memory are known before the first one runs
        (:func:`highest_fitting_level`): when level ``top + 1`` does not fit, the ladder
        can at best prove infeasibility, and it stops as soon as level ``top`` is done
        instead of climbing on to find out.
        """
        top, too_large = highest_fitting_level(self.full_grid, self.options.min_k, max_k, self.states)
        self.too_large = None if too_large is None else sub_grid(self.full_grid, top + 1)
        if too_large is not None:
            log.info("ladder: level %d does not fit in memory, so levels up to %d can run and only prove "
                     "infeasibility: %s", top + 1, top, too_large)
        for k in range(self.options.min_k, top + 1):
            done = self.level(k)
            if done is not None:
                return done
        if too_large is not None:
            lv = _Level(top + 1, time.perf_counter(), reduce_robot(self.robot, top + 1),
                        sub_grid(self.full_grid, top + 1))
            self.report(lv.report(TOO_LARGE, str(too_large), seeded=False))
            return self.finish(Verdict.UNKNOWN, f"level {top + 1} ({lv.dims} cells) does not fit in memory "
                               f"({_gb(lv.grid)})" + _not_proven_suffix(self.levels))
        return self.finish(Verdict.UNKNOWN, f"no level up to k = {max_k} proved infeasibility"
                           + ("" if max_k == self.n else f" (levels above {max_k} were not tried)"))

    def finish(self, verdict: Verdict, reason: str, proved_at: int | None = None) -> LadderResult:
        res = LadderResult(verdict, reason, proved_at, self.levels, time.perf_counter() - self.t0, self.n)
        log.info("ladder: %s after %.3f s: %s", verdict, res.time_s, reason)
        return res

    def stopped(self, reason: str) -> LadderResult:
        """``unknown``, for ``reason``, naming the levels that did not prove it (and the
        first level that would not have fitted in memory, when one would not)."""
        tail = ""
        if self.too_large is not None:
            tail = (f"; level {self.too_large.ndim} would not fit in memory ({_gb(self.too_large)}), "
                    "so the ladder could only have proved infeasibility")
        return self.finish(Verdict.UNKNOWN, reason + _not_proven_suffix(self.levels) + tail)

    def report(self, report: LevelReport) -> None:
        _report(self.levels, report, self.progress)

    def level(self, k: int) -> LadderResult | None:
        """Set up, seed and run level ``k``; the ladder's result when it ends here, else ``None``."""
        tk = time.perf_counter()
        if self.options.timeout - (tk - self.t0) <= 0:
            return self.stopped(f"time budget of {self.options.timeout:g} s ran out before level {k}")
        if self.stop is not None and self.stop():
            return self.stopped(f"stopped before level {k}")
        sub = reduce_robot(self.robot, k)
        lv = _Level(k, tk, sub, sub_grid(self.full_grid, k))
        if self.options.skip_untouched and not can_collide(sub, self.obstacles):
            self.report(lv.report(SKIPPED, f"links 1..{k} cannot touch any obstacle and have no "
                                  "self-collision pair, so no cell can be blocked"))
            return None
        if not self.level_state(lv):  # checks the memory and allocates (lazily: no pages touched yet)
            return self.stopped(f"level {k} ({lv.dims} cells) does not fit in memory")
        setup = lv.grid.size * LEVEL_SETUP_NS_PER_CELL * 1e-9
        if setup > self.left():
            self.report(lv.report(Verdict.UNKNOWN, f"not started: setting it up takes about {setup:.1f} s, "
                                  f"more than the {max(self.left(), 0.0):.2f} s left of the budget", seeded=False))
            return self.stopped(f"time budget of {self.options.timeout:g} s would run out while setting up "
                                f"level {k} ({lv.dims} cells)")
        self.seed(lv)
        return self.run_level(lv)

    def level_state(self, lv: _Level) -> bool:
        """Set ``lv.state`` (kept from an earlier call, or a new one); ``False`` (and a
        ``too_large`` report) when a new one does not fit in memory."""
        state = self.states.get(lv.k)
        if state is not None and state.shape == lv.grid.shape:
            lv.state, lv.fresh = state, False
            return True
        try:
            lv.grid.check_fits(LEVEL_BYTES_PER_CELL, what=f"level {lv.k} bitmap")
        except GridTooLargeError as exc:
            self.report(lv.report(TOO_LARGE, str(exc)))
            return False
        lv.state = self.states[lv.k] = np.zeros(lv.grid.shape, dtype=np.uint8)
        lv.fresh = True
        return True

    def seed(self, lv: _Level) -> None:
        """Block the cells the previous level's blocked cells imply (``lv.seeded`` counts them).

        The new axes are trailing: every ``(c_1..c_j, *)`` of a cell blocked at level
        ``j`` is blocked here too (the same pair collides at the same first ``j``
        coordinates), and none of them can be FREE at this level, so the write never
        overwrites knowledge.
        """
        if self.prev_state is None or not self.options.reuse:
            return
        assert lv.state is not None  # set by level_state(), which runs before seed()
        blocked = self.prev_state == BLOCKED
        boxes = lv.state.reshape(blocked.shape + (-1,))
        if lv.fresh:  # nothing blocked yet: no pass over the whole level to count
            boxes[blocked] = BLOCKED
            lv.seeded = int(np.count_nonzero(blocked)) * boxes.shape[-1]
        else:
            before = int(np.count_nonzero(lv.state == BLOCKED))
            boxes[blocked] = BLOCKED
            lv.seeded = int(np.count_nonzero(lv.state == BLOCKED)) - before

    def detector(self, lv: _Level) -> Detector:
        """The level's detector on its seeded state (its budget is given to :meth:`Detector.run`).

        Raises:
            GridTooLargeError: The detector's structures do not fit in memory.
        """
        k, hints = lv.k, self.hints
        checker = LinkwiseChecker(lv.sub, self.obstacles, self.options.detector.threads)
        level_hints = None if hints is None else (lambda: project_cells(hints(), self.full_grid, k))
        cls = Detector if k == self.n else _LevelDetector
        return cls(checker, lv.grid, self.start[:k], self.goal[:k], self.options.detector, state=lv.state,
                   hints=level_hints)

    def run_level(self, lv: _Level) -> LadderResult | None:
        """Build the level's detector, run it on what is left of the budget, report."""
        try:
            det = self.detector(lv)
        except GridTooLargeError as exc:
            self.report(lv.report(TOO_LARGE, str(exc), seeded=False))
            return self.stopped(f"level {lv.k} ({lv.dims} cells) does not fit in memory")
        # the level's setup (seeding, the detector's pass over a seeded state) counts
        # against the budget too
        left = self.left()
        timeout = self.options.timeout
        if left <= 0:
            self.report(lv.report(Verdict.UNKNOWN, f"time budget of {timeout:g} s ran out while setting up this level"))
            return self.stopped(f"time budget of {timeout:g} s ran out at level {lv.k}")
        result = det.run(progress=self.iteration, stop=self.stop, timeout=left)
        self.prev_state = lv.state  # its blocked cells seed the next level, once that level fits
        return self.level_done(lv, result, det)

    def level_done(self, lv: _Level, result: Result, det: Detector | None = None) -> LadderResult | None:
        """Report the level's result; the ladder's result when it decides, else ``None``.

        At ``k = n`` a ``feasible`` detector result stands only with a witness path that is
        collision-free every half cell (``det.witness_note`` says why there is none);
        without one the ladder answers ``unknown``.
        """
        k, n = lv.k, self.n
        verdict: Verdict | LevelVerdict = result.verdict
        reason = result.reason
        if verdict == Verdict.FEASIBLE and k < n:
            verdict = NOT_PROVEN
            reason = f"joints 1..{k}: {reason}; that proves nothing about the full robot"
        elif verdict == Verdict.FEASIBLE and not (result.path is not None and result.path_verified):
            # a grid path is not a motion: without a verified witness the ladder does not say feasible
            verdict = Verdict.UNKNOWN
            why = getattr(det, "witness_note", "") or "no witness path was verified"
            reason = f"{reason}, but {why}"
        self.report(lv.report(verdict, reason, result.collision_checks, result))
        if verdict == Verdict.INFEASIBLE:
            return self.finish(Verdict.INFEASIBLE, f"joints 1..{k} alone cannot join start and goal ({lv.dims} "
                               f"cells): the {n}-joint problem is infeasible at this resolution", k)
        if verdict == Verdict.FEASIBLE:
            return self.finish(Verdict.FEASIBLE, f"the full {lv.dims} grid: {reason}; its witness path is "
                               "collision-free every half cell")
        if verdict == Verdict.UNKNOWN and k == n and result.verdict == Verdict.FEASIBLE:
            return self.finish(Verdict.UNKNOWN, f"the full {lv.dims} grid: {reason}; a grid path is not a "
                               "verified motion, so the answer is unknown")
        if verdict == Verdict.UNKNOWN:
            return self.stopped(f"level {k}: {reason}")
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


def _gb(grid: Grid) -> str:
    """``"its bitmap needs about 313.46 GB, 21.95 GB is available"``: a level's memory."""
    return (f"its bitmap needs about {grid.memory_bytes(LEVEL_BYTES_PER_CELL) / 1e9:.2f} GB, "
            f"{available_memory_bytes() / 1e9:.2f} GB is available")


def _not_proven_suffix(levels: list[LevelReport]) -> str:
    done = [lv.k for lv in levels if lv.verdict in (NOT_PROVEN, SKIPPED)]
    return f"; levels {', '.join(map(str, done))} did not prove infeasibility" if done else ""


def _report(levels: list[LevelReport], report: LevelReport, progress: Callable[[LevelReport], None] | None) -> None:
    levels.append(report)
    log.info("level %d (%s cells): %s in %.3f s, %d checks, %d cells seeded: %s",
             report.k, "x".join(map(str, report.grid.shape)), report.verdict, report.time_s, report.checks,
             report.seeded_cells, report.reason)
    if progress is not None:
        progress(report)
