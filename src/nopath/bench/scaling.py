"""The ``scaling`` suite: one start/goal connectivity check from 36^4 to 144^4 cells (paper,
Figs. ``fig:segmentation_time`` and ``fig:complexity``), run-length union-find against
``scipy.ndimage.label``, and the default strategy's whole proof against the separating
boundary's N^(n-1) (issue 7), with log-log fits.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from nopath.bench import tables as tb
from nopath.bench.child import BenchError, in_child
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.tasks import task_scaling, task_surface
from nopath.bench.trials import tag
from nopath.bench.variants import is_bundled

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["GROWTH_SLACK", "SURFACE_MAX_CELLS", "poly3_r2", "power_fit", "suite_scaling"]

log = logging.getLogger(__name__)

#: Largest N at which the scaling suite counts wall4's separating surface by brute force.
SURFACE_MAX_CELLS = 72

#: "About N^(n-1)": how far above n - 1 a fitted growth exponent may be.
GROWTH_SLACK = 0.1


def power_fit(x: list[float], y: list[float]) -> tuple[float, float, float]:
    """Least-squares fit of ``y = a x^b`` in log-log: ``(a, b, R^2)`` of the log fit."""
    lx, ly = np.log(x), np.log(y)
    b, la = np.polyfit(lx, ly, 1)
    pred = la + b * lx
    ss = float(np.sum((ly - ly.mean()) ** 2))
    r2 = 1.0 - float(np.sum((ly - pred) ** 2)) / ss if ss > 0 else 1.0
    return float(np.exp(la)), float(b), r2


def poly3_r2(n: list[float], y: list[float]) -> float | None:
    """R^2 of the paper's model: a cubic polynomial in cells per joint (needs 5 points)."""
    if len(n) < 5:
        return None
    coef = np.polyfit(n, y, 3)
    pred = np.polyval(coef, n)
    y = np.asarray(y)
    ss = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum((y - pred) ** 2)) / ss if ss > 0 else 1.0


def _series(plan: Plan, name: str, runs: list[dict], rows: list) -> None:
    """One scene's series over the plan's N; a grid too large for this machine ends it."""
    for cells in plan.scaling_cells:
        try:
            rs = tag(in_child(task_scaling, name, cells, plan.scipy_max_cells, 3 if plan.mode != "full" else 5,
                              limit=900.0), suite="scaling")
        except BenchError as exc:
            log.warning("%s", exc)
            runs.append({"suite": "scaling", "scene": name, "cells_per_joint": cells, "error": str(exc)})
            return
        runs += rs
        r = rs[0]
        rows.append([name, cells, f"{r['cells']:,}", r["verdict"], f"{100 * r['blocked_fraction']:.2f}",
                     tb.fmt(r["run_union_find_s"], 4), tb.fmt(r["scipy_label_s"], 4),
                     tb.ratio(r["scipy_label_s"], r["run_union_find_s"]), tb.fmt(r["detector_s"]),
                     f"{r['collision_checks']:,}"])


def _fit_rows(ax: Axes, name: str, mine: list[dict]) -> list[list]:
    """Log-log fits of one scene's times and checks against the cells, plotted on ``ax``."""
    fits = []
    for key, label, marker in (("run_union_find_s", "run-length union-find", "o"),
                               ("scipy_label_s", "scipy.ndimage.label", "s"),
                               ("detector_s", "whole proof (default strategy)", "^")):
        pts = [(r["cells"], r[key], r["cells_per_joint"]) for r in mine if r.get(key)]
        if not pts:
            continue
        x, y, n = (list(v) for v in zip(*pts))
        ax.loglog(x, y, marker, label=f"{name} {label}")
        if len(pts) >= 2:
            a, b, r2 = power_fit(x, y)
            xs = np.geomspace(min(x), max(x), 20)
            ax.loglog(xs, a * xs ** b, "-", alpha=0.6, label=f"{name} {label}: t ∝ cells^{b:.2f}")
            p3 = poly3_r2(n, y)
            fits.append([name, label, len(pts), f"{b:.2f}", f"{r2:.3f}", "-" if p3 is None else f"{p3:.3f}"])
    pts = [(r["cells"], r["collision_checks"]) for r in mine if r.get("collision_checks")]
    if len(pts) >= 2:
        _, b, r2 = power_fit(*(list(v) for v in zip(*pts)))
        fits.append([name, "collision checks (default strategy)", len(pts), f"{b:.2f}", f"{r2:.3f}", "-"])
    return fits


def _fits(scenes: list[str], runs: list[dict]) -> tuple[str, Figure]:
    """The fits table of every scene and the segmentation-scaling figure."""
    fits = []
    fig, (ax,) = tb.figure()
    for name in scenes:
        fits += _fit_rows(ax, name, [r for r in runs if r["scene"] == name and not r.get("error")])
    ax.set_xlabel("cells in the bitmap")
    ax.set_ylabel("time (s)")
    ax.set_title("Segmentation scaling")
    ax.legend(fontsize=7)
    md = "**Fits**\n\n" + tb.table(["scene", "method", "points", "slope b (t ∝ cells^b)", "R² (log-log)",
                                    "R² cubic in N (paper's model)"], fits)
    md += ("\nThe paper reports that a third-order polynomial in cells per joint N fits its 4-D times best, "
           "and that they follow O(n log* n) in the number of cells n: b ≈ 1 is linear in the cells. For the whole "
           "proof, b ≈ (n - 1) / n would grow like a separating boundary (N^(n-1)).\n")
    return md, fig


