"""nopath.model.obstacles: each shape's geometry and pose, and the checks at construction."""

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

from nopath.exceptions import SceneError
from nopath.exceptions import ObstacleError
from nopath.model.obstacles import SHAPES, Obstacle

CUBE_OBJ = "\n".join(
    [f"v {x} {y} {z}" for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
    + ["f 1 3 4 2", "f 5 6 8 7", "f 1 2 6 5", "f 3 7 8 4", "f 1 5 7 3", "f 2 4 8 6"]
) + "\n"


def _rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll), written out."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def _touches(o: Obstacle, point) -> bool:
    """Whether a 1 mm ball at ``point`` (world frame, m) collides with the obstacle."""
    request, result = coal.CollisionRequest(), coal.CollisionResult()
    ball = coal.Transform3s(np.eye(3), np.asarray(point, dtype=float))
    M = o.placement()
    coal.collide(o.collision_geometry(), coal.Transform3s(M.rotation, M.translation),
                 coal.Sphere(1e-3), ball, request, result)
    return result.isCollision()


# -- geometry and placement ----------------------------------------------------------------------
def test_box_geometry_and_rotated_pose():
    o = Obstacle("b", "box", position=(1.0, 2.0, 0.5), rpy=(0.1, -0.2, 0.7), size=(0.4, 0.2, 1.0))
    geom = o.collision_geometry()
    assert isinstance(geom, coal.Box)
    np.testing.assert_allclose(geom.halfSide, [0.2, 0.1, 0.5])
    M = o.placement()
    np.testing.assert_allclose(M.rotation, _rpy_matrix(0.1, -0.2, 0.7), atol=1e-12)
    np.testing.assert_allclose(M.translation, [1.0, 2.0, 0.5])
    # a point 0.18 m along the box's own x axis is inside; 0.18 m along its y axis is not
    R = M.rotation
    assert _touches(o, M.translation + 0.18 * R[:, 0])
    assert not _touches(o, M.translation + 0.18 * R[:, 1])


@pytest.mark.parametrize("shape,cls", [("cylinder", coal.Cylinder), ("capsule", coal.Capsule)])
def test_cylinder_and_capsule_lie_along_their_local_z(shape, cls):
    o = Obstacle("c", shape, position=(0.0, 0.0, 1.0), rpy=(0.0, math.pi / 2, 0.0), radius=0.1, length=0.6)
    geom = o.collision_geometry()
    assert isinstance(geom, cls)
    assert (geom.radius, geom.halfLength) == pytest.approx((0.1, 0.3))
    # pitched by 90 deg, the local z axis is the world x axis
    assert _touches(o, (0.28, 0.0, 1.0))
    assert not _touches(o, (0.0, 0.0, 1.28))
    # the capsule's caps reach 0.1 m past the cylinder's ends
    assert _touches(o, (0.35, 0.0, 1.0)) == (shape == "capsule")


def test_sphere_and_geometry_object():
    o = Obstacle("s", "sphere", position=(0.5, -0.5, 0.2), radius=0.25)
    assert isinstance(o.collision_geometry(), coal.Sphere) and o.collision_geometry().radius == 0.25
    assert _touches(o, (0.5, -0.5 + 0.24, 0.2)) and not _touches(o, (0.5, -0.5 + 0.26, 0.2))
    obj = o.geometry_object()
    assert isinstance(obj, pin.GeometryObject)
    assert (obj.name, obj.parentJoint) == ("obstacle:s", 0)
    np.testing.assert_allclose(obj.placement.translation, [0.5, -0.5, 0.2])


def test_mesh_is_loaded_with_its_scale(tmp_path):
    path = tmp_path / "cube.obj"
    path.write_text(CUBE_OBJ, encoding="ascii")
    o = Obstacle("m", "mesh", file=str(path), scale=(2.0, 1.0, 0.5), position=(0.0, 0.0, 1.0))
    geom = o.collision_geometry()
    geom.computeLocalAABB()
    np.testing.assert_allclose(geom.aabb_local.min_, [-1.0, -0.5, -0.25], atol=1e-9)
    np.testing.assert_allclose(geom.aabb_local.max_, [1.0, 0.5, 0.25], atol=1e-9)
    # a mesh is its surface: the ball touches the face at x = 1 m, not a point 1 cm beyond it
    assert _touches(o, (1.0, 0.1, 1.1)) and not _touches(o, (1.01, 0.1, 1.1))
    assert _touches(o, (0.3, 0.2, 1.25)) and not _touches(o, (0.3, 0.2, 1.3))


