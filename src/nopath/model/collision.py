"""Link-wise collision checking in batches, in C++ (paper, Algorithm 2 ``CollisionCheck``).

The robot's collision pairs are split into *groups*. A group holds the pairs whose
result depends on the same set of active joints: every geometry of a link against
every obstacle (its axes are the link's ancestors among the active joints), or a
self-collision pair (its axes are the joints between the two links). Groups are
ordered by how few axes they depend on, so for a serial arm group ``j`` is link ``j``.

:meth:`LinkwiseChecker.first_hits` checks a batch of configurations group by group,
each group with Pinocchio's ``computeCollisionsInParallel`` on its own small
``GeometryPool``: configurations that hit a group leave the batch, the rest go on to
the next group. The result is, for each configuration, the first group it hits (or
``-1`` when free), and Python never loops over pairs or configurations.

A group of a robot's links against :data:`BROADPHASE_MIN_PAIRS` or more obstacle
pairs is checked through Pinocchio's broad phase (a dynamic AABB tree,
``BroadPhaseManagerPool``) instead: only pairs whose bounding boxes overlap reach
the exact test, which makes a Kinova's forearm-and-hand group against a shelf about
6x cheaper (``tests/test_collision.py`` checks that both give the same answers).
Self-collision groups stay on the plain pool, where the links' boxes overlap anyway.

**Threads and memory.** Every pool holds one copy of its geometry per thread (the
meshes' BVH trees: about 240 MB per thread on the Kinova scenes, 12 MB on the UR5's
and 4 MB on the Panda's). The thread count is therefore capped at the cores this
process may use (:func:`default_threads`; more threads only add memory), and then at
what fits in :data:`POOL_MEMORY_SHARE` of the available memory by
:func:`pool_bytes_per_thread`; either cap is logged as a warning. The pools are built
before any bitmap, so the bitmap's memory check (:meth:`~nopath.cspace.grid.Grid.check_fits`)
sees what they took.

**Remembered answers** (:meth:`LinkwiseChecker.first_hits_cells`) are kept for the
:data:`MEMO_GRIDS` grids used last (least recently used first out): a quotient ladder
or an oracle that goes through many grids keeps a bounded amount.
"""

from __future__ import annotations

import logging
import os
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.cspace.bitmap import lazy_zeros
from nopath.cspace.grid import Grid, available_memory_bytes
from nopath.model.obstacles import Obstacle
from nopath.model.robot import FloatArray, Robot

__all__ = ["BROADPHASE_MIN_PAIRS", "MEMO_GRIDS", "MEMO_MAX_ENTRIES", "PAIR_POOL_MAX_BYTES", "POOL_MEMORY_SHARE",
           "POOL_OVERHEAD_BYTES",
           "CheckGroup", "LinkwiseChecker", "default_threads", "pool_bytes_per_thread"]

log = logging.getLogger(__name__)

_PARALLEL_MIN_BATCH = 256

#: Obstacle groups with at least this many pairs use the broad phase.
BROADPHASE_MIN_PAIRS = 4
#: Largest table of remembered group answers (:meth:`LinkwiseChecker.first_hits_cells`).
MEMO_MAX_ENTRIES = 1 << 26
#: Grids whose tables of remembered answers are kept (least recently used first out).
MEMO_GRIDS = 8
#: The collision pools may take at most this share of the available memory.
POOL_MEMORY_SHARE = 0.5
#: :meth:`LinkwiseChecker.pairs_hits_q` copies the robot's geometry into one more pool
#: only when the pools take at most this much per thread (bytes): a Panda's or a UR5's
#: meshes (4-13 MB), not a Kinova's (240 MB).
PAIR_POOL_MAX_BYTES = 64 * 1024 * 1024
#: Memory of one pool per thread beyond its geometry (Pinocchio's data; bytes). Measured:
#: 0.2-0.3 MB per pool and thread on the UR5 and the Panda (RSS, 8 threads against 1).
POOL_OVERHEAD_BYTES = 512 * 1024
_MEMO_FREE, _MEMO_HIT = np.uint8(1), np.uint8(2)

IntArray = npt.NDArray[np.int64]
#: A group's table of remembered answers: its axes, the strides of its key over those
#: axes' cell indices, and one byte per key (0 unknown, 1 free, 2 hit).
_Memo = tuple[IntArray, IntArray, npt.NDArray[np.uint8]]


def default_threads() -> int:
    """Threads for batch collision checks: every core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def _geometry_bytes(geometry: Any) -> int:
    """Memory (bytes) of one coal geometry: a mesh's ``memUsage`` (vertices, triangles and
    BVH), a primitive's few hundred bytes."""
    usage = getattr(geometry, "memUsage", None)
    return int(usage(False)) if usage is not None else 512


