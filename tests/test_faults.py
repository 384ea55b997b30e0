"""Issue 13, faults: a detector process killed (SIGKILL) in the middle of a race or of an
oracle query. The race answers RRT-Connect's path or ``unknown`` with the reason, never
hangs; the oracle answers that query so, restores the bitmap from before it, keeps nothing
it learned, and starts a fresh process for the next query."""

import os
import signal
import threading
import time

import numpy as np
import pytest

from nopath import Verdict, load_scene
from nopath.planning import race as race_module
from nopath.planning.oracle import Oracle
from nopath.planning.race import race
from nopath.planning.worker import DetectorWorker, wait_until

from bundled import ROOT

pytestmark = pytest.mark.usefixtures("forkserver")

WALL4 = ROOT / "data" / "scenes" / "wall4.yaml"
KILLED = "detector process died (signal 9)"


class _Killer(threading.Thread):
    """SIGKILLs the worker ``get_worker()`` returns (polled until it is not None and ready),
    ``delay`` s after it is ready; ``pid`` is the process it killed."""

    def __init__(self, get_worker, delay: float):
        super().__init__(daemon=True)
        self.get_worker, self.delay, self.pid = get_worker, delay, None
        self.start()

    def run(self) -> None:
        assert wait_until(lambda: self.get_worker() is not None and self.get_worker().ready(), 120.0, 0.01)
        time.sleep(self.delay)
        self.pid = self.get_worker().pid
        os.kill(self.pid, signal.SIGKILL)


def test_a_killed_detector_ends_the_race_with_unknown_and_the_reason():
    scene = load_scene(WALL4)
    grid = scene.grid(72)  # undecided for much longer than the time limit
    with DetectorWorker(scene, grid) as worker:
        assert wait_until(worker.ready, 120.0)
        killer = _Killer(lambda: worker, 1.0)
        t0 = time.perf_counter()
        res = race(scene, 60.0, grid=grid, worker=worker)
        elapsed = time.perf_counter() - t0
        killer.join(5.0)
        assert res.verdict is Verdict.UNKNOWN and res.winner is None
        assert res.reason == KILLED and res.to_dict()["reason"] == KILLED
        assert elapsed < 30.0  # RRT-Connect noticed at once, not after the 60 s limit
        assert worker.failure() is not None


def test_a_detector_killed_while_it_starts_ends_the_race(monkeypatch):
    """The race's own worker, killed right after it is up (while the racing process may still
    run its head start)."""
    scene = load_scene(WALL4)
    made = []
    real = race_module.DetectorWorker

    def spy(*args, **kwargs):
        w = real(*args, **kwargs)
        made.append(w)
        return w

    monkeypatch.setattr(race_module, "DetectorWorker", spy)
    killer = _Killer(lambda: made[0] if made else None, 0.0)
    t0 = time.perf_counter()
    res = race(scene, 60.0, grid=scene.grid(72))
    killer.join(5.0)
    assert res.verdict is Verdict.UNKNOWN and res.reason == KILLED
    assert time.perf_counter() - t0 < 40.0


def test_a_detector_killed_in_an_oracle_query_leaves_no_half_written_bitmap():
    scene = load_scene(WALL4)
    grid = scene.grid(72)
    with Oracle(scene, grid) as oracle:
        killer = _Killer(lambda: oracle._worker, 1.0)
        res = oracle.query(scene.start, scene.goal, 60.0)
        killer.join(5.0)
        assert res.verdict is Verdict.UNKNOWN and res.reason == KILLED
        # the bitmap is the one from before the query (all unknown), not what the dead process wrote
        assert np.count_nonzero(oracle.state) == 0
        assert oracle._labels is None and len(oracle._separated) == 0 and len(oracle._paths) == 0
        worker = oracle._worker
        assert worker is not None and worker.failure() is None  # a fresh process for the next query
        again = oracle.query(scene.start, scene.goal, 2.0)
        assert again.reason != KILLED and worker.failure() is None
        assert worker.pid != killer.pid and worker.alive()
        assert np.count_nonzero(oracle.state) > 0  # this query's cells are kept


def test_an_internal_error_of_the_detector_is_one_line_and_exit_code_1(monkeypatch, capsys):
    from nopath.cli import main
    from nopath.planning.worker import WorkerError

    def crash(*args, **kwargs):
        raise WorkerError("detector process failed: RuntimeError: boom (at x.py:1 in f)", True)

    monkeypatch.setattr(race_module, "race", crash)
    assert main(["solve", str(ROOT / "data" / "scenes" / "two_link_torus.yaml")]) == 1
    err = capsys.readouterr().err
    assert err == "nopath: internal error: detector process failed: RuntimeError: boom (at x.py:1 in f)\n"
