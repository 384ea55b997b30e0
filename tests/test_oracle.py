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


# -- certified answers (issue 12, item 6) ------------------------------------------------------

def _refusing_certify_verdict(monkeypatch):
    """Make the oracle's certification fail, counting its calls."""
    from nopath.certify.verdict import Certification
    from nopath.planning import oracle as oracle_module

    calls = []

    def refuse(*args, **kwargs):
        calls.append(args)
        return Certification(False, "refused for the test")

    monkeypatch.setattr(oracle_module, "certify_verdict", refuse)
    return calls


def test_a_cached_proof_is_certified_only_when_its_certification_succeeds_and_then_stays_certified(monkeypatch):
    from nopath.planning.oracle import CertifiedAnswer
    from nopath.planning.race import RaceResult

    scene = load_scene(TORUS)
    with Oracle(scene) as oracle:
        plain = oracle.query(scene.start, scene.goal, 20.0)
        assert plain.verdict == "infeasible" and type(plain) is RaceResult and "certified" not in plain.to_dict()
        with monkeypatch.context() as m:  # an uncertified proof in the cache is not reported certified
            calls = _refusing_certify_verdict(m)
            refused = oracle.query(scene.start, scene.goal, 20.0, certify=True)
            assert isinstance(refused, CertifiedAnswer) and refused.winner == "cache" and len(calls) == 1
            assert refused.verdict == "infeasible" and refused.certified is False
            assert refused.certify_reason == "refused for the test"
        first = oracle.query(scene.start, scene.goal, 20.0, certify=True)
        assert first.winner == "cache" and first.certified is True and first.distance_queries > 0
        assert "no path exists" in first.certify_reason and first.clearance_bound_m is None
        truth = nopath_prove(scene)
        assert first.finest_cell_width == truth.finest_cell_width
        with monkeypatch.context() as m:  # the kept certificate answers; nothing is measured again
            calls = _refusing_certify_verdict(m)
            for s, g, eps in ((scene.start, scene.goal, None), (scene.goal, scene.start, None),
                              (scene.start, scene.goal, 0.05)):
                again = oracle.query(s, g, 20.0, certify=True, clearance=eps)
                assert again.winner == "cache" and again.certified is True and again.distance_queries == 0
                assert again.certify_reason == first.certify_reason
            assert calls == []
        assert type(oracle.query(scene.start, scene.goal, 20.0)) is RaceResult  # without certify: today's answer
        oracle.move_obstacle("far_post", position=(1.3, 1.3, 0.0))
        assert len(oracle._separated) == 0  # certificates are forgotten with the proofs


def nopath_prove(scene, **kwargs):
    import nopath

    return nopath.prove(scene, certify=True, **kwargs)


def test_a_clearance_certificate_answers_larger_clearances_only():
    scene = load_scene(TORUS)
    with Oracle(scene, certify=True, clearance=0.05) as oracle:
        first = oracle.query(scene.start, scene.goal, 20.0)
        assert first.verdict == "infeasible" and first.certified and first.clearance_bound_m == 0.05
        assert "no path keeps 0.05 m of clearance" in first.certify_reason
        larger = oracle.query(scene.goal, scene.start, 20.0, clearance=0.1)
        assert larger.winner == "cache" and larger.certified and larger.distance_queries == 0
        assert larger.clearance_bound_m == 0.05  # what was proved, which implies the 0.1 m answer
        collision = oracle.query(scene.start, scene.goal, 20.0, clearance=0.0)  # 0.05 m does not imply it
        assert collision.certified and collision.distance_queries > 0 and collision.clearance_bound_m is None
        assert "no path exists" in collision.certify_reason


