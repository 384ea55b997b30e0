"""Scenes: a robot, its active joints, obstacles, start, goal and resolution, from YAML.

The format is documented in ``data/scenes/README.md``. Every value is in rad or m.
Errors name the file, the field (a dotted path such as ``obstacles[2].size``), the
value, and what would be valid.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
import pinocchio as pin
import yaml

from nopath.cspace.grid import Grid
from nopath.exceptions import GridTooLargeError, NopathError, RobotError, SceneError
from nopath.model import robot_models
from nopath.exceptions import ObstacleError
from nopath.model.obstacles import INLINE_MESH, MAX_EXTENT, SHAPES, Obstacle
from nopath.model.robot import FloatArray, Robot
from nopath.model.collision import LinkwiseChecker

__all__ = ["ROBOT_TYPES", "RebuildArgs", "Resolution", "Scene", "load_scene", "parse_obstacles", "quaternion_rpy",
           "rebuild_scene", "scene_from_dict"]

ROBOT_TYPES = ("planar_chain", "planar_body", "example_robot_data", "urdf")
_PLANAR_HEIGHT = 1.0  # z extent (m) of obstacles given in 2-D

#: What :meth:`Scene.rebuild_args` returns: ``(spec, base, source, obstacles)``.
RebuildArgs = tuple[dict[str, Any], "Path | None", str, tuple[Obstacle, ...]]
#: Parsed ``joints`` section: active names (or ``None``), locked values, bounds (rad / m).
_JointSpec = tuple["list[str] | None", dict[str, float], dict[str, tuple[float, float]]]


@dataclass(frozen=True)
class Resolution:
    """How finely to tile the active joints.

    Exactly one of ``cells`` or ``step_deg`` is set. With ``step_deg``, revolute joints
    get ``ceil(range / step)`` cells and prismatic joints ``ceil(range / step_m)``.

    Attributes:
        cells: Cells per joint, one value for all joints or one per joint.
        step_deg: Target cell width of revolute joints (deg).
        step_m: Target cell width of prismatic joints (m).
    """

    cells: tuple[int, ...] | None = None
    step_deg: float | None = None
    step_m: float | None = None


@dataclass
class Scene:
    """A motion-planning query.

    Attributes:
        name: Scene name.
        description: Why the scene is (in)feasible, in words.
        robot: Robot with active and locked joints.
        obstacles: Obstacles in the world frame.
        start: Start configuration (rad / m, active-joint order).
        goal: Goal configuration (rad / m, active-joint order).
        resolution: Default resolution.
        source: File it came from, for messages.
        spec: The parsed mapping it was built from, so that another process can
            rebuild it (robots hold C++ objects that do not pickle).
        base: Folder that relative paths in ``spec`` start from.
    """

    name: str
    description: str
    robot: Robot
    obstacles: tuple[Obstacle, ...]
    start: FloatArray
    goal: FloatArray
    resolution: Resolution
    source: str = "<scene>"
    spec: dict[str, Any] | None = None
    base: Path | None = None

    def rebuild_args(self) -> RebuildArgs:
        """Picklable ``(spec, base, source, obstacles)`` for :func:`rebuild_scene` in another process.

        Raises:
            NopathError: The scene was built in code, not from a mapping.
        """
        if self.spec is None:
            raise NopathError("this scene was not built from a mapping and cannot be rebuilt in another process")
        return (self.spec, self.base, self.source, self.obstacles)

    def grid(self, cells: int | tuple[int, ...] | None = None, step_deg: float | None = None) -> Grid:
        """The bitmap grid at the scene's resolution, or at ``cells`` / ``step_deg`` (deg).

        Raises:
            SceneError: A non-positive or mis-sized resolution, or more than
                :data:`MAX_CELLS_PER_JOINT` cells on a joint.
            GridTooLargeError: More than :data:`MAX_CELLS` cells in all.
        """
        joints = self.robot.joints
        res = self.resolution
        if cells is not None:
            res = Resolution(cells=_cells_tuple(cells, len(joints), self.source, "--resolution"))
        elif step_deg is not None:
            res = Resolution(step_deg=_positive(step_deg, self.source, "--step"), step_m=res.step_m)
        given = "--resolution" if cells is not None else "--step" if step_deg is not None else "resolution"
        counts = self._cell_counts(res, given)
        size = math.prod(counts)
        if size > MAX_CELLS:
            raise GridTooLargeError(f"{self.source}: {given}: a grid of {'x'.join(map(str, counts))} = {size:.3g} "
                                    f"cells is more than any bitmap can index ({MAX_CELLS:.3g}); use fewer cells "
                                    f"per joint or fewer active joints")
        try:
            return Grid(
                names=tuple(j.name for j in joints),
                lower=tuple(j.lower for j in joints),
                upper=tuple(j.upper for j in joints),
                cells=tuple(int(c) for c in counts),
                wraps=tuple(j.wraps for j in joints),
            )
        except ValueError as exc:
            raise SceneError(str(exc), source=self.source, field="resolution") from exc

    def _cell_counts(self, res: Resolution, field: str = "resolution") -> list[int]:
        """Cells per active joint at resolution ``res`` (``field``: where it was given, for messages).

        Raises:
            SceneError: A step in degrees for a prismatic joint, no step for a joint, or a
                step so small that a joint would get more than :data:`MAX_CELLS_PER_JOINT` cells.
        """
        joints = self.robot.joints
        if res.cells is not None:
            return list(res.cells if len(res.cells) == len(joints) else res.cells * len(joints))
        counts = []
        for j in joints:
            if j.prismatic:
                if res.step_m is None:
                    raise SceneError(
                        f"joint '{j.name}' is prismatic, so a step in degrees does not apply; "
                        f"give resolution.step_m (m) or cells per joint",
                        source=self.source, field="resolution",
                    )
                step = res.step_m
            elif res.step_deg is None:
                raise SceneError("give cells per joint or step_deg", source=self.source, field="resolution")
            else:
                step = math.radians(res.step_deg)
            n = (j.upper - j.lower) / step
            if not n <= MAX_CELLS_PER_JOINT:  # also inf, from a step that underflows
                width = f"{step:.3g} m" if j.prismatic else f"{math.degrees(step):.3g} deg"
                raise SceneError(f"a step of {width} gives joint '{j.name}' {n:.3g} cells, more than the "
                                 f"{MAX_CELLS_PER_JOINT:,} a joint may have; use a larger step",
                                 source=self.source, field=field)
            counts.append(max(1, math.ceil(n - 1e-9)))
        return counts

    def checker(self, threads: int | None = None) -> LinkwiseChecker:
        """A link-wise collision checker for this robot and these obstacles."""
        return LinkwiseChecker(self.robot, self.obstacles, threads)

    def with_obstacles(self, obstacles: Iterable[Obstacle]) -> Scene:
        """A copy with another obstacle list."""
        return replace(self, obstacles=tuple(obstacles))


# -- parsing helpers --------------------------------------------------------------------------
def _require(d: dict[str, Any], key: str, source: str, prefix: str) -> Any:
    """The value of ``key``; a missing key is an error naming ``prefix + key``."""
    if key not in d:
        raise SceneError("is missing", source=source, field=f"{prefix}{key}")
    return d[key]


def _mapping(v: Any, source: str, field: str) -> dict[str, Any]:
    """``v``, which must be a mapping."""
    if not isinstance(v, dict):
        raise SceneError(f"must be a mapping, got {v!r}", source=source, field=field)
    return v


def _number(v: Any, source: str, field: str) -> float:
    """``v`` as a float; it must be a number (not a bool) of at most :data:`MAX_EXTENT` in size (m, rad)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not abs(v) <= MAX_EXTENT:
        raise SceneError(f"must be a finite number of at most {MAX_EXTENT:g} in size (m, rad, deg), got {v!r}",
                         source=source, field=field)
    return float(v)


