"""Pictures of a scene, after the paper's Fig. 2: the C-space bitmap and the workspace.

:func:`plot_scene` writes one PNG with two panels:

* left, the C-space at the grid's resolution, every cell centre checked, free
  components in distinct colours, blocked cells dark grey, start and goal as green and
  red dots. With more than two active joints it is a 2-D slice through the start's
  cell (the other joints fixed at that cell's centre), and its components are those
  of the slice alone, not of the full C-space;
* right, the workspace: a top view for planar robots, a 3-D view (obstacles as
  translucent solids, the robot as a skeleton of joint positions) otherwise; the
  robot at the start in green and at the goal in red.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import coal
import matplotlib
from matplotlib.figure import Figure
import numpy as np
import pinocchio as pin
from matplotlib.colors import ListedColormap
from matplotlib.patches import Circle, Polygon
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial import ConvexHull

from nopath.exceptions import GridTooLargeError, NopathError
from nopath.cspace.grid import Grid
from nopath.model.obstacles import Obstacle
from nopath.proof.segmentation import component_labels

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["plot_scene", "MAX_PLOT_CHECKS", "is_planar"]

log = logging.getLogger(__name__)

#: Most collision checks one picture may take (cells of the full C-space or of the slice).
MAX_PLOT_CHECKS = 4_000_000
_BLOCKED = (0.22, 0.22, 0.25)
_OBSTACLE_COLOURS = ("#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
_START, _GOAL = "#2ca02c", "#d62728"
_BOX_FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))


def is_planar(scene: "Scene") -> bool:
    """Whether the robot lives in the ``z = 0`` plane (then the workspace is drawn from above)."""
    return scene.robot.name in ("planar_chain", "planar_body")


# -- C-space ------------------------------------------------------------------------------
def _cspace(scene: "Scene", grid: Grid, axes: tuple[int, int]) -> tuple[np.ndarray, int, tuple, tuple]:
    """Labels of the ``axes`` plane (through the start for ``n > 2``), count, start and goal cells."""
    i, j = axes
    n_checks = grid.shape[i] * grid.shape[j]
    if n_checks > MAX_PLOT_CHECKS:
        raise GridTooLargeError(
            f"plotting the C-space {'slice ' if grid.ndim > 2 else ''}of {grid.shape[i]}x{grid.shape[j]} cells "
            f"takes {n_checks:,} collision checks, more than the {MAX_PLOT_CHECKS:,} a plot may take; "
            f"use fewer cells per joint (--resolution)"
        )
    start = grid.cell_of(scene.start, label="start")
    goal = grid.cell_of(scene.goal, label="goal")
    ii, jj = np.meshgrid(np.arange(grid.shape[i]), np.arange(grid.shape[j]), indexing="ij")
    cells = np.tile(np.asarray(start, dtype=np.int64), (ii.size, 1))
    cells[:, i], cells[:, j] = ii.ravel(), jj.ravel()
    log.info("checking %d cell centres for the C-space plot", len(cells))
    free = (scene.checker().first_hits(grid.centres(cells)) < 0).reshape(ii.shape)
    labels, count = component_labels(free, (grid.wraps[i], grid.wraps[j]))
    return labels, count, (start[i], start[j]), (goal[i], goal[j])


def _unit(scene: "Scene", k: int) -> tuple[float, str]:
    return (1.0, "m") if scene.robot.joints[k].prismatic else (180.0 / np.pi, "deg")


def _components(count: int) -> str:
    return f"{count} free component{'' if count == 1 else 's'}"


def _draw_cspace(ax, scene: "Scene", grid: Grid, axes: tuple[int, int]) -> None:
    labels, count, s, g = _cspace(scene, grid, axes)
    palette = matplotlib.colormaps["tab20" if count > 10 else "Set3"]
    colours = [_BLOCKED] + [palette(k % palette.N) for k in range(count)]
    (fi, ui), (fj, uj) = _unit(scene, axes[0]), _unit(scene, axes[1])
    i, j = axes
    extent = (grid.lower[i] * fi, grid.upper[i] * fi, grid.lower[j] * fj, grid.upper[j] * fj)
    ax.imshow(labels.T, origin="lower", extent=extent, aspect="auto", interpolation="nearest",
              cmap=ListedColormap(colours), vmin=-0.5, vmax=count + 0.5)
    ci, cj = grid.centre_axes()[i], grid.centre_axes()[j]
    ax.plot(ci[s[0]] * fi, cj[s[1]] * fj, "o", color=_START, ms=9, mec="white", label="start")
    sliced = grid.ndim > 2
    ax.plot(ci[g[0]] * fi, cj[g[1]] * fj, "o", color=_GOAL, ms=9, mec=_GOAL if sliced else "white",
            mfc="none" if sliced else _GOAL, mew=2.5 if sliced else 1,
            label="goal (projected)" if sliced else "goal")
    ax.set_xlabel(f"{grid.names[i]} ({ui})")
    ax.set_ylabel(f"{grid.names[j]} ({uj})")
    dims = "x".join(str(c) for c in grid.shape)
    ls, lg = labels[s], labels[g]
    if sliced:
        ax.set_title(f"slice through the start, {grid.shape[i]}x{grid.shape[j]} of {dims} cells\n"
                     f"{_components(count)} of this slice only", fontsize=9)
    else:
        state = ("start cell blocked" if ls == 0 else "goal cell blocked" if lg == 0
                 else "start and goal connected" if ls == lg else "start and goal NOT connected")
        ax.set_title(f"C-space {dims} cells: {_components(count)}\n{state}", fontsize=9)
    ax.legend(loc="best", fontsize=7, framealpha=0.8)


# -- workspace geometry -------------------------------------------------------------------
def _box_corners(lo: np.ndarray, hi: np.ndarray, M: pin.SE3) -> np.ndarray:
    """World coordinates ``(8, 3)`` of the box ``[lo, hi]`` given in the frame ``M``."""
    c = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    return c @ M.rotation.T + M.translation


def _local_aabb(shape: coal.CollisionGeometry) -> tuple[np.ndarray, np.ndarray]:
    shape.computeLocalAABB()
    return np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)


def _outline_xy(shape: coal.CollisionGeometry, M: pin.SE3) -> np.ndarray | float:
    """A top-view polygon ``(k, 2)`` of a shape at ``M``, or a circle's radius for round ones."""
    if isinstance(shape, coal.Sphere) or (isinstance(shape, coal.Cylinder) and abs(M.rotation[2, 2]) > 0.99):
        return float(shape.radius)
    if isinstance(shape, (coal.Capsule, coal.Cylinder)):
        p0, p1 = (M.act(np.array([0.0, 0.0, z]))[:2] for z in (-shape.halfLength, shape.halfLength))
        r, d = shape.radius, p1 - p0
        a = np.arctan2(d[1], d[0])
        cap = np.linspace(-np.pi / 2, np.pi / 2, 12 if isinstance(shape, coal.Capsule) else 2)
        return np.vstack([p1 + r * np.c_[np.cos(a + cap), np.sin(a + cap)],
                          p0 + r * np.c_[np.cos(a + np.pi + cap), np.sin(a + np.pi + cap)]])
    lo, hi = (-shape.halfSide, shape.halfSide) if isinstance(shape, coal.Box) else _local_aabb(shape)
    c = _box_corners(np.asarray(lo), np.asarray(hi), M)[:, :2]
    return c[ConvexHull(c).vertices]  # the footprint, whatever the box's tilt


