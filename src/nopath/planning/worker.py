"""A detector process that works on a bitmap in shared memory.

OMPL's Python bindings never release the GIL, so RRT-Connect and Algorithm 1 only
run in parallel in separate processes. :class:`DetectorWorker` starts one process
(from a ``forkserver``: forking a process that has already run OpenMP code can hang
the child) that rebuilds the scene, attaches to two shared-memory blocks the parent
owns, and answers queries:

* the bitmap state array (one byte per cell), which outlives the worker, so what it
  learned serves later queries and survives a worker that had to be killed;
* a ring buffer of hint cells, which the parent's OMPL validity checker fills with
  the cells of states it found in collision; the worker checks their centres ahead
  of random samples.

The parent owns and unlinks both blocks. :meth:`DetectorWorker.close` ends the
process and frees the memory on every path (normal, exception, Ctrl-C), and a
finaliser does it if the object is dropped without ``close``.
"""

from __future__ import annotations

import dataclasses
import logging
import mmap
import os
import threading
import time
import weakref
from multiprocessing import shared_memory
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any, Callable, Sequence, cast

import numpy as np

from nopath.cspace.grid import Grid
from nopath.model.obstacles import Obstacle
from nopath.model.scene import RebuildArgs, Scene, rebuild_scene
from nopath.planning.forkserver import context as _context
from nopath.planning.forkserver import warm_up
from nopath.proof.detector import Options
from nopath.verdict import Result, Verdict

__all__ = ["DetectorWorker", "HintRing", "is_decisive", "wait_until", "warm_up"]

log = logging.getLogger(__name__)


def is_decisive(res: Result | None) -> bool:
    """Whether a detector result settles a query: ``infeasible``, or ``feasible`` with a
    witness path that is collision-free every half cell."""
    return res is not None and (res.verdict == Verdict.INFEASIBLE
                                or (res.verdict == Verdict.FEASIBLE and res.path_verified))


class HintRing:
    """Single-producer, single-consumer ring of flat cell indices in shared memory.

    Slot 0 counts the cells ever written; slots ``1..capacity`` hold the last
    ``capacity`` of them. A slow reader loses the oldest hints, which is harmless:
    a hint only changes which cell is checked next.
    """

    CAPACITY = 1 << 15

    def __init__(self, buf: memoryview):
        self.array = np.ndarray((self.CAPACITY + 1,), dtype=np.int64, buffer=buf)
        self._tail = int(self.array[0])

    @classmethod
    def nbytes(cls) -> int:
        """Bytes of shared memory a ring needs."""
        return 8 * (cls.CAPACITY + 1)

    def push(self, cell: int) -> None:
        """Append a cell (the producer's side)."""
        head = int(self.array[0])
        self.array[1 + head % self.CAPACITY] = cell
        self.array[0] = head + 1

    def pop_all(self) -> np.ndarray:
        """The cells pushed since the last call, oldest first (at most the last ``CAPACITY``)."""
        head = int(self.array[0])
        tail = max(self._tail, head - self.CAPACITY)
        self._tail = head
        if head == tail:
            return np.empty(0, dtype=np.int64)
        idx = 1 + np.arange(tail, head) % self.CAPACITY
        return cast(np.ndarray, self.array[idx].copy())


class _Attached:
    """A shared-memory block opened by name without telling the resource tracker.

    ``SharedMemory(name=...)`` registers the block with the (shared) resource tracker,
    which then reports it as leaked or unlinks it when this process ends. The parent
    owns the block, so the worker maps it directly.
    """

    def __init__(self, name: str):
        path = os.path.join("/dev/shm", name.lstrip("/"))
        fd = os.open(path, os.O_RDWR)
        try:
            self._mmap = mmap.mmap(fd, os.fstat(fd).st_size)
        finally:
            os.close(fd)
        self.buf = memoryview(self._mmap)

    def close(self) -> None:
        self.buf.release()
        self._mmap.close()


