"""The detector worker process (nopath.planning.worker): queries, stop, the shared bitmap, clean-up, the hint ring."""

import os

import numpy as np
import pytest

import nopath
from nopath import Verdict, load_scene
from nopath.exceptions import ConfigurationError
from nopath.planning.worker import DetectorWorker, HintRing, is_decisive, wait_until

from bundled import SAME_COMPONENT_GOAL, TORUS

pytestmark = pytest.mark.usefixtures("forkserver")


def _shm_exists(name: str) -> bool:
    return os.path.exists("/dev/shm/" + name.lstrip("/"))


def _gone(pid: int, timeout: float = 3.0) -> bool:
    def dead() -> bool:
        try:
            with open(f"/proc/{pid}/stat") as fh:
                return fh.read().split()[2] == "Z"
        except OSError:
            return True

    return wait_until(dead, timeout, 0.02)


# -- the hint ring ------------------------------------------------------------------------------
class _SmallRing(HintRing):
    CAPACITY = 8


def _ring(cls=_SmallRing):
    return cls(memoryview(bytearray(cls.nbytes())))


def test_ring_pops_what_was_pushed_oldest_first_and_only_once():
    ring = _ring()
    assert ring.pop_all().tolist() == []
    for cell in (5, 3, 9):
        ring.push(cell)
    assert ring.pop_all().tolist() == [5, 3, 9]
    assert ring.pop_all().tolist() == []
    ring.push(4)
    assert ring.pop_all().tolist() == [4]


def test_ring_overflow_keeps_the_newest_capacity_cells():
    ring = _ring()
    ring.push(100)
    assert ring.pop_all().tolist() == [100]
    for cell in range(20):  # more than CAPACITY since the last pop
        ring.push(cell)
    assert ring.pop_all().tolist() == list(range(20 - _SmallRing.CAPACITY, 20))
    for cell in range(_SmallRing.CAPACITY):  # exactly full: nothing lost
        ring.push(cell)
    assert ring.pop_all().tolist() == list(range(_SmallRing.CAPACITY))
    assert ring.array[0] == 1 + 20 + _SmallRing.CAPACITY  # slot 0 counts every cell ever pushed


def test_ring_shares_its_memory_and_a_late_reader_starts_at_the_head():
    buf = memoryview(bytearray(_SmallRing.nbytes()))
    writer = _SmallRing(buf)
    writer.push(1)
    reader = _SmallRing(buf)  # attaches after the first push: sees only what follows
    writer.push(2)
    writer.push(3)
    assert reader.pop_all().tolist() == [2, 3]
    assert HintRing.nbytes() == 8 * (HintRing.CAPACITY + 1)


# -- the worker process -------------------------------------------------------------------------
def test_a_query_answers_as_prove_does():
    scene = load_scene(TORUS)
    with DetectorWorker(scene, scene.grid()) as worker:
        worker.submit(scene.start, scene.goal, 30.0)
        assert wait_until(worker.done, 60.0)
        assert worker.decided()  # infeasible: decisive
        res = worker.result(timeout=0.0)
    expected = nopath.prove(scene)
    assert res.verdict is expected.verdict is Verdict.INFEASIBLE
    assert res.start_cell == expected.start_cell and res.goal_cell == expected.goal_cell
    assert is_decisive(res)


def test_a_refused_query_raises_its_structured_error():
    scene = load_scene(TORUS)
    with DetectorWorker(scene, scene.grid()) as worker:
        worker.submit(scene.start, [0.0, 0.0], 30.0)  # link 1 on post_0
        with pytest.raises(ConfigurationError) as info:
            worker.result(timeout=60.0)
        assert info.value.which == "goal" and "link1" in info.value.collision
        worker.submit(scene.start, scene.goal, 30.0)  # the process still serves queries
        assert worker.result(timeout=60.0).verdict is Verdict.INFEASIBLE


def test_the_shared_bitmap_keeps_what_it_learned_across_queries():
    scene = load_scene(TORUS)
    with DetectorWorker(scene, scene.grid()) as worker:
        worker.submit(scene.start, scene.goal, 30.0)
        first = worker.result(timeout=60.0)
        learned = worker.state.copy()
        assert np.count_nonzero(learned) > 0
        worker.submit(scene.start, scene.goal, 30.0)
        second = worker.result(timeout=60.0)
        known = learned != 0
        assert np.array_equal(worker.state[known], learned[known])  # nothing forgotten
        assert second.verdict is first.verdict and second.collision_checks < first.collision_checks
    # a new worker started from that bitmap needs fewer checks as well
    with DetectorWorker(scene, scene.grid(), state=learned) as seeded:
        seeded.submit(scene.start, scene.goal, 30.0)
        assert seeded.result(timeout=60.0).collision_checks < first.collision_checks


def _running_endless_query(worker, scene):
    """Submit a query only a stop can end, and wait until the worker runs it."""
    worker.submit(scene.start, SAME_COMPONENT_GOAL, 600.0)
    # the worker says "ready" before its first write, so once cells appear done() has read it
    assert wait_until(lambda: np.count_nonzero(worker.state) > 0 and not worker.done(), 60.0)


