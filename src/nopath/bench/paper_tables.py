"""The suites that reproduce the paper's tables: ``table1``, ``sweeps`` (Tables 2 and 3),
``table4`` and ``table5``, each beside the paper's numbers (:mod:`nopath.bench.paper`).

Each suite takes a :class:`~nopath.bench.plan.Plan` and the output folder and returns a
:class:`~nopath.bench.plan.SuiteResult`; nothing here prints.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from nopath.bench import tables as tb
from nopath.bench.paper import PAPER_TABLE1_STATS, PAPER_TABLE2, PAPER_TABLE3, PAPER_TABLE4, PAPER_TABLE5
from nopath.bench.cold import cold_run
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.tasks import task_ladder, task_race, task_rrt
from nopath.bench.trials import detector_trials, tag, trial, trial_options
from nopath.bench.variants import is_bundled

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: A row of Table 1 in the paper: (cells per joint, ns, iterations, segmentation, total), each ``(mean, std)``.
PaperRow = tuple[tuple[int, ...], int, tuple[float, float], tuple[float, float], tuple[float, float]]

__all__ = ["OUR_S1_GRIDS", "RACE_OVERHEAD_TARGET", "TABLE4_TARGETS", "suite_sweeps", "suite_table1", "suite_table4",
           "suite_table5", "table1_cells"]

#: Our S1 tiles x and y at 1, 0.75 and 0.5 units and theta at 10, 7.5 and 5 deg, as the
#: paper's caption says; the paper's printed middle and last y counts do not match it.
OUR_S1_GRIDS = [(34, 20, 36), (45, 27, 48), (68, 40, 72)]

#: Issue 3's target: a race on a feasible scene takes at most this much longer than RRT-Connect alone.
RACE_OVERHEAD_TARGET = 0.15

#: Issue 5's targets for the ladder on this 2-core machine: cells per joint -> seconds (median).
TABLE4_TARGETS = {36: 0.5, 72: 2.0}


def table1_cells(name: str, level: int) -> tuple[int | tuple[int, ...], PaperRow | None]:
    """Cells per joint of Table 1's row ``level`` for a scene, and the paper's row (or ``None``).

    Scenes the paper does not have (issue 7's ``wall4`` and ``thin4``, say) get 36, 48
    and 72 cells per joint, the paper's 10, 7.5 and 5 degree steps.
    """
    rows = PAPER_TABLE1_STATS.get(name)
    if rows is None:
        return (36, 48, 72)[level], None
    return (OUR_S1_GRIDS[level] if name == "s1" else rows[level][0]), rows[level]


# -- Table 1 ------------------------------------------------------------------------------------
_TABLE1_HEAD = ["scene", "grid", "cells", "strategy", "ns", "trials", "verdicts", "iterations", "segmentation (s)",
                "total (s)", "median (s)", "checks", "SpeedUp blocked", "peak MB", "vs default (median)",
                "paper iterations", "paper segmentation (s)", "paper total (s)", "paper / ours (median)"]


def _table1_row(name: str, ns: int, paper: PaperRow | None, strategy: str, rs: list[dict], base: float | None
                ) -> list[Any]:
    """One strategy's row of Table 1 beside the paper's row ``paper`` (or ``None``)."""
    med = tb.median(tb.values(rs, "time_s"))
    ptotal = paper[4][0] if paper else None
    return [
        name, tb.dims(rs[0]["resolution"]), f"{rs[0]['cells']:,}", strategy, ns, len(rs), tb.verdicts(rs),
        tb.mean_std(tb.values(rs, "iterations"), 2), tb.mean_std(tb.values(rs, "segmentation_time_s")),
        tb.mean_std(tb.values(rs, "time_s")), tb.median_time(rs), tb.count(rs, "collision_checks"),
        tb.count(rs, "speedup_blocked"), tb.largest(rs, "peak_rss_mb"),
        "1.0x" if strategy == "default" else tb.ratio(med, base, tb.undecided(rs) > 0),
        f"{paper[2][0]:.2f}" if paper else "-", f"{paper[3][0]:.2f}" if paper else "-",
        f"{ptotal:.2f} ± {paper[4][1]:.2f}" if paper else "-",
        tb.ratio(ptotal, med) if tb.undecided(rs) == 0 else "-",
    ]


def _table1_strategies(plan: Plan, name: str, notes: list[str]) -> list[str]:
    """The strategies of a scene's rows (only ``default`` on the plan's fast-only scenes)."""
    strategies = [st for st in plan.strategy_list() if st == "default" or name not in plan.table1_fast_only]
    if len(strategies) < len(plan.strategy_list()):
        notes.append(f"{name}: only the default strategy in {plan.mode} mode: the budget cannot cut short "
                     "the other strategies' full relabel of a 5-D bitmap (full mode runs them)")
    return strategies


def _table1_level(plan: Plan, name: str, level: int, notes: list[str], rows: list, plot: list) -> list[dict]:
    """Run one resolution row of a scene (every strategy); append its table rows and bars."""
    cells, paper = table1_cells(name, level)
    ns = paper[1] if paper else 100
    strategies = _table1_strategies(plan, name, notes)
    # one child per row: the scene is loaded once for every strategy's trials
    rs = tag(detector_trials((name, 1.0), cells, [o for st in strategies for o in trial_options(plan, st, ns=ns)]),
             suite="table1", scene=name, level=level)
    by_strategy = {st: [r for r in rs if r["strategy"] == st] for st in strategies}
    base = tb.median(tb.values(by_strategy.get("default", []), "time_s"))
    for strategy, mine in by_strategy.items():
        rows.append(_table1_row(name, ns, paper, strategy, mine, base))
        if strategy == plan.strategy_list()[0]:
            plot.append((f"{name}\n{tb.dims(mine[0]['resolution'])}", paper[4][0] if paper else None, {}))
        plot[-1][2][strategy] = tb.median(tb.values(mine, "time_s"))
    return rs


def suite_table1(plan: Plan, out: Path | None) -> SuiteResult:
    """Table 1: S1-S6 at the paper's resolutions, every strategy, beside the paper."""
    runs: list[dict] = []
    rows: list[list] = []
    notes: list[str] = []
    plot: list = []  # (label, paper total, {strategy: median})
    for name in plan.table1_scenes:
        if not is_bundled(name):
            notes.append(f"{name}: not bundled in this checkout, left out")
            continue
        for level in plan.table1_levels:
            runs += _table1_level(plan, name, level, notes, rows, plot)
    md = tb.table(_TABLE1_HEAD, rows)
    md += ("\n`checks`, `SpeedUp blocked`: medians over the trials. `peak MB`: the most resident memory a "
           "trial held beyond the process before it (largest over the trials; see `nopath.bench.child`). "
           "`≥`: some trial ran out of its budget "
           f"({plan.timeout:g} s default, {plan.slow_timeout:g} s other strategies), so the median is a "
           "lower bound. The paper's times are MATLAB on a 4-core laptop.\n")
    md += "".join(f"- {n}\n" for n in dict.fromkeys(notes))
    figures = {"table1.png": _bar_plot(plot, "Table 1: total time per row")} if plot else {}
    seeds = f"seeds 0..{plan.trials - 1} (default strategy), 0..{plan.slow_trials - 1} (other strategies)"
    shown = ", ".join(dict.fromkeys(r["scene"].upper() if r["scene"] in PAPER_TABLE1_STATS else r["scene"]
                                    for r in runs))
    return SuiteResult("table1", f"Table 1: infeasibility proofs ({shown})", seeds, md, runs, figures)


