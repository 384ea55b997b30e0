"""MoveIt import (nopath.model.moveit, nopath.model.mbm, `nopath import moveit`): the field mapping on small
hand-written messages, the CLI round trip, bad input, and the acceptance test of issue 14:
every start and goal of the 1,400 MotionBenchMaker problems is within its joint limits and
collision-free in the imported scene, as in MotionBenchMaker's own model."""

from __future__ import annotations

import io
import math
import tarfile
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import yaml

from nopath.cli import main
from nopath.exceptions import SceneError
from nopath.model import mbm, moveit
from nopath.model.collision import LinkwiseChecker
from nopath.model.mbm import iter_mbm_problems
from nopath.model.moveit import moveit_scene_spec, scene_from_moveit
from nopath.model.robot_models import urdf_robot
from nopath.model.scene import load_scene, parse_obstacles

# A 3-joint arm about z, plus a fixed tool joint; box links (no meshes).
URDF = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l1"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l2"><collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l3"><collision><origin xyz="0.1 0 0"/><geometry><box size="0.2 0.05 0.05"/></geometry></collision></link>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/><origin xyz="0.2 0 0"/></joint>
  <link name="tool"/>
</robot>
"""

Q90Z = [0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)]  # 90 deg about z, [x, y, z, w]
Q90X = [math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)]  # 90 deg about x


@pytest.fixture()
def urdf(tmp_path: Path) -> Path:
    path = tmp_path / "robot" / "arm.urdf"
    path.parent.mkdir()
    path.write_text(URDF)
    return path


def _object(oid: str, prim: dict[str, Any], position=(1.0, 0.0, 0.5), orientation=(0, 0, 0, 1), **extra) -> dict:
    return {"id": oid, "primitives": [prim],
            "primitive_poses": [{"position": list(position), "orientation": list(orientation)}], **extra}


def _scene(*objects: dict) -> dict:
    return {"name": "", "world": {"collision_objects": list(objects)},
            "robot_state": {"joint_state": {"name": ["j1", "j2", "j3"], "position": [0.0, 0.0, 0.0]}}}


def _request(goal: dict[str, float], start: dict[str, float] | None = None) -> dict:
    start = {"j1": 0.1, "j2": 0.2, "j3": 0.3, "tool_joint": 0.0} if start is None else start
    return {"group_name": "arm",
            "start_state": {"joint_state": {"name": list(start), "position": list(start.values())}},
            "goal_constraints": [{"joint_constraints": [{"joint_name": j, "position": v, "tolerance_above": 0.01,
                                                         "tolerance_below": 0.01, "weight": 1.0}
                                                        for j, v in goal.items()]}]}


def _obstacles(spec: dict, urdf: Path):
    return {o.name: o for o in parse_obstacles(spec["obstacles"], base=urdf.parent)}


# -- field mapping -----------------------------------------------------------------------------
def test_primitives_map_to_shapes_with_moveit_dimensions(urdf):
    scene = _scene(_object("crate", {"type": "box", "dimensions": [0.1, 0.2, 0.3]}),
                   _object("ball", {"type": 2, "dimensions": [0.05]}),
                   _object("can", {"type": "CYLINDER", "dimensions": [0.4, 0.03]}),
                   _object("funnel", {"type": "cone", "dimensions": [0.3, 0.1]}))
    spec = moveit_scene_spec(scene, _request({"j1": 1.0, "j2": -1.0, "j3": 0.5}), urdf)
    obs = _obstacles(spec, urdf)
    assert obs["crate"].shape == "box" and obs["crate"].size == (0.1, 0.2, 0.3)
    assert obs["ball"].shape == "sphere" and obs["ball"].radius == 0.05
    # cylinder and cone: dimensions are [height, radius]
    assert (obs["can"].shape, obs["can"].length, obs["can"].radius) == ("cylinder", 0.4, 0.03)
    assert (obs["funnel"].shape, obs["funnel"].length, obs["funnel"].radius) == ("cone", 0.3, 0.1)
    assert obs["crate"].position == (1.0, 0.0, 0.5)


def test_object_pose_is_composed_with_the_primitive_pose(urdf):
    # object at (1, 2, 3) turned 90 deg about z; primitive 0.5 m along the object's x, turned 90 deg about x
    obj = _object("shelf", {"type": "box", "dimensions": [0.1, 0.2, 0.3]}, position=(0.5, 0, 0), orientation=Q90X,
                  pose={"position": {"x": 1.0, "y": 2.0, "z": 3.0},
                        "orientation": dict(zip("xyzw", Q90Z))})
    spec = moveit_scene_spec(_scene(obj), _request({"j1": 1.0}), urdf)
    o = _obstacles(spec, urdf)["shelf"]
    # by hand: p = (1, 2, 3) + Rz(90) (0.5, 0, 0) = (1, 2.5, 3); R = Rz(90) Rx(90)
    np.testing.assert_allclose(o.position, [1.0, 2.5, 3.0], atol=1e-12)
    rz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    np.testing.assert_allclose(o.placement().rotation, rz @ rx, atol=1e-12)
    q = np.array(spec["obstacles"][0]["orientation"])  # qz * qx = (0.5, 0.5, 0.5, 0.5), up to sign
    np.testing.assert_allclose(q * np.sign(q[3]), [0.5, 0.5, 0.5, 0.5], atol=1e-12)


def test_without_an_object_pose_the_primitive_pose_is_in_the_world(urdf):
    spec = moveit_scene_spec(_scene(_object("b", {"type": "sphere", "dimensions": [0.1]}, position=(0.3, -0.2, 0.1))),
                             _request({"j1": 1.0}), urdf)
    assert _obstacles(spec, urdf)["b"].position == pytest.approx((0.3, -0.2, 0.1))


def test_quaternions_are_normalised(urdf):
    obj = _object("b", {"type": "box", "dimensions": [0.1, 0.2, 0.3]}, orientation=(0, 0, 2.0, 2.0))
    spec = moveit_scene_spec(_scene(obj), _request({"j1": 1.0}), urdf)
    np.testing.assert_allclose(spec["obstacles"][0]["orientation"], Q90Z, atol=1e-12)
    np.testing.assert_allclose(_obstacles(spec, urdf)["b"].rpy, [0, 0, math.pi / 2], atol=1e-12)


def test_an_object_with_several_shapes_gives_one_obstacle_each(urdf):
    obj = {"id": "table", "primitives": [{"type": "box", "dimensions": [1, 1, 0.05]},
                                         {"type": "cylinder", "dimensions": [0.7, 0.03]}],
           "primitive_poses": [{"position": [0, 0, 0.7]}, {"position": [0.4, 0.4, 0.35]}]}
    spec = moveit_scene_spec(_scene(obj), _request({"j1": 1.0}), urdf)
    assert [o["name"] for o in spec["obstacles"]] == ["table/0", "table/1"]


def test_meshes_inline_and_by_package_uri(urdf):
    verts = [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
    tris = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    (urdf.parent / "meshes").mkdir()
    (urdf.parent / "meshes" / "tet.obj").write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in verts) + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in tris))
    inline = {"id": "tet", "meshes": [{"vertices": [dict(zip("xyz", v)) for v in verts],
                                       "triangles": [{"vertex_indices": t} for t in tris]}],
              "mesh_poses": [{"position": [1, 0, 0], "orientation": [0, 0, 0, 1]}]}
    by_uri = {"id": "tet2", "meshes": [{"resource": "package://meshes/tet.obj", "scale": [2, 2, 2]}],
              "mesh_poses": [{"position": [2, 0, 0], "orientation": [0, 0, 0, 1]}]}
    spec = moveit_scene_spec(_scene(inline, by_uri), _request({"j1": 1.0}), urdf)
    scene = scene_from_moveit(_scene(inline, by_uri), _request({"j1": 1.0}), urdf)
    obs = {o.name: o for o in scene.obstacles}
    assert obs["tet"].vertices == tuple(tuple(float(c) for c in v) for v in verts)
    assert obs["tet"].triangles == tuple(tuple(t) for t in tris)
    assert spec["obstacles"][1]["file"] == "package://meshes/tet.obj"
    assert Path(obs["tet2"].file) == urdf.parent / "meshes" / "tet.obj" and obs["tet2"].scale == (2, 2, 2)
    g1, g2 = obs["tet"].collision_geometry(), obs["tet2"].collision_geometry()
    assert (g1.num_vertices, g1.num_tris, g2.num_tris) == (4, 4, 4)
    g2.computeLocalAABB()
    np.testing.assert_allclose(g2.aabb_local.max_, [0.2, 0.2, 0.2])  # scaled by 2


def test_start_goal_and_active_joints(urdf):
    # the goal names j3 and j1 (not in kinematic order); j2 is locked at its start value; the
    # fixed tool joint named in the start state is skipped
    scene = scene_from_moveit(_scene(), _request({"j3": -0.5, "j1": 1.5}), urdf)
    assert scene.robot.joint_names == ("j1", "j3")
    np.testing.assert_allclose(scene.goal, [1.5, -0.5])
    np.testing.assert_allclose(scene.start, [0.1, 0.3])
    assert scene.spec is not None and scene.spec["joints"]["locked"] == {"j2": 0.2}
    j2 = scene.robot.model.joints[scene.robot.model.getJointId("j2")]
    assert scene.robot.q_template[j2.idx_q] == 0.2


def test_an_imported_scene_rebuilds_from_its_spec_elsewhere(urdf, tmp_path, monkeypatch):
    """A worker process rebuilds the scene from ``Scene.rebuild_args()``: the paths in it are absolute."""
    from nopath.model.scene import rebuild_scene

    monkeypatch.chdir(urdf.parent)
    scene = scene_from_moveit(_scene(_object("b", {"type": "cone", "dimensions": [0.2, 0.1]})),
                              _request({"j1": 1.0, "j2": 0.5}), "arm.urdf")
    monkeypatch.chdir(tmp_path)
    again = rebuild_scene(*scene.rebuild_args())
    assert again.robot.joint_names == ("j1", "j2") and again.obstacles == scene.obstacles
    np.testing.assert_array_equal(again.goal, [1.0, 0.5])


def test_the_request_start_state_overrides_the_scene_robot_state(urdf):
    scene = _scene()
    scene["robot_state"]["joint_state"]["position"] = [0.7, 0.8, 0.9]
    spec = moveit_scene_spec(scene, _request({"j1": 1.0}, start={"j1": -0.4}), urdf)
    assert spec["start"] == [-0.4] and spec["joints"]["locked"] == {"j2": 0.8, "j3": 0.9}


def test_without_a_request_every_joint_is_active_and_the_goal_is_the_start(urdf):
    spec = moveit_scene_spec(_scene(), None, urdf)
    assert spec["joints"]["active"] == ["j1", "j2", "j3"] and spec["goal"] == spec["start"] == [0.0, 0.0, 0.0]


def test_a_frame_fixed_to_the_root_places_the_object(urdf):
    obj = _object("b", {"type": "sphere", "dimensions": [0.1]}, position=(0.2, 0, 0), header={"frame_id": "base"})
    spec = moveit_scene_spec(_scene(obj), _request({"j1": 1.0}), urdf)
    assert spec["obstacles"][0]["position"] == pytest.approx([0.2, 0, 0])


# -- the command line --------------------------------------------------------------------------
def _write(path: Path, data: Any) -> Path:
    path.write_text(yaml.safe_dump(data))
    return path


def test_cli_round_trip_import_then_check(urdf, tmp_path, capsys, monkeypatch):
    scene = _write(tmp_path / "scene.yaml", _scene(
        _object("post", {"type": "cylinder", "dimensions": [1.0, 0.05]}, position=(0.0, 0.6, 0.5)),
        _object("cap", {"type": "cone", "dimensions": [0.2, 0.1]}, position=(0.0, -0.8, 0.1), orientation=Q90X)))
    request = _write(tmp_path / "request.yaml", _request({"j1": 2.5}, start={"j1": 0.0, "j2": 0.0, "j3": 0.0}))
    (tmp_path / "out").mkdir()
    monkeypatch.chdir(tmp_path)
    code = main(["import", "moveit", "scene.yaml", "request.yaml", "--urdf", "robot/arm.urdf",
                 "--out", "out/arm.yaml"])
    assert code == 0, capsys.readouterr().err
    assert "2 obstacles, 1 active joints (j1)" in capsys.readouterr().out
    written = yaml.safe_load((tmp_path / "out" / "arm.yaml").read_text())
    assert written["robot"] == {"type": "urdf", "urdf": "../robot/arm.urdf"}  # relative to the output's folder
    loaded = load_scene(tmp_path / "out" / "arm.yaml")
    assert [o.shape for o in loaded.obstacles] == ["cylinder", "cone"]
    np.testing.assert_allclose(loaded.obstacles[1].rpy, [math.pi / 2, 0, 0], atol=1e-12)
    # the post at y = 0.6 blocks link 1 (0.5 m, then link 2 folded flat): j1 cannot turn past it
    assert main(["check", str(tmp_path / "out" / "arm.yaml"), "--resolution", "72"]) == 0
    assert "INFEASIBLE" in capsys.readouterr().out
    assert request.exists() and scene.exists()


@pytest.mark.parametrize("where,edit,needle", [
    ("scene", lambda s, r: s["world"]["collision_objects"][0]["primitives"][0].update(type="prism"),
     "field 'world.collision_objects[0].primitives[0].type': unknown primitive type 'prism'; valid: box (1), "
     "sphere (2), cylinder (3), cone (4)"),
    ("scene", lambda s, r: s["world"]["collision_objects"][0]["primitives"][0].update(dimensions=[0.1, 0.2]),
     "primitives[0].dimensions': a box needs 3 dimensions, [x, y, z] edge lengths in m; got [0.1, 0.2]"),
    ("scene", lambda s, r: s["world"]["collision_objects"][0]["primitive_poses"][0].update(orientation=[0, 0, 1]),
     "primitive_poses[0].orientation': must be [x, y, z, w] (4 numbers), got [0, 0, 1]"),
    ("scene", lambda s, r: s["world"]["collision_objects"][0]["primitive_poses"][0].update(orientation=[0, 0, 0, 0]),
     "primitive_poses[0].orientation': quaternion [0.0, 0.0, 0.0, 0.0] has norm 0, so it names no rotation"),
    ("scene", lambda s, r: s["world"]["collision_objects"][0].update(primitive_poses=[]),
     "primitive_poses': has 0 poses for 1 primitives; give one pose per shape"),
    ("scene", lambda s, r: s.update(robot_state={"attached_collision_objects": [{"object": {"id": "x"}}]}),
     "field 'robot_state.attached_collision_objects': attached objects are not supported"),
    ("scene", lambda s, r: s["world"]["collision_objects"][0].update(header={"frame_id": "camera"}),
     "header.frame_id': frame 'camera' is not the robot's root frame; valid: '' (empty), world"),
    ("request", lambda s, r: r["goal_constraints"][0]["joint_constraints"][0].update(joint_name="elbow"),
     "field 'goal_constraints[0].joint_constraints[0].joint_name': joint 'elbow' is not a joint of URDF"),
    ("request", lambda s, r: r["goal_constraints"][0]["joint_constraints"][0].update(joint_name="tool_joint"),
     "joint 'tool_joint' is fixed in URDF"),
    ("request", lambda s, r: r["goal_constraints"][0].update(joint_constraints=[],
                                                             position_constraints=[{"link_name": "tool"}]),
     "field 'goal_constraints[0].joint_constraints': the goal has no joint constraints (it has position_constraints"),
    ("request", lambda s, r: r.update(goal_constraints=[]),
     "field 'goal_constraints': is missing or empty; give a joint-space goal"),
    ("request", lambda s, r: r["start_state"]["joint_state"].update(name=["j1", "wrist"], position=[0, 0]),
     "field 'start_state.joint_state.name[1]': joint 'wrist' is not a joint of URDF"),
    ("request", lambda s, r: (s.pop("robot_state"), r["start_state"]["joint_state"].update(name=["j2"], position=[0])),
     "field 'start_state.joint_state': gives no position for active joint(s) j1 (nor does the scene's robot_state)"),
    ("request", lambda s, r: r["goal_constraints"][0]["joint_constraints"][0].update(joint_name=["j1"]),
     "joint_constraints[0].joint_name': must be a joint name, got ['j1']; valid: j1, j2, j3"),
    ("request", lambda s, r: r["start_state"]["joint_state"].update(position=[0.1]),
     "field 'start_state.joint_state': has 4 names but 1 positions"),
    ("request", lambda s, r: r["start_state"].update(multi_dof_joint_state={
        "joint_names": ["virtual_joint"], "transforms": [{"translation": [1, 0, 0], "rotation": [0, 0, 0, 1]}]}),
     "start_state.multi_dof_joint_state.transforms[0]': the robot's base is moved"),
])
def test_bad_input_is_one_line_naming_file_and_field(urdf, tmp_path, capsys, where, edit, needle):
    s = _scene(_object("crate", {"type": "box", "dimensions": [0.1, 0.2, 0.3]}))
    r = _request({"j1": 1.0})
    edit(s, r)
    scene, request = _write(tmp_path / "scene.yaml", s), _write(tmp_path / "request.yaml", r)
    code = main(["import", "moveit", str(scene), str(request), "--urdf", str(urdf), "--out", str(tmp_path / "o.yaml")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and needle in err, err
    assert f"{scene if where == 'scene' else request}: field '" in err
    assert not (tmp_path / "o.yaml").exists()


def test_cli_refuses_missing_files(urdf, tmp_path, capsys):
    scene = _write(tmp_path / "scene.yaml", _scene())
    for argv, needle in ((["--urdf", str(tmp_path / "no.urdf")], "no.urdf: --urdf: file does not exist"),
                         (["--urdf", str(urdf), "--srdf", str(tmp_path)], "--srdf: is a folder")):
        assert main(["import", "moveit", str(scene), *argv, "--out", str(tmp_path / "o.yaml")]) == 2
        assert needle in capsys.readouterr().err
    assert main(["import", "moveit", str(tmp_path / "none.yaml"), "--urdf", str(urdf), "--out",
                 str(tmp_path / "o.yaml")]) == 2
    assert "none.yaml: file does not exist" in capsys.readouterr().err


# -- the MotionBenchMaker reader ---------------------------------------------------------------
def _archive(folder: Path, robot: str, problems: dict[tuple[str, int], tuple[dict, dict]]) -> None:
    (folder / robot).mkdir(parents=True)
    for ext in ("urdf", "srdf"):
        (folder / robot / f"{robot}.{ext}").write_text(URDF)
    with tarfile.open(folder / robot / "problems.tar.bz2", "w:bz2") as tar:
        for (family, index), (scene, request) in reversed(list(problems.items())):  # stored out of order
            for kind, msg in (("request", request), ("scene", scene)):
                data = yaml.safe_dump(msg).encode()
                info = tarfile.TarInfo(f"problems/{family}_{robot}/{kind}{index:04d}.yaml")
                info.size = len(data)
                tar.addfile(info, io.BytesIO(data))


def test_iter_mbm_problems_reads_the_archive_in_order(tmp_path):
    probs = {(f, i): (_scene(), _request({"j1": i / 10})) for f in ("cage", "box") for i in (1, 2, 3)}
    _archive(tmp_path, "panda", probs)
    got = list(iter_mbm_problems("panda", data=tmp_path))
    assert [(p.family, p.index) for p in got] == [("box", 1), ("box", 2), ("box", 3),
                                                  ("cage", 1), ("cage", 2), ("cage", 3)]
    assert got[4].request == probs[("cage", 2)][1] and got[4].name == "panda_cage_0002"
    assert got[4].scene_source.endswith("problems.tar.bz2:problems/cage_panda/scene0002.yaml")
    some = list(iter_mbm_problems("panda", data=tmp_path, families=["cage"], indices=[3]))
    assert [(p.family, p.index) for p in some] == [("cage", 3)]
    with pytest.raises(SceneError, match="unknown MotionBenchMaker family 'shelf'; valid: bookshelf_small"):
        list(iter_mbm_problems("panda", data=tmp_path, families=["shelf"]))
    with pytest.raises(SceneError, match="ur5.urdf: file does not exist"):
        list(iter_mbm_problems("ur5", data=tmp_path))


def test_the_data_folder_comes_from_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv(mbm.MBM_DATA_ENV, str(tmp_path))
    assert mbm.default_mbm_data_dir() == tmp_path
    monkeypatch.delenv(mbm.MBM_DATA_ENV)
    assert mbm.default_mbm_data_dir().parts[-2:] == ("shared", "motionbenchmaker")


# -- the acceptance test: 1,400 MotionBenchMaker problems --------------------------------------
class _FullCheck:
    """Every collision pair of a robot and a scene's obstacles, the static ones too (the
    base against the table; nopath's checker skips pairs no active joint moves), plus the
    robot's self-collision pairs (SRDF applied), and its joint limits."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.data = robot.model.createData()
        self.self_pairs = [(int(p.first), int(p.second)) for p in robot.geometry.collisionPairs]

    def violations(self, obstacles, configs: dict[str, np.ndarray]) -> list[str]:
        robot = self.robot
        gm = pin.GeometryModel()
        for g in robot.geometry.geometryObjects:
            gm.addGeometryObject(g)
        n = robot.geometry.ngeoms
        for o in obstacles:
            gm.addGeometryObject(o.geometry_object())
        for a, b in self.self_pairs:
            gm.addCollisionPair(pin.CollisionPair(a, b))
        for g in range(n):
            for k in range(len(obstacles)):
                gm.addCollisionPair(pin.CollisionPair(g, n + k))
        gd = pin.GeometryData(gm)
        out = []
        for which, c in configs.items():
            out += [f"{which}: joint {j.name} = {v:.6f} outside [{j.lower}, {j.upper}]"
                    for j, v in zip(robot.joints, c) if not j.lower <= v <= j.upper]
            q = robot.to_q(c[None])[:, 0]
            if pin.computeCollisions(robot.model, self.data, gm, gd, q, True):
                pin.computeCollisions(robot.model, self.data, gm, gd, q, False)
                out += [f"{which}: {gm.geometryObjects[p.first].name} hits {gm.geometryObjects[p.second].name}"
                        for p, r in zip(gm.collisionPairs, gd.collisionResults) if r.isCollision()]
        return out


