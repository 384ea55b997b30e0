"""The suites of ``nopath bench``: the paper's experiments and our baselines, as data.

Each suite function takes a :class:`Plan` (how many trials, which resolutions, what
budgets) and returns a :class:`SuiteResult`: a markdown body, every run as a dict,
and matplotlib figures. Every measured trial runs in a child process
(:func:`nopath.bench.tasks.in_child`), one after the other, never two at once, so
that each has both cores. Nothing here prints; :mod:`nopath.bench.harness` renders.
"""

from __future__ import annotations

import logging
import math
import sqlite3
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from nopath.bench.paper import (PAPER_ASTAR, PAPER_PARALLEL_SPEEDUP, PAPER_TABLE1_STATS, PAPER_TABLE2, PAPER_TABLE3,
                          PAPER_TABLE4, PAPER_TABLE5, SWEEP_D, SWEEP_NS)
from nopath.bench.tasks import (BenchError, in_child, load_variant, obstacle_volume, scenes_dir, task_brute_force,
                          task_detector, task_ladder, task_ompl, task_race, task_rrt, task_scaling,
                          task_surface)
from nopath.proof.detector import STRATEGIES, Options

__all__ = ["OUR_S1_GRIDS", "PLANS", "Plan", "RACE_OVERHEAD_TARGET", "SUITES", "SuiteResult", "THIN_THICK", "TABLE4_TARGETS",
           "table1_cells"]

log = logging.getLogger(__name__)

#: Our S1 tiles x and y at 1, 0.75 and 0.5 units and theta at 10, 7.5 and 5 deg, as the
#: paper's caption says; the paper's printed middle and last y counts do not match it.
OUR_S1_GRIDS = [(34, 20, 36), (45, 27, 48), (68, 40, 72)]

#: Obstacle volume factors of the paper's Fig. ``fig:dis``: thin (4/11) and thick (2.4).
THIN_THICK = {"as bundled": 1.0, "thin (4/11 volume)": 4.0 / 11.0, "thick (2.4x volume)": 2.4}

#: Issue 3's target: a race on a feasible scene takes at most this much longer than RRT-Connect alone.
RACE_OVERHEAD_TARGET = 0.15

#: Issue 5's targets for the ladder on this 2-core machine: cells per joint -> seconds (median).
TABLE4_TARGETS = {36: 0.5, 72: 2.0}

TORUS = "two_link_torus"


@dataclass(frozen=True)
class Plan:
    """What a benchmark mode runs. Times in seconds; ``cells`` are cells per joint.

    Attributes:
        mode: ``"tiny"``, ``"quick"`` or ``"full"``.
        trials: Seeds per row for nopath's default strategy (and the ladder, race, thin/thick).
        slow_trials: Seeds per row for the slow baselines: other strategies than
            ``default`` (the paper's) and A*.
        timeout: Budget of one nopath run.
        slow_timeout: Budget of one run of a slow baseline (paper strategy, A*).
        table1_scenes: Scenes of Table 1.
        table1_levels: Resolution rows of Table 1 (0, 1, 2: the paper's three).
        table1_fast_only: Table 1 scenes on which only the default strategy runs.
        strategies: Strategies compared (default: every one in ``STRATEGIES``).
        sweep_scenes: Scenes of Tables 2 and 3.
        sweep_cells: Resolutions of Tables 2 and 3.
        sweep_d: d values of Table 2.
        sweep_ns: ns values of Table 3.
        sweep_trials: Seeds per sweep point for the default strategy.
        sweep_paper_scenes: Scenes on which the paper strategy is swept too.
        ladder_scenes, ladder_cells, ladder_seeds: Table 4.
        feasible_scenes: Table 5's feasible variants (race).
        race_infeasible_scenes: Infeasible scenes raced to measure the race's overhead.
        race_limit: Time limit of one race.
        race_trials: Races per scene.
        scaling_scenes, scaling_cells: The segmentation-scaling figure.
        scipy_max_cells: Largest grid (cells) on which ``scipy.ndimage.label`` is timed.
        thin_cells: Resolutions of the thin/thick-obstacle suite (S3).
        parallel_scenes, parallel_cells: Sequential against parallel collision checking.
        baseline_scenes, baseline_cells: Baselines (b)-(d) against nopath.
        brute_budget: Budget of one brute-force run (it reports a projection past it).
        rrt_budget: RRT-Connect's budget on infeasible scenes.
        ompl_scenes, ompl_runs, ompl_time: The OMPL benchmark log.
    """

    mode: str
    trials: int
    slow_trials: int
    timeout: float
    slow_timeout: float
    table1_scenes: tuple[str, ...]
    table1_levels: tuple[int, ...]
    table1_fast_only: tuple[str, ...]
    strategies: tuple[str, ...] | None
    sweep_scenes: tuple[str, ...]
    sweep_cells: tuple[int | None, ...]
    sweep_d: tuple[int, ...]
    sweep_ns: tuple[int, ...]
    sweep_trials: int
    sweep_paper_scenes: tuple[str, ...]
    ladder_scenes: tuple[str, ...]
    ladder_cells: tuple[int, ...]
    ladder_seeds: int
    feasible_scenes: tuple[str, ...]
    race_infeasible_scenes: tuple[str, ...]
    race_limit: float
    race_trials: int
    scaling_scenes: tuple[str, ...]
    scaling_cells: tuple[int, ...]
    scipy_max_cells: int
    thin_scene: str
    thin_cells: tuple[int | None, ...]
    parallel_scenes: tuple[str, ...]
    parallel_cells: tuple[int | None, ...]
    baseline_scenes: tuple[str, ...]
    baseline_cells: tuple[int | None, ...]
    brute_budget: float
    rrt_budget: float
    ompl_scenes: tuple[str, ...]
    ompl_runs: int
    ompl_time: float

    def with_trials(self, n: int) -> "Plan":
        """Every row with ``n`` seeds (``--trials``)."""
        return replace(self, trials=n, slow_trials=n, sweep_trials=n, ladder_seeds=n, race_trials=n)

    def seeds(self, slow: bool = False) -> list[int]:
        return list(range(self.slow_trials if slow else self.trials))

    def strategy_list(self) -> list[str]:
        return [s for s in STRATEGIES if self.strategies is None or s in self.strategies]


_ALL = ("s1", "s2", "s3", "s4", "s5", "s6")
#: Issue 7's stress scenes (rows without paper numbers; left out where not bundled).
_STRESS = ("wall4", "thin4")
_FEASIBLE = ("s3_feasible", "s4_feasible", "s6_feasible", "s7_feasible", "s8_feasible")

