import itertools

import numpy as np
import pytest

from ground_truth import bfs_labels, bfs_labels_plain
from nopath.proof.segmentation import RunSegmenter, component_labels, grid_path, scipy_connected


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


@pytest.mark.parametrize("shape", [(7,), (2, 9), (5, 1), (4, 5, 3), (3, 2, 4, 3)])
def test_the_array_flood_reference_equals_a_plain_bfs(shape):
    """tests/ground_truth.py's whole-array labels are the plain BFS's, numbering included, in
    every wrap mix; the snake (one free path folded through the grid) needs the most rounds."""
    rng = np.random.default_rng(sum(shape))
    snake = np.zeros(shape, dtype=bool)
    snake.reshape(-1, shape[-1])[::2] = True
    snake.reshape(-1, shape[-1])[1::4, -1] = snake.reshape(-1, shape[-1])[3::4, 0] = True
    for wraps in itertools.product((False, True), repeat=len(shape)):
        for free in [snake, ~snake] + [rng.random(shape) < d for d in (0.2, 0.45, 0.7, 1.0)]:
            assert np.array_equal(bfs_labels(free, wraps), bfs_labels_plain(free, wraps)), (wraps, free)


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


# -- start/goal search, state input, full-line shortcuts ---------------------------------------
def _structured(rng, shape, density):
    """Random bitmap whose lines (along the last axis) are mostly all free or all blocked."""
    lines = rng.random(shape[:-1] + (1,))
    free = np.broadcast_to(lines < density, shape).copy()
    mixed = rng.random(shape[:-1]) < 0.15
    free[mixed] = rng.random((int(mixed.sum()), shape[-1])) < density
    return free


def _wrap_mixes(ndim):
    return list(itertools.product((False, True), repeat=ndim))


SHAPES = [(3, 8), (5, 16), (4, 3, 8), (3, 4, 5), (2, 3, 3, 8), (3, 3, 4, 5), (3, 2, 3, 2, 8), (2, 3, 3, 2, 5)]
BUDGETS = (0.0, RunSegmenter.SEARCH_BUDGET, 1e9)  # union-find only, default, search only


@pytest.mark.parametrize("shape", SHAPES)
def test_start_goal_connectivity_every_wrap_mix(shape):
    rng = np.random.default_rng(abs(hash(shape)) % 2**32)
    cells = list(itertools.product(*(range(n) for n in shape)))
    for wraps in _wrap_mixes(len(shape)):
        segs = [RunSegmenter(shape, wraps) for _ in BUDGETS]
        for seg, budget in zip(segs, BUDGETS):
            seg.SEARCH_BUDGET = budget
        seg = segs[0]
        for trial in range(3):
            free = (_structured(rng, shape, rng.choice([0.4, 0.6, 0.8])) if trial % 2 == 0
                    else rng.random(shape) < rng.choice([0.35, 0.55]))
            truth = bfs_labels(free, wraps)
            labs, count = seg.labels(free)
            assert _same_partition(truth, labs) and count == truth.max()
            state = np.where(free, rng.choice([0, 1], size=shape), 2).astype(np.uint8)
            pairs = [tuple(cells[i] for i in rng.choice(len(cells), 2)) for _ in range(6)]
            on = [c for c in cells if free[c]]
            if on:
                c = on[rng.integers(len(on))]
                pairs.append((c, c))  # start == goal
                same = [d for d in on if truth[d] == truth[c]]
                pairs.append((c, same[rng.integers(len(same))]))  # same component
            for s, g in pairs:
                expected = bool(free[s] and free[g] and truth[s] == truth[g])
                for seg in segs:
                    assert seg.connected(free, s, g) == expected, (wraps, s, g, seg.SEARCH_BUDGET)
                # the state reading: start and goal passable whatever their state
                if free[s] and free[g]:
                    t = truth
                else:
                    over = free.copy()
                    over[s] = over[g] = True
                    t = bfs_labels(over, wraps)
                for seg in segs:
                    assert seg.connected_state(state, s, g) == bool(t[s] == t[g]), (wraps, s, g, seg.SEARCH_BUDGET)


