"""nopath.certify.refine: the adaptive 2^k-tree flood never claims a separation that a
continuous path crosses, proves separations that need cells of several sizes, and its walls
are blocked at every configuration of the cell (closed-form capsule-disk clearances)."""

import numpy as np
import pytest

from certify_truth import CapsuleWorld, random_world
from nopath.certify.distance import PairDistances
from nopath.certify.refine import Measure, adaptive_flood
from nopath.certify.separation import certify_separation
from nopath.cspace.grid import Grid
from nopath.proof.segmentation import component_labels
from nopath.verify.cells import joined


def _grid(robot, cells):
    j = robot.joints
    return Grid(tuple(x.name for x in j), tuple(x.lower for x in j), tuple(x.upper for x in j),
                (cells,) * len(j), tuple(x.wraps for x in j))


def _short(a, b, wraps):
    d = b - a
    d[wraps] = (d[wraps] + np.pi) % (2 * np.pi) - np.pi
    return d


def _feasible(rng, limits):
    """A random two-link world whose straight start-goal motion keeps a known clearance (m)."""
    for _ in range(500):
        world = random_world(rng, 2, limits=limits, disks=4)
        robot = world.robot()
        lo = np.array([j.lower for j in robot.joints])
        hi = np.array([j.upper for j in robot.joints])
        wraps = np.array([j.wraps for j in robot.joints])
        a, b = rng.uniform(lo, hi, (2, 2))
        path = a + np.linspace(0, 1, 2000)[:, None] * _short(a, b, wraps)[None]
        path[:, wraps] = (path[:, wraps] + np.pi) % (2 * np.pi) - np.pi
        step = np.abs(np.diff(path, axis=0)).max(axis=0)
        slack = (sum(world.lengths) + max(world.radii)) * step.sum()  # between two samples
        keep = world.clearance(path).min() - slack
        if keep > 0.01 and np.all((path >= lo) & (path <= hi)):
            return world, a, b, keep
    raise AssertionError("no feasible problem drawn")


@pytest.mark.parametrize("limits", [False, True], ids=["wrap-around", "joint limits"])
@pytest.mark.parametrize("cells", [8, 24])
def test_a_continuous_path_is_never_separated(limits, cells):
    """Every cell claimed blocked by the bitmap (its worst lie): the adaptive flood must find
    the path's cells at some depth, and a clearance it proves instead must exceed the path's."""
    rng = np.random.default_rng(7 + cells + limits)
    for _ in range(6):
        world, start, goal, keep = _feasible(rng, limits)
        robot, obstacles = world.robot(), world.obstacles()
        grid = _grid(robot, cells)
        state = np.full(grid.shape, 2, dtype=np.uint8)
        cert = certify_separation(PairDistances(robot, obstacles), grid, state, grid.cell_of(start),
                                  grid.cell_of(goal), max_depth=4)
        assert not cert.certified, "certified infeasible, but the straight motion is collision-free"
        if cert.proved_clearance_m is not None:
            assert cert.proved_clearance_m > keep, "proved no path keeps EPS, but one keeps more"


def _ring(cells):
    """Two capsule links among a ring of disks: the outstretched arm cannot pass the ring, so a
    band around q2 = 0 separates q2 = 1.5 from q2 = -1.5 (joint 2 limited to +-2.5 rad)."""
    disks = tuple((1.35 * np.cos(i * np.pi / 12), 1.35 * np.sin(i * np.pi / 12), 0.2) for i in range(24))
    world = CapsuleWorld((0.6, 0.8), (0.04, 0.04), disks, bounds={"joint2": (-2.5, 2.5)})
    robot = world.robot()
    grid = _grid(robot, cells)
    idx = np.indices(grid.shape).reshape(2, -1).T
    state = np.where(world.clearance(grid.centres(idx)) > 0, 1, 2).astype(np.uint8).reshape(grid.shape)
    return world, grid, state, np.array([0.0, 1.5]), np.array([0.0, -1.5])


def test_a_coarse_bitmap_is_proved_with_cells_of_several_depths():
    """At 12 cells per joint the band's bitmap cells are too wide to be blocked everywhere: the
    proof needs cells split twice (next to whole bitmap cells of the region), and the
    verifier's independent search agrees that they separate."""
    world, grid, state, start, goal = _ring(12)
    robot, obstacles = world.robot(), world.obstacles()
    cert = certify_separation(PairDistances(robot, obstacles), grid, state, grid.cell_of(start),
                              grid.cell_of(goal), max_depth=5, fallback=False)
    assert cert.certified, cert.reason
    assert cert.depths.max() >= 2, cert.depths
    claims = {(int(d), tuple(int(i) for i in c)) for d, c in zip(cert.depths, cert.blocked)}
    lower, step = np.asarray(grid.lower), np.asarray(grid.step)
    assert joined(grid.shape, list(grid.wraps), claims, (start - lower) / step, (goal - lower) / step) is None
    # each wall is blocked everywhere: its corners and centre collide (closed form)
    for (d, c) in list(claims)[::7]:
        w = step * 2.0 ** -d
        lo = lower + np.asarray(c) * w
        corners = lo + np.array([[0, 0], [0, 1], [1, 0], [1, 1], [0.5, 0.5]]) * w
        assert np.all(world.clearance(corners) <= 0), (d, c)
    # and without the walls over one column of bitmap cells it is no proof
    kept = {(d, c) for d, c in claims if c[0] >> d != 3}
    assert len(kept) < len(claims)
    assert joined(grid.shape, list(grid.wraps), kept, (start - lower) / step, (goal - lower) / step) is not None