def _bar_plot(plot: list, title: str) -> Figure:
    """Bars per row: the paper's total time beside each strategy's median (log scale)."""
    fig, (ax,) = tb.figure(width=max(6.4, 1.3 * len(plot)))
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
def _sweep_runs(plan: Plan, strategies: list[str], notes: list[str]) -> tuple[list[dict], dict[tuple, list[dict]]]:
    """Every sweep point's runs, and the runs by ``(scene, cells, strategy, ns, d)``."""
    points = sorted({(100, d) for d in plan.sweep_d} | {(ns, 5) for ns in plan.sweep_ns})
    runs: list[dict] = []
    results: dict[tuple, list[dict]] = {}
    for name in plan.sweep_scenes:
        for cells in plan.sweep_cells:
            for strategy in strategies:
                if strategy != "default" and name not in plan.sweep_paper_scenes:
                    notes.append(f"{name} at {cells}: the {strategy} strategy is left out in {plan.mode} mode "
                                 "(it does not finish within this mode's budget; see Table 1)")
                    continue
                seeds = plan.seeds(True) if strategy != "default" else list(range(plan.sweep_trials))
                opts = [o for ns, d in points for o in trial_options(plan, strategy, ns=ns, d=d, seeds=seeds)]
                rs = tag(detector_trials((name, 1.0), cells, opts), suite="sweeps", scene=name)
                runs += rs
                for r in rs:
                    results.setdefault((name, cells, strategy, r["ns"], r["d"]), []).append(r)
    return runs, results