def suite_scaling(plan: Plan, out: Path | None) -> SuiteResult:
    """Segmentation scaling (paper, Fig. ``fig:segmentation_time`` and ``fig:complexity``)."""
    runs: list[dict] = []
    rows: list[list] = []
    scenes = [n for n in plan.scaling_scenes if is_bundled(n)]
    for name in scenes:
        _series(plan, name, runs, rows)
    md = tb.table(["scene", "N", "cells (N^n)", "verdict", "blocked %", "run-length union-find (s)",
                   "scipy.ndimage.label (s)", "scipy / ours", "whole proof, default (s)", "checks"], rows)
    md += (f"\nOne start/goal connectivity check on the default strategy's final bitmap (seed 0), best of "
           f"{3 if plan.mode != 'full' else 5}. scipy is timed up to {plan.scipy_max_cells:,} cells. The last two "
           "columns are the default strategy's whole run that made the bitmap.\n\n")
    fits, fig = _fits(scenes, runs)
    md += fits
    growth, proof_fig = _proof_growth(scenes, runs)
    md += "\n**Whole proof against cells per joint N (issue 7)**\n\n" + growth
    md += _surface_ratios(scenes, runs)
    return SuiteResult("scaling", f"Segmentation scaling ({', '.join(scenes)})", "seed 0", md, runs,
                       {"scaling.png": fig, "proof_scaling.png": proof_fig})


def _surface_ratios(scenes: list[str], runs: list[dict]) -> str:
    """wall4's checks against the cells of its separating surface at each N up to
    :data:`SURFACE_MAX_CELLS` (brute force, cached): the ratio stays flat when the
    checks grow like the surface."""
    if "wall4" not in scenes:
        return ""
    rows = []
    mine = sorted((r for r in runs if r["scene"] == "wall4" and not r.get("error")), key=lambda r: r["cells_per_joint"])
    for r in mine:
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
            + tb.table(["N", "checks (default, seed 0)", "separating-surface cells (brute force)", "checks / surface"],
                       rows)
            + "\nThe surface is the smaller side's count of blocked cells next to a free component "
              "(`nopath.bench.baselines.separating_surface`, cached). A flat ratio means the checks grow like the "
              "surface.\n")


def _growth_rows(axes: Sequence[Axes], name: str, mine: list[dict]) -> list[list]:
    """One scene's fits of proof time and checks against N, plotted beside N^(n-1)."""
    rows = []
    n = int(round(np.log(mine[0]["cells"]) / np.log(mine[0]["cells_per_joint"])))
    ns = [r["cells_per_joint"] for r in mine]
    for ax, key, label in ((axes[0], "detector_s", "time"), (axes[1], "collision_checks", "checks")):
        ys = [max(float(r[key]), 1e-6) for r in mine]
        a, k, r2 = power_fit(ns, ys)
        line = ax.loglog(ns, ys, "o", label=f"{name}: {label} ∝ N^{k:.2f}")[0]
        xs = np.geomspace(min(ns), max(ns), 20)
        ax.loglog(xs, a * xs ** k, "-", color=line.get_color(), alpha=0.6)
        ax.loglog(xs, ys[0] * (xs / ns[0]) ** (n - 1), ":", color=line.get_color(), alpha=0.6)
        rows.append([name, n, f"{min(ns)}-{max(ns)}", len(ns), label, f"{k:.2f}", f"{r2:.3f}",
                     f"≤ {n - 1 + GROWTH_SLACK:g}", "yes" if k <= n - 1 + GROWTH_SLACK else "no"])
    return rows


def _proof_growth(scenes: list[str], runs: list[dict]) -> tuple[str, Figure]:
    """Fits of the default strategy's proof time and checks against N, beside the
    separating boundary's N^(n-1) (issue 7), as a table and a two-panel figure."""
    rows = []
    fig, axes = tb.figure(2, width=5.2)
    for name in scenes:
        mine = sorted((r for r in runs if r["scene"] == name and not r.get("error")),
                      key=lambda r: r["cells_per_joint"])
        if len(mine) >= 2:
            rows += _growth_rows(axes, name, mine)
    for ax, what in zip(axes, ("proof time (s)", "collision checks")):
        ax.set_xlabel("cells per joint N")
        ax.set_ylabel(what)
        ax.legend(fontsize=7)
    axes[0].set_title("Whole proof, default strategy (dotted: N^(n-1))")
    axes[1].set_title("Checks, default strategy (dotted: N^(n-1))")
    md = tb.table(["scene", "joints n", "N", "points", "what", "exponent k (∝ N^k)", "R² (log-log)",
                   "target (boundary N^(n-1))", "met"], rows)
    md += ("\nLeast-squares fits in log-log of the columns above (seed 0 at each N; `proof_scaling.png`). A "
           "proof that only has to find the surface between start and goal grows like it, N^(n-1); a proof that "
           "an early link decides (the prefix sweep) grows like the first-k-joints grid, N^k. The target allows "
           f"{GROWTH_SLACK:g} above n - 1 (\"about N^(n-1)\", issue 7): a surface of cells on a finite grid does "
           "not grow exactly as N^(n-1) either; the wall4 table below compares the checks with the surface "
           "itself.\n")
    return md, fig
