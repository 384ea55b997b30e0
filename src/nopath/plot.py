"""Pictures of a scene, after the paper's Fig. 2: the C-space bitmap and the workspace.

:func:`plot_scene` writes one PNG with two panels:

* left, the C-space at the grid's resolution, every cell centre checked, free
  components in distinct colours, blocked cells dark grey, start and goal as green and
  red dots. With more than two active joints it is a 2-D slice through the start's
  cell (the other joints fixed at that cell's centre), and its components are those
  of the slice alone, not of the full C-space. With one active joint it is a line of
  cells;
* right, the workspace: a top view for planar robots, a 3-D view (obstacles as
  translucent solids, the robot as a skeleton of joint positions) otherwise; the
  robot at the start in green and at the goal in red.

:func:`cspace_slice` returns the data of the left panel (which cells are free, their
components) and :func:`scene_figure` the figure itself, so that both can be checked.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import coal
import matplotlib
import numpy as np
import numpy.typing as npt
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon
from mpl_toolkits.mplot3d import Axes3D  # also registers the 3d projection
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial import ConvexHull

from nopath.cspace.grid import Grid
from nopath.exceptions import ConfigurationError, GridTooLargeError, NopathError
from nopath.model.obstacles import Obstacle
from nopath.model.robot import FloatArray
from nopath.proof.segmentation import component_labels

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["BLOCKED_COLOUR", "MAX_PLOT_CHECKS", "CSpaceSlice", "cspace_slice", "is_planar", "plot_scene",
           "plot_axes", "scene_figure"]

log = logging.getLogger(__name__)

#: Most collision checks one picture may take (cells of the full C-space or of the slice).
MAX_PLOT_CHECKS = 4_000_000
#: Colour (RGB) of blocked cells in the C-space panel.
BLOCKED_COLOUR = (0.22, 0.22, 0.25)
_OBSTACLE_COLOURS = ("#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
_START, _GOAL = "#2ca02c", "#d62728"
_BOX_FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))


def is_planar(scene: Scene) -> bool:
    """Whether the robot lives in the ``z = 0`` plane (then the workspace is drawn from above)."""
    return scene.robot.name in ("planar_chain", "planar_body")


def plot_axes(grid: Grid, axes: Sequence[int] | None = None) -> tuple[int, ...]:
    """The active joints (indices) the C-space panel shows: ``axes``, checked, or the default.

    The default is ``(0, 1)``, or ``(0,)`` for a robot with one active joint.

    Raises:
        NopathError: ``axes`` is not two different joint indices (or ``(0,)`` for one joint).
    """
    if axes is None:
        return (0, 1) if grid.ndim >= 2 else (0,)
    out = tuple(int(a) for a in axes)
    if grid.ndim == 1:
        if out != (0,):
            raise NopathError(f"this scene has 1 active joint, whose C-space is drawn as a line; "
                              f"axes must be (0,) or None, got {out}")
        return out
    if len(out) != 2 or out[0] == out[1] or not all(0 <= a < grid.ndim for a in out):
        raise NopathError(f"axes must be two different joint indices in 0..{grid.ndim - 1}, got {out}")
    return out


# -- C-space ------------------------------------------------------------------------------
@dataclass(frozen=True)
class CSpaceSlice:
    """What the C-space panel draws.

    Attributes:
        axes: The active joints shown (indices into the grid's joints), one or two.
        free: Whether each cell centre is collision-free, a bool array over the shown
            axes: ``free[a, b]`` is cell ``a`` of ``axes[0]`` and cell ``b`` of ``axes[1]``.
            With more joints than axes, the others are fixed at the start cell.
        labels: Free component of each cell (``0`` blocked, ``1..count`` free), of the
            slice alone, with wrap-around; same shape as ``free``.
        count: Number of free components.
        start: The start's cell on the shown axes.
        goal: The goal's cell on the shown axes (projected when the grid has more joints).
        sliced: Whether the grid has more joints than the panel shows.
    """

    axes: tuple[int, ...]
    free: npt.NDArray[np.bool_]
    labels: npt.NDArray[np.int64]
    count: int
    start: tuple[int, ...]
    goal: tuple[int, ...]
    sliced: bool

    def image(self) -> npt.NDArray[np.int64]:
        """The labels as drawn: rows are the second axis (bottom row first), columns the first;
        one row for a single axis."""
        return self.labels[None, :] if self.labels.ndim == 1 else self.labels.T

    def state(self) -> str:
        """Whether start and goal are blocked, connected or not, within the slice."""
        ls, lg = self.labels[self.start], self.labels[self.goal]
        return ("start cell blocked" if ls == 0 else "goal cell blocked" if lg == 0
                else "start and goal connected" if ls == lg else "start and goal NOT connected")


def cspace_slice(scene: Scene, grid: Grid, axes: Sequence[int] | None = None) -> CSpaceSlice:
    """Check the cell centres of the ``axes`` plane (through the start's cell for more joints)
    and label its free components.

    Args:
        scene: The scene.
        grid: The grid whose cell centres are checked.
        axes: One or two active joints (indices); default as :func:`plot_axes`.

    Raises:
        NopathError: Invalid ``axes``.
        GridTooLargeError: The slice has more than :data:`MAX_PLOT_CHECKS` cells.
        ConfigurationError: The start or goal lies outside the joint limits.
    """
    shown = plot_axes(grid, axes)
    shape = tuple(grid.shape[a] for a in shown)
    n_checks = int(np.prod(shape))
    if n_checks > MAX_PLOT_CHECKS:
        raise GridTooLargeError(
            f"{scene.source}: plotting the C-space {'slice ' if grid.ndim > len(shown) else ''}of {'x'.join(map(str, shape))} cells "
            f"takes {n_checks:,} collision checks, more than the {MAX_PLOT_CHECKS:,} a plot may take; "
            f"use fewer cells per joint (--resolution)"
        )
    try:
        start = grid.cell_of(scene.start, label="start")
        goal = grid.cell_of(scene.goal, label="goal")
    except ConfigurationError as exc:
        raise exc.in_file(scene.source) from None
    index = np.meshgrid(*(np.arange(n) for n in shape), indexing="ij")
    cells = np.tile(np.asarray(start, dtype=np.int64), (index[0].size, 1))
    for a, idx in zip(shown, index):
        cells[:, a] = idx.ravel()
    log.info("checking %d cell centres for the C-space plot", len(cells))
    free = (scene.checker().first_hits(grid.centres(cells)) < 0).reshape(shape)
    labels, count = component_labels(free, tuple(grid.wraps[a] for a in shown))
    return CSpaceSlice(shown, free, np.asarray(labels, dtype=np.int64), int(count),
                       tuple(start[a] for a in shown), tuple(goal[a] for a in shown), grid.ndim > len(shown))


def _unit(scene: Scene, k: int) -> tuple[float, str]:
    """Display factor and unit of active joint ``k``: m, or deg for a revolute joint (rad)."""
    return (1.0, "m") if scene.robot.joints[k].prismatic else (180.0 / np.pi, "deg")


def _components(count: int) -> str:
    """The count in words: ``"3 free components"``."""
    return f"{count} free component{'' if count == 1 else 's'}"


def _colours(count: int) -> list[Any]:
    """Colour of each label: blocked, then one per free component."""
    palette = matplotlib.colormaps["tab20" if count > 10 else "Set3"]
    return [BLOCKED_COLOUR] + [palette(k % palette.N) for k in range(count)]


def _draw_cspace(ax: Axes, scene: Scene, grid: Grid, cs: CSpaceSlice) -> None:
    """The C-space panel: the labels of ``cs`` as an image, start and goal as dots."""
    units = [_unit(scene, a) for a in cs.axes]
    ranges = [(grid.lower[a] * f, grid.upper[a] * f) for a, (f, _) in zip(cs.axes, units)]
    extent = (*ranges[0], *(ranges[1] if len(ranges) == 2 else (0.0, 1.0)))
    ax.imshow(cs.image(), origin="lower", extent=extent, aspect="auto", interpolation="nearest",
              cmap=ListedColormap(_colours(cs.count)), vmin=-0.5, vmax=cs.count + 0.5)
    centres = grid.centre_axes()

    def at(cell: tuple[int, ...]) -> tuple[float, float]:
        """Where a cell's centre is drawn (deg or m; a line of cells is drawn at height 0.5)."""
        xy = [centres[a][c] * f for a, c, (f, _) in zip(cs.axes, cell, units)]
        return (xy[0], xy[1] if len(xy) == 2 else 0.5)

    ax.plot(*at(cs.start), "o", color=_START, ms=9, mec="white", label="start")
    sliced = cs.sliced
    ax.plot(*at(cs.goal), "o", color=_GOAL, ms=9, mec=_GOAL if sliced else "white",
            mfc="none" if sliced else _GOAL, mew=2.5 if sliced else 1,
            label="goal (projected)" if sliced else "goal")
    ax.set_xlabel(f"{grid.names[cs.axes[0]]} ({units[0][1]})")
    if len(cs.axes) == 2:
        ax.set_ylabel(f"{grid.names[cs.axes[1]]} ({units[1][1]})")
    else:
        ax.set_yticks([])
    ax.set_title(_cspace_title(grid, cs), fontsize=9)
    ax.legend(loc="best", fontsize=7, framealpha=0.8)


def _cspace_title(grid: Grid, cs: CSpaceSlice) -> str:
    """The C-space panel's title: the grid, the components, and whether start and goal connect."""
    dims = "x".join(str(c) for c in grid.shape)
    if cs.sliced:
        shown = "x".join(str(grid.shape[a]) for a in cs.axes)
        return f"slice through the start, {shown} of {dims} cells\n{_components(cs.count)} of this slice only"
    return f"C-space {dims} cells: {_components(cs.count)}\n{cs.state()}"


# -- workspace geometry -------------------------------------------------------------------
def _box_corners(lo: FloatArray, hi: FloatArray, M: pin.SE3) -> FloatArray:
    """World coordinates ``(8, 3)`` (m) of the box ``[lo, hi]`` given in the frame ``M``."""
    c = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    return np.asarray(c @ M.rotation.T + M.translation, dtype=float)


def _local_aabb(shape: coal.CollisionGeometry) -> tuple[FloatArray, FloatArray]:
    """Corners (m) of a shape's bounding box in its own frame."""
    shape.computeLocalAABB()
    return np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)


def _outline_xy(shape: coal.CollisionGeometry, M: pin.SE3) -> FloatArray | float:
    """A top-view polygon ``(k, 2)`` (m) of a shape at ``M``, or a circle's radius (m) for round ones."""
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
    footprint: FloatArray = c[ConvexHull(c).vertices]  # whatever the box's tilt
    return footprint


def _patch(ax: Axes, outline: FloatArray | float, M: pin.SE3, **kw: Any) -> None:
    """Draw an outline of :func:`_outline_xy` (a circle about ``M``'s origin, or a polygon)."""
    if isinstance(outline, float):
        ax.add_patch(Circle(tuple(M.translation[:2]), outline, **kw))
    else:
        ax.add_patch(Polygon(outline, closed=True, **kw))


def _robot_poses(scene: Scene, config: FloatArray) -> tuple[pin.Data, pin.GeometryData]:
    """Joint and geometry placements of the robot at ``config`` (rad / m)."""
    robot = scene.robot
    q = robot.to_q(np.asarray(config, dtype=float)[None])[:, 0]
    data, gdata = robot.model.createData(), pin.GeometryData(robot.geometry)
    pin.framesForwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, robot.geometry, gdata, q)
    return data, gdata


