"""The reduction to the first k joints and the ladder: soundness against brute force, S7, S8, bad input."""

import functools
import importlib
from pathlib import Path

import numpy as np
import pytest

from ground_truth import bfs_labels, brute_force_free, chain_grid, connected, random_obstacle
from nopath import ConfigurationError, LinkwiseChecker, Obstacle, Options, QuotientError, load_scene
from nopath.exceptions import GridTooLargeError
from nopath.quotient import (
    NOT_PROVEN,
    SKIPPED,
    TOO_LARGE,
    LadderOptions,
    can_collide,
    highest_fitting_level,
    ladder,
    project,
    reduce_robot,
    reduced_scene,
    sub_grid,
    subchain_checker,
)
from nopath.model.robot_models import LinkSpec, example_robot, planar_chain
from nopath.model.scene import Resolution, Scene

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"


# -- helpers (the random problem builder follows tests/test_detector.py) -------------------------
def _random_chain_problem(rng, n_links):
    links = [LinkSpec(float(rng.uniform(0.5, 1.0)), float(rng.uniform(0.05, 0.15))) for _ in range(n_links)]
    bounds = {}
    for i in range(n_links):
        if rng.random() < 0.5:  # joint limits on about half the joints, wrap-around on the rest
            bounds[f"joint{i + 1}"] = (float(rng.uniform(-3.0, -0.5)), float(rng.uniform(0.5, 3.0)))
    robot = planar_chain(links, bounds=bounds, self_collision=bool(rng.random() < 0.5))
    reach = sum(link.length for link in links)
    # in half of the problems link 1 cannot reach any obstacle, so only later links can prove anything
    inner = 0.3 if rng.random() < 0.5 else links[0].length + 0.5
    obstacles = [random_obstacle(rng, k, rng.uniform(inner, max(reach, inner + 0.2)))
                 for k in range(int(rng.integers(2, 7)))]
    return robot, obstacles


def _scene(robot, obstacles, start, goal):
    return Scene("test", "", robot, tuple(obstacles), np.asarray(start, float), np.asarray(goal, float),
                 Resolution(cells=(8,)), source="<test>")


def _level_truth(robot, obstacles, grid, k, start, goal):
    """Brute force at level k: is the projected start joined to the projected goal?"""
    g = sub_grid(grid, k)
    free = brute_force_free(reduce_robot(robot, k), obstacles, g)
    s, e = g.cell_of(start[:k]), g.cell_of(goal[:k])
    free[s] = free[e] = True
    return connected(free, g.wraps, s, e)


# -- soundness -----------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _random_problem(seed):
    """A random 3- or 4-joint planar problem, its grid, start, goal and the brute-force truth.

    Problems are drawn from the seed's generator until one has two free cells, so every
    seed gives a problem to test (and the same one every time)."""
    rng = np.random.default_rng(1000 + seed)
    n = 3 + seed % 2
    for _ in range(100):
        robot, obstacles = _random_chain_problem(rng, n)
        grid = chain_grid(robot, [9, 8, 7] if n == 3 else [7, 6, 5, 6])
        free = brute_force_free(robot, obstacles, grid)
        cells = np.argwhere(free)
        if len(cells) >= 2:
            break
    else:  # pragma: no cover - a hundred draws without two free cells
        raise AssertionError(f"seed {seed}: no random problem with two free cells")
    labels = bfs_labels(free, grid.wraps)
    s = cells[rng.integers(len(cells))]
    other = cells[labels[tuple(cells.T)] != labels[tuple(s)]]
    pool = other if len(other) and rng.random() < 0.7 else cells  # other components most of the time
    g = pool[rng.integers(len(pool))]
    start, goal = grid.centres(s[None])[0], grid.centres(g[None])[0]
    return robot, obstacles, grid, start, goal, connected(free, grid.wraps, tuple(s), tuple(g))


