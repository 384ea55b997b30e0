"""``nopath check``: a proof on a scene (paper, Algorithm 1, or the quotient ladder)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from nopath.cli.common import EXIT_DECIDED, EXIT_UNKNOWN, Progress, add_grid_args, grid_from_args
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
    if res.path is not None:
        print(f"  witness path:     {len(res.path)} configurations")


def run(args: argparse.Namespace) -> int:
    from nopath.model.scene import load_scene

    try:
        options = Options(ns=args.ns, d=args.d, seed=args.seed, timeout=args.timeout,
                          strategy=args.strategy, threads=args.threads)
    except ValueError as exc:
        raise NopathError(str(exc)) from exc
    if args.threads is not None and args.threads < 1:
        raise NopathError(f"--threads must be at least 1, got {args.threads}")
    if args.max_k is not None and args.no_ladder:
        raise NopathError("--max-k runs the quotient ladder; it cannot be combined with --no-ladder")
    scene = load_scene(args.scene)
    n = scene.robot.ndim
    if args.max_k is not None and not 1 <= args.max_k <= n:
        raise NopathError(f"--max-k must be from 1 to {n} (the active joints of '{args.scene}'), got {args.max_k}")
    from nopath.prove import prove

    use_ladder = uses_ladder(n, False if args.no_ladder else None, args.max_k)
    grid = grid_from_args(scene, args, check_memory=not use_ladder)
    delta = None if args.no_delta_check or args.resolution == "auto" else _delta_check(scene, grid)
    progress = Progress(enabled=not args.json)
    try:
        res = prove(scene, grid=grid, options=options, ladder=use_ladder, max_k=args.max_k, progress=progress,
                    level_progress=progress.level)
    finally:
        progress.close()
    extra = {} if delta is None else delta.to_dict()
    if args.json:
        print(json.dumps({"scene": args.scene, **res.to_dict(), **extra}))
    elif res.ladder:
        _print_ladder(args.scene, res, grid)
    else:
        _print_text(args.scene, res)
    return EXIT_DECIDED if res.decided else EXIT_UNKNOWN


def _delta_check(scene: Scene, grid: Grid) -> ResolutionCheck | None:
    from nopath.resolution.check import compare

    check = compare(scene, grid)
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
