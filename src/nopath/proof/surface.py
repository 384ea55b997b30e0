"""Surface tracing: check the cells along the boundary of the known C-obstacle.

A separation of start and goal is a closed surface of BLOCKED cells, and when both
sides are huge (the ``wall4`` scene) the lazy floods of :mod:`nopath.proof.flood` would
check every cell of one side before closing. The tracer checks only around the
surface instead (the issue's "neighbours of known obstacle cells"; it feeds the
bitmap that Algorithm 1's ``SegmentCB`` / ``SegmentCheck`` reads):

* A **boundary cell** is a BLOCKED cell with a FREE neighbour (full ``3^n``
  neighbourhood, with wrap-around).
* **Expanding** a boundary cell checks every UNKNOWN neighbour of it. Each newly
  checked cell is then looked at: a BLOCKED one with a FREE neighbour is a new
  boundary cell; a FREE one makes its BLOCKED neighbours boundary cells.
* Expansion grows a **piece** breadth-first from its seeds: when the piece's queue
  runs empty, every boundary cell it reached has all its neighbours known, so a
  smooth separating surface it lies on is complete. That is the moment a
  segmentation of the bitmap can find the separation (:attr:`SurfaceTracer.closed_pieces`).
* Seeds come from every other check (random C-obstacle samples, their neighbours,
  the floods): boundary cells they reveal wait in a pool until a piece starts.

The tracer only chooses which cells to check; it never marks a cell itself. Every
cell it checks is recorded by the caller's ``check`` function, so the bitmap keeps
its invariant (a cell is BLOCKED only when its centre collides) and whatever the
tracer does, a separation found in the bitmap is a true one. Its cost is about the
surface's cells and their neighbours, not the volume on either side.
"""

from __future__ import annotations

import logging
from typing import Callable

import numba
import numpy as np

from nopath.cspace.bitmap import Bitmap, lazy_zeros
from nopath.cspace.grid import Grid

__all__ = ["SheetTracer", "SurfaceTracer", "collect_neighbours", "neighbour_kernel_args"]

log = logging.getLogger(__name__)

#: Marks in :attr:`SurfaceTracer.mark` (one byte per cell).
_POOL = np.uint8(1)  # a boundary cell waiting as a seed
_PIECE = np.uint8(2)  # a boundary cell in (or expanded by) a piece
_SEEN = np.uint8(4)  # scratch: neighbour already collected in this batch


