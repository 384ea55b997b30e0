"""Algorithm 6: the race of RRT-Connect against the detector, and its clean-up."""

import os
import time

import numpy as np
import pytest

from nopath import Verdict, load_scene
from nopath.exceptions import ConfigurationError
from nopath.planning import race as race_module
from nopath.planning.race import race
from nopath.planning.worker import DetectorWorker, WorkerError, wait_until

from bundled import ROOT, SAME_COMPONENT_GOAL, TORUS

WALL4 = ROOT / "data" / "scenes" / "wall4.yaml"

pytestmark = pytest.mark.usefixtures("forkserver")


def _gone(pid: int, timeout: float = 3.0) -> bool:
    end = time.time() + timeout
    while time.time() < end:
        if not os.path.exists(f"/proc/{pid}"):
            return True
        try:
            with open(f"/proc/{pid}/stat") as fh:
                if fh.read().split()[2] == "Z":
                    return True
        except OSError:
            return True
        time.sleep(0.02)
    return False


def _shm_gone(names) -> bool:
    return not any(os.path.exists("/dev/shm/" + n.lstrip("/")) for n in names)


def test_infeasible_scene_is_won_by_the_detector():
    scene = load_scene(TORUS)
    res = race(scene, 20.0)
    assert res.verdict is Verdict.INFEASIBLE and res.winner == "nopath"
    assert res.rrt_status != "EXACT_SOLUTION"
    assert res.detector is not None and res.detector.verdict is Verdict.INFEASIBLE
    assert res.to_dict()["verdict"] == "infeasible"


def test_feasible_scene_is_won_by_rrt_connect_with_a_checked_path():
    scene = load_scene(TORUS)
    checker = scene.checker()
    grid = scene.grid(3000)  # 9 million cells: the detector cannot find the path first
    res = race(scene, 20.0, goal=SAME_COMPONENT_GOAL, grid=grid)
    assert res.verdict is Verdict.FEASIBLE and res.winner == "rrt_connect"
    assert np.allclose(res.path[0], scene.start) and np.allclose(res.path[-1], SAME_COMPONENT_GOAL)
    assert not checker.in_collision(grid.densify(res.path)).any()
    assert "RRT-Connect found a path" in res.reason and res.to_dict()["reason"] == res.reason
    assert res.stop_latency_s >= 0.0  # how small it is, the harness's table5 suite records


def test_rrt_collisions_reach_the_detector_as_hints():
    scene = load_scene(WALL4)
    # undecided in 5 s: RRT-Connect runs and collides (the first race of a process spends about
    # 2.5 s of a loaded 2-core machine starting up: detector slice, worker, compiled kernels)
    res = race(scene, 5.0, grid=scene.grid(72))
    assert res.hints > 0


def test_the_race_checks_rrt_connects_motions_in_batches(monkeypatch):
    """Issue 14: the race's RRT-Connect checks each motion in one call (sphere cover, then the
    exact geometry), and its path still passes the half-cell check."""
    from nopath.planning.motion_validator import BatchMotionValidator

    calls = []
    real = BatchMotionValidator.check_points

    def counted(self, points):
        calls.append(len(points))
        return real(self, points)

    monkeypatch.setattr(BatchMotionValidator, "check_points", counted)
    scene = load_scene(TORUS)
    checker = scene.checker()
    grid = scene.grid(3000)
    res = race(scene, 20.0, goal=SAME_COMPONENT_GOAL, grid=grid, checker=checker)
    assert res.verdict is Verdict.FEASIBLE and res.winner == "rrt_connect"
    assert calls and max(calls) > 1
    assert not checker.in_collision(grid.densify(res.path)).any()


def test_no_process_or_shared_memory_left_after_a_race():
    scene = load_scene(TORUS)
    worker = DetectorWorker(scene, scene.grid())
    pid, names = worker.pid, worker.shm_names
    race(scene, 10.0, worker=worker)
    worker.close()
    assert _gone(pid) and _shm_gone(names)


def test_cleanup_after_an_exception_inside_the_detector():
    scene = load_scene(TORUS)
    worker = DetectorWorker(scene, scene.grid())
    pid, names = worker.pid, worker.shm_names
    worker._conn.send(("fail",))  # the worker raises and exits
    assert wait_until(lambda: worker.failure() is not None, 60.0)
    with pytest.raises(WorkerError, match="worker failure requested") as info:
        race(scene, 1.0, worker=worker)
    assert info.value.crashed
    worker.close()
    assert _gone(pid) and _shm_gone(names)


