"""Is the chosen grid fine enough? A cached delta* comparison for ``nopath check``.

The bitmap is equivalent to the continuous C-space only when the grid step is below
delta* (paper, Section "Choosing a resolution", Theorem 1 and Algorithm 4). A
verdict on a coarser grid is still exact *for that grid*, but it may differ from
the continuous answer: the paper's Fig. 2 shows a 30 deg grid merging the two-link
torus' three free components. :func:`compare` estimates delta* with Algorithm 4
(:func:`nopath.resolution.algorithm4`, ``S = 50`` points per face: about a second
on the bundled scenes) and names the revolute joints whose step is coarser.

Estimates are cached on disk, keyed by everything delta* depends on (the scene's
parsed file, its folder, its obstacles, the nopath version and the estimate's
options), so only the first check of a scene pays for it. The cache lives in
``$NOPATH_CACHE_DIR``, else ``$XDG_CACHE_HOME/nopath``, else ``~/.cache/nopath``;
an unwritable cache is skipped silently.

**Within a time budget.** :func:`compare` takes a ``deadline`` (a
``time.perf_counter()`` value, s): a cached estimate is used whatever the deadline
(reading it costs milliseconds); a missing one is computed only until the deadline,
through :attr:`nopath.resolution.ik.IKOptions.stop` (Algorithm 4 spends nearly all of
its time in IK, which polls it every iteration, about every 0.2 ms). An estimate the
deadline cuts short is dropped, not cached, and the check says why it compared
nothing (:attr:`ResolutionCheck.skipped`, ``"delta_star_deg": null`` in JSON).
``nopath check`` looks in the cache before the proof (so a cached warning comes
first) and computes a missing estimate after it, with what is left of ``--timeout``.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

from nopath.cache import cache_dir, cached_json
from nopath.cspace.grid import Grid
from nopath.exceptions import NopathError
from nopath.resolution.algorithm4 import algorithm4
from nopath.resolution.ik import EstimateStopped, IKOptions
from nopath.resolution.report import DeltaOptions

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["DELTA_CHECK_SAMPLES", "ResolutionCheck", "cache_dir", "cache_key", "cached_json", "compare"]

#: Points per face of Algorithm 4 for the check (the ``nopath resolution`` default is 200).
DELTA_CHECK_SAMPLES = 50

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ResolutionCheck:
    """The grid against delta*, or why it was not compared.

    Attributes:
        delta_deg: delta* by Algorithm 4 (deg); ``None`` when skipped.
        limiting: The obstacle that sets it (``""`` when skipped).
        coarse: Revolute joints whose step exceeds delta*, as ``(name, step_deg)``.
        cached: Whether the estimate came from the cache.
        runtime_s: Time spent on the estimate (s), also when it was cut short.
        skipped: Why delta* was not compared (the time budget ran out before the
            estimate was in the cache), or ``""`` when it was.
    """

    delta_deg: float | None
    limiting: str
    coarse: tuple[tuple[str, float], ...]
    cached: bool
    runtime_s: float
    skipped: str = ""

    @property
    def too_coarse(self) -> bool:
        """Whether some revolute joint's step exceeds delta*."""
        return bool(self.coarse)

    def message(self) -> str:
        """One warning line, or ``""`` when the grid is fine enough (or nothing was compared)."""
        if not self.coarse or self.delta_deg is None:
            return ""
        joints = ", ".join(f"{name} ({step:.2f} deg)" for name, step in self.coarse)
        return (f"the grid step of {joints} is coarser than delta* = {self.delta_deg:.2f} deg (Algorithm 4, "
                f"set by obstacle '{self.limiting}'): the verdict holds for this grid but may differ from the "
                f"continuous C-space (paper, Theorem 1); --resolution auto picks a grid below delta*")

    def to_dict(self) -> dict[str, Any]:
        """The keys ``nopath check --json`` adds: delta* (deg), its obstacle, the coarse joints,
        and why delta* was not compared (``delta_star_skipped``; then the others are ``null``)."""
        if self.skipped:
            return {"delta_star_deg": None, "delta_star_limiting": None, "coarser_than_delta_star": None,
                    "delta_star_skipped": self.skipped}
        return {"delta_star_deg": self.delta_deg, "delta_star_limiting": self.limiting,
                "coarser_than_delta_star": [name for name, _ in self.coarse], "delta_star_skipped": None}


