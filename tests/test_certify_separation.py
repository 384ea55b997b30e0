"""nopath.certify.separation: a certified infeasible verdict is never wrong in the continuous
C-space. Truth for planar capsule chains among disks comes from a fine grid whose cells are kept
whenever they *might* hold a free configuration (closed-form clearance at the centre plus the
chain's Lipschitz bound): start and goal separated even there means no continuous path."""

import numpy as np
import pytest

from certify_truth import CapsuleWorld, random_world
from ground_truth import bfs_labels
from nopath.certify.distance import PairDistances
from nopath.certify.separation import certify_separation, dilate
from nopath.cspace.grid import Grid
from nopath.proof.detector import Detector, Options


def _grid(robot, cells):
    j = robot.joints
    return Grid(tuple(x.name for x in j), tuple(x.lower for x in j), tuple(x.upper for x in j),
                (cells,) * len(j), tuple(x.wraps for x in j))


def _truly_separated(world, grid_shape_cells, start, goal):
    """Start and goal separated on a fine grid that keeps every cell that might be free."""
    robot = world.robot()
    grid = _grid(robot, grid_shape_cells)
    idx = np.indices(grid.shape).reshape(grid.ndim, -1).T
    centres = grid.centres(idx)
    # any point of link i moves at most |dq| * (lengths up to link i + radius) per joint
    lever = sum(world.lengths) + max(world.radii)
    slack = lever * np.abs(np.asarray(grid.step)).sum() / 2
    maybe_free = (world.clearance(centres) + slack > 0).reshape(grid.shape)
    s, g = grid.cell_of(start), grid.cell_of(goal)
    maybe_free[s] = maybe_free[g] = True
    lab = bfs_labels(maybe_free, grid.wraps)
    return lab[s] != lab[g]


def _problem(rng, limits):
    for _ in range(200):
        world = random_world(rng, 2, limits=limits, disks=4)
        robot = world.robot()
        lo = np.array([j.lower for j in robot.joints])
        hi = np.array([j.upper for j in robot.joints])
        ends = rng.uniform(lo, hi, (2, 2))
        if world.clearance(ends).min() > 0.02:
            return world, ends[0], ends[1]
    raise AssertionError("no collision-free ends drawn")


@pytest.mark.parametrize("limits", [False, True])
def test_certified_infeasible_is_never_wrong(limits):
    rng = np.random.default_rng(21 if limits else 12)
    certified = 0
    for _ in range(25):
        world, start, goal = _problem(rng, limits)
        robot, obstacles = world.robot(), world.obstacles()
        grid = _grid(robot, 36)
        det = Detector(robot_checker(robot, obstacles), grid, start, goal, Options(seed=0))
        res = det.run()
        if res.verdict != "infeasible":
            continue
        cert = certify_separation(PairDistances(robot, obstacles), grid, det.bitmap.state,
                                  grid.cell_of(start), grid.cell_of(goal), max_depth=3)
        if cert.certified:
            certified += 1
            assert _truly_separated(world, 360, start, goal), "certified infeasible, but a path may exist"
    assert certified >= 3  # not vacuous


def robot_checker(robot, obstacles):
    from nopath.model.collision import LinkwiseChecker
    return LinkwiseChecker(robot, obstacles, 1)


@pytest.mark.parametrize("cells", [6, 12, 36])
def test_a_wrong_bitmap_is_never_certified(cells):
    """A bitmap that claims every cell blocked (as a too-coarse grid might claim a narrow gap)
    cannot be certified when a path exists: the flood finds the free cells."""
    world = CapsuleWorld((1.0, 0.6), (0.02, 0.02), ((-1.2, 0.0, 0.15), (0.0, 1.3, 0.1)))
    robot, obstacles = world.robot(), world.obstacles()
    start, goal = np.array([0.6, 0.3]), np.array([-0.6, -0.3])
    path = np.linspace(start, goal, 200)
    assert world.clearance(path).min() > 0  # a straight path exists
    grid = _grid(robot, cells)
    state = np.full(grid.shape, 2, dtype=np.uint8)  # every cell BLOCKED
    cert = certify_separation(PairDistances(robot, obstacles), grid, state, grid.cell_of(start),
                              grid.cell_of(goal), max_depth=2)
    assert not cert.certified


def test_dilate_wraps_and_stops_at_limits():
    m = np.zeros((5, 4), dtype=bool)
    m[0, 0] = True
    d = dilate(m, (True, False))
    assert d[4, 0] and d[4, 1] and d[1, 1] and not d[0, 3] and not d[2, 0]
    assert d.sum() == 6


def test_a_certified_clearance_verdict_is_never_wrong():
    """With --clearance EPS, a certified separation means no path keeps EPS from every disk:
    on a fine grid, the cells that might keep EPS (closed-form clearance plus slack) stay apart."""
    rng = np.random.default_rng(31)
    eps, certified = 0.05, 0
    for _ in range(25):
        world, start, goal = _problem(rng, False)
        robot, obstacles = world.robot(), world.obstacles()
        grid = _grid(robot, 36)
        det = Detector(robot_checker(robot, obstacles), grid, start, goal, Options(seed=0))
        if det.run().verdict != "infeasible":
            continue
        cert = certify_separation(PairDistances(robot, obstacles), grid, det.bitmap.state,
                                  grid.cell_of(start), grid.cell_of(goal), clearance=eps, max_depth=2)
        if not cert.certified:
            continue
        certified += 1
        fine = _grid(robot, 360)
        centres = fine.centres(np.indices(fine.shape).reshape(2, -1).T)
        slack = (sum(world.lengths) + max(world.radii)) * np.abs(np.asarray(fine.step)).sum() / 2
        keeps = (world.clearance(centres) + slack >= eps).reshape(fine.shape)
        s, g = fine.cell_of(start), fine.cell_of(goal)
        keeps[s] = keeps[g] = True
        lab = bfs_labels(keeps, fine.wraps)
        assert lab[s] != lab[g], "certified: no path keeps EPS, but one may"
    assert certified >= 1  # not vacuous
