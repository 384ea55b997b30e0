"""nopath: prove that a robot motion plan does not exist, or find one when it does.

The method is the paper's (``shared/paper``): discretise the active joints into a
C-space bitmap, sample C-obstacle cells incrementally with link-wise SpeedUp, and
stop as soon as start and goal fall into different free components.

Typical use::

    import nopath
    scene = nopath.load_scene(nopath.scenes_dir() / "s2.yaml")
    result = nopath.prove(scene)
    print(result.verdict, result.reason)

The planning integrations (:class:`Oracle`, :func:`race`, :class:`InfeasibilityPlanner`,
:class:`JointSpace`) and delta* (:func:`delta_star`) are imported on first use, so
``import nopath`` does not load OMPL.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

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
from nopath.model.obstacles import Obstacle
from nopath.model.robot import ActiveJoint, Robot
from nopath.model.scene import Resolution, Scene, load_scene, scene_from_dict
from nopath.model.scenes import scenes_dir
from nopath.model.collision import LinkwiseChecker
from nopath.proof.detector import STRATEGIES, DefaultTuning, Detector, Options
from nopath.prove import LADDER_ABOVE, prove, prove_problem, uses_ladder
from nopath.quotient import LadderOptions, LadderResult, LevelReport, LevelVerdict, ladder
from nopath.verdict import Result, Verdict
from nopath.version import __version__

if TYPE_CHECKING:
    from nopath.planning.ompl_planner import InfeasibilityPlanner
    from nopath.planning.ompl_space import JointSpace
    from nopath.planning.oracle import Oracle
    from nopath.planning.race import RaceResult, race
    from nopath.resolution import DeltaOptions, DeltaReport, delta_star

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


#: Names imported on first use (they load OMPL or the delta* machinery): name -> module.
_LAZY = {
    "InfeasibilityPlanner": "nopath.planning.ompl_planner",
    "JointSpace": "nopath.planning.ompl_space",
    "Oracle": "nopath.planning.oracle",
    "RaceResult": "nopath.planning.race",
    "race": "nopath.planning.race",
    "DeltaOptions": "nopath.resolution",
    "DeltaReport": "nopath.resolution",
    "delta_star": "nopath.resolution",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'nopath' has no attribute '{name}'")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
