"""``nopath resolution``: delta* (paper, Algorithm 4 and eq. delta_star) and the grid it implies.

The library (:mod:`nopath.resolution`) computes and logs; this module renders: a text
block per scene and method, one JSON object per scene (``--json``), and a markdown
table of every scene beside the paper's values (``--markdown FILE``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
from pathlib import Path
from typing import TYPE_CHECKING, Any

from nopath.exceptions import ResolutionError
from nopath.resolution import DEFAULT_SAFETY, METHODS, DeltaOptions, DeltaReport, ObstacleDelta, delta_star, paper_delta

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["add_arguments", "format_report", "markdown_table", "paper_json", "run"]

#: One scene's row group of the markdown table: (scene file, scene, its reports).
Row = tuple[str, "Scene", list[DeltaReport]]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``nopath resolution SCENE.yaml``."""
    p.add_argument("scene", nargs="+", help="scene YAML file(s)")
    p.add_argument("--markdown", metavar="FILE", default=None,
                   help="also write a markdown table of every scene beside the paper's values")
    p.add_argument("--method", choices=(*METHODS, "both"), default="both",
                   help="Algorithm 4, the numerical definition (eq. delta_star), or both (default)")
    p.add_argument("--samples", type=int, default=DeltaOptions.samples,
                   help=f"Algorithm 4: points on the opposite face per obstacle (default {DeltaOptions.samples})")
    p.add_argument("--configs", type=int, default=DeltaOptions.configs,
                   help=f"numerical: random configurations (default {DeltaOptions.configs:,})")
    p.add_argument("--safety", type=float, default=DEFAULT_SAFETY,
                   help=f"grid step <= SAFETY * delta* (default {DEFAULT_SAFETY})")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def _fmt_mem(n: int) -> str:
    for unit, f in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= f:
            return f"{n / f:.2f} {unit}"
    return f"{n} B"


def _obstacle_detail(rep: DeltaReport, o: ObstacleDelta) -> str:
    """The ``detail`` column of one obstacle (:class:`nopath.resolution.ObstacleDelta`)."""
    if rep.method == "algorithm4":
        chains = ", ".join("-" if v is None else f"{math.degrees(v):.1f}" for v in o.per_chain)
        detail = f"chains [{chains}] deg; unreachable {o.unreachable}/{o.points}, pierced {o.pierced}"
    else:
        detail = f"{o.hits:,} configs cross it" + ("" if o.max_jacobian is None else f", max ||J|| {o.max_jacobian:.3f} m/rad")
    return detail + (f"; {o.note}" if o.note else "")


def format_report(path: str, scene: Scene, rep: DeltaReport) -> str:
    """The text block of one estimate: delta* (deg), one line per obstacle, the implied grid."""
    what = f"S = {rep.samples} points per face" if rep.method == "algorithm4" else f"{rep.samples:,} configurations"
    paper = ""
    ref = paper_delta(scene.name).get(rep.method)
    if ref is not None:
        deg, sec = ref
        paper = f"   [paper: {deg:.2f} deg in {sec:.0f} s]" if sec is not None else f"   [paper's {scene.name.upper()}: {deg:.2f} deg]"
    lines = [f"{path}: delta* = {rep.delta_deg:.2f} deg  ({rep.method}, {what}, {rep.runtime_s:.2f} s){paper}",
             f"  {'obstacle':<14} {'w (m)':>7} {'gap (m)':>8} {'delta (deg)':>11}  detail"]
    for o in rep.obstacles:
        gap = "-" if o.gap is None else f"{o.gap:.3f}"
        dl = "-" if o.delta is None else f"{math.degrees(o.delta):.2f}"
        mark = " *" if o.name == rep.limiting else ""
        lines.append(f"  {o.name + mark:<14} {o.thickness:>7.3f} {gap:>8} {dl:>11}  {_obstacle_detail(rep, o)}")
    dims = "x".join(str(c) for c in rep.cells)
    lines.append(f"  grid at step <= {rep.safety:g} delta* = {math.degrees(rep.safety * rep.delta):.2f} deg: "
                 f"{dims} = {math.prod(rep.cells):,} cells, bitmap {_fmt_mem(rep.memory_bytes)}")
    return "\n".join(lines)


def paper_json(scene_name: str) -> dict[str, dict[str, float]]:
    """The paper's delta* for ``--json``: method -> ``{"delta_deg": deg[, "runtime_s": s]}``."""
    return {m: {"delta_deg": deg, **({} if sec is None else {"runtime_s": sec})}
            for m, (deg, sec) in paper_delta(scene_name).items()}


def markdown_table(rows: list[Row], command: str) -> str:
    """Markdown table of delta* per scene (ours by each method, the paper's), with the command."""
    head = ("| scene | method | delta* (deg) | limiting obstacle | samples | time (s) | implied grid | paper (deg) |\n"
            "|---|---|---|---|---|---|---|---|\n")
    lines = []
    for _, scene, reports in rows:
        for r in reports:
            ref = paper_delta(scene.name).get(r.method)
            paper = "-" if ref is None else f"{ref[0]:.2f}" + ("" if ref[1] is None else f" (in {ref[1]:.0f} s)")
            lines.append(f"| {scene.name} | {r.method} | {r.delta_deg:.2f} | {r.limiting} | {r.samples:,} "
                         f"| {r.runtime_s:.2f} | {'x'.join(map(str, r.cells))} | {paper} |")
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    return f"Machine: {machine}. Command: `{command}`\n\n" + head + "\n".join(lines) + "\n"


def _markdown_target(value: str) -> Path:
    target = Path(value)
    if target.is_dir() or target.suffix.lower() != ".md":
        raise ResolutionError(f"--markdown must name a .md file to write, got '{value}'")
    return target


def _write_markdown(args: argparse.Namespace, target: Path, rows: list[Row]) -> None:
    command = (f"nopath resolution {' '.join(args.scene)} --method {args.method} --samples {args.samples} "
               f"--configs {args.configs} --safety {args.safety:g} --seed {args.seed} --markdown {args.markdown}")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(markdown_table(rows, command), encoding="utf-8")
    except OSError as exc:
        raise ResolutionError(f"--markdown: cannot write '{args.markdown}': {exc.strerror or exc}") from exc


def run(args: argparse.Namespace) -> int:
    """``nopath resolution``: print delta* (Algorithm 4 and/or eq. delta_star) and the grid it implies; the exit code."""
    from nopath.model.scene import load_scene

    target = _markdown_target(args.markdown) if args.markdown else None
    options = DeltaOptions(samples=args.samples, configs=args.configs, seed=args.seed, safety=args.safety)
    methods = METHODS if args.method == "both" else (args.method,)
    rows: list[Row] = []
    for path in args.scene:
        scene = load_scene(path)
        reports = [delta_star(scene, m, options) for m in methods]
        rows.append((path, scene, reports))
        if args.json:
            out: dict[str, Any] = {"scene": path, "name": scene.name, "reports": [r.to_dict() for r in reports]}
            if paper_delta(scene.name):
                out["paper"] = paper_json(scene.name)
            print(json.dumps(out))
        else:
            for r in reports:
                print(format_report(path, scene, r))
    if target is not None:
        _write_markdown(args, target, rows)
    return 0