def neighbour_kernel_args(grid: Grid) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(shape, wraps, offsets, strides)`` arrays for the numba neighbour kernels."""
    shape = np.array(grid.shape, dtype=np.int64)
    wraps = np.array(grid.wraps, dtype=np.bool_)
    offsets = grid.neighbour_offsets().astype(np.int64)
    strides = np.ones(grid.ndim, dtype=np.int64)
    for d in range(grid.ndim - 2, -1, -1):
        strides[d] = strides[d + 1] * shape[d + 1]
    return shape, wraps, offsets, strides


@numba.njit(cache=True)
def _neighbour(c, o, shape, wraps, offsets, strides, idx, sign=1):
    """Flat index of the cell at ``sign * offsets[o]`` from the cell whose multi-index is
    ``idx`` (``c``, its flat index, is unused), or -1 outside the grid."""
    nd = shape.shape[0]
    flat = 0
    for d in range(nd):
        v = idx[d] + sign * offsets[o, d]
        if v < 0 or v >= shape[d]:
            if wraps[d]:
                v = v % shape[d]
            else:
                return -1
        flat += v * strides[d]
    return flat


@numba.njit(cache=True)
def _unravel_into(c, strides, idx):
    rem = c
    for d in range(strides.shape[0]):
        idx[d] = rem // strides[d]
        rem -= idx[d] * strides[d]


@numba.njit(cache=True)
def _append(buf, k, value):
    """``buf`` with ``value`` stored at ``k`` (grown when full)."""
    if k == buf.shape[0]:
        grown = np.empty(2 * k + 16, dtype=buf.dtype)
        grown[:k] = buf
        buf = grown
    buf[k] = value
    return buf


@numba.njit(cache=True)
def collect_neighbours(cells, state, scratch, bit, only_unknown, shape, wraps, offsets, strides):
    """The distinct neighbours of ``cells`` (flat indices), only UNKNOWN ones when
    ``only_unknown``; ``bit`` of ``scratch`` (one byte per cell) is used and cleared."""
    idx = np.zeros(shape.shape[0], dtype=np.int64)
    out = np.empty(cells.shape[0] * offsets.shape[0], dtype=np.int64)
    k = 0
    for i in range(cells.shape[0]):
        _unravel_into(cells[i], strides, idx)
        for o in range(offsets.shape[0]):
            nb = _neighbour(cells[i], o, shape, wraps, offsets, strides, idx)
            if nb >= 0 and (state[nb] == 0 or not only_unknown) and (scratch[nb] & bit) == 0:
                scratch[nb] |= bit
                out[k] = nb
                k += 1
    for i in range(k):
        scratch[out[i]] &= ~bit
    return out[:k]


@numba.njit(cache=True)
def _new_boundary(checked, state, mark, level, shape, wraps, offsets, strides):
    """Boundary cells revealed by the cells ``checked``; they get mark ``level`` (1 or 2).

    A checked BLOCKED cell with a FREE neighbour, and the BLOCKED neighbours of a
    checked FREE cell, are boundary cells; those already marked ``level`` or above
    are skipped.
    """
    idx = np.zeros(shape.shape[0], dtype=np.int64)
    out = np.empty(16, dtype=np.int64)
    k = 0
    for i in range(checked.shape[0]):
        c = checked[i]
        s = state[c]
        if s == 0:
            continue
        if s == 2 and (mark[c] & 3) >= level:
            continue
        _unravel_into(c, strides, idx)
        for o in range(offsets.shape[0]):
            nb = _neighbour(c, o, shape, wraps, offsets, strides, idx)
            if nb < 0:
                continue
            if s == 2:
                if state[nb] == 1:
                    cand = c
                else:
                    continue
            elif state[nb] == 2 and (mark[nb] & 3) < level:
                cand = nb
            else:
                continue
            if (mark[cand] & 3) >= level:
                continue
            mark[cand] = (mark[cand] & 252) | level
            out = _append(out, k, cand)
            k += 1
            if s == 2:
                break
    return out[:k]


class _Fifo:
    """A first-in first-out queue of flat cell indices, stored as a list of arrays."""

    def __init__(self) -> None:
        self._parts: list[np.ndarray] = []
        self._head = 0
        self.size = 0

    def push(self, flat: np.ndarray) -> None:
        if flat.size:
            self._parts.append(flat)
            self.size += int(flat.size)

    def push_front(self, flat: np.ndarray) -> None:
        if flat.size:
            if self._parts and self._head:
                self._parts[0] = self._parts[0][self._head:]
                self._head = 0
            self._parts.insert(0, flat)
            self.size += int(flat.size)

    def pop(self, k: int) -> np.ndarray:
        out = []
        while k > 0 and self._parts:
            part = self._parts[0]
            take = part[self._head:self._head + k]
            out.append(take)
            k -= take.size
            self._head += take.size
            if self._head >= part.size:
                self._parts.pop(0)
                self._head = 0
        got = np.concatenate(out) if out else np.empty(0, dtype=np.int64)
        self.size -= int(got.size)
        return got


class SurfaceTracer:
    """Grows pieces of the C-obstacle's boundary by checking their cells' neighbours.

    Args:
        grid: The grid.
        bitmap: The bitmap (read only: the caller's ``check`` records results).

    Attributes:
        mark: ``uint8`` per cell (flat): 1 = waiting seed, 2 = in a piece.
        closed_pieces: Pieces whose queue ran empty (each a candidate closed surface).
        closed_checks: Checks made by the most recently closed piece.
        checks: Checks this tracer made.
    """

    BYTES_PER_CELL = 1
    #: Most seeds that wait in the pool; :meth:`notify` adds none beyond.
    MAX_POOL = 1 << 16

    def __init__(self, grid: Grid, bitmap: Bitmap):
        self.grid = grid
        self.bitmap = bitmap
        # np.zeros maps pages lazily: only the pages around the surface become resident
        self.mark = lazy_zeros(grid.size, np.uint8)
        self._args = neighbour_kernel_args(grid)
        self._pool = _Fifo()
        self._piece = _Fifo()
        self._piece_open = False
        self._piece_checks = 0
        self._ratio = float(len(self._args[2])) / 2  # unknown neighbours per expanded cell
        self.closed_pieces = 0
        self.closed_checks = 0
        self.checks = 0

    def notify(self, flat: np.ndarray) -> None:
        """Look at cells just checked by someone else: boundary cells among them become seeds.

        Skipped while :attr:`MAX_POOL` seeds wait already: a piece grows from at most
        4096 of them, and looking costs a pass over every neighbour of every cell.
        """
        flat = np.asarray(flat, dtype=np.int64)
        if flat.size and self._pool.size < self.MAX_POOL:
            # blocked cells only: a free cell's blocked neighbours were looked at when
            # they were checked, or will be when the tracer expands them
            flat = flat[self.bitmap.state.reshape(-1)[flat] == 2]
            self._pool.push(_new_boundary(flat, self.bitmap.state.reshape(-1), self.mark, 1, *self._args))

    @property
    def front_size(self) -> int:
        """Cells waiting in the open piece's queue (the pool's seeds when none is open)."""
        return self._piece.size if self._piece_open else self._pool.size

    @property
    def idle(self) -> bool:
        """No piece is open and no seed waits."""
        return not self._piece_open and self._pool.size == 0

    def _next_seed(self, k: int = 4096) -> bool:
        """Open a piece from up to ``k`` waiting seeds (one piece per seed would mean one
        tiny batch of checks each)."""
        while self._pool.size:
            seeds = self._pool.pop(k)
            seeds = seeds[(self.mark[seeds] & 3) == _POOL]
            if seeds.size:
                self.mark[seeds] = (self.mark[seeds] & 252) | _PIECE
                self._piece.push(seeds)
                self._piece_open = True
                self._piece_checks = 0
                return True
        return False

    def step(self, check: Callable[[np.ndarray], np.ndarray], budget: int,
             should_stop: Callable[[], bool] | None = None, max_batch: int = 8192) -> int:
        """Expand boundary cells until about ``budget`` cells were checked.

        Args:
            check: ``check(flat)`` checks cell centres and records them in the bitmap.
            budget: Checks this step may make.
            should_stop: Polled between batches; a true answer ends the step.
            max_batch: Most cells per call of ``check``.

        Returns:
            The number of cells checked.
        """
        state = self.bitmap.state.reshape(-1)
        checked = 0
        while checked < budget:
            if not self._piece_open and not self._next_seed():
                break
            if self._piece.size == 0:
                self._piece_open = False
                self.closed_pieces += 1
                self.closed_checks = self._piece_checks
                log.debug("surface piece closed after %d checks", self._piece_checks)
                continue
            if should_stop is not None and should_stop():
                break
            want = min(budget - checked, max_batch)
            take = int(np.clip(want / max(self._ratio, 0.05), 1, self._piece.size))
            cells = self._piece.pop(take)
            unknown = collect_neighbours(cells, state, self.mark, np.uint8(_SEEN), True, *self._args)
            self._ratio = 0.5 * self._ratio + 0.5 * unknown.size / cells.size
            for lo in range(0, unknown.size, max_batch):
                part = unknown[lo:lo + max_batch]
                check(part)
                self._piece.push(_new_boundary(part, state, self.mark, 2, *self._args))
            checked += unknown.size
            self._piece_checks += unknown.size
        self.checks += checked
        return checked


# -- sheets across the last axis --------------------------------------------------------------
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
def _free_between(line, anc, up, dn, target, state, m, last_wraps):
    """Whether a known FREE cell (or a face) lies between a line's run and ``target`` (offset)."""
    if target > up:
        for o in range(up + 1, target + 1):
            p = _pos(anc + o, m, last_wraps)
            if p < 0 or state[line * m + p] == 1:
                return True
    elif -target > dn:
        for o in range(-dn - 1, target - 1, -1):
            p = _pos(anc + o, m, last_wraps)
            if p < 0 or state[line * m + p] == 1:
                return True
    return False


