"""Sheet tracing: certify a C-obstacle sheet across the last joint's axis, a few checks per line.

A *line* is the set of cells that share their first ``n - 1`` joint values; its cells
are numbered ``0..m - 1`` along the last joint (``m`` cells). Each line that the
tracer reaches gets an *anchor* (a BLOCKED cell, position ``anc``) and a *run*, the
known BLOCKED cells around it (``dn`` below, ``up`` above the anchor). Neighbouring
lines whose runs overlap cannot be crossed between their free parts, so a sheet of
C-obstacle that crosses every line of a region needs only a short run per line, not
its surface (see :class:`SheetTracer`). Like :class:`~nopath.proof.surface.SurfaceTracer`
the tracer only chooses cells to check; a separation is only ever concluded from the
bitmap.

One round of the tracer (:func:`_sheet_plan`) visits the active lines and, for each
neighbouring line (full ``3^(n-1)`` neighbourhood of the line grid, wrap-around):

* **retry**: a line whose probe missed tries its next shift (:func:`_probe`) and,
  once it has given up, wakes its anchored neighbours (:func:`_wake`);
* **propose**: an anchored line sets a probe for an unprobed neighbour (:func:`_propose`);
* **reach a face**: next to a line that gave up, the run must reach a face of the
  grid (:func:`_face_span`);
* **meet**: two anchored lines extend their runs until they overlap (:func:`_meet_targets`,
  :func:`_span_to`, :func:`_extend`).

Positions, offsets and runs count cells along the last axis.
"""

from __future__ import annotations

import logging
from typing import Callable, NamedTuple

import numba
import numpy as np

from nopath.cspace.bitmap import Bitmap, lazy_zeros
from nopath.cspace.grid import Grid
from nopath.cspace.kernels import append, is_face, neighbour, neighbourhood, unravel_into

__all__ = ["ANC", "DN", "LastAxis", "PDIR", "PPOS", "SheetArrays", "SheetTracer", "TRIES", "UP"]

log = logging.getLogger(__name__)


#: Rows of :attr:`SheetArrays.runs`, one entry per line each.
ANC, DN, UP, PPOS, PDIR, TRIES = range(6)


class LastAxis(NamedTuple):
    """The last joint's axis, as the sheet kernels take it.

    Attributes:
        m: Cells on the axis.
        wraps: Whether it wraps around.
        chunk: Most cells a run asks for per round and direction.
    """

    m: int
    wraps: bool
    chunk: int


class SheetArrays(NamedTuple):
    """What the sheet kernels read and write, as one argument.

    Attributes:
        runs: ``int64`` ``(6, lines)``, one row per quantity (:data:`ANC` ... :data:`TRIES`):
            ``ANC`` the anchor's position on the last axis, -1 for none; ``DN`` and ``UP``
            the known BLOCKED cells of the run below and above the anchor; ``PPOS`` the
            position a probe is shifted around; ``PDIR`` the probe direction (0 alternate
            up and down, +1 / -1 one way first); ``TRIES`` the probe shifts tried.
        seen: ``uint8`` per cell: bit 1, asked for in this round; bit 2 (on a line's
            first cell), the line gave up and woke its neighbours.
        state: ``uint8`` per cell: the bitmap state (flat, read only).
        shifts: ``int64`` ``(2, S)`` probe shifts: alternating, and one way first (cells).
        ax: The last axis.

    The kernels that run once per neighbour pair take ``runs``, ``state`` and ``seen``
    themselves: a tuple of arrays costs reference counting on every call.
    """

    runs: np.ndarray
    seen: np.ndarray
    state: np.ndarray
    shifts: np.ndarray
    ax: LastAxis


# -- positions on the last axis ---------------------------------------------------------------
@numba.njit(cache=True)
def _signed(d, m, wraps):
    """``d`` as the shorter signed step on a circle of ``m`` cells (when ``wraps``)."""
    if wraps:
        d = d % m
        if d > m // 2:
            d -= m
    return d


