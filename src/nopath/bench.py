"""Benchmark harness (``nopath bench``): Table 1 of the paper, side by side with ours.

Each row runs one scene at one grid with one strategy over several seeds, on this
machine, and prints mean and standard deviation, the median, and the ratio of the
paper's time (4-core laptop, MATLAB) to ours. Results go to ``--out`` as a markdown
table and a JSON file of every run.
"""

from __future__ import annotations

import argparse
import json
import logging
import platform
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

from .detector import STRATEGIES, Detector, Options
from .exceptions import NopathError

__all__ = ["PAPER_TABLE1", "SCENES_DIR", "add_arguments", "run", "run_rows"]

log = logging.getLogger(__name__)

def _scenes_dir() -> Path:
    """The bundled scenes: the repository's ``data/scenes`` (editable install) or ``./data/scenes``."""
    for cand in (Path(__file__).resolve().parents[2] / "data" / "scenes", Path.cwd() / "data" / "scenes"):
        if cand.is_dir():
            return cand
    return Path.cwd() / "data" / "scenes"


SCENES_DIR = _scenes_dir()

#: The paper's Table 1: scene -> [(cells per joint, iterations, segmentation s, total s)].
PAPER_TABLE1: dict[str, list[tuple[tuple[int, ...], float, float, float]]] = {
    "s1": [((34, 20, 36), 11.76, 0.00, 2.71), ((45, 36, 48), 17.10, 0.00, 4.19), ((67, 39, 72), 28.33, 0.01, 5.19)],
    "s2": [((36,) * 4, 1.00, 0.09, 0.62), ((48,) * 4, 1.00, 0.31, 0.89), ((72,) * 4, 1.00, 1.74, 2.56)],
    "s3": [((36,) * 4, 1.47, 0.06, 24.52), ((48,) * 4, 2.43, 0.20, 42.93), ((72,) * 4, 3.57, 1.11, 107.27)],
    "s4": [((36,) * 4, 1.20, 0.07, 28.10), ((48,) * 4, 2.20, 0.21, 56.31), ((72,) * 4, 3.43, 1.13, 136.01)],
    "s5": [((36,) * 5, 1.00, 4.43, 5.67), ((48,) * 5, 1.00, 20.94, 23.55), ((72,) * 5, 1.00, 224.46, 255.82)],
    "s6": [((36,) * 5, 1.26, 4.04, 18.50), ((48,) * 5, 1.83, 15.82, 60.92), ((72,) * 5, 1.00, 215.48, 364.22)],
}
#: Our S1 tiles x and y at 1, 0.75 and 0.5 units and theta at 10, 7.5 and 5 deg, as the
#: paper's caption says; the paper's printed middle and last y counts do not match it.
OUR_S1_GRIDS = [(34, 20, 36), (45, 27, 48), (68, 40, 72)]


@dataclass
class Row:
    scene: str
    grid: tuple[int, ...]
    strategy: str
    runs: list[dict]
    paper: tuple[float, float, float] | None  # iterations, segmentation s, total s

    def stat(self, key: str) -> tuple[float, float]:
        vals = [r[key] for r in self.runs]
        return statistics.fmean(vals), (statistics.stdev(vals) if len(vals) > 1 else 0.0)

    def median(self, key: str) -> float:
        return statistics.median(r[key] for r in self.runs)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="first resolution of each scene, 3 trials")
    p.add_argument("--scenes", default="s1,s2,s3,s4,s5,s6", help="comma-separated scene names (default all)")
    p.add_argument("--trials", type=int, default=None, help="seeds per row (default 30, quick 3)")
    p.add_argument("--levels", default=None, help="resolution rows to run, e.g. 0,1,2 (default all, quick 0)")
    p.add_argument("--strategies", default="default,paper", help=f"comma-separated, from: {', '.join(STRATEGIES)}")
    p.add_argument("--timeout", type=float, default=600.0, help="time budget per run (s)")
    p.add_argument("--out", default=None, help="folder for table.md and runs.json")


