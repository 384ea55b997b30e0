"""Child processes of ``nopath bench``: every measured trial runs in one of its own.

:func:`in_child` starts a task (a module-level function) from nopath's one fork server
(:func:`nopath.planning.forkserver.context`): a fresh process, so no OpenMP state of
the parent is forked, and OMPL's process-wide seed can be set once per task. The
server has already imported the detector and loaded its numba kernels
(:mod:`nopath.planning.worker_preload`). :func:`in_child` waits for the answer and
re-raises the task's errors as :class:`BenchError`.

**Peak memory** (:class:`PeakMemory`). Before each trial the child resets its kernel
high-water mark of resident memory (``echo 5 > /proc/self/clear_refs``, Linux) and
reads its resident set ``VmRSS``; after the trial it reads ``VmHWM``. ``peak_rss_mb``
is the difference: the most memory the trial held at once beyond what the process
held before it (scene, robot model, imported libraries), C++ and numba allocations
included. Where ``clear_refs`` cannot be written, the child's ``ru_maxrss`` minus its
resident set before the first trial is reported instead (``peak_method``
``"ru_maxrss"``), which is exact for the first trial of a task and an upper bound
(never an underestimate) for the trials after it.
"""

from __future__ import annotations

import logging
import resource
import traceback
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any, Callable

from nopath.exceptions import NopathError
from nopath.planning.forkserver import context

__all__ = ["BenchError", "PeakMemory", "in_child"]

log = logging.getLogger(__name__)


class BenchError(NopathError, RuntimeError):
    """A benchmark task failed, or its child process died."""


def _child_entry(conn: Connection, fn: Callable, args: tuple) -> None:
    """The child's body: send ``fn(*args)``, or the exception it raised, to the parent."""
    try:
        conn.send(("ok", fn(*args)))
    except BaseException as exc:  # report everything to the parent, which re-raises
        conn.send(("error", f"{type(exc).__name__}: {exc}", traceback.format_exc()))
    finally:
        conn.close()


def _answer(fn: Callable, proc: BaseProcess, parent: Connection, limit: float | None) -> tuple:
    """The child's message; the child is joined (killed if it lingers) either way."""
    try:
        if not parent.poll(limit):
            raise BenchError(f"task {fn.__name__} passed its limit of {limit:g} s and was stopped")
        try:
            return parent.recv()
        except EOFError:
            proc.join(5.0)
            raise BenchError(f"task {fn.__name__} died (exit code {proc.exitcode})") from None
    finally:
        parent.close()
        proc.join(5.0)
        if proc.is_alive():
            proc.kill()
            proc.join()


def in_child(fn: Callable, *args: Any, limit: float | None = None) -> Any:
    """Run ``fn(*args)`` in a fresh child process and return its result.

    Args:
        fn: A module-level function (it is sent to the child by name).
        args: Picklable arguments.
        limit: Wall-clock limit (s) after which the child is killed.

    Raises:
        BenchError: The task raised (its message is passed on), died, or passed ``limit``.
    """
    ctx = context()
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child_entry, args=(child, fn, args), name=f"nopath-bench-{fn.__name__}")
    proc.start()
    child.close()
    msg = _answer(fn, proc, parent, limit)
    if msg[0] == "error":
        log.debug("task %s failed in the child:\n%s", fn.__name__, msg[2])
        raise BenchError(f"task {fn.__name__} failed: {msg[1]}")
    return msg[1]


def _status_kb(key: str) -> int | None:
    """A ``kB`` field of ``/proc/self/status`` (``VmRSS``, ``VmHWM``), or ``None``."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def _clear_refs() -> bool:
    """Reset the kernel's resident high-water mark of this process; whether that worked."""
    try:
        with open("/proc/self/clear_refs", "w", encoding="ascii") as fh:
            fh.write("5")
    except OSError:
        return False
    return True


class PeakMemory:
    """Peak resident memory of one trial beyond the resident set before it (see the module docstring).

    Use one instance per task, ``with peak:`` around each trial, then :meth:`record`.

    Attributes:
        method: ``"VmHWM"`` or ``"ru_maxrss"`` (where ``clear_refs`` cannot be written).
        mb: The last trial's peak (MB).
    """

    def __init__(self) -> None:
        self.method = "VmHWM" if _clear_refs() else "ru_maxrss"
        self.base_kb = _status_kb("VmRSS") or resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        self.before_kb = self.base_kb
        self.mb = 0.0

    def __enter__(self) -> "PeakMemory":
        if self.method == "VmHWM":
            _clear_refs()
            self.before_kb = _status_kb("VmRSS") or 0
        else:
            self.before_kb = self.base_kb
        return self

    def __exit__(self, *exc: object) -> None:
        peak = (_status_kb("VmHWM") if self.method == "VmHWM" else None) or \
            resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        self.mb = max(0, peak - self.before_kb) / 1024.0

    def record(self, out: dict) -> dict:
        """``out`` with ``peak_rss_mb`` and ``peak_method`` of the last trial added."""
        out["peak_rss_mb"] = round(self.mb, 2)
        out["peak_method"] = self.method
        return out
