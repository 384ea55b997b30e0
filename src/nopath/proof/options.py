"""What Algorithm 1 is asked to do: :class:`Options`, the default strategy's
:class:`DefaultTuning` and the names of the strategies (:data:`STRATEGIES`).

This module holds only data and its validation (numpy and the exceptions), so that a
process which starts the detector elsewhere (the race's parent, which runs it in a
worker process) can build and check options without importing the detector's
machinery. :mod:`nopath.proof.strategies` maps each name of :data:`STRATEGIES` to its
class; :mod:`nopath.proof.detector` re-exports everything here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from nopath.exceptions import OptionsError

__all__ = ["STRATEGIES", "DefaultTuning", "Options", "check_timeout"]

#: Strategy name (``Options.strategy``) -> what it does, in one sentence for the CLI. The one
#: list of strategies: :func:`nopath.proof.strategies.strategy_class` maps each name to its class.
STRATEGIES: dict[str, str] = {
    "default": ("a sweep of the small first-k-joints grids, then random C-obstacle sampling with "
                "SpeedUp, lazy floods from start and goal, surface and sheet tracing along the known "
                "C-obstacle, link groups' answers remembered per joint prefix, first-k-joints bitmaps, "
                "run-length union-find connectivity (numba) on a schedule; grids of at most 2^15 cells "
                "are checked in full"),
    "paper": "the paper's Algorithms 1-3: random sampling, SpeedUp, full scipy relabel every iteration",
}


@dataclass(frozen=True)
class DefaultTuning:
    """Tuning of the default strategy (``Options(tuning=DefaultTuning(...))``); the
    paper strategy ignores it. Counts are cells or collision checks.

    Attributes:
        steady_iterations: The first iterations keep the paper's rhythm (``ns (1 + d)``
            checks per flood, a segmentation every iteration); most pocket proofs end there.
        budget_growth: After those, the floods' and the tracers' budget grows by this
            factor per iteration, and the full bitmap is segmented only when a traced
            surface closed or the checks doubled, so the number of segmentations grows
            only with the logarithm of the checks a proof needs.
        schedule_cells: Grids above this many cells follow the schedule from the first
            iteration (a 72^4 segmentation takes about 50 ms, more than most iterations' checks).
        full_segment_cells: Grids above this many cells are segmented in full only after
            a grid-sized share of checks (a 72^5 relabel takes seconds), their
            first-k-joints bitmaps every iteration; their SpeedUp boxes strided across
            the state array wait until a full segmentation needs them.
        max_sheet_lines: Most lines (cells of the first ``n - 1`` joints) for the sheet
            tracer, whose per-line arrays take about 40 bytes a line; larger grids go without it.
        max_budget: Most checks per flood and for the tracers in one iteration.
        prefix_sweep_cells: Every cell of each first-``k``-joints grid of at most this many
            cells, or the square root of the grid's cells if that is more, is checked
            before the loop with only the groups those joints move; ``0`` turns the sweep off.
        random_share: Share of ``ns`` sampled at random per iteration (a quarter: S4 at
            72^4 then needs 22,000 checks instead of 29,000, the feasible scenes half).
        complete_cells: Grids of at most this many cells are checked in full after the
            prefix sweep; ``0`` sends every grid through the loop.
        share_exponent: A flood's or tracer's share of an iteration's checks is
            ``front^-share_exponent`` (normalised); see :meth:`DefaultStrategy.grow`.
        guide_cells: The floods are ordered by distances on the deepest
            first-``k``-joints bitmap of at most this many cells
            (:meth:`DefaultStrategy.guide_floods`); ``0`` keeps the Chebyshev distance.
    """

    steady_iterations: int = 5
    budget_growth: float = 1.5
    schedule_cells: int = 1 << 22
    full_segment_cells: int = 64_000_000
    max_sheet_lines: int = 4_000_000
    max_budget: int = 1 << 20
    prefix_sweep_cells: int = 8192
    random_share: float = 0.25
    complete_cells: int = 1 << 15
    share_exponent: float = 2.0
    guide_cells: int = 1 << 20

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "int":
                _check_count(f.name, value, minimum=1 if f.name == "max_budget" else 0)
            else:
                _check_number(f.name, value)
        if not self.budget_growth >= 1.0:
            raise OptionsError(f"tuning.budget_growth must be at least 1, got {self.budget_growth!r}",
                               field="tuning.budget_growth", value=self.budget_growth)
        if not 0.0 < self.random_share <= 1.0:
            raise OptionsError(f"tuning.random_share must lie in (0, 1], got {self.random_share!r}",
                               field="tuning.random_share", value=self.random_share)
        if not self.share_exponent >= 0.0:
            raise OptionsError(f"tuning.share_exponent must not be negative, got {self.share_exponent!r}",
                               field="tuning.share_exponent", value=self.share_exponent)


def _check_count(name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise OptionsError(f"tuning.{name} must be a whole number of at least {minimum}, got {value!r}",
                           field=f"tuning.{name}", value=value)


def _check_number(name: str, value: object) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value):
        raise OptionsError(f"tuning.{name} must be a finite number, got {value!r}", field=f"tuning.{name}",
                           value=value)


@dataclass(frozen=True)
class Options:
    """Parameters of Algorithm 1.

    Attributes:
        ns: C-obstacle samples per iteration (paper: 100; the default strategy draws a
            quarter of them, :attr:`DefaultTuning.random_share`).
        d: Random neighbours checked around each colliding sample (paper: 5).
        seed: Seed of the ``numpy.random.Generator``.
        timeout: Time budget (s); the verdict is ``unknown`` past it.
        strategy: One of :data:`STRATEGIES`.
        threads: Threads for batch collision checks (default: all cores); a whole number
            from 1. More than the cores (or than the collision pools' memory allows) are
            capped with a warning by :class:`~nopath.model.collision.LinkwiseChecker`.
        speedup: Apply SpeedUp (Algorithm 3).
        tuning: The default strategy's tuning constants (the paper strategy ignores them).
    """

    ns: int = 100
    d: int = 5
    seed: int = 0
    timeout: float = 60.0
    strategy: str = "default"
    threads: int | None = None
    speedup: bool = True
    tuning: DefaultTuning = field(default_factory=DefaultTuning)

    def __post_init__(self) -> None:
        if int(self.ns) != self.ns or self.ns < 1:
            raise OptionsError(f"ns must be a positive integer, got {self.ns!r}", field="ns", value=self.ns)
        if int(self.d) != self.d or self.d < 0:
            raise OptionsError(f"d must be a non-negative integer, got {self.d!r}", field="d", value=self.d)
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or not 0 <= self.seed < 2**63:
            raise OptionsError(f"seed must be a whole number from 0 to 2^63 - 1, got {self.seed!r}", field="seed",
                               value=self.seed)
        check_timeout(self.timeout)
        threads = self.threads
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))
                                    or threads < 1):
            raise OptionsError(f"threads must be a whole number from 1 (or None: all cores), got {self.threads!r}",
                               field="threads", value=self.threads)
        if self.strategy not in STRATEGIES:
            raise OptionsError(f"unknown strategy '{self.strategy}'; choose one of: {', '.join(STRATEGIES)}",
                               field="strategy", value=self.strategy)
        if not isinstance(self.tuning, DefaultTuning):
            raise OptionsError(f"tuning must be nopath.proof.detector.DefaultTuning, got {type(self.tuning).__name__}",
                               field="tuning", value=self.tuning)


def check_timeout(timeout: float) -> None:
    """Raise :class:`~nopath.exceptions.OptionsError` unless ``timeout`` (s) is positive."""
    if not timeout > 0:
        raise OptionsError(f"timeout must be positive (s), got {timeout!r}", field="timeout", value=timeout)
