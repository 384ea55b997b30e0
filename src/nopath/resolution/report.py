"""What a delta* estimate takes and gives: :class:`DeltaOptions`, :class:`ObstacleDelta`,
:class:`DeltaReport`, and the grid it implies (:func:`auto_cells`).

Both estimates of the paper's eq. delta_star (Section "Choosing a resolution for CB"),
:func:`nopath.resolution.algorithm4.algorithm4` (Algorithm 4) and
:func:`nopath.resolution.numerical.numerical_delta`, fill one :class:`ObstacleDelta` per
obstacle and end in :func:`build_report`: ``delta* = min_j delta_{O_j}`` over the
obstacles a link reaches (Algorithm 4, line 16), in rad.

:func:`auto_cells` turns delta* into cells per joint with a safety factor, so the step is
at most ``safety * delta*`` (the paper requires ``delta < delta*`` strictly).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from nopath.exceptions import ResolutionError
from nopath.resolution.ik import IKOptions

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["DEFAULT_SAFETY", "DeltaOptions", "DeltaReport", "ObstacleDelta", "auto_cells", "build_report"]

log = logging.getLogger(__name__)

#: The grid step is at most this fraction of delta* (paper: ``delta < delta*``). 0.9 also
#: covers Algorithm 4's optimism on the paper's sphere (7.54 deg vs 6.97 deg numerically).
DEFAULT_SAFETY = 0.9


@dataclass(frozen=True)
class DeltaOptions:
    """Parameters of both delta* estimates.

    Attributes:
        samples: ``S``, points sampled on the opposite face per obstacle (Algorithm 4).
        configs: Random configurations of the numerical method (the paper uses 80,000).
        chord_points: Points sampled along each chord inside an obstacle (paper: 50).
        seed: Seed of the ``numpy.random.Generator`` for every random draw.
        ik: Damped-least-squares parameters of the partial-chain IK.
        safety: The grid step is at most ``safety * delta*`` (0 < safety <= 1).
        reach_tolerance: Distance (m) from a link segment up to which a point counts as
            touched by IK; ``None`` takes the link's own radius (its collision geometry's
            distance from the segment), capped at a quarter of the obstacle's thickness
            (so that no single pose touches both faces), and at least ``ik.tolerance``.
        min_thickness: Obstacles thinner than this (m) are refused: their delta* would be
            (nearly) zero.
        workspace_samples: Random configurations that bound the box the links sweep.

    Raises:
        ResolutionError: A value outside its valid range (the message names the range).
    """

    samples: int = 200
    configs: int = 80_000
    chord_points: int = 50
    seed: int = 0
    ik: IKOptions = IKOptions()
    safety: float = DEFAULT_SAFETY
    reach_tolerance: float | None = None
    min_thickness: float = 1e-6
    workspace_samples: int = 512

    def __post_init__(self) -> None:
        for name, low in (("samples", 1), ("configs", 1), ("chord_points", 2), ("workspace_samples", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ResolutionError(f"DeltaOptions.{name} must be an integer >= {low}, got {v!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or not 0 <= self.seed < 2**63:
            raise ResolutionError(f"DeltaOptions.seed must be an integer in 0 .. 2^63 - 1 (a numpy seed), "
                                  f"got {self.seed!r}")
        if not (0 < self.safety <= 1):
            raise ResolutionError(f"DeltaOptions.safety must be in (0, 1], got {self.safety}")
        if self.reach_tolerance is not None and not self.reach_tolerance > 0:
            raise ResolutionError(f"DeltaOptions.reach_tolerance must be positive (m) or None, got {self.reach_tolerance}")
        if not self.min_thickness > 0:
            raise ResolutionError(f"DeltaOptions.min_thickness must be positive (m), got {self.min_thickness}")


@dataclass
class ObstacleDelta:
    """delta for one obstacle.

    Attributes:
        name: Obstacle name.
        thickness: ``w_obs``, its thinnest dimension (m).
        gap: ``d_gap``, its smallest positive distance to another obstacle (m), or None.
        gap_to: The obstacle at that distance.
        delta: Its delta (rad); None when no link reaches it (see ``note``).
        per_chain: Algorithm 4's ``delta_{O, m}`` for ``m = 1..n`` (rad, before the gap
            scaling); None where chain ``R_1:m`` reaches no sample.
        points: Sample points tried (Algorithm 4: ``p_l`` and the ``p_u``, for every chain).
        unreachable: Of those, the points IK could not bring within the reach tolerance.
        pierced: Algorithm 4 pairs skipped because link ``m`` touches ``p_u`` already at ``c_l``.
        hits: Numerical method: configurations whose link segments cross the obstacle.
        max_jacobian: Numerical method: the largest ``||J(q, x_r)||`` on a chord (m/rad).
        note: Why ``delta`` is None, or empty.
    """

    name: str
    thickness: float
    gap: float | None = None
    gap_to: str | None = None
    delta: float | None = None
    per_chain: tuple[float | None, ...] = ()
    points: int = 0
    unreachable: int = 0
    pierced: int = 0
    hits: int = 0
    max_jacobian: float | None = None
    note: str = ""

    @property
    def width(self) -> float:
        """``min(w_obs, d_gap)`` (m), the numerator of eq. delta_star."""
        return self.thickness if self.gap is None else min(self.thickness, self.gap)


@dataclass
class DeltaReport:
    """Result of one delta* estimate.

    Attributes:
        method: ``"algorithm4"`` or ``"numerical"``.
        delta: delta* (rad): the minimum over the reached obstacles.
        limiting: The obstacle that sets delta*.
        obstacles: Per-obstacle results, in scene order.
        samples: ``S`` (Algorithm 4) or the number of random configurations (numerical).
        runtime_s: Wall time of the estimate (s).
        safety: Safety factor of the implied grid.
        cells: Cells per joint of the implied grid (step <= safety * delta*).
        memory_bytes: Bytes of that grid's bitmap (one byte per cell).
    """

    method: str
    delta: float
    limiting: str
    obstacles: tuple[ObstacleDelta, ...]
    samples: int
    runtime_s: float
    safety: float = DEFAULT_SAFETY
    cells: tuple[int, ...] = ()
    memory_bytes: int = 0

    @property
    def delta_deg(self) -> float:
        """delta* in degrees."""
        return math.degrees(self.delta)

    @property
    def unreached(self) -> tuple[str, ...]:
        """Obstacles no link reaches (left out of the minimum)."""
        return tuple(o.name for o in self.obstacles if o.delta is None)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (angles in rad and deg, lengths in m)."""
        d = asdict(self)
        d["delta_deg"] = self.delta_deg
        for o in d["obstacles"]:
            o["delta_deg"] = None if o["delta"] is None else math.degrees(o["delta"])
            o["per_chain"] = list(o["per_chain"])
        d["cells"] = list(self.cells)
        return d


