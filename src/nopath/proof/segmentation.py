"""Connected components of the free cells (paper, ``SegmentCB`` and ``SegmentCheck``).

Connectivity is the full ``3^n`` neighbourhood, and joints without limits wrap
around, so cells on opposite faces of a wrapping axis are neighbours too.

Two implementations:

* :class:`RunSegmenter` (default): run-length union-find, compiled with numba. Free
  cells along the last axis are grouped into runs, and runs are joined with the runs of
  neighbouring lines. The work is proportional to the number of runs times
  ``(3^(n-1) - 1) / 2`` neighbour lines, not to cells times ``3^n``, and the scratch
  memory is a few bytes per run instead of 4 bytes per cell. Lines that are free
  throughout are recognised eight cells at a time, and two such lines that touch
  diagonally are not joined directly when a non-empty line between them joins both.
  :meth:`RunSegmenter.connected` first searches runs from start and goal at once (a
  closed pocket ends the search after about twice its own size) and labels the whole
  grid only when that search has not answered within a share of the grid's size;
  :meth:`RunSegmenter.connected_state` reads a ``uint8`` state array directly.
* :func:`scipy_connected`: ``scipy.ndimage.label`` (the paper's ``bwlabeln``) followed
  by a merge of the labels across wrap-around faces. The ``paper`` strategy uses it as
  the faithful baseline.
"""

from __future__ import annotations

import numba
import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

from nopath.cspace.bitmap import lazy_zeros
from nopath.cspace.grid import BLOCKED
from nopath.cspace.kernels import (Neighbourhood, advance, box_offsets, neighbour, neighbour_offsets, strides,
                                   unravel_into)

__all__ = ["RunSegmenter", "scipy_connected", "component_labels", "grid_distances", "grid_path"]


# -- numba kernels --------------------------------------------------------------------------
@numba.njit(cache=True)
def _line_kinds(a2d, w2d, block):
    """Per line: 0 when every cell holds ``block``, 1 when none does, 2 otherwise.

    ``w2d`` is ``a2d`` seen as ``uint64`` words (``(lines, N / 8)``), or has no columns,
    when ``N`` is not a multiple of 8 or the array is not aligned: then bytes are read.
    """
    lines, n = a2d.shape
    nw = w2d.shape[1]
    kind = np.empty(lines, dtype=np.uint8)
    ones = np.uint64(0x0101010101010101)
    highs = np.uint64(0x8080808080808080)
    bword = ones * np.uint64(block)
    for line in range(lines):
        if nw > 0:
            all_block = True
            none_block = True
            for i in range(nw):
                w = w2d[line, i]
                if w != bword:
                    all_block = False
                x = w ^ bword
                if ((x - ones) & ~x & highs) != 0:  # a byte equals block
                    none_block = False
            kind[line] = 0 if all_block else (1 if none_block else 2)
        else:
            nb = 0
            for k in range(n):
                if a2d[line, k] == block:
                    nb += 1
            kind[line] = 0 if nb == n else (1 if nb == 0 else 2)
    return kind