def pool_bytes_per_thread(robot: Robot, obstacles: Sequence[Obstacle], groups: Sequence[CheckGroup]) -> int:
    """Estimated memory (bytes) that one more thread adds to the pools of ``groups``.

    Each pool copies, per thread, the geometry of its pairs (:func:`_geometry_bytes`),
    plus :data:`POOL_OVERHEAD_BYTES`. Measured against the resident memory of pools with
    8 threads and 1: Kinova (S4) 257 MB per thread, estimate 243 MB; UR5 (S7) 15 MB,
    estimate 21 MB; Panda (S8) 8 MB, estimate 13 MB; planar S2 0.3 MB, estimate 2 MB.
    """
    geoms = robot.geometry.geometryObjects
    obstacle_bytes: dict[int, int] = {}  # a mesh obstacle's geometry is loaded from its file: once
    total = 0
    for group in groups:
        used = {("r", a) for a, _ in group.pairs} | {("r" if group.kind == "self" else "o", b) for _, b in group.pairs}
        for kind, i in used:
            if kind == "r":
                total += _geometry_bytes(geoms[i].geometry)
            else:
                if i not in obstacle_bytes:
                    obstacle_bytes[i] = _geometry_bytes(obstacles[i].collision_geometry())
                total += obstacle_bytes[i]
        total += POOL_OVERHEAD_BYTES
    return total


@dataclass(frozen=True)
class CheckGroup:
    """Collision pairs whose outcome depends on the same active axes.

    Attributes:
        label: What the group checks, e.g. ``"link3 vs obstacles"``.
        axes: Active axes (sorted) that determine the outcome. When a configuration
            collides in this group, every cell that shares its values on these axes
            collides too (Algorithm 3, SpeedUp).
        kind: ``"obstacle"``, ``"self"`` or ``"axis"`` (the rotation-axis rule).
        pairs: ``(robot geometry, obstacle index)`` or ``(geometry, geometry)`` pairs.
    """

    label: str
    axes: tuple[int, ...]
    kind: str
    pairs: tuple[tuple[int, int], ...]


