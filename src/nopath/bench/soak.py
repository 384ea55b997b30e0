"""The ``soak`` suite (issue 13, "Long oracle runs"): one :class:`~nopath.planning.oracle.Oracle`
answers many queries while its obstacles keep changing.

Per scene (S2 and S4; the two-link torus in tiny mode), in one child process of its own
(:func:`nopath.bench.child.in_child`), so that the resident memory measured is the
oracle's process:

* **queries**: start and goal drawn uniformly within the joint limits from a seeded
  ``numpy`` Generator, a draw that collides rejected with the current scene's checker;
  a share of the queries repeats one of the last :data:`POOL` pairs (either way round),
  to exercise the oracle's path and proof caches. A repeat whose ends collide after
  the obstacles changed is skipped and counted. Every query has a short time limit
  (:attr:`SoakSpec.time_limit`, s).
* **obstacle changes**: before every :attr:`SoakSpec.change_every`-th query, one obstacle
  is moved (a new position in the workspace and a new yaw), added (a copy of one of the
  scene's own obstacles, under a new unique name, at a random pose in the workspace) or
  removed, in the ratio 2 : 1 : 1, keeping between ``n - 2`` (at least one) and
  ``n + 3`` obstacles for a scene of ``n``. The *workspace* is the box spanned by the
  robot's link frames over random configurations (for a planar robot that keeps
  ``z = 0``).
* **memory**: the oracle process's resident set (``VmRSS``), and its detector worker's,
  every :attr:`SoakSpec.sample_every` queries, with the sizes of the oracle's caches
  (paths, proved cell pairs, collision memo tables) beside it. *Flat* means the oracle
  process grows by less than :data:`GROWTH_TARGET_MB` from the sample at
  :attr:`SoakSpec.baseline_query` to the end (see there for why).
* **re-checks**: a seeded random :attr:`SoakSpec.recheck_share` of the queries is proved
  again by a fresh :func:`nopath.prove` (in a process of its own, the scene rebuilt from
  its spec with the oracle's current obstacles, same grid, same start and goal, a
  generous budget). A *disagreement* is ``infeasible`` against ``feasible`` either way
  round; an ``unknown`` on either side is counted apart. Target: none.

The oracle's caches are private; the suite reads their sizes for the report only
(:func:`cache_sizes`), never changes them.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from nopath.bench import tables as tb
from nopath.bench.child import BenchError, in_child
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.trials import trial
from nopath.bench.variants import TORUS, load_variant

if TYPE_CHECKING:
    from nopath.cspace.grid import Grid
    from nopath.model.collision import LinkwiseChecker
    from nopath.model.obstacles import Obstacle
    from nopath.model.scene import RebuildArgs, Scene
    from nopath.planning.oracle import Oracle
    from nopath.proof.detector import Options

__all__ = ["GROWTH_TARGET_MB", "MAX_DRAWS", "MAX_REDRAWS", "MIN_FREE_SHARE", "POOL", "SOAK", "ObstacleChanges",
           "SoakSpec", "cache_sizes", "checker_of", "free_share", "growth", "suite_soak", "task_recheck", "task_soak",
           "workspace"]

log = logging.getLogger(__name__)

#: Most the oracle process's resident memory may grow (MB) from the baseline sample to
#: the end for the run to count as flat. After the first queries the process holds
#: 300-500 MB (Pinocchio, OMPL, numba, numpy), so allocator noise alone (glibc arenas,
#: fragmentation, a grown free list) is a few MB; a leak of 2 kB per query over the
#: 9,000 queries after the baseline of a full run shows as 18 MB. A percentage would
#: depend on what the libraries hold, so the threshold is absolute.
GROWTH_TARGET_MB = 20.0
#: Pairs remembered for repeats (the latest ones).
POOL = 64
#: Draws tried for one collision-free configuration before the query is skipped.
MAX_DRAWS = 2000
#: A change that leaves less than this share of random configurations free is re-drawn ...
MIN_FREE_SHARE = 0.05
#: ... at most this many times.
MAX_REDRAWS = 5


@dataclass(frozen=True)
class SoakSpec:
    """What one mode of the soak suite runs. Times in seconds.

    Attributes:
        scenes: Bundled scenes, one oracle each.
        queries: Queries per scene.
        change_every: One obstacle change before every this many queries.
        sample_every: Resident memory sampled every this many queries.
        baseline_query: Growth is measured from the sample at this query on.
        repeat_share: Share of queries that repeat an earlier pair.
        recheck_share: Share of queries re-checked by a fresh :func:`nopath.prove`.
        time_limit: Time limit of one oracle query.
        recheck_budget: Budget of one fresh proof.
        seed: Seed of the queries, the changes and the oracle's detector.
    """

    scenes: tuple[str, ...]
    queries: int
    change_every: int
    sample_every: int
    baseline_query: int
    repeat_share: float = 0.5
    recheck_share: float = 0.02
    time_limit: float = 1.0
    recheck_budget: float = 60.0
    seed: int = 0


#: mode -> what the soak suite runs.
SOAK: dict[str, SoakSpec] = {
    # the test suite runs tiny: it re-checks one query in 5, so that the
    # zero-disagreement property is tested on a handful of them
    "tiny": SoakSpec((TORUS,), queries=60, change_every=10, sample_every=10, baseline_query=10,
                     recheck_share=0.2, time_limit=0.5, recheck_budget=20.0),
    "quick": SoakSpec(("s2", "s4"), queries=1000, change_every=10, sample_every=100, baseline_query=100,
                      recheck_budget=30.0),
    "full": SoakSpec(("s2", "s4"), queries=10000, change_every=10, sample_every=100, baseline_query=1000),
}


# -- measuring --------------------------------------------------------------------------------
def _status_mb(pid: int | str, fields: tuple[str, ...] = ("VmRSS",), file: str = "status") -> dict[str, float]:
    """``kB`` fields of ``/proc/<pid>/<file>`` in MB (those it has; none where ``/proc`` cannot tell)."""
    out: dict[str, float] = {}
    try:
        with open(f"/proc/{pid}/{file}", encoding="ascii") as fh:
            for line in fh:
                key = line.split(":", 1)[0]
                if key in fields:
                    out[key] = int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return out


def _memory(pid: int | str | None, prefix: str) -> dict[str, float | None]:
    """A process's resident set (``VmRSS``) and the anonymous part of it (``smaps_rollup``), MB:
    heap growth shows in the anonymous part, pages of the fork server's libraries touched
    for the first time do not."""
    if pid is None:
        return {f"{prefix}rss_mb": None, f"{prefix}anon_mb": None}
    return {f"{prefix}rss_mb": _status_mb(pid).get("VmRSS"),
            f"{prefix}anon_mb": _status_mb(pid, ("Anonymous",), "smaps_rollup").get("Anonymous")}


def _memo_bytes(checker: Any) -> int:
    """Bytes of a collision checker's remembered group answers (its memo tables)."""
    memos = getattr(checker, "_memos", None)
    if not isinstance(memos, dict):
        return 0
    return sum(int(m[2].nbytes) for tables in memos.values() for m in tables if m is not None)


