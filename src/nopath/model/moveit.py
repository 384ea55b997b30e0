"""MoveIt planning problems as nopath scenes: a ``moveit_msgs/PlanningScene`` and a
``moveit_msgs/MotionPlanRequest``, each a parsed YAML mapping (m, rad).

What is read, and what it becomes in the scene (``data/scenes/README.md``):

* ``world.collision_objects[i]``: each primitive (``primitives[k]`` at
  ``primitive_poses[k]``) and each mesh (``meshes[k]`` at ``mesh_poses[k]``) is one obstacle,
  at the object's ``pose`` composed with the shape's own pose (MoveIt >= 1.1; without a
  ``pose`` the shape poses are in the object's frame), in the frame ``header.frame_id``
  (empty, ``world``, or a frame of the URDF fixed to its root). Primitives: ``box``
  (``dimensions`` = full edge lengths), ``sphere`` ([radius]), ``cylinder`` and ``cone``
  ([height, radius], axis along local z; a cone's base at ``-height / 2``, its tip at
  ``+height / 2``, exactly as MoveIt's FCL and nopath's coal model it), by name or by
  ``shape_msgs/SolidPrimitive`` number (1-4). Meshes: inline ``vertices`` and
  ``triangles``, or a ``resource`` URI (``package://``, ``file://`` or a path) with an
  optional ``scale``. Quaternions are ``[x, y, z, w]`` lists or ``{x, y, z, w}`` mappings,
  normalised as MoveIt does.
* The request's ``start_state.joint_state`` (over the scene's ``robot_state``) is the start;
  ``goal_constraints[0].joint_constraints`` is the goal, and the joints it names are the
  active joints (in the URDF's kinematic order). Every other movable joint is locked at its
  start value; joints that are fixed in the URDF (the MotionBenchMaker Panda's fingers) are
  skipped.

Anything that would change the collision answers and is not modelled (attached objects,
octomaps, planes, a moved virtual joint, a goal without joint constraints) is refused with
a :class:`~nopath.exceptions.SceneError` naming the file, the field, the value and what is
valid, never dropped.

:func:`moveit_scene_spec` gives the scene as a YAML-ready mapping and :func:`scene_from_moveit`
builds the :class:`~nopath.model.scene.Scene` (no file is written);
:mod:`nopath.model.mbm` reads MotionBenchMaker's problem archives into such messages.
"""

from __future__ import annotations

import logging
import math
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pinocchio as pin
import yaml

from nopath.exceptions import RobotError, SceneError, one_line
from nopath.model.scene import Scene, scene_from_dict

__all__ = [
    "PRIMITIVE_TYPES",
    "load_moveit_yaml",
    "moveit_scene_spec",
    "parse_moveit_yaml",
    "scene_from_moveit",
    "urdf_kinematics",
]

log = logging.getLogger(__name__)

#: ``shape_msgs/SolidPrimitive`` type number -> the primitive (and nopath shape) name.
PRIMITIVE_TYPES: dict[int, str] = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone"}
#: How many ``dimensions`` each primitive takes, and what they are (m).
_DIMENSIONS = {
    "box": (3, "[x, y, z] edge lengths"),
    "sphere": (1, "[radius]"),
    "cylinder": (2, "[height, radius]"),
    "cone": (2, "[height, radius]"),
}
#: Frames that are the robot's root frame, besides the URDF's frames fixed to its root.
_WORLD_FRAMES = ("", "world", "/world")
#: ``moveit_msgs/CollisionObject.operation`` values that add an object.
_ADD = (0, "add", "ADD", None)
_IDENTITY_TOLERANCE = 1e-9  # m, and quaternion components



