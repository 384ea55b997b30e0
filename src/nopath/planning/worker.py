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
import signal
import threading
import time
import traceback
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
from nopath.proof.options import Options
from nopath.verdict import Result, Verdict

__all__ = ["DetectorWorker", "HintRing", "WorkerError", "check_bitmap_fits", "is_decisive", "wait_until", "warm_up"]

log = logging.getLogger(__name__)

#: Longest wait (s) for a dead worker's exit status, to name its signal in the reason.
DEATH_REPORT_S = 5.0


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


class _Crash(Exception):
    """An unexpected exception while the worker answered message ``qid``."""

    def __init__(self, qid: int, exc: BaseException):
        super().__init__(qid)
        self.qid = qid
        self.summary = _summary(exc)


def _summary(exc: BaseException) -> str:
    """One line naming an exception and where it was raised (file, line, function)."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" (at {os.path.basename(frames[-1].filename)}:{frames[-1].lineno} in {frames[-1].name})" if frames else ""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text[:300]}{where}"


def _serve(conn: Connection, session: _Session, state: np.ndarray | None, ring: HintRing, stop: Any) -> None:
    """Answer messages until ``quit``: ``query``, ``obstacles`` and (for tests) ``fail``.

    Raises:
        _Crash: An unexpected exception (a nopath error is an answer, not a crash).
    """
    conn.send(("ready", 0, None))
    while True:
        msg = conn.recv()
        if msg[0] == "quit":
            return
        qid = int(msg[1]) if len(msg) > 1 else 0
        try:
            if msg[0] == "obstacles":
                session.set_scene(session.scene.with_obstacles(msg[2]))
                conn.send(("ok", qid, None))
                continue
            if msg[0] == "fail":  # for tests: an exception inside the worker
                raise RuntimeError("worker failure requested")
            _, qid, start, goal, timeout = msg
            kind, payload = session.answer(start, goal, timeout, state, ring.pop_all, lambda: stop.value >= qid)
        except Exception as exc:  # noqa: BLE001 - reported to the parent as one line
            raise _Crash(qid, exc) from exc
        conn.send((kind, qid, payload))


def _worker_main(conn: Connection, rebuild_args: RebuildArgs, grid: Grid, options: Options, state_name: str,
                 hints_name: str, stop: Any, reduce: bool = False) -> None:
    """Body of the worker process: build the scene, then answer queries until told to quit.

    With ``reduce`` it runs the quotient ladder instead of Algorithm 1 on the full grid;
    the level bitmaps live in this process and serve every query until the obstacles
    change.

    Nothing is printed: Ctrl-C is ignored (the parent ends the process), a parent that
    has gone ends it quietly, and an unexpected exception is sent to the parent as one
    ``("crash", id, summary)`` line before the process exits with code 1.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        state_shm = _Attached(state_name)
        hints_shm = _Attached(hints_name)
    except OSError:  # the parent closed the worker before it started: nothing to do
        return
    state = ring = None
    failed = False
    try:
        state = None if reduce else np.ndarray(grid.shape, dtype=np.uint8, buffer=state_shm.buf)
        ring = HintRing(hints_shm.buf)
        try:
            session = _Session(rebuild_args, grid, options, reduce)
        except Exception as exc:  # noqa: BLE001 - reported to the parent as one line
            raise _Crash(0, exc) from exc
        _serve(conn, session, state, ring, stop)
    except (EOFError, OSError, KeyboardInterrupt):
        pass  # the parent has gone (or closed the pipe): end quietly
    except _Crash as crash:
        failed = True
        try:
            conn.send(("crash", crash.qid, crash.summary))
        except OSError:
            pass
    finally:
        state = ring = None  # drop the views before unmapping
        for shm in (state_shm, hints_shm):
            try:
                shm.close()
            except BufferError:  # pragma: no cover - a view is still alive; the OS unmaps at exit
                pass
    if failed:
        os._exit(1)


def check_bitmap_fits(grid: Grid, options: Options, extra: int = 0) -> None:
    """Raise :class:`~nopath.exceptions.GridTooLargeError` unless the shared bitmap, the
    detector's own arrays and ``extra`` more bytes per cell for ``grid`` fit in memory."""
    grid.check_fits(2 + (4 if options.strategy == "paper" else 1) + extra, what="shared C-space bitmap")


