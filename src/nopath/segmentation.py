"""Connected components of the free cells (paper, ``SegmentCB`` and ``SegmentCheck``).

Connectivity is the full ``3^n`` neighbourhood, and joints without limits wrap
around, so cells on opposite faces of a wrapping axis are neighbours too.

Two implementations:

* :class:`RunSegmenter` (default): run-length union-find, compiled with numba. Free
  cells along the last axis are grouped into runs, and runs are joined with the runs of
  neighbouring lines. The work is proportional to the number of runs times
  ``(3^(n-1) - 1) / 2`` neighbour lines, not to cells times ``3^n``, and the scratch
  memory is a few bytes per run instead of 4 bytes per cell.
* :func:`scipy_connected`: ``scipy.ndimage.label`` (the paper's ``bwlabeln``) followed
  by a merge of the labels across wrap-around faces. The ``paper`` strategy uses it as
  the faithful baseline.
"""

from __future__ import annotations

import itertools

import numba
import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

__all__ = ["RunSegmenter", "scipy_connected", "component_labels", "grid_path"]


# -- numba kernels --------------------------------------------------------------------------
@numba.njit(cache=True)
def _extract_runs(free2d):
    """Runs of True along axis 1 of a ``(lines, N)`` bool array, as CSR arrays."""
    lines, n = free2d.shape
    ptr = np.zeros(lines + 1, dtype=np.int64)
    count = 0
    for line in range(lines):
        prev = False
        for k in range(n):
            cur = free2d[line, k]
            if cur and not prev:
                count += 1
            prev = cur
        ptr[line + 1] = count
    rs = np.empty(count, dtype=np.int32)
    re = np.empty(count, dtype=np.int32)
    r = 0
    for line in range(lines):
        k = 0
        while k < n:
            if free2d[line, k]:
                s = k
                while k + 1 < n and free2d[line, k + 1]:
                    k += 1
                rs[r] = s
                re[r] = k
                r += 1
            k += 1
    return ptr, rs, re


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


@numba.njit(cache=True)
def _join_runs(ptr, rs, re, line_shape, line_wraps, offsets, n_last, last_wraps):
    """Union-find over runs: join runs of neighbouring lines (and across the last axis' seam)."""
    nruns = rs.shape[0]
    parent = np.arange(nruns, dtype=np.int32)
    nd = line_shape.shape[0]
    lines = ptr.shape[0] - 1
    idx = np.zeros(nd, dtype=np.int64)
    nb = np.zeros(nd, dtype=np.int64)
    for a in range(lines):
        a0, a1 = ptr[a], ptr[a + 1]
        if a0 == a1:
            # advance the multi-index and move on
            for d in range(nd - 1, -1, -1):
                idx[d] += 1
                if idx[d] < line_shape[d]:
                    break
                idx[d] = 0
            continue
        # the same line: join across the seam of a wrapping last axis
        if last_wraps and a1 - a0 > 1 and rs[a0] == 0 and re[a1 - 1] == n_last - 1:
            _union(parent, a0, a1 - 1)
        for o in range(offsets.shape[0]):
            ok = True
            flat = 0
            for d in range(nd):
                v = idx[d] + offsets[o, d]
                if v < 0 or v >= line_shape[d]:
                    if line_wraps[d]:
                        v = v % line_shape[d]
                    else:
                        ok = False
                        break
                nb[d] = v
                flat = flat * line_shape[d] + v
            if not ok:
                continue
            b0, b1 = ptr[flat], ptr[flat + 1]
            if b0 == b1:
                continue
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
        for d in range(nd - 1, -1, -1):
            idx[d] += 1
            if idx[d] < line_shape[d]:
                break
            idx[d] = 0
    for r in range(nruns):
        parent[r] = _find(parent, r)
    return parent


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
def _bfs(free_flat, shape, wraps, offsets, start, goal):
    n = shape.shape[0]
    size = free_flat.shape[0]
    parent = np.full(size, -1, dtype=np.int64)
    queue = np.empty(size, dtype=np.int64)
    strides = np.ones(n, dtype=np.int64)
    for d in range(n - 2, -1, -1):
        strides[d] = strides[d + 1] * shape[d + 1]
    parent[start] = start
    queue[0] = start
    head, tail = 0, 1
    idx = np.zeros(n, dtype=np.int64)
    while head < tail:
        cur = queue[head]
        head += 1
        if cur == goal:
            break
        rem = cur
        for d in range(n):
            idx[d] = rem // strides[d]
            rem -= idx[d] * strides[d]
        for o in range(offsets.shape[0]):
            flat = 0
            ok = True
            for d in range(n):
                v = idx[d] + offsets[o, d]
                if v < 0 or v >= shape[d]:
                    if wraps[d]:
                        v = v % shape[d]
                    else:
                        ok = False
                        break
                flat += v * strides[d]
            if ok and free_flat[flat] and parent[flat] < 0:
                parent[flat] = cur
                queue[tail] = flat
                tail += 1
    if parent[goal] < 0:
        return np.empty(0, dtype=np.int64)
    length = 1
    cur = goal
    while cur != start:
        cur = parent[cur]
        length += 1
    path = np.empty(length, dtype=np.int64)
    cur = goal
    for k in range(length - 1, -1, -1):
        path[k] = cur
        cur = parent[cur]
    return path