def auto_cells(scene: Scene, report: DeltaReport, safety: float | None = None) -> tuple[int, ...]:
    """Cells per active joint so that every joint's step is at most ``safety * delta*`` (rad).

    ``N_i = ceil((upper_i - lower_i) / (safety * delta*))``, at least 3 on wrapping joints.
    Memory is the caller's to check (``scene.grid(cells).check_fits(...)``).

    Args:
        scene: The scene (:class:`nopath.model.scene.Scene`; its active joints' bounds, rad).
        report: A delta* estimate.
        safety: In ``(0, 1]``; default ``report.safety``.

    Raises:
        ResolutionError: ``safety`` outside ``(0, 1]``, delta* not a positive angle, or a
            prismatic joint (its cells are in m; give them explicitly).
    """
    safety = report.safety if safety is None else safety
    if not (0 < safety <= 1):
        raise ResolutionError(f"safety factor must be in (0, 1], got {safety}")
    if not (math.isfinite(report.delta) and report.delta > 0):
        raise ResolutionError(f"delta* must be a positive angle (rad), got {report.delta}")
    step = safety * report.delta
    out = []
    for j in scene.robot.joints:
        if j.prismatic:
            raise ResolutionError(f"joint '{j.name}' is prismatic (m); delta* (rad) does not give its cells")
        n = max(1, math.ceil((j.upper - j.lower) / step - 1e-9))
        out.append(max(n, 3) if j.wraps else n)
    return tuple(out)


def build_report(scene: Scene, method: str, per: list[ObstacleDelta], samples: int, t0: float,
                 options: DeltaOptions, log_level: int = logging.WARNING) -> DeltaReport:
    """``delta* = min_j delta_{O_j}`` (Algorithm 4, line 16; rad) over the reached obstacles, with the grid it implies.

    Each obstacle left out of the minimum is logged at ``log_level`` with its reason.
    ``t0`` is the ``time.perf_counter()`` at which the estimate started (s).

    Raises:
        ResolutionError: No obstacle is reached; the message lists each one's reason.
    """
    reached = [o for o in per if o.delta is not None]
    if not reached:
        lines = "; ".join(f"'{o.name}': {o.note}" for o in per)
        raise ResolutionError(
            f"{method}: no link of '{scene.robot.name}' reaches any obstacle of scene '{scene.name}', "
            f"so delta* is undefined ({lines}). Move the obstacles within the arm's reach, remove the "
            f"ones it cannot reach, or give the resolution explicitly"
        )
    for o in per:
        if o.delta is None:
            log.log(log_level, "%s: obstacle '%s' is left out of delta*: %s", method, o.name, o.note)
    # cast: every obstacle in `reached` has a delta (it is not None)
    lim = min(reached, key=lambda o: cast(float, o.delta))
    report = DeltaReport(method, float(cast(float, lim.delta)), lim.name, tuple(per), samples,
                         time.perf_counter() - t0, options.safety)
    report.cells = auto_cells(scene, report, options.safety)
    # one byte per cell, counted without building the grid: a tiny delta* on a 6- or 7-DOF arm asks for
    # more cells than a grid can index, and the estimate must still be returned (and cached)
    report.memory_bytes = math.prod(report.cells)
    return report