def test_stop_returns_the_stopped_result_in_time():
    scene = load_scene(TORUS)
    with DetectorWorker(scene, scene.grid(3000)) as worker:  # one component, 9 million cells
        _running_endless_query(worker, scene)
        pid = worker.pid
        res = worker.stop(grace=10.0)
        assert res is not None and res.verdict is Verdict.UNKNOWN and not is_decisive(res)
        assert worker.pid == pid and worker.alive()
        assert worker.stop() is None  # nothing runs any more


def test_stop_restarts_a_worker_that_does_not_stop_within_grace():
    scene = load_scene(TORUS)
    with DetectorWorker(scene, scene.grid(3000)) as worker:
        _running_endless_query(worker, scene)
        old = worker.pid
        assert worker.stop(grace=0.0) is None
        assert _gone(old) and worker.pid != old and worker.alive()
        learned = np.count_nonzero(worker.state)
        assert learned > 0  # the bitmap outlives the killed process
        worker.submit(scene.start, scene.goal, 30.0)  # the new process answers
        assert worker.result(timeout=60.0).verdict is Verdict.INFEASIBLE


def test_close_ends_the_process_and_frees_the_shared_memory():
    scene = load_scene(TORUS)
    worker = DetectorWorker(scene, scene.grid(3000))
    names, pid = worker.shm_names, worker.pid
    assert all(_shm_exists(n) for n in names)
    _running_endless_query(worker, scene)
    worker.close()
    assert _gone(pid) and not any(_shm_exists(n) for n in names)
    worker.close()  # idempotent
    assert not worker.alive()


def test_wait_until_polls_until_true_or_timeout():
    assert not wait_until(lambda: False, 0.05)
    calls = []
    assert wait_until(lambda: calls.append(1) or len(calls) >= 3, 10.0)


@pytest.mark.parametrize("verdict, verified, decisive", [
    (Verdict.INFEASIBLE, False, True),
    (Verdict.FEASIBLE, True, True),
    (Verdict.FEASIBLE, False, False),  # a grid witness that clips an obstacle decides nothing
    (Verdict.UNKNOWN, False, False),
])
def test_what_ends_a_race(verdict, verified, decisive):
    res = nopath.Result(verdict, "test", (2, 2), 4, path_verified=verified)
    assert is_decisive(res) is decisive
    assert not is_decisive(None)


@pytest.mark.parametrize("fail_in", ["HintRing", "_start"])
def test_an_interrupted_set_up_frees_its_shared_memory(monkeypatch, fail_in):
    """Ctrl-C while the worker's shared memory is being set up (a large bitmap takes a moment to
    clear): both blocks are unlinked at once, not left to the resource tracker's warning."""
    import glob

    from nopath import load_scene
    from nopath.planning import worker as worker_module

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    if fail_in == "HintRing":  # after both blocks exist, before the process starts
        class Interrupted(worker_module.HintRing):
            def __init__(self, buf):
                raise KeyboardInterrupt

        monkeypatch.setattr(worker_module, "HintRing", Interrupted)
    else:
        monkeypatch.setattr(worker_module.DetectorWorker, "_start", interrupt)
    scene = load_scene(TORUS)
    before = set(glob.glob("/dev/shm/psm_*"))
    with pytest.raises(KeyboardInterrupt):
        worker_module.DetectorWorker(scene, scene.grid())
    assert set(glob.glob("/dev/shm/psm_*")) - before == set()


def test_polling_from_several_threads_never_blocks_a_reader():
    """ready()/done()/failure() polled from watcher threads while the main thread waits:
    two readers of one pipe could each see the same message waiting, and the one that lost
    it blocked in recv() for good (a CI run hung so in test_faults)."""
    import threading

    scene = load_scene(TORUS)
    for _ in range(3):
        with DetectorWorker(scene, scene.grid()) as worker:
            stop = threading.Event()

            def watch() -> None:
                while not stop.is_set():
                    worker.ready()
                    worker.done()
                    worker.failure()

            watchers = [threading.Thread(target=watch, daemon=True) for _ in range(3)]
            for t in watchers:
                t.start()
            answer: list = []
            main = threading.Thread(target=lambda: answer.append(
                wait_until(worker.ready, 60.0) and (worker.submit(scene.start, scene.goal, 30.0),
                                                    worker.result(timeout=60.0))[1]), daemon=True)
            main.start()
            main.join(90.0)
            stop.set()
            for t in watchers:
                t.join(5.0)
            assert not main.is_alive(), "a reader blocked on the pipe"
            assert not any(t.is_alive() for t in watchers), "a watcher blocked on the pipe"
            assert answer and answer[0].verdict is Verdict.INFEASIBLE


def test_close_terminates_a_busy_worker_without_asking_it_to_quit(monkeypatch):
    """A running query reads no quit request until it stops: closing then ends the process at once."""
    import nopath.planning.worker as worker_module

    asked = []
    real = worker_module._end_process
    monkeypatch.setattr(worker_module, "_end_process", lambda proc, conn, *, ask: (asked.append(ask),
                                                                                    real(proc, conn, ask=ask)))
    scene = load_scene(TORUS)
    busy = DetectorWorker(scene, scene.grid(3000))
    _running_endless_query(busy, scene)
    pid = busy.pid
    busy.close()
    assert asked == [False] and _gone(pid)
    idle = DetectorWorker(scene, scene.grid(30))
    idle.submit(scene.start, scene.goal, 30.0)
    assert idle.result(timeout=60.0).verdict is Verdict.INFEASIBLE
    idle.close()
    assert asked == [False, True]  # an idle process is asked to quit first