def cache_sizes(oracle: Oracle) -> dict[str, int]:
    """Sizes of the oracle's caches, read for the report: checked paths (entries and
    bytes), proved cell pairs, component-label bytes and the collision memo bytes of its
    own checker (the detector worker's checker lives in the worker process: its
    resident set covers it)."""
    paths = getattr(oracle, "_paths", {}) or {}
    labels = getattr(oracle, "_labels", None)
    return {
        "paths": len(paths),
        "path_bytes": int(sum(getattr(p, "nbytes", 0) for p in paths.values())),
        "separated": len(getattr(oracle, "_separated", ()) or ()),
        "label_bytes": int(getattr(labels, "nbytes", 0)),
        "memo_bytes": _memo_bytes(getattr(oracle, "_checker", None)),
    }


def _worker_pid(oracle: Oracle) -> int | None:
    """The process id of the oracle's detector worker, if one runs."""
    worker = getattr(oracle, "_worker", None)
    return None if worker is None else worker.pid


def _sample(oracle: Oracle, query: int, t0: float, restarts: int) -> dict[str, Any]:
    """One point of the memory curve."""
    pid = _worker_pid(oracle)
    return {"query": query, **_memory("self", ""), **_memory(pid, "worker_"), "worker_pid": pid,
            "worker_restarts": restarts, "elapsed_s": time.perf_counter() - t0, **cache_sizes(oracle)}


