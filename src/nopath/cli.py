"""The ``nopath`` command line: ``check``, ``solve``, ``plot``, ``resolution`` and ``bench``.

Exit codes: 0 a verdict was reached (infeasible or feasible), 3 unknown (time ran
out, or the grid is too coarse), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from pathlib import Path

from nopath.proof.detector import STRATEGIES, Detector, Options, Result
from nopath.exceptions import NopathError

__all__ = ["main"]

EXIT_DECIDED, EXIT_BAD_INPUT, EXIT_UNKNOWN = 0, 2, 3


class _Progress:
    """One status line on stderr, rewritten in place on a terminal."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self._last = 0.0

    def __call__(self, res: Result) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not self.tty and now - self._last < 1.0:
            return
        self._last = now
        line = (f"iteration {res.iterations}: {res.collision_checks:,} checks, "
                f"{res.time_s:.2f} s (segmentation {res.segmentation_time_s:.2f} s)")
        sys.stderr.write(("\r" + line + "\033[K") if self.tty else line + "\n")
        sys.stderr.flush()

    def level(self, report) -> None:
        """One line per quotient-ladder level (:class:`nopath.quotient.LevelReport`)."""
        if not self.enabled:
            return
        dims = "x".join(map(str, report.grid.shape))
        sys.stderr.write(("\r\033[K" if self.tty else "") + f"level k = {report.k} ({dims} cells): "
                         f"{report.verdict} in {report.time_s:.2f} s, {report.checks:,} checks\n")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\n")


def _resolution(value: str):
    if value == "auto":
        return value
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of cells per joint or 'auto', got '{value}'") from None


def _add_grid_args(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--resolution", type=_resolution, metavar="N|auto",
                   help="cells per active joint (overrides the scene), or 'auto': the grid from delta* "
                        "(Algorithm 4) with a safety factor of 0.9")
    g.add_argument("--step", type=float, metavar="DEG", help="cell width of revolute joints in degrees")


def _grid(scene, args, check_memory: bool = True):
    """The grid the command line asks for; ``--resolution auto`` runs Algorithm 4 first.

    ``check_memory=False`` for the quotient ladder, which checks each level's grid itself.
    """
    if args.resolution != "auto":
        return scene.grid(args.resolution, args.step)
    from nopath.resolution.delta import DeltaOptions, auto_cells, delta_star

    report = delta_star(scene, "algorithm4", DeltaOptions(seed=getattr(args, "seed", 0)))
    grid = scene.grid(auto_cells(scene, report))
    if check_memory:
        grid.check_fits(3, what=f"bitmap at a step of {report.safety:g} x delta* = {report.safety * report.delta_deg:.2f} deg")
    logging.getLogger("nopath").info("--resolution auto: delta* = %.2f deg -> %s cells", report.delta_deg,
                                     "x".join(map(str, grid.shape)))
    return grid


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="nopath", description="Prove that a motion plan does not exist, or find one.")
    p.add_argument("-v", "--verbose", action="store_true", help="log what the library does")
    sub = p.add_subparsers(dest="command", required=True)

    c = sub.add_parser("check", help="run the infeasibility detector (paper, Algorithm 1) on a scene")
    c.add_argument("scene", help="scene YAML file")
    _add_grid_args(c)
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

    so = sub.add_parser("solve", help="race RRT-Connect against the detector (paper, Algorithm 6)")
    so.add_argument("scene", help="scene YAML file")
    _add_grid_args(so)
    so.add_argument("--time-limit", type=float, default=60.0, metavar="SEC", help="time budget in s (default 60)")
    so.add_argument("--ns", type=int, default=100, help="C-obstacle samples per iteration (default 100)")
    so.add_argument("--d", type=int, default=5, help="neighbours checked per colliding sample (default 5)")
    so.add_argument("--seed", type=int, default=0, help="random seed of both sides (default 0)")
    so.add_argument("--json", action="store_true", help="print one JSON object instead of text")

    pl = sub.add_parser("plot", help="draw a scene: C-space (or a 2-D slice through the start) and workspace")
    pl.add_argument("scene", help="scene YAML file")
    pl.add_argument("--out", required=True, help="output PNG file")
    _add_grid_args(pl)
    pl.add_argument("--axes", type=int, nargs=2, default=(0, 1), metavar=("I", "J"),
                    help="active joints of the C-space slice (default 0 1)")

    r = sub.add_parser("resolution", help="delta* (paper, Algorithm 4 and eq. delta_star) and the grid it implies")
    from nopath.resolution.delta import add_arguments as add_resolution_arguments

    add_resolution_arguments(r)

    b = sub.add_parser("bench", help="benchmark harness: tables side by side with the paper")
    from nopath.bench.harness import add_arguments

    add_arguments(b)
    return p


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


