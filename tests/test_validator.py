"""RRT-Connect's batch motion validator and its sphere cover (issue 14): never more
permissive than the exact per-state check, and equal to it on whole motions."""

import json
import os
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from nopath import Obstacle, load_scene
from nopath.planning.motion_validator import BatchMotionValidator, bisection_order, motion_points
from nopath.planning.ompl_space import JointSpace
from nopath.planning.race import rrt_connect
from nopath.planning.sphere_cover import _joints, mesh_spheres, primitive_spheres, sphere_cover

from bundled import ROOT, TORUS

S7F = ROOT / "data" / "scenes" / "s7_feasible.yaml"
S8F = ROOT / "data" / "scenes" / "s8_feasible.yaml"
S3 = ROOT / "data" / "scenes" / "s3.yaml"
SCENES = [S7F, S8F, S3, TORUS]


def _random(grid, rng, m):
    return grid.lower + rng.random((m, grid.ndim)) * (np.asarray(grid.upper) - grid.lower)


@pytest.fixture(scope="module", params=SCENES, ids=lambda p: p.stem)
def scene_checker_cover(request):
    scene = load_scene(request.param)
    checker = scene.checker()
    cover = sphere_cover(checker)
    assert cover is not None
    return scene, checker, cover


@pytest.mark.parametrize("kernels", ["numba", "numpy"])
def test_the_cover_flags_every_pair_the_exact_geometry_finds_in_collision(scene_checker_cover, kernels):
    scene, checker, cover = scene_checker_cover
    rng = np.random.default_rng(1)
    configs = _random(scene.grid(), rng, 400)
    flags = cover.flags(configs, kernels)
    gm, data, gdata = checker._single_model()
    hits = 0
    for i, c in enumerate(configs):
        q = checker.robot.to_q(c[None])[:, 0]
        pin.updateGeometryPlacements(checker.robot.model, data, gm, gdata, q)
        for k in range(cover.pair_count):
            if pin.computeCollision(gm, gdata, k):
                hits += 1
                assert flags[i, k], f"pair {checker.collision_pairs()[k]} collides at {c} but is not flagged"
    assert hits > 0  # the random states do collide: the test tests something
    assert not flags.all()  # and the cover does clear pairs


def test_every_vertex_of_every_robot_geometry_lies_in_its_spheres(scene_checker_cover):
    """The compiled forward kinematics agree with Pinocchio's, and the spheres hold the
    geometry (a mesh's vertices; a primitive's are sampled on its surface)."""
    scene, checker, cover = scene_checker_cover
    robot = checker.robot
    rng = np.random.default_rng(2)
    configs = _random(scene.grid(), rng, 5)
    centres = cover.sphere_centres(configs)
    radii = cover.radii
    used = sorted({a for _, a, _ in checker.collision_pairs()} | {b for k, _, b in checker.collision_pairs()
                                                                   if k == "self"})
    data, gdata = robot.model.createData(), pin.GeometryData(robot.geometry)
    for i, c in enumerate(configs):
        pin.updateGeometryPlacements(robot.model, data, robot.geometry, gdata, robot.to_q(c[None])[:, 0])
        for g in used:
            obj = robot.geometry.geometryObjects[g]
            geo = obj.geometry
            if hasattr(geo, "vertices"):
                local = np.asarray(geo.vertices())
            else:
                local = _surface_samples(geo, rng)
            world = local @ np.asarray(gdata.oMg[g].rotation).T + np.asarray(gdata.oMg[g].translation)
            mine = _spheres_of(cover, g, used)
            d = np.linalg.norm(world[:, None, :] - centres[i, mine][None], axis=2)
            assert (d <= radii[mine][None] + 1e-9).any(axis=1).all(), obj.name


def _spheres_of(cover, g, used):
    lo, hi = cover._g[0][used.index(g)]
    return np.arange(lo, hi)


