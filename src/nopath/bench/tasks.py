"""The measured work of ``nopath bench``: each task runs in a child process of its own.

A task is a module-level function that rebuilds its scene in the child, runs a list
of trials and returns one JSON-ready dict per trial. :func:`in_child` starts it from
a ``forkserver`` (a fresh process, so no OpenMP state of the parent is forked, and
OMPL's process-wide seed can be set once per task), waits for its answer and
re-raises its errors as :class:`BenchError`.

**Peak memory.** Before each trial the child resets its kernel high-water mark of
resident memory (``echo 5 > /proc/self/clear_refs``, Linux) and reads its resident
set ``VmRSS``; after the trial it reads ``VmHWM``. ``peak_rss_mb`` is the
difference: the most memory the trial held at once beyond what the process held
before it (scene, robot model, imported libraries), C++ and numba allocations
included. Where ``clear_refs`` cannot be written, the child's ``ru_maxrss`` minus
its resident set before the first trial is reported instead (``peak_method``
``"ru_maxrss"``), which is exact for the first trial of a task and an upper bound
(never an underestimate) for the trials after it.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import resource
import time
import traceback
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from nopath.exceptions import NopathError

__all__ = [
    "BenchError",
    "in_child",
    "load_variant",
    "obstacle_volume",
    "scaled_obstacles",
    "scenes_dir",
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


class BenchError(NopathError, RuntimeError):
    """A benchmark task failed, or its child process died."""


def scenes_dir() -> Path:
    """The bundled scenes: the repository's ``data/scenes`` (editable install) or ``./data/scenes``."""
    for cand in (Path(__file__).resolve().parents[3] / "data" / "scenes", Path.cwd() / "data" / "scenes"):
        if cand.is_dir():
            return cand
    return Path.cwd() / "data" / "scenes"


# -- child processes --------------------------------------------------------------------------
_CTX = None


def _context():
    global _CTX
    if _CTX is None:
        _CTX = mp.get_context("forkserver")
        _CTX.set_forkserver_preload(["nopath.bench.tasks", "nopath.proof.detector", "nopath.model.scene"])
    return _CTX


def _child_entry(conn, fn: Callable, args: tuple) -> None:
    try:
        conn.send(("ok", fn(*args)))
    except BaseException as exc:  # report everything to the parent, which re-raises
        conn.send(("error", f"{type(exc).__name__}: {exc}", traceback.format_exc()))
    finally:
        conn.close()


def in_child(fn: Callable, *args, limit: float | None = None) -> Any:
    """Run ``fn(*args)`` in a fresh child process and return its result.

    Args:
        fn: A module-level function (it is sent to the child by name).
        args: Picklable arguments.
        limit: Wall-clock limit (s) after which the child is killed.

    Raises:
        BenchError: The task raised (its message is passed on), died, or passed ``limit``.
    """
    ctx = _context()
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child_entry, args=(child, fn, args), name=f"nopath-bench-{fn.__name__}")
    proc.start()
    child.close()
    try:
        if not parent.poll(limit):
            raise BenchError(f"task {fn.__name__} passed its limit of {limit:g} s and was stopped")
        try:
            msg = parent.recv()
        except EOFError:
            proc.join(5.0)
            raise BenchError(f"task {fn.__name__} died (exit code {proc.exitcode})") from None
    finally:
        parent.close()
        proc.join(5.0)
        if proc.is_alive():
            proc.kill()
            proc.join()
    if msg[0] == "error":
        log.debug("task %s failed in the child:\n%s", fn.__name__, msg[2])
        raise BenchError(f"task {fn.__name__} failed: {msg[1]}")
    return msg[1]


# -- peak memory ------------------------------------------------------------------------------
def _status_kb(key: str) -> int | None:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


class _Peak:
    """Peak resident memory of one trial beyond the resident set before it (see the module docstring)."""

    def __init__(self) -> None:
        self.method = "VmHWM"
        try:
            with open("/proc/self/clear_refs", "w", encoding="ascii") as fh:
                fh.write("5")
        except OSError:
            self.method = "ru_maxrss"
        self.base_kb = _status_kb("VmRSS") or resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    def __enter__(self) -> "_Peak":
        if self.method == "VmHWM":
            with open("/proc/self/clear_refs", "w", encoding="ascii") as fh:
                fh.write("5")
            self.before_kb = _status_kb("VmRSS") or 0
        else:
            self.before_kb = self.base_kb
        return self

    def __exit__(self, *exc) -> None:
        peak = (_status_kb("VmHWM") if self.method == "VmHWM" else None) or \
            resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        self.mb = max(0, peak - self.before_kb) / 1024.0

    def record(self, out: dict) -> dict:
        out["peak_rss_mb"] = round(self.mb, 2)
        out["peak_method"] = self.method
        return out


