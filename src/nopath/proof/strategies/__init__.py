"""Strategies of Algorithm 1: which cells an iteration checks and how connectivity is checked.

:class:`~nopath.proof.detector.Detector` runs the loop; ``Options.strategy`` names the
:class:`Strategy` that fills it in (:func:`strategy_class`; the names and their descriptions are
:data:`~nopath.proof.options.STRATEGIES`, re-exported here):

* ``paper`` (:class:`PaperStrategy`): the paper's Algorithms 1-3.
* ``default`` (:class:`DefaultStrategy`, tuned by :class:`DefaultTuning`): prefix
  sweep, complete check of small grids, floods, surface and sheet tracers, a budget
  schedule, first-``k``-joints bitmaps.
"""

from __future__ import annotations

from nopath.exceptions import OptionsError
from nopath.proof.options import STRATEGIES, DefaultTuning
from nopath.proof.strategies.base import RunState, Strategy
from nopath.proof.strategies.default import DefaultStrategy
from nopath.proof.strategies.paper import PaperStrategy

__all__ = ["STRATEGIES", "DefaultStrategy", "DefaultTuning", "PaperStrategy", "RunState", "Strategy",
           "strategy_class"]

#: Strategy name -> its class: one for each name of :data:`~nopath.proof.options.STRATEGIES`
#: (names and descriptions live there, so that options are checked without importing these).
_CLASSES: dict[str, type[Strategy]] = {cls.name: cls for cls in (DefaultStrategy, PaperStrategy)}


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