def _surface_samples(geo, rng):
    name = type(geo).__name__
    u = rng.normal(size=(500, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    if name == "Box":
        h = np.asarray(geo.halfSide)
        return u / np.max(np.abs(u) / h, axis=1, keepdims=True)  # onto the box's surface
    if name == "Sphere":
        return u * geo.radius
    z = rng.uniform(-geo.halfLength, geo.halfLength, size=(500, 1))
    ring = u[:, :2] / np.linalg.norm(u[:, :2], axis=1, keepdims=True) * geo.radius
    return np.hstack([ring, z])


def _in_ball(rng, m, radius):
    u = rng.normal(size=(m, 3))
    return u / np.linalg.norm(u, axis=1, keepdims=True) * radius * rng.random((m, 1)) ** (1 / 3)


def test_a_primitive_cover_holds_the_solid():
    """Points inside each primitive (and on its surface) lie in its spheres."""
    import coal

    rng = np.random.default_rng(3)
    m = 2000
    box = coal.Box(0.4, 0.1, 0.05)
    cyl = coal.Cylinder(0.05, 0.6)
    cap = coal.Capsule(0.03, 0.5)
    ball = coal.Sphere(0.2)
    solids = {
        "box": (box, rng.uniform(-1, 1, (m, 3)) * np.asarray(box.halfSide)),
        "box surface": (box, _surface_samples(box, rng)),
        "cylinder": (cyl, np.hstack([_in_ball(rng, m, cyl.radius)[:, :2],
                                     rng.uniform(-cyl.halfLength, cyl.halfLength, (m, 1))])),
        "cylinder surface": (cyl, _surface_samples(cyl, rng)),
        "capsule": (cap, np.column_stack([np.zeros(m), np.zeros(m), rng.uniform(-cap.halfLength, cap.halfLength, m)])
                    + _in_ball(rng, m, cap.radius)),
        "sphere": (ball, _surface_samples(ball, rng)),
    }
    for name, (geo, pts) in solids.items():
        centres, radii = primitive_spheres(geo)
        d = np.linalg.norm(pts[:, None, :] - centres[None], axis=2)
        assert (d <= radii[None]).any(axis=1).all(), name


def test_a_mesh_cover_holds_long_triangles():
    """A sliver 1 m long: split before clustering, every point of it is covered."""
    verts = np.array([[0, 0, 0], [1.0, 0, 0], [0, 0.02, 0], [1.0, 0.02, 0.01]])
    tris = np.array([[0, 1, 2], [1, 3, 2]])
    centres, radii = mesh_spheres(verts, tris)
    rng = np.random.default_rng(4)
    for a, b, c in tris:
        w = rng.dirichlet(np.ones(3), size=300)
        pts = w @ verts[[a, b, c]]
        d = np.linalg.norm(pts[:, None, :] - centres[None], axis=2)
        assert (d <= radii[None]).any(axis=1).all()
    assert radii.max() < 0.2  # not one sphere around the whole sliver


def test_motion_points_are_the_final_checks_points():
    grid = load_scene(S3).grid()
    rng = np.random.default_rng(5)
    for _ in range(50):
        a, b = _random(grid, rng, 2)
        pts = motion_points(a, b, 0.5 * grid.step, np.asarray(grid.wraps))
        assert np.allclose(pts, grid.densify(np.array([a, b]))[1:])


@pytest.mark.parametrize("n", [1, 2, 3, 7, 8, 33])
def test_bisection_order_visits_every_point_once_end_first(n):
    order = bisection_order(n)
    assert order[0] == n - 1 and sorted(order) == list(range(n))


def test_the_validator_agrees_with_the_exact_check_on_whole_motions(scene_checker_cover):
    """A motion is valid exactly when the exact checker finds every one of its points free,
    and a colliding motion reports the cell of a colliding point."""
    scene, checker, cover = scene_checker_cover
    grid = scene.grid()
    js = JointSpace(grid)
    cells = []
    si, validity = js.space_information(checker, cells.append, cover)
    mv = validity.motions
    assert isinstance(mv, BatchMotionValidator) and si.getMotionValidator() is mv
    rng = np.random.default_rng(6)
    s1, s2 = si.allocState(), si.allocState()
    outcomes = set()
    for _ in range(150):
        a = _random(grid, rng, 1)[0]
        b = np.clip(a + rng.normal(0.0, 0.4, grid.ndim), grid.lower, np.asarray(grid.upper) - 1e-9)
        js.fill(s1, a)
        js.fill(s2, b)
        pts = motion_points(js.to_array(s1), js.to_array(s2), 0.5 * grid.step, np.asarray(grid.wraps))
        truth = not checker.in_collision(pts).any()
        before = len(cells)
        assert mv.checkMotion(s1, s2) == truth
        if not truth:
            assert len(cells) == before + 1
            colliding = {js.cell_index(p) for p in pts[checker.in_collision(pts)]}
            assert cells[-1] in colliding
        outcomes.add(truth)
        state_truth = checker.is_free(b)
        assert si.isValid(s2) == state_truth
    assert outcomes == {True, False}


def test_the_validator_refuses_the_last_valid_form():
    scene = load_scene(TORUS)
    checker = scene.checker()
    js = JointSpace(scene.grid())
    si, validity = js.space_information(checker, None, sphere_cover(checker))
    with pytest.raises(TypeError, match="last-valid"):
        validity.motions.checkMotion(si.allocState(), si.allocState(), object())


def test_rrt_connect_with_batch_motions_finds_a_checked_path_on_a_seven_joint_arm():
    scene = load_scene(S8F)
    checker = scene.checker()
    status, path, _ = rrt_connect(scene, 30.0, checker=checker, seed=3)
    assert status == "EXACT_SOLUTION"
    assert not checker.in_collision(scene.grid().densify(path)).any()


def test_rrt_connect_reports_colliding_motions_as_hints():
    scene = load_scene(ROOT / "data" / "scenes" / "wall4.yaml")
    cells: list[int] = []
    rrt_connect(scene, 1.0, grid=scene.grid(72), on_collision=cells.append, seed=1)
    assert cells and all(0 <= c < 72 ** 4 for c in cells)


def test_a_free_flyer_has_no_sphere_cover():
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    assert _joints(model) is None
    model2 = pin.Model()
    model2.addJoint(0, pin.JointModelRY(), pin.SE3.Identity(), "j")
    assert _joints(model2) is not None


def test_a_cached_mesh_cover_is_the_cover_and_a_damaged_entry_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("NOPATH_CACHE_DIR", str(tmp_path))
    scene = load_scene(S8F)
    fresh = sphere_cover(scene.checker())
    files = sorted((tmp_path / "covers").glob("*.json"))
    assert files  # one per mesh
    cached = sphere_cover(scene.checker())
    assert np.array_equal(cached.radii, fresh.radii)
    for f in files:
        f.write_text('{"centres": "oops"}')
    rebuilt = sphere_cover(scene.checker())
    assert np.array_equal(rebuilt.radii, fresh.radii)
    configs = _random(scene.grid(), np.random.default_rng(7), 50)
    assert np.array_equal(rebuilt.flags(configs), fresh.flags(configs))


@pytest.mark.parametrize("pooled", [True, False])
def test_pair_checks_agree_with_the_full_exact_check(pooled, monkeypatch):
    """``pairs_collide`` over every pair is ``not is_free``; ``pairs_hits_q`` (a pool with some
    pairs active, or one configuration at a time) equals ``pairs_collide`` on the same pairs."""
    import nopath.model.collision as collision

    if not pooled:
        monkeypatch.setattr(collision, "PAIR_POOL_MAX_BYTES", 0)
    scene = load_scene(S8F)
    checker = scene.checker()
    rng = np.random.default_rng(8)
    configs = _random(scene.grid(), rng, 120)
    every = range(len(checker.collision_pairs()))
    full = np.array([checker.pairs_collide(c, every) for c in configs])
    assert np.array_equal(full, ~np.array([checker.is_free(c) for c in configs]))
    assert full.any() and not full.all()
    q = checker.robot.to_q(configs)
    for _ in range(5):
        some = rng.choice(len(every), size=10, replace=False)
        expected = [checker.pairs_collide(c, some) for c in configs]
        assert np.array_equal(checker.pairs_hits_q(q, some), expected)
    assert (checker._pair_pool() is not None) == pooled


def test_rrt_connects_range_is_a_fifth_of_the_mean_joint_range():
    """Not OMPL's default, a fifth of the *sum* of the joint ranges (7 times as long on a Panda)."""
    from nopath.planning.race import _RRTConnect, rrt_range

    scene = load_scene(S8F)
    grid = scene.grid()
    checker = scene.checker()
    spans = np.asarray(grid.upper) - np.asarray(grid.lower)
    assert rrt_range(grid) == pytest.approx(0.2 * spans.mean())
    planner = _RRTConnect(scene, grid, checker, np.asarray(scene.start), np.asarray(scene.goal), None, 1)
    planner.solve(0.01)
    assert planner.ss.getPlanner().getRange() == pytest.approx(rrt_range(grid))
    default = _RRTConnect(scene, grid, checker, np.asarray(scene.start), np.asarray(scene.goal), None, 1,
                          range_rad=0.0)
    default.solve(0.01)
    assert default.ss.getPlanner().getRange() == pytest.approx(0.2 * spans.sum())


def test_the_per_state_validator_still_plans():
    scene = load_scene(TORUS)
    checker = scene.checker()
    status, path, _ = rrt_connect(scene, 10.0, goal=[1.2, -0.5], checker=checker, seed=2, batch_motions=False)
    assert status == "EXACT_SOLUTION"
    assert not checker.in_collision(scene.grid().densify(path)).any()


def _every_primitive(scene):
    """The scene with one obstacle of each primitive kind added near the robot, turned."""
    extra = [Obstacle("ball", "sphere", radius=0.08, position=(0.3, 0.1, 0.4)),
             Obstacle("can", "cylinder", radius=0.05, length=0.3, position=(-0.2, 0.3, 0.3), rpy=(0.4, 0.2, 0.0)),
             Obstacle("pill", "capsule", radius=0.04, length=0.25, position=(0.1, -0.3, 0.5), rpy=(0.0, 1.0, 0.3)),
             Obstacle("slab", "box", size=(0.3, 0.05, 0.2), position=(0.25, 0.25, 0.2), rpy=(0.3, 0.0, 0.7))]
    return scene.with_obstacles(list(scene.obstacles) + extra)


@pytest.mark.parametrize("name", ["s8_feasible", "s7_feasible", "s1", "s2", "two_link_torus", "s3"])
def test_the_numpy_and_the_compiled_kernels_flag_the_same_pairs(name):
    """Revolute (bounded and continuous) and prismatic joints, self pairs, and obstacles of
    every primitive: the NumPy kernels a cold planning process uses are the compiled ones."""
    scene = _every_primitive(load_scene(ROOT / "data" / "scenes" / f"{name}.yaml"))
    cover = sphere_cover(scene.checker())
    rng = np.random.default_rng(11)
    grid = scene.grid()
    configs = _random(grid, rng, 300)
    # and motions: runs of nearby configurations, as the motion validator batches them
    starts = _random(grid, rng, 20)
    runs = np.vstack([a + np.linspace(0, 1, 15)[:, None] * 0.2 * rng.standard_normal(grid.ndim) for a in starts])
    for batch in (configs, runs, configs[:1]):
        numpy_flags = cover.flags(batch, "numpy")
        assert numpy_flags.shape == (len(batch), cover.pair_count)
        assert np.array_equal(numpy_flags, cover.flags(batch, "numba"))
    assert cover.flags(configs, "numpy").any() and not cover.flags(configs, "numpy").all()


def test_the_cover_refuses_unknown_kernels():
    cover = sphere_cover(load_scene(TORUS).checker())
    with pytest.raises(ValueError, match="numpy"):
        cover.flags(np.zeros((1, 2)), "cuda")


_COLD_PLANNER = """
import json, sys
from nopath.cli import main
code = main(["solve", sys.argv[1], "--json", "--time-limit", "30"])
import nopath.planning.sphere_cover as sc
print(json.dumps({"code": code, "numba": "numba" in sys.modules, "numpy_s": sc._numpy_s, "switch_s": sc.SWITCH_S}))
"""


def test_a_cold_race_on_a_seven_joint_arm_plans_without_loading_numba_until_it_pays():
    """On a 6/7-joint arm the race's detector runs in its own process; this process only plans,
    with the NumPy kernels, and loads numba only once they have taken SWITCH_S."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    run = subprocess.run([sys.executable, "-c", _COLD_PLANNER, str(S8F)], capture_output=True, text=True, env=env,
                         timeout=120)
    report = json.loads(run.stdout.strip().splitlines()[-1])
    answer = json.loads(run.stdout.strip().splitlines()[-2])
    assert report["code"] == 0 and answer["verdict"] == "feasible", run.stdout + run.stderr
    assert report["numpy_s"] > 0  # the NumPy kernels ran
    assert report["numba"] == (report["numpy_s"] >= report["switch_s"]), report
