"""The measured work of ``nopath bench``: each task runs in a child process of its own.

A task is a module-level function that rebuilds its scene in the child
(:func:`~nopath.bench.variants.load_variant`), runs a list of trials and returns one
JSON-ready dict per trial; :func:`nopath.bench.child.in_child` runs it (that module
also says how ``peak_rss_mb`` is measured). Before its first timed trial every task
loads the numba kernels it will use (:func:`prime_kernels`, :func:`nopath.planning.priming.prime`).

nopath's own proofs go through :func:`nopath.prove_problem`, the entry point the CLI
uses, so they follow the same rules (the quotient ladder above
:data:`~nopath.prove.LADDER_ABOVE` joints). The baselines (A*, brute force,
RRT-Connect) and the segmentation timings of :func:`task_scaling`, which need the
detector's bitmap, run their own code.
"""

from __future__ import annotations

import logging
import time
from typing import TYPE_CHECKING, Callable

import numpy as np

from nopath.bench.child import PeakMemory
from nopath.bench.variants import TORUS, Cells, load_variant

if TYPE_CHECKING:
    from nopath.cspace.grid import Grid
    from nopath.model.scene import Scene
    from nopath.model.collision import LinkwiseChecker
    from nopath.proof.detector import Detector, Options
    from nopath.verdict import Result

__all__ = [
    "prime_kernels",
    "task_brute_force",
    "task_detector",
    "task_ladder",
    "task_ompl",
    "task_oracle",
    "task_race",
    "task_rrt",
    "task_scaling",
    "task_surface",
]

log = logging.getLogger(__name__)


def prime_kernels(astar: bool = False, ndim: int | None = None) -> None:
    """Load the numba kernels (from numba's cache) before the first timed trial: on the
    two-link torus with the real checker, and on synthetic problems of ``ndim`` joints
    (:func:`nopath.planning.priming.prime`; the fork server primed 2 to 5 joints already,
    so this mostly confirms they are loaded).

    Args:
        astar: Also run the A* baseline once.
        ndim: Joints of the problem to come (primed up to 5).
    """
    from nopath.bench.baselines import AStarDetector
    from nopath.planning.priming import prime
    from nopath.proof.detector import Detector, Options

    if ndim is not None and ndim >= 2:
        prime(ndims=(min(ndim, 5),))  # beyond 5 joints the synthetic problems take seconds
    scene = load_variant((TORUS, 1.0))
    checker = scene.checker(1)
    for strategy in ("default", "paper"):
        Detector(checker, scene.grid(12), scene.start, scene.goal, Options(strategy=strategy)).run()
    if astar:
        AStarDetector(checker, scene.grid(12), scene.start, scene.goal, Options(strategy="paper")).run()


def _noop() -> None:
    """A child that does nothing (see :func:`_fork_server_ready`)."""


def _fork_server_ready() -> None:
    """Start this process's fork server and wait until it has imported and primed its
    preload (:data:`nopath.planning.forkserver.PRELOAD`): a first child forks only then.

    A task that races or queries the oracle starts the detector's worker from it; without
    the wait, the server's priming would eat the warm-up race's budget.
    """
    from nopath.planning.forkserver import context, warm_up

    warm_up()
    proc = context().Process(target=_noop, name="nopath-bench-fork-server-ready")
    proc.start()
    proc.join()


def _cells(scene: Scene, cells: Cells) -> Grid:
    """The scene's grid at ``cells`` per joint (an int, a sequence, or ``None`` for its own)."""
    return scene.grid(cells if cells is None or isinstance(cells, int) else tuple(cells))


def _proof_row(res: Result) -> dict:
    """A :class:`~nopath.verdict.Result` as a trial dict: no path, ladder levels without their detector."""
    d = res.to_dict()
    d.pop("path", None)
    if "levels" in d:
        d["levels"] = [{k: v for k, v in lv.items() if k != "detector"} for lv in d["levels"]]
    return d


