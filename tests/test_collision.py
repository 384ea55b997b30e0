"""Link-wise collision checker: the broad phase answers exactly as the plain pools do."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from nopath.model.collision import BROADPHASE_MIN_PAIRS
from nopath.model.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"
BUNDLED = sorted(p.stem for p in SCENES.glob("*.yaml"))


def _configs(scene, m: int, seed: int) -> np.ndarray:
    """Uniform random configurations within the joint limits (rad / m)."""
    grid = scene.grid(16)
    rng = np.random.default_rng(seed)
    return rng.uniform(grid.lower, grid.upper, size=(m, grid.ndim))


@pytest.mark.parametrize("name", BUNDLED)
def test_broadphase_groups_agree_with_plain_pools(name):
    scene = load_scene(SCENES / f"{name}.yaml")
    checker = scene.checker(threads=2)
    configs = _configs(scene, 1500, seed=len(name))
    q = np.asfortranarray(checker.robot.to_q(configs))
    broad = 0
    for group, pool in zip(checker.groups, checker._pools):
        plain = checker._make_pool(group, broadphase=False)
        other = checker._make_pool(group, broadphase=True)
        want = np.asarray(pin.computeCollisionsInParallel(2, plain, q, True), dtype=bool)
        for p in (pool, other):
            got = np.asarray(pin.computeCollisionsInParallel(2, p, q, True), dtype=bool)
            np.testing.assert_array_equal(got, want, err_msg=f"{name}: {group.label}")
        broad += isinstance(pool, pin.BroadPhaseManagerPool_DynamicAABBTreeCollisionManager)
    # the rule picks the broad phase for every large obstacle group, and only those
    expected = sum(g.kind == "obstacle" and len(g.pairs) >= BROADPHASE_MIN_PAIRS for g in checker.groups)
    assert broad == expected


def test_first_hits_match_single_configuration_checks():
    """first_hits (batched, broad phase where chosen) against Pinocchio's serial
    computeCollisions on the full geometry model, one configuration at a time."""
    scene = load_scene(SCENES / "s4.yaml")
    checker = scene.checker(threads=2)
    configs = _configs(scene, 400, seed=7)
    hits = checker.first_hits(configs)
    robot = checker.robot
    gm = pin.GeometryModel()
    for g in robot.geometry.geometryObjects:
        gm.addGeometryObject(pin.GeometryObject(g))
    first_obstacle = len(gm.geometryObjects)
    for o in checker.obstacles:
        gm.addGeometryObject(o.geometry_object())
    for group in checker.groups:
        for a, b in group.pairs:
            gm.addCollisionPair(pin.CollisionPair(a, b if group.kind == "self" else first_obstacle + b))
    data, gdata = robot.model.createData(), pin.GeometryData(gm)
    q = robot.to_q(configs)
    serial = np.array([pin.computeCollisions(robot.model, data, gm, gdata, q[:, i], True) for i in range(len(configs))])
    np.testing.assert_array_equal(hits >= 0, serial)
    assert 0 < serial.mean() < 1  # both outcomes occur


@pytest.mark.parametrize("name", ["s4", "s6", "s3", "wall4"])
def test_remembered_group_answers_match_direct_checks(name):
    """first_hits_cells (tables of group answers) against first_hits at the cell centres,
    in small batches of shuffled cells whose prefixes repeat within and across batches."""
    scene = load_scene(SCENES / f"{name}.yaml")
    checker = scene.checker(threads=2)
    grid = scene.grid(12)
    rng = np.random.default_rng(3)
    # many prefixes: most batches hold keys not seen before, in no sorted order
    prefixes = rng.integers(0, np.array(grid.shape), size=(4000, grid.ndim))
    memoised = [m is not None for m in checker._memos_for(grid)]
    assert any(memoised) and not all(memoised)
    hits = 0
    for size in list(range(1, 40)) * 3 + [200, 600]:
        cells = prefixes[rng.integers(0, len(prefixes), size)].copy()
        last = rng.integers(0, grid.shape[-1], size)
        cells[:, -1] = last  # same first n-1 indices, new last index
        cells = cells[rng.permutation(size)]
        got = checker.first_hits_cells(grid, cells)
        want = checker.first_hits(grid.centres(cells))
        np.testing.assert_array_equal(got, want, err_msg=f"{name}, batch of {size}")
        hits += int((want >= 0).sum())
    assert hits > 0


def test_cell_checks_refuse_bad_cells_and_groups():
    scene = load_scene(SCENES / "s2.yaml")
    checker = scene.checker(threads=1)
    grid = scene.grid(8)
    with pytest.raises(ValueError, match=r"\(m, 4\)"):
        checker.first_hits_cells(grid, np.zeros((3, 2), dtype=int))
    with pytest.raises(ValueError, match="within the grid 8x8x8x8"):
        checker.first_hits_cells(grid, [[0, 0, 0, 8]])
    with pytest.raises(ValueError, match="groups must be indices"):
        checker.first_hits_cells(grid, [[0, 0, 0, 0]], groups=[len(checker.groups)])


def test_prefix_boxes_refuse_bad_levels_and_heads():
    from nopath.cspace.bitmap import Bitmap

    bitmap = Bitmap(load_scene(SCENES / "s2.yaml").grid(6))
    with pytest.raises(ValueError, match="k must be 1..3"):
        bitmap.block_prefix_cells(4, [0])
    with pytest.raises(ValueError, match="0..35"):
        bitmap.block_prefix_cells(2, [36])
    assert bitmap.block_prefix_cells(2, [35]) == 36  # one (q1, q2, *, *) box of 6 x 6 cells


# -- threads and the pools' memory (issue 13: `--threads 1000` ran to 24 GB) --------------------
def test_threads_above_the_cores_are_capped_with_a_warning(caplog):
    from nopath.model.collision import LinkwiseChecker, default_threads

    scene = load_scene(SCENES / "s2.yaml")
    with caplog.at_level("WARNING", logger="nopath.model.collision"):
        checker = LinkwiseChecker(scene.robot, scene.obstacles, threads=1000)
    assert checker.threads == default_threads()
    assert any("more than the" in r.getMessage() and "cores" in r.getMessage() for r in caplog.records)
    assert LinkwiseChecker(scene.robot, scene.obstacles, threads=1).threads == 1
    with pytest.raises(ValueError, match="at least 1"):
        LinkwiseChecker(scene.robot, scene.obstacles, threads=0)


def test_pool_memory_per_thread_counts_the_meshes():
    """The Kinova's mesh pools cost about 240 MB per thread (measured 257 MB), a planar chain's almost nothing."""
    from nopath.model.collision import LinkwiseChecker

    kinova = load_scene(SCENES / "s4.yaml")
    planar = load_scene(SCENES / "s2.yaml")
    heavy = LinkwiseChecker(kinova.robot, kinova.obstacles, threads=1).pool_bytes_per_thread
    light = LinkwiseChecker(planar.robot, planar.obstacles, threads=1).pool_bytes_per_thread
    assert 150e6 < heavy < 400e6 and light < 10e6


def test_threads_are_capped_at_what_the_pools_memory_allows(monkeypatch, caplog):
    import nopath.model.collision as collision

    scene = load_scene(SCENES / "s4.yaml")
    checker = collision.LinkwiseChecker(scene.robot, scene.obstacles, threads=1)
    monkeypatch.setattr(collision, "default_threads", lambda: 64)
    # room for three threads' pools within POOL_MEMORY_SHARE of the available memory
    room = 3.5 * checker.pool_bytes_per_thread / collision.POOL_MEMORY_SHARE
    monkeypatch.setattr(collision, "available_memory_bytes", lambda: int(room))
    with caplog.at_level("WARNING", logger="nopath.model.collision"):
        threads = checker._capped_threads(50)
    assert threads == 3 and any("MB per thread" in r.getMessage() for r in caplog.records)


# -- remembered answers: a bounded number of grids (issue 13, long oracle runs) -----------------
def test_remembered_answers_are_kept_for_the_last_grids_only():
    from nopath.model.collision import MEMO_GRIDS

    scene = load_scene(SCENES / "s4.yaml")
    checker = scene.checker(threads=1)
    fresh = scene.checker(threads=1)
    grids = [scene.grid(n) for n in range(10, 10 + MEMO_GRIDS + 3)]
    rng = np.random.default_rng(0)
    cells = {g.cells: rng.integers(0, np.asarray(g.shape), size=(64, g.ndim)) for g in grids}
    for g in grids:
        checker.first_hits_cells(g, cells[g.cells])
        checker.first_hits_cells(grids[0], cells[grids[0].cells])  # the first grid stays in use
    assert len(checker._memos) == MEMO_GRIDS
    kept = {key[2] for key in checker._memos}
    assert grids[0].cells in kept and grids[1].cells not in kept and grids[-1].cells in kept
    for g in (grids[1], grids[0], grids[-1]):  # an evicted grid is checked afresh: same answers
        np.testing.assert_array_equal(checker.first_hits_cells(g, cells[g.cells]),
                                      fresh.first_hits_cells(g, cells[g.cells]))
    assert len(checker._memos) == MEMO_GRIDS
