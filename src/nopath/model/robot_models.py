"""Builders for the robots a scene can name.

* :func:`example_robot` — any robot of the ``example-robot-data`` package (kinova, ur5,
  panda, ...), with its SRDF applied to the self-collision pairs.
* :func:`urdf_robot` — any URDF file (optionally with an SRDF); its ``package://`` mesh URIs
  are looked for in the URDF's folder and its parents (:func:`package_search_dirs`).
* :func:`planar_chain` — a planar serial arm with revolute joints about z.
* :func:`planar_body` — a planar rigid body that translates and rotates (x, y, theta).

Planar robots live in the world's ``z = 0`` plane; their links are extruded along z
(``height`` m), so 2-D obstacles are boxes or cylinders that cross that plane.
"""

from __future__ import annotations

import importlib.metadata
import logging
import math
import os
import sys
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Sequence
from xml.etree import ElementTree

import coal
import numpy as np
import pinocchio as pin

from nopath.exceptions import RobotError, one_line
from nopath.model.robot import Robot, build_joints

__all__ = [
    "EXAMPLE_ROBOTS",
    "LinkSpec",
    "example_robot",
    "example_robot_data_dir",
    "package_search_dirs",
    "planar_body",
    "planar_chain",
    "resolve_uri",
    "urdf_robot",
]

log = logging.getLogger(__name__)

#: Robot name -> (URDF, SRDF) relative to example-robot-data's ``robots/`` folder.
EXAMPLE_ROBOTS: dict[str, tuple[str, str]] = {
    "kinova": ("kinova_description/robots/kinova.urdf", "kinova_description/srdf/kinova.srdf"),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "ur_description/srdf/ur5.srdf"),
    "ur5_limited": (
        "ur_description/urdf/ur5_joint_limited_robot.urdf",
        "ur_description/srdf/ur5_joint_limited_robot.srdf",
    ),
    "panda": ("panda_description/urdf/panda.urdf", "panda_description/srdf/panda.srdf"),
}


@lru_cache(maxsize=1)
def example_robot_data_dir() -> Path:
    """The ``robots/`` folder of the installed ``example-robot-data`` distribution."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise RobotError(
            "the 'example-robot-data' package is not installed; run `pip install example-robot-data`"
        ) from exc
    for f in dist.files or ():
        parts = Path(str(f)).parts
        if "example-robot-data" in parts and "robots" in parts:
            i = parts.index("example-robot-data")
            if i + 1 < len(parts) and parts[i + 1] == "robots":
                return Path(str(dist.locate_file(Path(*parts[: i + 2]))))
    raise RobotError("could not find the robots/ folder inside the installed example-robot-data")


def package_search_dirs(robot_folder: str | Path, extra: Sequence[str | Path] = ()) -> list[Path]:
    """Where ``package://NAME/...`` URIs of a robot are looked for: ``extra`` first, then the
    robot's folder (the one holding its URDF) and each of its parents.

    ``package://NAME/rest`` is ``DIR/NAME/rest`` for the first such ``DIR`` where it exists, so a
    package named after the robot's folder, or any folder above it, resolves as ROS would
    find it in a workspace, and ``package://meshes/...`` beside the URDF resolves too.
    """
    folder = Path(os.path.abspath(robot_folder))  # "a/../b" -> "b": lexical parents must be real ones
    return [Path(p) for p in extra] + [folder, *folder.parents]


def resolve_uri(uri: str, search: Sequence[Path]) -> Path | None:
    """The file a mesh URI names: ``package://NAME/rest`` (looked for as ``DIR/NAME/rest`` in each
    folder of ``search``, first found wins), ``file:///abs/path``, or a plain path (returned as
    it is). ``None`` when a ``package://`` URI is found in none of the folders."""
    if uri.startswith("file://"):
        return Path(uri[len("file://"):])
    if not uri.startswith("package://"):
        return Path(uri)
    rest = uri[len("package://"):].lstrip("/")
    for folder in search:
        candidate = Path(folder) / rest
        if candidate.is_file():
            return candidate
    return None


