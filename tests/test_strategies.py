"""The strategies of Algorithm 1 (nopath.proof.strategies) against exhaustive ground truth.

Every strategy, and the default one with each of its shortcuts switched off through
:class:`~nopath.proof.detector.DefaultTuning`, runs on random planar chains whose
grids mix wrap-around joints and joints with limits; brute force over every cell
(tests/ground_truth.py) gives the true verdict.
"""

import numpy as np
import pytest

from ground_truth import bfs_labels, brute_force_free, chain_grid, connected, nondegenerate, pick_ends, random_chain_problem
from nopath import Detector, OptionsError, Options
from nopath.cspace.bitmap import BLOCKED, FREE
from nopath.model.collision import LinkwiseChecker
from nopath.proof.detector import STRATEGIES, DefaultTuning
from nopath.proof.strategies import DefaultStrategy, PaperStrategy, Strategy, strategy_class

#: name -> (strategy, tuning): the default strategy as shipped, its loop alone (no
#: prefix sweep, no complete check), and its big-grid schedule on small grids.
VARIANTS = {
    "paper": ("paper", DefaultTuning()),
    "default": ("default", DefaultTuning()),
    "default-loop": ("default", DefaultTuning(prefix_sweep_cells=0, complete_cells=0)),
    "default-schedule": ("default", DefaultTuning(prefix_sweep_cells=0, complete_cells=0, steady_iterations=0,
                                                  schedule_cells=0, full_segment_cells=0, max_sheet_lines=0)),
}
#: Wrap-around per joint (2- and 3-joint chains): every grid mixes both kinds of joints.
WRAPS = [(True, False), (False, True, False), (False, True), (True, False, True)]
CELLS = {2: [14, 12], 3: [9, 8, 7]}


def _problem(seed):
    """A random chain (4-8 obstacles, so that some grids have several free components)."""
    wraps = WRAPS[seed % len(WRAPS)]

    def build(rng):
        robot, obstacles = random_chain_problem(rng, len(wraps), wraps=wraps, obstacles=(4, 9))
        return robot, obstacles, chain_grid(robot, CELLS[len(wraps)])

    rng = np.random.default_rng(700 + seed)
    robot, obstacles, grid, free = nondegenerate(rng, build)
    assert grid.wraps == wraps
    return rng, robot, obstacles, grid, free


def _ends(rng, grid, free):
    """Two (start, goal, start cell, goal cell) pairs: the first in different free
    components when the grid has more than one, the second random."""
    labels = bfs_labels(free, grid.wraps)
    cells = np.argwhere(free)
    s = cells[rng.integers(len(cells))]
    other = cells[labels[tuple(cells.T)] != labels[tuple(s)]]
    g = other[rng.integers(len(other))] if len(other) else cells[rng.integers(len(cells))]
    centre = lambda c: grid.centres(c[None])[0]  # noqa: E731
    return [(centre(s), centre(g), tuple(s), tuple(g)), pick_ends(rng, grid, free)]


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_strategy_matches_brute_force_with_wrap_around_and_joint_limits(variant, seed):
    strategy, tuning = VARIANTS[variant]
    rng, robot, obstacles, grid, free = _problem(seed)
    checker = LinkwiseChecker(robot, obstacles)
    for start, goal, sc, gc in _ends(rng, grid, free):
        truth = connected(free, grid.wraps, sc, gc)
        det = Detector(checker, grid, start, goal, Options(seed=seed, strategy=strategy, ns=6, d=3, tuning=tuning))
        res = det.run()
        assert res.verdict == ("feasible" if truth else "infeasible"), (variant, seed, sc, gc, res.reason)
        state = det.bitmap.state
        assert not np.any((state == BLOCKED) & free), "a free cell was blocked"
        assert not np.any((state == FREE) & ~free), "a colliding cell was marked free"
        assert res.blocked_cells == np.count_nonzero(state == BLOCKED)
        if truth:
            assert np.allclose(res.path[0], start) and np.allclose(res.path[-1], goal)