def test_moved_keeps_the_shape_and_changes_the_pose():
    o = Obstacle("b", "box", size=(1.0, 1.0, 1.0), rpy=(0.0, 0.0, 0.3))
    p = o.moved(position=[1, 2, 3])
    assert (p.position, p.rpy, p.size, p.name) == ((1.0, 2.0, 3.0), (0.0, 0.0, 0.3), o.size, "b")
    assert o.moved(rpy=(0.0, 0.0, 1.0)).position == o.position
    with pytest.raises(ObstacleError, match="position must be 3 finite coordinates"):
        o.moved(position=(1.0, 2.0))


def test_zero_thickness_is_a_degenerate_but_valid_shape():
    # scene files refuse it; in code it is allowed, and delta* reports it as too thin
    flat = Obstacle("flat", "box", size=(0.3, 0.0, 0.2))
    assert flat.size == (0.3, 0.0, 0.2)
    np.testing.assert_allclose(flat.collision_geometry().halfSide, [0.15, 0.0, 0.1])
    assert Obstacle("point", "sphere", radius=0.0).radius == 0.0


def test_fields_are_stored_as_floats_and_tuples():
    o = Obstacle("b", "box", position=np.array([1, 2, 3]), size=[1, 2, 3])
    assert o.position == (1.0, 2.0, 3.0) and o.size == (1.0, 2.0, 3.0)
    assert all(type(v) is float for v in o.position + o.size)
    assert o == Obstacle("b", "box", position=(1.0, 2.0, 3.0), size=(1.0, 2.0, 3.0))
    assert len({o, Obstacle("b", "box", position=(1, 2, 3), size=(1, 2, 3))}) == 1  # hashable


# -- validation ------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs,field,words", [
    (dict(shape="box"), "size", ["a box needs size", "3 non-negative edge lengths", "got None"]),
    (dict(shape="cube", size=(1, 1, 1)), "shape", ["unknown shape 'cube'", "valid: box, sphere, cylinder"]),
    (dict(shape="box", size=(1.0, 2.0)), "size", ["3 non-negative edge lengths", "(1.0, 2.0)"]),
    (dict(shape="box", size=(1.0, -2.0, 1.0)), "size", ["(1.0, -2.0, 1.0)"]),
    (dict(shape="box", size="abc"), "size", ["'abc'"]),
    (dict(shape="sphere"), "radius", ["a sphere needs radius", "non-negative radius in m", "got None"]),
    (dict(shape="sphere", radius=-0.1), "radius", ["got -0.1"]),
    (dict(shape="sphere", radius=True), "radius", ["got True"]),
    (dict(shape="cylinder", radius=0.1), "length", ["a cylinder needs length", "got None"]),
    (dict(shape="capsule", radius=0.1, length=math.inf), "length", ["got inf"]),
    (dict(shape="mesh"), "file", ["a mesh needs file", "got None"]),
    (dict(shape="sphere", radius=0.1, size=(1, 1, 1)), "size", ["a sphere takes no size", "it takes radius"]),
    (dict(shape="box", size=(1, 1, 1), scale=(2, 2, 2)), "scale", ["a box takes no scale"]),
    (dict(shape="sphere", radius=0.1, position=(0.0, 0.0)), "position", ["3 finite coordinates", "(0.0, 0.0)"]),
    (dict(shape="sphere", radius=0.1, rpy=(0.0, math.nan, 0.0)), "rpy", ["3 finite angles", "nan"]),
])
def test_invalid_fields_are_refused_with_the_field_and_the_value(kwargs, field, words):
    with pytest.raises(ObstacleError) as info:
        Obstacle("x", **kwargs)
    exc = info.value
    assert isinstance(exc, SceneError) and isinstance(exc, ValueError)
    assert (exc.field, exc.obstacle) == (field, "x")
    message = str(exc)
    assert message.startswith(f"field '{field}': obstacle 'x': ")
    for w in words:
        assert w in message, message


def test_every_shape_builds_with_its_parameters(tmp_path):
    (tmp_path / "cube.obj").write_text(CUBE_OBJ, encoding="ascii")
    given = {"size": (1.0, 1.0, 1.0), "radius": 0.5, "length": 1.0, "file": str(tmp_path / "cube.obj"),
             "scale": (1.0, 1.0, 1.0)}
    for shape, params in SHAPES.items():
        o = Obstacle(shape, shape, **{p: given[p] for p in params})
        assert o.collision_geometry() is not None


