"""Baselines that ``nopath bench`` runs beside the detector, on the same machine and scenes.

* :func:`brute_force`: every cell's centre is checked for collision (in batches, in
  C++, with :meth:`~nopath.model.collision.LinkwiseChecker.first_hits`), then the complete
  bitmap is labelled once. This is the exhaustive C-space construction the paper's
  Section "Preliminaries" times at 58 minutes for a 36^4 grid in MATLAB.
* :class:`AStarDetector`: Algorithm 1 with the paper's sampling (Algorithms 2-3), but
  the connectivity check of line 5 is an A* search from the start cell to the goal
  cell over the cells not known to be blocked (paper, Section "Advantages of
  Segmentation over Search-Based Methods", Fig. "astar"). On an infeasible query A*
  must expand the whole free component of the start before it can say "no path".

RRT-Connect, the fourth baseline, is :func:`nopath.planning.race.rrt_connect`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numba
import numpy as np

from nopath.proof.detector import Detector
from nopath.cspace.grid import Grid
from nopath.cspace.kernels import Neighbourhood, chebyshev, neighbour, neighbour_offsets, unravel_into
from nopath.proof.segmentation import RunSegmenter

__all__ = ["AStarDetector", "BruteForceResult", "SurfaceCount", "astar_connected", "brute_force", "separating_surface"]

log = logging.getLogger(__name__)


# -- A* ---------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _heap_push(keys, nodes, size, key, node):
    if size == keys.shape[0]:
        keys2 = np.empty(2 * size, dtype=np.int64)
        nodes2 = np.empty(2 * size, dtype=np.int64)
        keys2[:size] = keys
        nodes2[:size] = nodes
        keys, nodes = keys2, nodes2
    i = size
    keys[i] = key
    nodes[i] = node
    while i > 0:
        p = (i - 1) // 2
        if keys[p] <= keys[i]:
            break
        keys[p], keys[i] = keys[i], keys[p]
        nodes[p], nodes[i] = nodes[i], nodes[p]
        i = p
    return keys, nodes, size + 1


@numba.njit(cache=True)
def _heap_pop(keys, nodes, size):
    key, node = keys[0], nodes[0]
    size -= 1
    keys[0], nodes[0] = keys[size], nodes[size]
    i = 0
    while True:
        a = 2 * i + 1
        if a >= size:
            break
        b = a + 1
        c = b if b < size and keys[b] < keys[a] else a
        if keys[i] <= keys[c]:
            break
        keys[i], keys[c] = keys[c], keys[i]
        nodes[i], nodes[c] = nodes[c], nodes[i]
        i = c
    return key, node, size


@numba.njit(cache=True)
def _astar(free_flat, shape, wraps, offsets, start, goal):
    """A* with unit step cost over the full 3^n neighbourhood; Chebyshev distance (with
    wrap-around) is an admissible, consistent heuristic for it. Returns (found, expanded)."""
    n = shape.shape[0]
    size = free_flat.shape[0]
    nbh = Neighbourhood(shape, wraps, offsets)
    g = np.full(size, -1, dtype=np.int32)
    closed = np.zeros(size, dtype=np.bool_)
    goal_idx = np.zeros(n, dtype=np.int64)
    unravel_into(goal, shape, goal_idx)
    idx = np.zeros(n, dtype=np.int64)
    nb = np.zeros(n, dtype=np.int64)
    keys = np.empty(1024, dtype=np.int64)
    nodes = np.empty(1024, dtype=np.int64)
    heap = 0
    g[start] = 0
    unravel_into(start, shape, idx)
    keys, nodes, heap = _heap_push(keys, nodes, heap, chebyshev(idx, goal_idx, shape, wraps), start)
    expanded = 0
    while heap > 0:
        _, cur, heap = _heap_pop(keys, nodes, heap)
        if closed[cur]:
            continue
        closed[cur] = True
        expanded += 1
        if cur == goal:
            return True, expanded
        unravel_into(cur, shape, idx)
        gc = g[cur] + 1
        for o in range(offsets.shape[0]):
            flat = neighbour(nbh, idx, o)
            if flat < 0 or not free_flat[flat] or closed[flat]:
                continue
            if g[flat] < 0 or gc < g[flat]:
                g[flat] = gc
                unravel_into(flat, shape, nb)
                keys, nodes, heap = _heap_push(keys, nodes, heap, gc + chebyshev(nb, goal_idx, shape, wraps), flat)
    return False, expanded


def astar_connected(free: np.ndarray, wraps: tuple[bool, ...], start: tuple[int, ...],
                    goal: tuple[int, ...]) -> tuple[bool, int]:
    """A* search from ``start`` to ``goal`` over the ``True`` cells of ``free``.

    Moves go to any of the ``3^n - 1`` neighbours (the same connectivity as the
    segmentation), across wrap-around faces too. Memory: about 6 bytes per cell plus
    the open list.

    Returns:
        ``(found, expanded)``: whether a path exists, and how many cells were expanded.
    """
    if not (free[start] and free[goal]):
        return False, 0
    found, expanded = _astar(np.ascontiguousarray(free).reshape(-1), np.array(free.shape, dtype=np.int64),
                             np.array(wraps, dtype=np.bool_), neighbour_offsets(free.ndim),
                             int(np.ravel_multi_index(start, free.shape)),
                             int(np.ravel_multi_index(goal, free.shape)))
    return bool(found), int(expanded)


class AStarDetector(Detector):
    """Algorithm 1 with the ``paper`` strategy's sampling and an A* connectivity check.

    Construct it with ``Options(strategy="paper", ...)``; the result's
    ``segmentation_time_s`` is the time spent in A*. :attr:`expanded` counts the cells
    A* expanded over all iterations.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        if self.options.strategy != "paper":
            raise ValueError(f"AStarDetector samples like the 'paper' strategy; got strategy '{self.options.strategy}'")
        self.expanded = 0

    def connected(self, full: bool = True) -> bool:
        """A* from the start cell to the goal cell (``full`` is ignored: A* always searches the full bitmap)."""
        found, expanded = astar_connected(self.passable(), self.grid.wraps, self.start_cell, self.goal_cell)
        self.expanded += expanded
        return found


