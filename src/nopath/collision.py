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
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pinocchio as pin

from .obstacles import Obstacle
from .robot import Robot

__all__ = ["CheckGroup", "LinkwiseChecker", "default_threads"]

log = logging.getLogger(__name__)

_PARALLEL_MIN_BATCH = 256


def default_threads() -> int:
    """Threads for batch collision checks: every core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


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
        threads: Threads for the C++ batch checks (default: all cores).
    """

    def __init__(self, robot: Robot, obstacles: Sequence[Obstacle], threads: int | None = None):
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.threads = threads or default_threads()
        self.groups: list[CheckGroup] = self._make_groups()
        self._pools = [self._make_pool(g) for g in self.groups]
        self._single = None
        self._single_ids: dict[tuple[str, int], int] = {}
        self.checks = 0  # configurations checked so far

    # -- construction -----------------------------------------------------------------------
    def _make_groups(self) -> list[CheckGroup]:
        robot = self.robot
        geoms = robot.geometry.geometryObjects
        by_axes: dict[tuple[frozenset[int], str], list[tuple[int, int]]] = {}
        static = []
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

        def key(item):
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

    def _make_pool(self, group: CheckGroup) -> pin.GeometryPool:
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
        return pin.GeometryPool(robot.model, gm, self.threads)

    # -- queries ----------------------------------------------------------------------------
    def first_hits(self, configs: np.ndarray) -> np.ndarray:
        """First group each configuration collides with.

        Args:
            configs: ``(m, n)`` configurations (rad / m, active-joint order).

        Returns:
            ``(m,)`` int array: the index in :attr:`groups` of the first group in
            collision, or ``-1`` for a collision-free configuration.
        """
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        m = configs.shape[0]
        out = np.full(m, -1, dtype=np.int64)
        if m == 0:
            return out
        self.checks += m
        q = self.robot.to_q(configs)
        remaining = np.arange(m)
        for gi, pool in enumerate(self._pools):
            if remaining.size == 0:
                break
            qs = q if remaining.size == m else np.asfortranarray(q[:, remaining])
            # A parallel region costs tens of microseconds, and far more when another
            # process holds a core: small batches run on one thread.
            threads = self.threads if remaining.size >= _PARALLEL_MIN_BATCH else 1
            hit = np.asarray(pin.computeCollisionsInParallel(threads, pool, qs, True), dtype=bool)
            out[remaining[hit]] = gi
            remaining = remaining[~hit]
        return out

    def is_free(self, config: np.ndarray) -> bool:
        """Whether one configuration is collision-free: one serial C++ call over every pair.

        For callers that check one state at a time (OMPL's validity checker); batches
        should use :meth:`first_hits`.
        """
        if self._single is None:
            gm = pin.GeometryModel()
            for group in self.groups:
                for a, b in group.pairs:
                    ia = self._single_index(gm, "r", a)
                    ib = self._single_index(gm, "r" if group.kind == "self" else "o", b)
                    gm.addCollisionPair(pin.CollisionPair(ia, ib))
            self._single = (gm, self.robot.model.createData(), pin.GeometryData(gm))
        gm, data, gdata = self._single
        self.checks += 1
        q = self.robot.to_q(np.asarray(config, dtype=float)[None])[:, 0]
        return not pin.computeCollisions(self.robot.model, data, gm, gdata, q, True)

    def _single_index(self, gm: pin.GeometryModel, kind: str, i: int) -> int:
        key = (kind, i)
        if key not in self._single_ids:
            obj = (pin.GeometryObject(self.robot.geometry.geometryObjects[i]) if kind == "r"
                   else self.obstacles[i].geometry_object())
            self._single_ids[key] = gm.addGeometryObject(obj)
        return self._single_ids[key]

    def in_collision(self, configs: np.ndarray) -> np.ndarray:
        """``(m,)`` bool: whether each configuration collides (with obstacles or itself)."""
        return self.first_hits(configs) >= 0

    def describe(self, group: int) -> str:
        """Human-readable name of a group."""
        return self.groups[group].label
