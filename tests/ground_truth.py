"""Independent, deliberately simple reference implementations for the tests.

Nothing here shares code with nopath's own segmentation: components are found by a
plain breadth-first search in Python over explicit neighbour tuples.
"""

from __future__ import annotations

import itertools
from collections import deque

import numpy as np


def neighbours(cell, shape, wraps):
    for off in itertools.product((-1, 0, 1), repeat=len(shape)):
        if not any(off):
            continue
        out = []
        for c, o, n, w in zip(cell, off, shape, wraps):
            v = c + o
            if w:
                v %= n
            elif not 0 <= v < n:
                break
            out.append(v)
        else:
            yield tuple(out)


def bfs_labels(free: np.ndarray, wraps) -> np.ndarray:
    """Component labels (0 = blocked) by breadth-first search."""
    lab = np.zeros(free.shape, dtype=np.int64)
    k = 0
    for cell in itertools.product(*(range(n) for n in free.shape)):
        if not free[cell] or lab[cell]:
            continue
        k += 1
        lab[cell] = k
        queue = deque([cell])
        while queue:
            c = queue.popleft()
            for nb in neighbours(c, free.shape, wraps):
                if free[nb] and not lab[nb]:
                    lab[nb] = k
                    queue.append(nb)
    return lab


def connected(free: np.ndarray, wraps, start, goal) -> bool:
    if not (free[tuple(start)] and free[tuple(goal)]):
        return False
    lab = bfs_labels(free, wraps)
    return bool(lab[tuple(start)] == lab[tuple(goal)])


def brute_force_free(robot, obstacles, grid) -> np.ndarray:
    """Check every cell centre with a plain serial Pinocchio check of all pairs.

    Independent of nopath's link-wise grouping: one geometry model holds the robot,
    the obstacles, every robot/obstacle pair and the robot's self-collision pairs.
    """
    import pinocchio as pin

    gm = pin.GeometryModel()
    robot_ids = [gm.addGeometryObject(pin.GeometryObject(g)) for g in robot.geometry.geometryObjects]
    obstacle_ids = [gm.addGeometryObject(o.geometry_object()) for o in obstacles]
    for r, g in zip(robot_ids, robot.geometry.geometryObjects):
        if not robot.ancestors(g.parentJoint):
            continue  # static: no active joint moves it (nopath ignores these too)
        for o in obstacle_ids:
            gm.addCollisionPair(pin.CollisionPair(r, o))
    for a, b in robot.self_pairs:
        gm.addCollisionPair(pin.CollisionPair(robot_ids[a], robot_ids[b]))
    data, gdata = robot.model.createData(), pin.GeometryData(gm)
    cells = np.indices(grid.shape).reshape(grid.ndim, -1).T
    q = robot.to_q(grid.centres(cells))
    free = np.empty(len(cells), dtype=bool)
    for k in range(len(cells)):
        free[k] = not pin.computeCollisions(robot.model, data, gm, gdata, q[:, k], True)
    return free.reshape(grid.shape)
