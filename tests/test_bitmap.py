"""nopath.cspace.bitmap: states and counters, SpeedUp boxes, prefix bitmaps, deferred boxes."""

import numpy as np
import pytest

from nopath.cspace.bitmap import BLOCKED, FREE, UNKNOWN, Bitmap, lazy_zeros
from nopath.cspace.grid import Grid


def _grid(cells=(4, 3, 5), wraps=(False, True, False)):
    return Grid(tuple(f"j{i}" for i in range(len(cells))), (0.0,) * len(cells), (1.0,) * len(cells),
                tuple(cells), tuple(wraps))


def test_states_and_counters():
    g = _grid()
    bm = Bitmap(g)
    assert bm.unknown == g.size and bm.count(UNKNOWN) == g.size
    bm.set_free(np.array([0, 1, 2]))
    bm.set_blocked(np.array([2, 3, 4]))  # cell 2 is FREE already: it stays FREE
    assert bm.state.reshape(-1)[:5].tolist() == [FREE, FREE, FREE, BLOCKED, BLOCKED]
    assert bm.unknown == g.size - 5 and bm.count(FREE) == 3 and bm.count(BLOCKED) == 2
    assert np.array_equal(bm.passable(), bm.state != BLOCKED)
    assert np.array_equal(bm.blocked_mask, bm.state == BLOCKED)
    again = Bitmap(g, bm.state)  # an existing state array: counted
    assert again.unknown == bm.unknown
    with pytest.raises(ValueError, match="uint8"):
        Bitmap(g, np.zeros(g.shape, dtype=np.int16))


def test_speedup_box_blocks_the_cells_sharing_its_axes_and_keeps_free_ones():
    g = _grid()
    bm = Bitmap(g)
    bm.set_free(np.array([int(np.ravel_multi_index((1, 2, 3), g.shape))]))
    new = bm.block_box(np.array([1, 0, 0]), (0,))  # link 1 collides: all of q_1 = 1
    assert new == 3 * 5 - 1 and bm.speedup_blocked == new
    assert np.all(bm.state[1][bm.state[1] != FREE] == BLOCKED) and bm.state[1, 2, 3] == FREE
    assert np.all(bm.state[[0, 2, 3]] == UNKNOWN)
    assert bm.block_box(np.array([1, 1, 1]), (0,)) == 0  # the same box twice
    assert bm.block_box(np.array([1, 1, 1]), (0, 1, 2)) == 0  # all axes: only the cell itself


def test_prefix_bitmaps_from_boxes_and_full_lines():
    g = _grid()
    bm = Bitmap(g)
    bm.block_box(np.array([2, 1, 0]), (0, 1))  # a blocked (q_1, q_2) prefix box
    assert bm.prefix[1][2, 1] and bm.prefix[1].sum() == 1
    assert not bm.prefix_passable(2)[2, 1] and bm.prefix_passable(2).sum() == 4 * 3 - 1
    # a line along the last joint blocked cell by cell blocks its prefix cell too
    line = np.ravel_multi_index((0, 0, np.arange(5)), g.shape)
    bm.set_blocked(line[:4])
    assert not bm.prefix[1][0, 0]
    bm.set_blocked(line[4:])
    assert bm.prefix[1][0, 0]
    # level 1 counts q_1 blocked once every (q_1, q_2) below it is
    for q2 in range(3):
        bm.block_box(np.array([3, q2, 0]), (0, 1))
    assert not bm.prefix_passable(1)[3] and bm.prefix_passable(1)[:3].all()


def test_block_prefix_cells_records_levels_and_optionally_the_state():
    g = _grid()
    bm = Bitmap(g)
    assert bm.block_prefix_cells(1, np.array([1]), write_state=False) == 0
    assert bm.prefix[0][1] and bm.prefix[1][1].all() and bm.unknown == g.size
    assert bm.block_prefix_cells(2, np.array([0]), write_state=True) == 5
    assert np.all(bm.state[0, 0] == BLOCKED) and bm.unknown == g.size - 5
    with pytest.raises(ValueError, match="k must be"):
        bm.block_prefix_cells(3, np.array([0]))
    with pytest.raises(ValueError, match="heads must be"):
        bm.block_prefix_cells(1, np.array([4]))


def test_deferred_boxes_wait_until_materialise():
    g = _grid((5, 6, 7), (False, True, False))
    now, later = Bitmap(g), Bitmap(g)
    later.defer_cells = 0
    for bm in (now, later):
        bm.set_free(np.array([3, 50, 100]))
        bm.block_box(np.array([1, 2, 3]), (2,))  # strided box: deferred
        bm.block_box(np.array([4, 0, 0]), (0,))  # link-prefix box: written at once
    assert later.deferred == 1 and later.count(BLOCKED) < now.count(BLOCKED)
    before = later.count(BLOCKED)
    assert later.materialise() == now.count(BLOCKED) - before > 0
    assert later.deferred == 0
    assert np.array_equal(now.state, later.state) and now.unknown == later.unknown


def test_lazy_zeros_is_zero_and_writable():
    small, big = lazy_zeros((10,)), lazy_zeros((1 << 23,), np.uint8)
    assert not small.any() and big.shape == (1 << 23,) and big[::4096].sum() == 0
    big[12345] = 7
    assert big[12345] == 7