@pytest.mark.parametrize("robot_name", mbm.MBM_ROBOTS)
def test_every_motionbenchmaker_start_and_goal_is_valid_in_the_imported_scene(robot_name):
    """Issue 14's acceptance test: the imported scenes give MotionBenchMaker's collision
    answers. Every problem came with a planned solution, so every start and goal is within
    its limits and collision-free (700 problems per robot). The robot is built once; only
    the obstacles change. The first problem of each family also goes through nopath's own
    checker (the one `check` and `solve` use; it skips the static pairs)."""
    data = mbm.default_mbm_data_dir()
    if not data.is_dir():
        pytest.skip(f"the MotionBenchMaker data folder {data} is absent (set ${mbm.MBM_DATA_ENV} to its location)")
    files = mbm.mbm_robot(robot_name, data)  # a folder with a file missing fails
    model = moveit.urdf_kinematics(files.urdf)
    check: _FullCheck | None = None
    joints = None
    bad: list[str] = []
    count = 0
    for p in iter_mbm_problems(robot_name, data=data):
        spec = moveit_scene_spec(p.scene, p.request, files.urdf, files.srdf, model=model, scene_source=p.scene_source,
                                 request_source=p.request_source)
        if check is None:
            joints = spec["joints"]
            check = _FullCheck(urdf_robot(files.urdf, srdf=files.srdf, active=joints["active"],
                                          locked=joints.get("locked", {})))
            # the test can fail: a ball at the wrist and a joint past its limit are both caught
            hand = np.array(spec["goal"])
            pin.forwardKinematics(check.robot.model, check.data, check.robot.to_q(hand[None])[:, 0])
            wrist = check.data.oMi[check.robot.joints[-1].joint_id].translation
            ball = parse_obstacles([{"name": "ball", "shape": "sphere", "radius": 0.15, "position": list(wrist)}])
            assert check.violations(ball, {"goal": hand})
            past = hand.copy()
            past[0] = check.robot.joints[0].upper + 0.01
            assert any("outside" in v for v in check.violations((), {"goal": past}))
        assert spec["joints"] == joints, f"{p.name}: other active/locked joints than the first problem's"
        obstacles = parse_obstacles(spec["obstacles"], source=p.scene_source, package_dirs=[files.folder])
        assert obstacles, f"{p.name}: no obstacles imported"
        ends = {"start": np.array(spec["start"]), "goal": np.array(spec["goal"])}
        bad += [f"{p.name} {v}" for v in check.violations(obstacles, ends)]
        if p.index == 1:
            hits = LinkwiseChecker(check.robot, obstacles, threads=1).in_collision(np.array(list(ends.values())))
            bad += [f"{p.name} {which}: in collision for nopath's checker" for which, hit in zip(ends, hits) if hit]
        count += 1
    assert count == 700
    assert not bad, f"{len(bad)} invalid starts/goals, e.g.:\n" + "\n".join(bad[:20])


