"""``nopath resolution``: delta* (paper, Algorithm 4 and eq. delta_star) and the grid it implies."""

from __future__ import annotations

import argparse

from nopath.resolution.delta import add_arguments as _add_arguments
from nopath.resolution.delta import run as _run

__all__ = ["add_arguments", "run"]


def add_arguments(r: argparse.ArgumentParser) -> None:
    """The arguments of ``nopath resolution``."""
    _add_arguments(r)


def run(args: argparse.Namespace) -> int:
    """Run ``nopath resolution``; returns the exit code."""
    return _run(args)
