"""The one entry point of a proof: :func:`prove` (a scene) and :func:`prove_problem`
(a robot, obstacles, grid, start and goal).

Every caller (the CLI, the OMPL planner, the detector worker of the race and the
oracle, the harness) goes through :func:`prove_problem`, so the rules live here
once:

* **the ladder rule**: robots with more than :data:`LADDER_ABOVE` active joints are
  proved with the quotient ladder (:mod:`nopath.quotient`, paper Section "Scaling to
  Higher Dimensions"), the others with Algorithm 1 on the full grid
  (:class:`~nopath.proof.detector.Detector`); :func:`uses_ladder` decides;
* **the start/goal checks**: both within limits and collision-free
  (:func:`~nopath.proof.ends.check_ends`), before any bitmap is allocated;
* **memory** (:func:`check_memory`): a bitmap that cannot be allocated at all (the full
  grid, or with the ladder its first level that can block a cell) is refused with
  :class:`~nopath.exceptions.GridTooLargeError` before any collision checker is built;
  a later ladder level that does not fit ends the ladder with ``unknown``;
* **the budget**: ``options.timeout`` (s) bounds the whole proof from the call on:
  the detector's set-up (the start/goal checks, the bitmap, the strategy's structures)
  is taken out of what :meth:`~nopath.proof.detector.Detector.run` gets, and every
  ladder level is included. A collision checker passed in was built before the
  budget started (``nopath check`` builds it during start-up).

The ladder rule and the memory check are defined in :mod:`nopath.levels` and re-exported
here: the race's parent process asks them before it hands the proof to its worker process,
without importing the detector that this module brings.
"""

from __future__ import annotations

import time
from typing import Callable, Sequence

import numpy as np

from nopath.certify.verdict import certify_verdict
from nopath.cspace.grid import Grid
from nopath.levels import LADDER_ABOVE, check_memory, uses_ladder
from nopath.model.obstacles import Obstacle
from nopath.model.robot import Robot
from nopath.model.scene import Scene
from nopath.model.collision import LinkwiseChecker
from nopath.proof.detector import Detector, Options
from nopath.quotient import LadderOptions, LevelReport, ladder_problem, sub_grid
from nopath.verdict import Result, Verdict

__all__ = ["LADDER_ABOVE", "check_memory", "prove", "prove_problem", "uses_ladder"]

def prove_problem(robot: Robot, obstacles: Sequence[Obstacle], grid: Grid, start: np.ndarray, goal: np.ndarray,
                  options: Options = Options(), *, ladder: bool | None = None, max_k: int | None = None,
                  checker: LinkwiseChecker | None = None, state: np.ndarray | None = None,
                  states: dict[int, np.ndarray] | None = None, hints: Callable[[], np.ndarray] | None = None,
                  progress: Callable[[Result], None] | None = None,
                  level_progress: Callable[[LevelReport], None] | None = None,
                  stop: Callable[[], bool] | None = None, certify: bool = False,
                  clearance: float = 0.0) -> Result:
    """Prove infeasibility of one query, or find a grid path (paper, Algorithm 1, or the ladder).

    Args:
        robot: The robot (its active joints are the grid's axes).
        obstacles: The obstacles.
        grid: The full grid.
        start: Start configuration (rad / m, active-joint order).
        goal: Goal configuration (rad / m).
        options: Algorithm 1 parameters; ``options.timeout`` (s) is the budget of the whole proof.
        ladder: Force the quotient ladder on (``True``) or off (``False``); default: :func:`uses_ladder`.
        max_k: Highest ladder level (default: every joint).
        checker: A link-wise checker of ``robot`` and ``obstacles`` to reuse (with the ladder: for
            the start/goal check; each level builds its sub-chain's own).
        state: A bitmap state to continue from (full grid only; see :class:`~nopath.cspace.bitmap.Bitmap`).
        states: Level bitmaps kept between ladder queries (see :func:`~nopath.quotient.ladder_problem`).
        hints: Flat cells of ``grid`` to check first (RRT-Connect's collisions).
        progress: Called with the running result after every iteration of Algorithm 1.
        level_progress: Called with each ladder level's report.
        stop: Polled between collision-check batches; true ends the proof with ``unknown``.
        certify: Also ask whether the verdict holds in the continuous C-space
            (:func:`~nopath.certify.verdict.certify_verdict`, within the same budget); the
            result's ``certified`` and ``certify_reason`` say.
        clearance: With ``certify``: prove "no path keeps this clearance (m)" (issue 12, item 5).

    Returns:
        The :class:`~nopath.verdict.Result`; with the ladder, its counts are summed over
        the levels and ``proved_at`` and ``levels`` are set.

    Raises:
        ConfigurationError: Start or goal out of limits or in collision.
        GridTooLargeError: The full grid does not fit in memory (full grid only; a ladder
            level that does not fit ends the ladder with ``unknown``).
    """
    t0 = time.perf_counter()
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if not uses_ladder(grid.ndim, ladder, max_k):
        if checker is None:
            check_memory(robot, obstacles, grid, options, ladder=False, state=state)  # before the pools
            checker = LinkwiseChecker(robot, obstacles, options.threads)
        det = Detector(checker, grid, start, goal, options, state=state, hints=hints)
        res = _run_within(det, options.timeout, t0, progress, stop)
        if certify:
            _certify(robot, obstacles, grid, res, det.bitmap.state, clearance, t0 + options.timeout)
        return res
    states = {} if states is None and certify else states
    result = ladder_problem(robot, obstacles, grid, start, goal,
                            LadderOptions(max_k=max_k, timeout=options.timeout, detector=options),
                            states=states, hints=hints, progress=level_progress, iteration=progress, stop=stop,
                            checker=checker)
    res = result.summary(grid, start, goal, options)
    if certify:
        k = res.proved_at
        level_state = None if k is None or states is None else states.get(k)
        _certify(robot, obstacles, grid if k is None else sub_grid(grid, k), res, level_state, clearance,
                 t0 + options.timeout)
    return res