# -- scenes and obstacle variants ---------------------------------------------------------------
def obstacle_volume(ob) -> float:
    """Volume of an obstacle (m^3); meshes count their bounding box."""
    if ob.shape == "box":
        return float(np.prod(ob.size))
    if ob.shape == "sphere":
        return 4.0 / 3.0 * np.pi * ob.radius ** 3
    if ob.shape == "cylinder":
        return np.pi * ob.radius ** 2 * ob.length
    if ob.shape == "capsule":
        return np.pi * ob.radius ** 2 * ob.length + 4.0 / 3.0 * np.pi * ob.radius ** 3
    geom = ob.collision_geometry()
    geom.computeLocalAABB()
    box = geom.aabb_local
    return float(np.prod(np.asarray(box.max_) - np.asarray(box.min_)))


def scaled_obstacles(obstacles, factor: float) -> tuple:
    """The obstacles thinned or thickened so that each one's volume is ``factor`` times its own.

    Each obstacle keeps its centre and pose. A box keeps its longest edge and scales its
    two shorter edges by ``sqrt(factor)`` (the bars of S3's frame get thicker or
    thinner, not longer); cylinders scale their radius by ``sqrt(factor)``, spheres by
    ``factor^(1/3)``; a mesh scales uniformly by ``factor^(1/3)``. A capsule scales its
    radius so that its volume is exactly ``factor`` times its own.

    Raises:
        BenchError: ``factor`` is not positive.
    """
    if not factor > 0:
        raise BenchError(f"obstacle volume factor must be positive, got {factor!r}")
    out = []
    for ob in obstacles:
        if ob.shape == "box":
            size = np.asarray(ob.size, dtype=float)
            keep = int(np.argmax(size))
            new = np.where(np.arange(3) == keep, size, size * np.sqrt(factor))
            out.append(replace(ob, size=tuple(float(v) for v in new)))
        elif ob.shape == "sphere":
            out.append(replace(ob, radius=ob.radius * factor ** (1.0 / 3.0)))
        elif ob.shape == "cylinder":
            out.append(replace(ob, radius=ob.radius * np.sqrt(factor)))
        elif ob.shape == "capsule":
            target = factor * obstacle_volume(ob)
            lo, hi = 0.0, ob.radius * max(2.0, factor)
            for _ in range(60):  # volume grows monotonically with the radius
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if obstacle_volume(replace(ob, radius=mid)) < target else (lo, mid)
            out.append(replace(ob, radius=0.5 * (lo + hi)))
        else:
            s = factor ** (1.0 / 3.0)
            out.append(replace(ob, scale=tuple(float(v) * s for v in ob.scale)))
    return tuple(out)


def load_variant(spec: tuple[str, float]):
    """A bundled scene by ``(name, obstacle volume factor)``; factor 1 is the scene as bundled."""
    from nopath.model.scene import load_scene

    name, factor = spec
    path = scenes_dir() / f"{name}.yaml"
    if not path.is_file():
        raise BenchError(f"no bundled scene '{name}' in {scenes_dir()}")
    scene = load_scene(path)
    if factor != 1.0:
        scene = scene.with_obstacles(scaled_obstacles(scene.obstacles, factor))
    return scene


def _warm_up(astar: bool = False, ndim: int | None = None) -> None:
    """Load the numba kernels (from numba's cache) before the first timed trial: on the
    two-link torus with the real checker, and on synthetic problems of ``ndim`` joints
    (:func:`nopath.planning.priming.prime`)."""
    from nopath.bench.baselines import AStarDetector
    from nopath.proof.detector import Detector, Options
    from nopath.planning.priming import prime

    if ndim is not None and ndim >= 2:
        prime(ndims=(min(ndim, 5),))  # beyond 5 joints the synthetic problems take seconds

    scene = load_variant(("two_link_torus", 1.0))
    checker = scene.checker(1)
    for strategy in ("default", "paper"):
        Detector(checker, scene.grid(12), scene.start, scene.goal, Options(strategy=strategy)).run()
    if astar:
        AStarDetector(checker, scene.grid(12), scene.start, scene.goal, Options(strategy="paper")).run()


def _cells(scene, cells):
    return scene.grid(cells if cells is None or isinstance(cells, int) else tuple(cells))


