"""``nopath plot``: a scene's C-space (a 2-D slice through the start, or a line of cells
for one active joint) and workspace."""

from __future__ import annotations

import argparse
from pathlib import Path

from nopath.cli.common import EXIT_DECIDED, add_grid_args, grid_from_args
from nopath.exceptions import NopathError

__all__ = ["add_arguments", "check_axes", "check_out", "run"]


def add_arguments(pl: argparse.ArgumentParser) -> None:
    """The arguments of ``nopath plot``."""
    pl.add_argument("scene", help="scene YAML file")
    pl.add_argument("--out", required=True, help="output PNG file")
    add_grid_args(pl)
    pl.add_argument("--axes", type=int, nargs=2, default=None, metavar=("I", "J"),
                    help="active joints of the C-space slice (default 0 1; a scene with one active "
                         "joint is drawn as a line of cells and takes no --axes)")


def check_axes(axes: list[int] | None, ndim: int) -> tuple[int, ...] | None:
    """``--axes`` as :func:`nopath.plot.plot_scene` takes it (``None``: its default).

    Raises:
        NopathError: ``--axes`` names a joint that is not active, the same joint twice,
            or is given for a scene with one active joint.
    """
    if axes is None:
        return None
    if ndim == 1:
        raise NopathError("--axes picks two active joints, but this scene has 1 active joint; "
                          "its C-space is drawn as a line of cells without --axes")
    for a in axes:
        if not 0 <= a < ndim:
            raise NopathError(f"--axes {a} is not an active joint index; valid: 0..{ndim - 1}")
    if axes[0] == axes[1]:
        raise NopathError("--axes needs two different joints")
    return tuple(axes)


def check_out(path: str) -> Path:
    """``--out`` as a path, after checking that it names a ``.png`` file in an existing folder.

    Raises:
        NopathError: Not a ``.png`` name, its folder does not exist or is not a folder, or
            the path is an existing folder.
    """
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise NopathError(f"--out must name a .png file, got '{path}'")
    if out.is_dir():
        raise NopathError(f"--out '{path}' is a folder; give a .png file name")
    folder = out.parent
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise NopathError(f"--out '{path}': folder '{folder}' {what}; give a .png file in an existing folder")
    return out


def run(args: argparse.Namespace) -> int:
    """Write the picture; print the file's name on stdout."""
    from nopath.model.scene import load_scene
    from nopath.plot import plot_scene

    out = check_out(args.out)
    scene = load_scene(args.scene)
    grid = grid_from_args(scene, args, check_memory=False)  # the plot's own limit is far smaller
    plot_scene(scene, grid, out, axes=check_axes(args.axes, grid.ndim))
    print(f"wrote {out}")  # the command's output, as `nopath check` prints its verdict
    return EXIT_DECIDED
