"""C-obstacle sampling (paper, Algorithms 2 and 3): SpeedUp slabs, d neighbours, hints, seeds.

The checker here is a pure-numpy stand-in whose collision sets are known exactly, so
every cell SpeedUp blocks can be compared with the truth.
"""

import itertools

import numpy as np
import pytest

from ground_truth import neighbours as reference_neighbours
from nopath import Grid
from nopath.cspace.bitmap import BLOCKED, FREE, UNKNOWN, Bitmap
from nopath.model.collision import CheckGroup
from nopath.proof.sampling import CobstacleSampler


class _StubChecker:
    """Three link groups of a 3-joint arm with known collision sets (radians):

    * group 0, axes ``(0,)``: joint 0 within 0.5 of 1.0;
    * group 1, axes ``(0, 1)``: joints 0 and 1 both within 0.5 of -1.5;
    * group 2, axes ``(0, 1, 2)``: ``|q0 + q1 + q2| < 0.3``.

    Records the cells of every :meth:`first_hits_cells` call in order.
    """

    def __init__(self):
        self.groups = [CheckGroup("link1", (0,), "obstacle", ()),
                       CheckGroup("link2", (0, 1), "obstacle", ()),
                       CheckGroup("tool", (0, 1, 2), "obstacle", ())]
        self.checks = 0
        self.calls: list[np.ndarray] = []

    @staticmethod
    def hits_of(q: np.ndarray, groups=(0, 1, 2)) -> np.ndarray:
        q = np.atleast_2d(q)
        tests = [np.abs(q[:, 0] - 1.0) < 0.5,
                 (np.abs(q[:, 0] + 1.5) < 0.5) & (np.abs(q[:, 1] + 1.5) < 0.5),
                 np.abs(q.sum(axis=1)) < 0.3]
        hits = np.full(len(q), -1, dtype=np.int64)
        for g in sorted(groups, reverse=True):  # the first group in order wins
            hits[tests[g]] = g
        return hits

    def first_hits(self, configs, groups=(0, 1, 2)) -> np.ndarray:
        q = np.atleast_2d(np.asarray(configs, dtype=float))
        self.checks += len(q)
        return self.hits_of(q, groups)

    def first_hits_cells(self, grid, cells, groups=None) -> np.ndarray:
        self.calls.append(grid.ravel(cells))
        return self.first_hits(grid.centres(cells), (0, 1, 2) if groups is None else groups)

    def describe(self, group: int) -> str:
        return self.groups[group].label


def _grid(wraps=(True, False, True), cells=(12, 10, 8)):
    return Grid(("a", "b", "c"), (-np.pi,) * 3, (np.pi,) * 3, cells, wraps)


def _sampler(grid, seed=0, d=3, speedup=True, hints=None):
    checker = _StubChecker()
    bitmap = Bitmap(grid)
    return CobstacleSampler(bitmap, checker, np.random.default_rng(seed), d, speedup, hints), checker


def _truth(grid):
    cells = np.indices(grid.shape).reshape(grid.ndim, -1).T
    return (_StubChecker.hits_of(grid.centres(cells)) >= 0).reshape(grid.shape)


def _first_cell(grid, group):
    cells = np.indices(grid.shape).reshape(grid.ndim, -1).T
    hits = _StubChecker.hits_of(grid.centres(cells))
    return cells[np.flatnonzero(hits == group)[0]]


# -- SpeedUp (Algorithm 3) ------------------------------------------------------------------------
@pytest.mark.parametrize("group,axes", [(0, (0,)), (1, (0, 1))])
def test_speedup_blocks_the_prefix_slab_of_the_first_colliding_group(group, axes):
    grid = _grid()
    sampler, checker = _sampler(grid)
    cell = _first_cell(grid, group)
    hits = sampler.check_cells(grid.ravel(cell[None]))
    assert hits.tolist() == [group] and checker.checks == 1
    state = sampler.bitmap.state
    slab = tuple(int(cell[a]) if a in axes else slice(None) for a in range(grid.ndim))
    assert np.all(state[slab] == BLOCKED)
    # nothing outside the slab was touched, and every blocked cell truly collides
    outside = np.ones(grid.shape, dtype=bool)
    outside[slab] = False
    assert np.all(state[outside] == UNKNOWN)
    assert not np.any((state == BLOCKED) & ~_truth(grid))
    assert sampler.bitmap.count(BLOCKED) == int(np.prod([grid.shape[a] for a in range(grid.ndim) if a not in axes]))


def test_a_group_of_every_joint_blocks_only_its_cell_and_speedup_off_blocks_only_checked_cells():
    grid = _grid()
    sampler, _ = _sampler(grid)
    cell = _first_cell(grid, 2)
    sampler.check_cells(grid.ravel(cell[None]))
    assert sampler.bitmap.count(BLOCKED) == 1 and sampler.bitmap.state[tuple(cell)] == BLOCKED
    plain, _ = _sampler(grid, speedup=False)
    slab_cell = _first_cell(grid, 0)
    plain.check_cells(grid.ravel(slab_cell[None]))
    assert plain.bitmap.count(BLOCKED) == 1