@numba.njit(cache=True)
def _extend(line, anchor, lo_o, hi_o, step, state, seen, m, last_wraps, chunk, out, k):
    """Ask for up to ``chunk`` unknown cells of a line at offsets ``lo_o..hi_o`` from its
    anchor, walking from the run outwards (``step`` = +1 up, -1 down), stopping at a
    free cell or a face. Returns ``(out, k, wanted)``: the grown cell list and whether
    the line still needs an unknown cell there (also when another line of this round
    already asked for it, so that the line stays active until its run is long enough)."""
    o2 = lo_o if step == 1 else hi_o
    asked = 0
    wanted = False
    while ((step == 1 and o2 <= hi_o) or (step == -1 and o2 >= lo_o)) and asked < chunk:
        p = _pos(anchor + o2, m, last_wraps)
        if p < 0:
            break
        c = line * m + p
        s = state[c]
        if s == 1:
            break
        if s == 0:
            wanted = True
            if (seen[c] & 1) == 0:
                asked += 1
                seen[c] |= 1
                out = _append(out, k, c)
                k += 1
        o2 += step
    return out, k, wanted


@numba.njit(cache=True)
def _grow_run(line, anc, dn, up, state, m, last_wraps):
    """Grow a line's run around its anchor over the cells known blocked."""
    while up[line] + dn[line] + 1 < m:
        p = _pos(anc[line] + up[line] + 1, m, last_wraps)
        if p < 0 or state[line * m + p] != 2:
            break
        up[line] += 1
    while up[line] + dn[line] + 1 < m:
        p = _pos(anc[line] - dn[line] - 1, m, last_wraps)
        if p < 0 or state[line * m + p] != 2:
            break
        dn[line] += 1