def _patch(ax, outline, M: pin.SE3, **kw) -> None:
    if isinstance(outline, float):
        ax.add_patch(Circle(tuple(M.translation[:2]), outline, **kw))
    else:
        ax.add_patch(Polygon(outline, closed=True, **kw))


def _robot_poses(scene: "Scene", config: np.ndarray) -> tuple[pin.Data, pin.GeometryData]:
    robot = scene.robot
    q = robot.to_q(np.asarray(config, dtype=float)[None])[:, 0]
    data, gdata = robot.model.createData(), pin.GeometryData(robot.geometry)
    pin.framesForwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, robot.geometry, gdata, q)
    return data, gdata


def _chain(scene: "Scene") -> list[int]:
    """Joint ids from the base to the deepest joint, the one the skeleton follows."""
    model = scene.robot.model
    j, out = model.njoints - 1, []
    while j > 0:
        out.append(j)
        j = model.parents[j]
    return [0] + out[::-1]


def _draw_planar(ax, scene: "Scene") -> None:
    for k, o in enumerate(scene.obstacles):
        colour = _OBSTACLE_COLOURS[k % len(_OBSTACLE_COLOURS)]
        M = o.placement()
        _patch(ax, _outline_xy(o.collision_geometry(), M), M, color=colour, alpha=0.8,
               label=o.name + (" (bounding box)" if o.shape == "mesh" else ""))
    robot = scene.robot
    for config, colour, name in ((scene.start, _START, "start"), (scene.goal, _GOAL, "goal")):
        data, gdata = _robot_poses(scene, config)
        for gi, obj in enumerate(robot.geometry.geometryObjects):
            if gi in robot.axis_markers:
                continue
            M = gdata.oMg[gi]
            _patch(ax, _outline_xy(obj.geometry, M), M, facecolor=colour, edgecolor="black",
                   alpha=0.55, lw=0.8, label=name if gi == 0 else None)
        revolute = [j for j in _chain(scene)[1:] if not robot.model.joints[j].shortname().startswith("JointModelP")]
        pts = np.array([data.oMi[j].translation[:2] for j in revolute]).reshape(-1, 2)
        ax.plot(pts[:, 0], pts[:, 1], "o", color="black", ms=3)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("workspace (top view)", fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.8)