def _chain(scene: Scene) -> list[int]:
    """Joint ids from the base to the deepest joint, the one the skeleton follows."""
    model = scene.robot.model
    j, out = int(model.njoints) - 1, []
    while j > 0:
        out.append(j)
        j = int(model.parents[j])
    return [0] + out[::-1]


def _draw_planar(ax: Axes, scene: Scene) -> None:
    """The workspace from above: obstacles, and the robot at the start and at the goal."""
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


def _solid(ax: Axes3D, o: Obstacle, colour: str) -> FloatArray:
    """Draw obstacle ``o`` in 3-D; return sample points (m) of it for the axis limits."""
    M, shape = o.placement(), o.collision_geometry()
    if o.shape in ("sphere", "cylinder", "capsule"):
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 20), np.linspace(0, np.pi, 10))
        r = float(o.radius or 0.0)
        if o.shape == "sphere":
            pts = r * np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1)
        else:
            pts = np.stack([r * np.cos(u), r * np.sin(u), float(o.length or 0.0) * (v / np.pi - 0.5)], -1)
        w: FloatArray = pts @ M.rotation.T + M.translation
        ax.plot_surface(w[..., 0], w[..., 1], w[..., 2], color=colour, alpha=0.35, linewidth=0)
        return w.reshape(-1, 3)
    lo, hi = (-shape.halfSide, shape.halfSide) if o.shape == "box" else _local_aabb(shape)
    c = _box_corners(np.asarray(lo), np.asarray(hi), M)
    ax.add_collection3d(Poly3DCollection([c[list(f)] for f in _BOX_FACES], facecolor=colour,
                                         edgecolor="black", linewidths=0.3, alpha=0.3))
    return c


