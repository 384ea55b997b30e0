"""The soak suite (issue 13): one oracle through queries and obstacle changes, re-checked by fresh proofs.

The tiny mode runs here; its timings are not asserted (they belong to the harness),
its structure and its zero-disagreement property are.
"""

import numpy as np
import pytest

from nopath.bench.harness import SUITES
from nopath.bench.plan import PLANS
from nopath.bench.soak import (MAX_REDRAWS, MIN_FREE_SHARE, SOAK, ObstacleChanges, checker_of, free_share, growth,
                               suite_soak, workspace)
from nopath.bench.variants import TORUS, load_variant
from nopath.planning.oracle import Oracle


@pytest.fixture(scope="module")
def soak(request):
    """The tiny soak run: the session's all-suites run's (tests/test_bench.py runs it anyway), or one of its own."""
    if any("tiny_bench" in item.fixturenames for item in request.session.items):
        return request.getfixturevalue("tiny_bench").results["soak"]
    return suite_soak(PLANS["tiny"], None)


def test_soak_is_a_registered_suite():
    assert SUITES["soak"] is suite_soak


def test_one_run_per_scene_with_every_query_accounted_for(soak):
    spec = SOAK["tiny"]
    assert [r["scene"] for r in soak.runs] == list(spec.scenes)
    for r in soak.runs:
        assert r["verdict"] == "ok", r.get("error")
        assert r["answered"] + r["skipped"] == spec.queries
        assert sum(r["verdicts"].values()) == sum(r["winners"].values()) == r["answered"]
        assert r["cache_hits"] == r["winners"].get("cache", 0)
        assert sum(r["changes"].values()) == spec.queries // spec.change_every


def test_memory_is_sampled_from_the_start_to_the_end(soak):
    spec = SOAK["tiny"]
    for r in soak.runs:
        queries = [s["query"] for s in r["samples"]]
        assert queries == list(range(0, spec.queries + 1, spec.sample_every))
        assert all(s["rss_mb"] > 0 for s in r["samples"])
        assert all(s["worker_rss_mb"] > 0 for s in r["samples"][1:])  # the worker starts with the first race
        g = growth(r, spec.baseline_query)
        assert g is not None and g[1] == r["samples"][-1]["rss_mb"]


def test_fresh_proofs_never_contradict_the_oracle(soak):
    """The property of the suite: no ``infeasible`` against ``feasible``, either way round."""
    for r in soak.runs:
        assert r["rechecks"], "tiny mode re-checks some queries"
        for c in r["rechecks"]:
            assert c["fresh"] in ("infeasible", "feasible", "unknown"), c
            assert {c["oracle"], c["fresh"]} != {"infeasible", "feasible"}, c
        assert r["disagreements"] == 0


def test_the_markdown_reports_memory_rechecks_and_the_curve(soak):
    md = soak.markdown
    for heading in ("**Queries**", "**Resident memory**", "**Re-checks**", "**Memory curve**"):
        assert heading in md
    assert "soak.png" in soak.figures


def test_the_workspace_of_a_planar_arm_is_flat_and_within_its_reach():
    scene = load_variant((TORUS, 1.0))
    lo, hi = workspace(scene, np.random.default_rng(0))
    reach = 1.8  # the two links, 1.0 m and 0.8 m
    assert lo[2] == hi[2] == 0.0
    assert np.all(lo[:2] >= -reach) and np.all(hi[:2] <= reach) and np.all(hi[:2] - lo[:2] > 1.0)


def test_growth_is_measured_from_the_baseline_sample():
    run = {"samples": [{"query": q, "rss_mb": mb} for q, mb in ((0, 100.0), (10, 150.0), (20, 151.0), (30, 158.0))]}
    assert growth(run, 10) == (150.0, 158.0, 8.0)
    assert growth(run, 30) is None  # one sample is no curve


def test_modes_are_ordered_by_size():
    tiny, quick, full = SOAK["tiny"], SOAK["quick"], SOAK["full"]
    assert tiny.queries < quick.queries < full.queries
    assert full.queries == 10_000 and full.queries // full.change_every == 1_000
    assert set(full.scenes) == {"s2", "s4"} and full.recheck_share == pytest.approx(0.02)


def test_changes_keep_names_unique_counts_bounded_and_obstacles_in_the_workspace():
    scene = load_variant((TORUS, 1.0))
    rng = np.random.default_rng(3)
    box = workspace(scene, rng)
    limits = (np.array([j.lower for j in scene.robot.joints]), np.array([j.upper for j in scene.robot.joints]))
    changes = ObstacleChanges(scene.obstacles, box, limits)
    n0 = len(scene.obstacles)
    kinds = {"move": 0, "add": 0, "remove": 0}
    with Oracle(scene) as oracle:  # no query: no detector process starts
        for _ in range(60):
            before = {o.name: o for o in oracle.scene.obstacles}
            kind = changes.apply(oracle, rng)
            kinds[kind] += 1
            after = {o.name: o for o in oracle.scene.obstacles}
            names = [o.name for o in oracle.scene.obstacles]
            assert len(names) == len(set(names))
            assert max(1, n0 - 2) <= len(names) <= n0 + 3
            if kind == "move":
                assert set(after) == set(before)
                moved = [n for n in after if after[n] != before[n]]
                assert len(moved) == 1
                assert np.all(np.asarray(after[moved[0]].position) >= box[0] - 1e-12)
                assert np.all(np.asarray(after[moved[0]].position) <= box[1] + 1e-12)
            else:
                assert abs(len(after) - len(before)) == 1
    assert min(kinds.values()) > 0


def test_a_change_that_blocks_every_configuration_is_redrawn():
    scene = load_variant((TORUS, 1.0))
    limits = (np.array([j.lower for j in scene.robot.joints]), np.array([j.upper for j in scene.robot.joints]))
    rng = np.random.default_rng(0)
    at_base = (np.zeros(3), np.zeros(3))  # every pose on link 1's joint: nothing is free
    with Oracle(scene) as oracle:
        blocked = ObstacleChanges(scene.obstacles, at_base, limits)
        while blocked.apply(oracle, rng) == "remove":
            pass
        assert blocked.redrawn == MAX_REDRAWS and free_share(checker_of(oracle), limits, rng) == 0.0
    with Oracle(scene) as oracle:
        roomy = ObstacleChanges(scene.obstacles, workspace(scene, rng), limits)
        for _ in range(10):
            roomy.apply(oracle, rng)
        assert roomy.redrawn < 10 and free_share(checker_of(oracle), limits, rng) >= MIN_FREE_SHARE
