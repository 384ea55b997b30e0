"""What a proof answers: the :class:`Verdict` and the :class:`Result` that carries it."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

__all__ = ["Result", "TextEnum", "Verdict"]


class TextEnum(str, enum.Enum):
    """A ``str`` enum that prints, formats and serialises to JSON as its value."""

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return str(self.value).__format__(spec)


class Verdict(TextEnum):
    """Answer of a proof (paper, Algorithm 1) or of a race (Algorithm 6).

    A ``str`` enum: ``Verdict.INFEASIBLE == "infeasible"``, and it prints and
    serialises to JSON as its value.
    """

    #: Start and goal lie in different free components of the bitmap: no path at this resolution.
    INFEASIBLE = "infeasible"
    #: A path joins start and goal (a grid witness, or RRT-Connect's path).
    FEASIBLE = "feasible"
    #: No verdict within the budget (or a stop was requested).
    UNKNOWN = "unknown"

    @property
    def decided(self) -> bool:
        """``infeasible`` or ``feasible``."""
        return self is not Verdict.UNKNOWN


@dataclass
class Result:
    """Outcome of one infeasibility proof (:func:`nopath.prove`).

    Attributes:
        verdict: The :class:`Verdict`.
        reason: One sentence saying why.
        resolution: Cells per active joint.
        cells: Cells in the bitmap.
        collision_checks: Configurations checked for collision.
        speedup_blocked: Cells blocked by SpeedUp without a check of their own.
        blocked_cells: Cells known to collide at the end.
        iterations: Iterations of Algorithm 1.
        time_s: Total wall time (s).
        sampling_time_s: Time in Algorithm 2, collision checks included (s).
        segmentation_time_s: Time in SegmentCB / SegmentCheck, all iterations (s).
        seed: Random seed used.
        strategy: Strategy used.
        start_cell: Cell that holds the start.
        goal_cell: Cell that holds the goal.
        path: For ``feasible``: the witness, cell-centre configurations (rad / m) from start to goal.
        path_verified: Whether the witness is also collision-free every half cell along
            its straight segments (a grid path joins free cell centres; a segment between
            two of them may still clip an obstacle).
        proved_at: With the quotient ladder: the level ``k`` that proved infeasibility, else ``None``.
        levels: With the quotient ladder: each level's report
            (:class:`~nopath.quotient.LevelReport`), else ``None``; counts above are summed over levels.
        certified: With ``certify=True``: whether the verdict also holds in the continuous
            C-space (:mod:`nopath.certify`); ``None`` when not asked.
        certify_reason: What was certified, or why not.
        finest_cell_width: Widths (rad / m) of the finest cells a certified proof used.
        distance_queries: Pair distances the certification measured.
        clearance_bound_m: The clearance (m) a certified ``infeasible`` is about, when one was asked;
            with ``certified`` false, the smallest clearance ``EPS`` proved instead ("no path keeps
            ``EPS`` from every obstacle"), when the certified ``infeasible`` was out of reach.
    """

    verdict: Verdict
    reason: str
    resolution: tuple[int, ...]
    cells: int
    collision_checks: int = 0
    speedup_blocked: int = 0
    blocked_cells: int = 0
    iterations: int = 0
    time_s: float = 0.0
    sampling_time_s: float = 0.0
    segmentation_time_s: float = 0.0
    seed: int = 0
    strategy: str = "default"
    start_cell: tuple[int, ...] = ()
    goal_cell: tuple[int, ...] = ()
    path: np.ndarray | None = field(default=None, repr=False)
    path_verified: bool = False
    proved_at: int | None = None
    levels: list[Any] | None = field(default=None, repr=False)
    certified: bool | None = None
    certify_reason: str = ""
    finest_cell_width: tuple[float, ...] = ()
    distance_queries: int = 0
    clearance_bound_m: float | None = None

    def __post_init__(self) -> None:
        self.verdict = Verdict(self.verdict)

    @property
    def infeasible(self) -> bool:
        return self.verdict is Verdict.INFEASIBLE

    @property
    def decided(self) -> bool:
        return self.verdict.decided

    @property
    def ladder(self) -> bool:
        """Whether the quotient ladder produced this result."""
        return self.levels is not None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the ``--json`` contract of ``nopath check``).

        ``proved_at`` and ``levels`` are present only when the quotient ladder ran, the
        certification's fields only when it was asked for.
        """
        out: dict[str, Any] = {f.name: getattr(self, f.name) for f in fields(self)}
        out["verdict"] = self.verdict.value
        out["resolution"] = list(self.resolution)
        out["start_cell"] = list(self.start_cell)
        out["goal_cell"] = list(self.goal_cell)
        out["path"] = None if self.path is None else np.asarray(self.path).tolist()
        if self.levels is None:
            del out["proved_at"], out["levels"]
        else:
            out["levels"] = [lv.to_dict() for lv in self.levels]
        if self.certified is None:
            for key in ("certified", "certify_reason", "finest_cell_width", "distance_queries", "clearance_bound_m"):
                del out[key]
        else:
            out["finest_cell_width"] = list(self.finest_cell_width)
        return out
