"""What the subcommands share: exit codes, grid arguments, the progress line."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from typing import TYPE_CHECKING

from nopath.verdict import Result

if TYPE_CHECKING:
    from nopath.cspace.grid import Grid
    from nopath.model.scene import Scene
    from nopath.proof.detector import Options
    from nopath.quotient import LevelReport

__all__ = ["EXIT_BAD_INPUT", "EXIT_DECIDED", "EXIT_UNKNOWN", "Progress", "add_grid_args", "detector_bytes_per_cell",
           "PRIME_MAX_NDIM", "grid_from_args", "load_kernels", "proof_grid"]

#: 0 a verdict (infeasible or feasible), 2 bad input, 3 unknown (time ran out).
EXIT_DECIDED, EXIT_BAD_INPUT, EXIT_UNKNOWN = 0, 2, 3


class Progress:
    """One status line on stderr, rewritten in place on a terminal."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self._last = 0.0

    def __call__(self, res: Result) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not self.tty and now - self._last < 1.0:
            return
        self._last = now
        line = (f"iteration {res.iterations}: {res.collision_checks:,} checks, "
                f"{res.time_s:.2f} s (segmentation {res.segmentation_time_s:.2f} s)")
        sys.stderr.write(("\r" + line + "\033[K") if self.tty else line + "\n")
        sys.stderr.flush()

    def level(self, report: LevelReport) -> None:
        """One line per quotient-ladder level (:class:`nopath.quotient.LevelReport`)."""
        if not self.enabled:
            return
        dims = "x".join(map(str, report.grid.shape))
        sys.stderr.write(("\r\033[K" if self.tty else "") + f"level k = {report.k} ({dims} cells): "
                         f"{report.verdict} in {report.time_s:.2f} s, {report.checks:,} checks\n")
        sys.stderr.flush()

    def close(self) -> None:
        """End the status line (a newline on a terminal)."""
        if self.enabled and self.tty:
            sys.stderr.write("\n")


def _resolution(value: str) -> int | str:
    if value == "auto":
        return value
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of cells per joint or 'auto', got '{value}'") from None


def add_grid_args(p: argparse.ArgumentParser) -> None:
    """``--resolution N|auto`` or ``--step DEG`` (revolute cell width in deg)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--resolution", type=_resolution, metavar="N|auto",
                   help="cells per active joint (overrides the scene), or 'auto': the grid from delta* "
                        "(Algorithm 4) with a safety factor of 0.9")
    g.add_argument("--step", type=float, metavar="DEG", help="cell width of revolute joints in degrees")


def detector_bytes_per_cell(strategy: str = "default") -> int:
    """Memory per cell (bytes) that the detector with ``strategy`` checks before it starts:
    the state array, one passable mask and the strategy's structures (as
    :class:`nopath.proof.detector.Detector` does)."""
    from nopath.cspace.bitmap import Bitmap
    from nopath.proof.strategies import strategy_class

    return Bitmap.BYTES_PER_CELL + 1 + strategy_class(strategy).BYTES_PER_CELL


def grid_from_args(scene: Scene, args: argparse.Namespace, check_memory: bool = True) -> Grid:
    """The grid the command line asks for; ``--resolution auto`` runs Algorithm 4 (paper) first,
    with cells per joint so that the step is at most 0.9 delta* (rad; :func:`nopath.resolution.auto_cells`).

    With ``check_memory`` the grid must leave room for the detector's structures
    (:func:`detector_bytes_per_cell` of ``args.strategy``), checked here so that the
    message names the scene file and the option; ``check_memory=False`` for the quotient
    ladder, which checks each level's grid itself, and for ``nopath plot``, which has a
    limit of its own.

    Raises:
        SceneError: An invalid ``--resolution`` or ``--step``.
        GridTooLargeError: With ``check_memory``, the grid does not fit in memory.
    """
    if args.resolution == "auto":
        from nopath.resolution import DeltaOptions, auto_cells, delta_star

        report = delta_star(scene, "algorithm4", DeltaOptions(seed=getattr(args, "seed", 0)))
        grid = scene.grid(auto_cells(scene, report))
        what = (f"{scene.source}: the bitmap at a step of {report.safety:g} x delta* = "
                f"{report.safety * report.delta_deg:.2f} deg (--resolution auto)")
        logging.getLogger("nopath").info("--resolution auto: delta* = %.2f deg -> %s cells", report.delta_deg,
                                         "x".join(map(str, grid.shape)))
    else:
        grid = scene.grid(args.resolution, args.step)
        given = (f"--resolution {args.resolution}" if args.resolution is not None
                 else f"--step {args.step:g}" if args.step is not None else "its field 'resolution'")
        what = f"{scene.source}: the C-space bitmap at {given}"
    if check_memory:
        grid.check_fits(detector_bytes_per_cell(getattr(args, "strategy", "default")), what=what)
    return grid


def proof_grid(scene: Scene, args: argparse.Namespace, options: Options, *, ladder: bool,
               max_k: int | None = None) -> Grid:
    """The grid of ``--resolution`` / ``--step``, refused (exit 2) before any work when its first
    bitmap cannot be allocated: the full grid (named by its option), or with the quotient
    ``ladder`` its first level that can block a cell (:func:`nopath.levels.check_memory`)."""
    from nopath.levels import check_memory

    grid = grid_from_args(scene, args, check_memory=not ladder)
    check_memory(scene.robot, scene.obstacles, grid, options, ladder=ladder, max_k=max_k)
    return grid


#: Kernels for bitmaps of up to this many joints are loaded during start-up (6- and 7-D
#: ones load on first use: priming them takes seconds, and such levels are large anyway).
PRIME_MAX_NDIM = 5


def load_kernels(grid: Grid) -> None:
    """Load the detector's compiled numba kernels for ``grid``'s rank and its prefixes
    (:func:`nopath.planning.priming.prime`, about 1 s) before the budget starts: they are
    code, like the imports, and would otherwise load during the first iteration."""
    from nopath.planning.priming import prime

    n = min(grid.ndim, PRIME_MAX_NDIM)
    prime(ndims=(n,), cells=(8 if grid.cells[-1] % 8 == 0 else 6,))
