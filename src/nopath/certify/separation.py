"""Certified infeasibility: a layer of certified-blocked cells between start and goal (issue 12, item 2).

A bitmap proof (Algorithm 1) separates start and goal by cells whose *centres*
collide. That holds for the bitmap. For the robot, it is enough that some set of
cells, each blocked *everywhere* (:mod:`nopath.certify.cells`), separates them with
full 3^n connectivity and wrap-around: a continuous path moves through closed cells
that touch one another, so it would have to enter one of them, and every point of
such a cell collides.

:func:`certify_separation` looks for that layer inside the bitmap's blocked cells,
level by level (the quotient argument of :mod:`nopath.quotient`): at level ``k`` it
keeps only the geometries that joints ``1..k`` alone move, projects the bitmap onto
those joints (a cell of the projection is blocked when every cell above it is), and
floods from the start's component (or the goal's, when it is the smaller: its border is
shorter) into the blocked region through every cell that is *not* certified blocked,
checking cells only as the flood reaches them. If the
flood cannot reach the goal, the certified-blocked cells it stopped at separate
start and goal for the sub-chain, and so for the whole robot (a colliding link
collides whatever the later joints do). SpeedUp carries over: a geometry's answer
depends only on its own joints, so it is measured once per cell of those joints.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from nopath.certify.distance import PairDistances
from nopath.cspace.grid import BLOCKED, Grid
from nopath.proof.segmentation import component_labels

__all__ = ["SeparationCertificate", "certify_separation", "dilate"]

log = logging.getLogger(__name__)

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class SeparationCertificate:
    """Outcome of :func:`certify_separation`.

    Attributes:
        certified: Start and goal are separated by certified-blocked cells: no continuous
            path exists (with ``clearance`` > 0: none that keeps that clearance).
        level: The first ``level`` joints carry the proof (``None`` when not certified).
        widths: Cell widths of that level (rad / m).
        layer_cells: Certified-blocked cells the flood stopped at.
        classified: Cells whose class was measured.
        queries: Pair distances measured.
        time_s: Wall time (s).
        reason: What was proved, or why not.
        lower: Lower corner (rad / m) of that level's cell grid, per joint of the level.
        shape: Cells per joint of that level's grid (the bitmap's, times the splits).
        blocked: ``(m, level)`` indices (in ``shape``) of the cells certified blocked (``None`` when
            not certified): what :mod:`nopath.certify.certificate` writes out for ``nopath verify``.
    """

    certified: bool
    level: int | None
    widths: tuple[float, ...]
    layer_cells: int
    classified: int
    queries: int
    time_s: float
    reason: str
    lower: tuple[float, ...] = ()
    shape: tuple[int, ...] = ()
    blocked: npt.NDArray[np.int64] | None = None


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


class _LevelClassifier:
    """Certified-blocked test of level-``k`` cells, geometry by geometry, remembered per cell of
    each geometry's own joints (SpeedUp).

    The level's cells are the grid's first ``k`` axes, each bitmap cell split ``factor``
    times per axis.
    """

    def __init__(self, distances: PairDistances, grid: Grid, k: int, factor: int, clearance: float,
                 offset: Sequence[int] | None = None):
        robot = distances.robot
        self.distances, self.k, self.clearance = distances, k, clearance
        axes_of = [frozenset(robot.geometry_axes(g)) for g in range(len(robot.geometry.geometryObjects))]
        level = frozenset(range(k))
        groups: dict[tuple[int, ...], list[int]] = {}
        for j, pair in enumerate(distances.pairs):
            axes = axes_of[pair.a] | (axes_of[pair.b] if pair.self_pair else frozenset())
            if axes and axes <= level:
                groups.setdefault(tuple(sorted(axes)), []).append(j)
        self.groups = sorted(groups.items(), key=lambda item: (len(item[0]), item[0]))
        self.shape = np.asarray(grid.shape[:k], dtype=np.int64) * factor
        self.lower = np.asarray(grid.lower, dtype=float)[:k]
        self.step = np.asarray(grid.step, dtype=float)[:k] / factor
        # cells are given relative to a band that starts ``offset`` bitmap cells in (see certify_separation)
        self.origin = self.lower + np.asarray(offset if offset is not None else np.zeros(k), dtype=float) \
            * np.asarray(grid.step, dtype=float)[:k]
        widths = np.zeros(robot.ndim)
        widths[:k] = self.step
        self.motion = distances.motion(0.5 * widths[None])[0]  # per pair, m
        mid = np.array([0.5 * (j.lower + j.upper) for j in robot.joints])
        self.padding = mid[k:]  # later joints: any value (no geometry of this level depends on them)
        self._memo: list[dict[int, bool]] = [{} for _ in self.groups]
        self.classified = 0

    @property
    def pairs(self) -> int:
        """Pairs this level measures."""
        return sum(len(js) for _, js in self.groups)

    def blocked(self, cells: npt.NDArray[np.int64]) -> BoolArray:
        """Which level cells (``(m, k)`` indices) are certified blocked."""
        out = np.zeros(len(cells), dtype=bool)
        for gi, (axes, pair_ids) in enumerate(self.groups):
            todo = np.flatnonzero(~out)
            if todo.size == 0:
                break
            ax = list(axes)
            strides = np.cumprod(np.concatenate([[1], self.shape[ax][::-1][:-1]]))[::-1]
            keys = cells[todo][:, ax] @ strides
            memo = self._memo[gi]
            new_keys, first = np.unique(keys, return_index=True)
            unseen = np.array([key not in memo for key in new_keys.tolist()], dtype=bool)
            if unseen.any():
                rows = todo[first[unseen]]
                centres = np.concatenate([self.origin + (cells[rows] + 0.5) * self.step,
                                          np.broadcast_to(self.padding, (len(rows), len(self.padding)))], axis=1)
                depth = self.distances.depth(centres, pair_ids)[:, pair_ids]
                hit = np.any(depth + self.clearance > self.motion[pair_ids], axis=1)
                if self.clearance > 0:  # an upper bound of the distance (see cells.classify)
                    upper = self.distances.clearance_upper(centres[~hit])[:, pair_ids]
                    hit[~hit] |= np.any(upper + self.motion[pair_ids] < self.clearance, axis=1)
                self.classified += len(rows)
                for key, h in zip(new_keys[unseen].tolist(), hit.tolist()):
                    memo[key] = h
            known = np.array([memo[key] for key in keys.tolist()], dtype=bool)
            out[todo[known]] = True
        return out


def _upsample(a: npt.NDArray[Any], factor: int) -> npt.NDArray[Any]:
    """Each cell of ``a`` split ``factor`` times along every axis (values repeated)."""
    for axis in range(a.ndim):
        a = np.repeat(a, factor, axis=axis)
    return a


def _flood(level: _LevelClassifier, blocked: BoolArray, labels: npt.NDArray[Any], certified: BoolArray,
           s: tuple[int, ...], g: tuple[int, ...] | None, wraps: Sequence[bool], deadline: float | None,
           escape: BoolArray | None = None) -> str:
    """Flood from the start's component through every cell not certified blocked.

    Returns ``"separated"``, ``"joined"`` (the flood reached the goal), ``"escaped"`` (it
    reached a cell of ``escape``: the faces where a band was cut out of the level) or
    ``"timeout"``; ``certified`` (cells known certified blocked) gains what the flood
    measured. ``g`` is ``None`` when the goal lies outside the band.
    """
    passable = ~blocked
    region = labels == labels[s]
    settled = certified.copy()  # blocked cells whose class is known
    if escape is not None and (region & escape).any():
        return "escaped"
    while True:
        if deadline is not None and time.perf_counter() > deadline:
            return "timeout"
        frontier = dilate(region, wraps) & blocked & ~settled & ~region
        idx = np.argwhere(frontier)
        if len(idx) == 0:
            return "separated"
        hit = np.zeros(len(idx), dtype=bool)
        lo, batch = 0, 64
        while lo < len(idx):  # the deadline is polled between batches of about BATCH_S seconds
            if deadline is not None and time.perf_counter() > deadline:
                return "timeout"
            tb = time.perf_counter()
            hit[lo:lo + batch] = level.blocked(idx[lo:lo + batch])
            lo += batch
            took = time.perf_counter() - tb
            batch = int(min(1 << 16, max(16, batch * BATCH_S / max(took, 1e-6))))
        settled[frontier] = True
        certified[tuple(idx[hit].T)] = True
        opened = np.zeros(blocked.shape, dtype=bool)
        opened[tuple(idx[~hit].T)] = True
        region |= opened
        touched = np.unique(labels[dilate(opened, wraps) & passable])
        region |= np.isin(labels, touched[touched > 0])
        if g is not None and region[g]:
            return "joined"
        if escape is not None and (region & escape).any():
            return "escaped"


#: Seconds of distance queries between two looks at the deadline (the batch of cells is
#: sized from the last one: a Kinova cell costs about 5 ms, a planar arm's 0.1 ms).
BATCH_S = 0.2

#: Largest level array (cells) a refinement may build.
MAX_REFINED_CELLS = 1 << 26

#: Bitmap cells kept around the flooded side's component when a band is cut out of a level.
BAND_MARGIN = 3


def _band(component: BoolArray, wraps: Sequence[bool], margin: int = BAND_MARGIN) -> tuple[slice, ...]:
    """Per axis, the bitmap cells within ``margin`` of ``component`` (a wrapping axis: all of it)."""
    out = []
    for axis, wrap in enumerate(wraps):
        size = component.shape[axis]
        used = np.flatnonzero(component.any(axis=tuple(a for a in range(component.ndim) if a != axis)))
        lo, hi = max(0, int(used.min()) - margin), min(size, int(used.max()) + 1 + margin)
        out.append(slice(0, size) if wrap else slice(lo, hi))
    return tuple(out)


def _cut_faces(band: tuple[slice, ...], full: Sequence[int], factor: int) -> BoolArray | None:
    """The band's fine cells on the faces where it was cut out of the level (``None``: not cut)."""
    shape = tuple((b.stop - b.start) * factor for b in band)
    faces = np.zeros(shape, dtype=bool)
    for axis, (b, n) in enumerate(zip(band, full)):
        index: list[Any] = [slice(None)] * len(shape)
        if b.start > 0:
            index[axis] = 0
            faces[tuple(index)] = True
        if b.stop < n:
            index[axis] = shape[axis] - 1
            faces[tuple(index)] = True
    return faces if faces.any() else None