class WorkerError(RuntimeError):
    """The detector process failed: an unexpected exception in it (``crashed``), or it died.

    Attributes:
        crashed: ``True`` for an exception inside the worker (an internal error), ``False``
            for a process that died without a word (killed, out of memory, ...).
    """

    def __init__(self, message: str, crashed: bool):
        super().__init__(message)
        self.crashed = crashed


class _Launch:
    """Starts a process on a thread: ``Process.start()`` waits for the fork server (seconds
    while it imports nopath), and RRT-Connect should not. A launch cancelled before the
    start returned ends the process as soon as it exists."""

    def __init__(self, proc: BaseProcess, child_conn: Connection):
        self.proc = proc
        #: Whether ending the process asks it to quit first: not while a query runs (the
        #: process reads the request only once the query has stopped).
        self.ask_quit = True
        self._child_conn = child_conn
        self._lock = threading.Lock()
        self.started = False
        self.cancelled = False
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, name="nopath-detector-launch", daemon=True)
        self.thread.start()

    def _run(self) -> None:
        try:
            self.proc.start()
        except BaseException as exc:  # noqa: BLE001 - the fork server ended first (shutdown): reported as died
            self.error = exc
            return
        finally:
            self._child_conn.close()
        with self._lock:
            self.started = True
            cancelled = self.cancelled
        if cancelled:
            _end_process(self.proc, None, ask=False)

    def cancel(self) -> bool:
        """Whether the process has started (the caller ends it); if not, it is ended once it has."""
        with self._lock:
            self.cancelled = True
            return self.started

    def wait(self, timeout: float = 60.0) -> bool:
        """Wait for the start; whether the process was started."""
        self.thread.join(timeout)
        return self.started


def _end_process(proc: BaseProcess, conn: Connection | None, *, ask: bool) -> None:
    """End the worker process: ask it to quit first (``ask``), then terminate, then kill."""
    if ask and conn is not None and proc.is_alive():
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


