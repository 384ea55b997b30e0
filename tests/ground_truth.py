"""Independent, deliberately simple reference implementations for the tests.

Nothing here shares code with nopath's own segmentation: components are found by floods
over whole numpy arrays (:func:`bfs_labels`), checked against a plain breadth-first
search in Python over explicit neighbour tuples (:func:`bfs_labels_plain`) on small grids.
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


def bfs_labels_plain(free: np.ndarray, wraps) -> np.ndarray:
    """Component labels (0 = blocked) by a plain breadth-first search in Python, one cell at a
    time (slow: the check of :func:`bfs_labels` on small grids)."""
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


def _min_of_three(a: np.ndarray, axis: int, wraps: bool, fill: int) -> np.ndarray:
    """Each entry's minimum with its two neighbours along ``axis`` (``fill`` past a non-wrapping end)."""
    before, after = np.roll(a, 1, axis), np.roll(a, -1, axis)
    if not wraps:
        first, last = [slice(None)] * a.ndim, [slice(None)] * a.ndim
        first[axis], last[axis] = 0, -1
        before[tuple(first)] = fill
        after[tuple(last)] = fill
    return np.minimum(a, np.minimum(before, after))


def bfs_labels(free: np.ndarray, wraps) -> np.ndarray:
    """Component labels (0 = blocked), numbered like :func:`bfs_labels_plain`: in the C order of
    each component's first cell.

    Breadth-first floods from every free cell at once, whole arrays per step: each free
    cell starts with its own flat index as its label and, per round, takes the smallest
    label of its 3^n neighbourhood (free cells only; the 3^n minimum is one minimum over
    three cells per axis in turn), then the label of the cell its label names (a cell of
    the same component), until no label changes. Every label is then its component's
    smallest index.
    """
    shape, size = free.shape, free.size
    lab = np.where(free, np.arange(size).reshape(shape), size)
    while True:
        low = lab
        for axis in range(free.ndim):
            low = _min_of_three(low, axis, bool(wraps[axis]), size)
        low = np.where(free, low, size)
        flat = low.reshape(-1)
        on = flat < size
        flat[on] = flat[flat[on]]
        if np.array_equal(low, lab):
            break
        lab = low
    out = np.zeros(shape, dtype=np.int64)
    out[free] = np.searchsorted(np.unique(lab[free]), lab[free]) + 1
    return out


def connected(free: np.ndarray, wraps, start, goal) -> bool:
    if not (free[tuple(start)] and free[tuple(goal)]):
        return False
    lab = bfs_labels(free, wraps)
    return bool(lab[tuple(start)] == lab[tuple(goal)])


def brute_force_free(robot, obstacles, grid) -> np.ndarray:
    """Check every cell centre with a plain serial Pinocchio check of all pairs
    (:func:`brute_force_collides`)."""
    cells = np.indices(grid.shape).reshape(grid.ndim, -1).T
    return ~brute_force_collides(robot, obstacles, grid.centres(cells)).reshape(grid.shape)


def brute_force_collides(robot, obstacles, configs) -> np.ndarray:
    """Whether each configuration (rows, rad / m) collides, by a plain serial Pinocchio check.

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
    configs = np.atleast_2d(np.asarray(configs, dtype=float))
    q = robot.to_q(configs)
    hit = np.empty(len(configs), dtype=bool)
    for k in range(len(configs)):
        hit[k] = pin.computeCollisions(robot.model, data, gm, gdata, q[:, k], True)
    return hit


# -- random problems ------------------------------------------------------------------------------
def random_chain_problem(rng, n_links, wraps=None, obstacles=(2, 6)):
    """A random planar chain of ``n_links`` links and boxes and cylinders within its reach.

    Args:
        wraps: Per joint, whether it wraps around (``True``) or has random joint
            limits (``False``); default: a coin flip per joint.
        obstacles: The number of obstacles is drawn from ``range(*obstacles)``.
    """
    from nopath.model.robot_models import LinkSpec, planar_chain

    links = [LinkSpec(float(rng.uniform(0.5, 1.0)), float(rng.uniform(0.05, 0.15))) for _ in range(n_links)]
    bounds = {}
    for i in range(n_links):
        limited = rng.random() < 0.5 if wraps is None else not wraps[i]
        if limited:  # joint limits on about half the joints, wrap-around on the rest
            lo = float(rng.uniform(-3.0, -0.5))
            bounds[f"joint{i + 1}"] = (lo, float(rng.uniform(0.5, 3.0)))
    robot = planar_chain(links, bounds=bounds, self_collision=bool(rng.random() < 0.5))
    reach = sum(link.length for link in links)
    count = int(rng.integers(*obstacles))
    obstacles = [random_obstacle(rng, k, rng.uniform(0.3, reach)) for k in range(count)]
    return robot, obstacles


def random_obstacle(rng, k, r):
    """Obstacle ``k``: a random box or cylinder at distance ``r`` (m) from the origin, at a random angle."""
    from nopath import Obstacle

    a = rng.uniform(-np.pi, np.pi)
    pos = (float(r * np.cos(a)), float(r * np.sin(a)), 0.0)
    if rng.random() < 0.5:
        return Obstacle(f"b{k}", "box", position=pos, rpy=(0, 0, float(rng.uniform(0, 3))),
                        size=(float(rng.uniform(0.1, 0.5)), float(rng.uniform(0.1, 0.5)), 1.0))
    return Obstacle(f"c{k}", "cylinder", position=pos, radius=float(rng.uniform(0.05, 0.3)), length=1.0)


def chain_grid(robot, cells):
    """The grid of ``robot``'s active joints with ``cells`` cells each (their limits and wrap-around)."""
    from nopath import Grid

    j = robot.joints
    return Grid(tuple(x.name for x in j), tuple(x.lower for x in j), tuple(x.upper for x in j),
                tuple(cells), tuple(x.wraps for x in j))


def pick_ends(rng, grid, free):
    """Start and goal: random collision-free cell centres, and their cells."""
    cells = np.argwhere(free)
    s, g = cells[rng.choice(len(cells), 2, replace=len(cells) < 2)]
    return grid.centres(s[None])[0], grid.centres(g[None])[0], tuple(s), tuple(g)


def nondegenerate(rng, build, min_free=2, tries=100):
    """Draw ``build(rng) -> (robot, obstacles, grid)`` until at least ``min_free`` cells are
    free (brute force); returns ``(robot, obstacles, grid, free)``. The draws come from
    ``rng``, so a seed always gives the same problem, and a problem that has free cells
    at the first draw is the one that draw gives."""
    for _ in range(tries):
        robot, obstacles, grid = build(rng)
        free = brute_force_free(robot, obstacles, grid)
        if free.sum() >= min_free:
            return robot, obstacles, grid, free
    raise AssertionError(f"no problem with {min_free} free cells in {tries} draws")