def _positive(v: Any, source: str, field: str) -> float:
    """``v`` as a float; it must be a finite positive number."""
    x = _number(v, source, field)
    if x <= 0:
        raise SceneError(f"must be positive, got {v!r}", source=source, field=field)
    return x


def _vector(v: Any, source: str, field: str, lengths: tuple[int, ...]) -> tuple[float, ...]:
    """``v`` as floats; it must be a list of one of ``lengths`` finite numbers."""
    if not isinstance(v, (list, tuple)) or len(v) not in lengths:
        want = " or ".join(str(n) for n in lengths)
        raise SceneError(f"must be a list of {want} numbers, got {v!r}", source=source, field=field)
    return tuple(_number(x, source, f"{field}[{i}]") for i, x in enumerate(v))


def _xyz(v: tuple[float, ...], z: float) -> tuple[float, float, float]:
    """A 2- or 3-vector as 3 numbers; ``z`` completes a 2-vector."""
    return (v[0], v[1], v[2] if len(v) == 3 else z)


#: Most cells per joint a scene may ask for (any grid near it is refused for memory anyway).
MAX_CELLS_PER_JOINT = 2**31 - 1
#: Most cells of a whole grid (flat cell indices are 64-bit integers).
MAX_CELLS = 2**62


def _cells_tuple(v: Any, n: int, source: str, field: str) -> tuple[int, ...]:
    """Cells per joint: one positive integer, or a list of 1 or ``n`` of them."""
    vals = list(v) if isinstance(v, (list, tuple)) else [v]
    if len(vals) not in (1, n):
        raise SceneError(f"needs 1 or {n} values (one per active joint), got {v!r}", source=source, field=field)
    out = []
    for x in vals:
        if (isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or int(x) != x
                or not 1 <= x <= MAX_CELLS_PER_JOINT):
            raise SceneError(f"cells per joint must be whole numbers from 1 to {MAX_CELLS_PER_JOINT:,}, got {v!r}",
                             source=source, field=field)
        out.append(int(x))
    return tuple(out)