class _Loader(yaml.CSafeLoader if hasattr(yaml, "CSafeLoader") else yaml.SafeLoader):  # type: ignore[misc]
    """PyYAML's safe loader (the C one when built), reading ``1e-05`` (no dot) as a number, as
    YAML 1.2 and ROS's own dumps mean it."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def parse_moveit_yaml(text: str | bytes, source: str = "<yaml>") -> Any:
    """A MoveIt message from its YAML text (``source``: where it came from, for messages).

    Raises:
        SceneError: Not valid YAML (with line and column).
    """
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise SceneError(f"is not valid YAML{where}: {getattr(exc, 'problem', exc)}", source=source) from None


def load_moveit_yaml(path: str | Path) -> Any:
    """A MoveIt message saved as YAML (a PlanningScene or a MotionPlanRequest).

    Raises:
        SceneError: The file is missing, unreadable or not valid YAML (with line and column).
    """
    path = Path(path)
    if not path.is_file():
        raise SceneError("is a folder; give a YAML file" if path.is_dir() else "file does not exist",
                         source=str(path))
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"could not be read: {exc}", source=str(path)) from None
    return parse_moveit_yaml(text, str(path))


# -- the robot's joints ------------------------------------------------------------------------
def urdf_kinematics(urdf: str | Path) -> pin.Model:
    """The kinematic model of a URDF (no meshes are read: milliseconds), for :func:`moveit_scene_spec`.

    Raises:
        RobotError: The file is missing or is not a URDF Pinocchio can read.
    """
    urdf = Path(urdf)
    if not urdf.is_file():
        raise RobotError(f"URDF file '{urdf}' does not exist")
    try:
        return pin.buildModelFromUrdf(str(urdf))
    except (RuntimeError, ValueError) as exc:
        raise RobotError(f"could not load URDF '{urdf}': {one_line(exc)}") from None


def _movable_joints(model: pin.Model) -> list[str]:
    """The model's 1-DOF joints, in kinematic order."""
    return [str(model.names[i]) for i in range(1, model.njoints) if model.joints[i].nv == 1]


def _fixed_joints(model: pin.Model) -> set[str]:
    """Names of the URDF's fixed joints (Pinocchio keeps them as frames)."""
    return {str(f.name) for f in model.frames if f.type == pin.FrameType.FIXED_JOINT}


# -- small readers -----------------------------------------------------------------------------
class _Reader:
    """Field access for one MoveIt message, with errors that name the file and the field."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, field: str, problem: str) -> SceneError:
        return SceneError(problem, source=self.source, field=field)

    def mapping(self, v: Any, field: str) -> Mapping[str, Any]:
        if not isinstance(v, Mapping):
            raise self.error(field, f"must be a mapping, got {v!r}")
        return v

    def items(self, v: Any, field: str) -> list[Any]:
        if v is None:
            return []
        if not isinstance(v, list):
            raise self.error(field, f"must be a list, got {v!r}")
        return v

    def number(self, v: Any, field: str) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error(field, f"must be a finite number, got {v!r}")
        return float(v)

    def vector(self, v: Any, field: str, keys: str) -> list[float]:
        """A list of ``len(keys)`` numbers, or a mapping with those keys (``xyz``, ``xyzw``)."""
        if isinstance(v, Mapping):
            missing = [k for k in keys if k not in v]
            if missing:
                raise self.error(field, f"is missing {', '.join(missing)}; give {{{', '.join(keys)}}} or "
                                        f"[{', '.join(keys)}]")
            return [self.number(v[k], f"{field}.{k}") for k in keys]
        if not isinstance(v, (list, tuple)) or len(v) != len(keys):
            raise self.error(field, f"must be [{', '.join(keys)}] ({len(keys)} numbers), got {v!r}")
        return [self.number(x, f"{field}[{i}]") for i, x in enumerate(v)]

    def pose(self, v: Any, field: str) -> pin.SE3:
        """A ``geometry_msgs/Pose`` (position m, orientation quaternion ``[x, y, z, w]``, normalised)."""
        if v is None:
            return pin.SE3.Identity()
        d = self.mapping(v, field)
        position = self.vector(d.get("position", [0.0, 0.0, 0.0]), f"{field}.position", "xyz")
        x, y, z, w = self.vector(d.get("orientation", [0.0, 0.0, 0.0, 1.0]), f"{field}.orientation", "xyzw")
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        if not norm >= 1e-6:
            raise self.error(f"{field}.orientation", f"quaternion {[x, y, z, w]} has norm {norm:.3g}, so it names "
                                                     f"no rotation; give [x, y, z, w] with a non-zero norm (it is "
                                                     f"normalised), e.g. [0, 0, 0, 1] for none")
        rot = pin.Quaternion(w / norm, x / norm, y / norm, z / norm).toRotationMatrix()
        return pin.SE3(rot, np.array(position))

    def joint_state(self, v: Any, field: str, movable: Sequence[str], fixed: set[str],
                    urdf: str) -> dict[str, float]:
        """A ``sensor_msgs/JointState``'s positions by joint name (rad / m); fixed joints are skipped."""
        d = self.mapping(v, field)
        names = self.items(d.get("name"), f"{field}.name")
        positions = self.items(d.get("position"), f"{field}.position")
        if len(names) != len(positions):
            raise self.error(field, f"has {len(names)} names but {len(positions)} positions; give one position "
                                    f"per name")
        out: dict[str, float] = {}
        for i, (n, p) in enumerate(zip(names, positions)):
            if not isinstance(n, str):
                raise self.error(f"{field}.name[{i}]", f"must be a joint name, got {n!r}")
            if n in fixed:
                log.debug("%s: %s.name[%d]: '%s' is a fixed joint in %s: skipped", self.source, field, i, n, urdf)
                continue
            if n not in movable:
                raise self.error(f"{field}.name[{i}]", f"joint {n!r} is not a joint of URDF '{urdf}'; its movable "
                                                       f"joints are: {', '.join(movable)}")
            out[str(n)] = self.number(p, f"{field}.position[{i}]")
        return out