def test_sampling_to_exhaustion_gives_exactly_the_true_bitmap():
    grid = _grid(cells=(9, 7, 6))
    sampler, checker = _sampler(grid, seed=4)
    while not sampler.sample(10, np.inf).exhausted:
        pass
    truth = _truth(grid)
    state = sampler.bitmap.state
    assert np.array_equal(state == BLOCKED, truth) and np.array_equal(state == FREE, ~truth)
    assert checker.checks < grid.size  # SpeedUp spared the slab cells their own checks


# -- d neighbours ----------------------------------------------------------------------------------
@pytest.mark.parametrize("wraps", [(True, True, True), (False, False, False), (True, False, True)])
def test_neighbours_are_d_distinct_unknown_cells_of_the_3n_neighbourhood(wraps):
    grid = _grid(wraps)
    sampler, _ = _sampler(grid, d=5)
    inner, corner = np.array([[5, 5, 4]]), np.array([[0, 0, 0]])
    around = {grid.ravel(np.array([nb]))[0] for nb in reference_neighbours((5, 5, 4), grid.shape, wraps)}
    every = {grid.ravel(np.array([nb]))[0] for nb in reference_neighbours((0, 0, 0), grid.shape, wraps)}
    for _ in range(20):
        nb = sampler.neighbours(grid.ravel(inner))
        assert len(nb) == 5 == len(set(nb.tolist())) and set(nb.tolist()) <= around
        # at a joint limit, offsets that leave the grid are drawn but dropped
        nb = sampler.neighbours(grid.ravel(corner))
        assert len(nb) <= 5 and len(nb) == len(set(nb.tolist())) and set(nb.tolist()) <= every
    # known cells are never offered again; with d covering the neighbourhood, all the rest are
    known = sorted(every)[:3]
    sampler.bitmap.set_free(np.array(known))
    sampler.d = 26
    assert set(sampler.neighbours(grid.ravel(corner)).tolist()) == every - set(known)
    sampler.d = 0
    assert sampler.neighbours(grid.ravel(corner)).size == 0


def test_each_colliding_sample_gets_at_most_d_neighbour_checks():
    grid = _grid(cells=(16, 16, 16))
    for d in (0, 2, 5):
        sampler, _ = _sampler(grid, seed=1, d=d)
        stats = sampler.sample(7, np.inf)
        assert stats.hits >= 7
        assert stats.neighbour_checks <= 7 * d
        if d == 0:
            assert stats.neighbour_checks == 0
    assert stats.neighbour_checks > 0


# -- hints -----------------------------------------------------------------------------------------
def test_hints_are_checked_first_and_once():
    grid = _grid()
    wanted = grid.ravel(np.array([_first_cell(grid, 2), [3, 4, 5], [7, 1, 2]]))
    served = []

    def hints():
        served.append(1)
        return np.concatenate([wanted, wanted[:1], [-5, grid.size + 3]])  # repeats and out-of-range cells

    sampler, checker = _sampler(grid, hints=hints)
    stats = sampler.sample(1, np.inf)
    assert np.array_equal(checker.calls[0], np.unique(wanted))
    assert stats.hinted == wanted.size and stats.hits >= 1
    assert np.all(sampler.bitmap.state.reshape(-1)[wanted] != UNKNOWN)
    # a second round: the hinted cells are known, so none is checked again
    calls = len(checker.calls)
    stats = sampler.sample(1, np.inf)
    assert stats.hinted == 0 and len(served) >= 2 and len(checker.calls) > calls
    assert not np.isin(np.concatenate(checker.calls[calls:]), wanted).any()


# -- seeds -----------------------------------------------------------------------------------------
def _run(seed, grid):
    sampler, checker = _sampler(grid, seed=seed)
    stats = [sampler.sample(5, np.inf) for _ in range(3)]
    return sampler.bitmap.state.copy(), np.concatenate(checker.calls), [(s.drawn, s.hits) for s in stats]


def test_the_same_seed_checks_the_same_cells_in_the_same_order():
    grid = _grid(cells=(20, 18, 16))
    a, b, c = _run(3, grid), _run(3, grid), _run(4, grid)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2] == b[2]
    assert not np.array_equal(a[1][:64], c[1][:64])


def test_draw_unknown_gives_distinct_unknown_cells_and_covers_the_rest():
    grid = _grid(cells=(10, 10, 10))
    sampler, _ = _sampler(grid)
    sampler.bitmap.set_free(np.arange(0, grid.size, 3))
    for k in (1, 50, 400):
        got = sampler.draw_unknown(k)
        assert len(got) == k == len(set(got.tolist()))
        assert np.all(sampler.bitmap.state.reshape(-1)[got] == UNKNOWN)
    unknown = sampler.bitmap.unknown
    assert set(sampler.draw_unknown(10 * grid.size).tolist()) == set(
        np.flatnonzero(sampler.bitmap.state.reshape(-1) == UNKNOWN).tolist())
    assert len(sampler.draw_unknown(unknown + 5)) == unknown
    assert sampler.draw_unknown(0).size == 0


def test_rows_of_the_stub_are_what_the_tests_assume():
    """The stand-in's collision sets are non-empty and the first group in order wins."""
    grid = _grid()
    cells = np.array(list(itertools.product(*(range(n) for n in grid.shape))))
    hits = _StubChecker.hits_of(grid.centres(cells))
    assert set(np.unique(hits).tolist()) == {-1, 0, 1, 2}
