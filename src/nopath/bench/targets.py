"""Suites of ``nopath bench`` that check the issues' targets: ``speed``, ``strategies`` and ``oracle``.

* ``speed`` (issue 7): the default strategy at 72 cells per joint on S2-S6 and the
  stress scene ``wall4``, and at 90 on the feasible long-way scenes (issue 13), medians over 5 seeds in full mode (1 in quick mode), with
  peak memory and checks as a share of the cells, beside each target; the time of one
  start/goal connectivity check on a 72^5 bitmap; and ``--strategy paper`` on S3 at
  72^4 for the 50x ratio (its budget makes that time a lower bound when it runs out).
* ``strategies`` (issue 7): the default strategy against the paper strategy on every
  bundled scene at its own resolution, as ``nopath check`` proves it (robots above
  :data:`~nopath.prove.LADDER_ABOVE` joints through the quotient ladder, by
  :func:`nopath.prove_problem`'s rule): at least as fast everywhere, and the verdicts
  agree where both decide.
* ``oracle`` (issue 3): the feasibility oracle's first query against the same query
  repeated in the unchanged scene, on an infeasible and a feasible scene (target:
  the repeat at least 10x faster).

Every trial runs in a child process (:func:`nopath.bench.child.in_child`).
"""

from __future__ import annotations

import logging
from dataclasses import replace
from pathlib import Path

from nopath.bench import tables as tb
from nopath.bench.child import BenchError, in_child
from nopath.bench.plan import PLANS, Plan, SuiteResult
from nopath.bench.tasks import task_oracle, task_scaling, task_surface
from nopath.bench.trials import detector_trials, tag, trial, trial_options
from nopath.bench.variants import TORUS, is_bundled, load_variant
from nopath.model.scenes import scenes_dir

__all__ = ["ORACLE_TARGET", "PAPER_RATIO_TARGET", "SEGMENTATION_TARGET", "SPEED_TARGETS", "SURFACE_RATIO_TARGET",
           "suite_oracle", "suite_speed", "suite_strategies"]

log = logging.getLogger(__name__)

#: Issue 7: (scene, cells per joint) -> (median seconds, peak MB or None, largest share of cells checked or None).
SPEED_TARGETS: dict[tuple[str, int], tuple[float, float | None, float | None]] = {
    ("s2", 72): (0.2, None, None),
    ("s3", 72): (1.0, None, 0.02),
    ("s4", 72): (1.0, None, None),
    ("s5", 72): (3.0, 1500.0, None),
    ("s6", 72): (3.0, 1500.0, None),
    ("wall4", 72): (5.0, None, None),
    # issue 13: the only passage goes the long way round joint 1 (feasible)
    ("longway4", 90): (20.0, None, None),
}
#: Issue 7: one start/goal connectivity check of a 72^5 bitmap (s).
SEGMENTATION_TARGET = 5.0
#: Issue 7: checks on ``wall4`` at 72^4 at most this many times the separating surface's cells.
SURFACE_RATIO_TARGET = 3.0
#: Issue 7: the default strategy at least this many times faster than the paper's on S3 at 72^4.
PAPER_RATIO_TARGET = 50.0
#: Issue 3: a repeated oracle query at least this many times faster than the first.
ORACLE_TARGET = 10.0

_ROWS = [("s2", 72), ("s3", 72), ("s4", 72), ("s5", 72), ("s6", 72), ("wall4", 72),
         ("longway3", 90), ("longway4", 90)]
#: mode -> (speed rows, seeds, paper-strategy budget (s), segmentation scene or None,
#: row whose checks are compared with its separating surface)
_SPEED = {
    "tiny": ([(TORUS, 72)], 1, 5.0, None, (TORUS, 72)),
    "quick": (_ROWS, 1, 60.0, "s5", ("wall4", 72)),
    "full": (_ROWS, 5, 300.0, "s5", ("wall4", 72)),
}
#: mode -> (oracle scenes, trials)
_ORACLE = {
    "tiny": ((TORUS,), 1),
    "quick": (("s2", "s4_feasible"), 1),
    "full": (("s2", "s3", "s4", "s3_feasible", "s4_feasible", "s6_feasible"), 5),
}


