"""nopath.proof.flood: the lazy floods meet exactly when BFS connects start and goal, and a
closed flood has filled its whole free component (wrap-around and joint limits)."""

import numpy as np
import pytest

from ground_truth import bfs_labels
from nopath.cspace.bitmap import Bitmap
from nopath.cspace.grid import Grid
from nopath.proof.flood import FloodPair

CASES = [((9, 8), (True, False)), ((6, 7), (True, True)), ((5, 4, 6), (False, True, False)),
         ((4, 4, 3, 4), (True, False, True, False))]


def _run(shape, wraps, free, s, g, budget=7):
    grid = Grid(tuple(f"j{i}" for i in range(len(shape))), (0.0,) * len(shape), (1.0,) * len(shape),
                shape, wraps)
    bm = Bitmap(grid)
    checked = []

    def check(flat):
        checked.append(flat.copy())
        ok = free.reshape(-1)[flat]
        bm.set_free(flat[ok])
        bm.set_blocked(flat[~ok])

    sf, gf = (int(np.ravel_multi_index(c, shape)) for c in (s, g))
    floods = FloodPair(grid, sf, gf)
    while not (floods.met or floods.separated):
        floods.step(bm, check, budget)
    flat = np.concatenate(checked) if checked else np.empty(0, dtype=np.int64)
    return floods, flat


def _draw(rng, shape, wraps, want_connected):
    """A random free mask and two free cells, connected or not as asked (drawn until so)."""
    for _ in range(1000):
        free = rng.random(shape) < rng.choice([0.05, 0.1, 0.15, 0.25, 0.45, 0.6, 0.75])
        cells = np.argwhere(free)
        if len(cells) < 2:
            continue
        s, g = (tuple(int(v) for v in c) for c in cells[rng.choice(len(cells), 2, replace=False)])
        labels = bfs_labels(free, wraps)
        if (labels[s] == labels[g]) == want_connected:
            return free, s, g, labels
    raise AssertionError("no such problem drawn")


@pytest.mark.parametrize("shape,wraps", CASES)
@pytest.mark.parametrize("want_connected", [True, False])
def test_floods_match_bfs(shape, wraps, want_connected):
    rng = np.random.default_rng(abs(hash((shape, wraps, want_connected))) % 2**32)
    for _ in range(4):
        free, s, g, labels = _draw(rng, shape, wraps, want_connected)
        floods, checked = _run(shape, wraps, free, s, g)
        assert floods.met == want_connected
        assert floods.separated == (not want_connected)
        assert np.unique(checked).size == checked.size  # no cell is checked twice
        filled = floods.owner.reshape(shape)
        assert np.all(free[filled != 0])  # floods grow into free cells only
        if not want_connected:
            closed = floods.start if floods.start.closed else floods.goal
            seed = s if closed is floods.start else g
            component = labels == labels[seed]
            assert np.array_equal(filled == closed.mark, component)
            assert closed.filled == int(component.sum())


def test_wraparound_joins_the_seam():
    shape, wraps = (6, 5), (True, False)
    free = np.zeros(shape, dtype=bool)
    free[0, 2] = free[5, 2] = True  # neighbours only across the seam of axis 0
    floods, _ = _run(shape, wraps, free, (0, 2), (5, 2))
    assert floods.met
    floods, _ = _run(shape, (False, False), free, (0, 2), (5, 2))
    assert floods.separated and not floods.met
