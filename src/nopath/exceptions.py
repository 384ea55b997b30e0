"""Errors nopath raises. Each message says what was wrong and what would be valid."""

from __future__ import annotations

__all__ = [
    "NopathError",
    "SceneError",
    "RobotError",
    "GridTooLargeError",
    "ConfigurationError",
    "ResolutionError",
]


class NopathError(Exception):
    """Base class of every error nopath raises on purpose."""


class SceneError(NopathError, ValueError):
    """A scene file, or a scene given as a dict, is malformed.

    The message names the file, the field (a dotted path such as
    ``obstacles[2].size``), the offending value and what would be valid.
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        where = ""
        if source:
            where += f"{source}: "
        if field:
            where += f"field '{field}': "
        super().__init__(where + message)


class RobotError(NopathError, ValueError):
    """A robot could not be built: unknown name, unknown joint, bad URDF."""


class ConfigurationError(NopathError, ValueError):
    """A start or goal configuration is invalid (wrong length, out of limits, in collision)."""


class ResolutionError(NopathError, ValueError):
    """delta* (paper, eq. delta_star and Algorithm 4) cannot be computed for this input.

    Raised for an obstacle of (near) zero thickness, obstacles the chain cannot reach,
    inverse kinematics that reaches none of the sample points, robots with prismatic
    axes, and invalid :class:`nopath.resolution.DeltaOptions`.
    """


class GridTooLargeError(NopathError, MemoryError):
    """The C-space bitmap (plus the segmentation's scratch memory) would not fit in memory."""