@numba.njit(cache=True)
def _pos(p, m, wraps):
    """Position ``p`` on the last axis, or -1 outside a non-wrapping axis."""
    if wraps:
        return p % m
    if p < 0 or p >= m:
        return -1
    return p


@numba.njit(cache=True)
def _overlap(dd, dn_a, up_a, dn_b, up_b):
    """Whether two runs share a position; ``dd`` is b's anchor minus a's."""
    if dd >= 0:
        return dd <= up_a + dn_b
    return -dd <= dn_a + up_b


# -- runs -------------------------------------------------------------------------------------
# The kernels a round calls once per pair of neighbouring lines take single arrays and
# scalars, not tuples of arrays: numba counts references to every array an uninlined
# call receives, and a tuple of them doubled the time of a round.
@numba.njit(cache=True)
def _free_between(line, anc, up, dn, target, state, ax):
    """Whether a known FREE cell (or a face) lies between a line's run (anchor ``anc``,
    ``dn`` and ``up`` cells either side) and ``target`` (an offset from the anchor)."""
    if target > up:
        for o in range(up + 1, target + 1):
            p = _pos(anc + o, ax.m, ax.wraps)
            if p < 0 or state[line * ax.m + p] == 1:
                return True
    elif -target > dn:
        for o in range(-dn - 1, target - 1, -1):
            p = _pos(anc + o, ax.m, ax.wraps)
            if p < 0 or state[line * ax.m + p] == 1:
                return True
    return False


@numba.njit(cache=True)
def _extend(line, anchor, lo_o, hi_o, step, state, seen, ax, out, k):
    """Ask for up to ``ax.chunk`` unknown cells of a line at offsets ``lo_o..hi_o`` from its
    anchor, walking from the run outwards (``step`` = +1 up, -1 down), stopping at a
    free cell or a face. Returns ``(out, k, wanted)``: the grown cell list and whether
    the line still needs an unknown cell there (also when another line of this round
    already asked for it, so that the line stays active until its run is long enough)."""
    o2 = lo_o if step == 1 else hi_o
    asked = 0
    wanted = False
    while ((step == 1 and o2 <= hi_o) or (step == -1 and o2 >= lo_o)) and asked < ax.chunk:
        p = _pos(anchor + o2, ax.m, ax.wraps)
        if p < 0:
            break
        c = line * ax.m + p
        s = state[c]
        if s == 1:
            break
        if s == 0:
            wanted = True
            if (seen[c] & 1) == 0:
                asked += 1
                seen[c] |= 1
                out = append(out, k, c)
                k += 1
        o2 += step
    return out, k, wanted


@numba.njit(cache=True)
def _grow_run(line, anc, dn, up, state, ax):
    """Grow a line's run around its anchor over the cells known blocked."""
    while up[line] + dn[line] + 1 < ax.m:
        p = _pos(anc[line] + up[line] + 1, ax.m, ax.wraps)
        if p < 0 or state[line * ax.m + p] != 2:
            break
        up[line] += 1
    while up[line] + dn[line] + 1 < ax.m:
        p = _pos(anc[line] - dn[line] - 1, ax.m, ax.wraps)
        if p < 0 or state[line * ax.m + p] != 2:
            break
        dn[line] += 1


@numba.njit(cache=True)
def _grow_runs(sa, lines):
    """:func:`_grow_run` for every anchored line of ``lines``."""
    anc, dn, up = sa.runs[ANC], sa.runs[DN], sa.runs[UP]
    for i in range(lines.shape[0]):
        if anc[lines[i]] >= 0:
            _grow_run(lines[i], anc, dn, up, sa.state, sa.ax)