def _self_pairs_from_model(geom: pin.GeometryModel) -> list[tuple[int, int]]:
    """The collision pairs of ``geom`` as ``(first, second)`` geometry indices."""
    return [(int(p.first), int(p.second)) for p in geom.collisionPairs]


def _finish(
    name: str,
    model: pin.Model,
    geom: pin.GeometryModel,
    self_pairs: list[tuple[int, int]],
    active: list[str] | None,
    locked: dict[str, float],
    bounds: dict[str, tuple[float, float]],
    axis_markers: frozenset[int] = frozenset(),
) -> Robot:
    """The :class:`Robot`, keeping only the self-collision pairs that some active joint moves."""
    joints, q = build_joints(model, active, locked, bounds, source=name)
    robot = Robot(name, model, geom, joints, q, [], axis_markers)
    # A pair whose relative pose no active joint changes collides everywhere or nowhere.
    robot.self_pairs = [(a, b) for a, b in self_pairs if robot.pair_axes(a, b)]
    return robot


def _urdf_models(urdf: Path, srdf: Path | None, package_dirs: Sequence[Path]) -> tuple[pin.Model, pin.GeometryModel]:
    """Kinematic and collision models of a URDF, with every collision pair except those the
    SRDF disables and those between adjacent bodies."""
    links = _xml_meshes(urdf)
    with _NativeStderr() as report:
        try:
            model = pin.buildModelFromUrdf(str(urdf))
        except (RuntimeError, ValueError) as exc:
            report.keep = False
            detail = _parser_report(report.text())
            raise RobotError(f"could not load URDF '{urdf}': {one_line(exc)}{detail}") from None
    try:
        geom = pin.buildGeomFromUrdf(
            model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(p) for p in package_dirs]
        )
    except (RuntimeError, ValueError) as exc:
        text = one_line(exc)
        culprit = next((f"link '{link}', mesh '{mesh}': " for link, mesh in links
                        if Path(mesh).name and Path(mesh).name in text), "")
        raise RobotError(f"could not load the collision geometry of URDF '{urdf}': {culprit}{text}") from None
    geom.addAllCollisionPairs()
    if srdf is not None:
        _xml_meshes(srdf)
        try:
            pin.removeCollisionPairs(model, geom, str(srdf))
        except (RuntimeError, ValueError) as exc:
            raise RobotError(f"could not apply SRDF '{srdf}': {one_line(exc)}") from None
    _remove_adjacent_pairs(model, geom)
    return model, geom


class _NativeStderr:
    """Collects what C++ code writes to file descriptor 2 (the URDF parser prints its
    errors there, several lines each) so that the error can say it in one line.

    On leaving, the text goes on to the real stderr unless :attr:`keep` was set to False
    (it is then part of an error message).
    """

    def __init__(self) -> None:
        self.keep = True
        self._file = tempfile.TemporaryFile()
        self._saved = -1

    def __enter__(self) -> _NativeStderr:
        sys.stderr.flush()
        self._saved = os.dup(2)
        os.dup2(self._file.fileno(), 2)
        return self

    def text(self) -> str:
        """What was written so far."""
        self._file.flush()
        self._file.seek(0)
        return self._file.read().decode("utf-8", "replace")

    def __exit__(self, *exc: object) -> None:
        sys.stderr.flush()
        os.dup2(self._saved, 2)
        os.close(self._saved)
        captured = self.text()
        self._file.close()
        if self.keep and captured:
            sys.stderr.write(captured)


def _parser_report(text: str) -> str:
    """The URDF parser's own error lines (without its source locations), as ``" (...)"``."""
    lines = [ln.strip().removeprefix("Error:").strip() for ln in text.splitlines()]
    lines = [ln for ln in lines if ln and not ln.startswith("at line ")]
    return f" ({'; '.join(lines)})" if lines else ""


