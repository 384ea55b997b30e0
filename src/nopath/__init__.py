"""nopath: prove that a robot motion plan does not exist, or find one when it does.

The method is the paper's (``shared/paper``): discretise the active joints into a
C-space bitmap, sample C-obstacle cells incrementally with link-wise SpeedUp, and
stop as soon as start and goal fall into different free components.

Typical use::

    import nopath
    scene = nopath.load_scene(nopath.scenes_dir() / "s2.yaml")
    result = nopath.prove(scene)
    print(result.verdict, result.reason)

Every name is imported on first use: ``import nopath`` itself loads nothing heavy, and
the planning integrations (:class:`Oracle`, :func:`race`, :class:`InfeasibilityPlanner`,
:class:`JointSpace`), which load OMPL, only when asked for.
"""

from __future__ import annotations

import sys
import types
from typing import TYPE_CHECKING, Any

from nopath.version import __version__

if TYPE_CHECKING:
    from nopath.cspace.grid import Grid
    from nopath.exceptions import (
        ConfigurationError,
        GridTooLargeError,
        NopathError,
        ObstacleError,
        OptionsError,
        QuotientError,
        ResolutionError,
        RobotError,
        SceneError,
    )
    from nopath.model.collision import LinkwiseChecker
    from nopath.model.obstacles import Obstacle
    from nopath.model.robot import ActiveJoint, Robot
    from nopath.model.scene import Resolution, Scene, load_scene, scene_from_dict
    from nopath.model.scenes import scenes_dir
    from nopath.planning.ompl_planner import InfeasibilityPlanner
    from nopath.planning.ompl_space import JointSpace
    from nopath.planning.oracle import Oracle
    from nopath.planning.race import RaceResult, race
    from nopath.proof.detector import Detector
    from nopath.proof.options import STRATEGIES, DefaultTuning, Options
    from nopath.prove import LADDER_ABOVE, prove, prove_problem, uses_ladder
    from nopath.levels import LadderOptions, LadderResult, LevelReport, LevelVerdict
    from nopath.quotient import ladder
    from nopath.resolution import DeltaOptions, DeltaReport, delta_star
    from nopath.verdict import Result, Verdict

__all__ = [
    "__version__",
    "LADDER_ABOVE",
    "STRATEGIES",
    "ActiveJoint",
    "ConfigurationError",
    "DefaultTuning",
    "DeltaOptions",
    "DeltaReport",
    "Detector",
    "Grid",
    "GridTooLargeError",
    "InfeasibilityPlanner",
    "JointSpace",
    "LadderOptions",
    "LadderResult",
    "LevelReport",
    "LevelVerdict",
    "LinkwiseChecker",
    "NopathError",
    "Obstacle",
    "ObstacleError",
    "Options",
    "OptionsError",
    "Oracle",
    "QuotientError",
    "RaceResult",
    "Resolution",
    "ResolutionError",
    "Result",
    "Robot",
    "RobotError",
    "Scene",
    "SceneError",
    "Verdict",
    "delta_star",
    "ladder",
    "load_scene",
    "prove",
    "prove_problem",
    "race",
    "scene_from_dict",
    "scenes_dir",
    "uses_ladder",
]


#: Every public name is imported on first use (PEP 562), so that ``import nopath.cli`` is quick
#: (the command line sets up Ctrl-C handling before numpy, numba and Pinocchio load) and
#: ``import nopath`` does not load OMPL: name -> module.
_LAZY = {
    "Grid": "nopath.cspace.grid",
    **{name: "nopath.exceptions" for name in (
        "ConfigurationError", "GridTooLargeError", "NopathError", "ObstacleError", "OptionsError", "QuotientError",
        "ResolutionError", "RobotError", "SceneError")},
    "LinkwiseChecker": "nopath.model.collision",
    "Obstacle": "nopath.model.obstacles",
    "ActiveJoint": "nopath.model.robot",
    "Robot": "nopath.model.robot",
    **{name: "nopath.model.scene" for name in ("Resolution", "Scene", "load_scene", "scene_from_dict")},
    "scenes_dir": "nopath.model.scenes",
    "InfeasibilityPlanner": "nopath.planning.ompl_planner",
    "JointSpace": "nopath.planning.ompl_space",
    "Oracle": "nopath.planning.oracle",
    "RaceResult": "nopath.planning.race",
    "race": "nopath.planning.race",
    "Detector": "nopath.proof.detector",
    **{name: "nopath.proof.options" for name in ("STRATEGIES", "DefaultTuning", "Options")},
    **{name: "nopath.prove" for name in ("LADDER_ABOVE", "prove", "prove_problem", "uses_ladder")},
    **{name: "nopath.levels" for name in ("LadderOptions", "LadderResult", "LevelReport", "LevelVerdict")},
    "ladder": "nopath.quotient",
    **{name: "nopath.resolution" for name in ("DeltaOptions", "DeltaReport", "delta_star")},
    "Result": "nopath.verdict",
    "Verdict": "nopath.verdict",
}


class _Package(types.ModuleType):
    """``nopath.prove`` is the function :func:`prove`, though a submodule has that name too:
    importing the submodule (``nopath.prove``, which holds it) must not replace the function."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "prove" and isinstance(value, types.ModuleType):
            return  # the submodule stays in sys.modules["nopath.prove"]
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'nopath' has no attribute '{name}'")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
