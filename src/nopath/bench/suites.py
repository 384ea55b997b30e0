"""The suites of ``nopath bench``, by name, in the order ``all`` runs them.

Each suite is a function ``(plan, out) -> SuiteResult``: it takes a
:class:`~nopath.bench.plan.Plan` (how many trials, which resolutions, what budgets) and
the output folder (or ``None``), and returns a :class:`~nopath.bench.plan.SuiteResult`: a
markdown body, every run as a dict, and matplotlib figures. Every measured trial runs
in a child process (:mod:`nopath.bench.trials`), one after the other. Nothing here
prints; :mod:`nopath.bench.harness` renders.

* the paper's tables: :mod:`nopath.bench.paper_tables` (``table1``, ``sweeps``, ``table4``, ``table5``);
* the paper's figures: :mod:`nopath.bench.scaling` (``scaling``) and
  :mod:`nopath.bench.paper_figures` (``thin_thick``, ``parallel``);
* other methods: :mod:`nopath.bench.comparisons` (``baselines``, ``ompl``);
* the issues' targets: :mod:`nopath.bench.targets` (``speed``, ``strategies``, ``oracle``),
  :mod:`nopath.bench.budgets` (``budgets``: ``--timeout`` kept, cold) and
  :mod:`nopath.bench.cold` (``cold``: a fresh ``nopath solve`` against a fresh ``nopath check``);
* long oracle runs: :mod:`nopath.bench.soak` (``soak``: memory curve and fresh re-checks, issue 13);
* certified verdicts: :mod:`nopath.bench.certified` (``certified``: proof against certified proof, issue 12);
* infeasible MotionBenchMaker-like variants: :mod:`nopath.bench.variants_mbm` (``mbm-infeasible``, issue 14).
* RRT-Connect's validators: :mod:`nopath.bench.rrt` (``rrt``: per-state against batch motion validator, issue 14).
* real robots: :mod:`nopath.bench.mbm` (``mbm``: MotionBenchMaker's Panda and UR5 problems, issue 14).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from nopath.bench.budgets import suite_budgets
from nopath.bench.certified import suite_certified
from nopath.bench.cold import suite_cold
from nopath.bench.comparisons import suite_baselines, suite_ompl
from nopath.bench.mbm import suite_mbm
from nopath.bench.paper_figures import suite_parallel, suite_thin_thick
from nopath.bench.paper_tables import suite_sweeps, suite_table1, suite_table4, suite_table5
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.rrt import suite_rrt
from nopath.bench.scaling import suite_scaling
from nopath.bench.soak import suite_soak
from nopath.bench.targets import suite_oracle, suite_speed, suite_strategies
from nopath.bench.variants_mbm import suite_mbm_infeasible

__all__ = ["SUITES", "Suite"]

#: A suite: ``(plan, out folder or None) -> SuiteResult``.
Suite = Callable[[Plan, "Path | None"], SuiteResult]

#: Suite name -> function, in the order ``nopath bench`` runs them.
SUITES: dict[str, Suite] = {
    "table1": suite_table1,
    "sweeps": suite_sweeps,
    "table4": suite_table4,
    "table5": suite_table5,
    "scaling": suite_scaling,
    "thin_thick": suite_thin_thick,
    "parallel": suite_parallel,
    "baselines": suite_baselines,
    "ompl": suite_ompl,
    "speed": suite_speed,
    "strategies": suite_strategies,
    "oracle": suite_oracle,
    "budgets": suite_budgets,
    "cold": suite_cold,
    "soak": suite_soak,
    "certified": suite_certified,
    "mbm-infeasible": suite_mbm_infeasible,
    "rrt": suite_rrt,
    "mbm": suite_mbm,
}