def cache_key(scene: Scene, **extra: Any) -> str | None:
    """A file name for what a scene (its spec, folder and obstacles) and ``extra`` decide,
    or ``None`` for a scene built in code (no spec to key on)."""
    if scene.spec is None:
        return None
    from nopath.version import __version__

    blob = json.dumps({"spec": scene.spec, "base": str(scene.base), "obstacles": repr(scene.obstacles),
                       "version": __version__, **extra}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


#: Bumped whenever the estimate's method changes, so that no cached value outlives it
#: (3: every obstacle a link can touch counts, issue 13's reach test).
CACHE_FORMAT = 3


def _key(scene: Scene, samples: int, seed: int) -> str | None:
    return cache_key(scene, format=CACHE_FORMAT, samples=samples, seed=seed)


def _estimate(scene: Scene, samples: int, seed: int, stop: Callable[[], bool] | None) -> tuple[float, str, bool]:
    """(delta* in rad, limiting obstacle, from the cache?).

    Raises:
        EstimateStopped: Not in the cache, and ``stop()`` turned true before the estimate was done.
    """

    def compute() -> dict[str, Any]:
        if stop is not None and stop():
            raise EstimateStopped("the estimate was not started")
        # obstacles left out of delta* are reported by `nopath resolution`; here they are debug detail
        report = algorithm4(scene, DeltaOptions(samples=samples, seed=seed, ik=IKOptions(stop=stop)),
                            log_level=logging.DEBUG)
        return {"delta": report.delta, "limiting": report.limiting, "scene": scene.name}

    d, cached = cached_json("delta", _key(scene, samples, seed), compute)
    try:
        return float(d["delta"]), str(d["limiting"]), cached
    except (KeyError, TypeError, ValueError):  # a damaged cache entry: compute afresh
        d = compute()
        return float(d["delta"]), str(d["limiting"]), False


def compare(scene: Scene, grid: Grid, *, samples: int = DELTA_CHECK_SAMPLES, seed: int = 0,
            deadline: float | None = None) -> ResolutionCheck | None:
    """Compare ``grid``'s step (rad) on the revolute joints with delta* (rad) of ``scene``.

    delta* is Algorithm 4's (paper) with ``samples`` points per face and ``seed``, from the
    cache when it has it; obstacles it leaves out are logged at DEBUG only (``nopath
    resolution`` reports them). Returns ``None`` when delta* cannot be estimated (no obstacle within reach, or a
    prismatic-only robot): then there is nothing to warn about. Prismatic joints
    (m) are not compared; delta* is an angle.

    Args:
        deadline: ``time.perf_counter()`` value (s) by which to be done, or ``None`` (no
            limit). A cached estimate is used whatever the deadline; a missing one is
            computed only until the deadline (a deadline already past reads the cache only).
            When it is cut short, nothing is cached and the result's
            :attr:`~ResolutionCheck.skipped` says so (logged at INFO).
    """
    t0 = time.perf_counter()
    revolute = [i for i, j in enumerate(scene.robot.joints) if not j.prismatic]
    if not revolute:
        return None
    stop = None if deadline is None else (lambda: time.perf_counter() >= deadline)
    try:
        delta, limiting, cached = _estimate(scene, samples, seed, stop)
    except EstimateStopped:
        spent = time.perf_counter() - t0
        reason = (f"the time budget ran out before delta* was estimated (Algorithm 4 with S = {samples}, "
                  f"not cached yet; stopped after {spent:.2f} s): a run with a longer budget estimates and caches it")
        log.info("grid not compared with delta*: %s", reason)
        return ResolutionCheck(None, "", (), False, spent, reason)
    except NopathError as exc:
        log.info("no delta* for the resolution check: %s", exc)
        return None
    if not (math.isfinite(delta) and delta > 0):
        return None
    steps = grid.step
    coarse = tuple((grid.names[i], math.degrees(steps[i])) for i in revolute if steps[i] > delta * (1 + 1e-9))
    return ResolutionCheck(math.degrees(delta), limiting, coarse, cached, time.perf_counter() - t0)