@numba.njit(cache=True)
def _face_span(a, anc, dn, up, state, ax):
    """Line ``a`` neighbours a line that gave up (no blocked run near ours): its cells may
    join our run's two sides, so our run must reach a face, the nearer one unless a
    known free cell cuts it off. Returns the ``(lo_o, hi_o, step)`` for :func:`_extend`;
    ``step`` is 0 when the run reaches a face already."""
    m, an, d, u = ax.m, anc[a], dn[a], up[a]
    if an - d == 0 or an + u == m - 1:
        return 0, 0, 0
    down = an - d <= m - 1 - (an + u)
    if _free_between(a, an, u, d, -an if down else m - 1 - an, state, ax):
        down = not down
    if down:
        return -an, -d - 1, -1
    return u + 1, m - 1 - an, 1


@numba.njit(cache=True)
def _meet_targets(a, b, dd, anc, dn, up, state, ax):
    """Where anchored lines ``a`` and ``b`` whose runs do not overlap (``dd`` is b's anchor
    minus a's) extend theirs: both to the midpoint, or one of them all the way when the
    other meets a free cell. Returns ``(go_a, target_a, go_b, target_b)``, targets as
    offsets from each line's anchor."""
    half = dd // 2
    stuck = _free_between(a, anc[a], up[a], dn[a], half, state, ax)
    stuck_b = _free_between(b, anc[b], up[b], dn[b], half - dd, state, ax)
    target_a = half if not stuck_b else (dd - dn[b] if dd > 0 else dd + up[b])  # reach b's run
    target_b = half - dd if not stuck else (up[a] - dd if dd > 0 else -dn[a] - dd)  # reach a's run
    return not stuck, target_a, not stuck_b, target_b


@numba.njit(cache=True)
def _span_to(line, target, dn, up):
    """Offsets ``(lo_o, hi_o, step)`` that :func:`_extend` walks to grow a line's run towards
    ``target`` (an offset from its anchor); ``step`` is 0 when the run reaches it already."""
    if target > up[line]:
        return up[line] + 1, target, 1 if target > 0 else -1
    if -target > dn[line]:
        return target, -dn[line] - 1, 1 if target > 0 else -1
    return 0, 0, 0


# -- probes -----------------------------------------------------------------------------------
@numba.njit(cache=True)
def _probe(line, runs, state, seen, shifts, ax, new, kn, out, k):
    """Try the line's next probe position around ``PPOS``: shifts alternate up and down
    (``shifts[0]``) when ``PDIR`` is 0, and go all the way in the direction ``PDIR`` first
    (``shifts[1]``), towards the inside of the proposer's sheet.

    A known blocked cell anchors the line now (it joins ``new``); an unknown one joins
    ``out``, the cells to check. Returns the grown ``(new, kn, out, k)``.
    """
    pdir = runs[PDIR, line]
    while runs[TRIES, line] < shifts.shape[1]:
        shift = shifts[0, runs[TRIES, line]] if pdir == 0 else pdir * shifts[1, runs[TRIES, line]]
        p = _pos(runs[PPOS, line] + shift, ax.m, ax.wraps)
        runs[TRIES, line] += 1
        if p < 0:
            continue
        c = line * ax.m + p
        s = state[c]
        if s == 2:
            runs[ANC, line] = p
            runs[DN, line] = 0
            runs[UP, line] = 0
            new = append(new, kn, line)
            return new, kn + 1, out, k
        if s == 0:
            if (seen[c] & 1) == 0:
                seen[c] |= 1
                out = append(out, k, c)
                k += 1
            break
    return new, kn, out, k


@numba.njit(cache=True)
def _propose(a, b, runs, state, ax):
    """Anchored line ``a`` sets where unprobed line ``b`` probes (its ``PPOS`` and ``PDIR``):
    at the middle of ``a``'s known blocked run or, when a known free cell ends the run on
    one side, at its far end, which lies deeper in the sheet (probes at the middle
    drift to its edge)."""
    m = ax.m
    pred = runs[ANC, a] + (runs[UP, a] - runs[DN, a]) // 2
    runs[PDIR, b] = 0
    if not ax.wraps:
        hi_a, lo_a = runs[ANC, a] + runs[UP, a], runs[ANC, a] - runs[DN, a]
        free_up = hi_a + 1 < m and state[a * m + hi_a + 1] == 1
        free_dn = lo_a > 0 and state[a * m + lo_a - 1] == 1
        if free_up and not free_dn:
            pred, runs[PDIR, b] = lo_a, -1
        elif free_dn and not free_up:
            pred, runs[PDIR, b] = hi_a, 1
        pred = min(max(pred, 0), m - 1)
    runs[PPOS, b] = pred


