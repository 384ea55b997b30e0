"""Load the detector's numba kernels into the fork server, so every worker starts warm.

The detector worker (:mod:`nopath.worker`) forks from a fork server. numba's kernels
are compiled once and cached on disk, but each new process still loads them on
first use, one signature (array rank) at a time: about 0.2 s that every race would
pay again. The fork server imports this module (``set_forkserver_preload``), which
runs Algorithm 1 on tiny synthetic problems of 2 to 5 joints; workers forked later
inherit the loaded kernels.

The synthetic problems use a pure-numpy stand-in for the collision checker: the fork
server must not start OpenMP (Pinocchio's parallel checks), because a fork after
OpenMP has started can hang. Nothing here is used for any answer.
"""

from __future__ import annotations

import logging

import numpy as np

from .collision import CheckGroup
from .detector import Detector, Options
from .grid import Grid

__all__ = ["prime"]

log = logging.getLogger(__name__)


class _DiscChecker:
    """Collision stand-in: joint 0 blocked near 0 rad (a prefix box), all joints near a diagonal."""

    def __init__(self, n: int):
        self.groups = [CheckGroup("link1", (0,), "obstacle", ()),
                       CheckGroup("tool", tuple(range(n)), "obstacle", ())]
        self.checks = 0

    def first_hits(self, configs: np.ndarray) -> np.ndarray:
        q = np.atleast_2d(np.asarray(configs, dtype=float))
        self.checks += len(q)
        hits = np.full(len(q), -1, dtype=np.int64)
        hits[np.abs(q.sum(axis=1) - 1.0) < 0.4] = 1
        hits[np.abs(q[:, 0]) < 0.3] = 0
        return hits

    def first_hits_cells(self, grid: Grid, cells: np.ndarray) -> np.ndarray:
        return self.first_hits(grid.centres(cells))

    def in_collision(self, configs: np.ndarray) -> np.ndarray:
        return self.first_hits(configs) >= 0

    def describe(self, group: int) -> str:
        return self.groups[group].label


def prime(ndims=(2, 3, 4, 5), cells: int = 6) -> None:
    """Run the default and paper strategies on synthetic problems of each size in ``ndims``."""
    for n in ndims:
        for wraps in (True, False):
            grid = Grid(tuple(f"j{i}" for i in range(n)), (-np.pi,) * n, (np.pi,) * n, (cells,) * n, (wraps,) * n)
            start = np.full(n, -2.0)
            for goal in (np.full(n, 2.0), np.full(n, -2.5)):  # separated by the diagonal band; same side
                for strategy in ("default", "paper"):
                    try:
                        Detector(_DiscChecker(n), grid, start, goal, Options(seed=0, timeout=5.0,
                                                                            strategy=strategy)).run()
                    except Exception as exc:  # noqa: BLE001 - priming must never break the fork server
                        log.debug("kernel priming (%d joints, %s) failed: %s", n, strategy, exc)


prime()