# -- public API -----------------------------------------------------------------------------
def _offsets(ndim: int, *, half: bool) -> np.ndarray:
    offs = [o for o in itertools.product((-1, 0, 1), repeat=ndim) if any(o)]
    if half:
        offs = [o for o in offs if next(v for v in o if v) > 0]
    return np.array(offs, dtype=np.int64).reshape(len(offs), ndim)


class RunSegmenter:
    """Start/goal connectivity on a bitmap by run-length union-find.

    Args:
        shape: Bitmap shape ``(N_1, ..., N_n)``.
        wraps: Which axes wrap around.
    """

    #: Scratch bytes per cell in the worst case (one run per cell): run bounds and parents.
    WORST_BYTES_PER_CELL = 0.5 * (4 + 4 + 4 + 8)

    def __init__(self, shape: tuple[int, ...], wraps: tuple[bool, ...]):
        self.shape = tuple(int(s) for s in shape)
        self.wraps = tuple(bool(w) for w in wraps)
        self._line_shape = np.array(self.shape[:-1], dtype=np.int64)
        self._line_wraps = np.array(self.wraps[:-1], dtype=np.bool_)
        self._offsets = _offsets(len(self.shape) - 1, half=True)

    def _runs(self, free: np.ndarray):
        free2d = free.reshape(-1, self.shape[-1])
        ptr, rs, re = _extract_runs(free2d)
        roots = _join_runs(
            ptr, rs, re, self._line_shape, self._line_wraps, self._offsets, self.shape[-1], self.wraps[-1]
        )
        return ptr, rs, re, roots

    def _run_of(self, ptr, rs, re, cell: tuple[int, ...]) -> int:
        line = int(np.ravel_multi_index(cell[:-1], self.shape[:-1])) if len(self.shape) > 1 else 0
        k = cell[-1]
        for r in range(ptr[line], ptr[line + 1]):
            if rs[r] <= k <= re[r]:
                return r
        return -1

    def connected(self, free: np.ndarray, start: tuple[int, ...], goal: tuple[int, ...]) -> bool:
        """Whether ``start`` and ``goal`` lie in one component of ``free`` (bool, bitmap shape)."""
        if not (free[start] and free[goal]):
            return False
        ptr, rs, re, roots = self._runs(np.ascontiguousarray(free))
        return bool(roots[self._run_of(ptr, rs, re, start)] == roots[self._run_of(ptr, rs, re, goal)])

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
        for off in itertools.product((-1, 0, 1), repeat=n - 1):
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


def grid_path(free: np.ndarray, wraps: tuple[bool, ...], start: tuple[int, ...], goal: tuple[int, ...]) -> np.ndarray:
    """A shortest path of cells (``(k, n)`` multi-indices) from ``start`` to ``goal``, by BFS.

    Returns an empty ``(0, n)`` array when none exists. Costs 16 bytes per cell.
    """
    if not (free[start] and free[goal]):
        return np.empty((0, free.ndim), dtype=np.int64)
    shape = np.array(free.shape, dtype=np.int64)
    flat = _bfs(
        np.ascontiguousarray(free).reshape(-1),
        shape,
        np.array(wraps, dtype=np.bool_),
        _offsets(free.ndim, half=False),
        int(np.ravel_multi_index(start, free.shape)),
        int(np.ravel_multi_index(goal, free.shape)),
    )
    if flat.size == 0:
        return np.empty((0, free.ndim), dtype=np.int64)
    return np.stack(np.unravel_index(flat, free.shape), axis=-1)