@functools.lru_cache(maxsize=None)
def _check_against_truth(seed):
    robot, obstacles, grid, start, goal, truth = _random_problem(seed)
    n = robot.ndim
    res = ladder(_scene(robot, obstacles, start, goal),
                 LadderOptions(timeout=60.0, detector=Options(seed=seed, ns=7, d=3)), grid=grid)
    # a connected grid is feasible only with a witness that is collision-free every half cell;
    # a grid path that clips the C-obstacle between cell centres is unknown (issue 14)
    assert res.verdict in (("feasible", "unknown") if truth else ("infeasible",)), \
        (seed, [lv.verdict for lv in res.levels])
    if truth:
        assert res.proved_at is None
        assert [lv.k for lv in res.levels] == list(range(1, n + 1))
        assert all(lv.verdict in (NOT_PROVEN, SKIPPED) for lv in res.levels[:-1])
        top = res.levels[-1].result
        assert top is not None and top.verdict == "feasible"  # level n joined start and goal
        assert top.path_verified == (res.verdict == "feasible"), (seed, res.reason)
        if res.verdict == "unknown":
            assert "clips the C-obstacle between cell centres" in res.reason and "every cell is known" in res.reason
    else:
        k = res.proved_at
        assert 1 <= k <= n
        assert not _level_truth(robot, obstacles, grid, k, start, goal)
        for lower in range(1, k):  # the ladder stops at the first level that proves it
            assert _level_truth(robot, obstacles, grid, lower, start, goal)
    for lv in res.levels:
        if lv.verdict == SKIPPED:  # a skipped level really has no colliding cell
            assert brute_force_free(reduce_robot(robot, lv.k), obstacles, lv.grid).all()
    return res.proved_at, n


SEEDS = range(32)


@pytest.mark.parametrize("seed", SEEDS)
def test_ladder_agrees_with_brute_force_on_random_planar_problems(seed):
    """Never infeasible when the full grid connects start and goal; every lower-level proof is a real one."""
    proved_at, n = _check_against_truth(seed)
    assert proved_at is None or 1 <= proved_at <= n


def test_random_problems_exercise_every_outcome():
    """The random problems hold feasible queries, proofs at k = 1 and proofs at 1 < k."""
    truths = [_random_problem(seed)[-1] for seed in SEEDS]
    assert any(truths) and not all(truths)
    proofs = {}
    for seed in SEEDS:
        proved_at, _ = _check_against_truth(seed)
        if proved_at is not None:
            proofs.setdefault(proved_at == 1, []).append(seed)
    assert set(proofs) == {True, False}, proofs


def test_level_seeds_are_true_collisions():
    """Every cell seeded from level k is blocked at level k + 1 (its centre collides)."""
    scene = load_scene(SCENES / "s7.yaml")
    grid = scene.grid(24)
    blocked2 = ~brute_force_free(reduce_robot(scene.robot, 2), scene.obstacles, sub_grid(grid, 2))
    res = ladder(scene, LadderOptions(max_k=3, timeout=60.0), grid=grid)
    lv2, lv3 = res.levels[1], res.levels[2]
    # level 2 blocked only true collisions, and each one seeds a whole column of level 3
    assert 0 < lv2.result.blocked_cells <= np.count_nonzero(blocked2)
    assert lv3.seeded_cells == 24 * lv2.result.blocked_cells
    checker = subchain_checker(scene.robot, scene.obstacles, 3)
    g3 = sub_grid(grid, 3)
    seeded = np.argwhere(np.broadcast_to(blocked2[:, :, None], g3.shape))
    pick = seeded[np.random.default_rng(0).choice(len(seeded), 300, replace=False)]
    assert checker.in_collision(g3.centres(pick)).all()


# -- the reduction ---------------------------------------------------------------------------------
def test_reduction_keeps_exactly_the_pairs_of_the_first_k_joints():
    robot = example_robot("ur5")
    full = LinkwiseChecker(robot, [Obstacle("b", "box", position=(0.5, 0.0, 0.3), size=(0.2, 0.2, 0.2))])
    names = [g.name for g in robot.geometry.geometryObjects]
    for k in range(1, robot.ndim + 1):
        sub = reduce_robot(robot, k)
        assert sub.joints == robot.joints[:k]
        kept = {g.name for g in sub.geometry.geometryObjects}
        for i, obj in enumerate(sub.geometry.geometryObjects):  # same axes in both robots
            assert sub.geometry_axes(i) == robot.geometry_axes(names.index(obj.name))
        assert kept == {names[g] for g in range(len(names)) if robot.geometry_axes(g) <= set(range(k))}
        checker = subchain_checker(robot, full.obstacles, k)
        want = {(grp.axes, grp.kind, frozenset((names[a], b) if grp.kind != "self" else (names[a], names[b])
                                               for a, b in grp.pairs))
                for grp in full.groups if set(grp.axes) <= set(range(k))}
        sub_names = [g.name for g in sub.geometry.geometryObjects]
        got = {(grp.axes, grp.kind, frozenset((sub_names[a], b) if grp.kind != "self" else (sub_names[a], sub_names[b])
                                              for a, b in grp.pairs))
               for grp in checker.groups}
        assert got == want, k
    assert {g.name for g in reduce_robot(robot, 3).geometry.geometryObjects} == {
        "base_link_0", "shoulder_link_0", "upper_arm_link_0", "forearm_link_0"}