class _Session:
    """The worker process's side: the scene, its checker and the level bitmaps."""

    def __init__(self, rebuild_args: RebuildArgs, grid: Grid, options: Options, reduce: bool):
        self.grid = grid
        self.options = options
        self.reduce = reduce
        self.levels: dict[int, np.ndarray] = {}
        self.set_scene(rebuild_scene(*rebuild_args))

    def set_scene(self, scene: Scene) -> None:
        self.scene = scene
        self.checker = scene.checker(self.options.threads)
        self.levels.clear()

    def answer(self, start: np.ndarray, goal: np.ndarray, timeout: float, state: np.ndarray | None,
               hints: Callable[[], np.ndarray], stop: Callable[[], bool]) -> tuple[str, Any]:
        """``("result", Result)``, or ``("error", exc)`` for a nopath error (bad start or goal, ...)."""
        from nopath.exceptions import NopathError
        from nopath.prove import prove_problem

        opts = dataclasses.replace(self.options, timeout=timeout)
        try:
            res = prove_problem(self.scene.robot, self.scene.obstacles, self.grid, start, goal, opts,
                                ladder=self.reduce, checker=self.checker, state=state, states=self.levels,
                                hints=hints, stop=stop)
        except NopathError as exc:
            return "error", exc
        return "result", res


def _serve(conn: Connection, session: _Session, state: np.ndarray | None, ring: HintRing, stop: Any) -> None:
    """Answer messages until ``quit``: ``query``, ``obstacles`` and (for tests) ``fail``."""
    conn.send(("ready", 0, None))
    while True:
        msg = conn.recv()
        if msg[0] == "quit":
            return
        if msg[0] == "obstacles":
            session.set_scene(session.scene.with_obstacles(msg[2]))
            conn.send(("ok", msg[1], None))
            continue
        if msg[0] == "fail":  # for tests: an exception inside the worker
            raise RuntimeError("worker failure requested")
        _, qid, start, goal, timeout = msg
        kind, payload = session.answer(start, goal, timeout, state, ring.pop_all, lambda: stop.value >= qid)
        conn.send((kind, qid, payload))


def _worker_main(conn: Connection, rebuild_args: RebuildArgs, grid: Grid, options: Options, state_name: str,
                 hints_name: str, stop: Any, reduce: bool = False) -> None:
    """Body of the worker process: build the scene, then answer queries until told to quit.

    With ``reduce`` it runs the quotient ladder instead of Algorithm 1 on the full grid;
    the level bitmaps live in this process and serve every query until the obstacles
    change.
    """
    state_shm = _Attached(state_name)
    hints_shm = _Attached(hints_name)
    state = ring = None
    try:
        state = None if reduce else np.ndarray(grid.shape, dtype=np.uint8, buffer=state_shm.buf)
        ring = HintRing(hints_shm.buf)
        _serve(conn, _Session(rebuild_args, grid, options, reduce), state, ring, stop)
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        state = ring = None  # drop the views before unmapping
        for shm in (state_shm, hints_shm):
            try:
                shm.close()
            except BufferError:  # pragma: no cover - a view is still alive; the OS unmaps at exit
                pass


def _launch(proc: Any, child_conn: Connection) -> None:
    try:
        proc.start()
    finally:
        child_conn.close()


def _end_process(proc: Any, conn: Connection, *, ask: bool) -> None:
    """End the worker process: ask it to quit first (``ask``), then terminate, then kill."""
    if ask and proc.is_alive():
        try:
            conn.send(("quit",))
        except (OSError, ValueError):
            pass
        proc.join(0.2)
    if proc.is_alive():
        proc.terminate()
        proc.join(1.0)
    if proc.is_alive():  # pragma: no cover
        proc.kill()
        proc.join(1.0)


def _cleanup(launcher: threading.Thread, proc: Any, shms: Sequence[shared_memory.SharedMemory],
             conn: Connection) -> None:
    """End the process, close the pipe, and close and unlink the shared memory (the finaliser)."""
    try:
        launcher.join(60.0)
        _end_process(proc, conn, ask=True)
    finally:
        conn.close()
        for shm in shms:
            try:
                shm.close()
                shm.unlink()
            except FileNotFoundError:
                pass


