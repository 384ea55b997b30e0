"""Bundled scenes for ``nopath bench``, as bundled or with thinner or thicker obstacles.

A scene is named by a *spec* ``(name, obstacle volume factor)``: ``("s3", 1.0)`` is S3
as bundled (:func:`nopath.model.scenes.bundled_scene`), ``("s3", 2.4)`` is S3 with every
obstacle 2.4 times its volume (the paper's Fig. ``fig:dis``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Iterable, Union

import numpy as np

from nopath.bench.child import BenchError
from nopath.exceptions import SceneError
from nopath.model.scenes import bundled_scene, scenes_dir

if TYPE_CHECKING:
    from nopath.model.obstacles import Obstacle
    from nopath.model.scene import Scene

__all__ = ["TORUS", "Cells", "is_bundled", "load_variant", "obstacle_volume", "scaled_obstacles"]

#: The two-link torus: the tiny mode's one scene, and the scene every warm-up runs on.
TORUS = "two_link_torus"

#: Cells per joint of a trial's grid: one count for every joint, one per joint, or
#: ``None`` for the scene's own resolution.
Cells = Union[int, tuple[int, ...], list[int], None]


def is_bundled(name: str) -> bool:
    """Whether ``name`` is a bundled scene (issue 7's stress scenes may be left out)."""
    return (scenes_dir() / f"{name}.yaml").is_file()


def obstacle_volume(ob: Obstacle) -> float:
    """Volume of an obstacle (m^3); meshes count their bounding box."""
    if ob.shape == "box":
        return float(np.prod(ob.size))
    if ob.shape == "sphere":
        return 4.0 / 3.0 * np.pi * ob.radius ** 3
    if ob.shape == "cylinder":
        return np.pi * ob.radius ** 2 * ob.length
    if ob.shape == "capsule":
        return np.pi * ob.radius ** 2 * ob.length + 4.0 / 3.0 * np.pi * ob.radius ** 3
    geom = ob.collision_geometry()
    geom.computeLocalAABB()
    box = geom.aabb_local
    return float(np.prod(np.asarray(box.max_) - np.asarray(box.min_)))


def _scaled_capsule(ob: Obstacle, factor: float) -> Obstacle:
    """A capsule whose radius makes its volume exactly ``factor`` times its own (bisection)."""
    target = factor * obstacle_volume(ob)
    lo, hi = 0.0, ob.radius * max(2.0, factor)
    for _ in range(60):  # volume grows monotonically with the radius
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if obstacle_volume(replace(ob, radius=mid)) < target else (lo, mid)
    return replace(ob, radius=0.5 * (lo + hi))


def _scaled(ob: Obstacle, factor: float) -> Obstacle:
    """One obstacle scaled to ``factor`` times its volume (see :func:`scaled_obstacles`)."""
    if ob.shape == "box":
        size = np.asarray(ob.size, dtype=float)
        keep = int(np.argmax(size))
        new = np.where(np.arange(3) == keep, size, size * np.sqrt(factor))
        return replace(ob, size=tuple(float(v) for v in new))
    if ob.shape == "sphere":
        return replace(ob, radius=ob.radius * factor ** (1.0 / 3.0))
    if ob.shape == "cylinder":
        return replace(ob, radius=ob.radius * np.sqrt(factor))
    if ob.shape == "capsule":
        return _scaled_capsule(ob, factor)
    s = factor ** (1.0 / 3.0)
    return replace(ob, scale=tuple(float(v) * s for v in ob.scale))


def scaled_obstacles(obstacles: Iterable[Obstacle], factor: float) -> tuple[Obstacle, ...]:
    """The obstacles thinned or thickened so that each one's volume is ``factor`` times its own.

    Each obstacle keeps its centre and pose. A box keeps its longest edge and scales its
    two shorter edges by ``sqrt(factor)`` (the bars of S3's frame get thicker or
    thinner, not longer); cylinders scale their radius by ``sqrt(factor)``, spheres by
    ``factor^(1/3)``; a mesh scales uniformly by ``factor^(1/3)``. A capsule scales its
    radius so that its volume is exactly ``factor`` times its own.

    Raises:
        BenchError: ``factor`` is not positive.
    """
    if not factor > 0:
        raise BenchError(f"obstacle volume factor must be positive, got {factor!r}")
    return tuple(_scaled(ob, factor) for ob in obstacles)


def load_variant(spec: tuple[str, float]) -> Scene:
    """A bundled scene by ``(name, obstacle volume factor)``; factor 1 is the scene as bundled.

    Raises:
        BenchError: No bundled scene has that name.
    """
    from nopath.model.scene import load_scene

    name, factor = spec
    try:
        path = bundled_scene(name)
    except SceneError as exc:
        raise BenchError(str(exc)) from None
    scene = load_scene(path)
    if factor != 1.0:
        scene = scene.with_obstacles(scaled_obstacles(scene.obstacles, factor))
    return scene
