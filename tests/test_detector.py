"""Exhaustive ground truth: nopath's verdict equals brute force on small grids."""

import numpy as np
import pytest

from ground_truth import brute_force_free, chain_grid, connected, nondegenerate, pick_ends, random_chain_problem
from nopath import Detector, Obstacle, Options
from nopath.cspace.bitmap import BLOCKED
from nopath.model.robot_models import planar_body
from nopath.proof.detector import DefaultTuning
from nopath.proof.strategies import DefaultStrategy

STRATEGIES = ["default", "paper"]
#: (strategy, prefix sweep, small grids checked in full): the default strategy also runs
#: with each shortcut alone and without both (the sweep without the full check: the floods
#: guided by the swept first-k-joints bitmaps), so that the full check of small grids and
#: the main loop (floods, tracers, segmentation) each meet the ground truth on their own.
VARIANTS = [("default", True, True), ("default", False, True), ("default", True, False), ("default", False, False),
            ("paper", False, False)]

# the helpers' old names (tests/test_surface.py imports them from here)
_random_chain_problem, _grid, _pick_ends = random_chain_problem, chain_grid, pick_ends


def _options(strategy, sweep, complete, seed):
    off = {} if sweep else {"prefix_sweep_cells": 0}
    if not complete:
        off["complete_cells"] = 0
    return Options(seed=seed, strategy=strategy, ns=7, d=3, tuning=DefaultTuning(**off))


def _assert_matches_truth(robot, obstacles, grid, free, rng, trials=3):
    from nopath.model.collision import LinkwiseChecker

    assert free.sum() >= 2
    checker = LinkwiseChecker(robot, obstacles)
    outcomes = set()
    for _ in range(trials):
        start, goal, sc, gc = _pick_ends(rng, grid, free)
        truth = connected(free, grid.wraps, sc, gc)
        for strategy, sweep, complete in VARIANTS:
            for seed in (0, 1):
                det = Detector(checker, grid, start, goal, _options(strategy, sweep, complete, seed))
                res = det.run()
                assert res.verdict == ("feasible" if truth else "infeasible"), (strategy, sweep, complete, seed, sc, gc)
                # SpeedUp and direct checks only ever block cells whose centre collides
                assert not np.any((det.bitmap.state == BLOCKED) & free)
                if truth:
                    assert np.allclose(res.path[0], start) and np.allclose(res.path[-1], goal)
                outcomes.add(res.verdict)
    return outcomes


def _chain(n, cells):
    """A builder for :func:`ground_truth.nondegenerate`: a random ``n``-link chain on a grid
    of ``cells(rng, robot)`` cells per joint."""
    def build(rng):
        robot, obstacles = random_chain_problem(rng, n)
        return robot, obstacles, chain_grid(robot, cells(rng, robot))
    return build


@pytest.mark.parametrize("seed", range(12))
def test_planar_chain_2d_3d_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = 2 + seed % 2
    cells = lambda rng, robot: [int(rng.integers(6, 16)) if not j.wraps else int(rng.integers(3, 16))  # noqa: E731
                                for j in robot.joints]
    _assert_matches_truth(*nondegenerate(rng, _chain(n, cells)), rng)


@pytest.mark.parametrize("seed", range(4))
def test_planar_chain_4d_matches_brute_force(seed):
    rng = np.random.default_rng(100 + seed)
    _assert_matches_truth(*nondegenerate(rng, _chain(4, lambda rng, robot: [7, 6, 5, 6])), rng, trials=2)


def test_both_verdicts_are_exercised():
    """Across the random problems, the ground truth holds both feasible and infeasible cases."""
    seen = set()
    for seed in range(12):
        rng = np.random.default_rng(seed)
        seen |= _assert_matches_truth(*nondegenerate(rng, _chain(2, lambda rng, robot: [12, 12])), rng, trials=4)
    assert seen == {"feasible", "infeasible"}


@pytest.mark.parametrize("seed", range(4))
def test_planar_body_rotation_axis_rule_matches_brute_force(seed):
    def build(rng):
        robot = planar_body(float(rng.uniform(1.0, 3.0)), float(rng.uniform(0.3, 1.0)),
                            bounds={"x": (0, 10), "y": (0, 8)})
        obstacles = [Obstacle(f"w{k}", "box", position=(float(rng.uniform(0, 10)), float(rng.uniform(0, 8)), 0.0),
                              size=(float(rng.uniform(0.5, 3)), float(rng.uniform(0.5, 3)), 1.0)) for k in range(4)]
        return robot, obstacles, chain_grid(robot, [10, 8, 8])

    rng = np.random.default_rng(200 + seed)
    _assert_matches_truth(*nondegenerate(rng, build), rng)


