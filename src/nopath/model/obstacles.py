"""Obstacles: primitive shapes or meshes with a name and a pose in the world frame (m, rad)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

__all__ = ["Obstacle", "SHAPES"]

#: Shape name -> the parameters it takes (m).
SHAPES: dict[str, tuple[str, ...]] = {
    "box": ("size",),
    "sphere": ("radius",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
    "mesh": ("file", "scale"),
}


@dataclass(frozen=True)
class Obstacle:
    """One obstacle.

    Attributes:
        name: Unique name.
        shape: One of :data:`SHAPES`.
        size: Box edge lengths ``(x, y, z)`` (m).
        radius: Sphere, cylinder or capsule radius (m).
        length: Cylinder or capsule length along its local z axis (m).
        file: Mesh file path (any format assimp reads).
        scale: Mesh scale per axis.
        position: Centre in the world frame (m).
        rpy: Orientation as roll, pitch, yaw (rad).
    """

    name: str
    shape: str
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float, float] | None = None
    radius: float | None = None
    length: float | None = None
    file: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def placement(self) -> pin.SE3:
        """World pose of the obstacle."""
        rot = pin.rpy.rpyToMatrix(*self.rpy)
        return pin.SE3(rot, np.asarray(self.position, dtype=float))

    def collision_geometry(self) -> coal.CollisionGeometry:
        """The coal geometry, centred at the obstacle's local origin."""
        if self.shape == "box":
            return coal.Box(*self.size)
        if self.shape == "sphere":
            return coal.Sphere(self.radius)
        if self.shape == "cylinder":
            return coal.Cylinder(self.radius, self.length)
        if self.shape == "capsule":
            return coal.Capsule(self.radius, self.length)
        if self.shape == "mesh":
            loader = coal.MeshLoader()
            return loader.load(str(Path(self.file)), np.asarray(self.scale, dtype=float))
        raise ValueError(f"unknown obstacle shape '{self.shape}'")

    def geometry_object(self) -> pin.GeometryObject:
        """A Pinocchio geometry object fixed to the world (joint 0)."""
        return pin.GeometryObject(f"obstacle:{self.name}", 0, 0, self.placement(), self.collision_geometry())

    def moved(self, position=None, rpy=None) -> "Obstacle":
        """A copy at a new pose (m, rad)."""
        from dataclasses import replace

        return replace(
            self,
            position=self.position if position is None else tuple(float(v) for v in position),
            rpy=self.rpy if rpy is None else tuple(float(v) for v in rpy),
        )