# -- brute force ------------------------------------------------------------------------------
@dataclass(frozen=True)
class BruteForceResult:
    """Outcome of :func:`brute_force`.

    Attributes:
        verdict: ``"infeasible"``, ``"feasible"`` or ``"unknown"`` (the budget ran out).
        cells: Cells in the grid.
        checks: Cells checked.
        time_s: Wall time (s), labelling included.
        check_time_s: Time in collision checks (s).
        label_time_s: Time of the one labelling of the complete bitmap (s).
        components: Free components of the complete bitmap (0 when not reached).
        projected_s: For ``unknown``: the time all cells would take at the rate seen (s).
    """

    verdict: str
    cells: int
    checks: int
    time_s: float
    check_time_s: float
    label_time_s: float
    components: int
    projected_s: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def brute_force(checker, grid: Grid, start, goal, budget: float, batch: int = 16384) -> BruteForceResult:
    """Check every cell's centre, then label the complete bitmap once.

    Args:
        checker: Link-wise collision checker of the scene.
        grid: The grid.
        start, goal: Start and goal configurations (rad / m); their cells count as free,
            as in Algorithm 1.
        budget: Time budget (s). When it runs out the verdict is ``unknown`` and
            ``projected_s`` extrapolates the check rate to every cell.
        batch: Cells per call of ``first_hits``.
    """
    t0 = time.perf_counter()
    size = grid.size
    grid.check_fits(2 + RunSegmenter.WORST_BYTES_PER_CELL, what="brute-force bitmap")
    free, done = _free_cells(checker, grid, budget, batch)
    if done < size:
        elapsed = time.perf_counter() - t0
        log.info("brute force: budget of %g s ran out after %d of %d cells", budget, done, size)
        return BruteForceResult("unknown", size, done, elapsed, elapsed, 0.0, 0, elapsed * size / done)
    t_check = time.perf_counter() - t0
    s, g = grid.cell_of(start, label="start"), grid.cell_of(goal, label="goal")
    free[s] = free[g] = True
    labels, count = RunSegmenter(grid.shape, grid.wraps).labels(free)
    verdict = "feasible" if labels[s] == labels[g] else "infeasible"
    t_end = time.perf_counter()
    return BruteForceResult(verdict, size, size, t_end - t0, t_check, t_end - t0 - t_check, count, t_end - t0)


