"""``nopath solve``: RRT-Connect against the detector (paper, Algorithm 6).

With ``--certify`` the answer is also certified for the continuous C-space within the
same ``--time-limit`` (:func:`nopath.planning.certified_race.race_certified`): a path by
the segment test (the answer's path is then the certified waypoints), ``infeasible`` by
a layer of certified-blocked cells; ``--clearance EPS`` (m) asks for "no path keeps EPS"
and ``--certificate FILE`` writes a certified answer's proof for ``nopath verify``, as
``nopath check --certify`` does. An answer that is not certified keeps its verdict.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import TYPE_CHECKING, Any

from nopath.cli.common import EXIT_DECIDED, EXIT_UNKNOWN, add_grid_args, load_kernels, proof_grid
from nopath.exceptions import NopathError
from nopath.proof.options import Options
from nopath.verdict import Verdict

if TYPE_CHECKING:
    from nopath.model.scene import Scene
    from nopath.planning.certified_race import CertifiedRace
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
    so.add_argument("--certify", action="store_true",
                    help="also certify the answer for the continuous C-space within the time limit (a path by "
                         "the segment test, infeasible by certified-blocked cells)")
    so.add_argument("--clearance", type=float, default=0.0, metavar="M",
                    help="with --certify: prove that no path keeps this clearance (m) (default 0: collision)")
    so.add_argument("--certificate", default=None, metavar="FILE",
                    help="with --certify: write a certified answer's proof to FILE (JSON) for `nopath verify`")
    so.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def run(args: argparse.Namespace) -> int:
    """Race RRT-Connect against the detector on the scene; print the outcome; the exit code."""
    # The detector's fork server starts only if the first detector slice in this process
    # does not decide (nopath.planning.race): on 2 cores its start-up would slow this one.
    from nopath.cli import EXIT_INTERNAL
    from nopath.model.scene import load_scene
    from nopath.planning.race import RaceResult, race
    from nopath.planning.worker import WorkerError

    if not args.time_limit > 0:
        raise NopathError(f"--time-limit must be positive (s), got {args.time_limit}")
    if not (math.isfinite(args.clearance) and args.clearance >= 0):
        raise NopathError(f"--clearance must be a finite distance >= 0 (m), got {args.clearance}")
    if args.clearance > 0 and not args.certify:
        raise NopathError("--clearance is a certified verdict; give --certify with it")
    if args.certificate is not None and not args.certify:
        raise NopathError("--certificate writes a certified answer's proof; give --certify with it")
    try:
        options = Options(ns=args.ns, d=args.d, seed=args.seed, timeout=args.time_limit)
    except ValueError as exc:
        raise NopathError(str(exc)) from exc
    scene = load_scene(args.scene)
    from nopath.levels import uses_ladder

    # a robot with more than five joints races the quotient ladder: its full grid is never allocated
    ladder = uses_ladder(scene.robot.ndim)
    grid = proof_grid(scene, args, options, ladder=ladder)
    if not ladder:
        # the race's first detector slice runs in this process (nopath.planning.race): its
        # kernels are start-up, as for check, or they would eat the slice and the time limit
        load_kernels(grid)
    res: RaceResult
    try:
        if args.certify:
            from nopath.planning.certified_race import race_certified

            res = race_certified(scene, args.time_limit, grid=grid, options=options, seed=args.seed,
                                 clearance=args.clearance)
        else:
            res = race(scene, args.time_limit, grid=grid, options=options, seed=args.seed)
    except WorkerError as exc:  # a bug in the detector process (a death is an unknown answer)
        print(f"nopath: internal error: {exc}", file=sys.stderr)
        return EXIT_INTERNAL
    if args.certificate is not None:
        from nopath.planning.certified_race import CertifiedRace

        assert isinstance(res, CertifiedRace)  # --certificate comes with --certify
        _write_certificate(args.scene, args.certificate, scene, res)
    if args.json:
        print(json.dumps({"scene": args.scene, **res.to_dict(), **(ladder_fields(res) if ladder else {})}))
    else:
        print("\n".join(render(args.scene, res)))
    return EXIT_DECIDED if res.winner is not None else EXIT_UNKNOWN


def _write_certificate(scene_path: str, path: str, scene: Scene, res: CertifiedRace) -> None:
    """Write a certified answer's certificate to ``path`` (:mod:`nopath.certify.certificate`), or
    say on stderr that there is none."""
    from nopath.certify.certificate import build_certificate, write_certificate
    from nopath.certify.distance import PairDistances

    cert = res.certification
    if not (res.certified and cert is not None and res.verdict in (Verdict.INFEASIBLE, Verdict.FEASIBLE)):
        print(f"nopath: note: no certificate written to {path}: the answer is not certified", file=sys.stderr)
        return
    distances = res.distances if res.distances is not None else PairDistances(scene.robot, scene.obstacles)
    write_certificate(path, build_certificate(scene_path, distances, str(res.verdict), cert))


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
    # a CertifiedRace exists only once its module is loaded: a plain race does not import it
    # (it brings the certifier and the OMPL planner)
    certified_race = sys.modules.get("nopath.planning.certified_race")
    if certified_race is not None and isinstance(res, certified_race.CertifiedRace):
        whose = f", {res.certified_side}'s path" if res.certified_side else ""
        lines.append(f"  certified:     {'yes' if res.certified else 'no'}{whose}: {res.certify_reason} "
                     f"({res.distance_queries:,} distance queries)")
        if res.certified and res.finest_cell_width:
            lines.append(f"  finest cell:   {min(res.finest_cell_width):.3g} (rad / m)")
        if res.clearance_bound_m is not None:
            lines.append(f"  clearance:     no path keeps {res.clearance_bound_m:g} m from every obstacle")
    return lines