def _prove_trial(scene: Scene, grid: Grid, opts: Options, checker: LinkwiseChecker, method: str,
                 ladder: bool | None) -> dict:
    """One trial: :func:`nopath.prove_problem` (``method="detector"``) or the A* baseline."""
    from nopath.bench.baselines import AStarDetector
    from nopath.prove import prove_problem

    t0 = time.perf_counter()
    if method == "astar":
        det = AStarDetector(checker, grid, scene.start, scene.goal, opts)
        res = det.run()
        extra = {"astar_expanded": det.expanded}
    else:
        res = prove_problem(scene.robot, scene.obstacles, grid, scene.start, scene.goal, opts, ladder=ladder,
                            checker=checker)
        extra = {}
    # setup: the detector's construction (bitmap, start/goal checks) outside its own timer
    return {**_proof_row(res), **extra, "setup_s": max(0.0, time.perf_counter() - t0 - res.time_s)}


def task_detector(spec: tuple[str, float], cells: Cells, options: list[Options], threads: int | None = None,
                  method: str = "detector", ladder: bool | None = None) -> list[dict]:
    """nopath's proof (:func:`nopath.prove_problem`) or the A* baseline once per entry of ``options``.

    Args:
        spec: Scene name and obstacle volume factor (:func:`~nopath.bench.variants.load_variant`).
        cells: Cells per joint (int or tuple), or ``None`` for the scene's own.
        options: One :class:`~nopath.proof.detector.Options` per trial.
        threads: Collision-check threads (``None``: all cores).
        method: ``"detector"`` or ``"astar"`` (:class:`~nopath.bench.baselines.AStarDetector`).
        ladder: The quotient ladder on or off; ``None``: the rule of :func:`nopath.prove.uses_ladder`.
    """
    scene = load_variant(spec)
    grid = _cells(scene, cells)
    prime_kernels(astar=method == "astar", ndim=grid.ndim)
    peak = PeakMemory()
    out = []
    for opts in options:
        # a fresh checker per trial: one remembers group answers per grid
        # (LinkwiseChecker.first_hits_cells), which would speed up later seeds
        checker = scene.checker(threads)
        with peak:
            d = _prove_trial(scene, grid, opts, checker, method, ladder)
        d.update(ns=opts.ns, d=opts.d, threads=checker.threads, method=method)
        out.append(peak.record(d))
        log.info("%s %s %s seed %d: %s in %.3f s", spec[0], grid.shape, opts.strategy, opts.seed, d["verdict"],
                 d["time_s"])
    return out


def task_ladder(name: str, cells: int | None, seeds: list[int], timeout: float, strategy: str = "default"
                ) -> list[dict]:
    """The quotient ladder (:func:`nopath.prove_problem` with ``ladder=True``) once per seed.

    Each row has the ladder's ``proved_at`` and ``levels``; ``cells_per_joint`` is ``cells``.
    """
    from nopath.proof.detector import Options

    options = [Options(seed=seed, timeout=timeout, strategy=strategy) for seed in seeds]
    rows = task_detector((name, 1.0), cells, options, ladder=True)
    return [{**r, "cells_per_joint": cells} for r in rows]


def task_brute_force(spec: tuple[str, float], cells: Cells, budget: float) -> list[dict]:
    """:func:`~nopath.bench.baselines.brute_force` once (it has no randomness)."""
    from nopath.bench.baselines import brute_force

    scene = load_variant(spec)
    checker = scene.checker()
    grid = _cells(scene, cells)
    prime_kernels()
    peak = PeakMemory()
    with peak:
        res = brute_force(checker, grid, scene.start, scene.goal, budget)
    return [peak.record({**res.to_dict(), "resolution": list(grid.shape)})]


def task_surface(name: str, cells: int) -> dict:
    """:func:`nopath.bench.baselines.separating_surface` of a bundled scene, cached on disk.

    Brute force checks every cell (about 40 s for ``wall4`` at 72^4 here), so the counts
    are kept in ``<cache>/surface`` (the cache of :mod:`nopath.resolution.check`), keyed by the
    scene and the grid.
    """
    from nopath.bench.baselines import separating_surface
    from nopath.resolution.check import cache_key, cached_json

    scene = load_variant((name, 1.0))

    def compute() -> dict:
        surface = separating_surface(scene.checker(), _cells(scene, cells), scene.start, scene.goal)
        return {"scene": name, "cells_per_joint": cells, **surface.to_dict()}

    out, cached = cached_json("surface", cache_key(scene, kind="surface", cells=cells), compute)
    return {**out, "cached": cached}