@numba.njit(cache=True)
def _grow_runs(lines, anc, dn, up, state, m, last_wraps):
    """:func:`_grow_run` for every anchored line of ``lines``."""
    for i in range(lines.shape[0]):
        if anc[lines[i]] >= 0:
            _grow_run(lines[i], anc, dn, up, state, m, last_wraps)


@numba.njit(cache=True)
def _probe(line, anc, dn, up, ppos, pdir, tries, state, seen, m, last_wraps, shifts, new, kn, out, k):
    """Try the line's next probe position around ``ppos[line]``: shifts alternate up and
    down (``shifts[0]``) when ``pdir[line]`` is 0, and go all the way in the direction
    ``pdir[line]`` first (``shifts[1]``), towards the inside of the proposer's sheet.

    A known blocked cell anchors the line now (it joins ``new``); an unknown one joins
    ``out``, the cells to check. Returns the grown ``(new, kn, out, k)``.
    """
    while tries[line] < shifts.shape[1]:
        p = _pos(ppos[line] + (shifts[0, tries[line]] if pdir[line] == 0 else pdir[line] * shifts[1, tries[line]]),
                 m, last_wraps)
        tries[line] += 1
        if p < 0:
            continue
        c = line * m + p
        s = state[c]
        if s == 2:
            anc[line] = p
            dn[line] = 0
            up[line] = 0
            new = _append(new, kn, line)
            return new, kn + 1, out, k
        if s == 0:
            if (seen[c] & 1) == 0:
                seen[c] |= 1
                out = _append(out, k, c)
                k += 1
            break
    return new, kn, out, k


@numba.njit(cache=True)
def _overlap(dd, dn_a, up_a, dn_b, up_b):
    """Whether two runs share a position; ``dd`` is b's anchor minus a's."""
    if dd >= 0:
        return dd <= up_a + dn_b
    return -dd <= dn_a + up_b


@numba.njit(cache=True)
def _is_face(offsets, o):
    """Whether neighbour offset ``o`` changes a single index."""
    nz = 0
    for d in range(offsets.shape[1]):
        if offsets[o, d] != 0:
            nz += 1
    return nz == 1