def _speed_row(name: str, cells: int, rs: list[dict]) -> list:
    """One scene's default-strategy row beside issue 7's targets for it."""
    med = tb.median(tb.values(rs, "time_s"))
    peak = max(tb.values(rs, "peak_rss_mb"), default=None)
    share = tb.median([r["collision_checks"] / r["cells"] for r in rs if r.get("cells")])
    t_target, mem_target, share_target = SPEED_TARGETS.get((name, cells), (None, None, None))
    ok_t = None if t_target is None or med is None else (med <= t_target and not tb.undecided(rs))
    ok_m = None if mem_target is None or peak is None else peak <= mem_target
    ok_s = None if share_target is None or share is None else share <= share_target
    return [name, tb.dims(rs[0]["resolution"]), len(rs), tb.verdicts(rs), tb.fmt(med),
            "-" if t_target is None else f"≤ {t_target:g}", tb.met(ok_t),
            tb.largest(rs, "peak_rss_mb"), "-" if mem_target is None else f"≤ {mem_target:,.0f}", tb.met(ok_m),
            tb.count(rs, "collision_checks"), "-" if share is None else f"{100 * share:.3f}%",
            "-" if share_target is None else f"≤ {100 * share_target:g}%", tb.met(ok_s)]


def _segmentation_row(seg_scene: str, runs: list[dict]) -> list | None:
    """One connectivity check of the 72^5 bitmap Algorithm 1's loop leaves (prefix sweep off)."""
    try:
        r = in_child(task_scaling, seg_scene, 72, 0, 3, False, limit=900.0)[0]
    except BenchError as exc:
        log.warning("%s", exc)
        runs.append({"suite": "speed", "kind": "segmentation", "error": str(exc)})
        return None
    runs.append({**r, "suite": "speed", "kind": "segmentation"})
    t = r.get("run_state_s")
    return [f"one start/goal connectivity check of the 72^5 bitmap that Algorithm 1's loop leaves on "
            f"{seg_scene} (prefix sweep off: with it, {seg_scene} is proved before the full grid is "
            f"segmented), as the detector runs it, on the uint8 state "
            f"({tb.fmt(r.get('run_state_peak_mb'), 0)} MB scratch); on a bool mask: "
            f"{tb.fmt(r.get('run_union_find_s'))} s", tb.fmt(t),
            f"≤ {SEGMENTATION_TARGET:g}", tb.met(t is not None and t <= SEGMENTATION_TARGET)]


def _surface_row(name: str, cells: int, checks: float, runs: list[dict]) -> list | None:
    """A scene's median checks against the cells of its separating surface (brute force, cached)."""
    try:
        r = in_child(task_surface, name, cells, limit=1800.0)
    except BenchError as exc:
        log.warning("%s", exc)
        runs.append({"suite": "speed", "kind": "surface", "error": str(exc)})
        return None
    runs.append({**r, "suite": "speed", "kind": "surface"})
    ratio = checks / r["smaller"] if r["smaller"] else None
    target = SURFACE_RATIO_TARGET if name == "wall4" else None
    side = "start" if r["start_side"] <= r["goal_side"] else "goal"
    how = "cached" if r["cached"] else f"{r['time_s']:.0f} s"
    return [f"{name} {cells}^{len(load_variant((name, 1.0)).start)}: median checks "
            f"({checks:,.0f}) against the cells of its separating surface ({r['smaller']:,}, "
            f"blocked cells next to the {side}'s component; brute force, {how})",
            "-" if ratio is None else f"{ratio:.2f}x", "-" if target is None else f"≤ {target:g}x",
            tb.met(None if ratio is None or target is None else ratio <= target)]


def _paper_row(plan: Plan, scene: str, budget: float, default_median: float, runs: list[dict]) -> list:
    """The paper strategy once (seed 0, ``budget`` s) at 72 cells per joint, against the default's median."""
    opts = [replace(o, timeout=budget) for o in trial_options(plan, "paper", seeds=[0])]
    paper = tag(detector_trials((scene, 1.0), 72, opts), suite="speed", scene=scene, kind="paper")
    runs += paper
    pt = tb.median(tb.values(paper, "time_s"))
    bound = bool(tb.undecided(paper))
    ratio = None if pt is None else pt / default_median
    return [f"--strategy paper on {scene} 72^{len(load_variant((scene, 1.0)).start)} (seed 0, budget "
            f"{budget:g} s): {tb.verdicts(paper)} in {('≥ ' if bound else '')}{tb.fmt(pt)} s; ratio to default",
            tb.ratio(pt, default_median, bound), f"≥ {PAPER_RATIO_TARGET:g}x",
            tb.met(None if ratio is None else ratio >= PAPER_RATIO_TARGET)]