@numba.njit(cache=True)
def _wake(anc, nbh, idx, new, kn):
    """A line (``idx`` its multi-index) that gave up probing wakes its anchored neighbours
    (they join ``new``): their runs must now reach a face. Returns ``(new, kn)``."""
    for o in range(nbh.offsets.shape[0]):
        b = neighbour(nbh, idx, o)
        if b >= 0 and anc[b] >= 0:
            new = append(new, kn, b)
            kn += 1
    return new, kn


# -- one round --------------------------------------------------------------------------------
@numba.njit(cache=True)
def _sheet_plan(sa, nbh, lines, diagonal):
    """Cells to check for one round of :class:`SheetTracer`.

    ``lines`` are the active lines (just anchored) and the lines whose probe missed;
    ``nbh`` is the line grid's neighbourhood. A line whose probe missed tries its next
    shift (:func:`_probe`) and, once it gave up, wakes its neighbours (:func:`_wake`).
    An anchored line looks at each neighbouring line: next to one that gave up its run
    must reach a face (:func:`_face_span`); an unprobed one gets a probe
    (:func:`_propose`; across one joint only, unless ``diagonal``); with an anchored
    one the runs must overlap (:func:`_meet_targets`). Returns ``(cells, anchored,
    busy)``: unknown cells to check, lines anchored on cells already known blocked,
    and anchored lines that asked for cells to extend their runs (they stay active
    until their runs overlap their neighbours').
    """
    runs, seen, state, shifts, ax = sa
    anc, dn, up, tries = runs[ANC], runs[DN], runs[UP], runs[TRIES]
    nshifts, m = shifts.shape[1], ax.m
    idx = np.zeros(nbh.shape.shape[0], dtype=np.int64)
    out, k = np.empty(64, dtype=np.int64), 0
    new, kn = np.empty(16, dtype=np.int64), 0
    busy, kb = np.empty(lines.shape[0], dtype=np.int64), 0
    for i in range(lines.shape[0]):
        a = lines[i]
        unravel_into(a, nbh.shape, idx)
        if anc[a] < 0:
            new, kn, out, k = _probe(a, runs, state, seen, shifts, ax, new, kn, out, k)
            if anc[a] < 0 and tries[a] >= nshifts and seen[a * m] < 2:
                seen[a * m] |= 2  # wakes its neighbours once
                new, kn = _wake(anc, nbh, idx, new, kn)
            continue
        k_before, wants = k, False
        _grow_run(a, anc, dn, up, state, ax)  # others' checks (floods, the surface tracer) grow runs
        for o in range(nbh.offsets.shape[0]):
            b = neighbour(nbh, idx, o)
            if b < 0:
                continue
            if anc[b] < 0 and tries[b] >= nshifts and not ax.wraps:
                lo_o, hi_o, step = _face_span(a, anc, dn, up, state, ax)
                if step != 0:
                    out, k, w = _extend(a, anc[a], lo_o, hi_o, step, state, seen, ax, out, k)
                    wants = wants or w
            elif anc[b] < 0:
                if tries[b] == 0 and (diagonal or is_face(nbh.offsets, o)):
                    _propose(a, b, runs, state, ax)
                    new, kn, out, k = _probe(b, runs, state, seen, shifts, ax, new, kn, out, k)
            else:
                dd = _signed(anc[b] - anc[a], m, ax.wraps)
                if _overlap(dd, dn[a], up[a], dn[b], up[b]):
                    continue
                _grow_run(b, anc, dn, up, state, ax)  # b's run may be stale (runs only ever grow)
                if _overlap(dd, dn[a], up[a], dn[b], up[b]):
                    continue
                go_a, target_a, go_b, target_b = _meet_targets(a, b, dd, anc, dn, up, state, ax)
                for line, go, target in ((a, go_a, target_a), (b, go_b, target_b)):
                    lo_o, hi_o, step = _span_to(line, target, dn, up)
                    if go and step != 0:
                        out, k, w = _extend(line, anc[line], lo_o, hi_o, step, state, seen, ax, out, k)
                        wants = wants or w
        if k > k_before or wants:
            busy[kb] = a
            kb += 1
    for i in range(k):
        seen[out[i]] &= 254
    return out[:k], new[:kn], busy[:kb]