def _free_cells(checker, grid: Grid, budget: float = float("inf"), batch: int = 16384) -> tuple[np.ndarray, int]:
    """Every cell centre checked, in batches: ``(free mask of the grid's shape, cells done)``;
    fewer than all cells are done when ``budget`` (s) runs out."""
    t0 = time.perf_counter()
    size = grid.size
    free = np.zeros(size, dtype=bool)
    done = 0
    while done < size:
        flat = np.arange(done, min(size, done + batch), dtype=np.int64)
        free[flat] = checker.first_hits(grid.centres(grid.unravel(flat))) < 0
        done += flat.size
        if time.perf_counter() - t0 > budget and done < size:
            break
    return free.reshape(grid.shape), done


@dataclass(frozen=True)
class SurfaceCount:
    """Outcome of :func:`separating_surface`.

    Attributes:
        cells: Cells in the grid.
        start_side: C-obstacle cells that touch the start's free component.
        goal_side: C-obstacle cells that touch the goal's free component.
        separated: Whether the complete bitmap separates start and goal.
        time_s: Wall time (s).
    """

    cells: int
    start_side: int
    goal_side: int
    separated: bool
    time_s: float

    @property
    def smaller(self) -> int:
        """The smaller side: the fewest blocked cells that any proof must know."""
        return min(self.start_side, self.goal_side)

    def to_dict(self) -> dict:
        return {**self.__dict__, "smaller": self.smaller}


def separating_surface(checker, grid: Grid, start, goal, batch: int = 16384) -> SurfaceCount:
    """The cells on the separating surface, by brute force (issue 7's check budget on ``wall4``).

    Every cell centre is checked; the free components are labelled (full ``3^n``
    neighbourhood, wrap-around), and the C-obstacle cells with a neighbour in the
    start's component, and those with one in the goal's, are counted. A proof that
    start and goal are separated must know the cells of one such side to be blocked.

    Args:
        checker: Link-wise collision checker of the scene.
        grid: The grid.
        start, goal: Start and goal configurations (rad / m); their cells count as free.
        batch: Cells per call of ``first_hits``.
    """
    t0 = time.perf_counter()
    grid.check_fits(4 + RunSegmenter.WORST_BYTES_PER_CELL, what="separating-surface count")
    free, _ = _free_cells(checker, grid, batch=batch)
    s, g = grid.cell_of(start, label="start"), grid.cell_of(goal, label="goal")
    free[s] = free[g] = True
    labels, _ = RunSegmenter(grid.shape, grid.wraps).labels(free)
    counts = []
    for end in (s, g):
        near = labels == labels[end]
        for axis, wraps in enumerate(grid.wraps):  # the 3^n box is a product of 1-D steps
            up, down = np.roll(near, 1, axis), np.roll(near, -1, axis)
            if not wraps:
                np.moveaxis(up, axis, 0)[0] = False
                np.moveaxis(down, axis, 0)[-1] = False
            near |= up | down
        counts.append(int(np.count_nonzero(near & ~free)))
    return SurfaceCount(grid.size, counts[0], counts[1], bool(labels[s] != labels[g]), time.perf_counter() - t0)