# -- obstacles ---------------------------------------------------------------------------------
def _spec(name: str, placement: pin.SE3, shape: dict[str, Any]) -> dict[str, Any]:
    """One scene-YAML obstacle at ``placement``: position (m) and orientation ``[x, y, z, w]``."""
    q = pin.Quaternion(placement.rotation)
    q.normalize()
    return {"name": name, **shape, "position": [float(v) for v in placement.translation],
            "orientation": [float(q.x), float(q.y), float(q.z), float(q.w)]}


def _primitive(r: _Reader, v: Any, field: str) -> dict[str, Any]:
    """A ``shape_msgs/SolidPrimitive`` as nopath shape parameters (m)."""
    d = r.mapping(v, field)
    kind = d.get("type")
    valid = ", ".join(f"{n} ({k})" for k, n in PRIMITIVE_TYPES.items())
    name = PRIMITIVE_TYPES.get(kind) if isinstance(kind, int) and not isinstance(kind, bool) else (
        kind.lower() if isinstance(kind, str) else None)
    if name not in _DIMENSIONS:
        raise r.error(f"{field}.type", f"unknown primitive type {kind!r}; valid: {valid}")
    count, what = _DIMENSIONS[str(name)]
    dims = d.get("dimensions")
    if not isinstance(dims, list) or len(dims) != count:
        raise r.error(f"{field}.dimensions", f"a {name} needs {count} dimensions, {what} in m; got {dims!r}")
    values = [r.number(x, f"{field}.dimensions[{i}]") for i, x in enumerate(dims)]
    if not all(x > 0 for x in values):
        raise r.error(f"{field}.dimensions", f"a {name}'s dimensions {what} must be positive (m), got {dims!r}")
    if name == "box":
        return {"shape": "box", "size": values}
    if name == "sphere":
        return {"shape": "sphere", "radius": values[0]}
    return {"shape": name, "length": values[0], "radius": values[1]}


def _mesh(r: _Reader, v: Any, field: str, base: Path) -> dict[str, Any]:
    """A ``shape_msgs/Mesh`` (inline ``vertices`` and ``triangles``), or a ``resource`` URI with a
    ``scale``, as nopath mesh parameters."""
    d = r.mapping(v, field)
    if "resource" in d:
        uri = d["resource"]
        if not isinstance(uri, str) or not uri:
            raise r.error(f"{field}.resource", f"must be a mesh URI (package://, file:// or a path), got {uri!r}")
        scale = d.get("scale", d.get("dimensions", [1.0, 1.0, 1.0]))
        out: dict[str, Any] = {"shape": "mesh", "scale": r.vector(scale, f"{field}.scale", "xyz")}
        if uri.startswith("package://"):
            out["file"] = uri  # the scene resolves it against the robot's folder
        else:
            path = Path(uri[len("file://"):] if uri.startswith("file://") else uri)
            out["file"] = str(path if path.is_absolute() else (base / path).absolute())
        return out
    vertices = [r.vector(p, f"{field}.vertices[{i}]", "xyz")
                for i, p in enumerate(r.items(d.get("vertices"), f"{field}.vertices"))]
    triangles = []
    for i, t in enumerate(r.items(d.get("triangles"), f"{field}.triangles")):
        idx = t.get("vertex_indices") if isinstance(t, Mapping) else t
        if not isinstance(idx, list) or len(idx) != 3 or not all(
                isinstance(k, int) and not isinstance(k, bool) and 0 <= k < len(vertices) for k in idx):
            raise r.error(f"{field}.triangles[{i}]", f"must be 3 vertex indices from 0 to {len(vertices) - 1} "
                                                     f"(vertex_indices), got {t!r}")
        triangles.append([int(k) for k in idx])
    if len(vertices) < 3 or not triangles:
        raise r.error(field, f"a mesh needs at least 3 vertices and 1 triangle (or a resource URI), got "
                             f"{len(vertices)} vertices and {len(triangles)} triangles")
    return {"shape": "mesh", "vertices": vertices, "triangles": triangles}