def _sweep_table(plan: Plan, ax: Axes, strategies: list[str], results: dict, label: str, key: str,
                 points: tuple[int, ...], fixed: int, paper_table: dict) -> str:
    """One of Tables 2 and 3 (``key`` swept over ``points``, the other parameter ``fixed``), plotted on ``ax``."""
    rows = []
    for name in plan.sweep_scenes:
        for cells in plan.sweep_cells:
            paper = paper_table.get(name, {}).get(cells)
            if paper:
                rows.append([name, f"{cells}^4", "paper (MATLAB)"]
                            + [f"{paper[v][0]:.2f} ± {paper[v][1]:.2f}" for v in points])
                ax.plot(points, [paper[v][0] for v in points], "--", label=f"{name} {cells} paper (MATLAB)")
            for strategy in strategies:
                keys = [(name, cells, strategy, fixed if key == "d" else v, v if key == "d" else fixed)
                        for v in points]
                if keys[0] not in results:
                    continue
                grid = tb.dims(results[keys[0]][0]["resolution"])
                rows.append([name, grid, strategy]
                            + [tb.mean_std(tb.values(results[k], "time_s")) + (" (≥)" if tb.undecided(results[k])
                                                                                else "") for k in keys])
                ax.plot(points, [tb.median(tb.values(results[k], "time_s")) or np.nan for k in keys], "o-",
                        label=f"{name} {grid} {strategy}")
    ax.set_xlabel(key)
    ax.set_ylabel("time to a verdict (s)")
    ax.set_yscale("log")
    ax.set_title(label, fontsize=9)
    ax.legend(fontsize=6)
    return f"**{label}**\n\n" + tb.table(["scene", "grid", "strategy"] + [f"{key} = {v}" for v in points], rows) + "\n"


def suite_sweeps(plan: Plan, out: Path | None) -> SuiteResult:
    """Tables 2 and 3: the d sweep (ns = 100) and the ns sweep (d = 5) on S3 and S4."""
    strategies = [s for s in ("paper", "default") if s in plan.strategy_list()]
    notes: list[str] = []
    runs, results = _sweep_runs(plan, strategies, notes)
    fig, axes = tb.figure(2)
    md = _sweep_table(plan, axes[0], strategies, results, "Table 2: d sweep (ns = 100), total time (s)", "d",
                      plan.sweep_d, 100, PAPER_TABLE2)
    md += _sweep_table(plan, axes[1], strategies, results, "Table 3: ns sweep (d = 5), total time (s)", "ns",
                       plan.sweep_ns, 5, PAPER_TABLE3)
    md += "".join(f"- {n}\n" for n in dict.fromkeys(notes))
    md += "- `(≥)`: some trial ran out of its budget; its time counts as the budget.\n"
    seeds = (f"seeds 0..{plan.sweep_trials - 1} (default strategy), 0..{plan.slow_trials - 1} (paper strategy) "
             "per point")
    return SuiteResult("sweeps", "Tables 2 and 3: the d and ns sweeps", seeds, md, runs, {"sweeps.png": fig})


# -- Table 4 ------------------------------------------------------------------------------------
def _table4_row(name: str, cells: int, rs: list[dict]) -> list:
    """One ladder row of Table 4 beside the paper and issue 5's target."""
    times = tb.values(rs, "time_s")
    med = tb.median(times)
    paper = PAPER_TABLE4.get(name, {}).get(cells)
    target = TABLE4_TARGETS.get(cells)
    ks = sorted({r["proved_at"] for r in rs if r["proved_at"] is not None})
    return [name, f"{cells} per joint", len(rs), tb.verdicts(rs), ", ".join(map(str, ks)) or "-", tb.mean_std(times),
            tb.median_time(rs), tb.fmt(max(times) if times else None), tb.count(rs, "collision_checks"),
            tb.largest(rs, "peak_rss_mb"), "-" if target is None else f"≤ {target:g}",
            "-" if target is None else ("yes" if med <= target and not tb.undecided(rs) else "no"),
            f"{paper[0]:.2f} ± {paper[1]:.2f}" if paper else "-", tb.ratio(paper[0] if paper else None, med)]


