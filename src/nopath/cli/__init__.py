"""The ``nopath`` command line: ``check``, ``solve``, ``plot``, ``resolution`` and ``bench``.

One module per subcommand, each with ``add_arguments(parser)`` and ``run(args) ->
exit code``. The library logs; only this package (and the harness) prints.

Exit codes: 0 a verdict was reached (infeasible or feasible), 3 unknown (time ran
out, or the grid is too coarse), 2 bad input.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from nopath.cli.common import EXIT_BAD_INPUT
from nopath.exceptions import NopathError

__all__ = ["main"]

#: Subcommand -> (module with ``add_arguments`` and ``run``, help line).
COMMANDS = {
    "check": ("nopath.cli.check", "run the infeasibility detector (paper, Algorithm 1) on a scene"),
    "solve": ("nopath.cli.solve", "race RRT-Connect against the detector (paper, Algorithm 6)"),
    "plot": ("nopath.cli.plot", "draw a scene: C-space (or a 2-D slice through the start) and workspace"),
    "resolution": ("nopath.cli.resolution", "delta* (paper, Algorithm 4 and eq. delta_star) and the grid it implies"),
    "bench": ("nopath.bench", "benchmark harness: tables side by side with the paper"),
}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="nopath", description="Prove that a motion plan does not exist, or find one.")
    p.add_argument("-v", "--verbose", action="store_true", help="log what the library does")
    sub = p.add_subparsers(dest="command", required=True)
    for name, (module, help_line) in COMMANDS.items():
        importlib.import_module(module).add_arguments(sub.add_parser(name, help=help_line))
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``nopath`` console script."""
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        code: int = importlib.import_module(COMMANDS[args.command][0]).run(args)
        return code
    except NopathError as exc:
        print(f"nopath: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("nopath: interrupted", file=sys.stderr)
        return 130
