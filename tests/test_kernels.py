"""nopath.cspace.kernels against brute-force enumerations (independent of the kernels)."""

import itertools

import numpy as np
import pytest

from ground_truth import neighbours
from nopath.cspace import kernels as K

SHAPES = [((5,), (True,)), ((4, 3), (False, True)), ((3, 4, 5), (True, False, True)), ((3, 3, 3, 4), (False,) * 4)]


@pytest.mark.parametrize("ndim", range(0, 5))
def test_neighbour_offsets_are_the_nonzero_box_in_product_order(ndim):
    want = [o for o in itertools.product((-1, 0, 1), repeat=ndim) if any(o)]
    got = K.neighbour_offsets(ndim)
    assert got.shape == (3 ** ndim - 1, ndim) and got.dtype == np.int64
    assert [tuple(o) for o in got] == want
    half = K.neighbour_offsets(ndim, half=True)
    assert [tuple(o) for o in half] == [o for o in want if next(v for v in o if v) > 0]
    # one of each pair o, -o
    assert {tuple(o) for o in half} | {tuple(-o) for o in half} == set(want)
    assert len(half) == (3 ** ndim - 1) // 2
    assert [tuple(o) for o in K.box_offsets(ndim)] == list(itertools.product((-1, 0, 1), repeat=ndim))


@pytest.mark.parametrize("shape,wraps", SHAPES)
def test_strides_unravel_and_advance_follow_numpy(shape, wraps):
    assert np.array_equal(K.strides(shape), np.array(np.empty(shape, dtype=np.int8).strides, dtype=np.int64))
    idx = np.zeros(len(shape), dtype=np.int64)
    walker = np.zeros(len(shape), dtype=np.int64)
    for flat in range(int(np.prod(shape))):
        K.unravel_into(flat, np.array(shape, dtype=np.int64), idx)
        assert tuple(idx) == np.unravel_index(flat, shape)
        assert tuple(walker) == tuple(idx)
        K.advance(walker, np.array(shape, dtype=np.int64))
    assert not walker.any()  # past the last cell it wraps to the first


@pytest.mark.parametrize("shape,wraps", SHAPES)
def test_neighbour_and_collect_match_brute_force_with_wraparound(shape, wraps):
    nbh = K.neighbourhood(shape, wraps)
    size = int(np.prod(shape))
    idx = np.zeros(len(shape), dtype=np.int64)
    for flat in range(size):
        cell = np.unravel_index(flat, shape)
        K.unravel_into(flat, nbh.shape, idx)
        got = [K.neighbour(nbh, idx, o) for o in range(len(nbh.offsets))]
        want = []
        for off in nbh.offsets:
            v = [c + o for c, o in zip(cell, off)]
            ok = all(w or 0 <= x < n for x, n, w in zip(v, shape, wraps))
            want.append(int(np.ravel_multi_index([x % n for x, n in zip(v, shape)], shape)) if ok else -1)
        assert got == want
        # with a kept axis, that component stays
        kept = K.neighbour(nbh, idx, len(nbh.offsets) - 1, 0)
        off = nbh.offsets[-1].copy()
        off[0] = 0
        v = [c + o for c, o in zip(cell, off)]
        ok = all(w or 0 <= x < n for x, n, w in zip(v, shape, wraps))
        assert kept == (int(np.ravel_multi_index([x % n for x, n in zip(v, shape)], shape)) if ok else -1)
    rng = np.random.default_rng(len(shape))
    cells = rng.choice(size, size=min(size, 7), replace=False).astype(np.int64)
    state = rng.integers(0, 3, size=size).astype(np.uint8)
    scratch = np.zeros(size, dtype=np.uint8)
    for only_unknown in (False, True):
        got = K.collect_neighbours(cells, state, scratch, np.uint8(4), only_unknown, nbh)
        want = set()
        for c in cells:
            for nb in neighbours(np.unravel_index(c, shape), shape, wraps):
                f = int(np.ravel_multi_index(nb, shape))
                if not only_unknown or state[f] == 0:
                    want.add(f)
        assert len(got) == len(set(got.tolist())) and set(got.tolist()) == want
        assert not scratch.any()  # the scratch bit is cleared again


def test_chebyshev_takes_the_short_way_round():
    shape, wraps = np.array([10, 10], dtype=np.int64), np.array([True, False])
    a = np.array([0, 0], dtype=np.int64)
    assert K.chebyshev(a, np.array([9, 3], dtype=np.int64), shape, wraps) == 3
    assert K.chebyshev(a, np.array([9, 0], dtype=np.int64), shape, wraps) == 1
    assert K.chebyshev(a, np.array([0, 9], dtype=np.int64), shape, wraps) == 9
    flat = np.arange(100, dtype=np.int64)
    want = [max(min(abs(i // 10 - 4), 10 - abs(i // 10 - 4)), abs(i % 10 - 7)) for i in range(100)]
    assert K.chebyshev_to(flat, np.array([4, 7], dtype=np.int64), shape, wraps).tolist() == want


def test_append_grows_and_keeps_what_was_there():
    buf = np.empty(2, dtype=np.int64)
    for k in range(40):
        buf = K.append(buf, k, 3 * k)
    assert buf.shape[0] >= 40 and buf[:40].tolist() == [3 * k for k in range(40)]