def _cleanup(launch: _Launch, shms: Sequence[shared_memory.SharedMemory], conn: Connection) -> None:
    """End the process, close the pipe, and close and unlink the shared memory (the finaliser).

    Never waits for a start still in progress: that process is ended once it exists, and
    finds its shared memory gone (it then exits at once, having written nothing).
    """
    try:
        if launch.cancel():
            _end_process(launch.proc, conn, ask=launch.ask_quit)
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

    The cheap polls (:meth:`ready`, :meth:`done`, :meth:`decided`, :meth:`settled`,
    :meth:`failure`) may be called from any thread and never block; queries
    (:meth:`submit`, :meth:`result`, :meth:`stop`, ...) come from one thread.

    The process starts in the background; until it says it is ready (:meth:`ready`) no
    query runs in it, so the caller may work on :attr:`state` itself meanwhile (the race
    does: :func:`nopath.planning.race.race`). A process that dies or fails is reported by
    :meth:`failure`, never by a hang; :meth:`restart` starts a fresh one on the same memory.
    """

    def __init__(self, scene: Scene, grid: Grid, options: Options = Options(), state: np.ndarray | None = None,
                 reduce: bool | None = None):
        from nopath.levels import uses_ladder

        if options.threads is None:
            options = dataclasses.replace(options, threads=1)
        self.reduce = uses_ladder(grid.ndim, reduce)
        if self.reduce and state is not None:
            raise ValueError("a reducing worker keeps no full-grid state; pass state=None")
        if not self.reduce:
            check_bitmap_fits(grid, options)
        self.grid = grid
        self.options = options
        self._rebuild_args = scene.rebuild_args()
        self.state: np.ndarray | None = None
        blocks: list[shared_memory.SharedMemory] = []
        try:
            self._state_shm = shared_memory.SharedMemory(create=True, size=1 if self.reduce else max(1, grid.size))
            blocks.append(self._state_shm)
            self._hints_shm = shared_memory.SharedMemory(create=True, size=HintRing.nbytes())
            blocks.append(self._hints_shm)
            if not self.reduce:
                self.state = np.ndarray(grid.shape, dtype=np.uint8, buffer=self._state_shm.buf)
                self.state[...] = 0 if state is None else state
            self.hints = HintRing(cast(memoryview, self._hints_shm.buf))  # None only once closed
            self.hints.array[:] = 0
            self.hints_sent = 0
            # One reader of the pipe at a time: two threads polling it at once (a watcher
            # thread calling ready() while the race polls it) could each see the same
            # message waiting, and the one that lost it would block in recv() for good.
            self._reading = threading.RLock()
            self._start()
        except BaseException:  # Ctrl-C or an error while setting up: free what was made so far
            self._abandon(blocks)
            raise

    def _abandon(self, blocks: Sequence[shared_memory.SharedMemory]) -> None:
        """Undo a set-up that did not finish: end the process if it started, free the memory."""
        finalizer = getattr(self, "_finalizer", None)
        if finalizer is not None:
            finalizer()  # ends the process, closes and unlinks both blocks
            return
        self.state = None  # drop the views on the blocks before closing them
        self.__dict__.pop("hints", None)
        for shm in blocks:
            try:
                shm.close()
            except BufferError:  # pragma: no cover - a view is still alive; unlink anyway
                pass
            shm.unlink()

    def _start(self) -> None:
        if threading.current_thread() is threading.main_thread():
            warm_up()  # a server started here ignores Ctrl-C (see nopath.planning.forkserver)
        ctx = _context()
        self._conn, child = ctx.Pipe()
        self._stop = ctx.Value("q", 0, lock=False)  # the worker stops query q once this reaches q
        self._proc = ctx.Process(
            target=_worker_main, name="nopath-detector", daemon=True,
            args=(child, self._rebuild_args, self.grid, self.options, self._state_shm.name,
                  self._hints_shm.name, self._stop, self.reduce),
        )
        # Queries sent before the process is up wait in the pipe.
        self._launch = _Launch(self._proc, child)
        self._finalizer = weakref.finalize(self, _cleanup, self._launch, (self._state_shm, self._hints_shm),
                                           self._conn)
        self._ready = False
        self._busy = False
        self._unsettled = 0  # id of a stopped query that may still run (see stop()), else 0
        self._qid = 0
        self._pending: tuple[str, Any] | None = None
        self._failure: WorkerError | None = None

    @property
    def pid(self) -> int | None:
        """The worker process's id (waits for its start)."""
        self._launch.wait()
        return self._proc.pid

    @property
    def shm_names(self) -> tuple[str, str]:
        """Names of the shared-memory blocks: ``(bitmap state, hint ring)``."""
        return self._state_shm.name, self._hints_shm.name

    def _died(self) -> WorkerError:
        """The failure of a process whose pipe has closed: its exit code or signal."""
        if self._launch.error is not None:
            return WorkerError(f"detector process could not start ({type(self._launch.error).__name__})", False)
        # the fork server reports the exit status once it has reaped the child: on a loaded
        # machine that can take a moment after the pipe closed
        self._proc.join(DEATH_REPORT_S)
        code = self._proc.exitcode
        if code is not None and code < 0:
            return WorkerError(f"detector process died (signal {-code})", False)
        if code is None:
            return WorkerError("detector process ended (its exit status did not arrive within "
                               f"{DEATH_REPORT_S:g} s)", False)
        return WorkerError(f"detector process exited (code {code})", False)

    def _recv(self, timeout: float | None = None) -> tuple[str, int, Any] | None:
        """The next message ``(kind, id, payload)``, or ``None`` after ``timeout`` s.

        Raises:
            WorkerError: The process has failed (recorded for :meth:`failure`).
        """
        if self._failure is not None:
            raise self._failure
        try:
            if timeout is not None and not self._conn.poll(timeout):
                return None
            msg = cast("tuple[str, int, Any]", self._conn.recv())
        except (EOFError, OSError):
            self._failure = self._died()
            raise self._failure from None
        if msg[0] == "crash":
            self._failure = WorkerError(f"detector process failed: {msg[2]}", True)
            self._proc.join(1.0)
            raise self._failure
        return msg

    def _poll(self, timeout: float = 0.0) -> bool:
        """Whether the answer to the current request is waiting (stale messages are dropped)."""
        with self._reading:
            return self._poll_locked(timeout)

    def _poll_locked(self, timeout: float) -> bool:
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

    def ready(self) -> bool:
        """Whether the process is up and reads queries (cheap: polls a pipe; never raises).

        Until then no query runs in it and nothing writes :attr:`state` from that side,
        unless a query was submitted (or a stopped one is still unsettled).
        """
        if not self._ready:
            self._drain()
        return self._ready

    def _drain(self) -> None:
        """Read the messages waiting in the pipe (never raises: a failure is recorded; never
        blocks: while another thread reads the pipe, that thread takes the messages)."""
        if not self._reading.acquire(blocking=False):
            return
        try:
            self._poll_locked(0.0)
        except WorkerError:
            pass
        finally:
            self._reading.release()

    @property
    def quiet(self) -> bool:
        """Whether no query of this worker runs or may still run (nothing of it writes :attr:`state`)."""
        return not self._busy and not self._unsettled

    def failure(self) -> WorkerError | None:
        """Why the process failed or died, or ``None`` while it works (never raises)."""
        if self._failure is None:
            if self._launch.error is not None:
                self._failure = self._died()
            else:
                self._drain()
        return self._failure

    def push_hint(self, cell: int) -> None:
        """Queue a cell whose centre the worker should check next."""
        self.hints.push(cell)
        self.hints_sent += 1

    def submit(self, start: Sequence[float] | np.ndarray, goal: Sequence[float] | np.ndarray,
               timeout: float) -> None:
        """Start a query without waiting (the worker may still be starting up).

        :meth:`done` says when its answer is ready.

        Raises:
            WorkerError: The process has failed (see :meth:`restart`).
        """
        if self._failure is not None:
            raise self._failure
        self._qid += 1
        self._pending = None
        try:
            self._conn.send(("query", self._qid, np.asarray(start, float), np.asarray(goal, float), float(timeout)))
        except OSError:
            self._failure = self._died()
            raise self._failure from None
        self._busy = True

    def done(self) -> bool:
        """Whether the running query has an answer (cheap: polls a pipe).

        Never raises (OMPL calls it from C++): a dead worker reads as not done, and
        :meth:`result` then raises; :meth:`settled` is true for it.
        """
        if not self._busy:
            return False
        try:
            return self._poll()
        except WorkerError:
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

    def settled(self) -> bool:
        """Whether the running query ends a race: a decisive answer, a refusal (bad input),
        or a failed process. Never raises; OMPL's termination condition polls it."""
        if self.decided():
            return True
        if self._pending is not None and self._pending[0] == "error":
            return True
        return self._busy and self.failure() is not None

    def result(self, timeout: float | None = None) -> Result:
        """The running query's :class:`~nopath.verdict.Result` (blocks up to ``timeout`` s).

        Raises:
            TimeoutError: No answer within ``timeout`` s.
            NopathError: The worker refused the query (e.g. ``ConfigurationError``).
            WorkerError: The worker process failed or died.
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
        if self.failure() is not None:
            self._busy = False
            return None
        self._stop.value = self._qid
        if not self._ready:
            # Still starting up: the query will stop at its first batch; its late answer
            # is dropped as stale. Killing would only cost a restart, but until then the
            # process may still write (true) cells for the current obstacles: see halt().
            self._busy = False
            self._unsettled = self._qid
            return None
        try:
            msg = self._take(grace)
        except WorkerError:
            self._busy = False
            return None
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
            self._restart(wait=True)
            return
        self.stop(grace)

    def restart(self) -> None:
        """End the process (if it still runs) and start a fresh one on the same shared memory.

        After a :class:`WorkerError`: the new process answers the next query.
        """
        self._restart(wait=True)

    def _restart(self, wait: bool = False) -> None:
        """A fresh process. ``wait``: the old one has surely ended on return (else a start
        still in progress is ended once it exists; it has no query to run)."""
        self._finalizer.detach()
        if wait:
            self._launch.wait()
        if self._launch.cancel():
            _end_process(self._proc, self._conn, ask=False)
        self._conn.close()
        self._start()

    def set_obstacles(self, obstacles: Sequence[Obstacle]) -> None:
        """Give the worker a new obstacle list (the caller resets the bitmap as needed)."""
        self._rebuild_args = self._rebuild_args[:3] + (tuple(obstacles),)
        if self._failure is not None:
            self._restart(wait=True)  # the fresh process builds the new obstacles itself
            return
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
        """Whether the worker process is running (waits for its start)."""
        if not self._launch.wait():
            return False
        return self._proc.is_alive()

    def close(self) -> None:
        """End the process and free the shared memory (idempotent; never waits for a start, nor
        for a running query to stop: that process is terminated)."""
        self._launch.ask_quit = self.quiet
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