def _speed_seeds(plan: Plan, seeds: int) -> int:
    """The mode's speed seeds, unless ``--trials`` changed the plan's trials."""
    return seeds if plan.trials == PLANS[plan.mode].trials else plan.trials


def suite_speed(plan: Plan, out: Path | None) -> SuiteResult:
    """Issue 7's targets for the default strategy, measured side by side with the paper strategy on S3."""
    rows_spec, seeds, paper_budget, seg_scene, surface_row = _SPEED[plan.mode]
    seeds = _speed_seeds(plan, seeds)
    runs: list[dict] = []
    rows, medians, checks = [], {}, {}
    for name, cells in (spec for spec in rows_spec if is_bundled(spec[0])):
        rs = tag(detector_trials((name, 1.0), cells, trial_options(plan, "default", seeds=list(range(seeds)))),
                 suite="speed", scene=name)
        runs += rs
        medians[name] = tb.median(tb.values(rs, "time_s"))
        checks[name] = tb.median(tb.values(rs, "collision_checks"))
        rows.append(_speed_row(name, cells, rs))
    md = "**Default strategy at 72 cells per joint (the long-way scenes of issue 13 at 90)**\n\n" + tb.table(
        ["scene", "grid", "seeds", "verdicts", "median (s)", "target (s)", "met", "peak MB", "target MB", "met",
         "checks (median)", "checks / cells", "target", "met"], rows)
    extra = [_segmentation_row(seg_scene, runs) if seg_scene is not None else None]
    if surface_row is not None and checks.get(surface_row[0]):
        extra.append(_surface_row(*surface_row, checks[surface_row[0]], runs))
    scene = "s3" if plan.mode != "tiny" else TORUS
    if medians.get(scene):
        extra.append(_paper_row(plan, scene, paper_budget, medians[scene], runs))
    extra = [row for row in extra if row is not None]
    if extra:
        md += ("\n**Segmentation, checks against the surface, and the paper strategy**\n\n"
               + tb.table(["what", "measured", "target", "met"], extra))
    md += ("\nTargets from issue 7 (this 2-core machine). Peak memory is the trial's resident high-water mark "
           "beyond what its process held before (`nopath.bench.child`). The paper's own times for these rows "
           "(4-core laptop, MATLAB) are in Table 1 (`table1.md`).\n")
    return SuiteResult("speed", "Speed targets (issue 7)", f"seeds 0..{seeds - 1}", md, runs)


#: mode -> (scenes or None for every bundled scene, scenes left out, default seeds, paper-strategy budget (s))
_STRATEGIES = {
    "tiny": ((TORUS,), (), 1, 5.0),
    # the feasible 6/7-joint variants take the ladder up to the full grid (tens of
    # seconds; the race of Table 5 answers them): full mode only
    "quick": (None, ("s7_feasible", "s8_feasible"), 1, 10.0),
    "full": (None, (), 3, 300.0),
}


def _strategy_runs(plan: Plan, name: str, strategy: str, seeds: list[int], budget: float) -> list[dict]:
    """Proofs at the scene's own resolution as ``nopath check`` runs them: :func:`nopath.prove_problem`
    decides between Algorithm 1 and the quotient ladder (:func:`nopath.prove.uses_ladder`)."""
    opts = [replace(o, timeout=budget) for o in trial_options(plan, strategy, seeds=seeds)]
    rs = detector_trials((name, 1.0), None, opts, limit=len(seeds) * (budget + 60.0) + 60.0)
    return tag(rs, suite="strategies", scene=name, strategy=strategy)