def test_a_detector_that_raises_ends_the_race_at_once():
    """Issue 13: a side that fails ends the race with a one-line internal error naming what
    failed (not a child traceback), instead of RRT-Connect running the full time limit."""
    scene = load_scene(WALL4)
    grid = scene.grid(72)  # undecided for much longer than the time limit
    with DetectorWorker(scene, grid) as worker:
        worker._conn.send(("fail",))  # raises as it reads this, while the race runs
        t0 = time.perf_counter()
        with pytest.raises(WorkerError) as info:
            race(scene, 60.0, grid=grid, worker=worker)
        assert time.perf_counter() - t0 < 30.0
    message = str(info.value)
    assert info.value.crashed and "\n" not in message
    assert message.startswith("detector process failed: RuntimeError: worker failure requested (at worker.py:")


def test_cleanup_after_an_exception_on_the_planning_side(monkeypatch):
    scene = load_scene(TORUS)
    made = []
    real = race_module.DetectorWorker

    def spy(*args, **kwargs):
        w = real(*args, **kwargs)
        made.append((w.pid, w.shm_names))
        return w

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(race_module, "DetectorWorker", spy)
    monkeypatch.setattr(race_module._RRTConnect, "solve", boom)
    with pytest.raises(KeyboardInterrupt):
        # the first detector slice cannot decide on 9 million cells: a worker starts
        race(scene, 5.0, grid=scene.grid(3000), goal=SAME_COMPONENT_GOAL)
    (pid, names), = made
    assert _gone(pid) and _shm_gone(names)


@pytest.mark.parametrize("which, bad", [("start", [0.0, 0.0]), ("goal", [0.0, 0.0]), ("goal", [0.0, 0.0, 0.0])])
def test_bad_start_or_goal_fails_before_any_process(monkeypatch, which, bad):
    def no_worker(*args, **kwargs):
        raise AssertionError("a detector worker was started for a bad query")

    monkeypatch.setattr(race_module, "DetectorWorker", no_worker)
    scene = load_scene(TORUS)
    with pytest.raises(ConfigurationError) as info:
        race(scene, 1.0, **{which: bad})
    assert info.value.which == which
    if len(bad) == 2:  # link 1 lies on post_0: the error names the colliding links
        assert str(info.value).startswith(f"{which} configuration is in collision")
        assert info.value.collision is not None and "link1" in info.value.collision


def test_halt_leaves_no_writer_after_a_stop_during_start_up():
    # A query stopped while its process is still starting runs its first batch later; the
    # oracle resets cells for new obstacles only after halt(), which must end that process.
    scene = load_scene(TORUS)
    worker = DetectorWorker(scene, scene.grid())
    try:
        worker.submit(scene.start, scene.goal, 10.0)
        assert worker.stop() is None  # not ready yet: nothing to wait for
        assert worker._unsettled
        old = worker._proc.pid if worker._proc.pid is not None else worker.pid
        worker.halt()
        assert _gone(old) and not worker._unsettled
        before = worker.state.copy()
        time.sleep(0.5)
        assert np.array_equal(worker.state, before)  # nobody writes the bitmap any more
    finally:
        worker.close()


def test_priming_runs_every_synthetic_problem_without_error(caplog):
    """The fork server's kernel priming (nopath.planning.priming) must not fail silently: a failed
    priming problem logs a warning, and workers would then pay the kernel loads."""
    import logging

    from nopath.planning.priming import prime

    with caplog.at_level(logging.WARNING, logger="nopath.planning.priming"):
        prime(ndims=(2, 3, 4))
    assert not [r for r in caplog.records if r.name == "nopath.planning.priming"]


class _SilentWorker:
    """A detector worker that never answers in time (a cold fork server under load)."""

    state = None  # no shared bitmap: no head start in the racing process
    quiet = True

    def __init__(self) -> None:
        self.hints_sent = 0
        self.stopped = False

    def ready(self) -> bool:
        return True

    def failure(self):
        return None

    def settled(self) -> bool:
        return False

    def submit(self, start, goal, timeout: float) -> None:
        pass

    def decided(self) -> bool:
        return False

    def push_hint(self, cell: int) -> None:
        self.hints_sent += 1

    def result(self, timeout: float | None = None):
        raise TimeoutError("detector worker did not answer")

    def stop(self, grace: float = 0.1):
        self.stopped = True
        return None


def test_an_undecided_race_answers_unknown_when_the_detector_is_late():
    """Issue 13: a detector that has not answered by the time limit makes the race
    undecided (``unknown``), never a TimeoutError, and the late query is stopped."""
    scene = load_scene(TORUS)  # infeasible: RRT-Connect cannot finish either
    worker = _SilentWorker()
    res = race(scene, 0.3, worker=worker)
    assert res.verdict is Verdict.UNKNOWN and res.winner is None and res.detector is None
    assert worker.stopped
    assert res.rrt_status != "EXACT_SOLUTION"


def test_an_infinite_time_limit_is_accepted():
    """``time_limit=inf`` (``nopath solve --time-limit inf``) reaches OMPL as a finite timer."""
    scene = load_scene(TORUS)
    res = race(scene, float("inf"))
    assert res.verdict is Verdict.INFEASIBLE and res.winner == "nopath"


