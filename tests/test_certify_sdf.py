"""nopath.certify.sdf: closed-form signed distances against coal, and balls that lie inside their shapes."""

import coal
import numpy as np
import pytest

from nopath.certify.sdf import inner_balls, signed_distance, supports_sdf

SHAPES = [coal.Box(0.4, 0.2, 0.6), coal.Sphere(0.25), coal.Cylinder(0.15, 0.5), coal.Capsule(0.1, 0.6)]


def _coal_distance(shape, point):
    """coal's distance from a tiny sphere at ``point`` to ``shape`` (positive outside)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    tf = coal.Transform3s()
    tf.setTranslation(np.asarray(point, dtype=float))
    coal.distance(shape, coal.Transform3s(), coal.Sphere(1e-9), tf, req, res)
    return res.min_distance


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_outside_distances_match_coal(shape):
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.8, 0.8, (200, 3))
    sd = signed_distance(shape, pts)
    outside = sd > 1e-3
    assert outside.sum() > 50
    ref = np.array([_coal_distance(shape, p) for p in pts[outside]])
    assert np.allclose(sd[outside], ref, atol=1e-6)


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_inside_is_negative_and_one_lipschitz(shape):
    rng = np.random.default_rng(1)
    pts = rng.uniform(-0.4, 0.4, (400, 3)) * [0.5, 0.5, 1.0]
    sd = signed_distance(shape, pts)
    assert (sd < 0).sum() > 20
    other = pts + rng.normal(scale=0.05, size=pts.shape)
    assert np.all(np.abs(signed_distance(shape, other) - sd) <= np.linalg.norm(other - pts, axis=1) + 1e-12)
    # a point inside collides with the shape in coal too
    req, res = coal.CollisionRequest(), coal.CollisionResult()
    for p in pts[sd < -1e-3][:20]:
        tf = coal.Transform3s()
        tf.setTranslation(p)
        res.clear()
        assert coal.collide(shape, coal.Transform3s(), coal.Sphere(1e-9), tf, req, res)


def test_box_values():
    box = coal.Box(2.0, 1.0, 4.0)
    assert signed_distance(box, [[0, 0, 0]])[0] == pytest.approx(-0.5)
    assert signed_distance(box, [[3, 0, 0]])[0] == pytest.approx(2.0)
    assert signed_distance(box, [[2, 1.5, 0]])[0] == pytest.approx(np.hypot(1, 1))


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: type(s).__name__)
def test_inner_balls_lie_inside(shape):
    centres, radii = inner_balls(shape)
    assert len(radii) and np.all(radii > 0)
    assert np.all(signed_distance(shape, centres) <= -radii + 1e-12)


def test_meshless_or_unknown_shapes():
    assert not supports_sdf(coal.Cone(0.1, 0.2))
    with pytest.raises(TypeError):
        signed_distance(coal.Cone(0.1, 0.2), [[0, 0, 0]])
    centres, radii = inner_balls(coal.Cone(0.1, 0.2))
    assert len(radii) == 0


def _box_mesh(half, *, open_top=False):
    """A closed triangle mesh of a box of half-sizes ``half`` (m), as a coal BVH (without its +z face
    when ``open_top``)."""
    hx, hy, hz = half
    v = np.array([[x, y, z] for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)], dtype=float)
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    if open_top:
        faces = faces[:-1]
    tris = [t for a, b, c, d in faces for t in ((a, b, c), (a, c, d))]
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(len(tris), len(v))
    mesh.addVertices(v)
    mesh.addTriangles(np.array(tris, dtype=np.int64))
    mesh.endModel()
    return mesh, v, np.array(tris)


def test_mesh_axis_balls_lie_inside_a_closed_mesh():
    from nopath.certify.sdf import closed, mesh_axis_balls, winding_number

    half = (0.05, 0.04, 0.3)
    mesh, v, tris = _box_mesh(half)
    verts = np.asarray([mesh.vertex(i) for i in range(mesh.num_vertices)])
    tri_idx = np.array([[mesh.tri_indices(i)[k] for k in range(3)] for i in range(mesh.num_tris)])
    assert closed(tri_idx)
    assert abs(abs(winding_number(verts, tri_idx, np.zeros(3))) - 1) < 1e-9
    assert abs(winding_number(verts, tri_idx, np.array([0.2, 0.0, 0.0]))) < 1e-9
    centres, radii = mesh_axis_balls(mesh, verts)
    assert len(radii) > 3  # along the long (z) axis
    box = coal.Box(*(2 * np.asarray(half)))
    # every ball inside the box: the centre's depth is at least the radius
    assert np.all(signed_distance(box, centres) <= -radii + 1e-9)
    assert radii.max() > 0.035  # the balls fill the box's 4 cm half-width, not just touch the surface


def test_an_open_mesh_gets_no_axis_balls():
    from nopath.certify.sdf import mesh_axis_balls

    mesh, _, _ = _box_mesh((0.05, 0.04, 0.3), open_top=True)
    verts = np.asarray([mesh.vertex(i) for i in range(mesh.num_vertices)])
    centres, radii = mesh_axis_balls(mesh, verts)
    assert len(radii) == 0


def test_cached_mesh_balls_are_the_balls_and_a_damaged_entry_is_found_afresh(tmp_path, monkeypatch):
    """PairDistances keeps a robot mesh's witness balls in nopath's cache: a second build reads
    them (the same balls, to the last bit), and a damaged entry is replaced by fresh ones."""
    from nopath.certify.distance import PairDistances
    from nopath.model.scene import load_scene
    from nopath.model.scenes import bundled_scene

    monkeypatch.setenv("NOPATH_CACHE_DIR", str(tmp_path))
    scene = load_scene(bundled_scene("s3"))  # the Kinova: mesh links
    fresh = PairDistances(scene.robot, scene.obstacles)
    files = sorted((tmp_path / "balls").glob("*.json"))
    assert files  # one per mesh
    meshes = [g for g, obj in enumerate(scene.robot.geometry.geometryObjects) if hasattr(obj.geometry, "num_tris")]
    cached = PairDistances(scene.robot, scene.obstacles)
    for g in meshes:
        for a, b in zip(cached.balls(g), fresh.balls(g)):
            assert np.array_equal(a, b)
    assert any(len(fresh.balls(g)[0]) for g in meshes)
    for f in files:
        f.write_text('{"centres": [[1, 2]], "radii": "x"}')
    rebuilt = PairDistances(scene.robot, scene.obstacles)
    for g in meshes:
        for a, b in zip(rebuilt.balls(g), fresh.balls(g)):
            assert np.array_equal(a, b)