@numba.njit(cache=True)
def _sheet_apply(sa, cells):
    """After the checks of a round: anchor probed lines, re-measure the known blocked runs.

    Returns ``(anchored, missed)``: lines anchored now, and lines whose probe missed
    and that have shifts left to try.
    """
    anc, dn, up, tries = sa.runs[ANC], sa.runs[DN], sa.runs[UP], sa.runs[TRIES]
    m = sa.ax.m
    anchored = np.empty(cells.shape[0], dtype=np.int64)
    missed = np.empty(cells.shape[0], dtype=np.int64)
    ka = 0
    km = 0
    for i in range(cells.shape[0]):
        line = cells[i] // m
        if anc[line] < 0:
            if sa.state[cells[i]] == 2:
                anc[line] = cells[i] - line * m
                dn[line] = 0
                up[line] = 0
                anchored[ka] = line
                ka += 1
            elif tries[line] < sa.shifts.shape[1]:
                missed[km] = line
                km += 1
    for i in range(cells.shape[0]):
        line = cells[i] // m
        if anc[line] >= 0:
            _grow_run(line, anc, dn, up, sa.state, sa.ax)
    return anchored[:ka], missed[:km]


# -- the end of a wave ------------------------------------------------------------------------
@numba.njit(cache=True)
def _is_gap(a, runs, nshifts, ax, nbh, idx):
    """Whether anchored line ``a``'s run (``idx`` its multi-index) misses a neighbour's: the
    two runs do not share a position, or the neighbour gave up probing (or never
    probed: only diagonal neighbours are anchored) and our run reaches neither face."""
    lo, hi = runs[ANC, a] - runs[DN, a], runs[ANC, a] + runs[UP, a]
    at_face = lo <= 0 or hi >= ax.m - 1
    for o in range(nbh.offsets.shape[0]):
        b = neighbour(nbh, idx, o)
        if b < 0:
            continue
        if runs[ANC, b] >= 0:
            if hi < runs[ANC, b] - runs[DN, b] or runs[ANC, b] + runs[UP, b] < lo:
                return True
        elif runs[TRIES, b] == 0 or (runs[TRIES, b] >= nshifts and not at_face):
            return True
    return False


@numba.njit(cache=True)
def _gap_lines(sa, nbh, lines):
    """The anchored ``lines`` that are gaps (:func:`_is_gap`). On a wrapping last axis no
    line counts as a gap (runs on a circle are not compared)."""
    out = np.empty(16, dtype=np.int64)
    k = 0
    if sa.ax.wraps:
        return out[:0]
    idx = np.zeros(nbh.shape.shape[0], dtype=np.int64)
    for i in range(lines.shape[0]):
        unravel_into(lines[i], nbh.shape, idx)
        if _is_gap(lines[i], sa.runs, sa.shifts.shape[1], sa.ax, nbh, idx):
            out = append(out, k, lines[i])
            k += 1
    return out[:k]