def _certify(robot: Robot, obstacles: Sequence[Obstacle], grid: Grid, res: Result, state: np.ndarray | None,
             clearance: float, deadline: float) -> None:
    """Certify ``res`` for the continuous C-space and write the outcome into it."""
    certify_verdict(robot, obstacles, grid, res, state, clearance=clearance, deadline=deadline).apply(res)


def _run_within(det: Detector, timeout: float, t0: float, progress: Callable[[Result], None] | None,
                stop: Callable[[], bool] | None) -> Result:
    """``det.run`` on what is left of ``timeout`` (s) since ``t0`` (``time.perf_counter()``).

    The set-up since ``t0`` counts against the budget. When it used all of it, the
    answer is ``unknown`` without a single iteration; otherwise an ``unknown`` for lack
    of time names the whole budget (not the part the run got) and the set-up's share.
    """
    setup = time.perf_counter() - t0
    left = timeout - setup
    if not left > 0:
        res = Result(Verdict.UNKNOWN, f"time budget of {timeout:g} s ran out while setting up the bitmap "
                     f"({setup:.2f} s)", det.grid.shape, det.grid.size, seed=det.options.seed,
                     strategy=det.options.strategy, start_cell=det.start_cell, goal_cell=det.goal_cell,
                     time_s=setup)
        return res
    res = det.run(progress, stop, timeout=left)
    if res.verdict == Verdict.UNKNOWN and res.reason == f"time budget of {left:g} s ran out before a verdict":
        res.reason = (f"time budget of {timeout:g} s ran out before a verdict"
                      + (f" ({setup:.2f} s of it setting up the bitmap)" if setup >= 0.005 else ""))
    return res


def prove(scene: Scene, *, grid: Grid | None = None, options: Options = Options(), ladder: bool | None = None,
          max_k: int | None = None, progress: Callable[[Result], None] | None = None,
          level_progress: Callable[[LevelReport], None] | None = None,
          stop: Callable[[], bool] | None = None, checker: LinkwiseChecker | None = None,
          certify: bool = False, clearance: float = 0.0) -> Result:
    """Prove that the scene's query has no path, or find one (the library's entry point).

    Example::

        import nopath
        scene = nopath.load_scene(nopath.scenes_dir() / "s2.yaml")
        result = nopath.prove(scene)
        print(result.verdict, result.reason)

    Args:
        scene: The scene (robot, obstacles, start, goal, resolution).
        grid: The grid (default: the scene's resolution, ``scene.grid()``).
        options: Algorithm 1 parameters; ``options.timeout`` (s) bounds the whole proof.
        checker: ``scene.checker(options.threads)`` built beforehand, to reuse (its
            construction, about 0.5-1 s for the Kinova's meshes, then stays out of the budget).
        Others: as :func:`prove_problem`.
    """
    grid = scene.grid() if grid is None else grid
    return prove_problem(scene.robot, scene.obstacles, grid, scene.start, scene.goal, options, ladder=ladder,
                         max_k=max_k, progress=progress, level_progress=level_progress, stop=stop,
                         checker=checker, certify=certify, clearance=clearance)