def test_both_verdicts_occur_among_the_strategy_problems():
    seen = set()
    for seed in range(8):
        rng, robot, obstacles, grid, free = _problem(seed)
        for _, _, sc, gc in _ends(rng, grid, free):
            seen.add(connected(free, grid.wraps, sc, gc))
    assert seen == {True, False}


# -- what each strategy does ----------------------------------------------------------------------
def _one(seed=1, **options):
    rng, robot, obstacles, grid, free = _problem(seed)
    start, goal, _, _ = pick_ends(rng, grid, free)
    return Detector(LinkwiseChecker(robot, obstacles), grid, start, goal, Options(seed=seed, **options)), free


def test_options_select_the_strategy_class():
    assert set(STRATEGIES) == {"default", "paper"}
    assert strategy_class("paper") is PaperStrategy and strategy_class("default") is DefaultStrategy
    for name, cls in (("paper", PaperStrategy), ("default", DefaultStrategy)):
        assert issubclass(cls, Strategy) and cls.name == name and STRATEGIES[name] == cls.description
        det, _ = _one(strategy=name)
        assert type(det.strategy) is cls
    with pytest.raises(OptionsError) as err:
        Options(strategy="fast")
    assert err.value.field == "strategy" and "default, paper" in str(err.value)
    with pytest.raises(OptionsError):
        strategy_class("fast")


def test_paper_strategy_segments_the_full_bitmap_every_iteration():
    det, _ = _one(strategy="paper", ns=3, d=1)
    calls = []
    det.connected = lambda full=True: calls.append(full) or PaperStrategy.connected(det.strategy, full)
    seen = []
    res = det.run(progress=seen.append)
    assert res.iterations == len(seen) == len(calls) > 0 and all(calls)
    assert det.strategy.random_samples() == 3


def test_default_strategy_checks_a_small_grid_in_full():
    det, free = _one()
    res = det.run()
    assert det.strategy.separated_at is None and res.iterations >= 1  # not decided by the sweep
    # every cell's centre is known: the bitmap is brute force's
    assert det.bitmap.unknown == 0 and np.array_equal(det.bitmap.state == BLOCKED, ~free)
    # each cell is checked at most once, plus the prefix sweep's cells and the two ends
    sweep = sum(int(np.prod(det.grid.shape[:k])) for k in range(1, det.grid.ndim))
    assert res.collision_checks <= free.size + sweep + 2


def test_default_tuning_reaches_the_loop_and_draws_a_share_of_ns():
    det, _ = _one(ns=8, tuning=DefaultTuning(complete_cells=0, random_share=0.5))
    assert det.strategy.random_samples() == 4
    res = det.run()
    assert res.iterations >= 1
    loop_only, _ = _one(ns=8, tuning=DefaultTuning(complete_cells=0, prefix_sweep_cells=0, random_share=0.01))
    assert loop_only.strategy.random_samples() == 1


def test_default_tuning_defaults_and_validation():
    t = DefaultTuning()
    assert (t.steady_iterations, t.budget_growth, t.schedule_cells, t.full_segment_cells, t.max_sheet_lines,
            t.max_budget, t.prefix_sweep_cells, t.random_share, t.complete_cells, t.share_exponent) == (
        5, 1.5, 1 << 22, 64_000_000, 4_000_000, 1 << 20, 8192, 0.25, 1 << 15, 2.0)
    assert Options().tuning == t
    for field, value in (("complete_cells", -1), ("complete_cells", 1.5), ("prefix_sweep_cells", True),
                         ("max_budget", 0), ("random_share", 0.0), ("random_share", 1.5), ("budget_growth", 0.5),
                         ("share_exponent", -1.0), ("share_exponent", float("nan")), ("schedule_cells", "big")):
        with pytest.raises(OptionsError) as err:
            DefaultTuning(**{field: value})
        assert err.value.field == f"tuning.{field}" and err.value.value is value
    with pytest.raises(OptionsError) as err:
        Options(tuning={"complete_cells": 0})
    assert err.value.field == "tuning"


