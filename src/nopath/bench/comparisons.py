"""The suites that compare nopath with other methods in the same run: ``baselines`` ((a) the
paper strategy, (b) brute force, (c) A* in Algorithm 1, (d) RRT-Connect, with the ratio
to nopath; :mod:`nopath.bench.baselines` implements them) and ``ompl`` (nopath's OMPL
planner against RRT-Connect in ``ompl.tools.Benchmark``, the log parsed into a Planner
Arena database).
"""

from __future__ import annotations

import sqlite3
import subprocess
import sys
import tempfile
from pathlib import Path

from nopath.bench import tables as tb
from nopath.bench.child import BenchError, in_child
from nopath.bench.paper import PAPER_ASTAR
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.tasks import task_brute_force, task_ompl, task_rrt
from nopath.bench.trials import detector_trials, tag, trial_options
from nopath.bench.variants import Cells
from nopath.proof.detector import STRATEGIES

__all__ = ["suite_baselines", "suite_ompl"]

OURS = "nopath default"


# -- baselines ------------------------------------------------------------------------------------
def _brute_force(plan: Plan, name: str, cells: Cells) -> tuple[str, list[dict], str]:
    """(b): brute force within its budget, with its projection when the budget runs out."""
    bf = in_child(task_brute_force, (name, 1.0), cells, plan.brute_budget, limit=plan.brute_budget + 120.0)
    note = (f"budget of {plan.brute_budget:g} s ran out after {bf[0]['checks']:,} of {bf[0]['cells']:,} "
            f"cells; all cells would take about {tb.fmt(bf[0]['projected_s'])} s"
            if bf[0]["verdict"] == "unknown" else
            f"checks {tb.fmt(bf[0]['check_time_s'])} s, one labelling {tb.fmt(bf[0]['label_time_s'], 4)} s, "
            f"{bf[0]['components']} components")
    return "(b) brute force", bf, note


def _astar(plan: Plan, name: str, cells: Cells) -> tuple[str, list[dict], str]:
    """(c): Algorithm 1 with A* in place of the segmentation (paper strategy's seeds and budget)."""
    astar = detector_trials((name, 1.0), cells, trial_options(plan, "paper"), method="astar")
    return ("(c) A* in Algorithm 1", astar, f"A* {tb.fmt(tb.median(tb.values(astar, 'segmentation_time_s')))} s, "
            f"{tb.median(tb.values(astar, 'astar_expanded')):,.0f} cells expanded")


def _rrt(plan: Plan, name: str, cells: Cells) -> tuple[str, list[dict], str]:
    """(d): RRT-Connect alone, seed 0 (it cannot prove infeasibility)."""
    rrt = in_child(task_rrt, name, plan.rrt_budget, 0, cells, limit=plan.rrt_budget + 60.0)
    for r in rrt:
        r["verdict"] = "feasible" if r["solved"] else "unknown"
    note = f"{rrt[0]['status']} after {tb.fmt(rrt[0]['time_s'])} s (it cannot prove infeasibility)"
    return "(d) RRT-Connect", rrt, note


def _baseline_rows(plan: Plan, name: str, cells: Cells, runs: list[dict]) -> list[list]:
    """nopath's default strategy and every baseline on one scene and grid, one row each."""
    ours = tag(detector_trials((name, 1.0), cells, trial_options(plan, "default")),
               suite="baselines", scene=name, baseline=OURS)
    grid = tb.dims(ours[0]["resolution"])
    base = tb.median(tb.values(ours, "time_s"))
    entries = [(OURS, ours, "")]
    if "paper" in STRATEGIES:
        entries.append(("(a) paper strategy", detector_trials((name, 1.0), cells, trial_options(plan, "paper")), ""))
    entries += [_brute_force(plan, name, cells), _astar(plan, name, cells), _rrt(plan, name, cells)]
    rows = []
    for label, rs, note in entries:
        tag(rs, suite="baselines", scene=name, baseline=label)
        runs += rs if label != OURS else []
        med = tb.median(tb.values(rs, "time_s"))
        lower = tb.undecided(rs) > 0
        checks = tb.values(rs, "collision_checks") or tb.values(rs, "checks")
        rows.append([name, grid, label, len(rs), tb.verdicts(rs), ("≥ " if lower else "") + tb.fmt(med),
                     f"{tb.median(checks):,.0f}" if checks else "-",
                     "1.0x" if label == OURS else tb.ratio(med, base, lower), note])
    runs += ours
    return rows


def suite_baselines(plan: Plan, out: Path | None) -> SuiteResult:
    """nopath against (a) the paper strategy, (b) brute force, (c) A*, (d) RRT-Connect."""
    runs: list[dict] = []
    rows = [row for name in plan.baseline_scenes for cells in plan.baseline_cells
            for row in _baseline_rows(plan, name, cells, runs)]
    md = tb.table(["scene", "grid", "method", "trials", "verdicts", "median (s)", "checks", "time / nopath default",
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


def _ompl_database(db: str) -> tuple[list[tuple], dict]:
    """Per experiment and planner: runs, proofs, mean time and statuses; and the status names."""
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
    if not any("NoPath" in r[1] or "nopath" in r[1].lower() for r in rows):
        raise BenchError(f"the OMPL database {db} has no runs of nopath's planner")
    return rows, enums


def _ompl_run(plan: Plan, folder: Path) -> tuple[list[dict], list[str], str, list[tuple], dict]:
    """The benchmark in a child, its logs parsed: (summary, logs, database, rows, status names)."""
    logs = [str(folder / ("ompl.log" if i == 0 else f"ompl_{name}.log")) for i, name in enumerate(plan.ompl_scenes)]
    db = str(folder / "ompl.db")
    summary = in_child(task_ompl, list(plan.ompl_scenes), None, plan.ompl_runs, plan.ompl_time, logs,
                       limit=len(plan.ompl_scenes) * plan.ompl_runs * 2 * (plan.ompl_time + 30.0) + 60.0)
    _ompl_statistics(logs, db)
    return (summary, logs, db, *_ompl_database(db))


def suite_ompl(plan: Plan, out: Path | None) -> SuiteResult:
    """nopath's planner against RRT-Connect in ``ompl.tools.Benchmark``; the log parsed into a database."""
    if out is None:
        with tempfile.TemporaryDirectory(prefix="nopath-bench-") as tmp:
            summary, logs, db, rows, enums = _ompl_run(plan, Path(tmp))
    else:
        summary, logs, db, rows, enums = _ompl_run(plan, out)
    table = []
    for exp, planner, n, proven, avg, statuses in rows:
        names = sorted({enums.get(int(s), s) for s in str(statuses).split(",")})
        table.append([exp, planner, n, int(proven or 0), tb.fmt(avg), ", ".join(map(str, names))])
    md = tb.table(["experiment", "planner", "runs", "infeasibility proven", "mean time (s)", "statuses"], table)
    files = [] if out is None else logs + [db]
    md += (f"\nTime limit {plan.ompl_time:g} s per run. "
           + (f"Logs: {', '.join(Path(p).name for p in logs)}; `ompl_benchmark_statistics` turned them into "
              f"`{Path(db).name}`, which Planner Arena opens. " if out is not None else "")
           + "nopath's runs carry the properties `infeasibility proven`, `nopath collision checks`, "
             "`nopath bitmap cells`, `nopath iterations` (Planner Arena shows INFEASIBLE as \"Unknown status\").\n")
    return SuiteResult("ompl", "OMPL benchmark: InfeasibilityPlanner against RRT-Connect",
                       "OMPL's own seeding", md, tag(summary, suite="ompl"), files=files)
