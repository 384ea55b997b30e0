"""nopath.model.scene: loading scenes, errors that name the field and the value, the grid
a resolution gives, and rebuilding a scene in another process."""

import copy
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

from nopath.exceptions import NopathError, SceneError
from nopath.model.obstacles import Obstacle
from nopath.model.scene import Resolution, Scene, load_scene, rebuild_scene, scene_from_dict
from nopath.model.scenes import bundled_scene

ARM = {
    "name": "arm",
    "robot": {"type": "planar_chain", "links": [{"length": 1.0, "width": 0.1}, {"length": 0.8, "width": 0.1}]},
    "obstacles": [{"name": "post", "shape": "box", "size": [0.2, 0.2], "position": [0.6, 0.0]},
                  {"name": "ball", "shape": "sphere", "radius": 0.1, "position": [0.0, 1.2, 0.05]}],
    "start": [1.0, 0.5],
    "goal": [3.0, -0.5],
    "resolution": 24,
}


def _with(path: str, value):
    """A copy of :data:`ARM` with the field at dotted ``path`` set to ``value``."""
    d = copy.deepcopy(ARM)
    keys = path.replace("[", ".").replace("]", "").split(".")
    node = d
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    node[int(keys[-1]) if keys[-1].isdigit() else keys[-1]] = value
    return d


# -- loading -----------------------------------------------------------------------------------
def test_bundled_planar_body_scene():
    path = bundled_scene("s1")
    scene = load_scene(path)
    assert (scene.name, scene.source, scene.base) == ("s1", str(path), path.parent)
    assert scene.robot.joint_names == ("x", "y", "theta")
    assert len(scene.obstacles) == 8 and scene.obstacles[0].name == "outer_bottom"
    crate = next(o for o in scene.obstacles if o.name == "crate")
    # a 2-D box sits at z = 0 and is 1 m tall; yaw (rad) is a rotation about z
    assert crate.position == (7.0, 14.0, 0.0) and crate.size == (3.0, 3.0, 1.0) and crate.rpy == (0.0, 0.0, 0.5)
    pillar = next(o for o in scene.obstacles if o.name == "pillar")
    assert (pillar.shape, pillar.radius, pillar.length) == ("cylinder", 1.5, 1.0)
    np.testing.assert_array_equal(scene.start, [5.0, 5.0, 0.0])
    assert scene.goal.dtype == np.float64 and scene.goal.shape == (3,)
    assert scene.resolution == Resolution(cells=(34, 20, 36))
    grid = scene.grid()
    assert grid.shape == (34, 20, 36) and grid.wraps == (False, False, True)
    assert grid.lower == (0.0, 0.0, -math.pi) and grid.upper == (34.0, 20.0, math.pi)


def test_every_bundled_scene_loads_with_start_and_goal_of_the_right_length():
    for path in sorted(bundled_scene("s1").parent.glob("*.yaml")):
        scene = load_scene(path)
        n = scene.robot.ndim
        assert scene.start.shape == scene.goal.shape == (n,), path.name
        assert scene.grid().ndim == n


