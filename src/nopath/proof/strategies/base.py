"""What a strategy decides in Algorithm 1, and the state of one run it works on.

:class:`~nopath.proof.detector.Detector` runs the loop of Algorithm 1 (sample the
C-obstacle, check connectivity, stop at a verdict); a :class:`Strategy` answers the
questions the loop leaves open:

* what runs before the loop (:meth:`Strategy.prepare`), which may already decide;
* how many random C-obstacle samples an iteration draws (:meth:`Strategy.random_samples`);
* which cells it checks beyond them (:meth:`Strategy.grow`), and whether those
  checks decided alone (:meth:`Strategy.decided`);
* whether this iteration segments the full bitmap (:meth:`Strategy.schedule`);
* how start/goal connectivity is checked (:meth:`Strategy.connected`: ``SegmentCB`` +
  ``SegmentCheck``);
* how much memory it needs per cell (:attr:`Strategy.BYTES_PER_CELL`) and whether
  the sampler remembers link groups' answers (:attr:`Strategy.remember`).
"""

from __future__ import annotations

import time
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, ClassVar, cast

from nopath.proof.sampling import SampleStats
from nopath.verdict import Result

if TYPE_CHECKING:  # pragma: no cover - type hints only
    from nopath.proof.detector import Detector

__all__ = ["RunState", "Strategy"]


@dataclass
class RunState:
    """One call of :meth:`~nopath.proof.detector.Detector.run`: its clock, budget and result.

    Attributes:
        res: The running result (filled in as the run goes).
        t0: ``time.perf_counter()`` at the start of the run (s).
        timeout: The run's time budget (s).
        deadline: ``t0 + timeout``, a ``time.perf_counter()`` value.
        checks0: The checker's collision-check count at the start.
        progress: Called with the running result after every iteration, or ``None``.
        stop: Polled between collision-check batches, or ``None``.
    """

    res: Result
    t0: float
    timeout: float
    deadline: float
    checks0: int
    progress: Callable[[Result], None] | None = None
    stop: Callable[[], bool] | None = None

    def should_stop(self) -> bool:
        """Past the deadline, or a stop was requested."""
        return time.perf_counter() >= self.deadline or (self.stop is not None and self.stop())

    def out_of_time(self) -> str:
        """The reason of an ``unknown`` verdict when the budget ran out."""
        return f"time budget of {self.timeout:g} s ran out before a verdict"


class Strategy:
    """How Algorithm 1 chooses its checks and checks connectivity; one instance per detector.

    Subclasses set :attr:`name`, :attr:`description`, :attr:`BYTES_PER_CELL` and
    :attr:`remember`, and implement :meth:`connected`; the other hooks default to
    the paper's Algorithm 1 (check the start and goal cells, then ``ns`` random
    samples and a full segmentation per iteration).

    Args:
        detector: The detector it serves; its grid, bitmap, checker and sampler exist.
    """

    #: Name in :data:`~nopath.proof.detector.STRATEGIES` (``Options.strategy``).
    name: ClassVar[str] = ""
    #: One sentence for the CLI.
    description: ClassVar[str] = ""
    #: Working memory per cell beyond the bitmap's state and one passable mask (bytes).
    BYTES_PER_CELL: ClassVar[int] = 0
    #: Let the sampler remember each link group's answers per joint prefix
    #: (:class:`~nopath.proof.sampling.CobstacleSampler`).
    remember: ClassVar[bool] = True

    def __init__(self, detector: Detector):
        # a weak reference: the detector owns its strategy, and a cycle between them would keep
        # every finished detector (its checker, bitmap and floods) alive until a full garbage
        # collection, which a long-lived detector process rarely runs
        self.det: Detector = cast("Detector", weakref.proxy(detector))

    def prepare(self, run: RunState) -> Result | None:
        """Before Algorithm 1's loop: check the start and goal cells' centres.

        Returns:
            The final result when the strategy decided before the loop, else ``None``.
        """
        self.det.check_end_cells(run)
        return None

    def random_samples(self) -> int:
        """C-obstacle samples (Algorithm 2's ``ns``) this iteration draws: all of ``ns``."""
        return self.det.options.ns

    def grow(self, run: RunState, stats: SampleStats) -> None:
        """Checks of the strategy's own choosing after the iteration's random samples: none."""

    def decided(self, run: RunState) -> Result | None:
        """A verdict the strategy's own checks reached before any segmentation: none."""
        return None

    def schedule(self, run: RunState, stats: SampleStats) -> tuple[bool, bool]:
        """``(full, give_up)``: segment the full bitmap this iteration (always), and end the
        run with ``unknown`` after this iteration's check (never)."""
        return True, False

    def connected(self, full: bool = True) -> bool:
        """SegmentCB + SegmentCheck: are start and goal in one component of the passable cells?"""
        raise NotImplementedError

    def finish(self) -> None:
        """At the end of a run: write every known blocked cell into the bitmap's state."""
        self.det.bitmap.materialise()
