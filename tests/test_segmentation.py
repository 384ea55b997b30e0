import itertools

import numpy as np
import pytest

from ground_truth import bfs_labels
from nopath.segmentation import RunSegmenter, component_labels, grid_path, scipy_connected


def _same_partition(a: np.ndarray, b: np.ndarray) -> bool:
    """Two labellings describe the same components (labels may be permuted)."""
    if not np.array_equal(a > 0, b > 0):
        return False
    pairs = set(zip(a[a > 0].tolist(), b[b > 0].tolist()))
    return len(pairs) == len({p[0] for p in pairs}) == len({p[1] for p in pairs})


CASES = [
    ((7,), (True,)),
    ((7,), (False,)),
    ((5, 6), (True, True)),
    ((5, 6), (False, True)),
    ((6, 5), (True, False)),
    ((4, 5, 3), (True, False, True)),
    ((3, 4, 5), (False, False, False)),
    ((3, 3, 4, 3), (True, True, False, True)),
    ((4, 3, 3, 3, 3), (False, True, True, False, True)),
]


@pytest.mark.parametrize("shape,wraps", CASES)
@pytest.mark.parametrize("density", [0.35, 0.55, 0.75])
def test_labels_match_bfs(shape, wraps, density):
    rng = np.random.default_rng(hash((shape, wraps, density)) % 2**32)
    for _ in range(8):
        free = rng.random(shape) < density
        truth = bfs_labels(free, wraps)
        ours, count = component_labels(free, wraps)
        assert _same_partition(truth, ours)
        assert count == truth.max()


@pytest.mark.parametrize("shape,wraps", CASES)
def test_connectivity_matches_bfs(shape, wraps):
    rng = np.random.default_rng(7)
    seg = RunSegmenter(shape, wraps)
    cells = list(itertools.product(*(range(n) for n in shape)))
    for _ in range(10):
        free = rng.random(shape) < 0.5
        truth = bfs_labels(free, wraps)
        for _ in range(5):
            s, g = (cells[i] for i in rng.choice(len(cells), 2))
            expected = bool(free[s] and free[g] and truth[s] == truth[g])
            assert seg.connected(free, s, g) == expected
            assert scipy_connected(free, wraps, s, g) == expected
            path = grid_path(free, wraps, s, g)
            assert (len(path) > 0) == expected
            if expected:
                assert tuple(path[0]) == s and tuple(path[-1]) == g
                assert all(free[tuple(c)] for c in path)


def test_wraparound_joins_opposite_faces_and_corners():
    free = np.zeros((5, 5), dtype=bool)
    free[0, 0] = True
    free[4, 4] = True  # diagonal neighbour of (0, 0) across both seams
    assert RunSegmenter((5, 5), (True, True)).connected(free, (0, 0), (4, 4))
    assert not RunSegmenter((5, 5), (True, False)).connected(free, (0, 0), (4, 4))
    assert not RunSegmenter((5, 5), (False, False)).connected(free, (0, 0), (4, 4))
