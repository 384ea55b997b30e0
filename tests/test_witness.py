"""The witness of a ``feasible`` verdict: repaired until collision-free every half cell
(nopath.proof.witness), checked against an independent serial Pinocchio check."""

import numpy as np
import pytest

from ground_truth import brute_force_collides, brute_force_free, chain_grid, pick_ends, random_chain_problem
from nopath import Detector, Options
from nopath.model.collision import LinkwiseChecker
from nopath.proof.segmentation import grid_path
from nopath.proof.witness import RepairLimits, witness_path
from nopath.verdict import Verdict

SEEDS = range(60)


def _problems():
    """2-joint random chains at 10 x 10 cells whose grid path of free cell centres (the
    witness before the repair) collides between two centres; ``(seed, problem)``."""
    out = []
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        robot, obstacles = random_chain_problem(rng, 2, obstacles=(3, 7))
        grid = chain_grid(robot, (10, 10))
        free = brute_force_free(robot, obstacles, grid)
        if free.sum() < 2:
            continue
        start, goal, sc, gc = pick_ends(rng, grid, free)
        cells = grid_path(free, grid.wraps, sc, gc)
        if len(cells) < 2:
            continue
        centre_path = np.vstack([start, grid.centres(cells[1:-1]), goal])
        if brute_force_collides(robot, obstacles, grid.densify(centre_path)).any():
            out.append((seed, (robot, obstacles, grid, free, start, goal, sc, gc)))
    return out


PROBLEMS = _problems()


def _assert_truly_verified(robot, obstacles, grid, path, start, goal):
    np.testing.assert_array_equal(path[0], start)
    np.testing.assert_array_equal(path[-1], goal)
    dense = grid.densify(path)
    assert not brute_force_collides(robot, obstacles, dense).any()
    # every point of the densified path lies in a free cell or the start's or goal's cell
    # neighbourhood: consecutive points at most half a cell apart
    step = np.abs(np.diff(dense, axis=0))
    step = np.where(np.asarray(grid.wraps), np.minimum(step, 2 * np.pi - step), step)
    assert np.all(step <= 0.5 * grid.step + 1e-9)


def test_the_constructed_cases_exist():
    # the grid path of free centres clips the C-obstacle between cells in several problems
    assert len(PROBLEMS) >= 5


@pytest.mark.parametrize("seed,problem", PROBLEMS, ids=[str(s) for s, _ in PROBLEMS])
def test_repair_finds_a_path_collision_free_every_half_cell(seed, problem):
    robot, obstacles, grid, free, start, goal, sc, gc = problem
    checker = LinkwiseChecker(robot, obstacles)
    w = witness_path(checker, grid, free.copy(), sc, gc, start, goal)
    assert w is not None and w.verified
    assert w.detours + w.replans > 0  # the centre path failed: the repair did something
    _assert_truly_verified(robot, obstacles, grid, w.path, start, goal)


def test_detours_alone_and_replans_alone_each_repair_some():
    detoured = replanned = 0
    for _, (robot, obstacles, grid, free, start, goal, sc, gc) in PROBLEMS:
        checker = LinkwiseChecker(robot, obstacles)
        only_detours = witness_path(checker, grid, free.copy(), sc, gc, start, goal,
                                    limits=RepairLimits(replans=0))
        only_replans = witness_path(checker, grid, free.copy(), sc, gc, start, goal,
                                    limits=RepairLimits(segment_checks=0))
        for w in (only_detours, only_replans):
            if w.verified:
                _assert_truly_verified(robot, obstacles, grid, w.path, start, goal)
        detoured += only_detours.verified and only_detours.replans == 0
        replanned += only_replans.verified and only_replans.detours == 0 and only_replans.replans > 0
    assert detoured >= 2 and replanned >= 2


def test_without_a_repair_budget_the_first_grid_path_is_returned_unverified():
    _, (robot, obstacles, grid, free, start, goal, sc, gc) = PROBLEMS[0]
    checker = LinkwiseChecker(robot, obstacles)
    w = witness_path(checker, grid, free.copy(), sc, gc, start, goal, limits=RepairLimits(total_checks=0))
    assert not w.verified
    cells = grid_path(free, grid.wraps, sc, gc)
    np.testing.assert_array_equal(w.path, np.vstack([start, grid.centres(cells[1:-1]), goal]))


@pytest.mark.parametrize("seed,problem", PROBLEMS[:4], ids=[str(s) for s, _ in PROBLEMS[:4]])
def test_detector_feasible_comes_with_a_verified_witness(seed, problem):
    robot, obstacles, grid, free, start, goal, sc, gc = problem
    det = Detector(LinkwiseChecker(robot, obstacles), grid, start, goal, Options(seed=seed))
    res = det.run()
    assert res.verdict == Verdict.FEASIBLE
    assert res.path_verified
    _assert_truly_verified(robot, obstacles, grid, res.path, start, goal)


def test_an_unrepairable_witness_keeps_the_feasible_verdict():
    # no repair budget: the verdict is the bitmap's, the witness is reported unverified
    _, (robot, obstacles, grid, free, start, goal, sc, gc) = PROBLEMS[0]
    det = Detector(LinkwiseChecker(robot, obstacles), grid, start, goal, Options())
    det.witness_limits = RepairLimits(total_checks=0)
    res = det.run()
    assert res.verdict == Verdict.FEASIBLE and not res.path_verified and res.path is not None


def test_repair_limits_refuse_bad_values():
    with pytest.raises(ValueError, match="refinements"):
        RepairLimits(refinements=(1,))
    with pytest.raises(ValueError, match="margin"):
        RepairLimits(margin=-1.0)
    with pytest.raises(ValueError, match="replans"):
        RepairLimits(replans=-1)


def test_no_witness_is_searched_past_the_deadline_and_none_beyond_it():
    """A witness must not overrun the proof's budget (issue 13: s6_feasible's grid-path search
    over 36^5 cells took seconds after the deadline): past it no search starts, and a search
    whose time is up gives no path, while the verdict stays feasible."""
    import time

    _, (robot, obstacles, grid, free, start, goal, sc, gc) = PROBLEMS[0]
    checker = LinkwiseChecker(robot, obstacles)
    late = witness_path(checker, grid, free.copy(), sc, gc, start, goal, deadline=time.perf_counter() - 1.0)
    assert late is not None and late.timed_out and late.path.shape == (0, grid.ndim) and not late.verified
    in_time = witness_path(checker, grid, free.copy(), sc, gc, start, goal, deadline=time.perf_counter() + 60.0)
    assert in_time is not None and not in_time.timed_out and in_time.verified

    det = Detector(checker, grid, start, goal, Options())
    res = det.run()
    assert res.verdict == Verdict.FEASIBLE and res.path_verified
    res.path, res.path_verified = None, False
    det.witness(res, should_stop=lambda: False, deadline=time.perf_counter() - 1.0)
    assert res.path is None and not res.path_verified and "time budget" in det.witness_note