class DetectorWorker:
    """Runs Algorithm 1 in a separate process on a shared bitmap.

    Args:
        scene: The scene (rebuilt in the worker from its file spec).
        grid: The bitmap grid.
        options: Algorithm 1 parameters (``threads`` defaults to 1 here, to leave a core
            for RRT-Connect).
        state: Initial bitmap state to copy into shared memory (default: all unknown).
        reduce: Run the quotient ladder (:func:`nopath.quotient.ladder_problem`) instead
            of Algorithm 1 on the full grid; default: on robots with more than
            :data:`~nopath.prove.LADDER_ABOVE` active joints. The full grid is then
            never allocated, :attr:`state` is ``None``, and RRT-Connect's hints are
            projected onto each level.
    """

    def __init__(self, scene: Scene, grid: Grid, options: Options = Options(), state: np.ndarray | None = None,
                 reduce: bool | None = None):
        from nopath.prove import uses_ladder

        if options.threads is None:
            options = dataclasses.replace(options, threads=1)
        self.reduce = uses_ladder(grid.ndim, reduce)
        if self.reduce and state is not None:
            raise ValueError("a reducing worker keeps no full-grid state; pass state=None")
        if not self.reduce:
            grid.check_fits(2 + (4 if options.strategy == "paper" else 1), what="shared C-space bitmap")
        self.grid = grid
        self.options = options
        self._rebuild_args = scene.rebuild_args()
        self._state_shm = shared_memory.SharedMemory(create=True, size=1 if self.reduce else max(1, grid.size))
        self._hints_shm = shared_memory.SharedMemory(create=True, size=HintRing.nbytes())
        self.state: np.ndarray | None = None
        if not self.reduce:
            self.state = np.ndarray(grid.shape, dtype=np.uint8, buffer=self._state_shm.buf)
            self.state[...] = 0 if state is None else state
        self.hints = HintRing(cast(memoryview, self._hints_shm.buf))  # None only once closed
        self.hints.array[:] = 0
        self.hints_sent = 0
        self._proc: BaseProcess | None = None
        self._start()

    def _start(self) -> None:
        ctx = _context()
        self._conn, child = ctx.Pipe()
        self._stop = ctx.Value("q", 0, lock=False)  # the worker stops query q once this reaches q
        self._proc = ctx.Process(
            target=_worker_main, name="nopath-detector", daemon=True,
            args=(child, self._rebuild_args, self.grid, self.options, self._state_shm.name,
                  self._hints_shm.name, self._stop, self.reduce),
        )
        # Process.start() waits for the fork server (about a second on first use, while
        # it imports nopath): do it on a thread, so RRT-Connect can start at once.
        # Queries sent meanwhile wait in the pipe.
        self._launcher = threading.Thread(target=_launch, args=(self._proc, child), daemon=True)
        self._launcher.start()
        self._finalizer = weakref.finalize(self, _cleanup, self._launcher, self._proc,
                                           (self._state_shm, self._hints_shm), self._conn)
        self._ready = False
        self._busy = False
        self._unsettled = 0  # id of a stopped query that may still run (see stop()), else 0
        self._qid = 0
        self._pending: tuple[str, Any] | None = None

    @property
    def pid(self) -> int | None:
        """The worker process's id (waits for its start)."""
        if self._proc is None:
            return None
        self._launcher.join(60.0)
        return self._proc.pid

    @property
    def shm_names(self) -> tuple[str, str]:
        """Names of the shared-memory blocks: ``(bitmap state, hint ring)``."""
        return self._state_shm.name, self._hints_shm.name

    def _recv(self, timeout: float | None = None) -> tuple[str, int, Any] | None:
        """The next message ``(kind, id, payload)``, or ``None`` after ``timeout`` s."""
        if timeout is not None and not self._conn.poll(timeout):
            return None
        try:
            return cast("tuple[str, int, Any]", self._conn.recv())
        except EOFError as exc:
            raise RuntimeError("the detector worker died (its process exited)") from exc

    def _poll(self, timeout: float = 0.0) -> bool:
        """Whether the answer to the current request is waiting (stale messages are dropped)."""
        deadline = time.perf_counter() + timeout
        while True:
            if self._pending is not None:
                return True
            left = max(0.0, deadline - time.perf_counter())
            msg = self._recv(left)
            if msg is None:
                return False
            kind, qid, payload = msg
            if kind == "ready":
                self._ready = True
            elif qid == self._qid:
                self._pending = (kind, payload)
            else:
                if self._unsettled and qid >= self._unsettled:
                    self._unsettled = 0  # the stopped query has answered: it writes no more
                log.debug("dropping a stale %s message from the detector worker", kind)

    def _take(self, timeout: float | None) -> tuple[str, Any] | None:
        if not self._poll(1e9 if timeout is None else timeout):
            return None
        msg, self._pending = self._pending, None
        self._busy = False
        return msg

    def push_hint(self, cell: int) -> None:
        """Queue a cell whose centre the worker should check next."""
        self.hints.push(cell)
        self.hints_sent += 1

    def submit(self, start: Sequence[float] | np.ndarray, goal: Sequence[float] | np.ndarray,
               timeout: float) -> None:
        """Start a query without waiting (the worker may still be starting up).

        :meth:`done` says when its answer is ready.
        """
        self._qid += 1
        self._pending = None
        self._conn.send(("query", self._qid, np.asarray(start, float), np.asarray(goal, float), float(timeout)))
        self._busy = True

    def done(self) -> bool:
        """Whether the running query has an answer (cheap: polls a pipe).

        Never raises (OMPL calls it from C++): a dead worker reads as not done, and
        :meth:`result` then raises.
        """
        if not self._busy:
            return False
        try:
            return self._poll()
        except RuntimeError:
            return False

    def decided(self) -> bool:
        """Whether the running query has a decisive answer: infeasible, or feasible with a
        witness path that is collision-free every half cell.

        Never raises; OMPL's termination condition polls it.
        """
        if not self.done():
            return False
        kind, payload = cast("tuple[str, Any]", self._pending)  # done() is true: an answer is pending
        return kind == "result" and is_decisive(payload)

    def result(self, timeout: float | None = None) -> Result:
        """The running query's :class:`~nopath.verdict.Result` (blocks up to ``timeout`` s).

        Raises:
            TimeoutError: No answer within ``timeout`` s.
            NopathError: The worker refused the query (e.g. ``ConfigurationError``).
            RuntimeError: The worker process died.
        """
        msg = self._take(timeout)
        if msg is None:
            raise TimeoutError("detector worker did not answer")
        kind, payload = msg
        if kind == "error":
            raise payload
        return cast(Result, payload)

    def stop(self, grace: float = 0.1) -> Result | None:
        """Ask the running query to stop; kill the process if it does not within ``grace`` s.

        Returns the stopped query's result, or ``None`` when the process was killed (the
        shared bitmap keeps everything it had written; the process restarts on the
        next query).
        """
        if not self._busy:
            return None
        self._stop.value = self._qid
        if not self._ready:
            # Still starting up: the query will stop at its first batch; its late answer
            # is dropped as stale. Killing would only cost a restart, but until then the
            # process may still write (true) cells for the current obstacles: see halt().
            self._busy = False
            self._unsettled = self._qid
            return None
        msg = self._take(grace)
        if msg is not None:
            return msg[1] if msg[0] == "result" else None
        log.debug("detector worker did not stop within %.0f ms: restarting it", grace * 1e3)
        self._restart()
        return None

    def halt(self, grace: float = 0.1) -> None:
        """Stop the running query and make sure the process writes nothing more to the bitmap.

        Call it before the bitmap's cells are reset for new obstacles: a query that was
        stopped while the process was still starting would otherwise run its first batch
        later, with the old obstacles, after the reset. Such a process is killed (it
        restarts on the next query).
        """
        if self._unsettled or (self._busy and not self._ready):
            self._busy = False
            self._restart()
            return
        self.stop(grace)

    def _restart(self) -> None:
        self._finalizer.detach()
        self._launcher.join(60.0)
        _end_process(self._proc, self._conn, ask=False)
        self._conn.close()
        self._start()

    def set_obstacles(self, obstacles: Sequence[Obstacle]) -> None:
        """Give the worker a new obstacle list (the caller resets the bitmap as needed)."""
        self._rebuild_args = self._rebuild_args[:3] + (tuple(obstacles),)
        if self._busy:
            self.stop()
        self._qid += 1
        self._pending = None
        self._conn.send(("obstacles", self._qid, tuple(obstacles)))
        self._busy = True
        msg = self._take(120.0)
        if msg is None or msg[0] != "ok":  # pragma: no cover
            raise RuntimeError(f"detector worker did not take the new obstacles: {msg}")

    def alive(self) -> bool:
        """Whether the worker process is running."""
        if self._proc is None:
            return False
        self._launcher.join(60.0)
        return self._proc.is_alive()

    def close(self) -> None:
        """End the process and free the shared memory (idempotent)."""
        self._finalizer()

    def __enter__(self) -> "DetectorWorker":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def wait_until(predicate: Callable[[], bool], timeout: float, period: float = 0.001) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` s pass."""
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        if predicate():
            return True
        time.sleep(period)
    return predicate()
