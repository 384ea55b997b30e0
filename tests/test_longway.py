"""The long-way-round scenes (longway3, longway4): feasible by exhaustive ground truth,
only the long way round joint 1, and the detector's verdict and witness at small grids."""

import numpy as np
import pytest

from ground_truth import bfs_labels, brute_force_collides, brute_force_free
from nopath import Detector, Options, load_scene
from nopath.model.scenes import scenes_dir
from nopath.proof.detector import DefaultTuning
from nopath.verdict import Verdict


def _scene(name):
    return load_scene(scenes_dir() / f"{name}.yaml")


def _truth(scene, cells):
    grid = scene.grid(cells)
    free = brute_force_free(scene.robot, scene.obstacles, grid)
    sc, gc = grid.cell_of(scene.start), grid.cell_of(scene.goal)
    free[sc] = free[gc] = True
    return grid, free, sc, gc


@pytest.mark.parametrize("name,cells", [("longway3", 12), ("longway3", 16), ("longway4", 10), ("longway4", 12)])
def test_feasible_only_the_long_way_round(name, cells):
    scene = _scene(name)
    grid, free, sc, gc = _truth(scene, cells)
    lab = bfs_labels(free, grid.wraps)
    assert lab[sc] == lab[gc]  # feasible at this resolution
    # the short way: joint 1 between the start's and the goal's cells (0 to 90 deg)
    short = free.copy()
    q1 = np.arange(grid.shape[0])
    short[(q1 < sc[0]) | (q1 > gc[0])] = False
    lab_short = bfs_labels(short, grid.wraps)
    assert lab_short[sc] != lab_short[gc]  # blocked near the base: only the long way is left


@pytest.mark.parametrize("name,cells", [("longway3", 16), ("longway4", 12)])
@pytest.mark.parametrize("complete", [True, False])
def test_detector_decides_feasible_with_a_verified_witness(name, cells, complete):
    scene = _scene(name)
    grid = scene.grid(cells)
    tuning = DefaultTuning() if complete else DefaultTuning(complete_cells=0)
    det = Detector(scene.checker(), grid, scene.start, scene.goal, Options(tuning=tuning))
    res = det.run()
    assert res.verdict == Verdict.FEASIBLE
    assert res.path_verified
    assert not brute_force_collides(scene.robot, scene.obstacles, grid.densify(res.path)).any()
    # the witness turns joint 1 the long way: through -90 deg
    assert np.any(res.path[:, 0] < -1.0)


def test_guided_floods_head_the_long_way():
    # at 24 cells per joint the floods guided by the swept first-2-joints bitmap meet
    # after a few per cent of the cells; ordered by the wrapped Chebyshev distance
    # alone they fill the dead end beside the post first (most of the grid)
    scene = _scene("longway4")
    grid = scene.grid(24)
    counts = {}
    for guide in (True, False):
        tuning = DefaultTuning() if guide else DefaultTuning(guide_cells=0)
        res = Detector(scene.checker(), grid, scene.start, scene.goal, Options(tuning=tuning, timeout=120)).run()
        assert res.verdict == Verdict.FEASIBLE
        counts[guide] = res.collision_checks
    assert counts[True] < 0.1 * grid.size < counts[False]