def _frame(r: _Reader, obj: Mapping[str, Any], field: str, model: pin.Model) -> pin.SE3:
    """The pose of the object's ``header.frame_id`` in the robot's root frame."""
    header = obj.get("header")
    frame = r.mapping(header, f"{field}.header").get("frame_id", "") if header is not None else ""
    if frame in _WORLD_FRAMES:
        return pin.SE3.Identity()
    fixed = {str(f.name): f for f in model.frames if f.parentJoint == 0}
    if not isinstance(frame, str) or frame.lstrip("/") not in fixed:
        valid = ", ".join(["'' (empty)", "world", *sorted(fixed)])
        raise r.error(f"{field}.header.frame_id", f"frame {frame!r} is not the robot's root frame; valid: {valid}")
    return pin.SE3(fixed[frame.lstrip("/")].placement)


def _obstacles(r: _Reader, scene: Mapping[str, Any], model: pin.Model, base: Path) -> list[dict[str, Any]]:
    """Scene-YAML obstacles for every shape of every collision object of ``world``."""
    world = r.mapping(scene.get("world", {}) or {}, "world")
    octomap = world.get("octomap")
    if isinstance(octomap, Mapping) and (r.mapping(octomap.get("octomap", {}) or {}, "world.octomap").get("data")):
        raise r.error("world.octomap", "octomaps are not supported; give the obstacles as collision objects")
    out: list[dict[str, Any]] = []
    for i, raw in enumerate(r.items(world.get("collision_objects"), "world.collision_objects")):
        field = f"world.collision_objects[{i}]"
        obj = r.mapping(raw, field)
        oid = obj.get("id", f"object{i}")
        if obj.get("operation") not in _ADD:
            raise r.error(f"{field}.operation", f"operation {obj.get('operation')!r} is not supported in a scene; "
                                                f"valid: ADD (0), or no operation")
        if r.items(obj.get("planes"), f"{field}.planes"):
            raise r.error(f"{field}.planes", "planes (infinite half-spaces) are not supported; give a thin box")
        frame = _frame(r, obj, field, model) * r.pose(obj.get("pose"), f"{field}.pose")
        shapes: list[tuple[pin.SE3, dict[str, Any]]] = []
        for kind, poses_key in (("primitives", "primitive_poses"), ("meshes", "mesh_poses")):
            items = r.items(obj.get(kind), f"{field}.{kind}")
            poses = r.items(obj.get(poses_key), f"{field}.{poses_key}")
            if len(poses) != len(items):
                raise r.error(f"{field}.{poses_key}", f"has {len(poses)} poses for {len(items)} {kind}; give one "
                                                      f"pose per shape")
            for k, (item, pose) in enumerate(zip(items, poses)):
                f = f"{field}.{kind}[{k}]"
                shape = _primitive(r, item, f) if kind == "primitives" else _mesh(r, item, f, base)
                shapes.append((frame * r.pose(pose, f"{field}.{poses_key}[{k}]"), shape))
        if not shapes:
            log.info("%s: %s ('%s') has no shapes: skipped", r.source, field, oid)
        for k, (placement, shape) in enumerate(shapes):
            out.append(_spec(str(oid) if len(shapes) == 1 else f"{oid}/{k}", placement, shape))
    return out


def _robot_state(r: _Reader, scene: Mapping[str, Any], movable: Sequence[str], fixed: set[str],
                 urdf: str) -> dict[str, float]:
    """The scene's ``robot_state`` joint positions, after refusing what the scene cannot model."""
    state = scene.get("robot_state")
    if state is None:
        return {}
    state = r.mapping(state, "robot_state")
    if r.items(state.get("attached_collision_objects"), "robot_state.attached_collision_objects"):
        raise r.error("robot_state.attached_collision_objects", "attached objects are not supported; give them "
                                                                "as collision objects of the world")
    _check_virtual_joint(r, state, "robot_state")
    if state.get("joint_state") is None:
        return {}
    return r.joint_state(state["joint_state"], "robot_state.joint_state", movable, fixed, urdf)