def suite_table4(plan: Plan, out: Path | None) -> SuiteResult:
    """Table 4: S7 (6-DOF) and S8 (7-DOF) through the quotient ladder, beside the paper."""
    runs: list[dict] = []
    rows = []
    seeds = list(range(plan.ladder_seeds))
    for name in plan.ladder_scenes:
        for cells in plan.ladder_cells:
            rs = tag(trial(task_ladder, name, cells, seeds, plan.timeout,
                           limit=len(seeds) * plan.timeout + 60.0, proved_at=None), suite="table4", scene=name)
            runs += rs
            rows.append(_table4_row(name, cells, rs))
    head = ["scene", "grid", "seeds", "verdicts", "proved at k", "total (s)", "median (s)", "max (s)",
            "checks", "peak MB", "target (s, median)", "target met", "paper (s)", "paper / ours (median)"]
    md = tb.table(head, rows)
    md += ("\nThe ladder tries joints 1..k for k = 1, 2, ... and stops at the first level that proves "
           "infeasibility (`nopath.quotient`); the paper proves both in the 3-D C-space of joints 1-3, "
           "chosen by hand. Targets from issue 5 (this 2-core machine).\n")
    return SuiteResult("table4", "Table 4: S7 and S8 (6- and 7-DOF) by quotient reduction",
                       f"seeds 0..{len(seeds) - 1}", md, runs)


# -- Table 5 ------------------------------------------------------------------------------------
def _races(plan: Plan, name: str, rrt_budget: float) -> tuple[list[dict], list[dict], list[dict]]:
    """``race_trials`` races on a scene (warm: in a child whose fork server is up), as many
    cold ones (a fresh ``nopath solve`` process each, :func:`~nopath.bench.cold.cold_run`)
    and as many RRT-Connect runs alone (budget ``rrt_budget``)."""
    limit = plan.race_limit + 60.0
    races, cold, alone = [], [], []
    for seed in range(plan.race_trials):
        races += tag(trial(task_race, name, plan.race_limit, seed, limit=limit), suite="table5", scene=name,
                     kind="race")
        cold.append(tag([cold_run("solve", name, "--seed", str(seed), "--time-limit", f"{plan.race_limit:g}")],
                        suite="table5", scene=name, kind="race_cold", seed=seed)[0])
        alone += tag(trial(task_rrt, name, rrt_budget, seed, limit=rrt_budget + 60.0), suite="table5",
                     scene=name, kind="rrt_connect")
    return races, cold, alone


def _cold_cells(cold: list[dict]) -> list[str]:
    """Table 5's cold columns: verdicts, race time and process wall time (medians)."""
    return [tb.verdicts(cold), tb.median_time(cold), tb.median_time(cold, "wall_s")]


def _feasible_row(name: str, rs: list[dict], cold: list[dict], alone: list[dict]) -> list:
    """A feasible variant's race (warm and cold) against RRT-Connect alone, beside the paper."""
    med = tb.median(tb.values(rs, "time_s"))
    solo = tb.median([r["wall_s"] for r in alone if r.get("solved")])
    overhead = None if med is None or not solo else (med - solo) / solo
    paper = PAPER_TABLE5.get(name)
    return [name, len(rs), tb.verdicts(rs), tb.verdicts(rs, "winner"), tb.mean_std(tb.values(rs, "time_s")),
            tb.median_time(rs), *_cold_cells(cold), tb.verdicts(alone, "status"), tb.fmt(solo),
            "-" if overhead is None else f"{100 * overhead:+.0f}%",
            "-" if overhead is None else ("yes" if overhead <= RACE_OVERHEAD_TARGET else "no"),
            f"{paper:.2f}" if paper else "-",
            tb.ratio(paper, med) if paper and not tb.undecided(rs) else "-"]


