"""A feasibility oracle for task-and-motion planning: many queries, one scene.

:class:`Oracle` answers ``query(start, goal, time_limit)`` with a race of
RRT-Connect against Algorithm 1 (:func:`nopath.planning.race.race`), and keeps what it learns:

* **the bitmap** — every cell whose centre was checked, or blocked by SpeedUp, keeps
  its state for later queries with the same robot, obstacles and resolution. It lives
  in the shared memory of one long-lived detector process.
* **the components** — before racing, the oracle labels the passable cells (free or
  not yet checked) of the current bitmap, once per change of the bitmap. Blocked
  cells are known to collide, so start and goal in different labels is a proof of
  infeasibility, answered without starting either planner.
* **the paths** — a path found for a start and goal (RRT-Connect's, re-checked every
  half cell) answers the same query again, reversed too, for as long as the
  obstacles do not change.
* **the proofs** — a start cell and goal cell proved separated answer any later query
  between the same two cells, either way round, without labelling the bitmap.

Changing the obstacles invalidates exactly this:

=====================  =======================================================
change                 what is forgotten
=====================  =======================================================
``add_obstacle``       cells known FREE become unknown (BLOCKED cells still collide)
``remove_obstacle``    cells known BLOCKED become unknown (FREE cells stay free)
``move_obstacle``      every cell becomes unknown (a move removes and adds)
=====================  =======================================================

and the component labels, the paths and the proofs are always forgotten. No cell is ever reused across a
change that could have altered its true state.

The paths and the proofs are kept least-recently-used first out: at most
:data:`PATH_CACHE` paths (a path and its reverse count as two) and
:data:`PROOF_CACHE` cell pairs (a pair and its reverse count as two), so a long run
holds a bounded amount of memory.

**Faults.** The bitmap is copied before each raced query. If the detector process dies
or fails during the query, the bitmap is restored from that copy (the process may
have been stopped in any state), the component labels are dropped, nothing learned
in the query is kept, and a fresh process starts for the next query. The query itself
answers with RRT-Connect's path or ``unknown`` (its ``reason`` says why), or raises the
worker's :class:`~nopath.planning.worker.WorkerError` for an exception inside it.

On robots with more than :data:`~nopath.prove.LADDER_ABOVE` active joints the
detector proves infeasibility with the quotient ladder (:mod:`nopath.quotient`): its
level bitmaps (joints 1..k) live in the detector process and serve later queries
the same way, there are no full-grid component labels, and any obstacle change
forgets every level bitmap.
"""

from __future__ import annotations

import logging
import time
from collections import OrderedDict
from collections.abc import Hashable
from typing import Generic, Sequence, TypeVar

import numpy as np

from nopath.cspace.bitmap import BLOCKED, FREE, UNKNOWN
from nopath.cspace.grid import Grid
from nopath.exceptions import NopathError
from nopath.model.obstacles import Obstacle
from nopath.model.scene import Scene
from nopath.planning.race import RaceResult, race
from nopath.planning.worker import DetectorWorker, WorkerError
from nopath.proof.detector import Options
from nopath.proof.ends import check_ends
from nopath.proof.segmentation import RunSegmenter
from nopath.verdict import Verdict

__all__ = ["CACHE", "PATH_CACHE", "PROOF_CACHE", "LRU", "Oracle"]

log = logging.getLogger(__name__)

#: The winner of a query the oracle answered from what it had learned, without planning.
CACHE = "cache"

#: Most paths the oracle keeps (each direction counts); the least recently used go first.
PATH_CACHE = 1024
#: Most proved-separated cell pairs the oracle keeps (each order counts).
PROOF_CACHE = 65536

Cell = tuple[int, ...]

K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


