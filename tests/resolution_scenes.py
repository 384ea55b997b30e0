"""Scenes the delta* tests share: one revolute link of length ``L`` about z and slabs (boxes) it crosses."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from nopath.model.obstacles import Obstacle
from nopath.model.robot_models import LinkSpec, planar_chain
from nopath.model.scene import Resolution, Scene

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"
L, W, R1, R2 = 1.0, 0.05, 0.5, 0.8  # m: link length, slab thickness, slab from x = R1 to x = R2


def one_link_scene(obstacles, length: float = L) -> Scene:
    robot = planar_chain([LinkSpec(length, 0.02)], height=0.02)
    return Scene("one_link", "", robot, tuple(obstacles), np.array([math.pi / 2]), np.array([-math.pi / 2]),
                 Resolution(cells=(36,)))


def slab(name: str = "slab", x: tuple[float, float] = (R1, R2), y: tuple[float, float] = (-W / 2, W / 2)) -> Obstacle:
    return Obstacle(name, "box", position=((x[0] + x[1]) / 2, (y[0] + y[1]) / 2, 0.0),
                    size=(x[1] - x[0], y[1] - y[0], 0.2))
