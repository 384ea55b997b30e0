"""``nopath solve``: RRT-Connect against the detector (paper, Algorithm 6)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING, Any

from nopath.cli.common import EXIT_DECIDED, EXIT_UNKNOWN, add_grid_args, proof_grid
from nopath.exceptions import NopathError
from nopath.proof.detector import Options

if TYPE_CHECKING:
    from nopath.planning.race import RaceResult

__all__ = ["add_arguments", "ladder_fields", "render", "run"]


def add_arguments(so: argparse.ArgumentParser) -> None:
    """The arguments of ``nopath solve``."""
    so.add_argument("scene", help="scene YAML file")
    add_grid_args(so)
    so.add_argument("--time-limit", type=float, default=60.0, metavar="SEC", help="time budget in s (default 60)")
    so.add_argument("--ns", type=int, default=100, help="C-obstacle samples per iteration (default 100)")
    so.add_argument("--d", type=int, default=5, help="neighbours checked per colliding sample (default 5)")
    so.add_argument("--seed", type=int, default=0, help="random seed of both sides (default 0)")
    so.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def run(args: argparse.Namespace) -> int:
    """Race RRT-Connect against the detector on the scene; print the outcome; the exit code."""
    # The detector's fork server starts only if the first detector slice in this process
    # does not decide (nopath.planning.race): on 2 cores its start-up would slow this one.
    from nopath.cli import EXIT_INTERNAL
    from nopath.model.scene import load_scene
    from nopath.planning.race import race
    from nopath.planning.worker import WorkerError

    if not args.time_limit > 0:
        raise NopathError(f"--time-limit must be positive (s), got {args.time_limit}")
    try:
        options = Options(ns=args.ns, d=args.d, seed=args.seed, timeout=args.time_limit)
    except ValueError as exc:
        raise NopathError(str(exc)) from exc
    scene = load_scene(args.scene)
    from nopath.prove import uses_ladder

    # a robot with more than five joints races the quotient ladder: its full grid is never allocated
    ladder = uses_ladder(scene.robot.ndim)
    grid = proof_grid(scene, args, options, ladder=ladder)
    try:
        res = race(scene, args.time_limit, grid=grid, options=options, seed=args.seed)
    except WorkerError as exc:  # a bug in the detector process (a death is an unknown answer)
        print(f"nopath: internal error: {exc}", file=sys.stderr)
        return EXIT_INTERNAL
    if args.json:
        print(json.dumps({"scene": args.scene, **res.to_dict(), **(ladder_fields(res) if ladder else {})}))
    else:
        print("\n".join(render(args.scene, res)))
    return EXIT_DECIDED if res.winner is not None else EXIT_UNKNOWN


def ladder_fields(res: RaceResult) -> dict[str, Any]:
    """The detector's quotient-ladder fields for ``solve --json``, as ``check --json`` has them:
    ``proved_at`` (the level that proved infeasibility, else ``None``) and ``levels`` (each
    level's report; ``None`` when the detector gave no result, e.g. it was still at work
    when RRT-Connect won and did not stop in time)."""
    det = res.detector
    if det is None or det.levels is None:
        return {"proved_at": None, "levels": None}
    return {"proved_at": det.proved_at, "levels": [lv.to_dict() for lv in det.levels]}


def render(scene: str, res: RaceResult) -> list[str]:
    """The text report of a race, one line per item."""
    who = "no one decided" if res.winner is None else res.winner + " won"
    lines = [f"{scene}: {res.verdict.value.upper()} ({who})",
             f"  reason:        {res.reason}",
             f"  time:          {res.time_s:.3f} s (RRT-Connect ran {res.rrt_time_s:.3f} s: {res.rrt_status})"]
    if res.path is not None:
        lines.append(f"  path:          {len(res.path)} configurations")
    if res.detector is not None:
        d = res.detector
        lines.append(f"  detector:      {d.verdict} after {d.iterations} iterations, {d.collision_checks:,} checks "
                     f"on {'x'.join(map(str, d.resolution))} cells")
        if d.levels is not None:
            steps = ", ".join(f"k = {lv.k} {lv.verdict}" for lv in d.levels)
            lines.append(f"  ladder:        {steps or 'no level ran'}"
                         + ("" if d.proved_at is None else f" (proved at k = {d.proved_at})"))
    lines.append(f"  RRT-Connect collisions sent to the detector: {res.hints:,}")
    return lines