def certify_separation(distances: PairDistances, grid: Grid, state: npt.NDArray[np.uint8],
                       start_cell: Sequence[int], goal_cell: Sequence[int], *, clearance: float = 0.0,
                       deadline: float | None = None, max_factor: int = 16) -> SeparationCertificate:
    """Look for certified-blocked cells that separate start and goal (see the module docstring).

    Where the flood gets through mixed cells, the level's cells are split in two along
    every joint and the flood runs again: cells it has certified stay certified (their
    halves are too), and only cells the new flood reaches are measured. Splitting stops
    at ``max_factor`` splits per cell, at :data:`MAX_REFINED_CELLS` cells, or at the
    deadline.

    Args:
        distances: The robot's pairs among the scene's obstacles.
        grid: The bitmap's grid: the robot's first ``grid.ndim`` active joints (all of them,
            or a quotient-ladder level).
        state: The bitmap (``grid.shape``, cell states; only BLOCKED cells can be certified).
        start_cell, goal_cell: The start's and goal's cells.
        clearance: Prove that no path keeps this clearance (m) instead (item 5); 0 for collision.
        deadline: ``time.perf_counter()`` value at which to give up.
        max_factor: Most splits per joint of a bitmap cell.
    """
    t0 = time.perf_counter()
    before = distances.queries
    blocked_full = state == BLOCKED
    wraps = tuple(grid.wraps)
    reason = "the bitmap does not separate start and goal"
    classified = 0
    for k in range(1, grid.ndim + 1):
        if deadline is not None and time.perf_counter() > deadline:
            reason = "time ran out"
            break
        if k < grid.ndim:
            blocked = blocked_full.reshape(blocked_full.shape[:k] + (-1,)).all(axis=-1)
        else:
            blocked = blocked_full.copy()
        s, g = tuple(int(c) for c in start_cell[:k]), tuple(int(c) for c in goal_cell[:k])
        blocked[s] = blocked[g] = False  # the ends stand for the start and goal themselves
        labels, _ = component_labels(~blocked, wraps[:k])
        if labels[s] == labels[g]:
            continue
        if np.count_nonzero(labels == labels[g]) < np.count_nonzero(labels == labels[s]):
            s, g = g, s  # flood from the smaller side: a closed-in goal has the shorter border to measure
        swapped = s != tuple(int(c) for c in start_cell[:k])
        # Refine only a band around the flooded side's component (item 4): the flood must stay
        # inside it; one that reaches a face where the band was cut proves nothing, like one
        # that reaches the other side, and the band's cells are split again.
        band = _band(labels == labels[s], wraps[:k])
        certified = np.zeros(tuple(b.stop - b.start for b in band), dtype=bool)
        factor = 1
        while True:
            level = _LevelClassifier(distances, grid, k, factor, clearance, offset=[b.start for b in band])
            if not level.pairs:
                break
            cut = tuple(b.stop - b.start < n for b, n in zip(band, blocked.shape))
            fine_blocked, fine_labels = _upsample(blocked[band], factor), _upsample(labels[band], factor)
            fs = tuple((c - b.start) * factor + factor // 2 for c, b in zip(s, band))
            inside = all(b.start <= c < b.stop for c, b in zip(g, band))
            fg = tuple((c - b.start) * factor + factor // 2 for c, b in zip(g, band)) if inside else None
            band_wraps = tuple(w and not c for w, c in zip(wraps[:k], cut))
            outcome = _flood(level, fine_blocked, fine_labels, certified, fs, fg, band_wraps, deadline,
                             _cut_faces(band, blocked.shape, factor))
            classified += level.classified
            log.debug("certify level %d at %d splits per cell (%s cells): %s after %d cells measured, %.2f s",
                      k, factor, "x".join(str(c) for c in level.shape), outcome, level.classified,
                      time.perf_counter() - t0)
            if outcome == "separated":
                widths = tuple(float(w) for w in level.step)
                what = "no path exists" if clearance == 0 else f"no path keeps {clearance:g} m of clearance"
                return SeparationCertificate(
                    True, k, widths, int(certified.sum()), classified, distances.queries - before,
                    time.perf_counter() - t0,
                    f"{int(certified.sum()):,} cells of the first {k} joints (widths "
                    f"{', '.join(f'{w:.3g}' for w in widths)}), each blocked everywhere, separate start and "
                    f"goal: {what}",
                    tuple(float(x) for x in level.lower), tuple(int(n) * factor for n in blocked.shape),
                    np.argwhere(certified) + np.array([b.start * factor for b in band], dtype=np.int64))
            if outcome == "timeout":
                reason = "time ran out"
                break
            reason = (f"level {k}: mixed cells join start and goal at {factor} splits per cell" if outcome == "joined"
                      else f"level {k}: mixed cells lead out of the band around the "
                           f"{'goal' if swapped else 'start'}'s component at {factor} splits per cell")
            if factor * 2 > max_factor or certified.size * 2 ** k > MAX_REFINED_CELLS:
                break
            factor *= 2
            certified = _upsample(certified, 2)
    return SeparationCertificate(False, None, (), 0, classified, distances.queries - before,
                                 time.perf_counter() - t0, reason)
