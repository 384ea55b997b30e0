"""The one fork server that every nopath child process starts from.

OMPL's Python bindings never release the GIL, so the detector runs beside
RRT-Connect in another process (:mod:`nopath.planning.worker`), and the benchmark
harness runs each trial in a child of its own. Both fork from this one server,
configured here only: forking a process that has already run OpenMP code
(Pinocchio's parallel checks) can hang the child, while the server has run none.
The server imports :data:`PRELOAD` once, which loads the detector's numba kernels
(:mod:`nopath.planning.worker_preload`), so every child starts warm.

Ctrl-C: the server and every child it forks ignore ``SIGINT`` from their first
instruction on (:func:`warm_up` starts the server with ``SIGINT`` ignored, and an
ignored signal stays ignored across ``exec``), so a Ctrl-C at the terminal reaches
only the parent, which ends them. :func:`shutdown` ends a server that is no longer
wanted, even one still importing :data:`PRELOAD`.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import signal
import threading
from multiprocessing import forkserver
from multiprocessing.context import ForkServerContext
from typing import Any

__all__ = ["PRELOAD", "context", "server_pid", "set_priming", "shutdown", "warm_up"]

log = logging.getLogger(__name__)

#: Modules the server imports before it forks its first child: the worker, the scene and
#: the ladder with the detector (which the worker imports only when it proves, so that a
#: race's parent does not load them); the last one loads every detector kernel (see
#: :func:`set_priming`).
PRELOAD = ("nopath.planning.worker", "nopath.model.scene", "nopath.quotient", "nopath.planning.worker_preload")

_CONTEXT: ForkServerContext | None = None
_PRIMING = True


def _preload() -> list[str]:
    return list(PRELOAD if _PRIMING else PRELOAD[:-1])


def context() -> ForkServerContext:
    """The multiprocessing context of the fork server (configured on first use)."""
    global _CONTEXT
    if _CONTEXT is None:
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(_preload())
        _CONTEXT = ctx
    return _CONTEXT


def set_priming(prime: bool) -> None:
    """Whether a server started from now on loads every detector kernel before its first fork
    (:mod:`nopath.planning.worker_preload`; the default).

    Priming pays when many children fork from one server (the harness, restarted
    workers); a process that starts one worker and exits (``nopath solve``) is quicker
    without it, because its worker loads only the kernels its query uses.
    """
    global _PRIMING
    _PRIMING = bool(prime)
    if _CONTEXT is not None:
        _CONTEXT.set_forkserver_preload(_preload())


def warm_up() -> None:
    """Start the fork server now (it imports :data:`PRELOAD`; children fork from it later).

    Called from the main thread, the server starts with ``SIGINT`` ignored, so neither it
    nor its children print a ``KeyboardInterrupt`` traceback on Ctrl-C. Returns at once:
    the server imports in the background, and the first child's start waits for it.
    """
    context()
    if threading.current_thread() is not threading.main_thread():
        forkserver.ensure_running()
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, previous)


def server_pid() -> int | None:
    """The process id of the fork server this process started, or ``None``."""
    pid: int | None = getattr(forkserver._forkserver, "_forkserver_pid", None)
    return pid


def shutdown() -> None:
    """End the fork server this process started (``SIGKILL``), if any, and forget it.

    For a process that is about to exit (``nopath solve``): a server still importing
    :data:`PRELOAD` would otherwise run on for seconds after its parent, holding the
    terminal's output open. Children forked from it earlier keep running, but their
    exit codes are lost, so end them first. A later :func:`warm_up` starts a new server.
    """
    server: Any = forkserver._forkserver  # its fields are private: no stubs
    with server._lock:
        pid = server._forkserver_pid
        if pid is None:
            return
        try:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        except (ProcessLookupError, ChildProcessError):
            pass
        if server._forkserver_alive_fd is not None:
            os.close(server._forkserver_alive_fd)
        server._forkserver_address = None
        server._forkserver_alive_fd = None
        server._forkserver_pid = None
    log.debug("fork server %d ended", pid)