# -- the scene's workspace, queries and changes -----------------------------------------------
def workspace(scene: Scene, rng: np.random.Generator, samples: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """The box (m) spanned by the robot's link frames over ``samples`` random configurations:
    ``(lower corner, upper corner)``. A planar robot's box is flat (``z = 0``)."""
    import pinocchio as pin

    robot = scene.robot
    lo, hi = _limits(scene)
    qs = robot.to_q(rng.uniform(lo, hi, size=(samples, len(lo))))
    data, gdata = robot.model.createData(), pin.GeometryData(robot.geometry)
    points = []
    for k in range(qs.shape[1]):
        pin.updateGeometryPlacements(robot.model, data, robot.geometry, gdata, qs[:, k])
        points += [np.array(p.translation, dtype=float) for p in gdata.oMg]  # copies: gdata is reused
    pts = np.array(points)
    return pts.min(axis=0), pts.max(axis=0)


def _limits(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper joint limits (rad / m), active-joint order."""
    return (np.array([j.lower for j in scene.robot.joints], dtype=float),
            np.array([j.upper for j in scene.robot.joints], dtype=float))


def _free_config(checker: LinkwiseChecker, lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator
                 ) -> np.ndarray | None:
    """A collision-free configuration drawn uniformly within the limits, or ``None``
    after :data:`MAX_DRAWS` colliding draws (drawn in batches of 64)."""
    for _ in range(MAX_DRAWS // 64):
        qs = rng.uniform(lo, hi, size=(64, len(lo)))
        free = np.flatnonzero(~checker.in_collision(qs))
        if free.size:
            return np.asarray(qs[free[0]])
    return None


def _pose(rng: np.random.Generator, box: tuple[np.ndarray, np.ndarray], rpy: tuple[float, float, float]
          ) -> tuple[list[float], list[float]]:
    """A random position in the workspace box (m) and the same roll and pitch with a random yaw (rad)."""
    position = rng.uniform(box[0], box[1])
    return [float(x) for x in position], [rpy[0], rpy[1], float(rng.uniform(-math.pi, math.pi))]


def checker_of(oracle: Oracle) -> LinkwiseChecker:
    """The oracle's own collision checker of its current obstacles, for drawing starts and goals.

    A second checker would double what the measured process holds (a Kinova checker is
    about 0.5 GB and takes 0.6 s to build), so the suite borrows the oracle's (a private
    attribute, read only); it builds one of its own only if the oracle has none.
    """
    checker = getattr(oracle, "_checker", None)
    if checker is None or tuple(checker.obstacles) != tuple(oracle.scene.obstacles):
        log.warning("the oracle exposes no checker of its current obstacles; the soak builds its own")
        checker = oracle.scene.checker()
    return cast("LinkwiseChecker", checker)


def free_share(checker: LinkwiseChecker, limits: tuple[np.ndarray, np.ndarray], rng: np.random.Generator,
               draws: int = 128) -> float:
    """Share of ``draws`` random configurations within the limits that are collision-free."""
    return float(np.mean(~checker.in_collision(rng.uniform(*limits, size=(draws, len(limits[0]))))))


@dataclass
class ObstacleChanges:
    """Makes the obstacle changes: moves, adds and removes in the ratio 2 : 1 : 1.

    A move or an add that leaves less than :data:`MIN_FREE_SHARE` of random
    configurations free (an obstacle on the robot's base, say) is followed at once by
    another move of the same obstacle, up to :data:`MAX_REDRAWS` times; those moves
    are oracle changes too and are counted in :attr:`redrawn`.
    """

    templates: tuple[Obstacle, ...]
    box: tuple[np.ndarray, np.ndarray]
    limits: tuple[np.ndarray, np.ndarray]
    added: int = 0
    redrawn: int = 0

    def apply(self, oracle: Oracle, rng: np.random.Generator) -> str:
        """One change of the oracle's obstacles; returns its kind (``move``, ``add``, ``remove``)."""
        obstacles = oracle.scene.obstacles
        n0 = len(self.templates)
        kind = str(rng.choice(["move", "move", "add", "remove"]))
        if kind == "add" and len(obstacles) >= n0 + 3:
            kind = "remove"
        if kind == "remove" and len(obstacles) <= max(1, n0 - 2):
            kind = "add"
        if kind == "remove":
            oracle.remove_obstacle(obstacles[int(rng.integers(len(obstacles)))].name)
            return kind
        if kind == "move":
            ob = obstacles[int(rng.integers(len(obstacles)))]
            oracle.move_obstacle(ob.name, *_pose(rng, self.box, ob.rpy))
        else:
            template = self.templates[int(rng.integers(n0))]
            names = {o.name for o in obstacles}
            self.added += 1
            while f"soak_{self.added}" in names:
                self.added += 1
            ob = replace(template, name=f"soak_{self.added}").moved(*_pose(rng, self.box, template.rpy))
            oracle.add_obstacle(ob)
        for _ in range(MAX_REDRAWS):
            if free_share(checker_of(oracle), self.limits, rng) >= MIN_FREE_SHARE:
                break
            oracle.move_obstacle(ob.name, *_pose(rng, self.box, ob.rpy))
            self.redrawn += 1
        return kind


# -- the tasks (each in a child process) ------------------------------------------------------
def task_recheck(rebuild_args: RebuildArgs, grid: Grid, start: np.ndarray, goal: np.ndarray,
                 options: Options) -> dict[str, Any]:
    """A fresh :func:`nopath.prove` of one query: the scene rebuilt from its spec with the given
    obstacles, nothing reused from the oracle."""
    from nopath.model.scene import rebuild_scene
    from nopath.prove import prove

    scene = rebuild_scene(*rebuild_args)
    scene = replace(scene, start=np.asarray(start, dtype=float), goal=np.asarray(goal, dtype=float))
    res = prove(scene, grid=grid, options=options)
    return {"verdict": res.verdict.value, "time_s": res.time_s, "path_verified": res.path_verified}


def _recheck(oracle: Oracle, start: np.ndarray, goal: np.ndarray, spec: SoakSpec) -> dict[str, Any]:
    """:func:`task_recheck` in a process of its own (its memory is not the oracle's)."""
    from nopath.proof.detector import Options

    opts = Options(seed=spec.seed, timeout=spec.recheck_budget)
    try:
        return dict(in_child(task_recheck, oracle.scene.rebuild_args(), oracle.grid, start, goal, opts,
                             limit=spec.recheck_budget + 120.0))
    except BenchError as exc:
        log.warning("re-check failed: %s", exc)
        return {"verdict": "error", "error": str(exc)}


def _disagree(a: str, b: str) -> bool:
    """Whether two verdicts contradict each other (``unknown`` contradicts nothing)."""
    return {a, b} == {"infeasible", "feasible"}


def _recheck_record(oracle: Oracle, query: int, start: np.ndarray, goal: np.ndarray, verdict: str, winner: str,
                    repeat: bool, spec: SoakSpec) -> dict[str, Any]:
    """One query's answer beside a fresh proof's."""
    fresh = _recheck(oracle, start, goal, spec)
    return {"query": query, "oracle": verdict, "winner": winner, "repeat": repeat, "fresh": fresh["verdict"],
            "fresh_s": fresh.get("time_s"), "fresh_path_verified": fresh.get("path_verified"),
            "obstacles": len(oracle.scene.obstacles), "start": start.tolist(), "goal": goal.tolist(),
            "disagree": _disagree(verdict, fresh["verdict"])}


def _pair(checker: LinkwiseChecker, pool: list[tuple[np.ndarray, np.ndarray]],
          limits: tuple[np.ndarray, np.ndarray], spec: SoakSpec, rng: np.random.Generator
          ) -> tuple[np.ndarray, np.ndarray, bool] | None:
    """The next query ``(start, goal, repeat)``, or ``None`` when its ends collide (a repeat
    after a change) or no free configuration was found."""
    if pool and rng.random() < spec.repeat_share:
        start, goal = pool[int(rng.integers(len(pool)))]
        if rng.random() < 0.5:
            start, goal = goal, start
        if checker.in_collision(np.stack([start, goal])).any():
            return None
        return start, goal, True
    start_, goal_ = _free_config(checker, *limits, rng), _free_config(checker, *limits, rng)
    if start_ is None or goal_ is None:
        return None
    pool.append((start_, goal_))
    del pool[:-POOL]
    return start_, goal_, False


@dataclass
class _Tally:
    """What a soak run counts, query by query."""

    queries: int
    times: np.ndarray = field(init=False)
    verdicts: dict[str, int] = field(default_factory=dict)
    winners: dict[str, int] = field(default_factory=dict)
    changes: dict[str, int] = field(default_factory=lambda: {"move": 0, "add": 0, "remove": 0})
    skipped: int = 0
    repeats: int = 0
    restarts: int = 0
    pid: int | None = None

    def __post_init__(self) -> None:
        self.times = np.full(self.queries, np.nan)

    def answer(self, i: int, seconds: float, verdict: str, winner: str, repeat: bool) -> None:
        self.times[i] = seconds
        self.verdicts[verdict] = self.verdicts.get(verdict, 0) + 1
        self.winners[winner] = self.winners.get(winner, 0) + 1
        self.repeats += repeat

    def worker(self, pid: int | None) -> None:
        """Note the worker's process id after a query; a new one is a restart."""
        if pid is not None and self.pid is not None and pid != self.pid:
            self.restarts += 1
        self.pid = pid if pid is not None else self.pid

    def summary(self) -> dict[str, Any]:
        from nopath.planning.oracle import CACHE

        answered = self.times[~np.isnan(self.times)]
        stat = (lambda f: float(f(answered))) if answered.size else (lambda f: None)
        return {"queries": self.queries, "answered": int(answered.size), "skipped": self.skipped,
                "repeats": self.repeats, "changes": self.changes, "verdicts": self.verdicts,
                "winners": self.winners, "cache_hits": self.winners.get(CACHE, 0), "worker_restarts": self.restarts,
                "median_s": stat(np.median), "p95_s": stat(lambda a: np.percentile(a, 95)), "max_s": stat(np.max)}


def task_soak(name: str, spec: SoakSpec) -> list[dict[str, Any]]:
    """One oracle on bundled scene ``name``: ``spec.queries`` queries, an obstacle change
    before every ``spec.change_every``-th, memory sampled and answers re-checked (see the
    module docstring). Returns one run: counts, times, the memory curve (``samples``) and
    the re-checks."""
    from nopath.bench.tasks import _fork_server_ready
    from nopath.planning.oracle import Oracle
    from nopath.proof.detector import Options

    _fork_server_ready()
    scene = load_variant((name, 1.0))
    rng = np.random.default_rng(spec.seed)  # queries and changes
    pick = np.random.default_rng([spec.seed, 1])  # which queries are re-checked
    limits = _limits(scene)
    changes = ObstacleChanges(scene.obstacles, workspace(scene, rng), limits)
    tally = _Tally(spec.queries)
    pool: list[tuple[np.ndarray, np.ndarray]] = []
    rechecks: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    with Oracle(scene, options=Options(seed=spec.seed, timeout=spec.time_limit)) as oracle:
        samples = [_sample(oracle, 0, t0, 0)]
        for i in range(spec.queries):
            if (i + 1) % spec.change_every == 0:  # before query change_every, 2 * change_every, ...
                tally.changes[changes.apply(oracle, rng)] += 1
            chosen = pick.random() < spec.recheck_share
            query = _pair(checker_of(oracle), pool, limits, spec, rng)
            if query is None:
                tally.skipped += 1
            else:
                start, goal, repeat = query
                tq = time.perf_counter()
                res = oracle.query(start, goal, spec.time_limit)
                tally.answer(i, time.perf_counter() - tq, res.verdict.value, str(res.winner), repeat)
                tally.worker(_worker_pid(oracle))
                if chosen:
                    rechecks.append(_recheck_record(oracle, i + 1, start, goal, res.verdict.value, str(res.winner),
                                                    repeat, spec))
            if (i + 1) % spec.sample_every == 0:
                samples.append(_sample(oracle, i + 1, t0, tally.restarts))
        grid = list(oracle.grid.shape)
    return [{"scene": name, "resolution": grid, **tally.summary(), "redrawn_changes": changes.redrawn,
             "time_limit": spec.time_limit, "wall_s": time.perf_counter() - t0, "samples": samples,
             "rechecks": rechecks, "disagreements": sum(r["disagree"] for r in rechecks),
             "recheck_unknown": sum("unknown" in (r["oracle"], r["fresh"]) for r in rechecks), "verdict": "ok"}]


# -- the suite --------------------------------------------------------------------------------
def growth(run: dict[str, Any], baseline_query: int, key: str = "rss_mb") -> tuple[float, float, float] | None:
    """``(MB at the baseline sample, MB at the end, growth in MB)`` of ``key`` over a run's memory curve."""
    pts = [s[key] for s in run.get("samples", ()) if s.get(key) is not None and s["query"] >= baseline_query]
    if len(pts) < 2:
        return None
    return pts[0], pts[-1], pts[-1] - pts[0]


def worker_growth(run: dict[str, Any]) -> tuple[int, float] | None:
    """The detector worker's largest growth within one of its processes (a restart starts a
    new one): ``(queries that process lived through between samples, MB)``."""
    spans: dict[int, list[tuple[int, float]]] = {}
    for s in run.get("samples", ()):
        if s.get("worker_pid") is not None and s.get("worker_rss_mb") is not None:
            spans.setdefault(s["worker_pid"], []).append((s["query"], s["worker_rss_mb"]))
    grown = [(pts[-1][0] - pts[0][0], pts[-1][1] - pts[0][1]) for pts in spans.values() if len(pts) > 1]
    return max(grown, key=lambda g: g[1]) if grown else None


def _slope_kb(run: dict[str, Any], baseline_query: int) -> float | None:
    """Least-squares slope of the oracle process's resident set after the baseline (kB per query)."""
    pts = [(s["query"], s["rss_mb"]) for s in run.get("samples", ())
           if s.get("rss_mb") is not None and s["query"] >= baseline_query]
    if len(pts) < 3:
        return None
    q, mb = np.array(pts, dtype=float).T
    return float(np.polyfit(q, mb, 1)[0] * 1024.0)


def _counts(d: dict[str, int]) -> str:
    """``{"a": 1, "b": 2}`` as ``a 1, b 2``."""
    return ", ".join(f"{k} {v}" for k, v in sorted(d.items())) or "-"


def _grown(g: tuple[float, float, float] | None) -> str:
    return "-" if g is None else f"{g[0]:,.1f} -> {g[1]:,.1f} ({g[2]:+.1f})"


def _memory_row(run: dict[str, Any], spec: SoakSpec) -> list[Any]:
    """The oracle process's growth from the baseline sample, against the target; its worker beside it."""
    g = growth(run, spec.baseline_query)
    slope = _slope_kb(run, spec.baseline_query)
    w = worker_growth(run)
    ok = None if g is None else g[2] < GROWTH_TARGET_MB
    return [run["scene"], "-" if g is None else tb.fmt(g[0], 1), "-" if g is None else tb.fmt(g[1], 1),
            "-" if g is None else f"{g[2]:+.1f} ({100 * g[2] / g[0]:+.1f}%)",
            "-" if slope is None else f"{slope:+.2f}", f"< {GROWTH_TARGET_MB:g} MB", tb.met(ok),
            _grown(growth(run, spec.baseline_query, "anon_mb")),
            _grown(growth(run, spec.baseline_query, "worker_rss_mb")),
            "-" if w is None else f"{w[1]:+.1f} over {w[0]} queries", run["worker_restarts"]]


def _query_row(run: dict[str, Any]) -> list[Any]:
    return [run["scene"], tb.dims(run["resolution"]), run["queries"], run["answered"], run["skipped"],
            run["repeats"], _counts(run["changes"]), run["redrawn_changes"], _counts(run["verdicts"]),
            _counts(run["winners"]), run["cache_hits"], tb.fmt(run["median_s"]), tb.fmt(run["p95_s"]),
            tb.fmt(run["wall_s"], 0)]


def _recheck_row(run: dict[str, Any]) -> list[Any]:
    rs = run["rechecks"]
    bad = [r for r in rs if r["disagree"]]
    pairs: dict[str, int] = {}
    for r in rs:
        k = f"{r['oracle']}/{r['fresh']}"
        pairs[k] = pairs.get(k, 0) + 1
    return [run["scene"], len(rs), _counts(pairs), run["recheck_unknown"], len(bad), "0", tb.met(not bad),
            "; ".join(f"query {r['query']}: oracle {r['oracle']} ({r['winner']}), fresh {r['fresh']}"
                      for r in bad) or "-"]


#: Columns of the memory curve: sample key -> heading.
_CURVE = {"rss_mb": "oracle MB", "anon_mb": "anon MB", "worker_rss_mb": "worker MB", "paths": "paths",
          "separated": "proved pairs"}


def _curve_table(runs: list[dict[str, Any]]) -> str:
    """Query count -> resident MB of each scene's oracle process (and its worker), and its cache entries."""
    by_query: dict[int, dict[str, dict[str, Any]]] = {}
    for r in runs:
        for s in r.get("samples", ()):
            by_query.setdefault(s["query"], {})[r["scene"]] = s
    head = ["queries"] + [f"{r['scene']}: {c}" for r in runs for c in _CURVE.values()]
    rows = []
    for q in sorted(by_query):
        row: list[Any] = [q]
        for r in runs:
            s = by_query[q].get(r["scene"], {})
            row += [tb.fmt(s.get(k), 1) if k.endswith("_mb") else s.get(k, "-") for k in _CURVE]
        rows.append(row)
    return tb.table(head, rows)


def _figure(runs: list[dict[str, Any]], spec: SoakSpec) -> Any:
    """Resident memory against queries: the oracle process (left), its detector worker (right)."""
    fig, (ax, axw) = tb.figure(ncols=2)
    for r in runs:
        for axis, key in ((ax, "rss_mb"), (axw, "worker_rss_mb")):
            pts = [(s["query"], s[key]) for s in r["samples"] if s.get(key) is not None]
            if pts:
                axis.plot(*zip(*pts), marker=".", label=r["scene"])
    for axis, what in ((ax, "oracle process"), (axw, "detector worker")):
        axis.axvline(spec.baseline_query, color="grey", linestyle=":", linewidth=1)
        axis.set_xlabel("queries answered")
        axis.set_ylabel("resident memory (MB)")
        axis.set_title(f"Resident memory of the {what}")
        axis.legend()
    return fig


def suite_soak(plan: Plan, out: Path | None) -> SuiteResult:
    """One oracle per scene through many queries and obstacle changes: memory curve and re-checks (issue 13)."""
    spec = SOAK[plan.mode]
    runs: list[dict[str, Any]] = []
    for name in spec.scenes:
        limit = spec.queries * (spec.time_limit + 2.0) * 2 + 600.0
        runs += trial(task_soak, name, spec, limit=limit, suite="soak", scene=name)
    for r in runs:
        r["suite"] = "soak"
    done = [r for r in runs if r.get("verdict") == "ok"]
    md = (f"**Queries** ({spec.queries} per scene, one obstacle change before every {spec.change_every}th, "
          f"time limit {spec.time_limit:g} s a query)\n\n")
    md += tb.table(["scene", "grid", "queries", "answered", "skipped (ends collide)", "repeats", "changes",
                    "re-drawn", "verdicts", "winners", "cache hits", "median (s)", "p95 (s)", "wall (s)"],
                   [_query_row(r) for r in done])
    md += (f"\n**Resident memory** (oracle process, from query {spec.baseline_query} to the end)\n\n"
           + tb.table(["scene", f"MB at {spec.baseline_query}", "MB at end", "growth", "slope (kB/query)",
                       "target", "met", "anonymous MB", "detector worker MB", "worker, one process",
                       "worker restarts"], [_memory_row(r, spec) for r in done]))
    md += (f"\n**Re-checks** against a fresh `prove()` ({100 * spec.recheck_share:g}% of the queries, budget "
           f"{spec.recheck_budget:g} s)\n\n"
           + tb.table(["scene", "re-checked", "oracle/fresh", "with unknown", "disagreements", "target", "met",
                       "which"], [_recheck_row(r) for r in done]))
    md += ("\n**Memory curve** (every sample; anon: the anonymous part of the oracle process's resident set; "
           "paths and proved pairs: entries in the oracle's caches)\n\n")
    md += _curve_table(done)
    md += (f"\nOne `Oracle` per scene in a child process of its own; its detector worker is a second process "
           f"(its resident set includes the shared bitmap; it is restarted when it does not stop within 0.1 s of "
           f"RRT-Connect's answer, so its curve is measured per process). Starts and goals are drawn within the "
           f"joint limits, collision-free (with the oracle's own checker); {100 * spec.repeat_share:g}% of the "
           f"queries repeat one of the last {POOL} pairs, and a repeat whose ends collide after a change is skipped. "
           f"Changes: moves, adds and removes in the ratio 2 : 1 : 1 within the box spanned by the robot's links; "
           f"one that leaves less than {100 * MIN_FREE_SHARE:g}% of random configurations free is re-drawn (a move "
           f"of the same obstacle, counted apart). *Flat*: growth below {GROWTH_TARGET_MB:g} MB from query "
           f"{spec.baseline_query} to the end (`nopath.bench.soak.GROWTH_TARGET_MB` says why). A disagreement is "
           "`infeasible` against `feasible`; `unknown` on either side is counted apart.\n")
    figures = {"soak.png": _figure(done, spec)} if done else {}
    return SuiteResult("soak", "Soak: one oracle, many queries and obstacle changes (issue 13)",
                       f"seed {spec.seed}", md, runs, figures)
