"""nopath: prove that a robot motion plan does not exist, or find one when it does.

The method is the paper's (``shared/paper``): discretise the active joints into a
C-space bitmap, sample C-obstacle cells incrementally with link-wise SpeedUp, and
stop as soon as start and goal fall into different free components.

Typical use::

    import nopath
    scene = nopath.load_scene("data/scenes/s2.yaml")
    result = nopath.check_scene(scene)
    print(result.verdict, result.reason)
"""

from __future__ import annotations

from nopath.proof.collision import LinkwiseChecker
from nopath.proof.detector import STRATEGIES, Detector, Options, Result, check
from nopath.exceptions import ConfigurationError, GridTooLargeError, NopathError, RobotError, SceneError
from nopath.cspace.grid import Grid
from nopath.model.obstacles import Obstacle
from nopath.model.robot import ActiveJoint, Robot
from nopath.model.scene import Resolution, Scene, load_scene, scene_from_dict

__all__ = [
    "ActiveJoint",
    "ConfigurationError",
    "Detector",
    "Grid",
    "GridTooLargeError",
    "LinkwiseChecker",
    "NopathError",
    "Obstacle",
    "Options",
    "Resolution",
    "Result",
    "Robot",
    "RobotError",
    "STRATEGIES",
    "Scene",
    "SceneError",
    "check",
    "check_scene",
    "load_scene",
    "scene_from_dict",
]

__version__ = "0.1.0"


def check_scene(
    scene: Scene,
    options: Options = Options(),
    *,
    cells: int | tuple[int, ...] | None = None,
    step_deg: float | None = None,
) -> Result:
    """Run Algorithm 1 on a scene at its own resolution (or ``cells`` / ``step_deg``)."""
    return check(scene.checker(options.threads), scene.grid(cells, step_deg), scene.start, scene.goal, options)