def _draw_3d(ax: Axes3D, scene: Scene) -> None:
    """The workspace in 3-D: obstacles, and the robot's skeleton at the start and at the goal."""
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
def scene_figure(scene: Scene, grid: Grid, axes: Sequence[int] | None = None) -> Figure:
    """The picture of :func:`plot_scene` as a matplotlib figure (no pyplot: the caller's backend
    stays as it is). Its first axes hold the C-space panel, whose image is
    :meth:`CSpaceSlice.image` of :func:`cspace_slice`.

    Raises:
        As :func:`plot_scene`.
    """
    cs = cspace_slice(scene, grid, axes)
    fig = Figure(figsize=(12, 5.2))
    _draw_cspace(fig.add_subplot(1, 2, 1), scene, grid, cs)
    if is_planar(scene):
        _draw_planar(fig.add_subplot(1, 2, 2), scene)
    else:
        _draw_3d(fig.add_subplot(1, 2, 2, projection="3d"), scene)
    fig.suptitle(scene.name)
    fig.tight_layout()
    return fig


def plot_scene(scene: Scene, grid: Grid, out: str | Path, axes: Sequence[int] | None = None) -> None:
    """Draw ``scene``'s C-space (or a slice through the start) and workspace into a PNG.

    Args:
        scene: The scene.
        grid: The grid whose cell centres are checked (the C-space panel's resolution).
        out: Output PNG file.
        axes: The two active joints (indices) the C-space panel shows; default ``(0, 1)``,
            or ``(0,)`` (a line of cells) for a robot with one active joint.

    Raises:
        NopathError: ``axes`` not two distinct joints (see :func:`plot_axes`).
        GridTooLargeError: The panel would take more than :data:`MAX_PLOT_CHECKS` checks.
        ConfigurationError: The start or goal lies outside the joint limits.
        NopathError: ``out`` cannot be written (no such folder, no permission).
    """
    fig = scene_figure(scene, grid, axes)
    try:
        fig.savefig(Path(out), dpi=110)
        log.info("wrote %s", out)
    except OSError as exc:
        raise NopathError(f"could not write the picture to '{out}': {exc.strerror or exc}") from exc
    finally:
        fig.clear()