def test_connected_state_overrides_blocked_start_and_goal():
    state = np.full((4, 8), 2, dtype=np.uint8)
    seg = RunSegmenter((4, 8), (False, False))
    assert seg.connected_state(state, (1, 3), (1, 3))
    assert seg.connected_state(state, (1, 3), (2, 4))  # diagonal neighbours
    assert not seg.connected_state(state, (0, 0), (2, 0))
    state[1, :] = 0
    assert seg.connected_state(state, (0, 0), (2, 7))
    seg.SEARCH_BUDGET = 0.0
    assert seg.connected_state(state, (0, 0), (2, 7))
    state[1, :] = 2
    assert not seg.connected_state(state, (0, 0), (2, 7))


def test_full_lines_joined_through_diagonals_only():
    # two full lines that touch only diagonally (the lines between them are empty)
    free = np.zeros((4, 4, 8), dtype=bool)
    free[0, 0] = free[1, 1] = True
    for budget in (0.0, 1e9):
        seg = RunSegmenter(free.shape, (False, False, False))
        seg.SEARCH_BUDGET = budget
        assert seg.connected(free, (0, 0, 3), (1, 1, 5))
        assert seg.labels(free)[1] == 1
    free[1, 1] = False
    free[2, 2] = True
    seg = RunSegmenter(free.shape, (False, False, False))
    assert not seg.connected(free, (0, 0, 3), (2, 2, 5))
    assert RunSegmenter(free.shape, (True, True, False)).connected(free, (0, 0, 3), (2, 2, 5)) is False
    free[3, 3] = True  # (3, 3) touches (0, 0) across both seams
    assert RunSegmenter(free.shape, (True, True, False)).connected(free, (0, 0, 3), (2, 2, 5))


@pytest.mark.parametrize("shape,wraps", [((7, 6), (True, False)), ((5, 4, 6), (False, True, True)),
                                         ((3, 4, 3, 3, 3, 4), (True,) * 6)])
def test_grid_paths_are_shortest_neighbour_walks_and_a_bounded_search_gives_up(shape, wraps):
    """Each step of a grid path is one neighbour step (wrap-around included) through free
    cells, its length is the BFS distance, and a search limited to fewer expansions than it
    needs answers None (six axes: more than 255 neighbour offsets)."""
    offsets = [o for o in itertools.product((-1, 0, 1), repeat=len(shape)) if any(o)]

    def distance(free, s, g):  # plain breadth-first search, independent of nopath's
        seen, frontier, d = {s}, [s], 0
        while frontier:
            if g in seen:
                return d
            nxt = []
            for c in frontier:
                for o in offsets:
                    v = [c[i] + o[i] for i in range(len(shape))]
                    if any(not wraps[i] and not 0 <= v[i] < shape[i] for i in range(len(shape))):
                        continue
                    t = tuple(v[i] % shape[i] for i in range(len(shape)))
                    if free[t] and t not in seen:
                        seen.add(t)
                        nxt.append(t)
            frontier, d = nxt, d + 1
        return d if g in seen else -1

    rng = np.random.default_rng(3)
    cells = list(itertools.product(*(range(n) for n in shape)))
    found = 0
    for _ in range(20):
        free = rng.random(shape) < 0.6
        s, g = (cells[i] for i in rng.choice(len(cells), 2, replace=False))
        free[s] = free[g] = True
        path = grid_path(free, wraps, s, g)
        dist = distance(free, s, g)
        if dist < 0:
            assert len(path) == 0
            continue
        found += 1
        assert len(path) == dist + 1 and tuple(path[0]) == s and tuple(path[-1]) == g
        for a, b in zip(path[:-1], path[1:]):
            step = b - a
            step = np.where(wraps, (step + np.array(shape) // 2) % np.array(shape) - np.array(shape) // 2, step)
            assert np.abs(step).max() == 1 and free[tuple(b)]
        assert np.array_equal(grid_path(free, wraps, s, g, max_expanded=free.size), path)
        if dist > 1:
            assert grid_path(free, wraps, s, g, max_expanded=1) is None
    assert found > 5