@numba.njit(cache=True)
def _sheet_plan(lines, anc, dn, up, ppos, pdir, tries, state, seen, m, last_wraps, shape, wraps, offsets, strides,
                shifts, chunk, diagonal):
    """Cells to check for one round of :class:`SheetTracer`.

    ``lines`` are the active lines (just anchored) and the lines whose probe missed.
    A line probes its unprobed neighbours across one joint only, unless ``diagonal``.
    Returns ``(cells, anchored, busy)``: unknown cells to check, lines anchored on
    cells already known blocked, and anchored lines that asked for cells to extend
    their runs (they stay active until their runs overlap their neighbours').
    """
    nd = shape.shape[0]
    idx = np.zeros(nd, dtype=np.int64)
    out = np.empty(64, dtype=np.int64)
    k = 0
    new = np.empty(16, dtype=np.int64)
    kn = 0
    busy = np.empty(lines.shape[0], dtype=np.int64)
    kb = 0
    for i in range(lines.shape[0]):
        a = lines[i]
        k_before = k
        wants = False
        _unravel_into(a, strides, idx)
        if anc[a] < 0:
            # a missed probe: try the next shift around the proposer's anchor
            new, kn, out, k = _probe(a, anc, dn, up, ppos, pdir, tries, state, seen, m, last_wraps, shifts,
                                    new, kn, out, k)
            if anc[a] < 0 and tries[a] >= shifts.shape[1] and seen[a * m] < 2:
                # given up: wake the anchored neighbours, whose runs must now reach a face
                seen[a * m] |= 2
                for o in range(offsets.shape[0]):
                    b = _neighbour(0, o, shape, wraps, offsets, strides, idx, 1)
                    ok = b >= 0
                    if ok and anc[b] >= 0:
                        new = _append(new, kn, b)
                        kn += 1
            continue
        # cells checked by others (floods, the surface tracer) may have grown the runs
        _grow_run(a, anc, dn, up, state, m, last_wraps)
        for o in range(offsets.shape[0]):
            b = _neighbour(0, o, shape, wraps, offsets, strides, idx, 1)
            ok = b >= 0
            if not ok:
                continue
            if anc[b] < 0 and tries[b] >= shifts.shape[1] and not last_wraps:
                # a neighbour without a blocked run near ours: its cells may join our run's
                # two sides, so our run must reach a face (the nearer one)
                if anc[a] - dn[a] == 0 or anc[a] + up[a] == m - 1:
                    continue  # it does
                down = anc[a] - dn[a] <= m - 1 - (anc[a] + up[a])
                if _free_between(a, anc[a], up[a], dn[a], -anc[a] if down else m - 1 - anc[a],
                                 state, m, last_wraps):
                    down = not down  # the nearer face is cut off by a free cell: try the other
                if down:
                    lo_o, hi_o, step = -anc[a], -dn[a] - 1, -1
                else:
                    lo_o, hi_o, step = up[a] + 1, m - 1 - anc[a], 1
                out, k, w = _extend(a, anc[a], lo_o, hi_o, step, state, seen, m, last_wraps, chunk, out, k)
                wants = wants or w
                continue
            if anc[b] < 0:
                if tries[b] == 0 and (diagonal or _is_face(offsets, o)):
                    # probe at a's known blocked run (a sheet shifts least between lines
                    # that differ in one joint, so those propose first): its middle, or,
                    # when a known free cell ends the run on one side, its far end, which
                    # lies deeper in the sheet (probes at the middle drift to its edge)
                    pred = anc[a] + (up[a] - dn[a]) // 2
                    pdir[b] = 0
                    if not last_wraps:
                        hi_a, lo_a = anc[a] + up[a], anc[a] - dn[a]
                        free_up = hi_a + 1 < m and state[a * m + hi_a + 1] == 1
                        free_dn = lo_a > 0 and state[a * m + lo_a - 1] == 1
                        if free_up and not free_dn:
                            pred, pdir[b] = lo_a, -1
                        elif free_dn and not free_up:
                            pred, pdir[b] = hi_a, 1
                        pred = min(max(pred, 0), m - 1)
                    ppos[b] = pred
                    new, kn, out, k = _probe(b, anc, dn, up, ppos, pdir, tries, state, seen, m, last_wraps, shifts,
                                            new, kn, out, k)
                continue
            # both anchored: the known blocked runs must overlap; extend both to the
            # midpoint, or one of them all the way when the other meets a free cell
            dd = _signed(anc[b] - anc[a], m, last_wraps)
            if _overlap(dd, dn[a], up[a], dn[b], up[b]):
                continue
            # b's run may be stale: others' checks grow it (runs only ever grow)
            _grow_run(b, anc, dn, up, state, m, last_wraps)
            if _overlap(dd, dn[a], up[a], dn[b], up[b]):
                continue
            half = dd // 2
            stuck = _free_between(a, anc[a], up[a], dn[a], half, state, m, last_wraps)
            stuck_b = _free_between(b, anc[b], up[b], dn[b], half - dd, state, m, last_wraps)
            if stuck and stuck_b:
                continue
            for side in range(2):
                line = a if side == 0 else b
                target = half if side == 0 else half - dd  # offset from the line's anchor
                if side == 0 and stuck_b:
                    target = dd - dn[b] if dd > 0 else dd + up[b]  # reach b's run
                if side == 1 and stuck:
                    target = up[a] - dd if dd > 0 else -dn[a] - dd  # reach a's run
                if (side == 0 and stuck) or (side == 1 and stuck_b):
                    continue
                if target > up[line]:
                    lo_o, hi_o = up[line] + 1, target
                elif -target > dn[line]:
                    lo_o, hi_o = target, -dn[line] - 1
                else:
                    continue
                step = 1 if target > 0 else -1
                out, k, w = _extend(line, anc[line], lo_o, hi_o, step, state, seen, m, last_wraps, chunk, out,
                                    k)
                wants = wants or w
        if anc[a] >= 0 and (k > k_before or wants):
            busy[kb] = a
            kb += 1
    for i in range(k):
        seen[out[i]] &= 254
    return out[:k], new[:kn], busy[:kb]


