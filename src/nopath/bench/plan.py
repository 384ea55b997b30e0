"""What a mode of ``nopath bench`` runs (:class:`Plan`, :data:`PLANS`) and what a suite returns
(:class:`SuiteResult`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from nopath.bench.paper import SWEEP_D, SWEEP_NS
from nopath.bench.variants import TORUS
from nopath.proof.detector import STRATEGIES

__all__ = ["PLANS", "Plan", "SuiteResult"]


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
        """Seeds of a row: ``trials`` of them, or ``slow_trials`` for a slow baseline."""
        return list(range(self.slow_trials if slow else self.trials))

    def strategy_list(self) -> list[str]:
        """The strategies compared, in the order of :data:`~nopath.proof.detector.STRATEGIES`."""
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
