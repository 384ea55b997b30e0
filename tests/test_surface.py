"""Ground truth for the default strategy's check choosers: surface tracing, sheet tracing, floods.

Each of them only chooses which cells to check; these tests run each one alone to
exhaustion on random small grids (wrap-around and joint limits) and compare the
bitmap with brute force: no free cell is ever blocked, and the bitmap never
separates start and goal when the complete grid connects them.
"""

import itertools

import numpy as np
import pytest

from ground_truth import brute_force_free, connected
from nopath import DefaultTuning, Detector, Options
from nopath.cspace.bitmap import BLOCKED, FREE
from nopath.model.collision import LinkwiseChecker
from nopath.model.scene import load_scene
from nopath.proof.sheet import SheetTracer
from nopath.proof.surface import SurfaceTracer
from test_detector import _grid, _pick_ends, _random_chain_problem


def _draw(rng, n, cells, ok):
    """A random chain problem (seeded by ``rng``) whose brute-force free mask passes ``ok``:
    degenerate draws are drawn again, so that every case tests something."""
    for _ in range(50):
        robot, obstacles = _random_chain_problem(rng, n)
        grid = _grid(robot, cells)
        free = brute_force_free(robot, obstacles, grid)
        if ok(free):
            return robot, obstacles, grid, free
    raise AssertionError("no non-degenerate problem in 50 draws")


def _problem(seed, n, cells):
    rng = np.random.default_rng(seed)
    robot, obstacles, grid, free = _draw(rng, n, cells, lambda f: 2 <= f.sum() < f.size)
    start, goal, sc, gc = _pick_ends(rng, grid, free)
    det = Detector(LinkwiseChecker(robot, obstacles), grid, start, goal, Options(seed=seed, ns=5, d=2))
    return det, free, sc, gc


def _assert_sound(det, free, sc, gc):
    state = det.bitmap.state
    assert not np.any((state == BLOCKED) & free), "a free cell was blocked"
    assert not np.any((state == FREE) & ~free), "a colliding cell was marked free"
    if connected(free, det.grid.wraps, sc, gc):
        assert det.connected(), "separated although the grid connects start and goal"


CASES = [(s, 3, [9, 8, 7]) for s in range(6)] + [(10 + s, 4, [6, 5, 6, 5]) for s in range(4)]


@pytest.mark.parametrize("seed,n,cells", CASES)
def test_surface_tracer_alone_is_sound(seed, n, cells):
    det, free, sc, gc = _problem(seed, n, cells)
    tracer = SurfaceTracer(det.grid, det.bitmap)
    det.sampler.on_checked = tracer.notify
    det.sampler.sample(5, np.inf)
    quiet = lambda flat: det.sampler.check_cells(flat, notify=False)  # noqa: E731
    while not tracer.idle:
        tracer.step(quiet, 50)
    # every traced boundary cell (BLOCKED with a FREE neighbour) has all its neighbours known
    flat_state = det.bitmap.state.reshape(-1)
    traced = np.flatnonzero((tracer.mark & 3) == 2)
    for c in traced:
        nb, valid = det.grid.shift(det.grid.unravel(np.array([c])), det.grid.neighbour_offsets())
        assert np.all(flat_state[det.grid.ravel(nb[valid])] != 0)
    _assert_sound(det, free, sc, gc)


@pytest.mark.parametrize("seed,n,cells", CASES)
def test_sheet_tracer_alone_is_sound(seed, n, cells):
    det, free, sc, gc = _problem(seed, n, cells)
    sheet = SheetTracer(det.grid, det.bitmap)
    det.sampler.sample(5, np.inf)
    sheet.seed(np.flatnonzero(det.bitmap.state.reshape(-1) == BLOCKED))
    quiet = lambda flat: det.sampler.check_cells(flat, notify=False)  # noqa: E731
    while sheet.front_size:
        sheet.step(quiet, 40)
    # every run [anchor - dn, anchor + up] is known blocked (and truly collides)
    m = det.grid.shape[-1]
    lines = det.bitmap.state.reshape(-1, m)
    for line in np.flatnonzero(sheet.anc >= 0):
        pos = np.arange(sheet.anc[line] - sheet.dn[line], sheet.anc[line] + sheet.up[line] + 1)
        pos = pos % m if det.grid.wraps[-1] else pos
        assert np.all(lines[line, pos] == BLOCKED)
    _assert_sound(det, free, sc, gc)


@pytest.mark.parametrize("seed,n,cells", CASES[:6])
def test_floods_alone_are_sound(seed, n, cells):
    det, free, sc, gc = _problem(seed, n, cells)
    floods = det.strategy.floods
    while not (floods.met or floods.separated):
        floods.step(det.bitmap, det.sampler.check_cells, 30)
    truth = connected(free, det.grid.wraps, sc, gc)
    assert floods.met == truth
    _assert_sound(det, free, sc, gc)


def test_wall4_matches_brute_force_on_a_coarse_grid():
    """The stress scene: both halves huge; the default strategy proves it like brute force says."""
    scene = load_scene(__import__("nopath.bench.harness", fromlist=["SCENES_DIR"]).SCENES_DIR / "wall4.yaml")
    grid = scene.grid(20)
    free = brute_force_free(scene.robot, scene.obstacles, grid)
    sc, gc = grid.cell_of(scene.start), grid.cell_of(scene.goal)
    free[sc] = free[gc] = True
    truth = connected(free, grid.wraps, sc, gc)
    res = Detector(scene.checker(), grid, scene.start, scene.goal, Options(seed=0)).run()
    assert res.verdict == ("feasible" if truth else "infeasible")