@numba.njit(cache=True)
def _sheet_apply(cells, anc, dn, up, tries, state, m, last_wraps, nshifts):
    """After the checks of a round: anchor probed lines, re-measure the known blocked runs.

    Returns ``(anchored, missed)``: lines anchored now, and lines whose probe missed
    and that have shifts left to try.
    """
    anchored = np.empty(cells.shape[0], dtype=np.int64)
    missed = np.empty(cells.shape[0], dtype=np.int64)
    ka = 0
    km = 0
    for i in range(cells.shape[0]):
        line = cells[i] // m
        p = cells[i] - line * m
        if anc[line] < 0:
            if state[cells[i]] == 2:
                anc[line] = p
                dn[line] = 0
                up[line] = 0
                anchored[ka] = line
                ka += 1
            elif tries[line] < nshifts:
                missed[km] = line
                km += 1
    for i in range(cells.shape[0]):
        line = cells[i] // m
        if anc[line] >= 0:
            _grow_run(line, anc, dn, up, state, m, last_wraps)
    return anchored[:ka], missed[:km]


@numba.njit(cache=True)
def _gap_lines(lines, anc, dn, up, tries, nshifts, m, last_wraps, shape, wraps, offsets, strides):
    """The anchored ``lines`` whose run misses a neighbour's: the two runs do not share a
    position, or the neighbour gave up probing and our run reaches neither face. On a
    wrapping last axis no line counts as a gap (runs on a circle are not compared)."""
    out = np.empty(16, dtype=np.int64)
    k = 0
    if last_wraps:
        return out[:0]
    idx = np.zeros(shape.shape[0], dtype=np.int64)
    for i in range(lines.shape[0]):
        a = lines[i]
        lo, hi = anc[a] - dn[a], anc[a] + up[a]
        at_face = lo <= 0 or hi >= m - 1
        _unravel_into(a, strides, idx)
        for o in range(offsets.shape[0]):
            b = _neighbour(0, o, shape, wraps, offsets, strides, idx, 1)
            if b < 0:
                continue
            if anc[b] >= 0:
                bad = hi < anc[b] - dn[b] or anc[b] + up[b] < lo
            else:
                # never probed (only diagonal neighbours are anchored), or given up
                bad = tries[b] == 0 or (tries[b] >= nshifts and not at_face)
            if bad:
                out = _append(out, k, a)
                k += 1
                break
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
    Chebyshev shell on each side. Like :class:`SurfaceTracer` it only chooses cells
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
        self._largs = neighbour_kernel_args(lgrid)
        self.anc = np.full(lines, -1, dtype=np.int64)
        self.dn = np.zeros(lines, dtype=np.int64)
        self.up = np.zeros(lines, dtype=np.int64)
        self.ppos = np.zeros(lines, dtype=np.int64)
        self.pdir = np.ones(lines, dtype=np.int64)
        self.tries = np.zeros(lines, dtype=np.int64)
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
        state = self.bitmap.state.reshape(-1)
        wraps = bool(self.grid.wraps[-1])
        _grow_runs(lines, self.anc, self.dn, self.up, state, self.m, wraps)
        return _gap_lines(lines, self.anc, self.dn, self.up, self.tries, self.shifts.shape[1], self.m, wraps,
                          *self._largs)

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
        state = self.bitmap.state.reshape(-1)
        checked = 0  # real checks
        work = 0  # checks, or CELLS_PER_LINE per line spread through known cells without a check
        while self._active.size and work < budget:
            if should_stop is not None and should_stop():
                break
            lines = np.unique(self._active)
            # about CELLS_PER_LINE checks per line: a round stays within the budget
            take = max(1, (budget - work) // self.CELLS_PER_LINE)
            lines, rest = lines[:take], lines[take:]
            cells, anchored, busy = _sheet_plan(lines, self.anc, self.dn, self.up, self.ppos, self.pdir, self.tries, state,
                                          self.seen, self.m, bool(self.grid.wraps[-1]), *self._largs, self.shifts, self.CHUNK,
                                                self._revisits > 0)
            for lo in range(0, cells.size, max_batch):
                check(cells[lo:lo + max_batch])
            new, missed = _sheet_apply(cells, self.anc, self.dn, self.up, self.tries, state, self.m,
                                       bool(self.grid.wraps[-1]), self.shifts.shape[1])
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