def test_project_reduced_scene_and_sub_grid():
    scene = load_scene(SCENES / "s8.yaml")
    assert np.allclose(project(scene.start, 3), scene.start[:3])
    path = np.stack([scene.start, scene.goal])
    assert project(path, 2).shape == (2, 2)
    sub = reduced_scene(scene, 3)
    assert sub.robot.ndim == 3 and np.allclose(sub.goal, scene.goal[:3])
    assert sub.grid(36) == sub_grid(scene.grid(36), 3)
    assert sub.checker().is_free(sub.start) and sub.checker().is_free(sub.goal)


# -- constructed cases -----------------------------------------------------------------------------
def test_link_one_alone_proves_it_at_k_1():
    robot = planar_chain([LinkSpec(1.0, 0.1), LinkSpec(0.8, 0.1), LinkSpec(0.6, 0.1)])
    posts = [Obstacle("up", "box", position=(0.0, 0.55, 0.0), size=(0.2, 0.2, 1.0)),
             Obstacle("down", "box", position=(0.0, -0.55, 0.0), size=(0.2, 0.2, 1.0))]
    scene = _scene(robot, posts, [0.0, 0.3, -0.6], [3.1, -0.4, 0.8])
    res = ladder(scene, LadderOptions(cells=18))
    assert res.verdict == "infeasible" and res.proved_at == 1 and len(res.levels) == 1
    full = brute_force_free(robot, posts, scene.grid(18))
    assert not connected(full, (True,) * 3, scene.grid(18).cell_of(scene.start), scene.grid(18).cell_of(scene.goal))


def test_link_two_proves_it_at_k_2_after_level_1_fails():
    """Link 1 is free in its range; two obstacles cut every circle of link 2's angle into two arcs."""
    robot = planar_chain([LinkSpec(1.0, 0.1), LinkSpec(0.8, 0.1), LinkSpec(0.2, 0.1)], bounds={"joint1": (-0.3, 0.3)})
    obstacles = [Obstacle("out", "cylinder", position=(1.5, 0.0, 0.0), radius=0.1, length=1.0),
                 Obstacle("in", "cylinder", position=(0.5, 0.3, 0.0), radius=0.05, length=1.0)]
    scene = _scene(robot, obstacles, [0.0, 1.6, 0.0], [0.0, -1.6, 0.0])
    res = ladder(scene, LadderOptions(cells=(12, 36, 12)))
    assert [lv.verdict for lv in res.levels] == [NOT_PROVEN, "infeasible"]
    assert res.proved_at == 2
    grid = scene.grid((12, 36, 12))
    assert not connected(brute_force_free(robot, obstacles, grid), grid.wraps, grid.cell_of(scene.start),
                         grid.cell_of(scene.goal))


def test_level_without_reachable_obstacle_is_skipped():
    robot = planar_chain([LinkSpec(0.3, 0.1), LinkSpec(1.0, 0.1), LinkSpec(0.5, 0.1)])
    far = [Obstacle("ring_a", "cylinder", position=(0.9, 0.0, 0.0), radius=0.1, length=1.0),
           Obstacle("ring_b", "cylinder", position=(-0.9, 0.0, 0.0), radius=0.1, length=1.0)]
    assert not can_collide(reduce_robot(robot, 1), far)
    assert can_collide(reduce_robot(robot, 2), far)
    assert can_collide(reduce_robot(robot, 1), [far[0].moved(position=(0.35, 0.0, 0.0))])
    scene = _scene(robot, far, [1.57, 0.0, 0.0], [-1.57, 0.0, 0.0])
    res = ladder(scene, LadderOptions(cells=24, max_k=2))
    assert res.levels[0].verdict == SKIPPED and res.levels[0].checks == 0
    assert res.levels[1].verdict != SKIPPED and res.levels[1].checks > 0


# -- S7 and S8 ---------------------------------------------------------------------------------------
def _first_separating_level(scene, grid, max_k):
    """Brute force, level by level: the first ``k`` whose sub-chain's complete bitmap
    separates the projected start and goal, and the levels whose sub-chain collides nowhere."""
    free_levels = []
    for k in range(1, max_k + 1):
        g = sub_grid(grid, k)
        free = brute_force_free(reduce_robot(scene.robot, k), scene.obstacles, g)
        if free.all():
            free_levels.append(k)
        s, e = g.cell_of(scene.start[:k]), g.cell_of(scene.goal[:k])
        free[s] = free[e] = True
        if not connected(free, g.wraps, s, e):
            return k, free_levels
    return None, free_levels