class SheetTracer:
    """Certifies C-obstacle sheets that cross the last joint's axis, a few checks per line.

    A *line* is the set of cells that share their first ``n - 1`` joint values. Two
    neighbouring lines cannot be crossed between their free parts when their known
    blocked runs overlap (full ``3^n`` neighbourhood: a free cell just below one run
    and a free cell just above the other are then at least two cells apart along the
    last axis). So a sheet of C-obstacle that crosses every line of a region needs
    only a short run of known blocked cells per line, not its surface:

    * each line gets an *anchor*, a blocked cell; anchors spread from line to
      neighbouring line by probing the same position (then shifted by up to
      ``max_shift`` cells either way when the probe is free);
    * the runs of neighbouring anchored lines are extended towards each other's
      anchor, up to their midpoint, by checking the cells between;
    * where that fails (a sheet's edge, where it leaves through a face of the grid),
      a few gap lines are left; when a wave ends, every cell of the lines around
      them is checked, so the bitmap is exact there.

    The cost is a few checks per line, about ``N^(n-1)`` for an ``N^n`` grid, where
    tracing a diagonal sheet's surface costs several times the cells of its
    Chebyshev shell on each side. Like :class:`~nopath.proof.surface.SurfaceTracer` it only chooses cells
    to check; a separation is only ever concluded from the bitmap.

    Args:
        grid: The grid (at least two joints).
        bitmap: The bitmap (read only: the caller's ``check`` records results).
        max_shift: Largest probe shift along the last axis (cells).
    """

    BYTES_PER_CELL = 1
    #: Most cells one run asks for per round and direction: runs grow a little at a
    #: time, so that they stop at the sheet's edge instead of checking free cells.
    CHUNK = 2
    #: Checks one active line asks for in a round, about (sizes rounds to the budget).
    CELLS_PER_LINE = 8
    #: Most gap lines a wave's repair completes (more means no sheet across this axis).
    MAX_GAPS = 256
    #: Times a wave's gap lines are made active again before the wave counts as ended.
    MAX_REVISITS = 8

    def __init__(self, grid: Grid, bitmap: Bitmap, max_shift: int = 8):
        if grid.ndim < 2:
            raise ValueError("SheetTracer needs at least two joints")
        self.grid = grid
        self.bitmap = bitmap
        self.m = int(grid.shape[-1])
        lines = int(np.prod(grid.shape[:-1]))
        lgrid = Grid(grid.names[:-1], grid.lower[:-1], grid.upper[:-1], grid.cells[:-1], grid.wraps[:-1])
        self._lgrid = lgrid
        self._nbh = neighbourhood(lgrid.shape, lgrid.wraps)
        #: Per line (rows :data:`ANC` ... :data:`TRIES`, see :class:`SheetArrays`); ``anc``,
        #: ``dn``, ``up``, ``ppos``, ``pdir`` and ``tries`` are views of its rows.
        self.runs = np.zeros((6, lines), dtype=np.int64)
        self.runs[ANC] = -1
        self.runs[PDIR] = 1
        self.anc, self.dn, self.up, self.ppos, self.pdir, self.tries = self.runs
        self.seen = lazy_zeros(grid.size, np.uint8)
        steps = list(range(1, min(4, max_shift) + 1)) + list(range(6, max_shift + 1, 2))
        alternating = [0] + [v for s in steps for v in (s, -s)]
        one_way_first = [0] + steps + [-s for s in steps]
        self.shifts = np.array([alternating, one_way_first], dtype=np.int64)
        self._active = np.empty(0, dtype=np.int64)
        self.rounds = 0
        self.checks = 0
        self.waves = 0  # times the active set ran empty (a candidate closed sheet)
        self._revisits, self._last_gaps = 0, -1  # gap revisits in the current wave

    def _gaps(self) -> np.ndarray:
        """Anchored lines whose run misses a neighbour's (the runs do not overlap, or the
        neighbour has no run and ours reaches no face): where the sheet may leak. Runs
        are first grown over every cell known blocked, whoever checked it."""
        lines = np.flatnonzero(self.anc >= 0)
        if lines.size == 0:
            return lines
        arrays = self._arrays()
        _grow_runs(arrays, lines)
        return _gap_lines(arrays, self._nbh, lines)

    def _repair(self, gaps: np.ndarray, check: Callable[[np.ndarray], np.ndarray], max_batch: int) -> int:
        """At the end of a wave, check every cell of the lines around the sheet's ``gaps``
        (within one line of them), so that the bitmap is exact there; returns the checks."""
        if gaps.size == 0 or gaps.size > self.MAX_GAPS:
            log.debug("sheet: %d gap lines, no repair", gaps.size)
            return 0
        lg = self._lgrid
        around = [gaps]
        cells = lg.unravel(gaps)
        for off in lg.neighbour_offsets():
            nb, valid = lg.shift(cells, off)
            around.append(lg.ravel(nb[valid]))
        lines = np.unique(np.concatenate(around))
        flat = (lines[:, None] * self.m + np.arange(self.m)[None, :]).reshape(-1)
        flat = flat[self.bitmap.state.reshape(-1)[flat] == 0]
        for lo in range(0, flat.size, max_batch):
            check(flat[lo:lo + max_batch])
        log.debug("sheet: %d gap lines, %d cells checked around them", gaps.size, flat.size)
        return int(flat.size)

    def _arrays(self) -> SheetArrays:
        """The tracer's arrays and the bitmap's state, as the kernels take them."""
        return SheetArrays(self.runs, self.seen, self.bitmap.state.reshape(-1), self.shifts,
                           LastAxis(self.m, bool(self.grid.wraps[-1]), int(self.CHUNK)))

    @property
    def front_size(self) -> int:
        """Lines waiting to spread their anchor."""
        return int(self._active.size)

    def seed(self, flat: np.ndarray, limit: int | None = None) -> None:
        """Anchor the lines of blocked cells (flat indices) that have no anchor yet.

        Args:
            flat: Cells just checked (the blocked ones seed).
            limit: Seed at most this many lines (``None``: all).
        """
        flat = np.asarray(flat, dtype=np.int64)
        state = self.bitmap.state.reshape(-1)
        flat = flat[state[flat] == 2]
        lines = flat // self.m
        keep = self.anc[lines] < 0
        lines, pos = lines[keep], flat[keep] - lines[keep] * self.m
        lines, first = np.unique(lines, return_index=True)
        if limit is not None:
            lines, first = lines[:limit], first[:limit]
        if lines.size:
            self.anc[lines] = pos[first]
            self._active = np.concatenate([self._active, lines])

    def step(self, check: Callable[[np.ndarray], np.ndarray], budget: int,
             should_stop: Callable[[], bool] | None = None, max_batch: int = 8192) -> int:
        """Run rounds until about ``budget`` cells were checked or no line is active."""
        arrays = self._arrays()
        checked = 0  # real checks
        work = 0  # checks, or CELLS_PER_LINE per line spread through known cells without a check
        while self._active.size and work < budget:
            if should_stop is not None and should_stop():
                break
            lines = np.unique(self._active)
            # about CELLS_PER_LINE checks per line: a round stays within the budget
            take = max(1, (budget - work) // self.CELLS_PER_LINE)
            lines, rest = lines[:take], lines[take:]
            cells, anchored, busy = _sheet_plan(arrays, self._nbh, lines, self._revisits > 0)
            for lo in range(0, cells.size, max_batch):
                check(cells[lo:lo + max_batch])
            new, missed = _sheet_apply(arrays, cells)
            self._active = np.concatenate([rest, anchored, new, missed, busy])
            self.rounds += 1
            checked += cells.size
            # A round through SpeedUp-blocked lines checks nothing but still costs a sort of
            # the front: charge it by its lines, so a step's time stays bounded by its budget.
            work += max(int(cells.size), int(lines.size))
            if self._active.size == 0:
                gaps = self._gaps()
                if gaps.size and self._revisits < self.MAX_REVISITS and gaps.size != self._last_gaps:
                    # lines whose runs others grew, or whose requests another line made:
                    # give them another look before calling the wave complete
                    self._revisits += 1
                    self._last_gaps = int(gaps.size)
                    self._active = gaps
                    continue
                repaired = self._repair(gaps, check, max_batch)
                checked += repaired
                work += repaired
                self.waves += 1
                self._revisits, self._last_gaps = 0, -1
        self.checks += checked
        return checked
