"""Index and neighbourhood arithmetic of the C-space grid: the one home of it.

Every module that walks the grid cell by cell (the surface and sheet tracers, the
floods, the segmentation, the A* baseline) uses these numba kernels and the numpy
set-up that feeds them, so that all of them agree on three conventions:

* **Flat indices** are row-major (C order): multi-index ``(i_1, ..., i_n)`` of a grid
  of shape ``(N_1, ..., N_n)`` is cell ``(...(i_1 N_2 + i_2) N_3 + ...) N_n + i_n``, as
  ``numpy.ravel_multi_index`` numbers it.
* **The full neighbourhood** of a cell is the ``3^n - 1`` offsets of ``{-1, 0, 1}^n``
  other than zero, in ``itertools.product`` order. Kernels visit neighbours in that
  order, and the order fixes which cells are checked first, so it is part of the
  behaviour. A **face neighbour** differs from the cell in one index only.
* **Wrap-around**: on an axis without joint limits index ``N_i`` is index ``0`` and
  ``-1`` is ``N_i - 1``; a step off either end of a bounded axis leaves the grid (the
  kernels answer ``-1``).

Units: every index, offset and distance here counts cells.
"""

from __future__ import annotations

import itertools
from typing import NamedTuple

import numba
import numpy as np

__all__ = [
    "Neighbourhood",
    "advance",
    "append",
    "box_offsets",
    "chebyshev",
    "chebyshev_to",
    "collect_neighbours",
    "is_face",
    "neighbour",
    "neighbour_offsets",
    "neighbourhood",
    "strides",
    "unravel_into",
]


# -- set-up (numpy) ---------------------------------------------------------------------------
def box_offsets(ndim: int) -> np.ndarray:
    """All ``3^n`` offsets of ``{-1, 0, 1}^n``, zero included, as a ``(3^n, n)`` int64 array
    in ``itertools.product`` order (cells)."""
    offs = list(itertools.product((-1, 0, 1), repeat=ndim))
    return np.array(offs, dtype=np.int64).reshape(len(offs), ndim)


def neighbour_offsets(ndim: int, *, half: bool = False) -> np.ndarray:
    """The ``3^n - 1`` offsets of the full neighbourhood, an ``(3^n - 1, n)`` int64 array (cells).

    Args:
        ndim: Number of axes ``n`` (0 gives a ``(0, 0)`` array).
        half: Keep only the ``(3^n - 1) / 2`` offsets whose first non-zero component is
            ``+1``: one of each pair ``o, -o`` (for joining each pair of neighbours once).
    """
    offs = box_offsets(ndim)
    offs = offs[np.any(offs != 0, axis=1)]
    if half and offs.size:
        first = offs[np.arange(len(offs)), np.argmax(offs != 0, axis=1)]
        offs = offs[first > 0]
    return offs.reshape(len(offs), ndim)


def strides(shape) -> np.ndarray:
    """Row-major strides of a grid of ``shape``: the flat step of one cell along each axis (cells)."""
    out = np.ones(len(shape), dtype=np.int64)
    for d in range(len(shape) - 2, -1, -1):
        out[d] = out[d + 1] * int(shape[d + 1])
    return out


class Neighbourhood(NamedTuple):
    """A grid's neighbourhood, as the numba kernels take it (one argument).

    Attributes:
        shape: ``int64`` cells per axis.
        wraps: ``bool`` per axis: whether it wraps around.
        offsets: ``int64`` ``(k, n)`` offsets to visit, in order (cells).
    """

    shape: np.ndarray
    wraps: np.ndarray
    offsets: np.ndarray


def neighbourhood(shape, wraps, *, half: bool = False) -> Neighbourhood:
    """The :class:`Neighbourhood` of a grid of ``shape`` whose axes ``wraps``.

    Args:
        shape: Cells per axis.
        wraps: Whether each axis wraps around.
        half: Only one offset of each pair ``o, -o`` (see :func:`neighbour_offsets`).
    """
    return Neighbourhood(np.array(tuple(shape), dtype=np.int64).reshape(-1),
                         np.array(tuple(wraps), dtype=np.bool_).reshape(-1),
                         neighbour_offsets(len(tuple(shape)), half=half))