@pytest.mark.parametrize("name", ["s7", "s8"])
def test_s7_s8_are_proven_at_the_first_level_brute_force_separates(name):
    """The paper proves S7 and S8 at k = 3; here the level is derived by brute force
    (the first level whose complete bitmap separates start and goal), and the levels the
    ladder skips are those the bounding-sphere rule clears, each collision-free by brute force."""
    scene = load_scene(SCENES / f"{name}.yaml")
    assert scene.robot.ndim == (6 if name == "s7" else 7)
    grid = scene.grid(36)
    want, free_levels = _first_separating_level(scene, grid, 3)
    assert want is not None
    seen = []
    res = ladder(scene, LadderOptions(cells=36, timeout=60.0), progress=seen.append)
    assert res.verdict == "infeasible" and res.proved_at == want, res.reason
    assert [lv.k for lv in seen] == list(range(1, want + 1))
    skipped = [lv.k for lv in seen if lv.verdict == SKIPPED]
    assert skipped == [k for k in range(1, want) if not can_collide(reduce_robot(scene.robot, k), scene.obstacles)]
    assert set(skipped) <= set(free_levels)
    assert all(lv.verdict == NOT_PROVEN for lv in seen[:-1] if lv.k not in skipped)
    assert seen[-1].result.resolution == sub_grid(grid, want).shape


@pytest.mark.parametrize("name", ["s7_feasible", "s8_feasible"])
def test_feasible_variants_are_not_proven_up_to_k_3(name):
    scene = load_scene(SCENES / f"{name}.yaml")
    res = ladder(scene, LadderOptions(cells=36, max_k=3, timeout=60.0))
    assert res.verdict == "unknown" and res.proved_at is None
    assert [lv.verdict for lv in res.levels][-1] == NOT_PROVEN


# -- bad input ---------------------------------------------------------------------------------------
def test_bad_input_gives_clear_errors():
    scene = load_scene(SCENES / "s7.yaml")
    with pytest.raises(QuotientError, match="max_k = 7 exceeds the 6 active joints.*1..6"):
        ladder(scene, LadderOptions(max_k=7))
    for kwargs, pattern in (({"max_k": 0}, "max_k must be a whole number"), ({"min_k": 0}, "min_k must be"),
                            ({"min_k": 3, "max_k": 2}, "must not be below"), ({"timeout": 0}, "timeout must be"),
                            ({"max_k": 2.5}, "max_k must be"), ({"detector": {"ns": 3}}, "nopath.Options")):
        with pytest.raises(QuotientError, match=pattern):
            LadderOptions(**kwargs)
    with pytest.raises(QuotientError, match="min_k = 7 exceeds max_k = 6"):
        ladder(scene, LadderOptions(min_k=7))
    for k in (0, 7, True, 2.0):
        with pytest.raises(QuotientError, match="from 1 to 6"):
            reduce_robot(scene.robot, k)
    with pytest.raises(QuotientError, match=r"\(n,\) or \(m, n\)"):
        project(np.zeros((2, 2, 6)), 3)
    with pytest.raises(QuotientError, match="from 1 to 6"):
        project(scene.start, 9)
    other = load_scene(SCENES / "s8.yaml").grid(36)
    with pytest.raises(QuotientError, match="not the scene's active joints"):
        ladder(scene, grid=other)
    with pytest.raises(ConfigurationError, match="goal configuration is in collision"):
        ladder(scene.with_obstacles(scene.obstacles + (Obstacle("in_the_way", "box", position=(-0.1, 0.9, 0.1),
                                                                 size=(0.1, 0.1, 0.1)),)))
    with pytest.raises(ConfigurationError, match="outside the joint's limits"):
        bad = scene.start.copy()
        bad[2] = 4.0
        ladder(Scene(scene.name, "", scene.robot, scene.obstacles, bad, scene.goal, scene.resolution))


def test_level_that_does_not_fit_in_memory_ends_the_ladder():
    robot = planar_chain([LinkSpec(1.0, 0.1), LinkSpec(0.8, 0.1), LinkSpec(0.6, 0.1)])
    post = [Obstacle("post", "box", position=(0.0, 0.7, 0.0), size=(0.2, 0.2, 1.0))]
    scene = _scene(robot, post, [0.0, 0.3, -0.6], [-0.5, -0.4, 0.8])
    res = ladder(scene, grid=chain_grid(robot, [8, 8, 10**12]))
    assert [lv.verdict for lv in res.levels] == [NOT_PROVEN, NOT_PROVEN, TOO_LARGE]
    assert res.verdict == "unknown" and "does not fit in memory" in res.reason
    assert "fewer cells per joint" in res.levels[2].reason