def test_a_certified_path_replaces_the_cached_one_and_passes_the_segment_test(monkeypatch):
    from nopath.certify.distance import PairDistances
    from nopath.certify.segment import certify_path

    scene = load_scene(TORUS)
    distances = PairDistances(scene.robot, scene.obstacles)
    with Oracle(scene) as oracle:
        plain = oracle.query(scene.start, SAME_COMPONENT_GOAL, 20.0)
        assert plain.verdict == "feasible" and not hasattr(plain, "certified")
        with monkeypatch.context() as m:
            _refusing_certify_verdict(m)
            assert oracle.query(scene.start, SAME_COMPONENT_GOAL, 20.0, certify=True).certified is False
        first = oracle.query(scene.start, SAME_COMPONENT_GOAL, 20.0, certify=True)
        assert first.winner == "cache" and first.certified and "segment test" in first.certify_reason
        assert certify_path(distances, first.path, max_depth=0).certified  # each segment as it is
        assert np.allclose(first.path[[0, -1]], [scene.start, SAME_COMPONENT_GOAL])
        with monkeypatch.context() as m:
            calls = _refusing_certify_verdict(m)
            back = oracle.query(SAME_COMPONENT_GOAL, scene.start, 20.0, certify=True)
            assert calls == [] and back.certified and back.distance_queries == 0
        assert np.allclose(back.path, first.path[::-1])


def test_the_oracle_option_certifies_every_answer_and_a_query_can_opt_out():
    from nopath.planning.oracle import CertifiedAnswer

    scene = load_scene(TORUS)
    with Oracle(scene, certify=True) as oracle:
        raced = oracle.query(scene.start, scene.goal, 20.0)
        assert raced.winner == "nopath" and isinstance(raced, CertifiedAnswer) and raced.certified
        assert raced.to_dict()["certified"] is True
        assert not isinstance(oracle.query(scene.start, scene.goal, 20.0, certify=False), CertifiedAnswer)
        path = oracle.query(scene.start, SAME_COMPONENT_GOAL, 20.0)
        assert path.verdict == "feasible" and path.winner != "cache" and path.certified
        assert oracle.query(SAME_COMPONENT_GOAL, scene.start, 20.0).certified  # the reverse, from the cache


@pytest.mark.parametrize("cache, reduce", [(True, True), (False, None)])
def test_without_a_shared_bitmap_the_oracle_certifies_its_own_proof(cache, reduce):
    """The ladder's level bitmaps live in the detector process, and without the cache no bitmap
    outlives the race: the oracle proves the query again here and certifies that proof."""
    scene = load_scene(TORUS)
    ladder = bool(reduce)
    truth = nopath_prove(scene, ladder=ladder)
    with Oracle(scene, cache=cache, reduce=reduce, certify=True) as oracle:
        res = oracle.query(scene.start, scene.goal, 20.0)
        assert res.verdict == "infeasible" and res.certified
        assert res.finest_cell_width == truth.finest_cell_width
        assert oracle.state is None
        assert (len(oracle._levels) > 0) == (cache and ladder)
        oracle.remove_obstacle("far_post")
        assert oracle._levels == {}


def test_certify_options_of_the_oracle_are_checked():
    from nopath.exceptions import OptionsError

    scene = load_scene(TORUS)
    with pytest.raises(OptionsError, match="clearance must be a finite distance"):
        Oracle(scene, clearance=-1.0)
    with Oracle(scene) as oracle:
        with pytest.raises(OptionsError, match="query with certify=True"):
            oracle.query(scene.start, scene.goal, clearance=0.05)
        with pytest.raises(OptionsError, match="clearance must be a finite distance"):
            oracle.query(scene.start, scene.goal, certify=True, clearance=float("nan"))
        assert oracle.state is None


def test_a_detector_killed_in_a_certified_query_keeps_the_fault_handling():
    """Certification runs after the race, in this process: a killed worker still leaves the
    bitmap from before the query, nothing learned, and an uncertified ``unknown``."""
    from test_faults import KILLED, WALL4, _Killer

    scene = load_scene(WALL4)
    with Oracle(scene, scene.grid(72), certify=True) as oracle:
        killer = _Killer(lambda: oracle._worker, 1.0)
        res = oracle.query(scene.start, scene.goal, 60.0)
        killer.join(5.0)
        assert res.verdict is Verdict.UNKNOWN and res.reason == KILLED
        assert res.certified is False and res.certify_reason == "the answer is unknown: nothing to certify"
        assert np.count_nonzero(oracle.state) == 0
        assert oracle._labels is None and len(oracle._separated) == 0 and len(oracle._paths) == 0
        assert oracle._worker is not None and oracle._worker.failure() is None