@pytest.mark.parametrize("cells", [16, 24])
def test_sheet_tracer_alone_separates_wall4_at_the_cost_of_its_surface(cells):
    """One wave from one blocked cell certifies wall4's diagonal sheet: the bitmap then
    separates start and goal, after fewer checks than twice the cells of the
    separating surface (blocked cells next to the start's component; wall4 has no
    wrapping joint, so scipy's labelling is the ground truth)."""
    from scipy import ndimage

    scene = load_scene(__import__("nopath.bench.harness", fromlist=["SCENES_DIR"]).SCENES_DIR / "wall4.yaml")
    grid = scene.grid(cells)
    free = brute_force_free(scene.robot, scene.obstacles, grid)
    labels, _ = ndimage.label(free, structure=np.ones((3,) * grid.ndim))
    side = labels == labels[grid.cell_of(scene.start)]
    surface = int((ndimage.binary_dilation(side, structure=np.ones((3,) * grid.ndim)) & ~free).sum())
    det = Detector(scene.checker(), grid, scene.start, scene.goal, Options(seed=0))
    det.sampler.sample(100, np.inf)
    det.strategy.sheet.seed(np.flatnonzero(det.bitmap.state.reshape(-1) == BLOCKED), limit=1)
    quiet = lambda flat: det.sampler.check_cells(flat, notify=False)  # noqa: E731
    while det.strategy.sheet.front_size:
        det.strategy.sheet.step(quiet, 1000)
    assert det.strategy.sheet.waves == 1
    assert not det.connected()
    assert det.strategy.sheet.checks <= 2 * surface
    assert not np.any((det.bitmap.state == BLOCKED) & free)


def test_deferred_boxes_are_written_by_materialise():
    from nopath.cspace.bitmap import Bitmap
    from nopath.cspace.grid import Grid

    grid = Grid(("a", "b", "c"), (0, 0, 0), (1, 1, 1), (5, 6, 7), (False, True, False))
    now, later = Bitmap(grid), Bitmap(grid)
    later.defer_cells = 0
    for bm in (now, later):
        bm.set_free(np.array([3, 50, 100]))
        bm.block_box(np.array([1, 2, 3]), (2,))      # strided: deferred
        bm.block_box(np.array([4, 0, 0]), (0,))      # link-prefix box: written at once
    assert later.deferred == 1 and np.count_nonzero(later.state == BLOCKED) < np.count_nonzero(now.state == BLOCKED)
    later.materialise()
    assert later.deferred == 0
    assert np.array_equal(now.state, later.state) and now.unknown == later.unknown


@pytest.mark.parametrize("seed", range(6))
def test_big_grid_schedule_matches_brute_force(seed):
    """The big-grid path (deferred boxes, full segmentation only on schedule) on small grids."""
    rng = np.random.default_rng(400 + seed)
    robot, obstacles, grid, free = _draw(rng, 3, [8, 7, 9], lambda f: 2 <= f.sum() < f.size)
    checker = LinkwiseChecker(robot, obstacles)
    for _ in range(2):
        start, goal, sc, gc = _pick_ends(rng, grid, free)
        truth = connected(free, grid.wraps, sc, gc)
        det = Detector(checker, grid, start, goal, Options(seed=seed, ns=5, d=2,
                                                           tuning=DefaultTuning(full_segment_cells=0, complete_cells=0)))
        res = det.run()
        assert res.verdict == ("feasible" if truth else "infeasible")
        assert not np.any((det.bitmap.state == BLOCKED) & free)


@pytest.mark.parametrize("name,cells", [("wall4", 16), ("two_link_torus", 24)])
def test_separating_surface_counts_the_blocked_cells_next_to_each_side(name, cells):
    """nopath.bench.baselines.separating_surface against the reference BFS labels and an explicit
    neighbour walk, one neighbour offset at a time (the torus wraps around; wall4 has joint limits)."""
    from ground_truth import bfs_labels
    from nopath.bench.baselines import separating_surface

    scene = load_scene(__import__("nopath.bench.harness", fromlist=["SCENES_DIR"]).SCENES_DIR / f"{name}.yaml")
    grid = scene.grid(cells)
    got = separating_surface(scene.checker(), grid, scene.start, scene.goal)
    free = brute_force_free(scene.robot, scene.obstacles, grid)
    sc, gc = grid.cell_of(scene.start), grid.cell_of(scene.goal)
    free[sc] = free[gc] = True
    labels = bfs_labels(free, grid.wraps)
    want = []
    for end in (sc, gc):
        cells = np.argwhere(labels == labels[end])
        touching = np.zeros(grid.shape, dtype=bool)
        for offset in itertools.product((-1, 0, 1), repeat=grid.ndim):
            nb = cells + offset
            inside = np.ones(len(nb), dtype=bool)
            for axis, (n, wraps) in enumerate(zip(grid.shape, grid.wraps)):
                if wraps:
                    nb[:, axis] %= n
                else:
                    inside &= (nb[:, axis] >= 0) & (nb[:, axis] < n)
            touching[tuple(nb[inside].T)] = True
        want.append(int(np.count_nonzero(touching & ~free)))
    assert (got.start_side, got.goal_side) == tuple(want)
    assert got.separated == (labels[sc] != labels[gc])
    assert got.smaller > 0