def task_race(name: str, time_limit: float, seed: int, cells: Cells = None) -> list[dict]:
    """One race (Algorithm 6): RRT-Connect against the detector, OMPL seeded with ``seed``.

    The timed race runs in a process that has raced once before (on the two-link torus),
    so its detector's fork server is already running, as in a planner that answers many
    queries; a cold ``nopath solve`` also pays that server's start, once.
    """
    from nopath.proof.detector import Options
    from nopath.planning.race import race
    _fork_server_ready()
    torus = load_variant((TORUS, 1.0))
    race(torus, 5.0, options=Options(seed=seed, timeout=5.0), seed=seed)
    scene = load_variant((name, 1.0))
    grid = _cells(scene, cells)
    t0 = time.perf_counter()
    res = race(scene, time_limit, grid=grid, options=Options(seed=seed, timeout=time_limit), seed=seed)
    d = res.to_dict()
    d.pop("path", None)
    d.update(seed=seed, wall_s=time.perf_counter() - t0, time_limit=time_limit, resolution=list(grid.shape))
    return [d]


def task_oracle(name: str, time_limit: float, seed: int) -> list[dict]:
    """The oracle's first query on a scene's start and goal, then the same query again.

    Like :func:`task_race`, it runs after a warm-up (two oracle queries on the two-link
    torus), so the detector's fork server is up and the numba kernels are loaded; the
    first query still starts the oracle's own detector process.
    """
    from nopath.proof.detector import Options
    from nopath.planning.oracle import Oracle
    _fork_server_ready()
    torus = load_variant((TORUS, 1.0))
    with Oracle(torus, options=Options(seed=seed, timeout=5.0)) as warm:  # loads the labelling kernels too
        for _ in range(2):
            warm.query(torus.start, torus.goal, 5.0)
    scene = load_variant((name, 1.0))
    with Oracle(scene, options=Options(seed=seed, timeout=time_limit)) as oracle:
        t0 = time.perf_counter()
        first = oracle.query(scene.start, scene.goal, time_limit)
        t1 = time.perf_counter()
        repeat = oracle.query(scene.start, scene.goal, time_limit)
        t2 = time.perf_counter()
    return [{"seed": seed, "first_s": t1 - t0, "repeat_s": t2 - t1, "first_verdict": first.verdict,
             "first_winner": first.winner, "repeat_verdict": repeat.verdict, "repeat_winner": repeat.winner,
             "verdict": repeat.verdict if repeat.verdict == first.verdict else "disagree",
             "resolution": list(oracle.grid.shape)}]


def task_rrt(name: str, time_limit: float, seed: int, cells: Cells = None) -> list[dict]:
    """RRT-Connect alone (:func:`nopath.planning.race.rrt_connect`) with a time budget."""
    from nopath.planning.race import rrt_connect

    scene = load_variant((name, 1.0))
    grid = _cells(scene, cells)
    t0 = time.perf_counter()
    status, path, seconds = rrt_connect(scene, time_limit, grid=grid, seed=seed)
    # wall_s counts what race() counts too: the collision checker's construction and OMPL's setup
    return [{"status": status, "time_s": seconds, "wall_s": time.perf_counter() - t0, "solved": path is not None,
             "seed": seed, "time_limit": time_limit, "resolution": list(grid.shape)}]


