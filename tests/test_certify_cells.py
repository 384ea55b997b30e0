"""nopath.certify.cells and .distance against closed-form geometry: planar capsule chains among
disks, with wrap-around and with joint limits, at coarse and fine grids. A certified-free cell
must have no colliding configuration, a certified-blocked one no free configuration."""

import itertools

import numpy as np
import pytest

from certify_truth import random_world
from nopath.certify.cells import CERT_BLOCKED, CERT_FREE, MIXED, classify
from nopath.certify.distance import DISTANCE_TOL, PairDistances
from nopath.cspace.grid import Grid


def _grid(robot, cells):
    j = robot.joints
    return Grid(tuple(x.name for x in j), tuple(x.lower for x in j), tuple(x.upper for x in j),
                (cells,) * len(j), tuple(x.wraps for x in j))


def _samples(rng, centres, widths, extra=24):
    """Corners of each cell plus random points in it: ``(cells, samples, n)``."""
    n = centres.shape[1]
    corners = np.array(list(itertools.product((-0.5, 0.5), repeat=n)))
    inside = rng.uniform(-0.5, 0.5, (extra, n))
    offsets = np.concatenate([corners, inside]) * widths
    return centres[:, None, :] + offsets[None]


def _all_cells(world, cells, rng, **kw):
    robot = world.robot()
    dist = PairDistances(robot, world.obstacles())
    grid = _grid(robot, cells)
    centres = grid.centres(np.indices(grid.shape).reshape(grid.ndim, -1).T)
    classes = classify(dist, centres, grid.step, **kw)
    clear = world.clearance(_samples(rng, centres, grid.step).reshape(-1, grid.ndim)).reshape(len(centres), -1)
    return classes, clear


@pytest.mark.parametrize("links,limits,self_collision,cells", [
    (2, False, False, 6), (2, False, False, 12), (2, True, False, 24), (3, False, True, 10), (3, True, True, 16),
    (3, False, False, 20), (2, True, False, 48),
])
def test_classes_agree_with_closed_form(links, limits, self_collision, cells):
    rng = np.random.default_rng(links * 100 + cells)
    for _ in range(3):
        world = random_world(rng, links, limits=limits, self_collision=self_collision)
        classes, clear = _all_cells(world, cells, rng)
        assert np.all(clear[classes == CERT_FREE] > 0), "a certified-free cell has a colliding configuration"
        assert np.all(clear[classes == CERT_BLOCKED] < 0), "a certified-blocked cell has a free configuration"


@pytest.mark.parametrize("links,cells,most_mixed", [(2, 72, 0.2), (3, 24, 0.6)])
def test_fine_cells_are_mostly_decided(links, cells, most_mixed):
    """Not vacuous: at fine grids most cells are certified one way or the other (and on the
    2-link arm at 5 degrees some are certified blocked)."""
    rng = np.random.default_rng(links)
    world = random_world(rng, links, limits=False)
    classes, _ = _all_cells(world, cells, rng)
    counts = np.bincount(classes, minlength=3)
    assert counts[CERT_FREE] > 0 and (links > 2 or counts[CERT_BLOCKED] > 0)
    assert counts[MIXED] < most_mixed * counts.sum(), counts


def test_clearance_matches_closed_form():
    rng = np.random.default_rng(5)
    world = random_world(rng, 3, limits=False, self_collision=True)
    dist = PairDistances(world.robot(), world.obstacles())
    q = rng.uniform(-np.pi, np.pi, (50, 3))
    ours = dist.clearance(q).min(axis=1)
    truth = world.clearance(q)
    separate = truth > 1e-3
    assert np.allclose(ours[separate], truth[separate], atol=2 * DISTANCE_TOL)
    assert np.all(ours[~separate] <= 1e-3 + DISTANCE_TOL)


def test_clearance_verdict_blocks_cells_that_cannot_keep_eps():
    rng = np.random.default_rng(7)
    world = random_world(rng, 2, limits=False)
    dist = PairDistances(world.robot(), world.obstacles())
    grid = _grid(world.robot(), 72)
    idx = np.indices(grid.shape).reshape(2, -1).T
    centres = grid.centres(idx)
    eps = 0.05
    plain, with_eps = classify(dist, centres, grid.step), classify(dist, centres, grid.step, clearance=eps)
    assert (with_eps == CERT_BLOCKED).sum() > (plain == CERT_BLOCKED).sum()
    clear = world.clearance(_samples(rng, centres, grid.step).reshape(-1, 2)).reshape(len(centres), -1)
    assert np.all(clear[with_eps == CERT_BLOCKED] < eps)
    assert np.all(clear[with_eps == CERT_FREE] > eps)


def test_a_scaled_down_bound_is_caught():
    """Mutation: scale every motion bound by 0.9 and a cell is certified free though a corner
    collides. A stretched 2-link chain at the cell centre, a disk just above the tip: turning both
    joints by half a cell lifts the tip by nearly the full bound."""
    from certify_truth import CapsuleWorld

    h = np.radians(2.0)
    probe = CapsuleWorld((0.5, 0.5), (0.01, 0.01), ())
    dist = PairDistances(probe.robot(), ())
    bound = float(dist.bounds.cell((h, h))[1])
    rho = 0.1
    # disk centre above the tip's end: clearance at the centre is 0.95 of the true bound
    world = CapsuleWorld((0.5, 0.5), (0.01, 0.01), ((1.0, 0.01 + rho + 0.95 * bound, rho),))
    dist = PairDistances(world.robot(), world.obstacles())
    centre, corner = np.zeros((1, 2)), np.array([[h / 2, h / 2]])
    assert world.clearance(corner)[0] < 0  # the cell's corner collides
    assert classify(dist, centre, (h, h))[0] != CERT_FREE  # so the true bound does not certify it
    object.__setattr__(dist.bounds, "lever", dist.bounds.lever * 0.9)
    assert classify(dist, centre, (h, h))[0] == CERT_FREE  # the mutated bound would: the test above catches it
