"""Errors nopath raises. Each carries structured fields and a message that says what
was wrong and what would be valid.

Callers branch on the fields, never on the message: for example
:class:`~nopath.planning.ompl_planner.InfeasibilityPlanner` answers ``INVALID_GOAL``
when ``ConfigurationError.which == "goal"``.
"""

from __future__ import annotations

__all__ = [
    "ConfigurationError",
    "GridTooLargeError",
    "NopathError",
    "ObstacleError",
    "OptionsError",
    "QuotientError",
    "ResolutionError",
    "RobotError",
    "SceneError",
    "one_line",
]


class NopathError(Exception):
    """Base class of every error nopath raises on purpose."""


class SceneError(NopathError, ValueError):
    """A scene file, or a scene given as a dict, is malformed.

    The message names the file, the field (a dotted path such as
    ``obstacles[2].size``), the offending value and what would be valid.

    Attributes:
        source: The scene file (or ``None`` for a dict).
        field: Dotted path of the offending field (or ``None``).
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


class ObstacleError(SceneError):
    """An :class:`Obstacle` field is invalid.

    Attributes:
        obstacle: The obstacle's name.
        field: The offending field (``"shape"``, ``"size"``, ...).
        problem: What is wrong and what would be valid, without the obstacle's name.
    """

    def __init__(self, obstacle: str, field: str, problem: str):
        self.obstacle = obstacle
        self.problem = problem
        super().__init__(f"obstacle '{obstacle}': {problem}", field=field)


class RobotError(NopathError, ValueError):
    """A robot could not be built: unknown name, unknown joint, bad URDF."""


class ConfigurationError(NopathError, ValueError):
    """A start or goal configuration is invalid: wrong length, not finite, out of limits, in collision.

    Attributes:
        which: ``"start"``, ``"goal"`` or another label of the configuration.
        joint: Name of the offending joint, when one joint is at fault.
        value: The joint's value (rad / m), when one joint is at fault.
        limits: The joint's ``(lower, upper)`` limits (rad / m), when the value lies outside them.
        collision: The colliding pair (``"link 'x' against obstacle 'y'"``), when in collision.
        source: The scene file the robot came from (or ``None``); the message ends with it.
        problem: The message without the file.
    """

    def __init__(self, message: str, *, which: str = "configuration", joint: str | None = None,
                 value: float | None = None, limits: tuple[float, float] | None = None,
                 collision: str | None = None, source: str | None = None):
        self.which = which
        self.joint = joint
        self.value = value
        self.limits = limits
        self.collision = collision
        self.source = source
        self.problem = message
        super().__init__(f"{message} (scene file '{source}')" if source else message)

    def in_file(self, source: str | None) -> ConfigurationError:
        """The same error, its message naming the scene file ``source`` (unchanged for ``None``)."""
        if not source or self.source:
            return self
        return ConfigurationError(self.problem, which=self.which, joint=self.joint, value=self.value,
                                  limits=self.limits, collision=self.collision, source=source)


class OptionsError(NopathError, ValueError):
    """An option of the detector, the ladder or the harness has an invalid value.

    Attributes:
        field: The option's name (``"ns"``, ``"timeout"``, ...).
        value: The value given.
    """

    def __init__(self, message: str, *, field: str, value: object):
        self.field = field
        self.value = value
        super().__init__(message)


class QuotientError(NopathError, ValueError):
    """A quotient reduction or ladder request is invalid (``k`` or ``max_k`` out of range, bad options)."""


class ResolutionError(NopathError, ValueError):
    """delta* (paper, eq. delta_star and Algorithm 4) cannot be computed for this input.

    Raised for an obstacle of (near) zero thickness, obstacles the chain cannot reach,
    inverse kinematics that reaches none of the sample points, robots with prismatic
    axes, and invalid :class:`nopath.resolution.DeltaOptions`.
    """


class GridTooLargeError(NopathError, MemoryError):
    """The C-space bitmap (plus the segmentation's scratch memory) would not fit in memory."""


def one_line(text: object) -> str:
    """A library's (often multi-line) error text as one line, for a message.

    coal and Pinocchio errors read ``From file: ... in function: ... at line: ...
    message: <what failed> ... Hint: ...``; of those, only the lines from ``message:`` up
    to the hint say what failed, and they are kept. Other text has its lines joined.
    """
    lines = [ln.strip() for ln in str(text).splitlines() if ln.strip()]
    for i, ln in enumerate(lines):
        if ln.startswith("message:"):
            rest = [ln[len("message:"):].strip()] + [x for x in lines[i + 1:] if not x.startswith("Hint:")]
            lines = [x for x in rest if x]
            break
    return " ".join(lines) or type(text).__name__
