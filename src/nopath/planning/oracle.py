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

**Certified answers** (issue 12, item 6). With ``certify`` (an oracle option, or per
query), an answer also says whether it holds in the continuous C-space, as a
:class:`CertifiedAnswer` (``certified``, ``certify_reason``, ``finest_cell_width``,
``distance_queries``, ``clearance_bound_m``, as in :class:`~nopath.verdict.Result`):

* ``infeasible``: certified on the bitmap the proof ended with
  (:func:`~nopath.certify.verdict.certify_verdict`): the shared full-grid bitmap, which
  holds every cell the proof blocked (cells are only added until the obstacles change);
  with the quotient ladder, whose level bitmaps live in the detector process, or
  without the cache, this process proves the query again with its own level bitmaps
  (kept between queries) and certifies the level that proved it;
* ``feasible``: the path passes the segment test, and the answer's path is the
  certified waypoints (the path with the test's bisection points);
* the certification shares the query's ``time_limit`` (what the race left of it).

A cached answer keeps its certificate: a certified path or proof is answered as
certified again (a proof's certificate at clearance ``c`` answers any clearance
``>= c``). A cached answer that was not certified is certified when a query asks for it,
and reported ``certified`` only when that succeeds. An answer that could not be
certified is not remembered as such: a later query tries again.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections import OrderedDict
from collections.abc import Hashable
from dataclasses import dataclass
from typing import Any, Generic, Sequence, TypeVar

import numpy as np

from nopath.certify.distance import PairDistances
from nopath.certify.verdict import Certification, certify_verdict
from nopath.cspace.bitmap import BLOCKED, FREE, UNKNOWN
from nopath.cspace.grid import Grid
from nopath.exceptions import NopathError, OptionsError
from nopath.model.obstacles import Obstacle
from nopath.model.scene import Scene
from nopath.planning.ompl_planner import check_clearance, prove_certified
from nopath.planning.race import RaceResult, race
from nopath.planning.worker import DetectorWorker, WorkerError
from nopath.proof.detector import Options
from nopath.proof.ends import check_ends
from nopath.proof.segmentation import RunSegmenter
from nopath.prove import uses_ladder
from nopath.verdict import Result, Verdict

__all__ = ["CACHE", "PATH_CACHE", "PROOF_CACHE", "LRU", "CertifiedAnswer", "Oracle"]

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


@dataclass
class CertifiedAnswer(RaceResult):
    """An oracle answer to a query that asked for certification (see the module docstring).

    Attributes:
        certified: The verdict holds in the continuous C-space (``False``: it was not
            certified, which says nothing against the verdict).
        certify_reason: What was certified, or why not.
        finest_cell_width: Widths (rad / m) of the finest cells a certified ``infeasible``
            used, or a certified path's largest joint steps.
        distance_queries: Pair distances measured for this answer (0 for a certificate
            answered from the cache).
        clearance_bound_m: The clearance (m) a certified ``infeasible`` is about, when one
            was asked (``None``: collision).
    """

    certified: bool = False
    certify_reason: str = ""
    finest_cell_width: tuple[float, ...] = ()
    distance_queries: int = 0
    clearance_bound_m: float | None = None

    @classmethod
    def of(cls, res: RaceResult, cert: Certification, *, cached: bool = False) -> "CertifiedAnswer":
        """``res`` with ``cert``; a certified path replaces ``res.path`` (``cached``: no queries counted)."""
        base = {f.name: getattr(res, f.name) for f in dataclasses.fields(RaceResult)}
        if cert.certified and cert.path is not None:
            base["path"] = cert.path.copy()
        return cls(**base, certified=cert.certified, certify_reason=cert.reason,
                   finest_cell_width=cert.finest_width, distance_queries=0 if cached else cert.distance_queries,
                   clearance_bound_m=cert.clearance_m if cert.certified and cert.clearance_m > 0 else None)

    def to_dict(self) -> dict[str, Any]:
        """:meth:`RaceResult.to_dict <nopath.planning.race.RaceResult.to_dict>` with the certification's fields."""
        out = super().to_dict()
        out.update(certified=self.certified, certify_reason=self.certify_reason,
                   finest_cell_width=list(self.finest_cell_width), distance_queries=self.distance_queries,
                   clearance_bound_m=self.clearance_bound_m)
        return out


@dataclass(frozen=True)
class _KnownPath:
    """A path the oracle found (re-checked every half cell), certified or not."""

    path: np.ndarray
    certification: Certification | None = None


@dataclass(frozen=True)
class _KnownProof:
    """A start/goal cell pair proved separated; ``certification``: its certificate, if one was made."""

    certification: Certification | None = None


def _answers(cert: Certification, clearance: float) -> bool:
    """Whether a kept certificate answers a request for ``clearance`` (m): "no path keeps
    ``c``" implies "no path keeps ``e``" for every ``e >= c``."""
    return cert.certified and cert.clearance_m <= clearance


class Oracle:
    """Answers feasibility queries in one scene, reusing what earlier queries learned.

    Args:
        scene: The scene (robot, obstacles, resolution); its own start and goal are not used.
        grid: The bitmap grid (default: the scene's resolution).
        options: Algorithm 1 parameters of the detector.
        cache: Keep the bitmap and component labels between queries (``False`` answers
            every query from scratch, for comparison).
        certify: Certify every answer for the continuous C-space (see the module
            docstring); :meth:`query` can override it per query.
        clearance: With ``certify``: the default clearance ``EPS`` (m) of an
            ``infeasible`` certificate ("no path keeps ``EPS``"; 0: collision).
        reduce: Prove with the quotient ladder (``True``) or on the full grid (``False``);
            default: the ladder on robots with more than :data:`~nopath.prove.LADDER_ABOVE`
            active joints (:func:`~nopath.prove.uses_ladder`). Without ``cache`` each race
            starts its own detector by the default rule, and only the certification's own
            proof follows ``reduce``.

    Raises:
        OptionsError: ``clearance`` is not a finite distance >= 0.

    Use it as a context manager, or call :meth:`close`, to end its detector process.
    """

    def __init__(self, scene: Scene, grid: Grid | None = None, options: Options = Options(), *,
                 cache: bool = True, certify: bool = False, clearance: float = 0.0, reduce: bool | None = None):
        self.scene = scene
        self.grid = grid or scene.grid()
        self.options = options
        self.cache = cache
        self.reduce = uses_ladder(self.grid.ndim, reduce)
        self.certify = bool(certify)
        self.clearance = check_clearance(clearance)
        self._checker = scene.checker()
        self._worker: DetectorWorker | None = None
        self._labels: np.ndarray | None = None
        self._labels_key: tuple[int, tuple[Cell, ...]] | None = None  # (blocked cells, blocked ends)
        self._segmenter: RunSegmenter | None = None
        self._paths: LRU[tuple[bytes, bytes], _KnownPath] = LRU(PATH_CACHE)
        # cell pairs proved separated in the current scene (either order)
        self._separated: LRU[tuple[Cell, Cell], _KnownProof] = LRU(PROOF_CACHE)
        # for certification: pair distances of the current scene, and this process's ladder levels
        self._distances: PairDistances | None = None
        self._levels: dict[int, np.ndarray] = {}
        self.queries = 0

    # -- lifecycle ----------------------------------------------------------------------------
    def _ensure_worker(self) -> DetectorWorker:
        if self._worker is None:
            self._worker = DetectorWorker(self.scene, self.grid, self.options, reduce=self.reduce)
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
              time_limit: float = 10.0, *, certify: bool | None = None,
              clearance: float | None = None) -> RaceResult:
        """Is there a path from ``start`` to ``goal`` (rad / m, active-joint order)?

        Args:
            start, goal: The query (rad / m).
            time_limit: Budget of the query (s), the certification included.
            certify: Certify the answer (default: the oracle's ``certify``).
            clearance: The clearance (m) of an ``infeasible`` certificate (default: the
                oracle's ``clearance``).

        Returns:
            A :class:`~nopath.planning.race.RaceResult`; ``winner`` is ``"cache"`` when the
            oracle answered from what it had learned (a checked path, a proof, the
            component labels) without planning. With ``certify``, a
            :class:`CertifiedAnswer`.

        Raises:
            ConfigurationError: Start or goal is out of limits or in collision.
            OptionsError: ``clearance`` is not a finite distance >= 0, or is given without certifying.
        """
        t0 = time.perf_counter()
        certify = self.certify if certify is None else bool(certify)
        eps = self.clearance if clearance is None else check_clearance(clearance)
        if clearance is not None and eps > 0 and not certify:
            raise OptionsError("clearance is a certified verdict; query with certify=True", field="clearance",
                               value=clearance)
        self.queries += 1
        start = np.asarray(start, dtype=float)
        goal = np.asarray(goal, dtype=float)
        sc, gc = check_ends(self._checker, self.grid, start, goal)
        deadline = t0 + time_limit
        if not self.cache:
            res = race(self.scene, time_limit, grid=self.grid, options=self.options, start=start, goal=goal,
                       checker=self._checker)
            return self._certified(res, start, goal, sc, gc, eps, deadline) if certify else res
        key = (start.tobytes(), goal.tobytes())
        known = self._paths.get(key)
        if known is not None:
            res = RaceResult(Verdict.FEASIBLE, CACHE, time.perf_counter() - t0, known.path.copy(),
                             reason="a path found earlier for this query")
            return self._certified_path(res, key, known, deadline) if certify else res
        proof = self._separated.get((sc, gc))
        if proof is not None or self._cached_separation(sc, gc):
            res = RaceResult(Verdict.INFEASIBLE, CACHE, time.perf_counter() - t0,
                             reason="start and goal cells proved separated earlier")
            if not certify:
                return res
            kept = None if proof is None else proof.certification
            if kept is not None and _answers(kept, eps):
                return CertifiedAnswer.of(res, kept, cached=True)
            out = self._certified(res, start, goal, sc, gc, eps, deadline)
            if out.certified:
                self._remember_proof(sc, gc, self._certification_of(out))
            return out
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
            # RRT-Connect's path (checked every half cell) or unknown, with the reason; nothing is kept
            return self._certified(res, start, goal, sc, gc, eps, deadline) if certify else res
        if certify:
            res = self._certified(res, start, goal, sc, gc, eps, deadline)
        if res.verdict == Verdict.FEASIBLE and res.path is not None:
            self._remember_path(key, np.asarray(res.path, dtype=float), self._certification_of(res))
        elif res.verdict == Verdict.INFEASIBLE:
            # the proof is about the two cells (they stand for any configurations in them)
            self._remember_proof(sc, gc, self._certification_of(res))
        return res

    # -- certification ------------------------------------------------------------------------
    def _remember_path(self, key: tuple[bytes, bytes], path: np.ndarray, cert: Certification | None) -> None:
        """Keep a path for its query and the reverse (the segment test does not depend on the direction)."""
        back = None if cert is None else dataclasses.replace(cert, path=None)
        self._paths[key] = _KnownPath(path, back)
        self._paths[(key[1], key[0])] = _KnownPath(path[::-1].copy(), back)

    def _remember_proof(self, sc: Cell, gc: Cell, cert: Certification | None) -> None:
        """Keep a separation proof for both orders (a separating layer separates either way)."""
        self._separated[(sc, gc)] = self._separated[(gc, sc)] = _KnownProof(cert)

    @staticmethod
    def _certification_of(res: RaceResult) -> Certification | None:
        """A certified answer's certificate, to keep with it; ``None`` for anything else."""
        if not (isinstance(res, CertifiedAnswer) and res.certified):
            return None
        return Certification(True, res.certify_reason, res.finest_cell_width, 0,
                             res.clearance_bound_m or 0.0, path=None)

    def _distances_now(self) -> PairDistances:
        if self._distances is None:
            self._distances = PairDistances(self.scene.robot, self.scene.obstacles)
        return self._distances

    def _certified_path(self, res: RaceResult, key: tuple[bytes, bytes], known: _KnownPath,
                        deadline: float) -> CertifiedAnswer:
        """A cached path's answer, certified: from its kept certificate, or certified now (and kept)."""
        if known.certification is not None:
            return CertifiedAnswer.of(res, known.certification, cached=True)
        out = self._certified(res, None, None, None, None, 0.0, deadline)
        if out.certified and out.path is not None:
            self._remember_path(key, np.asarray(out.path, dtype=float), self._certification_of(out))
        return out

    def _certified(self, res: RaceResult, start: np.ndarray | None, goal: np.ndarray | None, sc: Cell | None,
                   gc: Cell | None, clearance: float, deadline: float) -> CertifiedAnswer:
        """``res`` with its certification for the continuous C-space (see the module docstring)."""
        t0 = time.perf_counter()
        if res.verdict == Verdict.FEASIBLE and res.path is not None:
            probe = Result(Verdict.FEASIBLE, "", self.grid.shape, self.grid.size, path=np.asarray(res.path, float))
            cert = certify_verdict(self.scene.robot, self.scene.obstacles, self.grid, probe, None,
                                   deadline=deadline, distances=self._distances_now())
        elif res.verdict != Verdict.INFEASIBLE or start is None or goal is None or sc is None or gc is None:
            cert = Certification(False, f"the answer is {res.verdict}: nothing to certify")
        elif deadline <= t0:
            cert = Certification(False, "the time limit ran out before the proof was certified")
        else:
            cert = self._certify_separation(start, goal, sc, gc, clearance, deadline)
        out = CertifiedAnswer.of(res, cert)
        out.time_s += time.perf_counter() - t0
        return out

    def _certify_separation(self, start: np.ndarray, goal: np.ndarray, sc: Cell, gc: Cell, clearance: float,
                            deadline: float) -> Certification:
        """Certify that the cells ``sc`` and ``gc`` are separated.

        On the shared full-grid bitmap when there is one: it holds every cell the proof
        blocked (or more; a certificate does not depend on the bitmap being complete, only
        on the cells it certifies). Otherwise (the quotient ladder, whose levels live in the
        detector process, or no cache) this process proves the query again, with its own
        level bitmaps kept in :attr:`_levels`, and certifies that proof.
        """
        worker = self._worker
        state = None if worker is None else worker.state
        if self.cache and state is not None:
            probe = Result(Verdict.INFEASIBLE, "", self.grid.shape, self.grid.size, start_cell=sc, goal_cell=gc)
            return certify_verdict(self.scene.robot, self.scene.obstacles, self.grid, probe, state,
                                   clearance=clearance, deadline=deadline, distances=self._distances_now())
        left = deadline - time.perf_counter()
        opts = dataclasses.replace(self.options, timeout=max(left, 1e-3))
        res, cert = prove_certified(self.scene.robot, self.scene.obstacles, self.grid, start, goal, opts,
                                    clearance=clearance, ladder=self.reduce, checker=self._checker,
                                    states=self._levels if self.cache else None, distances=self._distances_now())
        if res.verdict != Verdict.INFEASIBLE:
            if res.verdict == Verdict.FEASIBLE:  # pragma: no cover - the same proof at the same resolution
                log.warning("the re-proof for certification says feasible where the race said infeasible")
            return Certification(False, f"the proof made for its certificate ended {res.verdict}: {res.reason}",
                                 distance_queries=cert.distance_queries)
        return cert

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
        self._distances = None
        self._levels.clear()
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

