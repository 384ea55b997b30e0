"""The start and goal checks every proof and every planner runs first."""

from __future__ import annotations

import numpy as np

from nopath.cspace.grid import Grid
from nopath.exceptions import ConfigurationError
from nopath.model.collision import LinkwiseChecker

__all__ = ["check_ends"]


def check_ends(checker: LinkwiseChecker, grid: Grid, start: np.ndarray,
               goal: np.ndarray) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The cells of ``start`` and ``goal`` (rad / m, active-joint order), after checking both.

    Raises:
        ConfigurationError: Start or goal has the wrong length, is not finite, lies
            outside a joint's limits (``which``, ``joint``, ``value``, ``limits`` set), or
            is in collision (``which`` and ``collision`` set: the first colliding link
            group, paper Algorithm 3's order).
    """
    start_cell = grid.cell_of(start, label="start")
    goal_cell = grid.cell_of(goal, label="goal")
    hits = checker.first_hits(np.stack([np.asarray(start, dtype=float), np.asarray(goal, dtype=float)]))
    for label, h in (("start", hits[0]), ("goal", hits[1])):
        if h >= 0:
            pair = checker.describe(int(h))
            raise ConfigurationError(f"{label} configuration is in collision ({pair})", which=label, collision=pair)
    return start_cell, goal_cell
