"""Adaptive refinement of a level's cells: a 2^k-tree over the bitmap's cells (issue 12, item 4).

The flood of :mod:`nopath.certify.separation` starts from one side's component of the
bitmap (projected onto the level's ``k`` joints) and meets the bitmap's blocked cells.
Each cell it meets is measured (:class:`Measure`) and is

* **certified blocked** (a wall): every configuration of it collides; the flood stops there;
* **mixed, and worth splitting**: halved along each of the ``k`` joints into ``2^k``
  children, and only the children that touch the flood's region are measured in turn;
* **mixed** at the depth limit, or where no descendant down to the smallest cells can be
  blocked (a ball's depth changes by at most the pair's motion bound across the cell):
  passable, the flood goes through it.

A node of the tree is ``(d, idx)``: depth ``d`` (0: a bitmap cell) and its index on the
grid of that depth, whose cell ``i`` of joint ``j`` spans ``[lower_j + i w_j, lower_j +
(i + 1) w_j]`` with ``w_j = step_j / 2^d`` (rad / m). Two cells touch when their closed
boxes overlap on every axis (wrap-around included), so cells of different sizes are
neighbours with full 3^k connectivity. The flood is closed: every cell that touches its
region is in the region or a wall, so no continuous path leaves the region without
entering a wall, and reaching no cell of the other side proves the separation.

Only measured nodes are stored (a dict per node; the bitmap level's own arrays stay dense,
nothing of the refined depths does). :func:`adaptive_flood` runs one pass at a depth
limit; :mod:`nopath.certify.separation` deepens it pass by pass (iterative deepening):
the measurements are kept between passes and between clearances.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from nopath.certify.distance import PairDistances
from nopath.cspace.grid import Grid

__all__ = ["BATCH_S", "MAX_NODES", "Flood", "Measure", "Node", "adaptive_flood", "dilate"]

#: A tree node: ``(depth, index on that depth's grid)``.
Node = tuple[int, tuple[int, ...]]

BoolArray = npt.NDArray[np.bool_]

#: Node classes (per clearance): passable, passable at this depth but worth splitting, blocked everywhere.
_MIXED, _SPLIT, _WALL = 0, 1, 2

#: Seconds of distance queries between two looks at the deadline (the batch of nodes is
#: sized from the last one: a Kinova cell costs about 5 ms, a planar arm's 0.1 ms).
BATCH_S = 0.2

#: Most nodes a level's tree may hold (memory bound: about 200 bytes each).
MAX_NODES = 4_000_000


class Measure:
    """Certified-blocked test of level-``k`` tree nodes, remembered per node of each pair group's
    own joints (SpeedUp: a geometry's answer depends on its joints alone).

    For each group of pairs and node it keeps four margins (m): ``a = max_p(depth_p - M_p)``
    (blocked when ``a + EPS > 0``), ``a2 = max_p(depth_p + M_p - M_p(min))`` (some descendant
    down to the smallest cells can be blocked when ``a2 + EPS > 0``), and, for a clearance
    ``EPS > 0`` only, ``b = min_p(upper_p + M_p)`` (blocked when ``b < EPS``) and ``b2 =
    min_p(upper_p - M_p + M_p(min))``; ``M_p`` is pair ``p``'s motion bound within the node,
    ``M_p(min)`` within a node of the deepest depth.

    Args:
        distances: The robot's pairs among the obstacles.
        grid: The bitmap's grid (its first ``k`` joints are the level's).
        k: The level.
        max_depth: The deepest depth a node may have.
    """

    def __init__(self, distances: PairDistances, grid: Grid, k: int, max_depth: int):
        robot = distances.robot
        self.distances, self.k, self.max_depth = distances, k, max_depth
        axes_of = [frozenset(robot.geometry_axes(g)) for g in range(len(robot.geometry.geometryObjects))]
        level = frozenset(range(k))
        groups: dict[tuple[int, ...], list[int]] = {}
        for j, pair in enumerate(distances.pairs):
            axes = axes_of[pair.a] | (axes_of[pair.b] if pair.self_pair else frozenset())
            if axes and axes <= level:
                groups.setdefault(tuple(sorted(axes)), []).append(j)
        self.groups = sorted(groups.items(), key=lambda item: (len(item[0]), item[0]))
        self.lower = np.asarray(grid.lower, dtype=float)[:k]
        self.step = np.asarray(grid.step, dtype=float)[:k]
        widths = np.zeros(robot.ndim)
        widths[:k] = self.step
        self.motion = distances.motion(0.5 * widths[None])[0]  # per pair, m, at depth 0 (exactly halved per depth)
        mid = np.array([0.5 * (j.lower + j.upper) for j in robot.joints])
        self.padding = mid[k:]  # later joints: any value (no geometry of this level depends on them)
        self._memo: list[dict[Node, npt.NDArray[np.float64]]] = [{} for _ in self.groups]
        self.classified = 0

    @property
    def pairs(self) -> int:
        """Pairs this level measures."""
        return sum(len(js) for _, js in self.groups)

    def centres(self, nodes: Sequence[Node]) -> npt.NDArray[np.float64]:
        """``(m, n)`` centre configurations (rad / m) of ``nodes``, the later joints at mid-range."""
        depth = np.array([d for d, _ in nodes], dtype=float)
        idx = np.array([i for _, i in nodes], dtype=float).reshape(len(nodes), self.k)
        level = self.lower + (idx + 0.5) * self.step * np.exp2(-depth)[:, None]
        return np.concatenate([level, np.broadcast_to(self.padding, (len(nodes), len(self.padding)))], axis=1)

    def _margins(self, gi: int, nodes: list[Node], clearance: float) -> npt.NDArray[np.float64]:
        """``(m, 4)`` margins ``a, a2, b, b2`` of group ``gi`` at ``nodes`` (projected onto its axes)."""
        axes, pair_ids = self.groups[gi]
        memo = self._memo[gi]
        keys = [(d, tuple(i[a] for a in axes)) for d, i in nodes]
        todo = sorted({key for key in keys if key not in memo or clearance > 0 and np.isnan(memo[key][2])
                       and memo[key][0] + clearance <= 0})
        if todo:
            full = [(d, tuple(i)) for d, i in self._lift(todo, axes)]
            centres = self.centres(full)
            scale = np.exp2(-np.array([d for d, _ in todo], dtype=float))[:, None]
            motion = self.motion[pair_ids][None, :] * scale  # exact: a power of two
            finest = self.motion[pair_ids][None, :] * 2.0 ** -self.max_depth
            fresh = [key not in memo for key in todo]
            rows = np.array([memo[key] if key in memo else np.full(4, np.nan) for key in todo]).reshape(len(todo), 4)
            if any(fresh):
                f = np.flatnonzero(fresh)
                depth = self.distances.depth(centres[f], pair_ids)[:, pair_ids]
                rows[f, 0] = np.max(depth - motion[f], axis=1)
                rows[f, 1] = np.max(depth + motion[f] - finest, axis=1)
                self.classified += len(f)
            if clearance > 0:  # an upper bound of the distance, where the depth does not block
                u = np.flatnonzero(np.isnan(rows[:, 2]) & (rows[:, 0] + clearance <= 0))
                if u.size:
                    upper = self.distances.clearance_upper(centres[u], pair_ids)[:, pair_ids]
                    rows[u, 2] = np.min(upper + motion[u], axis=1)
                    rows[u, 3] = np.min(upper - motion[u] + finest, axis=1)
            for key, row in zip(todo, rows):
                memo[key] = row
        return np.array([memo[key] for key in keys]).reshape(len(nodes), 4)

    def _lift(self, keys: list[Node], axes: tuple[int, ...]) -> list[Node]:
        """Nodes of the level with these group-axis indices (the other level joints at index 0,
        which the group does not depend on)."""
        out = []
        for d, sub in keys:
            idx = [0] * self.k
            for a, i in zip(axes, sub):
                idx[a] = i
            out.append((d, tuple(idx)))
        return out

    def classify(self, nodes: list[Node], clearance: float) -> list[int]:
        """Class of each node at clearance ``clearance`` (m): a wall, worth splitting, or mixed."""
        blocked = np.zeros(len(nodes), dtype=bool)
        hope = np.zeros(len(nodes), dtype=bool)
        for gi in range(len(self.groups)):
            todo = np.flatnonzero(~blocked)
            if todo.size == 0:
                break
            m = self._margins(gi, [nodes[i] for i in todo], clearance)
            with np.errstate(invalid="ignore"):
                blocked[todo] = (m[:, 0] + clearance > 0) | (m[:, 2] < clearance)
                hope[todo] |= (m[:, 1] + clearance > 0) | (m[:, 3] < clearance)
        shallow = np.array([d < self.max_depth for d, _ in nodes], dtype=bool)
        out = np.where(blocked, _WALL, np.where(hope & shallow, _SPLIT, _MIXED))
        return [int(c) for c in out]


@dataclass
class Flood:
    """Outcome of one :func:`adaptive_flood` pass.

    Attributes:
        outcome: ``"separated"``, ``"joined"`` (the flood reached the other side), ``"timeout"``
            or ``"memory"`` (the tree reached :data:`MAX_NODES`).
        walls: The certified-blocked nodes the flood stopped at (they separate when
            ``outcome == "separated"``).
        deepest: The deepest depth the flood split down to.
    """

    outcome: str
    walls: set[Node] = field(default_factory=set)
    deepest: int = 0


def dilate(mask: BoolArray, wraps: Sequence[bool]) -> BoolArray:
    """``mask`` grown by one cell in every direction (the 3^n neighbourhood), wrapping where ``wraps``.

    The 3^n box is the product of three-cell segments, so it is one pass per axis.
    """
    out: BoolArray = mask.copy()
    for axis, wrap in enumerate(wraps):
        grown: BoolArray = out.copy()
        if wrap:
            grown |= np.roll(out, 1, axis=axis)
            grown |= np.roll(out, -1, axis=axis)
        else:
            lo = [slice(None)] * out.ndim
            hi = [slice(None)] * out.ndim
            lo[axis], hi[axis] = slice(1, None), slice(None, -1)
            grown[tuple(lo)] |= out[tuple(hi)]
            grown[tuple(hi)] |= out[tuple(lo)]
        out = grown
    return out


def adaptive_flood(measure: Measure, classes: dict[Node, int], blocked: BoolArray, labels: npt.NDArray[Any],
                   start: tuple[int, ...], goal: tuple[int, ...], wraps: Sequence[bool], depth_limit: int,
                   clearance: float, deadline: float | None) -> Flood:
    """One pass of the flood from ``start``'s component, splitting met cells down to ``depth_limit``.

    Args:
        measure: The level's measurements.
        classes: Node classes at this ``clearance`` (grows; kept between passes).
        blocked: The level's bitmap (``True``: blocked; the flood's own ends must be free).
        labels: Component labels of the free bitmap cells.
        start, goal: Bitmap cells of the flooded side and of the other side.
        wraps: Which of the level's joints wrap.
        depth_limit: Deepest depth split down to in this pass (``<= measure.max_depth``).
        clearance: The clearance (m) the walls stand for (0: collision).
        deadline: ``time.perf_counter()`` value at which to give up.
    """
    k = blocked.ndim
    shape = blocked.shape
    top = measure.max_depth
    period = [n << top if w else 0 for n, w in zip(shape, wraps)]
    offsets = list(itertools.product((-1, 0, 1), repeat=k))
    region = np.zeros(shape, dtype=bool)      # whole bitmap cells in the region
    fresh = np.zeros(shape, dtype=bool)       # joined since their neighbours were last looked at
    leaves: set[Node] = set()                 # deeper nodes in the region
    pushes: list[Node] = []
    pending: dict[Node, list[Node]] = {}      # met nodes to measure, and who met them
    joins: set[int] = {int(labels[start])}
    goal_label = int(labels[goal])
    flood = Flood("separated")

    def box(node: Node) -> tuple[list[int], list[int]]:
        d, idx = node
        s = top - d
        return [i << s for i in idx], [(i + 1) << s for i in idx]

    def meets(lo1: int, hi1: int, lo2: int, hi2: int, p: int) -> bool:
        """Closed intervals overlap (modulo ``p`` when ``p``)."""
        return (lo1 <= hi2 and lo2 <= hi1) or bool(p) and (lo1 <= hi2 + p and lo2 + p <= hi1
                                                            or lo1 <= hi2 - p and lo2 - p <= hi1)

    def is_split(node: Node) -> bool:
        if node[0] < depth_limit and classes.get(node) == _SPLIT:
            flood.deepest = max(flood.deepest, node[0] + 1)
            return True
        return False

    def leaves_touching(node: Node, near: tuple[list[int], list[int]]) -> list[Node]:
        """The leaves of this pass under ``node`` whose boxes touch ``near``."""
        out: list[Node] = []
        lo, hi = box(node)
        if not all(meets(a, b, c, e, p) for a, b, c, e, p in zip(lo, hi, near[0], near[1], period)):
            return out
        stack = [node]
        while stack:
            n = stack.pop()
            if n[0] == 0 and not blocked[n[1]] or not is_split(n):
                out.append(n)
                continue
            d, idx = n
            s = top - d - 1
            choices = []
            for i, nlo, nhi, p in zip(idx, near[0], near[1], period):
                a, m, b = (2 * i) << s, (2 * i + 1) << s, (2 * i + 2) << s
                choices.append([x for x, (u, v) in ((2 * i, (a, m)), (2 * i + 1, (m, b))) if meets(u, v, nlo, nhi, p)])
            stack.extend((d + 1, c) for c in itertools.product(*choices))
        return out

    def base_neighbours(cell: tuple[int, ...], sides: Sequence[Sequence[int]] | None = None) -> set[tuple[int, ...]]:
        """Bitmap cells next to ``cell`` (itself included), along ``sides`` (per axis, offsets) or all 3^k."""
        out = set()
        for o in (offsets if sides is None else itertools.product(*sides)):
            nb = []
            for c, dc, n, w in zip(cell, o, shape, wraps):
                x = c + dc
                if w:
                    x %= n
                elif not 0 <= x < n:
                    break
                nb.append(x)
            else:
                out.add(tuple(nb))
        return out

    def touch(node: Node, by: Node) -> None:
        d, idx = node
        if d == 0:
            if region[idx]:
                return
            if not blocked[idx]:
                joins.add(int(labels[idx]))
                return
        elif node in leaves:
            return
        c = classes.get(node)
        if c is None:
            pending.setdefault(node, []).append(by)
        else:
            resolve(node, c, [by])

    def resolve(node: Node, c: int, by: list[Node]) -> None:
        d, idx = node
        if c == _WALL:
            flood.walls.add(node)
            return
        if is_split(node):
            if d == 0:  # whole bitmap cells of the region that touch it
                by = by + [(0, nb) for nb in base_neighbours(idx) if region[nb]]
            for b in by:
                near = box(b)
                for leaf in leaves_touching(node, near):
                    touch(leaf, b)
            return
        if d == 0:
            region[idx] = fresh[idx] = True
        else:
            leaves.add(node)
            pushes.append(node)

    batch = 16
    while True:
        if deadline is not None and time.perf_counter() > deadline:
            return Flood("timeout", flood.walls, flood.deepest)
        if len(classes) > MAX_NODES:
            return Flood("memory", flood.walls, flood.deepest)
        if joins:
            if goal_label in joins:
                return Flood("joined", flood.walls, flood.deepest)
            new = np.isin(labels, sorted(joins)) & ~region & ~blocked
            region |= new
            fresh |= new
            joins.clear()
        if fresh.any():  # the bitmap cells around whole region cells, at once
            new = fresh.copy()
            fresh[:] = False  # resolving the met cells may join more
            met = dilate(new, wraps) & ~region
            joins.update(int(x) for x in np.unique(labels[met & ~blocked]))
            for cell in map(tuple, np.argwhere(met & blocked).tolist()):
                node = (0, cell)
                c = classes.get(node)
                if c is None:
                    pending.setdefault(node, [])
                elif is_split(node):
                    for nb in base_neighbours(cell):
                        if new[nb]:
                            for leaf in leaves_touching(node, box((0, nb))):
                                touch(leaf, (0, nb))
                else:
                    resolve(node, c, [])
            continue
        polled = 0
        while pushes:  # the cells around each new leaf of the region
            polled += 1
            if polled % 256 == 0 and deadline is not None and time.perf_counter() > deadline:
                return Flood("timeout", flood.walls, flood.deepest)
            leaf = pushes.pop()
            near = box(leaf)
            seen: set[Node] = set()
            d, idx = leaf
            span = (1 << d) - 1  # a leaf touches the next bitmap cell only from its edge
            sides = [(0,) + ((-1,) if i & span == 0 else ()) + ((1,) if i & span == span else ()) for i in idx]
            for nb in base_neighbours(tuple(i >> d for i in idx), sides):
                for n in leaves_touching((0, nb), near):
                    if n != leaf and n not in seen:
                        seen.add(n)
                        touch(n, leaf)
        if joins or fresh.any():
            continue
        if not pending:
            return flood
        t0 = time.perf_counter()
        todo = list(itertools.islice(pending, batch))
        for node, c in zip(todo, measure.classify(todo, clearance)):
            classes[node] = c
            resolve(node, c, pending.pop(node))
        took = time.perf_counter() - t0
        # at most twice the last batch: a cell's cost can jump (clearance upper bounds of meshes)
        batch = int(min(1 << 14, 2 * batch, max(4, batch * BATCH_S / max(took, 1e-6))))
