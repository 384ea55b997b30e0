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
measuring cells only as the flood meets them. Mixed cells it meets are split in a
2^k-tree (:mod:`nopath.certify.refine`, item 4), pass by pass one depth deeper, down to
:data:`MAX_DEPTH` halvings of a bitmap cell. If the flood cannot reach the other side,
the certified-blocked cells it stopped at separate start and goal for the sub-chain,
and so for the whole robot (a colliding link collides whatever the later joints do).
SpeedUp carries over: a geometry's answer depends only on its own joints, so it is
measured once per cell of those joints.

When the separation is out of reach (the flood gets through mixed cells even at the
smallest cells, or time runs short), the clearance verdict of item 5 is tried instead
with the rest of the budget: a ladder of clearances ``EPS``, halving from one that the
bitmap's own blocked cells prove, and the smallest ``EPS`` proved is reported ("every
path comes within ``EPS`` of an obstacle").
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from nopath.certify.distance import PairDistances
from nopath.certify.refine import Measure, Node, adaptive_flood, dilate
from nopath.cspace.grid import BLOCKED, Grid
from nopath.proof.segmentation import component_labels

__all__ = ["FALLBACK_SHARE", "MAX_DEPTH", "MIN_CLEARANCE", "SeparationCertificate", "certify_separation", "dilate"]

