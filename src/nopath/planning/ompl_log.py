"""OMPL's log level: :func:`quiet_ompl`.

Its own module (OMPL's ``util`` bindings and nothing of nopath), so that RRT-Connect's
side of a race can silence OMPL without importing the OMPL planner
(:mod:`nopath.planning.ompl_planner`, which brings the detector and the certifier).
"""

from __future__ import annotations

from ompl import util as ou

__all__ = ["quiet_ompl"]


def quiet_ompl() -> None:
    """Silence OMPL's info messages (warnings and errors still print)."""
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