def test_load_scene_errors_name_the_file(tmp_path):
    with pytest.raises(SceneError, match="missing.yaml: file does not exist"):
        load_scene(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nrobot: {type: planar_chain\n", encoding="utf-8")
    with pytest.raises(SceneError, match=r"bad.yaml: is not valid YAML at line \d+, column \d+"):
        load_scene(bad)


# -- errors name the field and the value --------------------------------------------------------
@pytest.mark.parametrize("path,value,field,words", [
    ("obstacles[0].size", [0.2, -1], "obstacles[0].size", ["positive", "-1"]),
    ("obstacles[0].shape", "cube", "obstacles[0].shape", ["'cube'", "valid: box, sphere"]),
    ("obstacles[1].radius", 0, "obstacles[1].radius", ["must be positive, got 0"]),
    ("obstacles[1].position", [0, 1, 2, 3], "obstacles[1].position", ["2 or 3 numbers", "[0, 1, 2, 3]"]),
    ("obstacles[1].name", "post", "obstacles", ["unique", "'post'"]),
    ("start", [1.0], "start", ["list of 2 numbers", "[1.0]"]),
    ("goal", [0.0, "a"], "goal[1]", ["finite number", "'a'"]),
    ("resolution", 0, "resolution", ["whole numbers from 1", "got 0"]),
    ("resolution", [10, 10, 10], "resolution", ["1 or 2 values", "[10, 10, 10]"]),
    ("robot.type", "arm", "robot.type", ["'arm'", "valid: planar_chain, planar_body"]),
    ("robot.links[1].width", -0.1, "robot.links[1].width", ["positive", "-0.1"]),
    ("robot.links[0].shape", "blob", "robot.links[0].shape", ["'blob'", "valid: box, capsule"]),
    ("joints", {"bounds": {"joint1": [1.0, 0.0]}}, "joints.bounds.joint1", ["upper bound must exceed", "[1.0, 0.0]"]),
    ("joints", {"active": ["elbow"]}, "robot", ["unknown joint 'elbow'", "joint1, joint2"]),
    ("colour", "red", "(top level)", ["unknown key(s) ['colour']"]),
    # issue 13: numbers beyond 1e6 (m, rad), list-valued names, unknown robot names
    ("obstacles[0].position", [2**64, 0.0], "obstacles[0].position[0]", ["at most 1e+06", "18446744073709551616"]),
    ("start", [1e300, 0.5], "start[0]", ["at most 1e+06", "1e+300"]),
    ("obstacles[0].shape", ["box"], "obstacles[0].shape", ["['box']", "valid: box, sphere"]),
    ("robot.type", ["planar_chain"], "robot.type", ["['planar_chain']", "valid: planar_chain"]),
    ("robot", {"type": "example_robot_data", "name": "r2d2"}, "robot.name", ["'r2d2'", "valid: kinova"]),
    ("resolution", {"step_deg": 1e-300}, "resolution", ["1e-300 deg", "more than the 2,147,483,647"]),
])
def test_errors_name_the_field_and_the_value(path, value, field, words):
    with pytest.raises(SceneError) as info:
        scene_from_dict(_with(path, value), source="arm.yaml")
    exc = info.value
    assert (exc.source, exc.field) == ("arm.yaml", field)
    message = str(exc)
    assert message.startswith(f"arm.yaml: field '{field}': ")
    for w in words:
        assert w in message, message


def test_missing_fields_are_named():
    for key in ("robot", "start", "goal"):
        d = copy.deepcopy(ARM)
        del d[key]
        with pytest.raises(SceneError, match=f"field '{key}': is missing"):
            scene_from_dict(d)
    with pytest.raises(SceneError, match=r"field 'obstacles\[0\].size': is missing"):
        scene_from_dict(_with("obstacles[0]", {"shape": "box"}))


# -- resolution --------------------------------------------------------------------------------
def test_resolution_in_cells_and_in_degrees():
    assert scene_from_dict(ARM).grid().shape == (24, 24)
    assert scene_from_dict(_with("resolution", [12, 18])).grid().shape == (12, 18)
    assert scene_from_dict(_with("resolution", {"cells": 9})).grid().shape == (9, 9)
    by_step = scene_from_dict(_with("resolution", {"step_deg": 7.0}))
    assert by_step.resolution == Resolution(step_deg=7.0)
    assert by_step.grid().shape == (math.ceil(360 / 7.0),) * 2
    scene = scene_from_dict(ARM)
    assert scene.grid(10).shape == (10, 10)  # overrides, as --resolution does
    assert scene.grid((10, 15)).shape == (10, 15)
    assert scene.grid(step_deg=10.0).shape == (36, 36)
    with pytest.raises(SceneError, match="field '--resolution': needs 1 or 2 values"):
        scene.grid((10, 15, 20))
    with pytest.raises(SceneError, match="field 'resolution': .*at least 3 cells"):
        scene.grid(2)  # a joint that wraps around needs 3 cells


def test_prismatic_joints_need_a_step_in_metres():
    body = {"name": "body", "robot": {"type": "planar_body", "length": 1.0, "width": 0.5},
            "joints": {"bounds": {"x": [0.0, 4.0], "y": [0.0, 2.0]}},
            "start": [1.0, 1.0, 0.0], "goal": [3.0, 1.0, 0.0], "resolution": {"step_deg": 10}}
    with pytest.raises(SceneError, match="joint 'x' is prismatic.*step_m"):
        scene_from_dict(body).grid()
    body["resolution"] = {"step_deg": 10, "step_m": 0.3}
    assert scene_from_dict(body).grid().shape == (math.ceil(4 / 0.3), math.ceil(2 / 0.3), 36)


# -- rebuilding and copies ---------------------------------------------------------------------
def test_rebuild_args_round_trip():
    scene = load_scene(bundled_scene("two_link_torus"))
    args = pickle.loads(pickle.dumps(scene.rebuild_args()))  # as a worker process receives them
    spec, base, source, obstacles = args
    assert (spec, base, source, obstacles) == (scene.spec, scene.base, scene.source, scene.obstacles)
    again = rebuild_scene(*args)
    assert again.robot.joint_names == scene.robot.joint_names
    assert again.obstacles == scene.obstacles and again.grid() == scene.grid()
    np.testing.assert_array_equal(again.start, scene.start)
    np.testing.assert_array_equal(again.goal, scene.goal)
    configs = np.random.default_rng(0).uniform(-math.pi, math.pi, (200, 2))
    np.testing.assert_array_equal(again.checker(1).first_hits(configs), scene.checker(1).first_hits(configs))


def test_rebuild_keeps_changed_obstacles():
    scene = load_scene(bundled_scene("two_link_torus"))
    fewer = scene.with_obstacles(o for o in scene.obstacles if o.name != "post_0")
    again = rebuild_scene(*fewer.rebuild_args())
    assert [o.name for o in again.obstacles] == ["post_120", "post_240", "far_post"]


def test_a_scene_built_in_code_cannot_be_rebuilt():
    scene = scene_from_dict(ARM)
    code = Scene(scene.name, "", scene.robot, scene.obstacles, scene.start, scene.goal, scene.resolution)
    with pytest.raises(NopathError, match="cannot be rebuilt"):
        code.rebuild_args()


def test_with_obstacles_is_a_copy():
    scene = scene_from_dict(ARM)
    wall = Obstacle("wall", "box", position=(0.0, -0.7, 0.0), size=(2.0, 0.1, 1.0))
    other = scene.with_obstacles([wall])
    assert other.obstacles == (wall,) and other is not scene
    assert [o.name for o in scene.obstacles] == ["post", "ball"]  # the original is unchanged
    assert other.robot is scene.robot and other.spec is scene.spec
    assert other.checker(1).obstacles == (wall,)
    # link 1 pointing down (-90 deg) crosses the wall only in the copy
    down = np.array([[-math.pi / 2, 0.0]])
    assert other.checker(1).in_collision(down)[0] and not scene.checker(1).in_collision(down)[0]


def test_relative_paths_start_from_the_base(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "cube.obj").write_text(
        "\n".join([f"v {x} {y} {z}" for x in (0, 1) for y in (0, 1) for z in (0, 1)] + ["f 1 2 4 3"]) + "\n",
        encoding="ascii")
    d = _with("obstacles[1]", {"name": "mesh", "shape": "mesh", "file": "meshes/cube.obj", "scale": 0.5})
    scene = scene_from_dict(d, base=tmp_path)
    assert scene.obstacles[1].file == str(tmp_path / "meshes" / "cube.obj")
    assert scene.obstacles[1].scale == (0.5, 0.5, 0.5)
    with pytest.raises(SceneError, match=r"field 'obstacles\[1\].file': file 'meshes/cube.obj' does not exist"):
        scene_from_dict(d, base=Path(tmp_path / "elsewhere"))


# -- issue 13: bad input that used to crash or pass silently --------------------------------------
S2 = bundled_scene("s2").read_text(encoding="utf-8")


def _load_text(tmp_path, text: str):
    path = tmp_path / "scene.yaml"
    path.write_text(text, encoding="utf-8")
    return load_scene(path), path


@pytest.mark.parametrize("edit,field,words", [
    (("    - {length: 1.0, width: 0.1}", "    - {lenght: 1.0, width: 0.1}"), "robot.links[0]", "['lenght']; valid: length"),
    (("  type: planar_chain", "  type: planar_chain\n  self_colision: true"), "robot", "['self_colision']"),
    (("  type: planar_chain", '  type: planar_chain\n  self_collision: "false"'), "robot.self_collision",
     "must be true or false, got 'false'"),
    (("resolution: 36", "resolution: 1e300"), "resolution", "from 1 to 2,147,483,647, got 1e+300"),
    (("resolution: 36", "resolution: .inf"), "resolution", "got inf"),
    (("resolution: 36", "resolution: .nan"), "resolution", "got nan"),
    (("resolution: 36", "resolution: {cells: .inf}"), "resolution.cells", "got inf"),
])
def test_bad_fields_are_refused_with_the_field_and_the_value(tmp_path, edit, field, words):
    old, new = edit
    assert old in S2
    with pytest.raises(SceneError) as info:
        _load_text(tmp_path, S2.replace(old, new, 1))
    assert info.value.field == field and words in str(info.value) and "scene.yaml" in str(info.value)


def test_exponent_numbers_without_a_dot_are_numbers(tmp_path):
    """YAML 1.1 reads ``1e300`` as a string; scene files read it as the number (YAML 1.2)."""
    scene, _ = _load_text(tmp_path, S2.replace("resolution: 36", "resolution: 3.6e1", 1).replace(
        "resolution: 3.6e1", "resolution: 36e0", 1))
    assert scene.grid().cells == (36,) * 4


def test_a_key_given_twice_is_an_error(tmp_path):
    with pytest.raises(SceneError, match="key 'start' is given twice"):
        _load_text(tmp_path, S2 + "start: [0, 0, 0, 0]\n")


def test_a_directory_is_not_a_scene(tmp_path):
    with pytest.raises(SceneError, match="is a directory"):
        load_scene(tmp_path)


def test_package_dirs_must_be_a_list_of_paths(tmp_path):
    urdf = {"type": "urdf", "urdf": "robot.urdf", "package_dirs": 5}
    (tmp_path / "robot.urdf").write_text("<robot name='r'/>", encoding="utf-8")
    spec = {"robot": urdf, "start": [0.0], "goal": [0.0], "resolution": 8}
    with pytest.raises(SceneError) as info:
        scene_from_dict(spec, source="x.yaml", base=tmp_path)
    assert info.value.field == "robot.package_dirs" and "got 5" in str(info.value)


# -- issue 13: errors about a loaded scene name its file -----------------------------------------
def test_a_step_that_underflows_and_an_oversized_grid_are_refused_with_the_field():
    scene = scene_from_dict(ARM, source="arm.yaml")
    with pytest.raises(SceneError, match=r"^arm.yaml: field '--step': a step of \S+ deg gives joint 'joint1' inf cells"):
        scene.grid(step_deg=1e-320)
    with pytest.raises(SceneError, match="field '--resolution'"):
        scene.grid(float("inf"))  # type: ignore[arg-type]
    from nopath.exceptions import GridTooLargeError

    arm4 = _with("robot.links", [{"length": 0.5, "width": 0.1}] * 4)
    arm4["start"], arm4["goal"] = [1.0, 0.5, 0.0, 0.0], [3.0, -0.5, 0.0, 0.0]
    with pytest.raises(GridTooLargeError, match=r"^arm.yaml: --resolution: a grid of .* more than any bitmap"):
        scene_from_dict(arm4, source="arm.yaml").grid(2**31 - 1)


def test_start_and_goal_errors_name_the_file_the_link_and_the_obstacle():
    from nopath.exceptions import ConfigurationError
    from nopath.prove import prove

    scene = scene_from_dict(_with("start", [0.0, 0.0]), source="arm.yaml")  # link 1 through the post
    with pytest.raises(ConfigurationError) as info:
        prove(scene)
    exc = info.value
    assert (exc.which, exc.source, exc.collision) == ("start", "arm.yaml", "link1 against obstacle 'post'")
    assert str(exc) == ("start configuration is in collision (link1 against obstacle 'post') at start = [0, 0]; "
                        "give a collision-free start (rad / m, one value per active joint) (scene file 'arm.yaml')")
    limited = scene_from_dict(_with("joints", {"bounds": {"joint2": [-0.4, 1.0]}}), source="arm.yaml")
    with pytest.raises(ConfigurationError, match=r"^goal\[1\] \('joint2'\) = -0.5 lies outside .*'arm.yaml'\)$"):
        prove(limited)


def test_a_folder_given_as_a_mesh_file_is_named_as_a_folder(tmp_path):
    (tmp_path / "m.stl").mkdir()
    d = copy.deepcopy(ARM)
    d["obstacles"].append({"name": "m", "shape": "mesh", "file": "m.stl"})
    with pytest.raises(SceneError, match=r"field 'obstacles\[2\].file': 'm.stl' is a folder"):
        scene_from_dict(d, source="arm.yaml", base=tmp_path)


def test_an_unreadable_mesh_is_one_line_naming_the_obstacle_field_and_what_failed(tmp_path):
    (tmp_path / "bad.stl").write_text("not a mesh\n", encoding="ascii")
    d = copy.deepcopy(ARM)
    d["obstacles"].append({"name": "m", "shape": "mesh", "file": "bad.stl"})
    with pytest.raises(SceneError) as info:
        scene_from_dict(d, source="arm.yaml", base=tmp_path)
    message = str(info.value)
    assert "\n" not in message and "From file" not in message, message
    assert message.startswith("arm.yaml: field 'obstacles[2].file': could not load mesh file ")
    assert "bad.stl" in message and "STL" in message


# -- issue 14: orientation quaternions, cones, inline meshes, package:// mesh URIs -----------------
@pytest.mark.parametrize("q", [[0.0, 0.0, 0.5 ** 0.5, 0.5 ** 0.5], [0, 0, 3, 3]])
def test_an_orientation_quaternion_is_normalised_and_turns_the_obstacle(q):
    d = _with("obstacles[0]", {"name": "post", "shape": "box", "size": [0.4, 0.1, 1.0], "position": [0.6, 0.0, 0.0],
                               "orientation": q})
    post = scene_from_dict(d).obstacles[0]
    np.testing.assert_allclose(post.rpy, [0.0, 0.0, math.pi / 2], atol=1e-12)
    # turned 90 deg about z, its 0.4 m edge lies along y: link 1 at 0 rad (along x) passes beside it
    np.testing.assert_allclose(post.placement().rotation, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)


@pytest.mark.parametrize("value,words", [
    ([0, 0, 1], "must be a quaternion [x, y, z, w] (4 numbers), got [0, 0, 1]"),
    ([0, 0, 0, 0], "quaternion [0, 0, 0, 0] has norm 0, so it names no rotation"),
    ([0, 0, "a", 1], "must be a finite number"),
])
def test_a_bad_quaternion_is_refused_with_the_field(value, words):
    d = _with("obstacles[0].orientation", value)
    with pytest.raises(SceneError) as info:
        scene_from_dict(d, source="arm.yaml")
    assert info.value.field.startswith("obstacles[0].orientation") and words in str(info.value), str(info.value)


def test_orientation_and_rpy_are_exclusive():
    d = _with("obstacles[0].orientation", [0, 0, 0, 1])
    d["obstacles"][0]["rpy"] = [0, 0, 0]
    with pytest.raises(SceneError, match="give one of rpy, yaw or orientation, not rpy and orientation"):
        scene_from_dict(d, source="arm.yaml")


def test_cones_and_inline_meshes_load():
    d = copy.deepcopy(ARM)
    d["obstacles"] += [{"name": "cone", "shape": "cone", "radius": 0.1, "length": 0.3, "position": [2, 2, 0]},
                       {"name": "tet", "shape": "mesh", "position": [-2, 2, 0],
                        "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                        "triangles": [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]}]
    scene = scene_from_dict(d)
    assert [o.shape for o in scene.obstacles[2:]] == ["cone", "mesh"]
    assert scene.obstacles[3].collision_geometry().num_tris == 4
    d["obstacles"][3]["file"] = "x.stl"
    with pytest.raises(SceneError, match=r"field 'obstacles\[3\]': give a mesh file or inline vertices"):
        scene_from_dict(d)
    d["obstacles"][3] = {"name": "c", "shape": "cone", "radius": 0.1, "position": [2, 2]}
    with pytest.raises(SceneError, match=r"field 'obstacles\[3\].length': is missing"):
        scene_from_dict(d)


URDF_ONE_LINK = """<robot name="r">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l1"><collision><geometry><mesh filename="package://arm_pkg/meshes/cube.obj"/></geometry></collision></link>
</robot>
"""


def test_package_uris_resolve_from_the_robot_folder_and_its_parents(tmp_path):
    # a ROS-style package: ws/arm_pkg/{urdf/r.urdf, meshes/cube.obj}; the scene is elsewhere
    pkg = tmp_path / "ws" / "arm_pkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "meshes" / "cube.obj").write_text(
        "\n".join([f"v {x} {y} {z}" for x in (0, 1) for y in (0, 1) for z in (0, 1)] + ["f 1 2 4 3"]) + "\n")
    (pkg / "urdf" / "r.urdf").write_text(URDF_ONE_LINK)
    (tmp_path / "scenes").mkdir()
    spec = {"robot": {"type": "urdf", "urdf": "../ws/arm_pkg/urdf/r.urdf"},
            "obstacles": [{"name": "m", "shape": "mesh", "file": "package://arm_pkg/meshes/cube.obj",
                           "position": [3, 0, 0]}],
            "start": [0.0], "goal": [1.0]}
    scene = scene_from_dict(spec, source="s.yaml", base=tmp_path / "scenes")
    assert Path(scene.obstacles[0].file) == pkg / "meshes" / "cube.obj"
    assert scene.robot.geometry.ngeoms == 1  # the URDF's own package:// mesh was found too
    spec["obstacles"][0]["file"] = "package://arm_pkg/meshes/none.obj"
    with pytest.raises(SceneError, match=r"field 'obstacles\[0\].file': mesh 'package://arm_pkg/meshes/none.obj' "
                                         r"was found in no package folder \(looked in .*arm_pkg/urdf"):
        scene_from_dict(spec, source="s.yaml", base=tmp_path / "scenes")