log = logging.getLogger(__name__)

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class SeparationCertificate:
    """Outcome of :func:`certify_separation`.

    Attributes:
        certified: Start and goal are separated by certified-blocked cells: no continuous
            path exists (with ``clearance`` > 0: none that keeps that clearance).
        level: The first ``level`` joints carry the proof (``None`` when not certified).
        widths: Widths (rad / m) of the finest cells of the proof, per joint of that level.
        layer_cells: Certified-blocked cells the flood stopped at.
        classified: Cells whose class was measured.
        queries: Pair distances measured.
        time_s: Wall time (s).
        reason: What was proved, or why not.
        lower: Lower corner (rad / m) of that level's bitmap cells, per joint of the level.
        shape: Bitmap cells per joint of that level.
        blocked: ``(m, level)`` indices of the cells certified blocked (``None`` when not
            certified), cell ``m`` on the grid of depth ``depths[m]``: what
            :mod:`nopath.certify.certificate` writes out for ``nopath verify``.
        step: Bitmap cell widths (rad / m) of that level; a cell of depth ``d`` is ``2^d`` times narrower.
        depths: ``(m,)`` depth of each blocked cell (halvings of a bitmap cell per joint).
        proved_clearance_m: When the separation asked for was not certified: the smallest
            clearance ``EPS`` (m) for which "no path keeps ``EPS``" was (``None``: none).
        proved_widths: The finest cell widths (rad / m) of that clearance proof.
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
    step: tuple[float, ...] = ()
    depths: npt.NDArray[np.int64] | None = None
    proved_clearance_m: float | None = None
    proved_widths: tuple[float, ...] = ()


#: Deepest refinement: a bitmap cell is halved at most this many times per joint (64 splits).
MAX_DEPTH = 6

#: Smallest clearance (m) the ladder tries.
MIN_CLEARANCE = 1e-4

#: Share of the time left that the separation asked for may use before the clearance
#: ladder (item 5) gets the rest.
FALLBACK_SHARE = 0.6


@dataclass
class _Level:
    """The bitmap projected onto the first ``k`` joints, ready to flood from the smaller side."""

    k: int
    blocked: BoolArray
    labels: npt.NDArray[Any]
    start: tuple[int, ...]
    goal: tuple[int, ...]
    swapped: bool
    measure: Measure


@dataclass(frozen=True)
class _Proof:
    level: _Level
    walls: list[Node]
    deepest: int


def _levels(distances: PairDistances, grid: Grid, state: npt.NDArray[np.uint8], start_cell: Sequence[int],
            goal_cell: Sequence[int], max_depth: int) -> list[_Level]:
    """The levels whose projected bitmap separates start and goal and that measure some pair."""
    blocked_full = state == BLOCKED
    wraps = tuple(grid.wraps)
    out = []
    for k in range(1, grid.ndim + 1):
        if k < grid.ndim:
            blocked = blocked_full.reshape(blocked_full.shape[:k] + (-1,)).all(axis=-1)
        else:
            blocked = blocked_full.copy()
        s, g = tuple(int(c) for c in start_cell[:k]), tuple(int(c) for c in goal_cell[:k])
        blocked[s] = blocked[g] = False  # the ends stand for the start and goal themselves
        labels, _ = component_labels(~blocked, wraps[:k])
        if labels[s] == labels[g]:
            continue
        swapped = bool(np.count_nonzero(labels == labels[g]) < np.count_nonzero(labels == labels[s]))
        if swapped:
            s, g = g, s  # flood from the smaller side: a closed-in goal has the shorter border to measure
        measure = Measure(distances, grid, k, max_depth)
        if measure.pairs:
            out.append(_Level(k, blocked, labels, s, g, swapped, measure))
    return out


def _splits(depth: int) -> str:
    return "the bitmap's own cells" if depth == 0 else f"{2 ** depth} splits per bitmap cell"


def _attempt(levels: list[_Level], wraps: Sequence[bool], clearance: float, deadline: float | None,
             t0: float, failed: set[int] | None = None) -> tuple[_Proof | None, str]:
    """Flood each level pass by pass, one depth deeper each time: the proof, or why there is none.

    ``failed`` (levels that no refinement lets separate at this clearance) gains the levels
    found so; they are skipped when given (a smaller clearance blocks fewer cells: they fail again).
    """
    reason = "the bitmap does not separate start and goal"
    for lv in levels:
        if failed is not None and lv.k in failed:
            continue
        classes: dict[Node, int] = {}
        for depth in range(lv.measure.max_depth + 1):
            flood = adaptive_flood(lv.measure, classes, lv.blocked, lv.labels, lv.start, lv.goal, wraps[:lv.k],
                                   depth, clearance, deadline)
            log.debug("certify level %d, clearance %g m, down to depth %d: %s, %d walls, %d cells measured, %.2f s",
                      lv.k, clearance, depth, flood.outcome, len(flood.walls), lv.measure.classified,
                      time.perf_counter() - t0)
            if flood.outcome == "separated" and flood.walls:  # (no walls cannot separate: never claim it)
                return _Proof(lv, sorted(flood.walls), max(d for d, _ in flood.walls)), ""
            if flood.outcome == "timeout":
                return None, (f"level {lv.k}: time ran out refining to {_splits(depth)} "
                              f"({lv.measure.classified:,} cells measured)")
            if flood.outcome == "memory":
                return None, f"level {lv.k}: the refinement tree outgrew its memory bound at depth {depth}"
            side = "goal" if lv.swapped else "start"
            reason = f"level {lv.k}: mixed cells join the {side}'s side to the other down to {_splits(depth)}"
            if flood.deepest < depth:  # nothing was split this deep: a deeper pass would do the same
                reason += (" (where they join, no finer cell could be blocked by the links of joints "
                           f"1..{lv.k}: their witnesses are too shallow)")
                if failed is not None:
                    failed.add(lv.k)
                break
        else:
            if failed is not None:
                failed.add(lv.k)
    return None, reason


def certify_separation(distances: PairDistances, grid: Grid, state: npt.NDArray[np.uint8],
                       start_cell: Sequence[int], goal_cell: Sequence[int], *, clearance: float = 0.0,
                       deadline: float | None = None, max_depth: int = MAX_DEPTH,
                       fallback: bool = True) -> SeparationCertificate:
    """Look for certified-blocked cells that separate start and goal (see the module docstring).

    Args:
        distances: The robot's pairs among the scene's obstacles.
        grid: The bitmap's grid: the robot's first ``grid.ndim`` active joints (all of them,
            or a quotient-ladder level).
        state: The bitmap (``grid.shape``, cell states; only BLOCKED cells can be certified).
        start_cell, goal_cell: The start's and goal's cells.
        clearance: Prove that no path keeps this clearance (m) instead (item 5); 0 for collision.
        deadline: ``time.perf_counter()`` value at which to give up.
        max_depth: Most halvings of a bitmap cell per joint.
        fallback: When the separation is out of reach, try the clearance ladder with the rest
            of the time (:data:`FALLBACK_SHARE`) and report the smallest clearance proved.
    """
    t0 = time.perf_counter()
    before = distances.queries
    wraps = tuple(grid.wraps)
    levels = _levels(distances, grid, state, start_cell, goal_cell, max_depth)
    if not levels:
        return SeparationCertificate(False, None, (), 0, 0, 0, time.perf_counter() - t0,
                                     "the bitmap does not separate start and goal (on any level with checked pairs)")
    first = deadline
    if fallback and deadline is not None:
        first = t0 + FALLBACK_SHARE * max(0.0, deadline - t0)
    proof, reason = _attempt(levels, wraps, clearance, first, t0)

    def classified() -> int:
        return sum(lv.measure.classified for lv in levels)

    if proof is not None:
        lv = proof.level
        step = lv.measure.step
        widths = tuple(float(w) for w in step * 2.0 ** -proof.deepest)
        what = "no path exists" if clearance == 0 else f"no path keeps {clearance:g} m of clearance"
        depths = np.array([d for d, _ in proof.walls], dtype=np.int64)
        return SeparationCertificate(
            True, lv.k, widths, len(proof.walls), classified(), distances.queries - before, time.perf_counter() - t0,
            f"{len(proof.walls):,} cells of the first {lv.k} joints (down to widths "
            f"{', '.join(f'{w:.3g}' for w in widths)}), each blocked everywhere, separate start and goal: {what}",
            tuple(float(x) for x in lv.measure.lower), tuple(int(n) for n in lv.blocked.shape),
            np.array([i for _, i in proof.walls], dtype=np.int64).reshape(len(proof.walls), lv.k),
            tuple(float(x) for x in step), depths)
    proved: float | None = None
    proved_widths: tuple[float, ...] = ()
    if fallback:
        proved, proved_widths, note = _clearance_ladder(levels, wraps, clearance, deadline, t0)
        if proved is not None:
            reason += (f"; proved instead: no path keeps {proved:.3g} m of clearance (cells down to "
                       f"{', '.join(f'{w:.3g}' for w in proved_widths)}){note}")
    return SeparationCertificate(False, None, (), 0, classified(), distances.queries - before,
                                 time.perf_counter() - t0, reason, proved_clearance_m=proved,
                                 proved_widths=proved_widths)


def _clearance_ladder(levels: list[_Level], wraps: Sequence[bool], clearance: float, deadline: float | None,
                      t0: float) -> tuple[float | None, tuple[float, ...], str]:
    """The smallest clearance above ``clearance`` (m) proved on a ladder that halves from one the
    bitmap's blocked cells prove at once (their centres collide, so a clearance above their
    motion bound blocks them), its finest widths, and a note on where the ladder stopped."""
    top = max(float(lv.measure.motion.max()) for lv in levels)
    eps = 1.01 * top + 1e-4
    best: tuple[float | None, tuple[float, ...]] = (None, ())
    note = ""
    failed: set[int] = set()  # levels that cannot prove a larger clearance cannot prove a smaller one
    while eps > max(clearance, MIN_CLEARANCE):
        proof, why = _attempt(levels, wraps, eps, deadline, t0, failed)
        if proof is None:
            note = f" ({eps:.3g} m was not: {why})"
            break
        best = (eps, tuple(float(w) for w in proof.level.measure.step * 2.0 ** -proof.deepest))
        levels = [proof.level] + [lv for lv in levels if lv is not proof.level]  # the last to prove goes first
        eps *= 0.5
    return best[0], best[1], note