PLANS: dict[str, Plan] = {
    "tiny": Plan(
        mode="tiny", trials=1, slow_trials=1, timeout=10.0, slow_timeout=5.0,
        table1_scenes=(TORUS,), table1_levels=(0,), table1_fast_only=(), strategies=None,
        sweep_scenes=(TORUS,), sweep_cells=(None,), sweep_d=(0, 5), sweep_ns=(50, 100), sweep_trials=1,
        sweep_paper_scenes=(TORUS,),
        ladder_scenes=(TORUS,), ladder_cells=(36,), ladder_seeds=1,
        feasible_scenes=(), race_infeasible_scenes=(TORUS,), race_limit=5.0, race_trials=1,
        scaling_scenes=(TORUS,), scaling_cells=(36, 72), scipy_max_cells=10**6,
        thin_scene=TORUS, thin_cells=(None,),
        parallel_scenes=(TORUS,), parallel_cells=(None,),
        baseline_scenes=(TORUS,), baseline_cells=(None,), brute_budget=5.0, rrt_budget=0.3,
        ompl_scenes=(TORUS,), ompl_runs=1, ompl_time=0.3,
    ),
    "quick": Plan(
        mode="quick", trials=3, slow_trials=1, timeout=30.0, slow_timeout=5.0,
        table1_scenes=_ALL, table1_levels=(0,), table1_fast_only=("s5",), strategies=None,
        sweep_scenes=("s3", "s4"), sweep_cells=(36,), sweep_d=SWEEP_D, sweep_ns=SWEEP_NS, sweep_trials=1,
        sweep_paper_scenes=("s3",),
        ladder_scenes=("s7", "s8"), ladder_cells=(36, 48, 72), ladder_seeds=3,
        feasible_scenes=_FEASIBLE, race_infeasible_scenes=("s2", "s3"), race_limit=30.0, race_trials=1,
        scaling_scenes=("s2", "s3", "wall4"), scaling_cells=(36, 48, 72, 96), scipy_max_cells=48**4,
        thin_scene="s3", thin_cells=(36,),
        parallel_scenes=("s3", "s4"), parallel_cells=(36,),
        baseline_scenes=("s2", "s3"), baseline_cells=(36,), brute_budget=8.0, rrt_budget=2.0,
        ompl_scenes=("s2", "s3"), ompl_runs=2, ompl_time=2.0,
    ),
    "full": Plan(
        mode="full", trials=30, slow_trials=10, timeout=600.0, slow_timeout=120.0,
        table1_scenes=_ALL + _STRESS, table1_levels=(0, 1, 2), table1_fast_only=(), strategies=None,
        sweep_scenes=("s3", "s4"), sweep_cells=(36, 48, 72), sweep_d=SWEEP_D, sweep_ns=SWEEP_NS, sweep_trials=30,
        sweep_paper_scenes=("s3",),
        ladder_scenes=("s7", "s8"), ladder_cells=(36, 48, 72), ladder_seeds=30,
        feasible_scenes=_FEASIBLE, race_infeasible_scenes=("s2", "s3", "s4"), race_limit=300.0, race_trials=10,
        scaling_scenes=("s2", "s3", "wall4"), scaling_cells=(36, 48, 60, 72, 84, 100, 120, 144),
        scipy_max_cells=100**4,
        thin_scene="s3", thin_cells=(36, 48, 72),
        parallel_scenes=("s3", "s4"), parallel_cells=(36, 48, 72),
        baseline_scenes=("s2", "s3"), baseline_cells=(36, 48, 72), brute_budget=600.0, rrt_budget=60.0,
        ompl_scenes=("s2", "s3", "s4"), ompl_runs=10, ompl_time=10.0,
    ),
}


@dataclass
class SuiteResult:
    """What one suite measured.

    Attributes:
        name: Suite name (the ``--suite`` value and the markdown file's stem).
        title: Heading.
        seeds: Which seeds the rows used, in words.
        markdown: The tables (without the machine/command header).
        runs: Every run, as JSON-ready dicts.
        figures: PNG file name -> ``matplotlib.figure.Figure``.
        files: Other files the suite wrote (paths).
    """

    name: str
    title: str
    seeds: str
    markdown: str
    runs: list[dict]
    figures: dict = field(default_factory=dict)
    files: list[str] = field(default_factory=list)


# -- formatting ---------------------------------------------------------------------------------
def _vals(runs: list[dict], key: str) -> list[float]:
    return [float(r[key]) for r in runs if r.get(key) is not None]


def _fmt(x: float | None, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if x == 0:
        return "0"
    if abs(x) < 0.01:
        return f"{x:.2g}"
    if abs(x) >= 100:
        return f"{x:,.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.{digits}f}"


def _count(runs: list[dict], key: str) -> str:
    """Median of a count over the runs, with thousands separators."""
    med = _median(_vals(runs, key))
    return "-" if med is None else f"{med:,.0f}"


def _max(runs: list[dict], key: str) -> str:
    vals = _vals(runs, key)
    return _fmt(max(vals), 1) if vals else "-"


def _mstd(vals: list[float], digits: int = 3) -> str:
    if not vals:
        return "-"
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
    return f"{_fmt(statistics.fmean(vals), digits)} ± {_fmt(sd, digits)}"


def _median(vals: list[float]) -> float | None:
    return statistics.median(vals) if vals else None


def _undecided(runs: list[dict]) -> int:
    return sum(r.get("verdict") not in ("infeasible", "feasible") for r in runs)


def _tmed(runs: list[dict], key: str = "time_s") -> str:
    """Median time; marked ``>=`` when some run ran out of time (its time is a lower bound)."""
    med = _median(_vals(runs, key))
    return ("≥ " if _undecided(runs) else "") + _fmt(med)


def _ratio(num: float | None, den: float | None, lower_bound: bool = False) -> str:
    if num is None or den is None or den <= 0:
        return "-"
    return ("≥ " if lower_bound else "") + f"{num / den:,.1f}x"


def _verdicts(runs: list[dict], key: str = "verdict") -> str:
    counts: dict[str, int] = {}
    for r in runs:
        counts[str(r.get(key))] = counts.get(str(r.get(key)), 0) + 1
    return ", ".join(f"{v} {n}" for v, n in sorted(counts.items()))


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _dims(shape) -> str:
    return "x".join(map(str, shape))


def _figure(ncols: int = 1, width: float = 6.4, height: float = 4.2):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height), dpi=100, layout="constrained")
    axes = [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]
    return fig, axes