# -- kernels (numba) --------------------------------------------------------------------------
@numba.njit(cache=True)
def unravel_into(flat, shape, idx):
    """Write the multi-index of flat cell ``flat`` of a grid of ``shape`` into ``idx``."""
    rem = flat
    for d in range(shape.shape[0] - 1, -1, -1):
        idx[d] = rem % shape[d]
        rem //= shape[d]


@numba.njit(cache=True)
def advance(idx, shape):
    """Step multi-index ``idx`` to the next cell in flat (row-major) order, in place;
    past the last cell it wraps to the first."""
    for d in range(shape.shape[0] - 1, -1, -1):
        idx[d] += 1
        if idx[d] < shape[d]:
            break
        idx[d] = 0


@numba.njit(cache=True)
def neighbour(nbh, idx, o, keep=-1):
    """Flat index of the cell at ``nbh.offsets[o]`` from multi-index ``idx``, or -1 when it
    leaves a bounded axis. Axis ``keep`` (when ``>= 0``) keeps ``idx``'s value."""
    shape, wraps, offsets = nbh.shape, nbh.wraps, nbh.offsets
    flat = 0
    for d in range(shape.shape[0]):
        v = idx[d] + (offsets[o, d] if d != keep else 0)
        if v < 0 or v >= shape[d]:
            if wraps[d]:
                v = v % shape[d]
            else:
                return -1
        flat = flat * shape[d] + v
    return flat


@numba.njit(cache=True)
def is_face(offsets, o):
    """Whether offset ``offsets[o]`` changes a single index (a face neighbour)."""
    nz = 0
    for d in range(offsets.shape[1]):
        if offsets[o, d] != 0:
            nz += 1
    return nz == 1


@numba.njit(cache=True)
def chebyshev(a, b, shape, wraps):
    """Chebyshev distance between multi-indices ``a`` and ``b`` (cells), the short way
    round on wrapping axes: the fewest steps of the full neighbourhood between them."""
    h = 0
    for d in range(shape.shape[0]):
        x = abs(a[d] - b[d])
        if wraps[d] and shape[d] - x < x:
            x = shape[d] - x
        if x > h:
            h = x
    return h


@numba.njit(cache=True)
def chebyshev_to(flat, target, shape, wraps):
    """:func:`chebyshev` from each flat cell of ``flat`` to multi-index ``target`` (cells)."""
    idx = np.zeros(shape.shape[0], dtype=np.int64)
    out = np.empty(flat.shape[0], dtype=np.int64)
    for i in range(flat.shape[0]):
        unravel_into(flat[i], shape, idx)
        out[i] = chebyshev(idx, target, shape, wraps)
    return out


@numba.njit(cache=True)
def append(buf, k, value):
    """``buf`` with ``value`` stored at ``k``; a copy twice as large (plus 16) when full."""
    if k == buf.shape[0]:
        grown = np.empty(2 * k + 16, dtype=buf.dtype)
        grown[:k] = buf
        buf = grown
    buf[k] = value
    return buf


@numba.njit(cache=True)
def collect_neighbours(cells, state, scratch, bit, only_unknown, nbh):
    """The distinct neighbours of ``cells`` (flat indices), in visiting order.

    Args:
        cells: Flat cells whose neighbours are wanted.
        state: Flat ``uint8`` bitmap state (0 = UNKNOWN).
        scratch: One byte per cell; bit ``bit`` of it is used and cleared again.
        bit: The scratch bit (``uint8``).
        only_unknown: Keep only UNKNOWN neighbours.
        nbh: The grid's :class:`Neighbourhood`.
    """
    idx = np.zeros(nbh.shape.shape[0], dtype=np.int64)
    out = np.empty(cells.shape[0] * nbh.offsets.shape[0], dtype=np.int64)
    k = 0
    for i in range(cells.shape[0]):
        unravel_into(cells[i], nbh.shape, idx)
        for o in range(nbh.offsets.shape[0]):
            nb = neighbour(nbh, idx, o)
            if nb >= 0 and (state[nb] == 0 or not only_unknown) and (scratch[nb] & bit) == 0:
                scratch[nb] |= bit
                out[k] = nb
                k += 1
    for i in range(k):
        scratch[out[i]] &= ~bit
    return out[:k]
