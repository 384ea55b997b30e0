"""Trials as the suites run them: each in a child process (:func:`~nopath.bench.child.in_child`),
one after the other, never two at once, so that each has both cores.

A row that fails (a child killed for memory, a task that raised) becomes an error row,
reported in its table and under "Failed rows"; it never stops the suite.
"""

from __future__ import annotations

import logging
from typing import Callable

from nopath.bench.child import BenchError, in_child
from nopath.bench.plan import Plan
from nopath.bench.tasks import task_detector
from nopath.bench.variants import Cells
from nopath.proof.detector import Options

__all__ = ["detector_trials", "tag", "trial", "trial_options"]

log = logging.getLogger(__name__)


def tag(runs: list[dict], **fields: object) -> list[dict]:
    """Add ``fields`` to every run (in place) and return the runs."""
    for r in runs:
        r.update(fields)
    return runs


def trial(fn: Callable, *args: object, limit: float, **tags: object) -> list[dict]:
    """:func:`~nopath.bench.child.in_child` for a task that returns trial dicts; a failure
    becomes one error row carrying ``tags``."""
    try:
        return in_child(fn, *args, limit=limit)
    except BenchError as exc:
        log.warning("%s", exc)
        return [{"verdict": "error", "error": str(exc), **tags}]


def trial_options(plan: Plan, strategy: str, *, ns: int = 100, d: int = 5, seeds: list[int] | None = None
                  ) -> list[Options]:
    """One :class:`~nopath.proof.detector.Options` per seed: the plan's budget and seeds for
    ``default``, its slow budget and seeds for every other strategy (a baseline)."""
    slow = strategy != "default"
    timeout = plan.slow_timeout if slow else plan.timeout
    return [Options(ns=ns, d=d, seed=s, timeout=timeout, strategy=strategy)
            for s in (plan.seeds(slow) if seeds is None else seeds)]


def detector_trials(spec: tuple[str, float], cells: Cells, options: list[Options], threads: int | None = None,
                    method: str = "detector", ladder: bool | None = None, limit: float | None = None
                    ) -> list[dict]:
    """:func:`~nopath.bench.tasks.task_detector` in one child: one run per entry of ``options``.

    Args:
        spec: Scene name and obstacle volume factor.
        cells: Cells per joint, or ``None`` for the scene's own.
        options: One per trial (:func:`trial_options`).
        threads: Collision-check threads (``None``: all cores).
        method: ``"detector"`` (:func:`nopath.prove_problem`) or ``"astar"`` (the A* baseline).
        ladder: The quotient ladder on or off; ``None``: :func:`nopath.prove.uses_ladder` decides.
        limit: The child's wall-clock limit (s); default: the budgets, plus 60 s, plus 5 s a trial.

    Returns:
        The runs; if the child fails, one error row per entry of ``options``.
    """
    if limit is None:
        limit = sum(o.timeout for o in options) + 60.0 + 5.0 * len(options)
    try:
        return in_child(task_detector, spec, cells, options, threads, method, ladder, limit=limit)
    except BenchError as exc:
        # one failed row (say, a baseline killed for memory) must not lose the others
        log.warning("%s", exc)
        return [{"verdict": "error", "error": str(exc), "strategy": o.strategy, "seed": o.seed, "ns": o.ns, "d": o.d,
                 "resolution": list(cells) if isinstance(cells, (tuple, list)) else [cells], "cells": 0}
                for o in options]
