"""The paper's strategy: Algorithms 1-3 as published.

Every iteration draws ``ns`` C-obstacle samples uniformly among the unknown cells
(Algorithm 2), checks ``d`` random neighbours of each colliding one, applies SpeedUp
(Algorithm 3) to every link-prefix hit, and relabels the full bitmap with scipy
(``SegmentCB`` + ``SegmentCheck``). Nothing is remembered between cells beyond the
bitmap itself.

**The budget.** One relabel of the full bitmap cannot be interrupted, and on a large
grid it takes seconds (2.4 s at 72^4 on the 2-core development machine). So an
iteration relabels only when the relabel is expected to end before the deadline: the
expectation is the longest relabel of this run so far, or, before the first one,
:data:`LABEL_NS_PER_NEIGHBOUR` per cell and per cell of the ``3^n`` neighbourhood. When
it would not, the run ends ``unknown`` (time ran out) without relabelling. That can only
turn a late ``infeasible`` into ``unknown``, never the other way round.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from nopath.proof.options import STRATEGIES
from nopath.proof.sampling import SampleStats
from nopath.proof.segmentation import scipy_connected
from nopath.proof.strategies.base import RunState, Strategy

if TYPE_CHECKING:  # pragma: no cover - type hints only
    from nopath.proof.detector import Detector

__all__ = ["LABEL_NS_PER_NEIGHBOUR", "PaperStrategy"]

#: Expected cost of one full scipy relabel before any was timed: nanoseconds per cell
#: and per cell of its ``3^n`` neighbourhood (measured 1.1-1.2 ns on the development
#: machine for 3- to 5-joint grids: 32 ns per cell at 100^3, 90 at 72^4, 290 at 24^5).
LABEL_NS_PER_NEIGHBOUR = 1.0


class PaperStrategy(Strategy):
    """Algorithm 1 with random sampling, SpeedUp and a full scipy relabel every iteration."""

    name = "paper"
    description = STRATEGIES[name]
    #: scipy's ``int32`` labels of the full grid.
    BYTES_PER_CELL = 4
    remember = False

    def __init__(self, detector: Detector) -> None:
        super().__init__(detector)
        self.label_s = 0.0  # the longest full relabel of this detector so far (s)

    def expected_label_s(self) -> float:
        """How long the next full relabel is expected to take (s); see the module docstring."""
        if self.label_s > 0:
            return self.label_s
        grid = self.det.grid
        return float(grid.size * 3 ** grid.ndim * LABEL_NS_PER_NEIGHBOUR * 1e-9)

    def schedule(self, run: RunState, stats: SampleStats) -> tuple[bool, bool]:
        """Relabel (``full``) when the relabel is expected to end by the deadline; otherwise
        give up (``unknown``) without relabelling."""
        if time.perf_counter() + self.expected_label_s() > run.deadline:
            return False, True
        return True, False

    def connected(self, full: bool = True) -> bool:
        """Label the passable cells (start and goal included) and compare their labels.

        ``full=False`` (no time for a relabel, :meth:`schedule`) labels nothing and
        answers ``True``: not shown separated.
        """
        if not full:
            return True
        det = self.det
        t0 = time.perf_counter()
        joined = scipy_connected(det.passable(), det.grid.wraps, det.start_cell, det.goal_cell)
        self.label_s = max(self.label_s, time.perf_counter() - t0)
        return joined
