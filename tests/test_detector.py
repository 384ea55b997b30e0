"""Exhaustive ground truth: nopath's verdict equals brute force on small grids."""

import numpy as np
import pytest

from ground_truth import brute_force_free, connected
from nopath import Detector, Grid, Obstacle, Options
from nopath.cspace.bitmap import BLOCKED
from nopath.model.robot_models import LinkSpec, planar_body, planar_chain

STRATEGIES = ["default", "paper"]
#: (strategy, prefix sweep, small grids checked in full): the default strategy also runs
#: with each shortcut alone and without both, so that the full check of small grids and
#: the main loop (floods, tracers, segmentation) each meet the ground truth on their own.
VARIANTS = [("default", True, True), ("default", False, True), ("default", False, False), ("paper", False, False)]


def _random_chain_problem(rng, n_links):
    links = [LinkSpec(float(rng.uniform(0.5, 1.0)), float(rng.uniform(0.05, 0.15))) for _ in range(n_links)]
    bounds = {}
    for i in range(n_links):
        if rng.random() < 0.5:  # joint limits on about half the joints, wrap-around on the rest
            lo = float(rng.uniform(-3.0, -0.5))
            bounds[f"joint{i + 1}"] = (lo, float(rng.uniform(0.5, 3.0)))
    robot = planar_chain(links, bounds=bounds, self_collision=bool(rng.random() < 0.5))
    reach = sum(l.length for l in links)
    obstacles = []
    for k in range(int(rng.integers(2, 6))):
        r, a = rng.uniform(0.3, reach), rng.uniform(-np.pi, np.pi)
        pos = (float(r * np.cos(a)), float(r * np.sin(a)), 0.0)
        if rng.random() < 0.5:
            obstacles.append(Obstacle(f"b{k}", "box", position=pos, rpy=(0, 0, float(rng.uniform(0, 3))),
                                      size=(float(rng.uniform(0.1, 0.5)), float(rng.uniform(0.1, 0.5)), 1.0)))
        else:
            obstacles.append(Obstacle(f"c{k}", "cylinder", position=pos, radius=float(rng.uniform(0.05, 0.3)), length=1.0))
    return robot, obstacles


def _grid(robot, cells):
    j = robot.joints
    return Grid(tuple(x.name for x in j), tuple(x.lower for x in j), tuple(x.upper for x in j),
                tuple(cells), tuple(x.wraps for x in j))


def _pick_ends(rng, grid, free):
    """Start and goal: random collision-free cell centres (in different components half the time)."""
    cells = np.argwhere(free)
    s, g = cells[rng.choice(len(cells), 2, replace=len(cells) < 2)]
    return grid.centres(s[None])[0], grid.centres(g[None])[0], tuple(s), tuple(g)


def _assert_matches_truth(robot, obstacles, grid, rng, trials=3):
    from nopath.proof.collision import LinkwiseChecker

    free = brute_force_free(robot, obstacles, grid)
    if free.sum() < 2:
        pytest.skip("degenerate random problem")
    checker = LinkwiseChecker(robot, obstacles)
    outcomes = set()
    for _ in range(trials):
        start, goal, sc, gc = _pick_ends(rng, grid, free)
        truth = connected(free, grid.wraps, sc, gc)
        for strategy, sweep, complete in VARIANTS:
            for seed in (0, 1):
                det = Detector(checker, grid, start, goal, Options(seed=seed, strategy=strategy, ns=7, d=3))
                if not sweep:
                    det.PREFIX_SWEEP_CELLS = 0
                if not complete:
                    det.COMPLETE_CELLS = 0
                res = det.run()
                assert res.verdict == ("feasible" if truth else "infeasible"), (strategy, sweep, complete, seed, sc, gc)
                # SpeedUp and direct checks only ever block cells whose centre collides
                assert not np.any((det.bitmap.state == BLOCKED) & free)
                if truth:
                    assert np.allclose(res.path[0], start) and np.allclose(res.path[-1], goal)
                outcomes.add(res.verdict)
    return outcomes


@pytest.mark.parametrize("seed", range(12))
def test_planar_chain_2d_3d_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = 2 + seed % 2
    robot, obstacles = _random_chain_problem(rng, n)
    grid = _grid(robot, [int(rng.integers(6, 16)) if not robot.joints[i].wraps else int(rng.integers(3, 16))
                         for i in range(n)])
    _assert_matches_truth(robot, obstacles, grid, rng)


@pytest.mark.parametrize("seed", range(4))
def test_planar_chain_4d_matches_brute_force(seed):
    rng = np.random.default_rng(100 + seed)
    robot, obstacles = _random_chain_problem(rng, 4)
    grid = _grid(robot, [7, 6, 5, 6])
    _assert_matches_truth(robot, obstacles, grid, rng, trials=2)


def test_both_verdicts_are_exercised():
    """Across the random problems, the ground truth holds both feasible and infeasible cases."""
    seen = set()
    for seed in range(12):
        rng = np.random.default_rng(seed)
        robot, obstacles = _random_chain_problem(rng, 2)
        grid = _grid(robot, [12, 12])
        seen |= _assert_matches_truth(robot, obstacles, grid, rng, trials=4)
    assert seen == {"feasible", "infeasible"}


@pytest.mark.parametrize("seed", range(4))
def test_planar_body_rotation_axis_rule_matches_brute_force(seed):
    rng = np.random.default_rng(200 + seed)
    robot = planar_body(float(rng.uniform(1.0, 3.0)), float(rng.uniform(0.3, 1.0)), bounds={"x": (0, 10), "y": (0, 8)})
    obstacles = [Obstacle(f"w{k}", "box", position=(float(rng.uniform(0, 10)), float(rng.uniform(0, 8)), 0.0),
                          size=(float(rng.uniform(0.5, 3)), float(rng.uniform(0.5, 3)), 1.0)) for k in range(4)]
    grid = _grid(robot, [10, 8, 8])
    _assert_matches_truth(robot, obstacles, grid, rng)


def test_same_seed_same_result():
    rng = np.random.default_rng(5)
    robot, obstacles = _random_chain_problem(rng, 3)
    from nopath.proof.collision import LinkwiseChecker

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
    from nopath.proof.collision import LinkwiseChecker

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
    assert res.iterations == 0 and det.separated_at is not None  # decided by the sweep
    assert not np.any((det.bitmap.state == BLOCKED) & free)