def _tag(runs: list[dict], **fields) -> list[dict]:
    for r in runs:
        r.update(fields)
    return runs


def _trial(fn: Callable, *args, limit: float, **tags) -> list[dict]:
    """:func:`in_child` for tasks that return trial dicts; a failure becomes one error row.

    A row that fails (a child killed for memory, a task that raised) is reported in its
    table and under "Failed rows"; it never stops the suite.
    """
    try:
        return in_child(fn, *args, limit=limit)
    except BenchError as exc:
        log.warning("%s", exc)
        return [{"verdict": "error", "error": str(exc), **tags}]


def _detector_runs(plan: Plan, spec: tuple[str, float], cells, options: list[Options], threads=None,
                   method: str = "detector") -> list[dict]:
    budget = sum(o.timeout for o in options)
    try:
        return in_child(task_detector, spec, cells, options, threads, method, limit=budget + 60.0 + 5.0 * len(options))
    except BenchError as exc:
        # one failed row (say, a baseline killed for memory) must not lose the others
        log.warning("%s", exc)
        return [{"verdict": "error", "error": str(exc), "strategy": o.strategy, "seed": o.seed, "ns": o.ns, "d": o.d,
                 "resolution": list(cells) if isinstance(cells, (tuple, list)) else [cells], "cells": 0}
                for o in options]


def _options(plan: Plan, strategy: str, *, ns: int = 100, d: int = 5, seeds: list[int] | None = None) -> list[Options]:
    slow = strategy != "default"
    timeout = plan.slow_timeout if slow else plan.timeout
    return [Options(ns=ns, d=d, seed=s, timeout=timeout, strategy=strategy)
            for s in (plan.seeds(slow) if seeds is None else seeds)]


def table1_cells(name: str, level: int):
    """Cells per joint of Table 1's row ``level`` for a scene, and the paper's row (or ``None``).

    Scenes the paper does not have (issue 7's ``wall4`` and ``thin4``, say) get 36, 48
    and 72 cells per joint, the paper's 10, 7.5 and 5 degree steps.
    """
    rows = PAPER_TABLE1_STATS.get(name)
    if rows is None:
        return (36, 48, 72)[level], None
    return (OUR_S1_GRIDS[level] if name == "s1" else rows[level][0]), rows[level]


# -- Table 1 ------------------------------------------------------------------------------------
def suite_table1(plan: Plan, out: Path | None) -> SuiteResult:
    """Table 1: S1-S6 at the paper's resolutions, every strategy, beside the paper."""
    runs: list[dict] = []
    rows = []
    notes: list[str] = []
    plot = []  # (label, paper total, {strategy: median})
    for name in plan.table1_scenes:
        if not (scenes_dir() / f"{name}.yaml").is_file():
            notes.append(f"{name}: not bundled in this checkout, left out")
            continue
        for level in plan.table1_levels:
            cells, paper = table1_cells(name, level)
            ns = paper[1] if paper else 100
            strategies = [st for st in plan.strategy_list() if st == "default" or name not in plan.table1_fast_only]
            if len(strategies) < len(plan.strategy_list()):
                notes.append(f"{name}: only the default strategy in {plan.mode} mode: the budget cannot cut short "
                             "the other strategies' full relabel of a 5-D bitmap (full mode runs them)")
            # one child per row: the scene is loaded once for every strategy's trials
            rs = _tag(_detector_runs(plan, (name, 1.0), cells,
                                     [o for st in strategies for o in _options(plan, st, ns=ns)]),
                      suite="table1", scene=name, level=level)
            runs += rs
            by_strategy = {st: [r for r in rs if r["strategy"] == st] for st in strategies}
            base = _median(_vals(by_strategy.get("default", []), "time_s"))
            for strategy, rs in by_strategy.items():
                med = _median(_vals(rs, "time_s"))
                ptotal = paper[4][0] if paper else None
                rows.append([
                    name, _dims(rs[0]["resolution"]), f"{rs[0]['cells']:,}", strategy, ns, len(rs), _verdicts(rs),
                    _mstd(_vals(rs, "iterations"), 2), _mstd(_vals(rs, "segmentation_time_s")),
                    _mstd(_vals(rs, "time_s")), _tmed(rs), _count(rs, "collision_checks"),
                    _count(rs, "speedup_blocked"), _max(rs, "peak_rss_mb"),
                    "1.0x" if strategy == "default" else _ratio(med, base, _undecided(rs) > 0),
                    f"{paper[2][0]:.2f}" if paper else "-", f"{paper[3][0]:.2f}" if paper else "-",
                    f"{ptotal:.2f} ± {paper[4][1]:.2f}" if paper else "-",
                    _ratio(ptotal, med) if _undecided(rs) == 0 else "-",
                ])
                if strategy == plan.strategy_list()[0]:
                    plot.append((f"{name}\n{_dims(rs[0]['resolution'])}", ptotal, {}))
                plot[-1][2][strategy] = med
    head = ["scene", "grid", "cells", "strategy", "ns", "trials", "verdicts", "iterations", "segmentation (s)",
            "total (s)", "median (s)", "checks", "SpeedUp blocked", "peak MB", "vs default (median)",
            "paper iterations", "paper segmentation (s)", "paper total (s)", "paper / ours (median)"]
    md = _table(head, rows)
    md += ("\n`checks`, `SpeedUp blocked`: medians over the trials. `peak MB`: the most resident memory a "
           "trial held beyond the process before it (largest over the trials; see `nopath.bench.tasks`). "
           "`≥`: some trial ran out of its budget "
           f"({plan.timeout:g} s default, {plan.slow_timeout:g} s other strategies), so the median is a "
           "lower bound. The paper's times are MATLAB on a 4-core laptop.\n")
    md += "".join(f"- {n}\n" for n in dict.fromkeys(notes))
    figures = {"table1.png": _bar_plot(plot, "Table 1: total time per row")} if plot else {}
    seeds = f"seeds 0..{plan.trials - 1} (default strategy), 0..{plan.slow_trials - 1} (other strategies)"
    shown = ", ".join(dict.fromkeys(r["scene"].upper() if r["scene"] in PAPER_TABLE1_STATS else r["scene"]
                                    for r in runs))
    return SuiteResult("table1", f"Table 1: infeasibility proofs ({shown})", seeds, md, runs, figures)


