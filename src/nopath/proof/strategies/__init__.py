"""Strategies of Algorithm 1: which cells an iteration checks and how connectivity is checked.

:class:`~nopath.proof.detector.Detector` runs the loop; ``Options.strategy`` names the
:class:`Strategy` that fills it in (:data:`STRATEGIES`, :func:`strategy_class`):

* ``paper`` (:class:`PaperStrategy`): the paper's Algorithms 1-3.
* ``default`` (:class:`DefaultStrategy`, tuned by :class:`DefaultTuning`): prefix
  sweep, complete check of small grids, floods, surface and sheet tracers, a budget
  schedule, first-``k``-joints bitmaps.
"""

from __future__ import annotations

from nopath.exceptions import OptionsError
from nopath.proof.strategies.base import RunState, Strategy
from nopath.proof.strategies.default import DefaultStrategy, DefaultTuning
from nopath.proof.strategies.paper import PaperStrategy

__all__ = ["STRATEGIES", "DefaultStrategy", "DefaultTuning", "PaperStrategy", "RunState", "Strategy",
           "strategy_class"]

_CLASSES: dict[str, type[Strategy]] = {cls.name: cls for cls in (DefaultStrategy, PaperStrategy)}

#: Strategy name -> what it does.
STRATEGIES: dict[str, str] = {name: cls.description for name, cls in _CLASSES.items()}


def strategy_class(name: str) -> type[Strategy]:
    """The :class:`Strategy` subclass named ``name`` (a key of :data:`STRATEGIES`).

    Raises:
        OptionsError: No strategy has that name.
    """
    try:
        return _CLASSES[name]
    except KeyError:
        raise OptionsError(f"unknown strategy '{name}'; choose one of: {', '.join(STRATEGIES)}",
                           field="strategy", value=name) from None