# -- issue 14: a ladder's feasible needs a verified witness; the levels that fit are known up front --
def test_a_feasible_ladder_answer_gives_the_level_n_detectors_reason():
    """longway3's floods meet at level 3 with most of the grid unchecked: the ladder said
    "every cell of the full grid is known" all the same (the UR5 case of issue 14)."""
    res = ladder(load_scene(SCENES / "longway3.yaml"))
    top = res.levels[-1]
    assert res.verdict == "feasible" and top.k == 3 and top.result is not None and top.result.path_verified
    assert 0 < top.result.collision_checks < top.grid.size  # not every cell was checked
    assert "every cell" not in res.reason and top.result.reason in res.reason
    assert "collision-free every half cell" in res.reason


def test_a_level_n_grid_path_without_a_witness_is_unknown(monkeypatch):
    """The witness search does not fit in memory (as on the UR5 at 36^6 cells): the grid
    path is not a verified motion, so the ladder answers unknown, and says why."""
    grid_module = importlib.import_module("nopath.cspace.grid")
    real = grid_module.Grid.check_fits

    def no_room_for_the_witness(self, bytes_per_cell, *, what="C-space bitmap"):
        if what == "witness path search":
            raise GridTooLargeError(f"{what} of this grid needs about 39.00 GB, but only 21.95 GB is available")
        real(self, bytes_per_cell, what=what)

    monkeypatch.setattr(grid_module.Grid, "check_fits", no_room_for_the_witness)
    res = ladder(load_scene(SCENES / "longway3.yaml"))
    top = res.levels[-1]
    assert res.verdict == "unknown" and res.decided is False and top.verdict == "unknown"
    assert top.result is not None and top.result.verdict == "feasible" and top.result.path is None
    assert "no witness path was searched" in res.reason and "39.00 GB" in res.reason
    assert "every cell" not in res.reason and "is not a verified motion" in res.reason
    assert all(lv.verdict != "feasible" for lv in res.levels)


def test_highest_fitting_level_is_known_before_any_level_runs(monkeypatch):
    grid = load_scene(SCENES / "s8_feasible.yaml").grid()
    monkeypatch.setattr(importlib.import_module("nopath.cspace.grid"), "available_memory_bytes",
                        lambda: 4_000_000)  # 36^3 x 4 bytes fit, 36^4 x 4 bytes do not
    top, why = highest_fitting_level(grid, 1, 7)
    assert top == 3 and why is not None and "level 4 bitmap" in str(why)
    assert highest_fitting_level(grid, 1, 3) == (3, None)
    kept = {4: np.zeros(sub_grid(grid, 4).shape[:1] + (1,), np.uint8)}  # wrong shape: not a kept level 4
    assert highest_fitting_level(grid, 1, 7, kept)[0] == 3


def test_a_budget_that_ends_below_a_level_that_cannot_fit_says_so(monkeypatch):
    """S8_feasible with room for levels up to 3 only: a budget that runs out during level 3
    names level 4 as too large too, so the answer could never have been feasible."""
    monkeypatch.setattr(importlib.import_module("nopath.cspace.grid"), "available_memory_bytes", lambda: 4_000_000)
    scene = load_scene(SCENES / "s8_feasible.yaml")
    res = ladder(scene, LadderOptions(timeout=0.05))
    assert res.verdict == "unknown" and "level 4 would not fit in memory" in res.reason
    assert "could only have proved infeasibility" in res.reason
    assert all(lv.k <= 3 for lv in res.levels)  # level 4 was never set up
    full = ladder(scene, LadderOptions(timeout=60.0))
    assert [lv.verdict for lv in full.levels][-1] == TOO_LARGE and full.levels[-1].k == 4
    assert "level 4 (36x36x36x36 cells) does not fit in memory (its bitmap needs about" in full.reason


def test_levels_below_n_do_not_even_build_the_witness_mask(monkeypatch):
    """The floods meeting at a level below n built a mask of the level's free cells (2 GB on a
    36^6 level, seconds) for a witness that level never builds."""
    from nopath import quotient

    def no_witness_here(self, res, free=None, *, should_stop=None):
        pytest.fail("a level below n was handed a witness search")

    monkeypatch.setattr(quotient._LevelDetector, "witness", no_witness_here)
    res = ladder(load_scene(SCENES / "s8_feasible.yaml"), LadderOptions(max_k=3))
    assert res.levels[-1].k == 3 and res.levels[-1].verdict == NOT_PROVEN
    assert "floods from start and goal met" in res.levels[-1].reason