class LRU(Generic[K, V]):
    """A mapping of at most ``capacity`` entries; adding one more drops the least recently used.

    Args:
        capacity: Most entries kept (at least 1).
    """

    def __init__(self, capacity: int):
        if capacity < 1:
            raise ValueError(f"an LRU cache needs a capacity of at least 1, got {capacity}")
        self.capacity = capacity
        self._data: OrderedDict[K, V] = OrderedDict()

    def get(self, key: K) -> V | None:
        """The value for ``key`` (now the most recently used), or ``None``."""
        value = self._data.get(key)
        if value is not None:
            self._data.move_to_end(key)
        return value

    def __contains__(self, key: object) -> bool:
        return key in self._data

    def __setitem__(self, key: K, value: V) -> None:
        self._data[key] = value
        self._data.move_to_end(key)
        while len(self._data) > self.capacity:
            self._data.popitem(last=False)

    def __len__(self) -> int:
        return len(self._data)

    def values(self) -> list[V]:
        """The values, least recently used first (a copy: reading does not reorder them)."""
        return list(self._data.values())

    def clear(self) -> None:
        """Forget every entry."""
        self._data.clear()


class Oracle:
    """Answers feasibility queries in one scene, reusing what earlier queries learned.

    Args:
        scene: The scene (robot, obstacles, resolution); its own start and goal are not used.
        grid: The bitmap grid (default: the scene's resolution).
        options: Algorithm 1 parameters of the detector.
        cache: Keep the bitmap and component labels between queries (``False`` answers
            every query from scratch, for comparison).

    Use it as a context manager, or call :meth:`close`, to end its detector process.
    """

    def __init__(self, scene: Scene, grid: Grid | None = None, options: Options = Options(), *,
                 cache: bool = True):
        self.scene = scene
        self.grid = grid or scene.grid()
        self.options = options
        self.cache = cache
        self._checker = scene.checker()
        self._worker: DetectorWorker | None = None
        self._labels: np.ndarray | None = None
        self._labels_key: tuple[int, tuple[Cell, ...]] | None = None  # (blocked cells, blocked ends)
        self._segmenter: RunSegmenter | None = None
        self._paths: LRU[tuple[bytes, bytes], np.ndarray] = LRU(PATH_CACHE)
        # cell pairs proved separated in the current scene (either order)
        self._separated: LRU[tuple[Cell, Cell], bool] = LRU(PROOF_CACHE)
        self.queries = 0

    # -- lifecycle ----------------------------------------------------------------------------
    def _ensure_worker(self) -> DetectorWorker:
        if self._worker is None:
            self._worker = DetectorWorker(self.scene, self.grid, self.options)
        return self._worker

    def close(self) -> None:
        """End the detector process and free its shared memory."""
        if self._worker is not None:
            self._worker.close()
            self._worker = None

    def __enter__(self) -> "Oracle":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- queries ------------------------------------------------------------------------------
    @property
    def state(self) -> np.ndarray | None:
        """The shared bitmap state (``None`` before the first query)."""
        return None if self._worker is None else self._worker.state

    def _cached_separation(self, start_cell: Cell, goal_cell: Cell) -> bool:
        """Start and goal lie in different components of the current passable cells.

        The start and goal cells count as passable even where their centres collide:
        they stand for the start and goal themselves (as in Algorithm 1).
        """
        state = self.state
        if state is None:
            return False
        ends = tuple(c for c in (start_cell, goal_cell) if state[c] == BLOCKED)
        key = (int(np.count_nonzero(state == BLOCKED)), ends)
        if self._labels is None or self._labels_key != key:
            try:
                self.grid.check_fits(5, what="oracle component labels")
            except NopathError:
                return False
            if self._segmenter is None:
                self._segmenter = RunSegmenter(self.grid.shape, self.grid.wraps)
            passable = state != BLOCKED
            for c in ends:
                passable[c] = True
            self._labels, _ = self._segmenter.labels(passable)
            self._labels_key = key
        a, b = self._labels[start_cell], self._labels[goal_cell]
        return bool(a and b and a != b)

    def query(self, start: Sequence[float] | np.ndarray, goal: Sequence[float] | np.ndarray,
              time_limit: float = 10.0) -> RaceResult:
        """Is there a path from ``start`` to ``goal`` (rad / m, active-joint order)?

        Returns:
            A :class:`~nopath.planning.race.RaceResult`; ``winner`` is ``"cache"`` when the
            oracle answered from what it had learned (a checked path, a proof, the
            component labels) without planning.

        Raises:
            ConfigurationError: Start or goal is out of limits or in collision.
        """
        t0 = time.perf_counter()
        self.queries += 1
        start = np.asarray(start, dtype=float)
        goal = np.asarray(goal, dtype=float)
        sc, gc = check_ends(self._checker, self.grid, start, goal)
        if not self.cache:
            return race(self.scene, time_limit, grid=self.grid, options=self.options, start=start, goal=goal,
                        checker=self._checker)
        key = (start.tobytes(), goal.tobytes())
        cached = self._paths.get(key)
        if cached is not None:
            return RaceResult(Verdict.FEASIBLE, CACHE, time.perf_counter() - t0, cached.copy(),
                              reason="a path found earlier for this query")
        if self._separated.get((sc, gc)) or self._cached_separation(sc, gc):
            return RaceResult(Verdict.INFEASIBLE, CACHE, time.perf_counter() - t0,
                              reason="start and goal cells proved separated earlier")
        worker = self._ensure_worker()
        snapshot = None if worker.state is None else worker.state.copy()
        try:
            res = race(self.scene, time_limit, grid=self.grid, options=self.options, worker=worker,
                       start=start, goal=goal, checker=self._checker)
        except WorkerError:
            self._recover(worker, snapshot)
            raise
        if worker.failure() is not None:
            self._recover(worker, snapshot)
            return res  # RRT-Connect's path (checked every half cell) or unknown, with the reason
        if res.verdict == Verdict.FEASIBLE and res.path is not None:
            path = np.asarray(res.path, dtype=float)
            self._paths[key] = path
            self._paths[(goal.tobytes(), start.tobytes())] = path[::-1].copy()
        elif res.verdict == Verdict.INFEASIBLE:
            # the proof is about the two cells (they stand for any configurations in them)
            self._separated[(sc, gc)] = self._separated[(gc, sc)] = True
        return res

    def _recover(self, worker: DetectorWorker, snapshot: np.ndarray | None) -> None:
        """After the detector process died or failed in a query: restore the bitmap from before
        the query (the process may have stopped anywhere), drop the labels, start a fresh process."""
        log.warning("detector process failed (%s): bitmap restored, a fresh process starts", worker.failure())
        if snapshot is not None and worker.state is not None:
            worker.state[...] = snapshot
        self._labels = None
        worker.restart()

    # -- scene changes ------------------------------------------------------------------------
    def _apply(self, obstacles: tuple[Obstacle, ...], forget: tuple[int, ...]) -> None:
        self.scene = self.scene.with_obstacles(obstacles)
        self._checker = self.scene.checker()
        self._labels = None
        self._paths.clear()
        self._separated.clear()
        if self._worker is not None:
            self._worker.halt()  # nothing may write old-obstacle cells after the reset below
            state = self._worker.state  # None for a reducing worker: it forgets its levels itself
            if state is not None:
                for s in forget:
                    state[state == s] = UNKNOWN
            self._worker.set_obstacles(obstacles)

    def add_obstacle(self, obstacle: Obstacle) -> None:
        """Add an obstacle: cells known free are forgotten, blocked ones are kept."""
        if any(o.name == obstacle.name for o in self.scene.obstacles):
            raise NopathError(f"an obstacle named '{obstacle.name}' already exists; names must be unique")
        self._apply(self.scene.obstacles + (obstacle,), (FREE,))

    def remove_obstacle(self, name: str) -> None:
        """Remove an obstacle: cells known blocked are forgotten, free ones are kept."""
        self._apply(tuple(o for o in self.scene.obstacles if o.name != self._known(name)), (BLOCKED,))

    def move_obstacle(self, name: str, position: Sequence[float] | None = None,
                      rpy: Sequence[float] | None = None) -> None:
        """Move an obstacle to a new pose (m, rad): every cell is forgotten."""
        self._known(name)
        moved = tuple(o.moved(position, rpy) if o.name == name else o for o in self.scene.obstacles)
        self._apply(moved, (FREE, BLOCKED))

    def _known(self, name: str) -> str:
        names = [o.name for o in self.scene.obstacles]
        if name not in names:
            raise NopathError(f"no obstacle named '{name}'; the scene has: {', '.join(names) or 'none'}")
        return name

