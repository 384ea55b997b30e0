"""One entry point for both delta* estimates: :func:`delta_star` (rad)."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Callable

from nopath.exceptions import ResolutionError
from nopath.resolution.algorithm4 import algorithm4
from nopath.resolution.numerical import numerical_delta
from nopath.resolution.report import DeltaOptions, DeltaReport

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["METHODS", "delta_star"]

_ESTIMATES: dict[str, Callable[..., DeltaReport]] = {"algorithm4": algorithm4, "numerical": numerical_delta}
#: The methods :func:`delta_star` accepts: the paper's Algorithm 4 and eq. delta_star evaluated numerically.
METHODS: tuple[str, ...] = tuple(_ESTIMATES)


def delta_star(scene: Scene, method: str = "algorithm4", options: DeltaOptions = DeltaOptions(), *,
               log_level: int = logging.WARNING) -> DeltaReport:
    """delta* (rad) of a scene by ``method``: ``"algorithm4"`` (paper, Algorithm 4) or
    ``"numerical"`` (paper, eq. delta_star).

    ``log_level`` is the level at which obstacles left out of delta* are logged.

    Raises:
        ResolutionError: An unknown method (the message lists the valid ones), or what
            the method raises.
    """
    estimate = _ESTIMATES.get(method)
    if estimate is None:
        raise ResolutionError(f"unknown delta* method {method!r}; valid: {', '.join(METHODS)}")
    return estimate(scene, options, log_level=log_level)