def run_rows(scenes: list[str], levels: list[int], strategies: list[str], trials: int, timeout: float,
             progress=None) -> list[Row]:
    """Run every (scene, level, strategy) row over ``trials`` seeds."""
    from .scene import load_scene

    rows = []
    for name in scenes:
        path = SCENES_DIR / f"{name}.yaml"
        scene = load_scene(path)
        checker = scene.checker()
        paper_rows = PAPER_TABLE1.get(name)
        for level in levels:
            if paper_rows is not None:
                cells = OUR_S1_GRIDS[level] if name == "s1" else paper_rows[level][0]
                paper = paper_rows[level][1:]
            else:
                cells, paper = scene.grid().cells, None
            grid = scene.grid(tuple(cells))
            for strategy in strategies:
                row = Row(name, grid.shape, strategy, [], paper)
                for seed in range(trials):
                    opts = Options(seed=seed, timeout=timeout, strategy=strategy)
                    res = Detector(checker, grid, scene.start, scene.goal, opts).run()
                    d = res.to_dict()
                    d.pop("path")
                    row.runs.append(d)
                    if progress:
                        progress(row, res)
                rows.append(row)
    return rows


def markdown(rows: list[Row]) -> str:
    head = ("| scene | grid | strategy | verdicts | iterations | segmentation (s) | total (s) | median (s) "
            "| checks | SpeedUp blocked | paper total (s) | paper / ours (median) |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for r in rows:
        verdicts = ", ".join(f"{v} {sum(x['verdict'] == v for x in r.runs)}"
                             for v in sorted({x["verdict"] for x in r.runs}))
        it, it_s = r.stat("iterations")
        sg, sg_s = r.stat("segmentation_time_s")
        tt, tt_s = r.stat("time_s")
        med = r.median("time_s")
        ch = r.median("collision_checks")
        sb = r.median("speedup_blocked")
        paper = f"{r.paper[2]:.2f}" if r.paper else "-"
        ratio = f"{r.paper[2] / med:.1f}x" if r.paper and med > 0 else "-"
        lines.append(f"| {r.scene} | {'x'.join(map(str, r.grid))} | {r.strategy} | {verdicts} | {it:.2f} ± {it_s:.2f} "
                     f"| {sg:.3f} ± {sg_s:.3f} | {tt:.3f} ± {tt_s:.3f} | {med:.3f} | {ch:,.0f} | {sb:,.0f} "
                     f"| {paper} | {ratio} |")
    return head + "\n".join(lines) + "\n"


def machine() -> str:
    import os

    return f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def run(args) -> int:
    """``nopath bench``: run the rows, print the table, write ``--out``."""
    scenes = [s.strip() for s in args.scenes.split(",") if s.strip()]
    for s in scenes:
        if not (SCENES_DIR / f"{s}.yaml").is_file():
            raise NopathError(f"--scenes: no bundled scene '{s}' in {SCENES_DIR}")
    strategies = [s.strip() for s in args.strategies.split(",") if s.strip()]
    for s in strategies:
        if s not in STRATEGIES:
            raise NopathError(f"--strategies: unknown strategy '{s}'; valid: {', '.join(STRATEGIES)}")
    trials = args.trials or (3 if args.quick else 30)
    if trials < 1:
        raise NopathError(f"--trials must be at least 1, got {trials}")
    if args.levels is not None:
        try:
            levels = [int(x) for x in args.levels.split(",")]
        except ValueError:
            raise NopathError(f"--levels must be comma-separated integers from 0..2, got '{args.levels}'") from None
        if any(not 0 <= lv <= 2 for lv in levels):
            raise NopathError(f"--levels must be in 0..2, got '{args.levels}'")
    else:
        levels = [0] if args.quick else [0, 1, 2]
    t0 = time.perf_counter()

    def progress(row, res):
        log.info("%s %s %s seed %d: %s in %.3f s", row.scene, row.grid, row.strategy, res.seed, res.verdict, res.time_s)

    rows = run_rows(scenes, levels, strategies, trials, args.timeout, progress)
    table = markdown(rows)
    header = (f"Machine: {machine()}. {trials} seed(s) per row; total {time.perf_counter() - t0:.0f} s.\n"
              f"Command: nopath bench {'--quick ' if args.quick else ''}--scenes {','.join(scenes)} "
              f"--strategies {','.join(strategies)} --trials {trials}\n\n")
    print(header + table)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "table1.md").write_text(header + table, encoding="utf-8")
        (out / "runs.json").write_text(json.dumps(
            [{"scene": r.scene, "grid": list(r.grid), "strategy": r.strategy, "paper": r.paper, "runs": r.runs}
             for r in rows], indent=1), encoding="utf-8")
    return 0