def _xml_meshes(path: Path) -> list[tuple[str, str]]:
    """``(link, mesh file name)`` of every collision mesh in a URDF, after checking that the
    file is well-formed XML (Python's parser says where it is not, on one line; the URDF
    parser would print a report of its own on stderr)."""
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as exc:
        raise RobotError(f"'{path}' is not well-formed XML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"could not read '{path}': {exc}") from None
    return [(str(link.get("name")), str(mesh.get("filename")))
            for link in root.iter("link") for mesh in link.iterfind("collision/geometry/mesh")]


def _remove_adjacent_pairs(model: pin.Model, geom: pin.GeometryModel) -> None:
    """Drop pairs on one body or on a parent and a child body: they touch at their joint."""
    keep = []
    for p in geom.collisionPairs:
        ja = geom.geometryObjects[p.first].parentJoint
        jb = geom.geometryObjects[p.second].parentJoint
        if ja == jb or model.parents[ja] == jb or model.parents[jb] == ja:
            continue
        keep.append((p.first, p.second))
    geom.removeAllCollisionPairs()
    for a, b in keep:
        geom.addCollisionPair(pin.CollisionPair(a, b))


def example_robot(
    name: str,
    *,
    active: list[str] | None = None,
    locked: dict[str, float] | None = None,
    bounds: dict[str, tuple[float, float]] | None = None,
) -> Robot:
    """A robot of ``example-robot-data`` by name (see :data:`EXAMPLE_ROBOTS`).

    ``active``, ``locked`` (rad / m) and ``bounds`` (rad / m) are as in
    :func:`~nopath.model.robot.build_joints`.
    """
    if name not in EXAMPLE_ROBOTS:
        raise RobotError(f"unknown robot '{name}'; choose one of: {', '.join(sorted(EXAMPLE_ROBOTS))}")
    robots = example_robot_data_dir()
    urdf, srdf = (robots / p for p in EXAMPLE_ROBOTS[name])
    model, geom = _urdf_models(urdf, srdf, [robots.parents[1], robots.parent])
    return _finish(name, model, geom, _self_pairs_from_model(geom), active, locked or {}, bounds or {})


def urdf_robot(
    urdf: str | Path,
    *,
    srdf: str | Path | None = None,
    package_dirs: Sequence[str | Path] = (),
    active: list[str] | None = None,
    locked: dict[str, float] | None = None,
    bounds: dict[str, tuple[float, float]] | None = None,
) -> Robot:
    """A robot from a URDF file; an SRDF, if given, disables self-collision pairs.

    ``package://`` mesh URIs are looked for in ``package_dirs``, then in the URDF's folder
    and each of its parents (:func:`package_search_dirs`).
    """
    urdf = Path(urdf)
    if not urdf.is_file():
        raise RobotError(f"URDF file '{urdf}' does not exist")
    if srdf is not None and not Path(srdf).is_file():
        raise RobotError(f"SRDF file '{srdf}' does not exist")
    dirs = package_search_dirs(urdf.parent, package_dirs)
    model, geom = _urdf_models(urdf, Path(srdf) if srdf else None, dirs)
    return _finish(urdf.stem, model, geom, _self_pairs_from_model(geom), active, locked or {}, bounds or {})


@dataclass(frozen=True)
class LinkSpec:
    """One link of a planar chain.

    Attributes:
        length: Distance from this link's joint to the next joint (m).
        width: Link width in the plane (m); a capsule's diameter.
        shape: ``"box"`` or ``"capsule"``.
    """

    length: float
    width: float
    shape: str = "box"


def _link_geometry(link: LinkSpec, height: float) -> tuple[coal.CollisionGeometry, pin.SE3]:
    """A link's shape, extruded ``height`` m along z, and its pose in the joint frame."""
    if link.shape == "box":
        return coal.Box(link.length, link.width, height), pin.SE3(np.eye(3), np.array([link.length / 2, 0, 0]))
    if link.shape == "capsule":
        # coal's capsule lies along its local z axis: turn it onto x.
        rot = pin.rpy.rpyToMatrix(0.0, math.pi / 2, 0.0)
        return coal.Capsule(link.width / 2, link.length), pin.SE3(rot, np.array([link.length / 2, 0, 0]))
    raise RobotError(f"unknown link shape '{link.shape}'; use 'box' or 'capsule'")


def planar_chain(
    links: Sequence[LinkSpec],
    *,
    base: tuple[float, float] = (0.0, 0.0),
    base_angle: float = 0.0,
    height: float = 0.1,
    self_collision: bool = False,
    bounds: dict[str, tuple[float, float]] | None = None,
    locked: dict[str, float] | None = None,
    active: list[str] | None = None,
    name: str = "planar_chain",
) -> Robot:
    """A planar serial arm: joint ``i`` (named ``joint{i}``) turns link ``i`` about z.

    Joints have no limits (they wrap over ``[-pi, pi)``) unless ``bounds`` gives them.
    Adjacent links always overlap at their shared joint and are never checked against
    each other; with ``self_collision`` every other pair of links is.

    Args:
        links: Link lengths and widths (m), from the base outwards.
        base: Position of the first joint in the plane (m).
        base_angle: Rotation of the base about z (rad).
        height: Extrusion of the links along z (m).
    """
    model = pin.Model()
    geom = pin.GeometryModel()
    parent = 0
    placement = pin.SE3(pin.rpy.rpyToMatrix(0, 0, base_angle), np.array([base[0], base[1], 0.0]))
    for i, link in enumerate(links, start=1):
        if not (link.length > 0 and link.width > 0):
            raise RobotError(f"link {i}: length and width must be positive, got {link.length}, {link.width}")
        jid = model.addJoint(parent, pin.JointModelRUBZ(), placement, f"joint{i}")
        model.appendBodyToJoint(jid, pin.Inertia.Identity(), pin.SE3.Identity())
        shape, local = _link_geometry(link, height)
        geom.addGeometryObject(pin.GeometryObject(f"link{i}", jid, local, shape))
        parent = jid
        placement = pin.SE3(np.eye(3), np.array([link.length, 0.0, 0.0]))
    pairs = []
    if self_collision:
        pairs = [(a, b) for a in range(len(links)) for b in range(a + 2, len(links))]
    return _finish(name, model, geom, pairs, active, locked or {}, bounds or {})


def planar_body(
    length: float,
    width: float,
    *,
    bounds: dict[str, tuple[float, float]],
    height: float = 0.1,
    name: str = "planar_body",
) -> Robot:
    """A rectangle that translates (joints ``x``, ``y``, m) and rotates about its centre (``theta``, rad).

    ``x`` and ``y`` need bounds; ``theta`` wraps. A small sphere at the rotation axis,
    attached before the ``theta`` joint, carries the paper's rotation-axis rule: when
    it is inside an obstacle, every ``theta`` at that ``(x, y)`` collides.
    """
    if not (length > 0 and width > 0):
        raise RobotError(f"planar body: length and width must be positive, got {length}, {width}")
    for axis in ("x", "y"):
        if axis not in bounds:
            raise RobotError(f"planar body: joint '{axis}' needs bounds ([lower, upper] in m)")
    model = pin.Model()
    geom = pin.GeometryModel()
    jx = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x")
    model.appendBodyToJoint(jx, pin.Inertia.Identity(), pin.SE3.Identity())
    jy = model.addJoint(jx, pin.JointModelPY(), pin.SE3.Identity(), "y")
    model.appendBodyToJoint(jy, pin.Inertia.Identity(), pin.SE3.Identity())
    jt = model.addJoint(jy, pin.JointModelRUBZ(), pin.SE3.Identity(), "theta")
    model.appendBodyToJoint(jt, pin.Inertia.Identity(), pin.SE3.Identity())
    geom.addGeometryObject(pin.GeometryObject("body", jt, pin.SE3.Identity(), coal.Box(length, width, height)))
    marker_radius = 1e-3 * min(length, width)
    marker = geom.addGeometryObject(
        pin.GeometryObject("rotation_axis", jy, pin.SE3.Identity(), coal.Sphere(marker_radius))
    )
    return _finish(name, model, geom, [], ["x", "y", "theta"], {}, bounds, frozenset({marker}))