def _check_virtual_joint(r: _Reader, state: Mapping[str, Any], field: str) -> None:
    """A ``multi_dof_joint_state`` (MoveIt's virtual joint between the world and the robot)
    must be the identity: nopath's world frame is the robot's root frame."""
    multi = state.get("multi_dof_joint_state")
    if multi is None:
        return
    for k, t in enumerate(r.items(r.mapping(multi, f"{field}.multi_dof_joint_state").get("transforms"),
                                  f"{field}.multi_dof_joint_state.transforms")):
        f = f"{field}.multi_dof_joint_state.transforms[{k}]"
        t = r.mapping(t, f)
        xyz = r.vector(t.get("translation", [0, 0, 0]), f + ".translation", "xyz")
        q = r.vector(t.get("rotation", [0, 0, 0, 1]), f + ".rotation", "xyzw")
        if max(abs(v) for v in xyz) > _IDENTITY_TOLERANCE or max(abs(a - b) for a, b in zip(q, (0, 0, 0, 1))) \
                > _IDENTITY_TOLERANCE:
            raise r.error(f, f"the robot's base is moved ({t!r}); only the identity (translation [0, 0, 0], "
                             f"rotation [0, 0, 0, 1]) is supported: nopath's world is the robot's root frame")


# -- the scene ---------------------------------------------------------------------------------
def moveit_scene_spec(
    scene: Any,
    request: Any | None,
    urdf: str | Path,
    srdf: str | Path | None = None,
    *,
    model: pin.Model | None = None,
    scene_source: str = "<scene>",
    request_source: str = "<request>",
    base: Path | None = None,
    name: str | None = None,
) -> dict[str, Any]:
    """A nopath scene mapping (the scene YAML format, ready for :func:`yaml.safe_dump` or
    :func:`~nopath.model.scene.scene_from_dict`) from a MoveIt PlanningScene and
    MotionPlanRequest (see the module docstring for the field mapping).

    Args:
        scene: The parsed ``moveit_msgs/PlanningScene``.
        request: The parsed ``moveit_msgs/MotionPlanRequest``; ``None``: the start is the
            scene's ``robot_state``, every movable joint is active and the goal is the start
            (edit ``goal``).
        urdf: The robot's URDF; written into the mapping as given (make it absolute, or
            relative to the folder the mapping will be read from).
        srdf: Its SRDF (disabled self-collision pairs), written likewise.
        model: The URDF's kinematic model (:func:`urdf_kinematics`), when the caller has it;
            otherwise it is read from ``urdf`` (a relative path from the current folder).
        scene_source: The scene's file name, for messages.
        request_source: The request's file name, for messages.
        base: Folder that relative mesh resource paths start from (default: the current one).
        name: The scene's name (default: the scene file's stem).

    Raises:
        SceneError: A malformed or unsupported field, a joint the URDF lacks, a goal without
            joint constraints (the message names the file, the field and what is valid).
        RobotError: The URDF cannot be read.
    """
    model = urdf_kinematics(urdf) if model is None else model
    urdf_name = str(urdf)
    movable, fixed = _movable_joints(model), _fixed_joints(model)
    rs = _Reader(scene_source)
    scene = rs.mapping(scene, "(top level)")
    obstacles = _obstacles(rs, scene, model, base or Path.cwd())
    state = _robot_state(rs, scene, movable, fixed, urdf_name)
    if request is None:
        active, goal = list(movable), {}
        description = f"imported from MoveIt scene {scene_source} (no request: the goal is the start)"
    else:
        rq = _Reader(request_source)
        request = rq.mapping(request, "(top level)")
        start_state = rq.mapping(request.get("start_state", {}) or {}, "start_state")
        attached = rq.items(start_state.get("attached_collision_objects"), "start_state.attached_collision_objects")
        if attached:
            raise rq.error("start_state.attached_collision_objects",
                           f"attached objects are not supported ({len(attached)} given); give them as collision "
                           f"objects of the world")
        _check_virtual_joint(rq, start_state, "start_state")
        if start_state.get("joint_state") is not None:
            state.update(rq.joint_state(start_state["joint_state"], "start_state.joint_state", movable, fixed,
                                        urdf_name))
        goal = _goal(rq, request, movable, fixed, urdf_name)
        active = sorted(goal, key=movable.index)
        description = f"imported from MoveIt scene {scene_source} and request {request_source}"
    missing = [j for j in active if j not in state]
    if missing and request is None:
        raise rs.error("robot_state.joint_state", f"gives no position for joint(s) {', '.join(missing)}; without a "
                                                  f"request every movable joint is active and needs one")
    if missing:
        raise _Reader(request_source).error(
            "start_state.joint_state", f"gives no position for active joint(s) {', '.join(missing)} (nor does "
                                       f"the scene's robot_state); give one for every joint of the goal")
    start = [state[j] for j in active]
    spec: dict[str, Any] = {
        "name": name if name is not None else Path(scene_source).stem,
        "description": description,
        "robot": {"type": "urdf", "urdf": str(urdf), **({"srdf": str(srdf)} if srdf is not None else {})},
        "joints": {"active": active,
                   "locked": {j: state.get(j, 0.0) for j in movable if j not in active}},
        "obstacles": obstacles,
        "start": start,
        "goal": [goal[j] for j in active] if request is not None else list(start),
    }
    if not spec["joints"]["locked"]:
        del spec["joints"]["locked"]
    return spec