def _strategies_row(name: str, ours: list[dict], paper: list[dict]) -> list:
    """One scene: the default strategy's median against the paper strategy's one run."""
    t_ours, t_paper = tb.median(tb.values(ours, "time_s")), tb.median(tb.values(paper, "time_s"))
    bound = bool(tb.undecided(paper))
    decided = {r["verdict"] for r in ours + paper if r.get("verdict") in ("infeasible", "feasible")}
    # nothing to compare when neither decided within its budget
    faster = (None if t_ours is None or t_paper is None or (tb.undecided(ours) and bound)
              else t_ours <= t_paper and not tb.undecided(ours))
    grid = "ladder" if ours and "levels" in ours[0] else (tb.dims(ours[0]["resolution"]) if ours else "-")
    return [name, grid, tb.verdicts(ours), tb.fmt(t_ours), tb.verdicts(paper),
            ("≥ " if bound else "") + tb.fmt(t_paper), tb.ratio(t_paper, t_ours, bound), tb.met(faster),
            "yes" if len(decided) <= 1 else "NO"]


def suite_strategies(plan: Plan, out: Path | None) -> SuiteResult:
    """The default strategy against the paper's (Algorithms 1-3) on every bundled scene (issue 7)."""
    names, left_out, n_seeds, budget = _STRATEGIES[plan.mode]
    if names is None:
        names = tuple(sorted(p.stem for p in scenes_dir().glob("*.yaml") if p.stem not in left_out))
    seeds = list(range(n_seeds))
    runs: list[dict] = []
    rows = []
    for name in (n for n in names if is_bundled(n)):
        ours = _strategy_runs(plan, name, "default", seeds, plan.timeout)
        paper = _strategy_runs(plan, name, "paper", [0], budget)
        runs += ours + paper
        rows.append(_strategies_row(name, ours, paper))
    md = tb.table(["scene", "grid", "default: verdicts", "default median (s)", "paper: verdict", "paper (s)",
                   "paper / default", "default at least as fast", "verdicts agree"], rows)
    md += (f"\nEvery bundled scene at its own resolution (robots with more than five joints through the quotient "
           f"ladder, as `nopath check` runs them): the default strategy over seeds 0..{len(seeds) - 1}, the paper "
           f"strategy (Algorithms 1-3: random sampling, SpeedUp, a full relabel every iteration) with seed 0 and a "
           f"budget of {budget:g} s; `≥` marks a paper run that ran out of it, whose time is then a lower bound. "
           "Where both decide, their verdicts must agree."
           + (f" Left out in this mode: {', '.join(left_out)} (their ladder climbs to the full 6- or 7-joint grid; "
              "the race of Table 5 answers them)." if left_out else "") + "\n")
    return SuiteResult("strategies", "Default against paper strategy on every bundled scene",
                       f"seeds 0..{len(seeds) - 1}", md, runs)


def suite_oracle(plan: Plan, out: Path | None) -> SuiteResult:
    """The oracle's first query against the same query repeated (issue 3)."""
    scenes, trials = _ORACLE[plan.mode]
    runs: list[dict] = []
    rows = []
    for name in scenes:
        rs = []
        for seed in range(trials):
            rs += tag(trial(task_oracle, name, 30.0, seed, limit=120.0), suite="oracle", scene=name)
        runs += rs
        first, repeat = tb.median(tb.values(rs, "first_s")), tb.median(tb.values(rs, "repeat_s"))
        speedup = None if not first or not repeat else first / repeat
        rows.append([name, len(rs), tb.verdicts(rs, "first_verdict"), tb.verdicts(rs, "first_winner"), tb.fmt(first),
                     tb.verdicts(rs, "repeat_winner"), tb.fmt(repeat, 5), tb.ratio(first, repeat),
                     f"≥ {ORACLE_TARGET:g}x", tb.met(None if speedup is None else speedup >= ORACLE_TARGET)])
    md = tb.table(["scene", "trials", "verdict", "first: winner", "first (s)", "repeat: winner", "repeat (s)",
                   "first / repeat", "target", "met"], rows)
    md += ("\nThe first query includes the oracle's detector process start (its fork server already up). A repeat "
           "is answered from the oracle's proofs or component labels (infeasible) or its checked-path cache "
           "(feasible), without planning.\n")
    return SuiteResult("oracle", "Feasibility oracle: first against repeated query", f"seeds 0..{trials - 1}",
                       md, runs)
