"""Load the detector's numba kernels into a process before it times anything.

numba's kernels are compiled once and cached on disk, but each new process still
loads them on first use, one signature (array rank) at a time: about 0.2 s. :func:`prime`
runs Algorithm 1 on tiny synthetic problems (both strategies, with and without
wrap-around, the prefix sweep and the main loop), so that every kernel a problem of
those sizes uses is loaded. The detector's fork server primes itself this way
(:mod:`nopath.planning.worker_preload`), and so does the benchmark harness before a timed trial.

The synthetic problems use a pure-numpy stand-in for the collision checker: the fork
server must not start OpenMP (Pinocchio's parallel checks), because a fork after
OpenMP has started can hang. Nothing here is used for any answer.
"""

from __future__ import annotations

import logging
from typing import Sequence, cast

import numpy as np
import numpy.typing as npt

from nopath.cspace.bitmap import BLOCKED, FREE
from nopath.model.collision import CheckGroup, LinkwiseChecker
from nopath.proof.detector import STRATEGIES, Detector, Options
from nopath.cspace.grid import Grid
from nopath.proof.segmentation import RunSegmenter

__all__ = ["prime"]

log = logging.getLogger(__name__)


class _DiscChecker:
    """Collision stand-in: joint 0 blocked within 0.6 rad of 0 (a prefix box: the two middle
    cells of a 6-cell grid), all joints near a diagonal."""

    def __init__(self, n: int):
        self.groups = [CheckGroup("link1", (0,), "obstacle", ()),
                       CheckGroup("tool", tuple(range(n)), "obstacle", ())]
        self.checks = 0

    def first_hits(self, configs: npt.ArrayLike, groups: Sequence[int] = (0, 1)) -> np.ndarray:
        q = np.atleast_2d(np.asarray(configs, dtype=float))
        self.checks += len(q)
        hits = np.full(len(q), -1, dtype=np.int64)
        for g in sorted(groups, reverse=True):  # the first group hit wins
            hits[np.abs(q.sum(axis=1) - 1.0) < 0.4 if g == 1 else np.abs(q[:, 0]) < 0.6] = g
        return hits

    def first_hits_cells(self, grid: Grid, cells: np.ndarray, groups: Sequence[int] | None = None) -> np.ndarray:
        return self.first_hits(grid.centres(cells), (0, 1) if groups is None else groups)

    def in_collision(self, configs: npt.ArrayLike) -> np.ndarray:
        return self.first_hits(configs) >= 0

    def describe(self, group: int) -> str:
        return self.groups[group].label


def prime(ndims: Sequence[int] = (2, 3, 4, 5), cells: tuple[int, ...] = (6, 8)) -> None:
    """Run the default and paper strategies on synthetic problems of each size in ``ndims``
    (a problem of ``n`` joints also loads the kernels of its first-``k``-joints bitmaps).

    Args:
        ndims: Joint counts.
        cells: Cells of the last joint (the others get 6): a multiple of 8 takes the
            segmentation's 64-bit word path (another kernel signature), any other count
            the byte path.
    """
    for n in ndims:
        _prime_segmentation(n)
        for m in cells:
            for wraps in (True, False):
                grid = Grid(tuple(f"j{i}" for i in range(n)), (-np.pi,) * n, (np.pi,) * n, (6,) * (n - 1) + (m,),
                            (wraps,) * n)
                start = np.full(n, -2.0)
                for goal in (np.full(n, 2.0), np.full(n, -2.5)):  # separated by the diagonal band; same side
                    for strategy in STRATEGIES:
                        try:
                            # cast: the stand-in has every member of LinkwiseChecker that Detector uses
                            checker = cast(LinkwiseChecker, _DiscChecker(n))
                            Detector(checker, grid, start, goal, Options(seed=0, timeout=5.0, strategy=strategy)).run()
                        except Exception as exc:  # noqa: BLE001 - priming must never break the fork server
                            log.warning("kernel priming (%d joints, %d cells, %s) failed: %s", n, m, strategy, exc)


def _prime_segmentation(n: int) -> None:
    """The connectivity kernels on random bitmaps of 1 to ``n`` dimensions: both line
    paths (bytes, 64-bit words), the bidirectional search and the union-find."""
    rng = np.random.default_rng(0)
    for d in range(1, n + 1):
        for m in (15, 16):
            shape = (6,) * (d - 1) + (m,)
            for wraps in (True, False):
                seg = RunSegmenter(shape, (wraps,) * d)
                free = rng.random(shape) < 0.7
                start, goal = (0,) * d, tuple(s - 1 for s in shape)
                free[start] = free[goal] = True
                state = np.where(free, FREE, BLOCKED).astype(np.uint8)
                for budget in (0.0, RunSegmenter.SEARCH_BUDGET):
                    seg.SEARCH_BUDGET = budget  # 0: straight to the union-find
                    seg.connected(free, start, goal)
                    seg.connected_state(state, start, goal)
                seg.labels(free)
