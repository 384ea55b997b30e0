"""The suites that reproduce two of the paper's figures: ``thin_thick`` (S3 with thinner and
thicker obstacles, Fig. ``fig:dis``) and ``parallel`` (collision checks on one thread
against all cores, Fig. ``fig:np``).
"""

from __future__ import annotations

from pathlib import Path

from nopath.bench import tables as tb
from nopath.bench.paper import PAPER_PARALLEL_SPEEDUP
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.trials import detector_trials, tag, trial_options
from nopath.bench.variants import load_variant, obstacle_volume

__all__ = ["THIN_THICK", "suite_parallel", "suite_thin_thick"]

#: Obstacle volume factors of the paper's Fig. ``fig:dis``: thin (4/11) and thick (2.4).
THIN_THICK = {"as bundled": 1.0, "thin (4/11 volume)": 4.0 / 11.0, "thick (2.4x volume)": 2.4}


def _seeds(plan: Plan) -> str:
    """The seeds of the rows, in words."""
    return f"seeds 0..{plan.trials - 1} (default), 0..{plan.slow_trials - 1} (other strategies)"


def _volume(spec: tuple[str, float]) -> float:
    """Total obstacle volume of a scene variant (m^3)."""
    return sum(obstacle_volume(o) for o in load_variant(spec).obstacles)


def suite_thin_thick(plan: Plan, out: Path | None) -> SuiteResult:
    """S3 with the obstacle volume at 4/11 and 2.4 times its own (paper, Fig. ``fig:dis``)."""
    runs: list[dict] = []
    rows = []
    v0 = _volume((plan.thin_scene, 1.0))
    for label, factor in THIN_THICK.items():
        share = _volume((plan.thin_scene, factor)) / v0
        for cells in plan.thin_cells:
            for strategy in plan.strategy_list():
                rs = tag(detector_trials((plan.thin_scene, factor), cells, trial_options(plan, strategy)),
                         suite="thin_thick", scene=plan.thin_scene, variant=label, volume_factor=factor)
                runs += rs
                rows.append([label, f"{share:.3f}", tb.dims(rs[0]["resolution"]), strategy, len(rs),
                             tb.verdicts(rs), tb.mean_std(tb.values(rs, "time_s")), tb.median_time(rs),
                             tb.count(rs, "collision_checks"), tb.mean_std(tb.values(rs, "iterations"), 2)])
    md = tb.table(["variant", "volume / bundled", "grid", "strategy", "trials", "verdicts", "total (s)",
                   "median (s)", "checks", "iterations"], rows)
    md += ("\nEach box keeps its centre and its longest edge; its two shorter edges scale by the square root of "
           "the volume factor (the frame's bars get thinner or thicker). A `feasible` verdict means the grid is "
           "too coarse for the thinner bars: the thin C-obstacle leaks between cell centres.\n")
    return SuiteResult("thin_thick", f"Thin and thick obstacles ({plan.thin_scene})", _seeds(plan), md, runs)


def _parallel_row(name: str, strategy: str, one: list[dict], many: list[dict]) -> list:
    """One row: the same trials on one thread and on every core."""
    return [name, tb.dims(one[0]["resolution"]), strategy, len(one), tb.verdicts(one + many),
            tb.median_time(one), tb.median_time(many),
            tb.ratio(tb.median(tb.values(one, "time_s")), tb.median(tb.values(many, "time_s"))),
            tb.count(one, "collision_checks"), tb.fmt(tb.median(tb.values(one, "sampling_time_s"))),
            tb.fmt(tb.median(tb.values(many, "sampling_time_s"))), f"{PAPER_PARALLEL_SPEEDUP:g}x (4 cores)"]


def suite_parallel(plan: Plan, out: Path | None) -> SuiteResult:
    """Collision checking on one thread against all cores (paper, Fig. ``fig:np``)."""
    from nopath.model.collision import default_threads

    runs: list[dict] = []
    rows = []
    cores = default_threads()
    for name in plan.parallel_scenes:
        for cells in plan.parallel_cells:
            for strategy in plan.strategy_list():
                if strategy != "default" and name not in plan.sweep_paper_scenes:
                    continue
                by_threads = {}
                for threads in (1, cores):
                    by_threads[threads] = tag(detector_trials((name, 1.0), cells, trial_options(plan, strategy),
                                                              threads), suite="parallel", scene=name)
                    runs += by_threads[threads]
                rows.append(_parallel_row(name, strategy, by_threads[1], by_threads[cores]))
    md = tb.table(["scene", "grid", "strategy", "trials", "verdicts", "1 thread median (s)",
                   f"{cores} threads median (s)", "speed-up", "checks", "sampling 1 thread (s)",
                   f"sampling {cores} threads (s)", "paper speed-up"], rows)
    md += ("\nThreads are those of the C++ batch collision checks (Pinocchio's `computeCollisionsInParallel`); "
           "batches under 256 configurations run on one thread either way.\n")
    return SuiteResult("parallel", "Sequential against parallel collision checking", _seeds(plan), md, runs)
