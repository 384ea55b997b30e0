"""The feasibility oracle: cached answers equal fresh ones, before and after obstacles change."""


import numpy as np
import pytest

from ground_truth import brute_force_free, connected
from nopath import Obstacle, Verdict, load_scene
from nopath.exceptions import ConfigurationError, NopathError
from nopath.planning.oracle import Oracle

from bundled import SAME_COMPONENT_GOAL, TORUS

pytestmark = pytest.mark.usefixtures("forkserver")


def _queries(scene, grid, rng, k):
    free = brute_force_free(scene.robot, scene.obstacles, grid)
    cells = np.argwhere(free)
    out = []
    for _ in range(k):
        a, b = cells[rng.choice(len(cells), 2, replace=False)]
        out.append((grid.centres(a[None])[0], grid.centres(b[None])[0], connected(free, grid.wraps, tuple(a), tuple(b))))
    return out


def _check_agreement(cached, fresh, scene, grid, rng, k=6):
    for start, goal, truth in _queries(scene, grid, rng, k):
        a = cached.query(start, goal, 20.0)
        b = fresh.query(start, goal, 20.0)
        assert a.verdict == b.verdict == (Verdict.FEASIBLE if truth else Verdict.INFEASIBLE), (start, goal, a, b)


def test_cached_and_fresh_answers_agree_also_after_obstacles_change():
    scene = load_scene(TORUS)
    grid = scene.grid()
    rng = np.random.default_rng(0)
    with Oracle(scene, grid) as cached, Oracle(scene, grid, cache=False) as fresh:
        _check_agreement(cached, fresh, scene, grid, rng)
        for o in (cached, fresh):
            o.move_obstacle("post_120", position=(-0.9, 1.4, 0.0))  # out of link 1's reach
        _check_agreement(cached, fresh, cached.scene, grid, rng)
        for o in (cached, fresh):
            o.add_obstacle(Obstacle("new_post", "box", position=(-0.45, 0.35, 0.0), size=(0.12, 0.12, 1.0)))
        _check_agreement(cached, fresh, cached.scene, grid, rng)
        for o in (cached, fresh):
            o.remove_obstacle("post_0")
        _check_agreement(cached, fresh, cached.scene, grid, rng)


def test_repeat_query_is_answered_from_the_cache():
    scene = load_scene(TORUS)
    with Oracle(scene) as oracle:
        first = oracle.query(scene.start, scene.goal, 20.0)
        assert first.verdict is Verdict.INFEASIBLE and first.winner == "nopath"
        checks = np.count_nonzero(oracle.state)
        again = oracle.query(scene.start, scene.goal, 20.0)
        # answered without planning (how much faster, the harness's oracle suite times)
        assert again.verdict is Verdict.INFEASIBLE and again.winner == "cache" and again.detector is None
        assert np.count_nonzero(oracle.state) == checks


def test_repeat_feasible_query_returns_the_checked_path():
    scene = load_scene(TORUS)
    with Oracle(scene) as oracle:
        first = oracle.query(scene.start, SAME_COMPONENT_GOAL, 20.0)
        assert first.verdict == "feasible" and first.winner != "cache"
        again = oracle.query(scene.start, SAME_COMPONENT_GOAL, 20.0)
        back = oracle.query(SAME_COMPONENT_GOAL, scene.start, 20.0)
        assert again.winner == back.winner == "cache" and again.verdict == back.verdict == "feasible"
        assert np.allclose(again.path, first.path) and np.allclose(back.path, first.path[::-1])
        assert not oracle._checker.in_collision(oracle.grid.densify(again.path)).any()
        oracle.move_obstacle("post_120", position=(-0.9, 1.4, 0.0))
        after = oracle.query(scene.start, SAME_COMPONENT_GOAL, 20.0)
        assert after.winner != "cache"  # paths are forgotten when an obstacle moves


def test_moving_an_obstacle_forgets_every_cell():
    scene = load_scene(TORUS)
    with Oracle(scene) as oracle:
        oracle.query(scene.start, scene.goal, 20.0)
        assert np.count_nonzero(oracle.state) > 0
        oracle.move_obstacle("far_post", position=(1.3, 1.3, 0.0))
        assert np.count_nonzero(oracle.state) == 0


def test_bad_changes_and_queries_are_refused():
    scene = load_scene(TORUS)
    with Oracle(scene) as oracle:
        with pytest.raises(NopathError, match="no obstacle named 'nope'"):
            oracle.remove_obstacle("nope")
        with pytest.raises(NopathError, match="already exists"):
            oracle.add_obstacle(Obstacle("post_0", "sphere", radius=0.1))
        with pytest.raises(ConfigurationError, match="in collision") as info:
            oracle.query([0.0, 0.0], scene.goal)
        assert info.value.which == "start" and "link1" in info.value.collision
        with pytest.raises(ConfigurationError, match="in collision") as info:
            oracle.query(scene.start, [0.0, 0.0])
        assert info.value.which == "goal"
        with pytest.raises(ConfigurationError, match="has 3 values"):
            oracle.query([0.0, 0.0, 0.0], scene.goal)
        assert oracle.state is None  # refused before any detector process started


def test_a_proof_is_forgotten_when_the_obstacles_change():
    """A start/goal pair proved separated is answered from the proof only while the
    obstacles stay; with the separating posts removed the same query is feasible."""
    scene = load_scene(TORUS)
    with Oracle(scene) as oracle:
        assert oracle.query(scene.start, scene.goal, 20.0).verdict == "infeasible"
        assert oracle.query(scene.goal, scene.start, 20.0).winner == "cache"  # either way round
        for o in scene.obstacles:
            oracle.remove_obstacle(o.name)
        again = oracle.query(scene.start, scene.goal, 20.0)
        assert again.verdict == "feasible" and again.winner != "cache"


def test_lru_keeps_the_most_recently_used_entries_up_to_its_capacity():
    from nopath.planning.oracle import LRU

    cache = LRU(3)
    for k in "abc":
        cache[k] = k.upper()
    assert cache.get("a") == "A"  # a is now the most recent: b goes first
    cache["d"] = "D"
    assert "b" not in cache and all(k in cache for k in "acd") and len(cache) == 3
    assert cache.values() == ["C", "A", "D"]  # least recently used first
    with pytest.raises(ValueError):
        LRU(0)


def test_the_oracle_caches_stay_within_their_caps(monkeypatch):
    """Issue 13: a long oracle run keeps at most PATH_CACHE paths and PROOF_CACHE proofs."""
    from nopath.planning import oracle as oracle_module

    monkeypatch.setattr(oracle_module, "PATH_CACHE", 2)
    monkeypatch.setattr(oracle_module, "PROOF_CACHE", 2)
    scene = load_scene(TORUS)
    grid = scene.grid()
    free = brute_force_free(scene.robot, scene.obstacles, grid)
    cells = np.argwhere(free)
    rng = np.random.default_rng(1)
    with Oracle(scene, grid) as oracle:
        for _ in range(8):
            a, b = grid.centres(cells[rng.choice(len(cells), 2, replace=False)])
            oracle.query(a, b, 20.0)
            oracle._labels = None  # make each proof a new race, not a label lookup
            assert len(oracle._paths) <= 2 and len(oracle._separated) <= 2
        assert len(oracle._paths) + len(oracle._separated) > 0