def _bar_plot(plot, title: str):
    fig, (ax,) = _figure(width=max(6.4, 1.3 * len(plot)))
    series = ["paper (MATLAB)"] + list(plot[0][2])
    width = 0.8 / len(series)
    x = np.arange(len(plot))
    for i, s in enumerate(series):
        vals = [p[1] if s == "paper (MATLAB)" else p[2].get(s) for p in plot]
        vals = [np.nan if v is None else max(v, 1e-4) for v in vals]
        ax.bar(x + (i - (len(series) - 1) / 2) * width, vals, width,
               label=s if i == 0 else f"nopath --strategy {s} (this machine)")
    ax.set_xticks(x, [p[0] for p in plot], fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("time to a verdict (s)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    return fig


# -- Tables 2 and 3 -----------------------------------------------------------------------------
def suite_sweeps(plan: Plan, out: Path | None) -> SuiteResult:
    """Tables 2 and 3: the d sweep (ns = 100) and the ns sweep (d = 5) on S3 and S4."""
    runs: list[dict] = []
    points = sorted({(100, d) for d in plan.sweep_d} | {(ns, 5) for ns in plan.sweep_ns})
    strategies = [s for s in ("paper", "default") if s in plan.strategy_list()]
    results: dict[tuple, list[dict]] = {}
    notes = []
    for name in plan.sweep_scenes:
        for cells in plan.sweep_cells:
            for strategy in strategies:
                if strategy != "default" and name not in plan.sweep_paper_scenes:
                    notes.append(f"{name} at {cells}: the {strategy} strategy is left out in {plan.mode} mode "
                                 "(it does not finish within this mode's budget; see Table 1)")
                    continue
                opts = [o for ns, d in points for o in _options(
                    plan, strategy, ns=ns, d=d,
                    seeds=plan.seeds(True) if strategy != "default" else list(range(plan.sweep_trials)))]
                rs = _tag(_detector_runs(plan, (name, 1.0), cells, opts), suite="sweeps", scene=name)
                runs += rs
                for r in rs:
                    results.setdefault((name, cells, strategy, r["ns"], r["d"]), []).append(r)
    md = ""
    figures = {}
    fig, axes = _figure(2)
    for ax, (label, key, values, fixed, paper_table) in zip(axes, (
            ("Table 2: d sweep (ns = 100), total time (s)", "d", plan.sweep_d, 100, PAPER_TABLE2),
            ("Table 3: ns sweep (d = 5), total time (s)", "ns", plan.sweep_ns, 5, PAPER_TABLE3))):
        rows = []
        for name in plan.sweep_scenes:
            for cells in plan.sweep_cells:
                paper = paper_table.get(name, {}).get(cells)
                if paper:
                    rows.append([name, f"{cells}^4", "paper (MATLAB)"]
                                + [f"{paper[v][0]:.2f} ± {paper[v][1]:.2f}" for v in values])
                    ax.plot(values, [paper[v][0] for v in values], "--", label=f"{name} {cells} paper (MATLAB)")
                for strategy in strategies:
                    keys = [(name, cells, strategy, fixed if key == "d" else v, v if key == "d" else fixed)
                            for v in values]
                    if keys[0] not in results:
                        continue
                    cellsz = results[keys[0]][0]["resolution"]
                    rows.append([name, _dims(cellsz), strategy]
                                + [_mstd(_vals(results[k], "time_s")) + (" (≥)" if _undecided(results[k]) else "")
                                   for k in keys])
                    ax.plot(values, [_median(_vals(results[k], "time_s")) or np.nan for k in keys], "o-",
                            label=f"{name} {_dims(cellsz)} {strategy}")
        md += f"**{label}**\n\n" + _table(["scene", "grid", "strategy"] + [f"{key} = {v}" for v in values], rows)
        md += "\n"
        ax.set_xlabel(key)
        ax.set_ylabel("time to a verdict (s)")
        ax.set_yscale("log")
        ax.set_title(label, fontsize=9)
        ax.legend(fontsize=6)
    figures["sweeps.png"] = fig
    md += "".join(f"- {n}\n" for n in dict.fromkeys(notes))
    md += "- `(≥)`: some trial ran out of its budget; its time counts as the budget.\n"
    seeds = (f"seeds 0..{plan.sweep_trials - 1} (default strategy), 0..{plan.slow_trials - 1} (paper strategy) "
             "per point")
    return SuiteResult("sweeps", "Tables 2 and 3: the d and ns sweeps", seeds, md, runs, figures)


# -- Table 4 ------------------------------------------------------------------------------------
def suite_table4(plan: Plan, out: Path | None) -> SuiteResult:
    """Table 4: S7 (6-DOF) and S8 (7-DOF) through the quotient ladder, beside the paper."""
    runs: list[dict] = []
    rows = []
    seeds = list(range(plan.ladder_seeds))
    for name in plan.ladder_scenes:
        for cells in plan.ladder_cells:
            rs = _tag(_trial(task_ladder, name, cells, seeds, plan.timeout,
                             limit=len(seeds) * plan.timeout + 60.0, proved_at=None), suite="table4", scene=name)
            runs += rs
            times = _vals(rs, "time_s")
            med = _median(times)
            paper = PAPER_TABLE4.get(name, {}).get(cells)
            target = TABLE4_TARGETS.get(cells)
            ks = sorted({r["proved_at"] for r in rs if r["proved_at"] is not None})
            rows.append([name, f"{cells} per joint",
                         len(rs), _verdicts(rs), ", ".join(map(str, ks)) or "-", _mstd(times), _tmed(rs),
                         _fmt(max(times) if times else None), _count(rs, "collision_checks"),
                         _max(rs, "peak_rss_mb"),
                         "-" if target is None else f"≤ {target:g}",
                         "-" if target is None else ("yes" if med <= target and not _undecided(rs) else "no"),
                         f"{paper[0]:.2f} ± {paper[1]:.2f}" if paper else "-",
                         _ratio(paper[0] if paper else None, med)])
    head = ["scene", "grid", "seeds", "verdicts", "proved at k", "total (s)", "median (s)", "max (s)",
            "checks", "peak MB", "target (s, median)", "target met", "paper (s)", "paper / ours (median)"]
    md = _table(head, rows)
    md += ("\nThe ladder tries joints 1..k for k = 1, 2, ... and stops at the first level that proves "
           "infeasibility (`nopath.quotient`); the paper proves both in the 3-D C-space of joints 1-3, "
           "chosen by hand. Targets from issue 5 (this 2-core machine).\n")
    return SuiteResult("table4", "Table 4: S7 and S8 (6- and 7-DOF) by quotient reduction",
                       f"seeds 0..{len(seeds) - 1}", md, runs)


# -- Table 5 ------------------------------------------------------------------------------------
def suite_table5(plan: Plan, out: Path | None) -> SuiteResult:
    """Table 5: the race on feasible variants, and its overhead on infeasible scenes."""
    runs: list[dict] = []
    limit = plan.race_limit + 60.0
    rows = []
    for name in plan.feasible_scenes:
        rs, alone = [], []
        for seed in range(plan.race_trials):
            rs += _tag(_trial(task_race, name, plan.race_limit, seed, limit=limit), suite="table5", scene=name,
                       kind="race")
            alone += _tag(_trial(task_rrt, name, plan.race_limit, seed, limit=limit), suite="table5",
                          scene=name, kind="rrt_connect")
        runs += rs + alone
        med = _median(_vals(rs, "time_s"))
        solo = _median([r["wall_s"] for r in alone if r.get("solved")])
        overhead = None if med is None or not solo else (med - solo) / solo
        paper = PAPER_TABLE5.get(name)
        rows.append([name, len(rs), _verdicts(rs), _verdicts(rs, "winner"), _mstd(_vals(rs, "time_s")),
                     _tmed(rs), _verdicts(alone, "status"), _fmt(solo),
                     "-" if overhead is None else f"{100 * overhead:+.0f}%",
                     "-" if overhead is None else ("yes" if overhead <= RACE_OVERHEAD_TARGET else "no"),
                     f"{paper:.2f}" if paper else "-",
                     _ratio(paper, med) if paper and not _undecided(rs) else "-"])
    md = ""
    if rows:
        md += "**Feasible variants: race (RRT-Connect against the detector) and RRT-Connect alone**\n\n" + _table(
            ["scene", "trials", "verdicts", "winner", "race time (s)", "race median (s)", "RRT-Connect alone",
             "RRT-Connect alone median (s)", "race overhead", f"overhead ≤ {100 * RACE_OVERHEAD_TARGET:.0f}%",
             "paper RRT-Connect (s)", "paper / ours (median)"], rows)
        md += ("\nBoth times run from the loaded scene to the answer, the collision checker's construction and "
               "OMPL's setup included. RRT-Connect alone runs in a fresh process with the trial's OMPL seed; the race's RRT-Connect "
               "runs after a warm-up race, so the two grow different trees and, over few trials, the overhead "
               "(race median over RRT-Connect's alone) carries RRT-Connect's own spread. Issue 3 target: at "
               f"most {100 * RACE_OVERHEAD_TARGET:.0f}%.\n\n")
    rows = []
    for name in plan.race_infeasible_scenes:
        race_runs, rrt_runs = [], []
        for seed in range(plan.race_trials):
            race_runs += _tag(_trial(task_race, name, plan.race_limit, seed, limit=limit), suite="table5",
                              scene=name, kind="race")
            rrt_runs += _tag(_trial(task_rrt, name, plan.rrt_budget, seed, limit=plan.rrt_budget + 60.0),
                             suite="table5", scene=name, kind="rrt_connect")
        alone = _tag(_detector_runs(plan, (name, 1.0), None, _options(plan, "default",
                                                                        seeds=list(range(plan.race_trials)))),
                     suite="table5", scene=name, kind="detector")
        runs += race_runs + rrt_runs + alone
        r_med, d_med = _median(_vals(race_runs, "time_s")), _median(_vals(alone, "time_s"))
        rows.append([name, _dims(alone[0]["resolution"]), _verdicts(race_runs), _verdicts(race_runs, "winner"),
                     _tmed(race_runs), _tmed(alone), _fmt(r_med - d_med if r_med is not None and d_med is not None else None),
                     f"{_verdicts(rrt_runs, 'status')} after {_fmt(_median(_vals(rrt_runs, 'time_s')))} s"])
    if rows:
        md += ("**Infeasible scenes: race against the detector alone and RRT-Connect alone**\n\n" + _table(
            ["scene", "grid", "race verdicts", "race winner", "race median (s)", "detector alone median (s)",
             "race overhead (s)", f"RRT-Connect alone ({plan.rrt_budget:g} s budget)"], rows))
        md += ("\nThe race's overhead is the time to start the detector's worker process, rebuild the scene "
               "there and share the bitmap (each race runs in a process whose fork server is already up, as in a "
               "planner that answers many queries; a cold `nopath solve` also pays that server's start once). "
               "RRT-Connect alone cannot decide an infeasible query: it only runs out of time.\n")
    md += f"\nRace time limit {plan.race_limit:g} s. The paper reports RRT-Connect's average planning time.\n"
    return SuiteResult("table5", "Table 5: feasible plans by the race (Algorithm 6)",
                       f"seeds 0..{plan.race_trials - 1} (each race in a fresh process, OMPL seeded with it)",
                       md, runs)


# -- segmentation scaling -----------------------------------------------------------------------
def _power_fit(x: list[float], y: list[float]) -> tuple[float, float, float]:
    """Least-squares fit of ``y = a x^b`` in log-log: ``(a, b, R^2)`` of the log fit."""
    lx, ly = np.log(x), np.log(y)
    b, la = np.polyfit(lx, ly, 1)
    pred = la + b * lx
    ss = float(np.sum((ly - ly.mean()) ** 2))
    r2 = 1.0 - float(np.sum((ly - pred) ** 2)) / ss if ss > 0 else 1.0
    return float(np.exp(la)), float(b), r2


def _poly3_r2(n: list[float], y: list[float]) -> float | None:
    """R^2 of the paper's model: a cubic polynomial in cells per joint (needs 5 points)."""
    if len(n) < 5:
        return None
    coef = np.polyfit(n, y, 3)
    pred = np.polyval(coef, n)
    y = np.asarray(y)
    ss = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum((y - pred) ** 2)) / ss if ss > 0 else 1.0


def suite_scaling(plan: Plan, out: Path | None) -> SuiteResult:
    """Segmentation scaling (paper, Fig. ``fig:segmentation_time`` and ``fig:complexity``)."""
    runs: list[dict] = []
    rows = []
    scenes = [n for n in plan.scaling_scenes if (scenes_dir() / f"{n}.yaml").is_file()]
    for name in scenes:
        for cells in plan.scaling_cells:
            try:
                rs = _tag(in_child(task_scaling, name, cells, plan.scipy_max_cells, 3 if plan.mode != "full" else 5,
                                   limit=900.0), suite="scaling")
            except BenchError as exc:  # a grid too large for this machine ends that scene's series
                log.warning("%s", exc)
                runs.append({"suite": "scaling", "scene": name, "cells_per_joint": cells, "error": str(exc)})
                break
            runs += rs
            r = rs[0]
            rows.append([name, cells, f"{r['cells']:,}", r["verdict"], f"{100 * r['blocked_fraction']:.2f}",
                         _fmt(r["run_union_find_s"], 4), _fmt(r["scipy_label_s"], 4),
                         _ratio(r["scipy_label_s"], r["run_union_find_s"]), _fmt(r["detector_s"]),
                         f"{r['collision_checks']:,}"])
    md = _table(["scene", "N", "cells (N^n)", "verdict", "blocked %", "run-length union-find (s)",
                 "scipy.ndimage.label (s)", "scipy / ours", "whole proof, default (s)", "checks"], rows)
    md += (f"\nOne start/goal connectivity check on the default strategy's final bitmap (seed 0), best of "
           f"{3 if plan.mode != 'full' else 5}. scipy is timed up to {plan.scipy_max_cells:,} cells. The last two "
           "columns are the default strategy's whole run that made the bitmap.\n\n")
    fits = []
    fig, (ax,) = _figure()
    for name in scenes:
        mine = [r for r in runs if r["scene"] == name and not r.get("error")]
        for key, label, marker in (("run_union_find_s", "run-length union-find", "o"),
                                   ("scipy_label_s", "scipy.ndimage.label", "s"),
                                   ("detector_s", "whole proof (default strategy)", "^")):
            pts = [(r["cells"], r[key], r["cells_per_joint"]) for r in mine if r.get(key)]
            if not pts:
                continue
            x, y, n = (list(v) for v in zip(*pts))
            ax.loglog(x, y, marker, label=f"{name} {label}")
            if len(pts) >= 2:
                a, b, r2 = _power_fit(x, y)
                xs = np.geomspace(min(x), max(x), 20)
                ax.loglog(xs, a * xs ** b, "-", alpha=0.6, label=f"{name} {label}: t ∝ cells^{b:.2f}")
                p3 = _poly3_r2(n, y)
                fits.append([name, label, len(pts), f"{b:.2f}", f"{r2:.3f}", "-" if p3 is None else f"{p3:.3f}"])
        pts = [(r["cells"], r["collision_checks"]) for r in mine if r.get("collision_checks")]
        if len(pts) >= 2:
            _, b, r2 = _power_fit(*(list(v) for v in zip(*pts)))
            fits.append([name, "collision checks (default strategy)", len(pts), f"{b:.2f}", f"{r2:.3f}", "-"])
    ax.set_xlabel("cells in the bitmap")
    ax.set_ylabel("time (s)")
    ax.set_title("Segmentation scaling")
    ax.legend(fontsize=7)
    md += "**Fits**\n\n" + _table(["scene", "method", "points", "slope b (t ∝ cells^b)", "R² (log-log)",
                                   "R² cubic in N (paper's model)"], fits)
    md += ("\nThe paper reports that a third-order polynomial in cells per joint N fits its 4-D times best, "
           "and that they follow O(n log* n) in the number of cells n: b ≈ 1 is linear in the cells. For the whole "
           "proof, b ≈ (n - 1) / n would grow like a separating boundary (N^(n-1)).\n")
    growth, proof_fig = _proof_growth(scenes, runs)
    md += "\n**Whole proof against cells per joint N (issue 7)**\n\n" + growth
    md += _surface_ratios(scenes, runs)
    return SuiteResult("scaling", f"Segmentation scaling ({', '.join(scenes)})", "seed 0", md, runs,
                       {"scaling.png": fig, "proof_scaling.png": proof_fig})


#: Largest N at which the scaling suite counts wall4's separating surface by brute force.
SURFACE_MAX_CELLS = 72


#: "About N^(n-1)": how far above n - 1 a fitted growth exponent may be.
GROWTH_SLACK = 0.1


def _surface_ratios(scenes: list[str], runs: list[dict]) -> str:
    """wall4's checks against the cells of its separating surface at each N up to
    :data:`SURFACE_MAX_CELLS` (brute force, cached): the ratio stays flat when the
    checks grow like the surface."""
    if "wall4" not in scenes:
        return ""
    rows = []
    for r in sorted((r for r in runs if r["scene"] == "wall4" and not r.get("error")), key=lambda r: r["cells_per_joint"]):
        if r["cells_per_joint"] > SURFACE_MAX_CELLS:
            continue
        try:
            surf = in_child(task_surface, "wall4", r["cells_per_joint"], limit=1800.0)
        except BenchError as exc:
            log.warning("%s", exc)
            continue
        runs.append({**surf, "suite": "scaling", "kind": "surface"})
        rows.append([r["cells_per_joint"], f"{r['collision_checks']:,}", f"{surf['smaller']:,}",
                     f"{r['collision_checks'] / surf['smaller']:.2f}x" if surf["smaller"] else "-"])
    if not rows:
        return ""
    return ("\n**wall4: checks against its separating surface**\n\n"
            + _table(["N", "checks (default, seed 0)", "separating-surface cells (brute force)", "checks / surface"], rows)
            + "\nThe surface is the smaller side's count of blocked cells next to a free component "
              "(`nopath.bench.baselines.separating_surface`, cached). A flat ratio means the checks grow like the surface.\n")


def _proof_growth(scenes: list[str], runs: list[dict]):
    """Fits of the default strategy's proof time and checks against N, beside the
    separating boundary's N^(n-1) (issue 7), as a table and a two-panel figure."""
    rows = []
    fig, axes = _figure(2, width=5.2)
    for name in scenes:
        mine = sorted((r for r in runs if r["scene"] == name and not r.get("error")), key=lambda r: r["cells_per_joint"])
        if len(mine) < 2:
            continue
        n = int(round(np.log(mine[0]["cells"]) / np.log(mine[0]["cells_per_joint"])))
        ns = [r["cells_per_joint"] for r in mine]
        for ax, key, label in ((axes[0], "detector_s", "time"), (axes[1], "collision_checks", "checks")):
            ys = [max(float(r[key]), 1e-6) for r in mine]
            a, k, r2 = _power_fit(ns, ys)
            line = ax.loglog(ns, ys, "o", label=f"{name}: {label} ∝ N^{k:.2f}")[0]
            xs = np.geomspace(min(ns), max(ns), 20)
            ax.loglog(xs, a * xs ** k, "-", color=line.get_color(), alpha=0.6)
            ax.loglog(xs, ys[0] * (xs / ns[0]) ** (n - 1), ":", color=line.get_color(), alpha=0.6)
            rows.append([name, n, f"{min(ns)}-{max(ns)}", len(ns), label, f"{k:.2f}", f"{r2:.3f}",
                         f"≤ {n - 1 + GROWTH_SLACK:g}", "yes" if k <= n - 1 + GROWTH_SLACK else "no"])
    for ax, what in zip(axes, ("proof time (s)", "collision checks")):
        ax.set_xlabel("cells per joint N")
        ax.set_ylabel(what)
        ax.legend(fontsize=7)
    axes[0].set_title("Whole proof, default strategy (dotted: N^(n-1))")
    axes[1].set_title("Checks, default strategy (dotted: N^(n-1))")
    table = _table(["scene", "joints n", "N", "points", "what", "exponent k (∝ N^k)", "R² (log-log)",
                    "target (boundary N^(n-1))", "met"], rows)
    table += ("\nLeast-squares fits in log-log of the columns above (seed 0 at each N; `proof_scaling.png`). A "
              "proof that only has to find the surface between start and goal grows like it, N^(n-1); a proof that "
              "an early link decides (the prefix sweep) grows like the first-k-joints grid, N^k. The target allows "
              f"{GROWTH_SLACK:g} above n - 1 (\"about N^(n-1)\", issue 7): a surface of cells on a finite grid does "
              "not grow exactly as N^(n-1) either; the wall4 table below compares the checks with the surface "
              "itself.\n")
    return table, fig


# -- thin and thick obstacles ---------------------------------------------------------------------
def suite_thin_thick(plan: Plan, out: Path | None) -> SuiteResult:
    """S3 with the obstacle volume at 4/11 and 2.4 times its own (paper, Fig. ``fig:dis``)."""
    runs: list[dict] = []
    rows = []
    base = load_variant((plan.thin_scene, 1.0))
    v0 = sum(obstacle_volume(o) for o in base.obstacles)
    for label, factor in THIN_THICK.items():
        variant = load_variant((plan.thin_scene, factor))
        ratio = sum(obstacle_volume(o) for o in variant.obstacles) / v0
        for cells in plan.thin_cells:
            for strategy in plan.strategy_list():
                rs = _tag(_detector_runs(plan, (plan.thin_scene, factor), cells, _options(plan, strategy)),
                          suite="thin_thick", scene=plan.thin_scene, variant=label, volume_factor=factor)
                runs += rs
                rows.append([label, f"{ratio:.3f}", _dims(rs[0]["resolution"]), strategy, len(rs), _verdicts(rs),
                             _mstd(_vals(rs, "time_s")), _tmed(rs), _count(rs, "collision_checks"),
                             _mstd(_vals(rs, "iterations"), 2)])
    md = _table(["variant", "volume / bundled", "grid", "strategy", "trials", "verdicts", "total (s)", "median (s)",
                 "checks", "iterations"], rows)
    md += ("\nEach box keeps its centre and its longest edge; its two shorter edges scale by the square root of "
           "the volume factor (the frame's bars get thinner or thicker). A `feasible` verdict means the grid is "
           "too coarse for the thinner bars: the thin C-obstacle leaks between cell centres.\n")
    return SuiteResult("thin_thick", f"Thin and thick obstacles ({plan.thin_scene})",
                       f"seeds 0..{plan.trials - 1} (default), 0..{plan.slow_trials - 1} (other strategies)", md, runs)


# -- sequential against parallel ------------------------------------------------------------------
def suite_parallel(plan: Plan, out: Path | None) -> SuiteResult:
    """Collision checking on one thread against all cores (paper, Fig. ``fig:np``)."""
    from nopath.proof.collision import default_threads

    runs: list[dict] = []
    rows = []
    cores = default_threads()
    for name in plan.parallel_scenes:
        for cells in plan.parallel_cells:
            for strategy in plan.strategy_list():
                if strategy != "default" and name not in plan.sweep_paper_scenes:
                    continue
                meds = {}
                for threads in (1, cores):
                    rs = _tag(_detector_runs(plan, (name, 1.0), cells, _options(plan, strategy), threads),
                              suite="parallel", scene=name)
                    runs += rs
                    meds[threads] = rs
                one, many = meds[1], meds[cores]
                rows.append([name, _dims(one[0]["resolution"]), strategy, len(one), _verdicts(one + many),
                             _tmed(one), _tmed(many), _ratio(_median(_vals(one, "time_s")),
                                                             _median(_vals(many, "time_s"))),
                             _count(one, "collision_checks"),
                             _fmt(_median(_vals(one, "sampling_time_s"))), _fmt(_median(_vals(many, "sampling_time_s"))),
                             f"{PAPER_PARALLEL_SPEEDUP:g}x (4 cores)"])
    md = _table(["scene", "grid", "strategy", "trials", "verdicts", "1 thread median (s)",
                 f"{cores} threads median (s)", "speed-up", "checks", "sampling 1 thread (s)",
                 f"sampling {cores} threads (s)", "paper speed-up"], rows)
    md += ("\nThreads are those of the C++ batch collision checks (Pinocchio's `computeCollisionsInParallel`); "
           "batches under 256 configurations run on one thread either way.\n")
    return SuiteResult("parallel", "Sequential against parallel collision checking",
                       f"seeds 0..{plan.trials - 1} (default), 0..{plan.slow_trials - 1} (other strategies)", md, runs)


# -- baselines ------------------------------------------------------------------------------------
def suite_baselines(plan: Plan, out: Path | None) -> SuiteResult:
    """nopath against (a) the paper strategy, (b) brute force, (c) A*, (d) RRT-Connect."""
    runs: list[dict] = []
    rows = []
    for name in plan.baseline_scenes:
        for cells in plan.baseline_cells:
            ours = _tag(_detector_runs(plan, (name, 1.0), cells, _options(plan, "default")),
                        suite="baselines", scene=name, baseline="nopath default")
            grid = _dims(ours[0]["resolution"])
            base = _median(_vals(ours, "time_s"))
            entries = [("nopath default", ours, "")]
            if "paper" in STRATEGIES:
                entries.append(("(a) paper strategy", _detector_runs(plan, (name, 1.0), cells,
                                                                     _options(plan, "paper")), ""))
            bf = in_child(task_brute_force, (name, 1.0), cells, plan.brute_budget, limit=plan.brute_budget + 120.0)
            note = (f"budget of {plan.brute_budget:g} s ran out after {bf[0]['checks']:,} of {bf[0]['cells']:,} "
                    f"cells; all cells would take about {_fmt(bf[0]['projected_s'])} s"
                    if bf[0]["verdict"] == "unknown" else
                    f"checks {_fmt(bf[0]['check_time_s'])} s, one labelling {_fmt(bf[0]['label_time_s'], 4)} s, "
                    f"{bf[0]['components']} components")
            entries.append(("(b) brute force", bf, note))
            astar = _detector_runs(plan, (name, 1.0), cells, _options(plan, "paper"), method="astar")
            entries.append(("(c) A* in Algorithm 1", astar,
                            f"A* {_fmt(_median(_vals(astar, 'segmentation_time_s')))} s, "
                            f"{_median(_vals(astar, 'astar_expanded')):,.0f} cells expanded"))
            rrt = in_child(task_rrt, name, plan.rrt_budget, 0, cells, limit=plan.rrt_budget + 60.0)
            for r in rrt:
                r["verdict"] = "feasible" if r["solved"] else "unknown"
            entries.append(("(d) RRT-Connect", rrt, f"{rrt[0]['status']} after {_fmt(rrt[0]['time_s'])} s "
                            "(it cannot prove infeasibility)"))
            for label, rs, note in entries:
                _tag(rs, suite="baselines", scene=name, baseline=label)
                runs += rs if label != "nopath default" else []
                med = _median(_vals(rs, "time_s"))
                lower = _undecided(rs) > 0
                checks = _vals(rs, "collision_checks") or _vals(rs, "checks")
                rows.append([name, grid, label, len(rs), _verdicts(rs), ("≥ " if lower else "") + _fmt(med),
                             f"{_median(checks):,.0f}" if checks else "-",
                             "1.0x" if label == "nopath default" else _ratio(med, base, lower), note])
            runs += ours
    md = _table(["scene", "grid", "method", "trials", "verdicts", "median (s)", "checks", "time / nopath default",
                 "notes"], rows)
    md += (f"\nSame machine, same run, one method at a time. `≥`: the method ran out of its budget "
           f"(A* and the paper strategy {plan.slow_timeout:g} s, brute force {plan.brute_budget:g} s, "
           f"RRT-Connect {plan.rrt_budget:g} s), so the ratio is a lower bound. ")
    if plan.mode != "full":
        md += (f"{plan.mode.capitalize()} mode runs the baselines on the smallest grid only; brute force on the "
               "Kinova scenes takes minutes, so its budget cuts it short and the table gives its projection. ")
    paper = "; ".join(f"{s.upper()}: ours {lo}-{hi} s against A* {alo:,.0f}-{ahi:,.0f} s"
                      for s, ((lo, hi), (alo, ahi)) in PAPER_ASTAR.items())
    md += f"The paper's A* comparison (Fig. `astar`, MATLAB): {paper}.\n"
    return SuiteResult("baselines", "Baselines: paper strategy, brute force, A*, RRT-Connect",
                       f"seeds 0..{plan.trials - 1} (nopath), 0..{plan.slow_trials - 1} (paper strategy, A*), "
                       "seed 0 (RRT-Connect); brute force has no randomness", md, runs)


# -- OMPL benchmark log ---------------------------------------------------------------------------
def _ompl_statistics(logs: list[str], db: str) -> None:
    """Turn OMPL benchmark logs into a Planner Arena database with ``ompl_benchmark_statistics``."""
    Path(db).unlink(missing_ok=True)
    proc = subprocess.run([sys.executable, "-m", "ompl.ompl_benchmark_statistics", *logs, "-d", db],
                          capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise BenchError(f"ompl_benchmark_statistics could not parse {', '.join(logs)}: {proc.stderr.strip()}")


def suite_ompl(plan: Plan, out: Path | None) -> SuiteResult:
    """nopath's planner against RRT-Connect in ``ompl.tools.Benchmark``; the log parsed into a database."""
    tmp = None
    if out is None:
        tmp = tempfile.TemporaryDirectory(prefix="nopath-bench-")
        folder = Path(tmp.name)
    else:
        folder = out
    logs = [str(folder / ("ompl.log" if i == 0 else f"ompl_{name}.log")) for i, name in enumerate(plan.ompl_scenes)]
    db = str(folder / "ompl.db")
    try:
        summary = in_child(task_ompl, list(plan.ompl_scenes), None, plan.ompl_runs, plan.ompl_time, logs,
                           limit=len(plan.ompl_scenes) * plan.ompl_runs * 2 * (plan.ompl_time + 30.0) + 60.0)
        _ompl_statistics(logs, db)
        con = sqlite3.connect(db)
        try:
            rows = con.execute(
                "select experiments.name, plannerConfigs.name, count(*), sum(runs.infeasibility_proven), "
                "avg(runs.time), group_concat(runs.status) from runs join plannerConfigs on "
                "runs.plannerid = plannerConfigs.id join experiments on runs.experimentid = experiments.id "
                "group by experiments.name, plannerConfigs.name order by experiments.name, plannerConfigs.name"
            ).fetchall()
            enums = dict(con.execute("select value, description from enums where name = 'status'").fetchall())
        finally:
            con.close()
    finally:
        if tmp is not None:
            tmp.cleanup()
    if not any("NoPath" in r[1] or "nopath" in r[1].lower() for r in rows):
        raise BenchError(f"the OMPL database {db} has no runs of nopath's planner")
    table = []
    for exp, planner, count, proven, avg, statuses in rows:
        names = sorted({enums.get(int(s), s) for s in str(statuses).split(",")})
        table.append([exp, planner, count, int(proven or 0), _fmt(avg), ", ".join(map(str, names))])
    md = _table(["experiment", "planner", "runs", "infeasibility proven", "mean time (s)", "statuses"], table)
    files = [] if out is None else logs + [db]
    md += (f"\nTime limit {plan.ompl_time:g} s per run. "
           + (f"Logs: {', '.join(Path(p).name for p in logs)}; `ompl_benchmark_statistics` turned them into "
              f"`{Path(db).name}`, which Planner Arena opens. " if out is not None else "")
           + "nopath's runs carry the properties `infeasibility proven`, `nopath collision checks`, "
             "`nopath bitmap cells`, `nopath iterations` (Planner Arena shows INFEASIBLE as \"Unknown status\").\n")
    for r in summary:
        r["suite"] = "ompl"
    return SuiteResult("ompl", "OMPL benchmark: InfeasibilityPlanner against RRT-Connect",
                       "OMPL's own seeding", md, summary, files=files)


#: Suite name -> function, in the order ``nopath bench`` runs them.
SUITES: dict[str, Callable[[Plan, Path | None], SuiteResult]] = {
    "table1": suite_table1,
    "sweeps": suite_sweeps,
    "table4": suite_table4,
    "table5": suite_table5,
    "scaling": suite_scaling,
    "thin_thick": suite_thin_thick,
    "parallel": suite_parallel,
    "baselines": suite_baselines,
    "ompl": suite_ompl,
}
