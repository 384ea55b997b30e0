"""Obstacles: primitive shapes or meshes with a name and a pose in the world frame (m, rad).

A mesh is a file (any format assimp reads) or given inline, as vertices (m) and
triangles (vertex indices), as a MoveIt ``shape_msgs/Mesh`` carries it.

An :class:`Obstacle` checks its fields when it is built: a shape name outside
:data:`SHAPES`, a missing or negative size, a parameter that the shape does not
take, or a mesh file that does not exist raises :class:`~nopath.exceptions.ObstacleError` (a :class:`~nopath.exceptions.SceneError`) that
names the field, the value and what would be valid.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Sequence, TypeGuard, cast

import coal
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.exceptions import ObstacleError, one_line

__all__ = ["INLINE_MESH", "MAX_EXTENT", "SHAPES", "Obstacle"]

#: Shape name -> the parameters it takes (m).
SHAPES: dict[str, tuple[str, ...]] = {
    "box": ("size",),
    "sphere": ("radius",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
    "cone": ("radius", "length"),
    "mesh": ("file", "scale"),
}
#: The parameters of a mesh given inline, instead of ``file`` (``scale`` applies to them too).
INLINE_MESH = ("vertices", "triangles")

#: Largest coordinate, size or angle (m, rad) an obstacle may have: beyond it, the collision
#: library's bounding volumes lose all precision (and fail).
MAX_EXTENT = 1e6

#: What each parameter must be, for messages.
_WANT = {
    "size": f"3 non-negative edge lengths (x, y, z) in m, at most {MAX_EXTENT:g}",
    "radius": f"a non-negative radius in m, at most {MAX_EXTENT:g}",
    "length": f"a non-negative length in m (along the local z axis), at most {MAX_EXTENT:g}",
    "vertices": f"a list of at least 3 vertices, each 3 finite coordinates (x, y, z) in m, at most {MAX_EXTENT:g}",
    "triangles": "a list of at least 1 triangle, each 3 indices into vertices (counted from 0)",
    "file": "a mesh file path (any format assimp reads)",
    "scale": f"3 finite scale factors (x, y, z), at most {MAX_EXTENT:g} in size",
    "position": f"3 finite coordinates (x, y, z) in m, at most {MAX_EXTENT:g} in size",
    "rpy": f"3 finite angles (roll, pitch, yaw) in rad, at most {MAX_EXTENT:g} in size",
}
_PARAMETERS = ("size", "radius", "length", "file", "scale")
_INLINE_MAX = 10_000_000  # most vertices or triangles of an inline mesh
_UNIT_SCALE = (1.0, 1.0, 1.0)

Vec3 = tuple[float, float, float]


def _is_number(x: object) -> TypeGuard[float | np.integer[Any] | np.floating[Any]]:
    """Whether ``x`` is a real number (an int, a float or a numpy scalar; not a bool)."""
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def _triple(v: object, *, nonnegative: bool) -> Vec3 | None:
    """``v`` as three floats, or ``None`` when it is not three (non-negative) numbers of at most
    :data:`MAX_EXTENT` in size (NaN fails every comparison)."""
    if isinstance(v, (str, bytes)) or not isinstance(v, (Sequence, np.ndarray)) or len(v) != 3:
        return None
    if not all(_is_number(x) and abs(x) <= MAX_EXTENT and (x >= 0 or not nonnegative) for x in v):
        return None
    return (float(v[0]), float(v[1]), float(v[2]))


def _length(v: object) -> float | None:
    """``v`` as a float, or ``None`` when it is not a number in ``[0, MAX_EXTENT]`` (m)."""
    if not _is_number(v):
        return None
    x = float(v)
    return x if 0 <= x <= MAX_EXTENT else None


def _pose(v: Sequence[float]) -> Vec3:
    """A pose vector as a tuple of floats (:class:`Obstacle` checks that there are 3)."""
    return cast(Vec3, tuple(float(x) for x in v))


@dataclass(frozen=True)
class Obstacle:
    """One obstacle.

    Attributes:
        name: Unique name.
        shape: One of :data:`SHAPES`.
        position: Centre in the world frame (m).
        rpy: Orientation as roll, pitch, yaw (rad).
        size: Box edge lengths ``(x, y, z)`` (m).
        radius: Sphere, cylinder, capsule or cone radius (m); a cone's is the radius of its base.
        length: Cylinder, capsule or cone length along its local z axis (m). A cone is
            centred half-way up: its base lies at ``z = -length / 2``, its tip at ``+length / 2``
            (as in MoveIt, FCL and coal).
        file: Mesh file path (any format assimp reads).
        scale: Mesh scale per axis.
        vertices: An inline mesh's vertices (m, in the obstacle's frame), instead of ``file``.
        triangles: An inline mesh's triangles, 3 indices into ``vertices`` each.

    Numbers are stored as floats and vectors as tuples, whatever sequence was given.

    Raises:
        ObstacleError: An unknown shape, a parameter the shape needs that is missing or
            invalid (a size that is not 3 non-negative numbers, a negative radius...),
            a parameter the shape does not take, a pose that is not 3 finite numbers, or
            a mesh file that does not exist (:meth:`collision_geometry` reads it).
    """

    name: str
    shape: str
    position: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    size: Vec3 | None = None
    radius: float | None = None
    length: float | None = None
    file: str | None = None
    scale: Vec3 = _UNIT_SCALE
    vertices: tuple[Vec3, ...] | None = None
    triangles: tuple[tuple[int, int, int], ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ObstacleError(str(self.name), "name", f"the name must be a string, got {self.name!r}")
        if not isinstance(self.shape, str) or self.shape not in SHAPES:
            raise self._error("shape", f"unknown shape {self.shape!r}; valid: {', '.join(SHAPES)}")
        for key in ("position", "rpy"):
            self._set(key, self._vector(key, nonnegative=False))
        inline = self.shape == "mesh" and (self.vertices is not None or self.triangles is not None)
        for key in _PARAMETERS + INLINE_MESH:
            if inline and key == "file":
                if self.file is not None:
                    raise self._error(key, f"a mesh takes a file or inline vertices and triangles, not both; "
                                           f"got file {self.file!r}")
            elif inline and key in INLINE_MESH:
                self._set(key, self._inline(key))
            elif key in SHAPES[self.shape]:
                self._set(key, self._parameter(key))
            else:
                self._refuse(key)

    def _inline(self, key: str) -> Any:
        """An inline mesh's ``vertices`` (3 floats each) or ``triangles`` (3 indices each)."""
        value = getattr(self, key)
        if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)) \
                or not (3 if key == "vertices" else 1) <= len(value) <= _INLINE_MAX:
            got = f"{value!r}" if value is None or not hasattr(value, "__len__") else f"{len(value)} item(s)"
            raise self._error(key, f"a mesh needs {key}, {_WANT[key]}; got {got}")
        if key == "vertices":
            out_v = [_triple(v, nonnegative=False) for v in value]
            bad = next((i for i, v in enumerate(out_v) if v is None), None)
            if bad is not None:
                raise self._error(f"{key}[{bad}]", f"each vertex must be 3 finite coordinates (x, y, z) in m, "
                                                   f"at most {MAX_EXTENT:g} in size; got {value[bad]!r}")
            return tuple(out_v)
        n = len(self.vertices or ())
        out_t = []
        for i, t in enumerate(value):
            if isinstance(t, (str, bytes)) or not isinstance(t, (Sequence, np.ndarray)) or len(t) != 3 \
                    or not all(_is_number(k) and float(k).is_integer() and 0 <= k < n for k in t):
                raise self._error(f"{key}[{i}]", f"each triangle must be 3 whole vertex indices from 0 to {n - 1}, "
                                                 f"got {t!r}")
            out_t.append((int(t[0]), int(t[1]), int(t[2])))
        return tuple(out_t)

    def _parameter(self, key: str) -> Any:
        """The normalised value of parameter ``key``, which this shape takes."""
        if key in ("size", "scale"):
            return self._vector(key, nonnegative=key == "size")
        if key == "file":
            if not isinstance(self.file, (str, Path)) or not str(self.file):
                raise self._error(key, self._needs(key, self.file))
            path = Path(self.file)
            if not path.is_file():
                what = "is a folder" if path.is_dir() else "does not exist"
                raise self._error(key, f"mesh file '{self.file}' {what}; {_WANT[key]}")
            return str(self.file)
        value = getattr(self, key)
        out = _length(value)
        if out is None:
            raise self._error(key, self._needs(key, value))
        return out

    def _refuse(self, key: str) -> None:
        """Refuse a parameter that this shape does not take (``scale`` may stay at 1)."""
        value = getattr(self, key)
        if value is None or (key == "scale" and _triple(value, nonnegative=False) == _UNIT_SCALE):
            return
        takes = ", ".join(SHAPES[self.shape])
        if key in INLINE_MESH:
            takes += "; only a mesh takes vertices and triangles"
        raise self._error(key, f"a {self.shape} takes no {key} (it takes {takes}), got {value!r}")

    def _error(self, field: str, problem: str) -> ObstacleError:
        """The error for ``field`` of this obstacle."""
        return ObstacleError(self.name, field, problem)

    def _set(self, key: str, value: Any) -> None:
        """Store the normalised ``value`` of field ``key``."""
        object.__setattr__(self, key, value)  # normalising a frozen dataclass's own field

    def _vector(self, key: str, *, nonnegative: bool) -> Vec3:
        """Field ``key`` as 3 floats; it must be 3 finite (``nonnegative``: non-negative) numbers."""
        value = getattr(self, key)
        out = _triple(value, nonnegative=nonnegative)
        if out is None:
            raise self._error(key, self._needs(key, value))
        return out

    def _needs(self, key: str, value: object) -> str:
        """What field ``key`` must be, and the ``value`` it got."""
        if key in _PARAMETERS + INLINE_MESH:
            return f"a {self.shape} needs {key}, {_WANT[key]}; got {value!r}"
        return f"{key} must be {_WANT[key]}, got {value!r}"

    def placement(self) -> pin.SE3:
        """World pose of the obstacle (translation in m)."""
        rot = pin.rpy.rpyToMatrix(*self.rpy)
        return pin.SE3(rot, np.asarray(self.position, dtype=float))

    def collision_geometry(self) -> coal.CollisionGeometry:
        """The coal geometry, centred at the obstacle's local origin (m).

        Raises:
            ObstacleError: A mesh file that assimp cannot read (field ``file``; the
                message says what failed, in one line).
        """
        if self.shape == "box":
            assert self.size is not None  # __post_init__
            return coal.Box(*self.size)
        if self.shape == "sphere":
            return coal.Sphere(self.radius)
        if self.shape in ("cylinder", "capsule", "cone"):
            kind = {"cylinder": coal.Cylinder, "capsule": coal.Capsule, "cone": coal.Cone}[self.shape]
            return kind(self.radius, self.length)
        scale: npt.NDArray[np.float64] = np.asarray(self.scale, dtype=float)
        if self.vertices is not None:
            assert self.triangles is not None  # __post_init__
            mesh = coal.BVHModelOBBRSS()
            mesh.beginModel(len(self.triangles), len(self.vertices))
            mesh.addVertices(np.asarray(self.vertices, dtype=float) * scale)
            mesh.addTriangles(np.asarray(self.triangles, dtype=np.int64))
            mesh.endModel()
            return mesh
        try:
            return coal.MeshLoader().load(str(Path(str(self.file))), scale)
        except (ValueError, RuntimeError) as exc:  # assimp could not read it
            raise self._error("file", f"could not load mesh file '{self.file}': {one_line(exc)}") from None

    def geometry_object(self) -> pin.GeometryObject:
        """A Pinocchio geometry object fixed to the world (joint 0)."""
        return pin.GeometryObject(f"obstacle:{self.name}", 0, 0, self.placement(), self.collision_geometry())

    def moved(self, position: Sequence[float] | None = None, rpy: Sequence[float] | None = None) -> Obstacle:
        """A copy at a new pose: ``position`` (m) and ``rpy`` (rad); ``None`` keeps the current one."""
        return replace(
            self,
            position=self.position if position is None else _pose(position),
            rpy=self.rpy if rpy is None else _pose(rpy),
        )
