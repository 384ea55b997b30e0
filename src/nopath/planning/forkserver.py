"""The one fork server that every nopath child process starts from.

OMPL's Python bindings never release the GIL, so the detector runs beside
RRT-Connect in another process (:mod:`nopath.planning.worker`), and the benchmark
harness runs each trial in a child of its own. Both fork from this one server,
configured here only: forking a process that has already run OpenMP code
(Pinocchio's parallel checks) can hang the child, while the server has run none.
The server imports :data:`PRELOAD` once, which loads the detector's numba kernels
(:mod:`nopath.planning.worker_preload`), so every child starts warm.
"""

from __future__ import annotations

import multiprocessing as mp
from multiprocessing import forkserver
from multiprocessing.context import ForkServerContext

__all__ = ["PRELOAD", "context", "warm_up"]

#: Modules the server imports before it forks its first child.
PRELOAD = ("nopath.planning.worker", "nopath.model.scene", "nopath.planning.worker_preload")

_CONTEXT: ForkServerContext | None = None


def context() -> ForkServerContext:
    """The multiprocessing context of the fork server (configured on first use)."""
    global _CONTEXT
    if _CONTEXT is None:
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(list(PRELOAD))
        _CONTEXT = ctx
    return _CONTEXT


def warm_up() -> None:
    """Start the fork server now (it imports :data:`PRELOAD`; children fork from it later)."""
    context()
    forkserver.ensure_running()