def test_every_rrt_connect_run_follows_its_own_seed():
    """Issue 14: OMPL's seed is set for each run, not once per process: the same seed gives
    the same path, another seed another one, in any order within one process."""
    scene = load_scene(TORUS)
    paths = {}
    for seed in (5, 6, 5):
        status, path, _ = race_module.rrt_connect(scene, 10.0, goal=SAME_COMPONENT_GOAL, seed=seed)
        assert status == "EXACT_SOLUTION"
        paths.setdefault(seed, []).append(path)
    assert np.array_equal(paths[5][0], paths[5][1])
    assert not (len(paths[5][0]) == len(paths[6][0]) and np.allclose(paths[5][0], paths[6][0]))


def test_the_race_records_rrt_connects_seed():
    scene = load_scene(TORUS)
    res = race(scene, 10.0, seed=7)
    assert res.rrt_seed == 7 and res.to_dict()["rrt_seed"] == 7


def test_a_query_the_worker_refuses_ends_the_race_with_its_error(monkeypatch):
    """A NopathError from the worker (bad input) ends the race at once and is raised as is
    (the command line prints it as one line, exit code 2)."""
    monkeypatch.setattr(race_module, "check_ends", lambda *args: None)  # let the bad start through
    scene = load_scene(TORUS)
    with DetectorWorker(scene, scene.grid()) as worker:
        assert wait_until(worker.ready, 120.0)
        t0 = time.perf_counter()
        with pytest.raises(ConfigurationError) as info:
            race(scene, 60.0, worker=worker, start=[0.0, 0.0])  # link 1 lies on post_0
        assert info.value.which == "start" and time.perf_counter() - t0 < 30.0


def test_solve_races_a_seven_joint_arm_whose_full_grid_would_not_fit(capsys):
    """S8's feasible variant: 36^7 cells would be 548 GB, but the race proves with the quotient
    ladder and never allocates the full grid, so `nopath solve` must not refuse it."""
    import json

    from nopath.cli import main

    code = main(["solve", str(ROOT / "data/scenes/s8_feasible.yaml"), "--time-limit", "30", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["verdict"] == "feasible"


def test_an_undecided_race_says_why_the_detector_gave_up():
    """The detector's own reason (a ladder level too large, time ran out at level k, ...) is part of
    the race's reason when neither side decided."""
    from types import SimpleNamespace

    from nopath.planning.race import _undecided_reason
    from nopath.verdict import Result

    q = SimpleNamespace(time_limit=5.0)
    planner = SimpleNamespace(status="TIMEOUT")
    res = Result(verdict=Verdict.UNKNOWN, reason="level 7 (36^7 cells) does not fit in memory", resolution=(36,) * 7,
                 cells=36 ** 7)
    why = _undecided_reason(q, planner, res)
    assert why.startswith("neither side decided within the 5 s time limit")
    assert "(the detector: level 7 (36^7 cells) does not fit in memory)" in why
    assert "the detector" not in _undecided_reason(q, planner, None)


def test_a_race_ends_its_own_worker_at_once_when_rrt_connect_wins(monkeypatch):
    """No graceful stop of the losing detector (up to 100 ms, then a restart of its process)
    before the answer: a worker the race started itself is closed, and a ladder robot's
    RRT-Connect checks with one thread (the worker has the other core)."""
    scene = load_scene(ROOT / "data" / "scenes" / "s8_feasible.yaml")  # 7 joints: the ladder
    threads, closed = [], []

    def no_stop(self, grace=0.1):
        raise AssertionError("the race stopped its own worker instead of closing it")

    real_checker, real_close = type(scene).checker, DetectorWorker.close
    monkeypatch.setattr(type(scene), "checker", lambda self, t=None: (threads.append(t), real_checker(self, t))[1])
    monkeypatch.setattr(DetectorWorker, "stop", no_stop)
    monkeypatch.setattr(DetectorWorker, "close", lambda self: (closed.append(self.quiet), real_close(self)))
    res = race(scene, 30.0, seed=0)
    assert res.verdict is Verdict.FEASIBLE and res.winner == "rrt_connect" and res.detector is None
    assert threads == [1] and closed and res.stop_latency_s >= 0.0


def test_a_sphere_cover_lets_its_checker_go():
    """The race caches one sphere cover per checker, keyed weakly; a cover that held its
    checker kept every checker an oracle ever built alive (its Pinocchio models and
    collision pools: the full soak ran out of memory on S4 after a few thousand obstacle
    changes)."""
    import gc
    import weakref

    from nopath.planning.race import _COVERS, _cover

    scene = load_scene(ROOT / "data" / "scenes" / "s2.yaml")
    checker = scene.checker()
    assert _cover(checker) is not None
    gone = weakref.ref(checker)
    del checker
    gc.collect()
    assert gone() is None
    assert all(c() is not None for c in map(weakref.ref, _COVERS.keys()))
