"""``nopath plot``: a scene's C-space (or a 2-D slice through the start) and workspace."""

from __future__ import annotations

import argparse
from pathlib import Path

from nopath.cli.common import EXIT_DECIDED, add_grid_args, grid_from_args
from nopath.exceptions import NopathError

__all__ = ["add_arguments", "run"]


def add_arguments(pl: argparse.ArgumentParser) -> None:
    """The arguments of ``nopath plot``."""
    pl.add_argument("scene", help="scene YAML file")
    pl.add_argument("--out", required=True, help="output PNG file")
    add_grid_args(pl)
    pl.add_argument("--axes", type=int, nargs=2, default=(0, 1), metavar=("I", "J"),
                    help="active joints of the C-space slice (default 0 1)")


def run(args: argparse.Namespace) -> int:
    from nopath.plot import plot_scene
    from nopath.model.scene import load_scene

    scene = load_scene(args.scene)
    grid = grid_from_args(scene, args)
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise NopathError(f"--out must name a .png file, got '{args.out}'")
    for a in args.axes:
        if not 0 <= a < grid.ndim:
            raise NopathError(f"--axes {a} is not an active joint index; valid: 0..{grid.ndim - 1}")
    if args.axes[0] == args.axes[1]:
        raise NopathError("--axes needs two different joints")
    plot_scene(scene, grid, out, axes=tuple(args.axes))
    print(f"wrote {out}")
    return EXIT_DECIDED
