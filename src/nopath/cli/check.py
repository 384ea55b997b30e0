"""``nopath check``: a proof on a scene (paper, Algorithm 1, or the quotient ladder).

**The budget.** ``--timeout T`` (s) starts once the scene is loaded and its grid chosen
(imports, scene loading, building its collision checker, loading the detector's compiled
kernels and, with ``--resolution auto``, the delta* estimate that chooses the grid are
start-up) and covers everything after it: the proof, and the delta*
comparison (:func:`nopath.resolution.check.compare`). A cached delta* is read before
the proof, so its warning comes first; a missing one is estimated after the proof
with what is left of ``T`` and, if that runs out, not compared at all (a note on
stderr, ``"delta_star_deg": null`` and ``delta_star_skipped`` in JSON). ``--json``
reports ``startup_s``, the wall time (s) from the start of the process to the start
of the budget (Linux; ``null`` elsewhere), so that the answer's wall time can be
checked against ``startup_s + T`` (``nopath bench --suite budgets`` does).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import TYPE_CHECKING

from nopath.cli.common import EXIT_DECIDED, EXIT_UNKNOWN, Progress, add_grid_args, load_kernels, proof_grid
from nopath.exceptions import NopathError
from nopath.proof.detector import STRATEGIES, Options
from nopath.prove import uses_ladder
from nopath.verdict import Result

if TYPE_CHECKING:
    from nopath.cspace.grid import Grid
    from nopath.model.scene import Scene
    from nopath.resolution.check import ResolutionCheck

__all__ = ["add_arguments", "run"]


def add_arguments(c: argparse.ArgumentParser) -> None:
    """The arguments of ``nopath check``."""
    c.add_argument("scene", help="scene YAML file")
    add_grid_args(c)
    c.add_argument("--ns", type=int, default=100, help="C-obstacle samples per iteration (default 100)")
    c.add_argument("--d", type=int, default=5, help="neighbours checked per colliding sample (default 5)")
    c.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    c.add_argument("--timeout", type=float, default=60.0, metavar="SEC", help="time budget in s (default 60)")
    c.add_argument("--strategy", choices=sorted(STRATEGIES), default="default", help="sampling/segmentation strategy")
    c.add_argument("--threads", type=int, default=None, help="collision-check threads (default: all cores)")
    c.add_argument("--max-k", type=int, default=None, metavar="K",
                   help="quotient ladder: try joints 1..k for k = 1..K and stop at the first proof (default: "
                        "the ladder runs on robots with more than 5 active joints, up to all of them)")
    c.add_argument("--no-ladder", action="store_true", help="run on the full grid even with more than 5 joints")
    c.add_argument("--no-delta-check", action="store_true",
                   help="do not compare the grid step with delta* (Algorithm 4, cached per scene)")
    c.add_argument("--certify", action="store_true",
                   help="also certify the verdict for the continuous C-space (distance bounds per cell)")
    c.add_argument("--clearance", type=float, default=0.0, metavar="M",
                   help="with --certify: prove that no path keeps this clearance (m) (default 0: collision)")
    c.add_argument("--certificate", default=None, metavar="FILE",
                   help="with --certify: write a certified verdict's proof to FILE (JSON) for `nopath verify`")
    c.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def _print_text(scene_path: str, res: Result) -> None:
    dims = "x".join(str(c) for c in res.resolution)
    print(f"{scene_path}: {res.verdict.upper()}")
    print(f"  reason:           {res.reason}")
    print(f"  grid:             {dims} = {res.cells:,} cells ({res.strategy} strategy, seed {res.seed})")
    print(f"  iterations:       {res.iterations}")
    print(f"  collision checks: {res.collision_checks:,} ({res.collision_checks / res.cells:.2%} of the cells)")
    print(f"  SpeedUp blocked:  {res.speedup_blocked:,} cells")
    print(f"  time:             {res.time_s:.3f} s (sampling {res.sampling_time_s:.3f} s, "
          f"segmentation {res.segmentation_time_s:.3f} s)")
    if res.path is not None and res.path_verified:
        print(f"  witness path:     {len(res.path)} configurations, collision-free every half cell")
    elif res.path is not None:
        print(f"  grid path:        {len(res.path)} configurations (cell centres), NOT verified collision-free "
              "between cells: the half-cell check along it found a collision")
    _print_certification(res)


def _print_certification(res: Result) -> None:
    if res.certified is None:
        return
    print(f"  certified:        {'yes' if res.certified else 'no'}: {res.certify_reason} "
          f"({res.distance_queries:,} distance queries)")


def process_age() -> float | None:
    """Wall time (s) since this process started, from ``/proc`` (Linux; 10 ms ticks), else ``None``."""
    try:
        with open("/proc/self/stat", encoding="ascii") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22: start time after boot, in ticks
        return max(0.0, time.clock_gettime(time.CLOCK_BOOTTIME) - started)
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def _threads(requested: int | None) -> int | None:
    """``--threads``, capped at the cores this process may use (with a warning).

    The verdict does not depend on the thread count, but every thread holds its own copy
    of each collision pool (about 250 MB per thread on the Kinova scenes), and threads
    beyond the cores only add memory: a count tuned on a larger machine should still run.
    """
    from nopath.model.collision import default_threads

    cores = default_threads()
    if requested is not None and requested > cores:
        print(f"nopath: warning: --threads {requested} is more than the {cores} cores this process may use; "
              f"using {cores}", file=sys.stderr)
        return cores
    return requested


def run(args: argparse.Namespace) -> int:
    from nopath.model.scene import load_scene

    if args.threads is not None and args.threads < 1:
        raise NopathError(f"--threads must be at least 1, got {args.threads}")
    try:
        options = Options(ns=args.ns, d=args.d, seed=args.seed, timeout=args.timeout,
                          strategy=args.strategy, threads=_threads(args.threads))
    except ValueError as exc:
        raise NopathError(str(exc)) from exc
    if not (math.isfinite(args.clearance) and args.clearance >= 0):
        raise NopathError(f"--clearance must be a finite distance >= 0 (m), got {args.clearance}")
    if args.clearance > 0 and not args.certify:
        raise NopathError("--clearance is a certified verdict; give --certify with it")
    if args.certificate is not None and not args.certify:
        raise NopathError("--certificate writes a certified verdict's proof; give --certify with it")
    if args.max_k is not None and args.no_ladder:
        raise NopathError("--max-k runs the quotient ladder; it cannot be combined with --no-ladder")
    scene = load_scene(args.scene)
    n = scene.robot.ndim
    if args.max_k is not None and not 1 <= args.max_k <= n:
        raise NopathError(f"--max-k must be from 1 to {n} (the active joints of '{args.scene}'), got {args.max_k}")
    from nopath.prove import prove

    use_ladder = uses_ladder(n, False if args.no_ladder else None, args.max_k)
    grid = proof_grid(scene, args, options, ladder=use_ladder, max_k=args.max_k)
    checker = scene.checker(options.threads)  # the scene's collision model: start-up, like its meshes
    load_kernels(grid)
    t_budget, startup = time.perf_counter(), process_age()  # the budget starts here
    compare_delta = not (args.no_delta_check or args.resolution == "auto")
    # a deadline already past reads the cache only: a cached warning comes before the proof
    delta = _delta_check(scene, grid, deadline=time.perf_counter()) if compare_delta else None
    progress = Progress(enabled=not args.json)
    run_proof = prove
    if args.certificate is not None:  # the same proof, keeping what the certificate needs, and writing it
        from nopath.cli.verify import prove_writing

        run_proof = prove_writing(args.scene, args.certificate)
    try:
        res = run_proof(scene, grid=grid, options=options, ladder=use_ladder,
                    max_k=args.max_k, progress=progress, level_progress=progress.level, checker=checker,
                    certify=args.certify, clearance=args.clearance)
    finally:
        progress.close()
    if delta is not None and delta.skipped:  # not cached: estimate it with what is left of the budget
        delta = _delta_check(scene, grid, deadline=t_budget + args.timeout)
        if delta is not None and delta.skipped:
            print(f"nopath: note: grid not compared with delta*: {delta.skipped}", file=sys.stderr)
    extra = {} if delta is None else delta.to_dict()
    if args.json:
        startup_s = None if startup is None or not math.isfinite(startup) else round(startup, 3)
        print(json.dumps({"scene": args.scene, **res.to_dict(), **extra, "startup_s": startup_s}))
    elif res.ladder:
        _print_ladder(args.scene, res, grid)
    else:
        _print_text(args.scene, res)
    sys.stdout.flush()  # the answer is out now, before the interpreter's shut-down
    return EXIT_DECIDED if res.decided else EXIT_UNKNOWN


def _delta_check(scene: Scene, grid: Grid, *, deadline: float) -> ResolutionCheck | None:
    """:func:`~nopath.resolution.check.compare` by ``deadline`` (``time.perf_counter()``, s); warns on stderr."""
    from nopath.resolution.check import compare

    check = compare(scene, grid, deadline=deadline)
    if check is not None and check.too_coarse:
        print(f"nopath: warning: {check.message()}", file=sys.stderr)
    return check


def _print_ladder(scene_path: str, res: Result, grid: Grid) -> None:
    dims = "x".join(str(c) for c in grid.shape)
    print(f"{scene_path}: {res.verdict.upper()}")
    print(f"  reason:           {res.reason}")
    print(f"  grid:             {dims} (quotient ladder over the first k joints)")
    assert res.levels is not None  # called only for a ladder result (res.ladder)
    for lv in res.levels:
        print(f"  k = {lv.k}: {'x'.join(map(str, lv.grid.shape)):<16} {lv.verdict:<11} {lv.time_s:7.3f} s  "
              f"{lv.checks:>9,} checks")
    print(f"  time:             {res.time_s:.3f} s")
    _print_certification(res)