@numba.njit(cache=True)
def _extract_runs(a2d, w2d, block, s_cell, g_cell):
    """Runs of passable cells along axis 1 of a ``(lines, N)`` ``uint8`` array, as CSR arrays.

    A cell is passable when its value is not ``block``, or when it is the flat cell
    ``s_cell`` or ``g_cell`` (``-1``: none). Also returns the lines' kinds: 0 empty,
    1 one run over the whole line, 2 otherwise.
    """
    lines, n = a2d.shape
    kind = _line_kinds(a2d, w2d, block)
    for c in (s_cell, g_cell):
        if c >= 0 and kind[c // n] == 0:
            kind[c // n] = 2
    ptr = np.zeros(lines + 1, dtype=np.int64)
    rs = np.empty(0, dtype=np.int32)
    re = rs
    count = 0
    for line in range(lines):
        kd = kind[line]
        if kd == 1:
            count += 1
        elif kd == 2:
            found = _scan_line(a2d, line, block, s_cell, g_cell, rs, re, 0, False)
            count += found
            if found == 1 and _scan_line(a2d, line, block, s_cell, g_cell, rs, re, -1, False) == n:
                kind[line] = 1
        ptr[line + 1] = count
    rs = np.empty(count, dtype=np.int32)
    re = np.empty(count, dtype=np.int32)
    r = 0
    for line in range(lines):
        kd = kind[line]
        if kd == 0:
            continue
        if kd == 1:
            rs[r] = 0
            re[r] = n - 1
            r += 1
            continue
        r += _scan_line(a2d, line, block, s_cell, g_cell, rs, re, r, True)
    return ptr, rs, re, kind


@numba.njit(cache=True, inline="always")
def _scan_line(a2d, line, block, s_cell, g_cell, rs, re, r, write):
    """The runs of passable cells on one line (see :func:`_extract_runs`): their number,
    written into ``rs``/``re`` from ``r`` when ``write``; with ``r == -1``, the number of
    passable cells instead."""
    n = a2d.shape[1]
    base = line * n
    special = s_cell // n == line or g_cell // n == line
    prev = False
    count = 0
    cells = 0
    for k in range(n):
        cur = a2d[line, k] != block
        if special and not cur:
            cur = base + k == s_cell or base + k == g_cell
        cells += cur
        if cur and not prev:
            if write:
                rs[r + count] = k
            count += 1
        if prev and not cur and write:
            re[r + count - 1] = k - 1
        prev = cur
    if prev and write:
        re[r + count - 1] = n - 1
    return cells if r == -1 else count


@numba.njit(cache=True, inline="always")
def _find(parent, x):
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


@numba.njit(cache=True, inline="always")
def _union(parent, a, b):
    ra = _find(parent, a)
    rb = _find(parent, b)
    if ra != rb:
        if ra < rb:
            parent[rb] = ra
        else:
            parent[ra] = rb


@numba.njit(cache=True, inline="always")
def _interior(idx, shape):
    """Whether multi-index ``idx`` lies a cell or more away from every face of ``shape``."""
    for d in range(shape.shape[0]):
        if idx[d] < 1 or idx[d] > shape[d] - 2:
            return False
    return True


@numba.njit(cache=True, inline="always")
def _join_lines(parent, rs, re, a0, a1, b0, b1, n_last, last_wraps):
    """Join the overlapping or touching runs ``a0..a1 - 1`` and ``b0..b1 - 1`` of two
    neighbouring lines (both sorted along the last axis), and, on a wrapping last axis,
    the runs that meet across its seam."""
    i, j = a0, b0
    while i < a1 and j < b1:
        if rs[i] <= re[j] + 1 and rs[j] <= re[i] + 1:
            _union(parent, i, j)
        if re[i] < re[j]:
            i += 1
        else:
            j += 1
    if last_wraps:
        if re[a1 - 1] == n_last - 1 and rs[b0] == 0:
            _union(parent, a1 - 1, b0)
        if rs[a0] == 0 and re[b1 - 1] == n_last - 1:
            _union(parent, a0, b1 - 1)


@numba.njit(cache=True)
def _join_runs(ptr, rs, re, kind, line_shape, line_wraps, offsets, first_nz, delta, dmid, n_last, last_wraps):
    """Union-find over runs: join runs of neighbouring lines (and across the last axis' seam).

    Two full lines (``kind`` 1) that are diagonal neighbours (offset with two or more
    non-zero components) are not joined directly when the line between them that
    drops the offset's first non-zero component (``first_nz``) is not empty: both are
    joined with it anyway (a full line touches every run of a neighbouring line).
    ``delta`` and ``dmid`` are the offsets' (and those lines between') flat line steps,
    used away from the faces of the line grid.
    """
    nruns = rs.shape[0]
    parent = np.arange(nruns, dtype=np.int32)
    nd = line_shape.shape[0]
    nbh = Neighbourhood(line_shape, line_wraps, offsets)
    lines = ptr.shape[0] - 1
    idx = np.zeros(nd, dtype=np.int64)
    for a in range(lines):
        a0, a1 = ptr[a], ptr[a + 1]
        if a0 == a1:
            advance(idx, line_shape)  # the multi-index of line a + 1
            continue
        # the same line: join across the seam of a wrapping last axis
        if last_wraps and a1 - a0 > 1 and rs[a0] == 0 and re[a1 - 1] == n_last - 1:
            _union(parent, a0, a1 - 1)
        full = kind[a] == 1
        interior = _interior(idx, line_shape)
        for o in range(offsets.shape[0]):
            f = first_nz[o]
            if interior:
                flat = a + delta[o]
                mid = a + dmid[o]
            else:
                flat = neighbour(nbh, idx, o)
                if flat < 0:
                    continue
                mid = neighbour(nbh, idx, o, f)
            kb = kind[flat]
            if kb == 0:
                continue
            if full and kb == 1:
                if f >= 0 and kind[mid] != 0:
                    continue
                _union(parent, a0, ptr[flat])
                continue
            _join_lines(parent, rs, re, a0, a1, ptr[flat], ptr[flat + 1], n_last, last_wraps)
        advance(idx, line_shape)
    for r in range(nruns):
        parent[r] = _find(parent, r)
    return parent


@numba.njit(cache=True, inline="always")
def _open(flat, block, s_cell, g_cell, c):
    """Whether flat cell ``c`` is passable: its value is not ``block``, or it is start or goal."""
    return flat[c] != block or c == s_cell or c == g_cell


@numba.njit(cache=True, inline="always")
def _seen(vis, c):
    return (vis[c >> 6] >> np.uint64(c & 63)) & np.uint64(1)


@numba.njit(cache=True)
def _grow(qs, ql, tail):
    if tail < qs.shape[0]:
        return qs, ql
    ns = np.empty(2 * qs.shape[0], dtype=np.int64)
    nl = np.empty(2 * qs.shape[0], dtype=np.int32)
    ns[:tail] = qs[:tail]
    nl[:tail] = ql[:tail]
    return ns, nl


@numba.njit(cache=True)
def _claim(flat, block, s_cell, g_cell, n_last, last_wraps, vis, other, base, k):
    """Mark the maximal run through cell ``base + k`` (passable, not yet seen) as seen.

    Returns ``(first cell along the line, length, whether ``other`` has seen it)``.
    A run is always marked whole, so it is seen by ``other`` iff its seed is.
    """
    met = _seen(other, base + k) != 0
    lo = k
    length = 1
    while length < n_last:
        j = lo - 1
        if j < 0:
            if not last_wraps:
                break
            j += n_last
        if not _open(flat, block, s_cell, g_cell, base + j):
            break
        lo = j
        length += 1
    hi = k
    while length < n_last:
        j = hi + 1
        if j >= n_last:
            if not last_wraps:
                break
            j -= n_last
        if not _open(flat, block, s_cell, g_cell, base + j):
            break
        hi = j
        length += 1
    j = lo
    for _ in range(length):
        c = base + j
        vis[c >> 6] |= np.uint64(1) << np.uint64(c & 63)
        j += 1
        if j == n_last:
            j = 0
    return lo, length, met


@numba.njit(cache=True)
def _window(k, length, n_last, last_wraps):
    """``(w0, wn)``: the cells ``w0 .. w0 + wn - 1`` of the last axis (``w0`` may be -1 on a
    wrapping axis) that a run starting at ``k`` of ``length`` cells touches on a
    neighbouring line."""
    if last_wraps:
        if length + 2 >= n_last:
            return 0, n_last
        return k - 1, length + 2
    w0 = max(k - 1, 0)
    return w0, min(k + length, n_last - 1) - w0 + 1


@numba.njit(cache=True, inline="always")
def _expand(flat, block, s_cell, g_cell, n_last, last_wraps, vis, other, nbh, idx, k, length, qs, ql, tail):
    """One step of :func:`_bidirectional`: claim the runs of the neighbouring lines (of line
    multi-index ``idx``) that the run at ``k`` of ``length`` cells touches, and queue them
    in ``qs``/``ql`` from ``tail``. Returns ``(qs, ql, tail, work, met)``: ``work`` cells
    read, and whether a run seen by ``other`` was reached. The run's own line holds
    nothing more: runs are maximal (across the seam too)."""
    w0, wn = _window(k, length, n_last, last_wraps)
    work = 0
    for o in range(nbh.offsets.shape[0]):
        flat_line = neighbour(nbh, idx, o)
        if flat_line < 0:
            continue
        base = flat_line * n_last
        work += wn
        for i in range(wn):
            j = w0 + i
            if j < 0:
                j += n_last
            elif j >= n_last:
                j -= n_last
            c = base + j
            if _seen(vis, c) != 0 or not _open(flat, block, s_cell, g_cell, c):
                continue
            lo, ln, m = _claim(flat, block, s_cell, g_cell, n_last, last_wraps, vis, other, base, j)
            if m:
                return qs, ql, tail, work, True
            qs, ql = _grow(qs, ql, tail)
            qs[tail] = base + lo
            ql[tail] = ln
            tail += 1
    return qs, ql, tail, work, False


@numba.njit(cache=True)
def _bidirectional(flat, block, line_shape, line_wraps, offsets, n_last, last_wraps, s_cell, g_cell,
                   vis_s, vis_g, budget):
    """Breadth-first search over runs from the start's run and the goal's run at once.

    The side that has done less work so far takes the next step, so a closed pocket
    is exhausted after about twice its own work. Returns 1 (connected), 0 (separated)
    or -1 (``budget`` cell reads spent without an answer).
    """
    nd = line_shape.shape[0]
    nbh = Neighbourhood(line_shape, line_wraps, offsets)
    qs_s = np.empty(1024, dtype=np.int64)
    ql_s = np.empty(1024, dtype=np.int32)
    qs_g = np.empty(1024, dtype=np.int64)
    ql_g = np.empty(1024, dtype=np.int32)
    k0 = s_cell % n_last
    lo, length, met = _claim(flat, block, s_cell, g_cell, n_last, last_wraps, vis_s, vis_g, s_cell - k0, k0)
    qs_s[0] = s_cell - k0 + lo
    ql_s[0] = length
    k0 = g_cell % n_last
    lo, length, met = _claim(flat, block, s_cell, g_cell, n_last, last_wraps, vis_g, vis_s, g_cell - k0, k0)
    if met:
        return 1
    qs_g[0] = g_cell - k0 + lo
    ql_g[0] = length
    head_s, tail_s, head_g, tail_g = 0, 1, 0, 1
    work_s, work_g = 0, 0
    idx = np.zeros(nd, dtype=np.int64)
    while True:
        if head_s == tail_s or head_g == tail_g:
            return 0
        if work_s + work_g > budget:
            return -1
        side_s = work_s <= work_g
        if side_s:
            start = qs_s[head_s]
            length = ql_s[head_s]
            head_s += 1
            vis, other = vis_s, vis_g
        else:
            start = qs_g[head_g]
            length = ql_g[head_g]
            head_g += 1
            vis, other = vis_g, vis_s
        unravel_into(start // n_last, line_shape, idx)
        if side_s:
            qs_s, ql_s, tail_s, work, met = _expand(flat, block, s_cell, g_cell, n_last, last_wraps, vis, other, nbh,
                                                    idx, start % n_last, length, qs_s, ql_s, tail_s)
            work_s += work + 1
        else:
            qs_g, ql_g, tail_g, work, met = _expand(flat, block, s_cell, g_cell, n_last, last_wraps, vis, other, nbh,
                                                    idx, start % n_last, length, qs_g, ql_g, tail_g)
            work_g += work + 1
        if met:
            return 1


@numba.njit(cache=True)
def _paint(ptr, rs, re, roots, n_last):
    lines = ptr.shape[0] - 1
    out = np.zeros((lines, n_last), dtype=np.int32)
    for line in range(lines):
        for r in range(ptr[line], ptr[line + 1]):
            lab = roots[r] + 1
            for k in range(rs[r], re[r] + 1):
                out[line, k] = lab
    return out


@numba.njit(cache=True)
def _bfs(free_flat, shape, wraps, offsets, start, goal, forbidden, max_expanded, came):
    # forbidden: sorted keys cell * len(offsets) + o of the steps (cell, offsets[o]) not to take;
    # max_expanded: most cells expanded (-1: no limit), beyond which [-1] is returned;
    # came: per cell, the offset that first reached it (filled with its largest value: not
    # reached); offsets come in pairs o, len - 1 - o of opposite steps
    n = shape.shape[0]
    k_off = offsets.shape[0]
    n_forbidden = forbidden.shape[0]
    size = free_flat.shape[0]
    nbh = Neighbourhood(shape, wraps, offsets)
    unseen = came[start]
    queue = np.empty(size, dtype=np.int64)
    came[start] = unseen - 1
    queue[0] = start
    head, tail = 0, 1
    idx = np.zeros(n, dtype=np.int64)
    while head < tail:
        cur = queue[head]
        head += 1
        if cur == goal:
            break
        if max_expanded >= 0 and head > max_expanded:
            return np.full(1, -1, dtype=np.int64)
        unravel_into(cur, shape, idx)
        for o in range(offsets.shape[0]):
            flat = neighbour(nbh, idx, o)
            if flat >= 0 and free_flat[flat] and came[flat] == unseen:
                if n_forbidden:
                    key = cur * k_off + o
                    at = np.searchsorted(forbidden, key)
                    if at < n_forbidden and forbidden[at] == key:
                        continue
                came[flat] = o
                queue[tail] = flat
                tail += 1
    if came[goal] == unseen:
        return np.empty(0, dtype=np.int64)
    # walk back from the goal: the opposite of the step that reached each cell
    length = 1
    cur = goal
    while cur != start:
        unravel_into(cur, shape, idx)
        cur = neighbour(nbh, idx, k_off - 1 - came[cur])
        queue[length] = cur
        length += 1
    path = np.empty(length, dtype=np.int64)
    path[length - 1] = goal
    for k in range(1, length):
        path[length - 1 - k] = queue[k]
    return path


@numba.njit(cache=True)
def _bfs_distances(free_flat, shape, wraps, offsets, source):
    n = shape.shape[0]
    size = free_flat.shape[0]
    nbh = Neighbourhood(shape, wraps, offsets)
    dist = np.full(size, -1, dtype=np.int32)
    queue = np.empty(size, dtype=np.int64)
    dist[source] = 0
    queue[0] = source
    head, tail = 0, 1
    idx = np.zeros(n, dtype=np.int64)
    while head < tail:
        cur = queue[head]
        head += 1
        unravel_into(cur, shape, idx)
        for o in range(offsets.shape[0]):
            flat = neighbour(nbh, idx, o)
            if flat >= 0 and free_flat[flat] and dist[flat] < 0:
                dist[flat] = dist[cur] + 1
                queue[tail] = flat
                tail += 1
    return dist


# -- public API -----------------------------------------------------------------------------
def _as_uint8(values: np.ndarray) -> np.ndarray:
    values = np.ascontiguousarray(values)
    return values.view(np.uint8) if values.dtype == np.bool_ else values


class RunSegmenter:
    """Start/goal connectivity on a bitmap by run-length union-find.

    Args:
        shape: Bitmap shape ``(N_1, ..., N_n)``.
        wraps: Which axes wrap around.
    """

    #: Scratch bytes per cell in the worst case (one run per cell): run bounds and parents.
    #: (The search before it holds two visited bits per cell, freed before the labelling.)
    WORST_BYTES_PER_CELL = 0.5 * (4 + 4 + 4 + 8)
    #: Cell reads (per cell of the grid) the bidirectional run search may spend before
    #: :meth:`connected` falls back to labelling the whole grid by union-find.
    SEARCH_BUDGET = 0.02

    def __init__(self, shape: tuple[int, ...], wraps: tuple[bool, ...]):
        self.shape = tuple(int(s) for s in shape)
        self.wraps = tuple(bool(w) for w in wraps)
        self._line_shape = np.array(self.shape[:-1], dtype=np.int64)
        self._line_wraps = np.array(self.wraps[:-1], dtype=np.bool_)
        self._offsets = neighbour_offsets(len(self.shape) - 1, half=True)
        self._full_offsets = neighbour_offsets(len(self.shape) - 1)
        # per half offset: its first non-zero component where it has two or more, else -1
        nz = self._offsets != 0
        self._first_nz = (np.where(nz.sum(axis=1) >= 2, np.argmax(nz, axis=1), -1).astype(np.int64)
                          if nz.size else np.full(len(self._offsets), -1, dtype=np.int64))
        line_strides = strides(self.shape[:-1])
        mid_offsets = self._offsets.copy()
        mid_offsets[self._first_nz >= 0, self._first_nz[self._first_nz >= 0]] = 0
        self._delta = (self._offsets @ line_strides).astype(np.int64)
        self._dmid = (mid_offsets @ line_strides).astype(np.int64)
        #: Which method answered the last :meth:`connected` call: ``"search"`` or ``"union_find"``.
        self.last_method: str | None = None

    def _runs(self, values: np.ndarray, block: int = 0, s_cell: int = -1, g_cell: int = -1):
        a2d = _as_uint8(values).reshape(-1, self.shape[-1])
        n = a2d.shape[1]
        if n % 8 == 0 and a2d.ctypes.data % 8 == 0:
            w2d = a2d.view(np.uint64)
        else:
            w2d = np.empty((a2d.shape[0], 0), dtype=np.uint64)
        ptr, rs, re, kind = _extract_runs(a2d, w2d, np.uint8(block), s_cell, g_cell)
        roots = _join_runs(
            ptr, rs, re, kind, self._line_shape, self._line_wraps, self._offsets, self._first_nz,
            self._delta, self._dmid, self.shape[-1], self.wraps[-1]
        )
        return ptr, rs, re, roots

    def _run_of(self, ptr, rs, re, cell: tuple[int, ...]) -> int:
        line = int(np.ravel_multi_index(cell[:-1], self.shape[:-1])) if len(self.shape) > 1 else 0
        k = cell[-1]
        for r in range(ptr[line], ptr[line + 1]):
            if rs[r] <= k <= re[r]:
                return r
        return -1

    def _connected(self, values: np.ndarray, block: int, start, goal, s_over: bool) -> bool:
        values = _as_uint8(values)
        s_cell = int(np.ravel_multi_index(tuple(start), self.shape))
        g_cell = int(np.ravel_multi_index(tuple(goal), self.shape))
        flat = values.reshape(-1)
        budget = int(self.SEARCH_BUDGET * flat.size)
        self.last_method = "search"
        if budget > 0:
            words = (flat.size + 63) // 64
            found = _bidirectional(
                flat, np.uint8(block), self._line_shape, self._line_wraps, self._full_offsets,
                self.shape[-1], self.wraps[-1], s_cell, g_cell,
                lazy_zeros((words,), np.uint64), lazy_zeros((words,), np.uint64), budget,
            )
            if found >= 0:
                return bool(found)
        self.last_method = "union_find"
        over_s, over_g = (s_cell, g_cell) if s_over else (-1, -1)
        ptr, rs, re, roots = self._runs(values, block, over_s, over_g)
        return bool(roots[self._run_of(ptr, rs, re, start)] == roots[self._run_of(ptr, rs, re, goal)])

    def connected(self, free: np.ndarray, start: tuple[int, ...], goal: tuple[int, ...]) -> bool:
        """Whether ``start`` and ``goal`` lie in one component of ``free`` (bool, bitmap shape)."""
        if not (free[start] and free[goal]):
            return False
        return self._connected(free, 0, start, goal, False)

    def connected_state(self, state: np.ndarray, start: tuple[int, ...], goal: tuple[int, ...],
                        blocked: int = BLOCKED) -> bool:
        """:meth:`connected` on the cells of a ``uint8`` state array whose value is not
        ``blocked``, with ``start`` and ``goal`` passable whatever their state.

        Reads the state directly: no boolean mask of the grid's size is built.
        """
        state = np.asarray(state)
        if state.dtype != np.uint8 or state.shape != self.shape:
            raise ValueError(f"state must be a uint8 array of shape {self.shape}, got {state.dtype} {state.shape}")
        return self._connected(state, blocked, start, goal, True)

    def labels(self, free: np.ndarray) -> tuple[np.ndarray, int]:
        """Component labels (0 for blocked cells, 1..k for components) and their count."""
        ptr, rs, re, roots = self._runs(np.ascontiguousarray(free))
        _, dense = np.unique(roots, return_inverse=True)
        lab = _paint(ptr, rs, re, dense.astype(np.int32), self.shape[-1])
        return lab.reshape(self.shape), int(dense.max() + 1) if dense.size else 0


def component_labels(free: np.ndarray, wraps: tuple[bool, ...]) -> tuple[np.ndarray, int]:
    """Labels of the free components of ``free`` (0 = blocked), with wrap-around."""
    return RunSegmenter(free.shape, wraps).labels(free)


def scipy_connected(free: np.ndarray, wraps: tuple[bool, ...], start: tuple[int, ...], goal: tuple[int, ...]) -> bool:
    """Start/goal connectivity with ``scipy.ndimage.label`` and a merge across wrap faces.

    This relabels the whole bitmap, as the paper's MATLAB ``bwlabeln`` does; it costs
    about 4 bytes per cell of labels.
    """
    if not (free[start] and free[goal]):
        return False
    n = free.ndim
    lab, count = ndimage.label(free, structure=np.ones((3,) * n, dtype=bool))
    if lab[start] == lab[goal]:
        return True
    edges_a, edges_b = [], []
    for axis in range(n):
        if not wraps[axis]:
            continue
        lo = np.take(lab, 0, axis=axis)
        hi = np.take(lab, free.shape[axis] - 1, axis=axis)
        others = [d for d in range(n) if d != axis]
        for off in box_offsets(n - 1):
            shifted = hi
            sl_lo = [slice(None)] * (n - 1)
            for k, (d, o) in enumerate(zip(others, off)):
                if o == 0:
                    continue
                if wraps[d]:
                    shifted = np.roll(shifted, -o, axis=k)
                else:
                    m = free.shape[d]
                    # pair lo[i] with hi[i + o]
                    shifted = np.take(shifted, np.arange(max(o, 0), m + min(o, 0)), axis=k)
                    sl_lo[k] = slice(max(-o, 0), m + min(-o, 0))
            a = lo[tuple(sl_lo)]
            both = (a > 0) & (shifted > 0)
            edges_a.append(a[both].ravel())
            edges_b.append(shifted[both].ravel())
    if not edges_a:
        return False
    ea, eb = np.concatenate(edges_a), np.concatenate(edges_b)
    g = sparse.coo_matrix((np.ones(ea.size, dtype=np.int8), (ea, eb)), shape=(count + 1, count + 1))
    _, comp = csgraph.connected_components(g, directed=False)
    return bool(comp[lab[start]] == comp[lab[goal]])


def grid_path(free: np.ndarray, wraps: tuple[bool, ...], start: tuple[int, ...], goal: tuple[int, ...],
              forbidden: np.ndarray | None = None, max_expanded: int | None = None) -> np.ndarray | None:
    """A shortest path of cells (``(k, n)`` multi-indices) from ``start`` to ``goal``, by BFS.

    Args:
        free: Boolean array of the cells the path may use.
        wraps: Whether each axis wraps around.
        start: Start cell.
        goal: Goal cell.
        forbidden: ``(m, 2)`` flat cell indices ``(a, b)`` of neighbour steps the path
            must not take (in that direction; give both to forbid both); pairs that are
            not neighbours are ignored.
        max_expanded: Most cells the search may expand (each visits its ``3^n - 1``
            neighbours); ``None``: no limit.

    Returns an empty ``(0, n)`` array when none exists, ``None`` when the search reached
    ``max_expanded`` first. Costs 9 bytes per cell (17 in 6 or more dimensions), of which
    only 1 (2) is written in full.
    """
    if not (free[start] and free[goal]):
        return np.empty((0, free.ndim), dtype=np.int64)
    shape = np.array(free.shape, dtype=np.int64)
    offsets = neighbour_offsets(free.ndim)
    kind = np.uint8 if len(offsets) < 254 else np.uint16  # offsets and two markers: unseen, start
    came = np.full(free.size, np.iinfo(kind).max, dtype=kind)
    flat = _bfs(
        np.ascontiguousarray(free).reshape(-1),
        shape,
        np.array(wraps, dtype=np.bool_),
        offsets,
        int(np.ravel_multi_index(start, free.shape)),
        int(np.ravel_multi_index(goal, free.shape)),
        _step_keys(forbidden, free.shape, wraps, offsets),
        -1 if max_expanded is None else max(0, int(max_expanded)),
        came,
    )
    if flat.size == 1 and flat[0] < 0:
        return None
    if flat.size == 0:
        return np.empty((0, free.ndim), dtype=np.int64)
    return np.stack(np.unravel_index(flat, free.shape), axis=-1)


def _step_keys(steps: np.ndarray | None, shape: tuple[int, ...], wraps: tuple[bool, ...],
               offsets: np.ndarray) -> np.ndarray:
    """Sorted keys ``a * len(offsets) + o`` of the neighbour steps ``(a, b)`` (flat cells) for :func:`_bfs`."""
    if steps is None or len(steps) == 0:
        return np.empty(0, dtype=np.int64)
    steps = np.asarray(steps, dtype=np.int64).reshape(-1, 2)
    a = np.stack(np.unravel_index(steps[:, 0], shape), axis=-1)
    b = np.stack(np.unravel_index(steps[:, 1], shape), axis=-1)
    delta = b - a
    n_cells = np.asarray(shape)
    # a step across a wrapping axis' ends is +-1, the short way round
    delta = np.where(np.asarray(wraps) & (np.abs(delta) > 1), delta - np.sign(delta) * n_cells, delta)
    ok = np.all(np.abs(delta) <= 1, axis=1) & np.any(delta != 0, axis=1)
    # offsets are {-1, 0, 1}^n without zero in product order: base-3 digits, zero skipped
    code = (delta[ok] + 1) @ (3 ** np.arange(len(shape) - 1, -1, -1))
    o = np.where(code > (3 ** len(shape)) // 2, code - 1, code)
    return np.unique(steps[ok, 0] * len(offsets) + o)


def grid_distances(free: np.ndarray, wraps: tuple[bool, ...], source: tuple[int, ...]) -> np.ndarray:
    """Steps of a shortest path of ``free`` cells from ``source`` to every cell (full
    ``3^n`` neighbourhood, wrap-around; cells), ``-1`` where none leads; by BFS.

    ``source`` counts as free. Costs 12 bytes per cell.
    """
    flat_free = np.ascontiguousarray(free).reshape(-1).copy()
    src = int(np.ravel_multi_index(source, free.shape))
    flat_free[src] = True
    dist = _bfs_distances(flat_free, np.array(free.shape, dtype=np.int64), np.array(wraps, dtype=np.bool_),
                          neighbour_offsets(free.ndim), src)
    return dist.reshape(free.shape)