def test_run_timeout_replaces_the_options_budget():
    det, _ = _one(strategy="paper")
    res = det.run(timeout=1e-9)
    assert res.verdict == "unknown" and "1e-09 s" in res.reason
    with pytest.raises(OptionsError) as err:
        det.run(timeout=0.0)
    assert err.value.field == "timeout"


def test_a_separating_first_joints_bitmap_is_reported_by_the_default_strategy():
    """The prefix sweep on a two-link torus blocked by two posts around link 1 decides
    before the loop (``separated_at == 1``); brute force agrees."""
    from nopath import Obstacle
    from nopath.model.robot_models import LinkSpec, planar_chain

    robot = planar_chain([LinkSpec(1.0, 0.1), LinkSpec(0.8, 0.1)])
    posts = [Obstacle("up", "box", position=(0.0, 0.55, 0.0), size=(0.2, 0.2, 1.0)),
             Obstacle("down", "box", position=(0.0, -0.55, 0.0), size=(0.2, 0.2, 1.0))]
    grid = chain_grid(robot, [24, 24])
    start, goal = np.array([0.0, 0.3]), np.array([3.1, -0.4])
    free = brute_force_free(robot, posts, grid)
    sc, gc = grid.cell_of(start), grid.cell_of(goal)
    free[sc] = free[gc] = True
    assert not connected(free, grid.wraps, sc, gc)
    det = Detector(LinkwiseChecker(robot, posts), grid, start, goal, Options())
    res = det.run()
    assert res.verdict == "infeasible" and res.iterations == 0 and det.strategy.separated_at == 1
    assert res.collision_checks <= 24 + 2


def test_the_former_detector_constants_are_refused_with_a_pointer_to_the_tuning():
    det, _ = _one()
    with pytest.raises(AttributeError, match=r"DefaultTuning\(prefix_sweep_cells=\.\.\.\)"):
        det.PREFIX_SWEEP_CELLS = 0
    assert not hasattr(Detector, "COMPLETE_CELLS")


@pytest.mark.parametrize("expected_s", [1e3, 0.3])
def test_no_full_segmentation_starts_after_the_deadline_when_it_would_overrun(monkeypatch, expected_s):
    """A full segmentation expected to take long is not started once the budget is spent, nor
    the one reserved for the budget's end when it could not end by then: the run answers
    unknown instead of overrunning (issue 13: s6_feasible overran by 1.3 s, then by 0.5 s with
    its first segmentation, whose time had not been measured yet). One that fits runs before
    the deadline."""
    import time

    from nopath.model.scene import load_scene
    from nopath.model.scenes import bundled_scene

    scene = load_scene(bundled_scene("wall4"))
    tuning = DefaultTuning(schedule_cells=0, complete_cells=0, prefix_sweep_cells=0)
    grid = scene.grid(72)  # wall4 needs seconds at 72 cells per joint: the budget runs out
    det = Detector(scene.checker(1), grid, scene.start, scene.goal, Options(timeout=1.0, tuning=tuning))
    monkeypatch.setattr(DefaultStrategy, "_full_segment_s", lambda self: expected_s)
    starts: list[float] = []
    original = det.strategy._segmenter.connected_state

    def timed(*args):
        starts.append(time.perf_counter())
        return original(*args)

    det.strategy._segmenter.connected_state = timed
    from nopath.proof import detector as detector_module
    from nopath.proof.strategies.base import RunState

    runs: list[RunState] = []

    class Recorded(RunState):  # the run's own deadline (its clock starts inside run())
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            runs.append(self)

    monkeypatch.setattr(detector_module, "RunState", Recorded)
    res = det.run()
    assert res.verdict == "unknown" and len(runs) == 1
    if expected_s > 1.0:  # longer than the whole budget
        assert not starts
    else:
        assert starts, "the segmentation reserved for the end of the budget did not run"
        assert max(starts) <= runs[0].deadline - expected_s + 0.2  # it could end by the deadline (+ END_SEGMENT_S)