def _goal(r: _Reader, request: Mapping[str, Any], movable: Sequence[str], fixed: set[str],
          urdf: str) -> dict[str, float]:
    """``goal_constraints[0].joint_constraints``: the goal position of each joint it names (rad / m)."""
    sets = r.items(request.get("goal_constraints"), "goal_constraints")
    if not sets:
        raise r.error("goal_constraints", "is missing or empty; give a joint-space goal in "
                                          "goal_constraints[0].joint_constraints")
    if len(sets) > 1:
        log.info("%s: %d goal constraint sets: the first one is the goal", r.source, len(sets))
    first = r.mapping(sets[0], "goal_constraints[0]")
    constraints = r.items(first.get("joint_constraints"), "goal_constraints[0].joint_constraints")
    if not constraints:
        others = [k for k in ("position_constraints", "orientation_constraints", "visibility_constraints")
                  if first.get(k)]
        also = f" (it has {', '.join(others)}, which nopath cannot turn into one goal configuration)" if others else ""
        raise r.error("goal_constraints[0].joint_constraints", f"the goal has no joint constraints{also}; give "
                                                               f"one joint_name and position per joint")
    goal: dict[str, float] = {}
    for i, c in enumerate(constraints):
        f = f"goal_constraints[0].joint_constraints[{i}]"
        c = r.mapping(c, f)
        j = c.get("joint_name")
        if not isinstance(j, str):
            raise r.error(f"{f}.joint_name", f"must be a joint name, got {j!r}; valid: {', '.join(movable)}")
        if j in fixed:
            raise r.error(f"{f}.joint_name", f"joint {j!r} is fixed in URDF '{urdf}'; valid: {', '.join(movable)}")
        if j not in movable:
            raise r.error(f"{f}.joint_name", f"joint {j!r} is not a joint of URDF '{urdf}'; its movable joints "
                                             f"are: {', '.join(movable)}")
        if j in goal:
            raise r.error(f"{f}.joint_name", f"joint {j!r} is constrained twice; give each joint once")
        if "position" not in c:
            raise r.error(f"{f}.position", "is missing; give the joint's goal position (rad or m)")
        goal[str(j)] = r.number(c["position"], f"{f}.position")
    return goal


def scene_from_moveit(
    scene: Any,
    request: Any | None,
    urdf: str | Path,
    srdf: str | Path | None = None,
    *,
    scene_source: str = "<scene>",
    request_source: str = "<request>",
    name: str | None = None,
) -> Scene:
    """The :class:`~nopath.model.scene.Scene` of a MoveIt PlanningScene and MotionPlanRequest
    (parsed mappings; no file is read but the robot's, none is written).

    The robot is built from ``urdf`` (and ``srdf``) with the request's joints active; see
    :func:`moveit_scene_spec` for the arguments and the module docstring for the mapping.
    The scene's :attr:`~nopath.model.scene.Scene.spec` holds absolute paths, so that another
    process can rebuild it.

    Raises:
        SceneError: A malformed or unsupported field, or a robot that cannot be built.
    """
    urdf = Path(urdf).absolute()
    srdf = Path(srdf).absolute() if srdf is not None else None
    spec = moveit_scene_spec(scene, request, urdf, srdf, scene_source=scene_source, request_source=request_source,
                             name=name)
    return scene_from_dict(spec, source=scene_source, base=urdf.parent)