@pytest.mark.parametrize("max_depth", [0, 1])
def test_shallower_cells_cannot_prove_the_coarse_ring(max_depth):
    """The same problem refined less: mixed cells leak, so the proof did need depth 2."""
    world, grid, state, start, goal = _ring(12)
    cert = certify_separation(PairDistances(world.robot(), world.obstacles()), grid, state, grid.cell_of(start),
                              grid.cell_of(goal), max_depth=max_depth, fallback=False)
    assert not cert.certified


@pytest.mark.parametrize("depth", [0, 1, 2, 3])
def test_a_cell_with_a_free_configuration_is_never_a_wall(depth):
    """One link (length 1 m, radius 1 cm) and a disk beside its tip: the tip's ball reaches
    0.95 M into the disk at the cell's centre (M: the pair's motion bound), and the cell's lower
    corner is free. The cell must not be a wall; one 1.5 M deep must be (scaling M by 0.9 would
    make the first a wall: this is the mutation test of the adaptive measure)."""
    length, radius, rho = 1.0, 0.01, 0.2
    step = 2 * np.pi / 36
    w = step * 2.0 ** -depth
    m = (length + radius) * w / 2
    lower = -np.pi
    i = int((0.3 - lower) // w)  # the cell holding q = 0.3 rad
    centre = lower + (i + 0.5) * w
    tip, tangent = length * np.array([np.cos(centre), np.sin(centre)]), np.array([-np.sin(centre), np.cos(centre)])
    for reach, wall in ((0.95, False), (1.5, True)):
        x, y = tip + (radius + rho - reach * m) * tangent  # the tip ball reaches reach * M into this disk
        world = CapsuleWorld((length,), (radius,), ((x, y, rho),))
        robot = world.robot()
        grid = _grid(robot, 36)
        assert grid.lower[0] == lower
        measure = Measure(PairDistances(robot, world.obstacles()), grid, 1, 3)
        corner_free = world.clearance(np.array([[centre - w / 2]]))[0] > 0
        cls = measure.classify([(depth, (i,))], 0.0)[0]
        assert (cls == 2) == wall, (reach, cls)
        if not wall:
            assert corner_free  # so a wall here would be a wrong claim


def test_the_flood_meets_cells_of_different_sizes_across_wrap_around():
    """A 1-D wrapping level of 4 bitmap cells, all blocked but the start's and the goal's: with
    every met cell mixed, the flood must get round either way, at any depth limit."""

    class _AllMixed(Measure):
        def __init__(self):
            self.max_depth, self.classified = 3, 0

        def classify(self, nodes, clearance):
            return [1 if d < 3 else 0 for d, _ in nodes]  # split down to the limit, then passable

    blocked = np.array([False, True, False, True])
    labels, _ = component_labels(~blocked, (True,))
    for limit in range(4):
        flood = adaptive_flood(_AllMixed(), {}, blocked, labels, (0,), (2,), (True,), limit, 0.0, None)
        assert flood.outcome == "joined", (limit, flood)


def test_the_clearance_proved_instead_is_never_wrong():
    """Refinement capped at depth 0: the ring's separation is out of reach, so a clearance is
    proved instead. On a fine grid, the cells that might keep that clearance (closed-form
    clearance at the centre plus the chain's slack) must not join start and goal; and the
    verdict carries it as its clearance bound."""
    from ground_truth import bfs_labels
    from nopath.certify.verdict import Certification

    world, grid, state, start, goal = _ring(12)
    robot = world.robot()
    cert = certify_separation(PairDistances(robot, world.obstacles()), grid, state, grid.cell_of(start),
                              grid.cell_of(goal), max_depth=0)
    assert not cert.certified and cert.proved_clearance_m is not None, cert.reason
    assert f"no path keeps {cert.proved_clearance_m:.3g} m" in cert.reason
    eps = cert.proved_clearance_m
    fine = _grid(robot, 360)
    centres = fine.centres(np.indices(fine.shape).reshape(2, -1).T)
    slack = (sum(world.lengths) + max(world.radii)) * np.abs(np.asarray(fine.step)).sum() / 2
    keeps = (world.clearance(centres) + slack >= eps).reshape(fine.shape)
    s, g = fine.cell_of(start), fine.cell_of(goal)
    keeps[s] = keeps[g] = True
    lab = bfs_labels(keeps, fine.wraps)
    assert lab[s] != lab[g], "proved that no path keeps EPS, but one may"

    class _Result:
        pass

    res = _Result()
    Certification(False, cert.reason, proved_clearance_m=eps).apply(res)
    assert res.certified is False and res.clearance_bound_m == eps
