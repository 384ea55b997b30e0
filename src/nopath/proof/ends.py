"""The start and goal checks every proof and every planner runs first."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from nopath.cspace.grid import Grid
from nopath.exceptions import ConfigurationError
from nopath.model.collision import LinkwiseChecker

__all__ = ["check_ends", "colliding_pair"]


def check_ends(checker: LinkwiseChecker, grid: Grid, start: np.ndarray,
               goal: np.ndarray) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The cells of ``start`` and ``goal`` (rad / m, active-joint order), after checking both.

    Messages end with the scene file the robot came from (:attr:`Robot.source
    <nopath.model.robot.Robot>`), when it has one.

    Raises:
        ConfigurationError: Start or goal has the wrong length, is not finite, lies
            outside a joint's limits (``which``, ``joint``, ``value``, ``limits`` set), or
            is in collision (``which`` and ``collision`` set: the first colliding link
            and obstacle (or link and link) of the first colliding group, paper
            Algorithm 3's order).
    """
    robot = getattr(checker, "robot", None)  # stand-in checkers (the kernel priming's) have none
    source = None if robot is None else robot.source
    try:
        start_cell = grid.cell_of(start, label="start")
        goal_cell = grid.cell_of(goal, label="goal")
    except ConfigurationError as exc:
        raise exc.in_file(source) from None
    configs = np.stack([np.asarray(start, dtype=float), np.asarray(goal, dtype=float)])
    hits = checker.first_hits(configs)
    for label, h, q in (("start", hits[0], configs[0]), ("goal", hits[1], configs[1])):
        if h >= 0:
            pair = colliding_pair(checker, int(h), q)
            values = ", ".join(f"{v:.6g}" for v in q)
            raise ConfigurationError(f"{label} configuration is in collision ({pair}) at {label} = [{values}]; "
                                     f"give a collision-free {label} (rad / m, one value per active joint)",
                                     which=label, collision=pair, source=source)
    return start_cell, goal_cell


def colliding_pair(checker: LinkwiseChecker, group: int, config: np.ndarray) -> str:
    """Which pair of ``checker.groups[group]`` collides at ``config`` (rad / m, active-joint order),
    in words: ``"link2 against obstacle 'wall'"`` (or ``"link2 against link 'link4'"``, for
    self-collision; ``"body (rotation axis) against obstacle 'wall'"`` for the rotation-axis rule).

    Checks the group's pairs one at a time with coal (for messages; the batch checks do
    not say which pair hit). Falls back to the group's label if none does, which only a
    disagreement between coal's batch and single checks within its tolerance can cause.
    """
    robot = getattr(checker, "robot", None)
    g = checker.groups[group]
    if robot is None:  # a stand-in checker (the kernel priming's): no geometry to ask
        return g.label
    data = robot.model.createData()
    gdata = pin.GeometryData(robot.geometry)
    pin.updateGeometryPlacements(robot.model, data, robot.geometry, gdata, robot.to_q(config[None])[:, 0])
    objects = robot.geometry.geometryObjects

    def robot_part(i: int) -> tuple[coal.CollisionGeometry, coal.Transform3s]:
        M = gdata.oMg[i]
        return objects[i].geometry, coal.Transform3s(np.asarray(M.rotation), np.asarray(M.translation))

    for a, b in g.pairs:
        ga, ta = robot_part(a)
        if g.kind == "self":
            gb, tb = robot_part(b)
        else:
            o = checker.obstacles[b]
            M = o.placement()
            gb, tb = o.collision_geometry(), coal.Transform3s(np.asarray(M.rotation), np.asarray(M.translation))
        if coal.collide(ga, ta, gb, tb, coal.CollisionRequest(), coal.CollisionResult()):
            if g.kind == "self":
                return f"{objects[a].name} against link '{objects[b].name}'"
            part = f"{objects[a].name} (rotation axis)" if g.kind == "axis" else objects[a].name
            return f"{part} against obstacle '{checker.obstacles[b].name}'"
    return g.label