# -- tasks --------------------------------------------------------------------------------------
def task_detector(spec: tuple[str, float], cells, options: list, threads: int | None = None,
                  method: str = "detector") -> list[dict]:
    """Algorithm 1 (or its A* variant) once per entry of ``options``.

    Args:
        spec: Scene name and obstacle volume factor (:func:`load_variant`).
        cells: Cells per joint (int or tuple), or ``None`` for the scene's own.
        options: One :class:`~nopath.proof.detector.Options` per trial.
        threads: Collision-check threads (``None``: all cores).
        method: ``"detector"`` or ``"astar"`` (:class:`~nopath.bench.baselines.AStarDetector`).
    """
    from nopath.bench.baselines import AStarDetector
    from nopath.proof.detector import Detector

    scene = load_variant(spec)
    grid = _cells(scene, cells)
    _warm_up(astar=method == "astar", ndim=grid.ndim)
    cls = AStarDetector if method == "astar" else Detector
    peak = _Peak()
    out = []
    for opts in options:
        # a fresh checker per trial: one remembers group answers per grid
        # (LinkwiseChecker.first_hits_cells), which would speed up later seeds
        checker = scene.checker(threads)
        with peak:
            t0 = time.perf_counter()
            det = cls(checker, grid, scene.start, scene.goal, opts)
            setup = time.perf_counter() - t0
            res = det.run()
        d = res.to_dict()
        d.pop("path", None)
        d.update(ns=opts.ns, d=opts.d, threads=checker.threads, setup_s=setup, method=method)
        if method == "astar":
            d["astar_expanded"] = det.expanded
        out.append(peak.record(d))
        log.info("%s %s %s seed %d: %s in %.3f s", spec[0], grid.shape, opts.strategy, opts.seed, res.verdict,
                 res.time_s)
    return out


def task_brute_force(spec: tuple[str, float], cells, budget: float) -> list[dict]:
    """:func:`~nopath.bench.baselines.brute_force` once (it has no randomness)."""
    from nopath.bench.baselines import brute_force

    scene = load_variant(spec)
    checker = scene.checker()
    grid = _cells(scene, cells)
    _warm_up()
    peak = _Peak()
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


def task_ladder(name: str, cells: int, seeds: list[int], timeout: float, strategy: str = "default") -> list[dict]:
    """The quotient ladder (:func:`nopath.quotient.ladder`) once per seed."""
    from nopath.proof.detector import Options
    from nopath.quotient import LadderOptions, ladder

    scene = load_variant((name, 1.0))
    _warm_up(ndim=len(scene.start))
    peak = _Peak()
    out = []
    for seed in seeds:
        with peak:
            res = ladder(scene, LadderOptions(cells=cells, timeout=timeout,
                                              detector=Options(seed=seed, strategy=strategy)))
        levels = [{k: v for k, v in lv.to_dict().items() if k != "detector"} for lv in res.levels]
        out.append(peak.record({"verdict": res.verdict, "proved_at": res.proved_at, "time_s": res.time_s,
                                "seed": seed, "cells": cells, "levels": levels, "strategy": strategy,
                                "collision_checks": sum(lv["checks"] for lv in levels)}))
    return out


def task_race(name: str, time_limit: float, seed: int, cells=None) -> list[dict]:
    """One race (Algorithm 6): RRT-Connect against the detector, OMPL seeded with ``seed``.

    The timed race runs in a process that has raced once before (on the two-link torus),
    so its detector's fork server is already running, as in a planner that answers many
    queries; a cold ``nopath solve`` also pays that server's start, once.
    """
    from nopath.proof.detector import Options
    from nopath.planning.race import race
    from nopath.planning.worker import warm_up

    warm_up()
    torus = load_variant(("two_link_torus", 1.0))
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
    from nopath.planning.worker import warm_up

    warm_up()
    torus = load_variant(("two_link_torus", 1.0))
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


def task_rrt(name: str, time_limit: float, seed: int, cells=None) -> list[dict]:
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
    from nopath.proof.detector import Detector, Options
    from nopath.proof.segmentation import RunSegmenter, scipy_connected

    scene = load_variant((name, 1.0))
    grid = _cells(scene, cells)
    _warm_up(ndim=grid.ndim)
    det = Detector(scene.checker(), grid, scene.start, scene.goal, Options(seed=0, timeout=600.0))
    if not sweep:
        det.PREFIX_SWEEP_CELLS = 0
    res = det.run()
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
        best, conn = float("inf"), None
        peak = _Peak()
        for _ in range(repeats):
            with peak:
                t0 = time.perf_counter()
                conn = fn()
                best = min(best, time.perf_counter() - t0)
        out[label + "_s"] = best
        out[label + "_peak_mb"] = round(peak.mb, 2)
        out[label + "_connected"] = bool(conn)
    return [out]


def task_ompl(names: list[str], cells, runs: int, time_limit: float, logs: list[str]) -> list[dict]:
    """nopath's :class:`~nopath.planning.ompl_planner.InfeasibilityPlanner` against RRT-Connect in
    ``ompl.tools.Benchmark``, one experiment (one log file) per scene."""
    from ompl import geometric as og
    from ompl import tools as ot

    from nopath.planning.ompl_planner import BenchmarkRecorder, InfeasibilityPlanner, quiet_ompl
    from nopath.planning.ompl_space import JointSpace

    quiet_ompl()
    _warm_up()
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