class LinkwiseChecker:
    """Finds, for each configuration, the first collision group it hits.

    Args:
        robot: The robot, with its active joints.
        obstacles: The obstacles of the scene.
        threads: Threads for the C++ batch checks (default: all cores). More than the
            cores, or more than fit in memory, are capped with a logged warning (see the
            module docstring); :attr:`threads` is the count used.
    """

    def __init__(self, robot: Robot, obstacles: Sequence[Obstacle], threads: int | None = None):
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.static_pairs: tuple[tuple[int, int], ...] = ()
        self.groups: list[CheckGroup] = self._make_groups()
        #: Estimated memory of the pools per thread (bytes; :func:`pool_bytes_per_thread`).
        self.pool_bytes_per_thread = pool_bytes_per_thread(robot, self.obstacles, self.groups)
        self.threads = self._capped_threads(threads)
        self._pools: list[Any] = [self._make_pool(g) for g in self.groups]
        self._single: tuple[Any, Any, Any] | None = None  # is_free's geometry model, data, geometry data
        self._single_ids: dict[tuple[str, int], int] = {}
        self._pairs_pool: Any = None  # pairs_hits_q's pool; False: too big to copy
        # per grid, least recently used first: remembered group answers (at most MEMO_GRIDS grids)
        self._memos: OrderedDict[tuple[Any, ...], list[_Memo | None]] = OrderedDict()
        self.checks = 0  # configurations checked so far

    def _capped_threads(self, requested: int | None) -> int:
        """``requested`` (default: every core), capped at the cores and at what the pools' memory allows."""
        cores = default_threads()
        threads = cores if requested is None else int(requested)
        if threads < 1:
            raise ValueError(f"threads must be at least 1, got {requested!r}")
        if threads > cores:
            log.warning("threads=%d is more than the %d cores this process may use: using %d "
                        "(each thread holds its own copy of the collision pools)", threads, cores, cores)
            threads = cores
        per_thread = max(self.pool_bytes_per_thread, 1)
        fit = max(1, int(POOL_MEMORY_SHARE * available_memory_bytes() // per_thread))
        if threads > fit:
            log.warning("the collision pools of '%s' take about %.0f MB per thread: using %d thread(s), "
                        "not %d, to stay within %.0f%% of the available memory", self.robot.name,
                        per_thread / 1e6, fit, threads, 100 * POOL_MEMORY_SHARE)
            threads = fit
        return threads

    # -- construction -----------------------------------------------------------------------
    def _make_groups(self) -> list[CheckGroup]:
        """The check groups (see the module docstring), fewest axes first; sets :attr:`static_pairs`."""
        robot = self.robot
        geoms = robot.geometry.geometryObjects
        by_axes: dict[tuple[frozenset[int], str], list[tuple[int, int]]] = {}
        static: list[tuple[int, int]] = []
        for g in range(len(geoms)):
            axes = robot.geometry_axes(g)
            kind = "axis" if g in robot.axis_markers else "obstacle"
            for o in range(len(self.obstacles)):
                if not axes:
                    static.append((g, o))
                    continue
                by_axes.setdefault((axes, kind), []).append((g, o))
        for a, b in robot.self_pairs:
            by_axes.setdefault((robot.pair_axes(a, b), "self"), []).append((a, b))
        if static:
            log.debug("%d static robot/obstacle pairs are not checked (no active joint moves them)", len(static))
        self.static_pairs = tuple(static)

        def key(item: tuple[tuple[frozenset[int], str], list[tuple[int, int]]]) -> tuple[int, tuple[int, ...], int]:
            (axes, kind), _ = item
            return (len(axes), tuple(sorted(axes)), {"axis": 0, "obstacle": 1, "self": 2}[kind])

        groups = []
        for (axes, kind), pairs in sorted(by_axes.items(), key=key):
            if kind == "self":
                names = sorted({geoms[i].name for p in pairs for i in p})
                label = "self: " + ", ".join(names)
            else:
                names = sorted({geoms[g].name for g, _ in pairs})
                label = ", ".join(names) + (" (rotation axis)" if kind == "axis" else "") + " vs obstacles"
            groups.append(CheckGroup(label, tuple(sorted(axes)), kind, tuple(pairs)))
        return groups

    def _make_pool(self, group: CheckGroup, broadphase: bool | None = None) -> Any:
        """The C++ batch checker of one group: a ``GeometryPool``, or a broad-phase pool
        (``broadphase=None``: for obstacle groups of :data:`BROADPHASE_MIN_PAIRS` pairs or more)."""
        robot = self.robot
        gm = pin.GeometryModel()
        index: dict[tuple[str, int], int] = {}

        def add_robot(g: int) -> int:
            if ("r", g) not in index:
                index[("r", g)] = gm.addGeometryObject(pin.GeometryObject(robot.geometry.geometryObjects[g]))
            return index[("r", g)]

        def add_obstacle(o: int) -> int:
            if ("o", o) not in index:
                index[("o", o)] = gm.addGeometryObject(self.obstacles[o].geometry_object())
            return index[("o", o)]

        for a, b in group.pairs:
            if group.kind == "self":
                ia, ib = add_robot(a), add_robot(b)
            else:
                ia, ib = add_robot(a), add_obstacle(b)
            gm.addCollisionPair(pin.CollisionPair(ia, ib))
        if broadphase is None:
            broadphase = group.kind == "obstacle" and len(group.pairs) >= BROADPHASE_MIN_PAIRS
        if broadphase:
            return pin.BroadPhaseManagerPool_DynamicAABBTreeCollisionManager(robot.model, gm, self.threads)
        return pin.GeometryPool(robot.model, gm, self.threads)

    # -- queries ----------------------------------------------------------------------------
    def first_hits(self, configs: npt.ArrayLike) -> IntArray:
        """First group each configuration collides with.

        Args:
            configs: ``(m, n)`` configurations (rad / m, active-joint order).

        Returns:
            ``(m,)`` int array: the index in :attr:`groups` of the first group in
            collision, or ``-1`` for a collision-free configuration.
        """
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        if configs.shape[0] == 0:
            return np.full(0, -1, dtype=np.int64)
        self.checks += configs.shape[0]
        return self._first_hits(self.robot.to_q(configs), range(len(self._pools)))

    def first_hits_cells(self, grid: Grid, cells: npt.ArrayLike, groups: Sequence[int] | None = None) -> IntArray:
        """:meth:`first_hits` at the centres of grid cells, remembering each group's answers.

        A group's answer depends only on the cell's indices on the group's axes (the
        premise of SpeedUp, Algorithm 3), so it is kept in a table over those indices:
        a Kinova's first links are checked once per cell of their first joints, not once
        per cell, and only the groups that depend on every joint are checked per cell.
        Tables are kept per grid, for groups whose table has at most
        :data:`MEMO_MAX_ENTRIES` entries (one byte each, mapped lazily), and for the
        :data:`MEMO_GRIDS` grids used last (an evicted grid's answers are checked afresh).

        Args:
            grid: The grid the cells belong to.
            cells: ``(m, n)`` int cell indices.
            groups: Check only these groups (indices into :attr:`groups`, in order);
                default: all.

        Returns:
            ``(m,)`` int array, as :meth:`first_hits` returns for the cell centres
            (restricted to ``groups`` when given).
        """
        cells = np.atleast_2d(np.asarray(cells, dtype=np.int64))
        if cells.ndim != 2 or cells.shape[1] != grid.ndim:
            raise ValueError(f"cells must be an (m, {grid.ndim}) array of cell indices, got shape {cells.shape}")
        if cells.size and (cells.min() < 0 or np.any(cells.max(axis=0) >= np.asarray(grid.shape))):
            raise ValueError(f"cell indices must lie within the grid {'x'.join(map(str, grid.shape))}")
        if groups is not None and any(not 0 <= g < len(self.groups) for g in groups):
            raise ValueError(f"groups must be indices 0..{len(self.groups) - 1}, got {list(groups)}")
        if cells.shape[0] == 0:
            return np.full(0, -1, dtype=np.int64)
        self.checks += cells.shape[0]
        return self._first_hits(self.robot.to_q(grid.centres(cells)),
                                range(len(self._pools)) if groups is None else groups, cells, self._memos_for(grid))

    def _first_hits(self, q: FloatArray, order: Iterable[int], cells: IntArray | None = None,
                    memos: list[_Memo | None] | None = None) -> IntArray:
        """The first group of ``order`` that each configuration (a column of ``q``) hits;
        configurations leave the batch at their first hit. With ``cells`` and ``memos``,
        groups that have a table answer from it (see :meth:`first_hits_cells`)."""
        m = q.shape[1]
        out = np.full(m, -1, dtype=np.int64)
        remaining = np.arange(m)
        for gi in order:
            if remaining.size == 0:
                break
            pool, memo = self._pools[gi], None if memos is None else memos[gi]
            if memo is None or cells is None:
                hit = self._run(pool, q if remaining.size == m else q[:, remaining])
            else:
                axes, strides, table = memo
                key = cells[remaining][:, axes] @ strides
                answer = table[key]
                todo = np.flatnonzero(answer == 0)
                if todo.size:
                    new_keys, first = np.unique(key[todo], return_index=True)
                    rows = remaining[todo[first]]
                    table[new_keys] = np.where(self._run(pool, q[:, rows]), _MEMO_HIT, _MEMO_FREE)
                    answer = table[key]
                hit = answer == _MEMO_HIT
            out[remaining[hit]] = gi
            remaining = remaining[~hit]
        return out

    def _run(self, pool: Any, q: FloatArray) -> npt.NDArray[np.bool_]:
        """One group's C++ batch check of the Pinocchio configurations ``q`` (columns): hit mask."""
        q = np.asfortranarray(q)
        # A parallel region costs tens of microseconds, and far more when another
        # process holds a core: small batches run on one thread.
        threads = self.threads if q.shape[1] >= _PARALLEL_MIN_BATCH else 1
        return np.asarray(pin.computeCollisionsInParallel(threads, pool, q, True), dtype=bool)

    def _memos_for(self, grid: Grid) -> list[_Memo | None]:
        """Per group: ``(axes, strides, table)`` over the grid's cells on the group's axes,
        or ``None`` for a group that depends on every joint (or whose table is too big)."""
        key = (tuple(map(float, grid.lower)), tuple(map(float, grid.upper)), tuple(map(int, grid.cells)))
        if key in self._memos:
            self._memos.move_to_end(key)
        else:
            memos: list[_Memo | None] = []
            for group in self.groups:
                axes = np.array(group.axes, dtype=np.int64)
                size = int(np.prod([grid.shape[a] for a in group.axes])) if group.axes else 1
                if len(group.axes) >= grid.ndim or size > MEMO_MAX_ENTRIES:
                    memos.append(None)
                    continue
                strides = np.ones(len(axes), dtype=np.int64)
                for i in range(len(axes) - 2, -1, -1):
                    strides[i] = strides[i + 1] * grid.shape[axes[i + 1]]
                memos.append((axes, strides, lazy_zeros(size, np.uint8)))
            self._memos[key] = memos
            while len(self._memos) > MEMO_GRIDS:
                self._memos.popitem(last=False)
        return self._memos[key]

    def is_free(self, config: npt.ArrayLike) -> bool:
        """Whether one configuration is collision-free: one serial C++ call over every pair.

        For callers that check one state at a time (OMPL's validity checker); batches
        should use :meth:`first_hits`.
        """
        gm, data, gdata = self._single_model()
        self.checks += 1
        q = self.robot.to_q(np.asarray(config, dtype=float)[None])[:, 0]
        return not bool(pin.computeCollisions(self.robot.model, data, gm, gdata, q, True))

    def collision_pairs(self) -> tuple[tuple[str, int, int], ...]:
        """Every pair the checker tests, in a fixed order (the ``pairs`` of
        :meth:`pairs_collide`): ``("obstacle", robot geometry, obstacle index)`` or
        ``("self", robot geometry, robot geometry)``, group by group."""
        return tuple(("self" if g.kind == "self" else "obstacle", a, b) for g in self.groups for a, b in g.pairs)

    def pairs_collide(self, config: npt.ArrayLike, pairs: Iterable[int]) -> bool:
        """Whether one configuration collides in any of the given pairs (exact geometry).

        Args:
            config: ``(n,)`` configuration (rad / m, active-joint order).
            pairs: Indices into :meth:`collision_pairs`.

        With every pair, this is ``not is_free(config)``; a caller that knows the other
        pairs are free (a conservative cover, :mod:`nopath.planning.sphere_cover`) checks
        only the rest.
        """
        return self.pairs_collide_q(self.robot.to_q(np.asarray(config, dtype=float)[None])[:, 0], pairs)

    def pairs_collide_q(self, q: FloatArray, pairs: Iterable[int]) -> bool:
        """:meth:`pairs_collide` of one Pinocchio configuration ``q`` (``(nq,)``)."""
        gm, data, gdata = self._single_model()
        self.checks += 1
        pin.updateGeometryPlacements(self.robot.model, data, gm, gdata, q)
        for k in pairs:
            if pin.computeCollision(gm, gdata, int(k)):
                return True
        return False

    def pairs_hits_q(self, q: FloatArray, pairs: Iterable[int]) -> npt.NDArray[np.bool_]:
        """Whether each Pinocchio configuration (a column of ``q``, ``(nq, m)``) collides in any
        of ``pairs`` (indices into :meth:`collision_pairs`; exact geometry).

        One C++ batch call on a one-thread pool of every pair with only ``pairs`` active,
        when that pool's geometry takes at most :data:`PAIR_POOL_MAX_BYTES` (it is a copy);
        otherwise :meth:`pairs_collide_q` per configuration.
        """
        pairs = [int(k) for k in pairs]
        pool = self._pair_pool()
        if pool is None:
            return np.array([self.pairs_collide_q(q[:, i], pairs) for i in range(q.shape[1])], dtype=bool)
        self.checks += q.shape[1]
        gdata = pool.getGeometryData(0)
        gdata.deactivateAllCollisionPairs()
        for k in pairs:
            gdata.activateCollisionPair(k)
        return np.asarray(pin.computeCollisionsInParallel(1, pool, np.asfortranarray(q), True), dtype=bool)

    def _pair_pool(self) -> Any:
        """The one-thread pool of :meth:`pairs_hits_q` (built on first use), or ``None`` when too big."""
        if self._pairs_pool is None:
            if self.pool_bytes_per_thread > PAIR_POOL_MAX_BYTES:
                self._pairs_pool = False
            else:
                gm, _, _ = self._single_model()
                self._pairs_pool = pin.GeometryPool(self.robot.model, gm, 1)
        return self._pairs_pool or None

    def _single_model(self) -> tuple[Any, Any, Any]:
        """The serial checker's geometry model (pairs in :meth:`collision_pairs` order), its
        model data and geometry data, built on first use."""
        if self._single is None:
            gm = pin.GeometryModel()
            for group in self.groups:
                for a, b in group.pairs:
                    ia = self._single_index(gm, "r", a)
                    ib = self._single_index(gm, "r" if group.kind == "self" else "o", b)
                    gm.addCollisionPair(pin.CollisionPair(ia, ib))
            self._single = (gm, self.robot.model.createData(), pin.GeometryData(gm))
        return self._single

    def _single_index(self, gm: pin.GeometryModel, kind: str, i: int) -> int:
        """Index in ``gm`` of robot geometry (``kind == "r"``) or obstacle ``i``, added on first use."""
        key = (kind, i)
        if key not in self._single_ids:
            obj = (pin.GeometryObject(self.robot.geometry.geometryObjects[i]) if kind == "r"
                   else self.obstacles[i].geometry_object())
            self._single_ids[key] = int(gm.addGeometryObject(obj))
        return self._single_ids[key]

    def in_collision(self, configs: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """``(m,)`` bool: whether each configuration collides (with obstacles or itself)."""
        return self.first_hits(configs) >= 0

    def describe(self, group: int) -> str:
        """Human-readable name of a group."""
        return self.groups[group].label