def task_scaling(name: str, cells: int, scipy_max_cells: int, repeats: int, sweep: bool = True) -> list[dict]:
    """One start/goal connectivity check on the default strategy's final bitmap (seed 0).

    With ``sweep=False`` the detector runs without its prefix sweep, so that the bitmap
    is the one Algorithm 1's loop leaves (on S5 the sweep proves infeasibility before
    any cell of the full grid is checked, leaving it all but empty).

    Times :class:`~nopath.proof.segmentation.RunSegmenter` on the boolean mask and, as the
    detector calls it, on the state array (``run_state``; best of ``repeats`` each) and, on
    grids of at most ``scipy_max_cells`` cells, :func:`~nopath.proof.segmentation.scipy_connected`
    (best of ``repeats``).
    """
    from nopath.cspace.bitmap import BLOCKED
    from nopath.proof.segmentation import RunSegmenter, scipy_connected

    scene = load_variant((name, 1.0))
    grid = _cells(scene, cells)
    prime_kernels(ndim=grid.ndim)
    det, res = _final_bitmap(scene, grid, sweep)
    free = det.bitmap.passable()
    s, g = det.start_cell, det.goal_cell
    free[s] = free[g] = True
    seg = RunSegmenter(grid.shape, grid.wraps)
    out = {"scene": name, "cells_per_joint": cells, "cells": grid.size, "verdict": res.verdict, "sweep": sweep,
           "blocked_fraction": float(np.count_nonzero(det.bitmap.state == BLOCKED)) / grid.size,
           "detector_s": res.time_s, "collision_checks": res.collision_checks}
    for label, fn, run in (("run_union_find", lambda: seg.connected(free, s, g), True),
                           ("run_state", lambda: seg.connected_state(det.bitmap.state, s, g), True),
                           ("scipy_label", lambda: scipy_connected(free, grid.wraps, s, g),
                            grid.size <= scipy_max_cells)):
        if not run:
            out[label + "_s"] = None
            continue
        out[label + "_s"], out[label + "_peak_mb"], out[label + "_connected"] = _best_of(fn, repeats)
    return [out]


def _final_bitmap(scene: Scene, grid: Grid, sweep: bool) -> tuple[Detector, Result]:
    """The default strategy's detector (seed 0) after its run, and its result.

    It is built directly, not through :func:`nopath.prove_problem`: the timings need its
    bitmap, and ``sweep=False`` turns its prefix sweep off.
    """
    from nopath.proof.detector import DefaultTuning, Detector, Options

    tuning = DefaultTuning() if sweep else DefaultTuning(prefix_sweep_cells=0)
    det = Detector(scene.checker(), grid, scene.start, scene.goal, Options(seed=0, timeout=600.0, tuning=tuning))
    return det, det.run()


def _best_of(fn: Callable[[], bool], repeats: int) -> tuple[float, float, bool]:
    """Best time (s) of ``repeats`` calls of ``fn``, the last call's peak memory (MB) and its answer."""
    best, conn = float("inf"), None
    peak = PeakMemory()
    for _ in range(repeats):
        with peak:
            t0 = time.perf_counter()
            conn = fn()
            best = min(best, time.perf_counter() - t0)
    return best, round(peak.mb, 2), bool(conn)


def task_ompl(names: list[str], cells: Cells, runs: int, time_limit: float, logs: list[str]) -> list[dict]:
    """nopath's :class:`~nopath.planning.ompl_planner.InfeasibilityPlanner` against RRT-Connect in
    ``ompl.tools.Benchmark``, one experiment (one log file) per scene."""
    from ompl import geometric as og
    from ompl import tools as ot

    from nopath.planning.ompl_planner import BenchmarkRecorder, InfeasibilityPlanner, quiet_ompl
    from nopath.planning.ompl_space import JointSpace

    quiet_ompl()
    prime_kernels()
    out = []
    for name, logfile in zip(names, logs):
        scene = load_variant((name, 1.0))
        grid = _cells(scene, cells)
        checker = scene.checker()
        space = JointSpace(grid)
        si, validity = space.space_information(checker)
        ss = space.simple_setup(si, scene.start, scene.goal)
        bench = ot.Benchmark(ss, f"nopath-{name}")
        bench.addPlanner(InfeasibilityPlanner(si, space, checker))
        bench.addPlanner(og.RRTConnect(si))
        recorder = BenchmarkRecorder()
        bench.setPostRunEvent(recorder.post_run)
        bench.benchmark(ot.Request(float(time_limit), 4096.0, int(runs), 0.05, False, False, False))
        recorder.save(bench, logfile)
        for planner, props in recorder.runs.items():
            out.append({"scene": name, "planner": planner, "runs": len(props), "log": logfile,
                        "proven": sum(p["infeasibility proven BOOLEAN"] == "1" for p in props)})
        del validity
    return out