def _solid(ax, o: Obstacle, colour: str) -> np.ndarray:
    """Draw obstacle ``o`` in 3-D; return sample points of it for the axis limits."""
    M, shape = o.placement(), o.collision_geometry()
    if o.shape in ("sphere", "cylinder", "capsule"):
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 20), np.linspace(0, np.pi, 10))
        r = o.radius
        if o.shape == "sphere":
            pts = r * np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1)
        else:
            pts = np.stack([r * np.cos(u), r * np.sin(u), o.length * (v / np.pi - 0.5)], -1)
        w = pts @ M.rotation.T + M.translation
        ax.plot_surface(w[..., 0], w[..., 1], w[..., 2], color=colour, alpha=0.35, linewidth=0)
        return w.reshape(-1, 3)
    lo, hi = (-shape.halfSide, shape.halfSide) if o.shape == "box" else _local_aabb(shape)
    c = _box_corners(np.asarray(lo), np.asarray(hi), M)
    ax.add_collection3d(Poly3DCollection([c[list(f)] for f in _BOX_FACES], facecolor=colour,
                                         edgecolor="black", linewidths=0.3, alpha=0.3))
    return c


def _draw_3d(ax, scene: "Scene") -> None:
    pts = [np.zeros((1, 3))]
    for k, o in enumerate(scene.obstacles):
        colour = _OBSTACLE_COLOURS[k % len(_OBSTACLE_COLOURS)]
        pts.append(_solid(ax, o, colour))
        ax.plot([], [], "s", color=colour, label=o.name + (" (bounding box)" if o.shape == "mesh" else ""))
    chain = _chain(scene)
    for config, colour, name in ((scene.start, _START, "start"), (scene.goal, _GOAL, "goal")):
        data, gdata = _robot_poses(scene, config)
        sk = np.array([data.oMi[j].translation for j in chain])
        gp = np.array([gdata.oMg[g].translation for g in range(len(scene.robot.geometry.geometryObjects))])
        ax.plot(sk[:, 0], sk[:, 1], sk[:, 2], "-o", color=colour, lw=2.5, ms=4, label=name)
        if len(gp):
            ax.scatter(gp[:, 0], gp[:, 1], gp[:, 2], color=colour, s=6, alpha=0.6)
        pts += [sk, gp.reshape(-1, 3)]
    allp = np.vstack(pts)
    mid, half = (allp.max(0) + allp.min(0)) / 2, max(float((allp.max(0) - allp.min(0)).max()) / 2, 1e-3)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("workspace (skeleton: joint positions; dots: link geometry origins)", fontsize=9)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)


# -- entry point ----------------------------------------------------------------------------
def plot_scene(scene: "Scene", grid: Grid, out: Path, axes: tuple[int, int] = (0, 1)) -> None:
    """Draw ``scene``'s C-space (or a slice through the start) and workspace into a PNG.

    Args:
        scene: The scene.
        grid: The grid whose cell centres are checked (the C-space panel's resolution).
        out: Output PNG file.
        axes: The two active joints (indices) the C-space panel shows.

    Raises:
        NopathError: Fewer than two active joints, or ``axes`` not two distinct joints.
        GridTooLargeError: The panel would take more than :data:`MAX_PLOT_CHECKS` checks.
        ConfigurationError: The start or goal lies outside the joint limits.
    """
    axes = (int(axes[0]), int(axes[1]))
    if grid.ndim < 2:
        raise NopathError(f"plotting needs at least 2 active joints; this scene has {grid.ndim}")
    if axes[0] == axes[1] or not all(0 <= a < grid.ndim for a in axes):
        raise NopathError(f"axes must be two different joint indices in 0..{grid.ndim - 1}, got {axes}")
    fig = Figure(figsize=(12, 5.2))  # no pyplot: the caller's backend stays as it is
    try:
        _draw_cspace(fig.add_subplot(1, 2, 1), scene, grid, axes)
        if is_planar(scene):
            _draw_planar(fig.add_subplot(1, 2, 2), scene)
        else:
            _draw_3d(fig.add_subplot(1, 2, 2, projection="3d"), scene)
        fig.suptitle(scene.name)
        fig.tight_layout()
        fig.savefig(Path(out), dpi=110)
        log.info("wrote %s", out)
    finally:
        fig.clear()