def _names(v: Any, source: str, field: str) -> list[str]:
    """``v``, which must be a list of joint names."""
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise SceneError(f"must be a list of joint names, got {v!r}", source=source, field=field)
    return v


def _resolve_path(p: Any, base: Path, source: str, field: str) -> Path:
    """The existing file ``p``; a relative path starts from ``base``."""
    if not isinstance(p, str):
        raise SceneError(f"must be a file path, got {p!r}", source=source, field=field)
    path = Path(p)
    if not path.is_absolute():
        path = base / path
    if path.is_dir():
        raise SceneError(f"'{p}' is a folder (looked at {path}); give a file", source=source, field=field)
    if not path.is_file():
        raise SceneError(f"file '{p}' does not exist (looked for {path})", source=source, field=field)
    return path


# -- obstacles -------------------------------------------------------------------------------
_OBSTACLE_KEYS = {"name", "shape", "size", "radius", "length", "file", "scale", "position", "rpy", "yaw",
                  "orientation", *INLINE_MESH}
#: A quaternion shorter than this is refused: it names no rotation.
_MIN_QUATERNION_NORM = 1e-6


def quaternion_rpy(q: Any, source: str, field: str) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad) of the rotation of quaternion ``q = [x, y, z, w]`` (MoveIt's and
    ROS's order), normalised first as MoveIt does.

    Raises:
        SceneError: Not 4 finite numbers, or a (near) zero quaternion (norm below 1e-6).
    """
    if not isinstance(q, (list, tuple)) or len(q) != 4:
        raise SceneError(f"must be a quaternion [x, y, z, w] (4 numbers), got {q!r}", source=source, field=field)
    x, y, z, w = (_number(v, source, f"{field}[{i}]") for i, v in enumerate(q))
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not norm >= _MIN_QUATERNION_NORM:
        raise SceneError(f"quaternion {list(q)} has norm {norm:.3g}, so it names no rotation; give [x, y, z, w] "
                         f"with a non-zero norm (it is normalised), e.g. [0, 0, 0, 1] for none", source=source,
                         field=field)
    rot = pin.Quaternion(w / norm, x / norm, y / norm, z / norm).toRotationMatrix()
    r, p, yaw = (float(v) for v in pin.rpy.matrixToRpy(rot))
    return (r, p, yaw)


def _parse_obstacle(i: int, d: Any, base: Path, source: str, package_dirs: Sequence[Path]) -> Obstacle:
    """Obstacle ``i`` of the scene's ``obstacles`` list (a 2-D position puts it at ``z = 0``)."""
    f = f"obstacles[{i}]"
    d = _mapping(d, source, f)
    extra = set(d) - _OBSTACLE_KEYS
    if extra:
        raise SceneError(f"unknown key(s) {sorted(map(str, extra))}; valid keys: {sorted(_OBSTACLE_KEYS)}", source=source, field=f)
    shape = _require(d, "shape", source, f + ".")
    if not isinstance(shape, str) or shape not in SHAPES:
        raise SceneError(f"unknown shape {shape!r}; valid: {', '.join(SHAPES)}", source=source, field=f + ".shape")
    name = str(d.get("name", f"{shape}{i}"))
    pos = _vector(d.get("position", [0, 0, 0]), source, f + ".position", (2, 3))
    planar = len(pos) == 2
    given = [k for k in ("rpy", "yaw", "orientation") if k in d]
    if len(given) > 1:
        raise SceneError(f"give one of rpy, yaw or orientation, not {' and '.join(given)}", source=source, field=f)
    if "yaw" in d:
        rpy = (0.0, 0.0, _number(d["yaw"], source, f + ".yaw"))
    elif "orientation" in d:
        rpy = quaternion_rpy(d["orientation"], source, f + ".orientation")
    else:
        rpy = _xyz(_vector(d.get("rpy", [0, 0, 0]), source, f + ".rpy", (3,)), 0.0)
    kw = _shape_parameters(shape, d, planar, base, source, f, package_dirs)
    try:
        obstacle = Obstacle(name=name, shape=shape, position=_xyz(pos, 0.0), rpy=rpy, **kw)
        obstacle.collision_geometry()  # a mesh is read here: a file assimp cannot read fails now
    except ObstacleError as exc:
        raise SceneError(exc.problem, source=source, field=f"{f}.{exc.field}") from None
    return obstacle


def _shape_parameters(shape: str, d: dict[str, Any], planar: bool, base: Path, source: str, f: str,
                      package_dirs: Sequence[Path]) -> dict[str, Any]:
    """The size parameters of an obstacle of ``shape`` (m); 2-D obstacles are
    :data:`_PLANAR_HEIGHT` m tall unless the scene says otherwise. A mesh is a file (a
    ``package://`` URI is looked for in ``package_dirs``) or inline vertices and triangles."""
    if shape != "mesh":
        for key in INLINE_MESH:
            if key in d:
                raise SceneError(f"a {shape} takes no {key} (only a mesh does)", source=source, field=f"{f}.{key}")
    kw: dict[str, Any] = {}
    if shape == "box":
        size = _vector(_require(d, "size", source, f + "."), source, f + ".size", (2, 3))
        if any(s <= 0 for s in size):
            raise SceneError(f"box edge lengths must be positive (m), got {list(_xyz(size, _PLANAR_HEIGHT))}",
                             source=source, field=f"{f}.size")
        kw["size"] = _xyz(size, _PLANAR_HEIGHT)
    elif shape == "sphere":
        kw["radius"] = _positive(_require(d, "radius", source, f + "."), source, f + ".radius")
    elif shape in ("cylinder", "capsule", "cone"):
        kw["radius"] = _positive(_require(d, "radius", source, f + "."), source, f + ".radius")
        length = d.get("length", _PLANAR_HEIGHT if planar and shape != "cone" else None)
        if length is None:
            raise SceneError("is missing", source=source, field=f + ".length")
        kw["length"] = _positive(length, source, f + ".length")
    elif shape == "mesh":
        if any(k in d for k in INLINE_MESH):
            if "file" in d:
                raise SceneError("give a mesh file or inline vertices and triangles, not both", source=source, field=f)
            kw["vertices"] = _require(d, "vertices", source, f + ".")
            kw["triangles"] = _require(d, "triangles", source, f + ".")
        else:
            kw["file"] = str(_mesh_file(_require(d, "file", source, f + "."), base, source, f + ".file", package_dirs))
        scale = d.get("scale", [1, 1, 1])
        kw["scale"] = _vector([scale] * 3 if isinstance(scale, (int, float)) else scale, source, f + ".scale", (3,))
    return kw


def _mesh_file(p: Any, base: Path, source: str, field: str, package_dirs: Sequence[Path]) -> Path:
    """The existing mesh file ``p``: a path (relative to ``base``), ``file://`` or ``package://`` URI."""
    if isinstance(p, str) and p.startswith("package://"):
        found = robot_models.resolve_uri(p, package_dirs)
        if found is None:
            where = ", ".join(str(x) for x in package_dirs[:3]) + (", ..." if len(package_dirs) > 3 else "")
            raise SceneError(f"mesh '{p}' was found in no package folder (looked in {where}: the robot's folder "
                             f"and its parents, and robot.package_dirs)", source=source, field=field)
        return found
    if isinstance(p, str) and p.startswith("file://"):
        p = p[len("file://"):]
    return _resolve_path(p, base, source, field)


def parse_obstacles(raw: Any, *, source: str = "<scene>", base: Path | None = None,
                    package_dirs: Sequence[Path] = ()) -> tuple[Obstacle, ...]:
    """Obstacles from a scene's ``obstacles`` list (see ``data/scenes/README.md``); names must be unique.

    Args:
        raw: The list of obstacle mappings (``None``: no obstacles).
        source: File name for messages.
        base: Folder that relative mesh paths start from (default: the current directory).
        package_dirs: Where ``package://`` mesh URIs are looked for
            (:func:`~nopath.model.robot_models.package_search_dirs`; default: ``base`` and its parents).

    Raises:
        SceneError: A malformed obstacle, naming the field (``obstacles[2].size``), the value
            and what is valid.
    """
    base = base or Path.cwd()
    dirs = list(package_dirs) or robot_models.package_search_dirs(base)
    obstacles_raw = raw or []
    if not isinstance(obstacles_raw, list):
        raise SceneError(f"must be a list, got {obstacles_raw!r}", source=source, field="obstacles")
    obstacles = tuple(_parse_obstacle(i, o, base, source, dirs) for i, o in enumerate(obstacles_raw))
    names = [o.name for o in obstacles]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise SceneError(f"obstacle names must be unique; repeated: {sorted(dup)}", source=source, field="obstacles")
    return obstacles


# -- robot -----------------------------------------------------------------------------------
def _joint_spec(d: dict[str, Any], source: str) -> _JointSpec:
    """The ``joints`` section: active names, locked values and bounds (rad / m)."""
    j = _mapping(d.get("joints", {}) or {}, source, "joints")
    extra = set(j) - {"active", "locked", "bounds"}
    if extra:
        raise SceneError(f"unknown key(s) {sorted(map(str, extra))}; valid: active, locked, bounds", source=source, field="joints")
    active = _names(j["active"], source, "joints.active") if "active" in j else None
    locked = {str(k): _number(v, source, f"joints.locked.{k}")
              for k, v in _mapping(j.get("locked", {}) or {}, source, "joints.locked").items()}
    bounds = {}
    for k, v in _mapping(j.get("bounds", {}) or {}, source, "joints.bounds").items():
        lo, hi = _vector(v, source, f"joints.bounds.{k}", (2,))
        if not hi > lo:
            raise SceneError(f"upper bound must exceed lower bound, got {list(v)}", source=source, field=f"joints.bounds.{k}")
        bounds[str(k)] = (lo, hi)
    return active, locked, bounds


def _parse_links(d: dict[str, Any], source: str) -> list[robot_models.LinkSpec]:
    """The ``robot.links`` of a planar chain: lengths and widths (m), shapes."""
    links_raw = _require(d, "links", source, "robot.")
    if not isinstance(links_raw, list) or not links_raw:
        raise SceneError(f"must be a non-empty list of links, got {links_raw!r}", source=source, field="robot.links")
    links = []
    for i, raw in enumerate(links_raw):
        f = f"robot.links[{i}]"
        link = _mapping(raw, source, f)
        _check_keys(link, ("length", "width", "shape"), source, f)
        shape = link.get("shape", "box")
        if shape not in ("box", "capsule"):
            raise SceneError(f"unknown link shape {shape!r}; valid: box, capsule", source=source, field=f"{f}.shape")
        links.append(robot_models.LinkSpec(
            _positive(_require(link, "length", source, f"{f}."), source, f"{f}.length"),
            _positive(_require(link, "width", source, f"{f}."), source, f"{f}.width"),
            shape,
        ))
    return links


def _parse_planar_chain(d: dict[str, Any], joints: _JointSpec, source: str) -> Robot:
    """A ``planar_chain`` robot: links (m), base position (m) and angle (rad), height (m)."""
    active, locked, bounds = joints
    links = _parse_links(d, source)
    bx, by = _vector(d.get("base", [0, 0]), source, "robot.base", (2,))
    return robot_models.planar_chain(
        links,
        base=(bx, by),
        base_angle=_number(d.get("base_angle", 0.0), source, "robot.base_angle"),
        height=_positive(d.get("height", 0.1), source, "robot.height"),
        self_collision=_boolean(d.get("self_collision", False), source, "robot.self_collision"),
        bounds=bounds, locked=locked, active=active,
    )


#: The keys each robot type takes (``type`` besides).
_ROBOT_KEYS = {
    "planar_chain": ("links", "base", "base_angle", "height", "self_collision"),
    "planar_body": ("length", "width", "height"),
    "example_robot_data": ("name",),
    "urdf": ("urdf", "srdf", "package_dirs"),
}


def _check_keys(d: dict[str, Any], valid: tuple[str, ...], source: str, field: str) -> None:
    """Refuse a key of ``d`` outside ``valid`` (a misspelt one, say), naming the valid ones."""
    extra = sorted(str(k) for k in set(d) - set(valid))
    if extra:
        raise SceneError(f"unknown key(s) {extra}; valid: {', '.join(valid)}", source=source, field=field)


def _boolean(v: Any, source: str, field: str) -> bool:
    """``v``, which must be ``true`` or ``false`` (not a string such as ``"false"``)."""
    if not isinstance(v, bool):
        raise SceneError(f"must be true or false, got {v!r}", source=source, field=field)
    return v


def _parse_robot(d: Any, joints: _JointSpec, base: Path, source: str) -> Robot:
    """The ``robot`` section, one of :data:`ROBOT_TYPES`."""
    d = _mapping(d, source, "robot")
    kind = _require(d, "type", source, "robot.")
    if not isinstance(kind, str) or kind not in _ROBOT_KEYS:
        raise SceneError(f"unknown robot type {kind!r}; valid: {', '.join(ROBOT_TYPES)}", source=source,
                         field="robot.type")
    if kind in _ROBOT_KEYS:
        _check_keys(d, ("type",) + _ROBOT_KEYS[kind], source, "robot")
    active, locked, bounds = joints
    if kind == "planar_chain":
        return _parse_planar_chain(d, joints, source)
    if kind == "planar_body":
        return robot_models.planar_body(
            _positive(_require(d, "length", source, "robot."), source, "robot.length"),
            _positive(_require(d, "width", source, "robot."), source, "robot.width"),
            bounds=bounds,
            height=_positive(d.get("height", 0.1), source, "robot.height"),
        )
    if kind == "example_robot_data":
        name = _require(d, "name", source, "robot.")
        if not isinstance(name, str) or name not in robot_models.EXAMPLE_ROBOTS:
            raise SceneError(f"unknown robot {name!r}; valid: {', '.join(sorted(robot_models.EXAMPLE_ROBOTS))}",
                             source=source, field="robot.name")
        return robot_models.example_robot(name, active=active, locked=locked, bounds=bounds)
    if kind == "urdf":
        urdf = _resolve_path(_require(d, "urdf", source, "robot."), base, source, "robot.urdf")
        srdf = _resolve_path(d["srdf"], base, source, "robot.srdf") if d.get("srdf") else None
        raw_dirs = d.get("package_dirs", [])
        if not isinstance(raw_dirs, list) or not all(isinstance(x, str) for x in raw_dirs):
            raise SceneError(f"must be a list of folder paths, got {raw_dirs!r}", source=source,
                             field="robot.package_dirs")
        dirs = [base / p for p in raw_dirs]
        return robot_models.urdf_robot(urdf, srdf=srdf, package_dirs=dirs, active=active, locked=locked, bounds=bounds)
    raise SceneError(f"unknown robot type {kind!r}; valid: {', '.join(ROBOT_TYPES)}", source=source, field="robot.type")


def _package_dirs(d: dict[str, Any], base: Path) -> list[Path]:
    """Where the scene's ``package://`` mesh URIs are looked for: a URDF robot's
    ``package_dirs``, its folder and that folder's parents; for other robots, the scene's
    folder and its parents. ``d`` is the ``robot`` section, already checked by :func:`_parse_robot`."""
    if d.get("type") == "urdf":
        urdf = Path(d["urdf"]) if Path(d["urdf"]).is_absolute() else base / d["urdf"]
        return robot_models.package_search_dirs(urdf.parent, [base / p for p in d.get("package_dirs", [])])
    return robot_models.package_search_dirs(base)


# -- the scene -------------------------------------------------------------------------------
def _parse_resolution(v: Any, source: str) -> Resolution:
    """The ``resolution`` field: cells per joint, or a mapping with ``cells`` or ``step_deg``."""
    if isinstance(v, dict):
        extra = set(v) - {"cells", "step_deg", "step_m"}
        if extra:
            raise SceneError(f"unknown key(s) {sorted(map(str, extra))}; valid: cells, step_deg, step_m", source=source, field="resolution")
        if ("cells" in v) == ("step_deg" in v):
            raise SceneError("give exactly one of 'cells' or 'step_deg'", source=source, field="resolution")
        if "cells" in v:
            n = len(v["cells"]) if isinstance(v["cells"], list) else 1
            return Resolution(cells=_cells_tuple(v["cells"], n, source, "resolution.cells"))
        return Resolution(
            step_deg=_positive(v["step_deg"], source, "resolution.step_deg"),
            step_m=_positive(v["step_m"], source, "resolution.step_m") if "step_m" in v else None,
        )
    n = len(v) if isinstance(v, list) else 1
    return Resolution(cells=_cells_tuple(v, n, source, "resolution"))


_SCENE_KEYS = {"name", "description", "robot", "joints", "obstacles", "start", "goal", "resolution"}


def scene_from_dict(d: Any, *, source: str = "<scene>", base: Path | None = None) -> Scene:
    """Build a :class:`Scene` from a parsed YAML mapping.

    Args:
        d: The mapping.
        source: File name for messages.
        base: Folder that relative file paths (URDF, meshes) start from (default: the
            current directory).

    Raises:
        SceneError: Any malformed field, or a robot that cannot be built.
    """
    base = base or Path.cwd()
    d = _mapping(d, source, "(top level)")
    extra = set(d) - _SCENE_KEYS
    if extra:
        raise SceneError(f"unknown key(s) {sorted(map(str, extra))}; valid keys: {sorted(_SCENE_KEYS)}", source=source, field="(top level)")
    joints = _joint_spec(d, source)
    try:
        robot = _parse_robot(_require(d, "robot", source, ""), joints, base, source)
    except RobotError as exc:
        raise SceneError(str(exc), source=source, field="robot") from exc
    robot.source = source  # errors about its configurations (start, goal) name the file
    obstacles = parse_obstacles(d.get("obstacles"), source=source, base=base,
                                package_dirs=_package_dirs(d["robot"], base))
    n = robot.ndim
    start = np.array(_vector(_require(d, "start", source, ""), source, "start", (n,)))
    goal = np.array(_vector(_require(d, "goal", source, ""), source, "goal", (n,)))
    resolution = _parse_resolution(d.get("resolution", 36), source)
    if resolution.cells is not None and len(resolution.cells) not in (1, n):
        raise SceneError(f"needs 1 or {n} values (one per active joint), got {list(resolution.cells)}",
                         source=source, field="resolution")
    scene = Scene(
        name=str(d.get("name", Path(source).stem)),
        description=str(d.get("description", "")).strip(),
        robot=robot,
        obstacles=obstacles,
        start=start,
        goal=goal,
        resolution=resolution,
        source=source,
        spec=d,
        base=base,
    )
    scene._cell_counts(resolution)  # a step too fine for a joint, or one in deg for a prismatic joint, fails now
    return scene


def rebuild_scene(spec: dict[str, Any], base: Path | None, source: str, obstacles: tuple[Obstacle, ...]) -> Scene:
    """Rebuild a scene from :meth:`Scene.rebuild_args` (in a worker process)."""
    return scene_from_dict(spec, source=source, base=base).with_obstacles(obstacles)


class _SceneLoader(yaml.SafeLoader):
    """PyYAML's safe loader, with two differences for scene files:

    * ``1e300`` and ``-2E-3`` (no dot) are numbers, as in YAML 1.2 (YAML 1.1 reads them as strings);
    * a key given twice in one mapping (two ``start:`` lines) is an error, not "the last one wins".
    """

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                mark = key_node.start_mark
                raise yaml.constructor.ConstructorError(
                    None, None, f"key '{key}' is given twice (line {mark.line + 1})", mark)
            seen.add(key)
        mapping: dict[Any, Any] = super().construct_mapping(node, deep=deep)
        return mapping


_SceneLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_scene(path: str | Path) -> Scene:
    """Load a scene from a YAML file.

    Raises:
        SceneError: The file is missing, is not valid YAML, or has a malformed field.
    """
    path = Path(path)
    source = str(path)
    if path.is_dir():
        raise SceneError("is a directory; give a scene YAML file (the bundled ones: nopath.scenes_dir())",
                         source=source)
    if not path.is_file():
        raise SceneError("file does not exist", source=source)
    try:
        data = yaml.load(path.read_text(encoding="utf-8"), Loader=_SceneLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise SceneError(f"is not valid YAML{where}: {getattr(exc, 'problem', exc)}", source=source) from exc
    except UnicodeDecodeError as exc:
        raise SceneError(f"is not UTF-8 text: {exc}", source=source) from exc
    try:
        return scene_from_dict(data, source=source, base=path.parent)
    except SceneError:
        raise
    except NopathError as exc:
        raise SceneError(str(exc), source=source) from exc