def _feasible_section(plan: Plan, runs: list[dict]) -> str:
    """Table 5 proper: the race on the feasible variants."""
    rows = []
    for name in plan.feasible_scenes:
        rs, cold, alone = _races(plan, name, plan.race_limit)
        runs += rs + cold + alone
        rows.append(_feasible_row(name, rs, cold, alone))
    if not rows:
        return ""
    md = "**Feasible variants: race (RRT-Connect against the detector) and RRT-Connect alone**\n\n" + tb.table(
        ["scene", "trials", "verdicts", "winner", "race time (s)", "race median (s)", "cold: verdicts",
         "cold: race median (s)", "cold: process wall (s)", "RRT-Connect alone",
         "RRT-Connect alone median (s)", "race overhead", f"overhead ≤ {100 * RACE_OVERHEAD_TARGET:.0f}%",
         "paper RRT-Connect (s)", "paper / ours (median)"], rows)
    return md + ("\nBoth times run from the loaded scene to the answer, the collision checker's construction and "
                 "OMPL's setup included. RRT-Connect alone runs in a fresh process with the trial's OMPL seed; the "
                 "race's RRT-Connect runs after a warm-up race, so the two grow different trees and, over few "
                 "trials, the overhead (race median over RRT-Connect's alone) carries RRT-Connect's own spread. "
                 "Cold: the same race as a user meets it, a fresh `nopath solve --seed S` process each (its race "
                 "time as it reports it, and the process's wall time from start to exit). "
                 f"Issue 3 target: at most {100 * RACE_OVERHEAD_TARGET:.0f}%.\n\n")


def _infeasible_section(plan: Plan, runs: list[dict]) -> str:
    """The race's overhead on infeasible scenes against the detector alone and RRT-Connect alone."""
    rows = []
    for name in plan.race_infeasible_scenes:
        race_runs, cold, rrt_runs = _races(plan, name, plan.rrt_budget)
        alone = tag(detector_trials((name, 1.0), None,
                                    trial_options(plan, "default", seeds=list(range(plan.race_trials)))),
                    suite="table5", scene=name, kind="detector")
        runs += race_runs + cold + rrt_runs + alone
        r_med, d_med = tb.median(tb.values(race_runs, "time_s")), tb.median(tb.values(alone, "time_s"))
        rows.append([name, tb.dims(alone[0]["resolution"]), tb.verdicts(race_runs), tb.verdicts(race_runs, "winner"),
                     tb.median_time(race_runs), *_cold_cells(cold), tb.median_time(alone),
                     tb.fmt(r_med - d_med if r_med is not None and d_med is not None else None),
                     f"{tb.verdicts(rrt_runs, 'status')} after {tb.fmt(tb.median(tb.values(rrt_runs, 'time_s')))} s"])
    if not rows:
        return ""
    md = ("**Infeasible scenes: race against the detector alone and RRT-Connect alone**\n\n" + tb.table(
        ["scene", "grid", "race verdicts", "race winner", "race median (s)", "cold: verdicts",
         "cold: race median (s)", "cold: process wall (s)", "detector alone median (s)",
         "race overhead (s)", f"RRT-Connect alone ({plan.rrt_budget:g} s budget)"], rows))
    return md + ("\nThe race's overhead (warm race median minus the detector alone) is what racing costs beyond "
                 "the proof: the detector's worker process, the shared bitmap, RRT-Connect's share of the CPU. Warm "
                 "races run in a process whose fork server is already up, as in a planner that answers many queries; "
                 "cold ones are fresh `nopath solve` processes, which pay the server's start unless the detector "
                 "decides in the racing process first (the race's head start, `nopath.planning.race`). "
                 "RRT-Connect alone cannot decide an infeasible query: it only runs out of time.\n")


def suite_table5(plan: Plan, out: Path | None) -> SuiteResult:
    """Table 5: the race on feasible variants, and its overhead on infeasible scenes."""
    runs: list[dict] = []
    md = _feasible_section(plan, runs) + _infeasible_section(plan, runs)
    md += f"\nRace time limit {plan.race_limit:g} s. The paper reports RRT-Connect's average planning time.\n"
    return SuiteResult("table5", "Table 5: feasible plans by the race (Algorithm 6)",
                       f"seeds 0..{plan.race_trials - 1} (each race in a fresh process, OMPL seeded with it)",
                       md, runs)