# -- issue 13 --------------------------------------------------------------------------------------
def test_a_mesh_file_is_checked_when_the_obstacle_is_built(tmp_path):
    with pytest.raises(ObstacleError, match="field 'file': obstacle 'm': mesh file '/no/such.stl' does not exist"):
        Obstacle("m", "mesh", file="/no/such.stl")
    with pytest.raises(ObstacleError, match="is a folder"):
        Obstacle("m", "mesh", file=str(tmp_path))


def test_an_unreadable_mesh_is_an_obstacle_error_in_one_line(tmp_path):
    (tmp_path / "bad.stl").write_text("not a mesh\n", encoding="ascii")
    o = Obstacle("m", "mesh", file=str(tmp_path / "bad.stl"))
    with pytest.raises(ObstacleError) as info:
        o.collision_geometry()
    assert info.value.field == "file" and "\n" not in str(info.value) and "From file" not in str(info.value)
    assert "could not load mesh file" in str(info.value) and "STL" in str(info.value)


@pytest.mark.parametrize("kwargs,field", [
    (dict(shape=["box"], size=(1, 1, 1)), "shape"),
    (dict(shape="box", size=(1, 1, 1), position=(2.0**64, 0, 0)), "position"),
    (dict(shape="box", size=(1e300, 1, 1)), "size"),
    (dict(shape="sphere", radius=1e7), "radius"),
])
def test_unhashable_shapes_and_astronomical_numbers_are_refused(kwargs, field):
    with pytest.raises(ObstacleError) as info:
        Obstacle("x", **kwargs)
    assert info.value.field == field


# -- issue 14: cones and inline meshes ----------------------------------------------------------
def test_a_cone_is_centred_half_way_up_with_its_base_at_minus_z():
    # MoveIt's cone (and FCL's, and coal's): base of radius r at z = -L/2, tip at z = +L/2
    cone = Obstacle("c", "cone", position=(1.0, 0.0, 0.0), radius=0.1, length=0.4)
    assert _touches(cone, (1.0, 0.0, 0.199)) and _touches(cone, (1.0, 0.0, -0.199))  # tip and base, on the axis
    assert _touches(cone, (1.098, 0.0, -0.199)) and not _touches(cone, (1.098, 0.0, 0.199))  # wide base, narrow top
    assert not _touches(cone, (1.0, 0.0, 0.205)) and not _touches(cone, (1.0, 0.0, -0.205))


def test_an_inline_mesh_builds_with_its_scale():
    tet = Obstacle("t", "mesh", vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                   triangles=[[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]], scale=(0.5, 0.5, 0.5))
    assert tet.vertices == ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    g = tet.collision_geometry()
    g.computeLocalAABB()
    np.testing.assert_allclose(g.aabb_local.max_, [0.5, 0.5, 0.5])
    # a mesh is its surface (as in MoveIt's FCL): on the scaled bottom face, and beyond the slanted one
    assert _touches(tet, (0.1, 0.1, 0.0)) and not _touches(tet, (0.2, 0.2, 0.2))


@pytest.mark.parametrize("kwargs,field,words", [
    ({"vertices": [[0, 0, 0], [1, 0, 0]], "triangles": [[0, 1, 1]]}, "vertices", "at least 3 vertices"),
    ({"vertices": [[0, 0, 0], [1, 0, 0], [0, float("nan"), 0]], "triangles": [[0, 1, 2]]}, "vertices[2]",
     "3 finite coordinates"),
    ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 3]]}, "triangles[0]",
     "3 whole vertex indices from 0 to 2, got [0, 1, 3]"),
    ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 1.5]]}, "triangles[0]", "whole"),
    ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}, "triangles", "a mesh needs triangles"),
    ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 2]], "file": "m.stl"}, "file",
     "a file or inline vertices and triangles, not both"),
])
def test_bad_inline_meshes_are_refused_with_the_field(kwargs, field, words):
    with pytest.raises(ObstacleError) as info:
        Obstacle("m", "mesh", **kwargs)
    assert info.value.field == field and words in str(info.value), str(info.value)


def test_only_a_mesh_takes_vertices():
    with pytest.raises(ObstacleError, match="a box takes no vertices"):
        Obstacle("b", "box", size=(1, 1, 1), vertices=((0, 0, 0),))