def _check(args) -> int:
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
    from nopath.quotient import LADDER_ABOVE

    use_ladder = args.max_k is not None or (n > LADDER_ABOVE and not args.no_ladder)
    grid = _grid(scene, args, check_memory=not use_ladder)
    delta = None if args.no_delta_check or args.resolution == "auto" else _delta_check(scene, grid)
    progress = _Progress(enabled=not args.json)
    try:
        if use_ladder:
            from nopath.quotient import LadderOptions, ladder

            lopts = LadderOptions(max_k=args.max_k, timeout=args.timeout, detector=options)
            res = ladder(scene, lopts, grid=grid, progress=progress.level, iteration=progress)
        else:
            detector = Detector(scene.checker(args.threads), grid, scene.start, scene.goal, options)
            res = detector.run(progress)
    finally:
        progress.close()
    extra = {} if delta is None else delta.to_dict()
    if use_ladder:
        payload = _ladder_dict(res, scene, grid, options)
    else:
        payload = res.to_dict()
    if args.json:
        print(json.dumps({"scene": args.scene, **payload, **extra}))
    elif use_ladder:
        _print_ladder(args.scene, res, grid)
    else:
        _print_text(args.scene, res)
    return EXIT_DECIDED if res.decided else EXIT_UNKNOWN


def _delta_check(scene, grid):
    from nopath.resolution.check import compare

    check = compare(scene, grid)
    if check is not None and check.too_coarse:
        print(f"nopath: warning: {check.message()}", file=sys.stderr)
    return check


def _ladder_dict(res, scene, grid, options: Options) -> dict:
    """The ladder's JSON: the detector's keys (summed over levels, full grid) plus the levels."""
    return {**res.summary(grid, scene.start, scene.goal, options).to_dict(), "proved_at": res.proved_at,
            "levels": [lv.to_dict() for lv in res.levels]}


def _print_ladder(scene_path: str, res, grid) -> None:
    dims = "x".join(str(c) for c in grid.shape)
    print(f"{scene_path}: {res.verdict.upper()}")
    print(f"  reason:           {res.reason}")
    print(f"  grid:             {dims} (quotient ladder over the first k joints)")
    for lv in res.levels:
        print(f"  k = {lv.k}: {'x'.join(map(str, lv.grid.shape)):<16} {lv.verdict:<11} {lv.time_s:7.3f} s  "
              f"{lv.checks:>9,} checks")
    print(f"  time:             {res.time_s:.3f} s")


def _solve(args) -> int:
    from nopath.planning.race import race
    from nopath.model.scene import load_scene
    from nopath.planning.worker import warm_up

    warm_up()  # the detector's fork server imports nopath while this process loads the scene
    if not args.time_limit > 0:
        raise NopathError(f"--time-limit must be positive (s), got {args.time_limit}")
    try:
        options = Options(ns=args.ns, d=args.d, seed=args.seed, timeout=args.time_limit)
    except ValueError as exc:
        raise NopathError(str(exc)) from exc
    scene = load_scene(args.scene)
    grid = _grid(scene, args)
    res = race(scene, args.time_limit, grid=grid, options=options, seed=args.seed)
    if args.json:
        print(json.dumps({"scene": args.scene, **res.to_dict()}))
    else:
        print(f"{args.scene}: {res.verdict.upper()} ({'no one decided' if res.winner is None else res.winner + ' won'})")
        print(f"  time:          {res.time_s:.3f} s (RRT-Connect ran {res.rrt_time_s:.3f} s: {res.rrt_status})")
        if res.path is not None:
            print(f"  path:          {len(res.path)} configurations")
        if res.detector is not None:
            d = res.detector
            print(f"  detector:      {d.verdict} after {d.iterations} iterations, {d.collision_checks:,} checks "
                  f"on {'x'.join(map(str, d.resolution))} cells")
        print(f"  RRT-Connect collisions sent to the detector: {res.hints:,}")
    return EXIT_DECIDED if res.winner is not None else EXIT_UNKNOWN


def _plot(args) -> int:
    from nopath.plot import plot_scene
    from nopath.model.scene import load_scene

    scene = load_scene(args.scene)
    grid = _grid(scene, args)
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise NopathError(f"--out must name a .png file, got '{args.out}'")
    for a in args.axes:
        if not 0 <= a < grid.ndim:
            raise NopathError(f"--axes {a} is not an active joint index; valid: 0..{grid.ndim - 1}")
    if args.axes[0] == args.axes[1]:
        raise NopathError("--axes needs two different joints")
    plot_scene(scene, grid, out, axes=tuple(args.axes))
    print(f"wrote {out}")
    return EXIT_DECIDED


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``nopath`` console script."""
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        if args.command == "check":
            return _check(args)
        if args.command == "plot":
            return _plot(args)
        if args.command == "solve":
            return _solve(args)
        if args.command == "resolution":
            from nopath.resolution.delta import run as run_resolution

            return run_resolution(args)
        from nopath.bench.harness import run as run_bench

        return run_bench(args)
    except NopathError as exc:
        print(f"nopath: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("nopath: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