def test_the_reader_cuts_the_allowed_collision_matrix_and_nothing_else(tmp_path):
    scene = _scene(_object("crate", {"type": "box", "dimensions": [0.1, 0.2, 0.3]}))
    text = ("allowed_collision_matrix:\n  entry_names: [a, b]\n  entry_values:\n  - [false, true]\n  - [true, false]\n"
            "# a comment\n" + yaml.safe_dump(scene) + "fixed_frame_transforms:\n- child_frame_id: world\n")
    (tmp_path / "panda").mkdir()
    for ext in ("urdf", "srdf"):
        (tmp_path / "panda" / f"panda.{ext}").write_text(URDF)
    with tarfile.open(tmp_path / "panda" / "problems.tar.bz2", "w:bz2") as tar:
        for name, data in (("scene0001.yaml", text.encode()), ("request0001.yaml", yaml.safe_dump(_request({})).encode())):
            info = tarfile.TarInfo(f"problems/box_panda/{name}")
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    full = yaml.safe_load(text)
    (cut,) = iter_mbm_problems("panda", data=tmp_path)
    assert "allowed_collision_matrix" in full and cut.scene == {k: v for k, v in full.items()
                                                                if k != "allowed_collision_matrix"}
    (kept,) = iter_mbm_problems("panda", data=tmp_path, keep_acm=True)
    assert kept.scene == full


def test_delta_star_refuses_a_cone_in_one_line(tmp_path, capsys):
    """A cone's tip has no thickness, so delta* (which scales with it) would be 0 rad: a clear
    refusal, not "unknown shape 'cone'"."""
    scene = _write(tmp_path / "cone.yaml", {
        "robot": {"type": "planar_chain", "links": [{"length": 1.0, "width": 0.1}, {"length": 0.8, "width": 0.1}]},
        "obstacles": [{"name": "c", "shape": "cone", "radius": 0.2, "length": 1.0, "position": [0.0, 1.2, 0.0]}],
        "start": [0.0, 0.0], "goal": [3.0, 0.0]})
    assert main(["resolution", str(scene)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "obstacle 'c' is a cone: its tip has no thickness, so delta*" in err, err