def test_same_seed_same_result():
    rng = np.random.default_rng(5)
    robot, obstacles = _random_chain_problem(rng, 3)
    from nopath.model.collision import LinkwiseChecker

    grid = _grid(robot, [20, 20, 20])
    free = brute_force_free(robot, obstacles, grid)
    start, goal, _, _ = _pick_ends(rng, grid, free)
    a = Detector(LinkwiseChecker(robot, obstacles), grid, start, goal, Options(seed=3, ns=5)).run()
    b = Detector(LinkwiseChecker(robot, obstacles), grid, start, goal, Options(seed=3, ns=5)).run()
    keys = ("verdict", "iterations", "collision_checks", "speedup_blocked", "blocked_cells")
    assert [getattr(a, k) for k in keys] == [getattr(b, k) for k in keys]


@pytest.mark.parametrize("seed", range(6))
def test_off_centre_start_and_goal_stand_for_their_cells(seed):
    """Start and goal anywhere in their cells: those cells count as free, even if their centres collide."""
    from nopath.model.collision import LinkwiseChecker

    rng = np.random.default_rng(300 + seed)
    robot, obstacles = _random_chain_problem(rng, 2)
    grid = _grid(robot, [9, 9])
    free = brute_force_free(robot, obstacles, grid)
    checker = LinkwiseChecker(robot, obstacles)
    lo, hi = np.array(grid.lower), np.array(grid.upper)
    ends = []
    while len(ends) < 2:
        q = rng.uniform(lo, hi)
        if checker.is_free(q):
            ends.append(q)
    start, goal = ends
    sc, gc = grid.cell_of(start), grid.cell_of(goal)
    with_ends = free.copy()
    with_ends[sc] = with_ends[gc] = True
    truth = connected(with_ends, grid.wraps, sc, gc)
    for strategy in STRATEGIES:
        res = Detector(checker, grid, start, goal, Options(seed=seed, strategy=strategy, ns=5)).run()
        assert res.verdict == ("feasible" if truth else "infeasible")


@pytest.mark.parametrize("name,cells", [("s2", 10), ("s3", 18), ("s5", 8)])
def test_prefix_sweep_proofs_match_brute_force(name, cells):
    """Bundled scenes whose infeasibility an early link causes: the prefix sweep proves it
    before Algorithm 1's loop starts, and brute force over the whole grid agrees."""
    from nopath.bench.harness import SCENES_DIR
    from nopath.model.scene import load_scene

    scene = load_scene(SCENES_DIR / f"{name}.yaml")
    grid = scene.grid(cells)
    free = brute_force_free(scene.robot, scene.obstacles, grid)
    sc, gc = grid.cell_of(scene.start), grid.cell_of(scene.goal)
    with_ends = free.copy()
    with_ends[sc] = with_ends[gc] = True  # they stand for the start and goal themselves
    det = Detector(scene.checker(), grid, scene.start, scene.goal, Options(seed=0))
    res = det.run()
    assert res.verdict == ("feasible" if connected(with_ends, grid.wraps, sc, gc) else "infeasible")
    assert isinstance(det.strategy, DefaultStrategy)
    assert res.iterations == 0 and det.strategy.separated_at is not None  # decided by the sweep
    assert not np.any((det.bitmap.state == BLOCKED) & free)


@pytest.mark.parametrize("seed", [-1, 1.5, True, 2**63])
def test_options_refuse_a_seed_numpy_cannot_take(seed):
    """Issue 13: ``Options(seed=-1)`` used to fail later, inside numpy."""
    from nopath import OptionsError

    with pytest.raises(OptionsError, match="seed must be a whole number") as info:
        Options(seed=seed)
    assert info.value.field == "seed" and info.value.value is seed


@pytest.mark.parametrize("strategy", ["default", "paper"])
def test_a_finished_detector_is_freed_without_the_garbage_collector(strategy):
    """No reference cycle keeps a detector (its checker's pools, bitmap, floods) alive after a
    query: a long-lived detector process rarely runs a full collection (issue 13, soak)."""
    import gc
    import weakref

    from nopath.model.scene import load_scene
    from nopath.model.scenes import bundled_scene

    scene = load_scene(bundled_scene("s2"))
    checker = scene.checker(1)
    gc.disable()
    try:
        det = Detector(checker, scene.grid(), scene.start, scene.goal, Options(strategy=strategy, timeout=30))
        assert det.run().verdict == "infeasible"
        ref = weakref.ref(det)
        del det
        assert ref() is None
    finally:
        gc.enable()
