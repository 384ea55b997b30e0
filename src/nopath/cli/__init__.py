"""The ``nopath`` command line: ``check``, ``solve``, ``plot``, ``resolution`` and ``bench``.

One module per subcommand, each with ``add_arguments(parser)`` and ``run(args) ->
exit code``. The library logs; only this package (and the harness) prints.

Exit codes: 0 a verdict was reached (infeasible or feasible), 3 unknown (time ran
out, or the grid is too coarse), 2 bad input, 1 an internal error (one line on
stderr), 130 interrupted.

Ctrl-C at any moment prints one line, ``nopath: interrupted``, and exits with 130:
while the command line is still importing (run as the ``nopath`` script or
``python -m nopath.cli``) the process just exits; afterwards the first Ctrl-C
raises ``KeyboardInterrupt`` and later ones are ignored, so that the clean-up (child
processes, shared memory) completes. A Ctrl-C that lands while a module is being
imported (the subcommands import OMPL, numba and Pinocchio lazily), or while numba or
llvmlite code runs (loading a compiled kernel), is held back until that code has
returned: raised inside an extension module's initialisation (OMPL's nanobind module runs
Python code while it builds its enums) it aborts the process with a C++ ``terminate``, and
inside llvmlite it leaves half-made objects whose finalisers print tracebacks. Once
interrupted, what finalisers still report is not printed. Child processes ignore Ctrl-C
(:mod:`nopath.planning.forkserver`).
"""

from __future__ import annotations

import os
import signal
import sys
from types import FrameType
from typing import NoReturn


def _interrupted_while_importing(signum: int, frame: FrameType | None) -> None:
    """Ctrl-C before :func:`main` runs: nothing to clean up yet."""
    sys.stderr.write("nopath: interrupted\n")
    sys.stderr.flush()
    os._exit(130)


# Run as a program (``python -m nopath.cli`` sets argv[0] to "-m" while it imports the
# package; the console script is named nopath): the imports below take a while.
if sys.argv and (sys.argv[0] == "-m" or os.path.basename(sys.argv[0]) == "nopath") \
        and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
    signal.signal(signal.SIGINT, _interrupted_while_importing)

import argparse  # noqa: E402 - after the Ctrl-C handler
import atexit  # noqa: E402
import importlib  # noqa: E402
import logging  # noqa: E402
import threading  # noqa: E402

from nopath.cli.common import EXIT_BAD_INPUT  # noqa: E402
from nopath.exceptions import NopathError  # noqa: E402

__all__ = ["EXIT_INTERNAL", "EXIT_INTERRUPTED", "console", "main"]

#: An internal error (a bug: one line on stderr naming what failed); Ctrl-C.
EXIT_INTERNAL, EXIT_INTERRUPTED = 1, 130

#: Subcommand -> (module with ``add_arguments`` and ``run``, help line).
COMMANDS = {
    "check": ("nopath.cli.check", "run the infeasibility detector (paper, Algorithm 1) on a scene"),
    "solve": ("nopath.cli.solve", "race RRT-Connect against the detector (paper, Algorithm 6)"),
    "plot": ("nopath.cli.plot", "draw a scene: C-space (or a 2-D slice through the start) and workspace"),
    "resolution": ("nopath.cli.resolution", "delta* (paper, Algorithm 4 and eq. delta_star) and the grid it implies"),
    "verify": ("nopath.cli.verify", "re-check a certificate (nopath check --certify --certificate) independently"),
    "bench": ("nopath.bench", "benchmark harness: tables side by side with the paper"),
    "import": ("nopath.cli.importer", "write a nopath scene from a MoveIt PlanningScene and MotionPlanRequest"),
}


def _command(argv: list[str]) -> str | None:
    """The subcommand named on the command line (the first word that is not an option), if known."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def _parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser; with ``only``, just that subcommand's arguments are loaded (its
    module imported), the others are listed by name and help line."""
    p = argparse.ArgumentParser(prog="nopath", description="Prove that a motion plan does not exist, or find one.")
    p.add_argument("-v", "--verbose", action="store_true", help="log what the library does")
    sub = p.add_subparsers(dest="command", required=True)
    for name, (module, help_line) in COMMANDS.items():
        sp = sub.add_parser(name, help=help_line)
        if only is None or name == only:
            importlib.import_module(module).add_arguments(sp)
    return p


_interrupted = threading.Event()
_redelivery = threading.Lock()  # held while a Ctrl-C waits to be sent again

#: Delay before a Ctrl-C held back (an import) or swallowed (a finaliser) is sent again (s).
REDELIVER_S = 0.01


#: Code an exception must not be raised into (see the module docstring): imports, and the
#: numba and llvmlite packages.
_HOLD_IN = ("<frozen importlib",)
_HOLD_PACKAGES = (f"{os.sep}numba{os.sep}", f"{os.sep}llvmlite{os.sep}")


def _held(frame: FrameType | None) -> bool:
    """Whether the main thread, stopped at ``frame``, is inside an import statement or inside
    numba or llvmlite code (a Ctrl-C is then held back)."""
    while frame is not None:
        name = frame.f_code.co_filename
        if name.startswith(_HOLD_IN) or any(p in name for p in _HOLD_PACKAGES):
            return True
        frame = frame.f_back
    return False


def _redeliver() -> None:
    """Send SIGINT to this process again in :data:`REDELIVER_S` (once, however many arrive)."""
    if _redelivery.acquire(blocking=False):
        def again() -> None:
            _redelivery.release()
            os.kill(os.getpid(), signal.SIGINT)
        threading.Timer(REDELIVER_S, again).start()


def _interrupt(signum: int, frame: FrameType | None) -> None:
    """The first Ctrl-C raises ``KeyboardInterrupt``; later ones are ignored (the clean-up runs).

    During an import, or in numba or llvmlite code, it is held back and sent again a moment
    later (see the module's docstring). Raised inside compiled code the exception may come out wrapped (numba's
    dispatcher turns it into a ``SystemError``), so :func:`main` also looks at
    :data:`_interrupted`.
    """
    if _held(frame):
        _redeliver()
        return
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _interrupted.set()
    raise KeyboardInterrupt


def _unraisable(info: "sys.UnraisableHookArgs") -> None:
    """A Ctrl-C that lands in a finaliser (``__del__``: llvmlite's run while numba loads) is
    swallowed there, with an "Exception ignored" traceback: send it again a moment later, once
    the finaliser has returned, so that it reaches :func:`main` and the clean-up runs (one that
    lands in a finaliser again comes back here). After the interrupt, what other finalisers
    report (objects the interrupt left half-made) is not printed: the run ends with one
    line. Anything else goes to the usual hook."""
    if (info.exc_type is not None and issubclass(info.exc_type, KeyboardInterrupt) and _interrupted.is_set()
            and threading.current_thread() is threading.main_thread()):
        signal.signal(signal.SIGINT, _interrupt)
        _redeliver()
        return
    if _interrupted.is_set():
        return
    sys.__unraisablehook__(info)


def _run(argv: list[str]) -> int:
    """Parse ``argv`` and run the subcommand; a nopath error is one line and exit code 2."""
    server = None
    try:
        command = _command(argv)
        if command == "solve":
            from nopath.planning import forkserver

            if forkserver.server_pid() is None:
                server = forkserver  # a server this run starts is ended with it
                forkserver.set_priming(False)  # one worker: it loads the kernels its query needs
        args = _parser(command).parse_args(argv)
        logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                            format="%(levelname)s %(name)s: %(message)s")
        code: int = importlib.import_module(COMMANDS[args.command][0]).run(args)
        return code
    except NopathError as exc:
        print(f"nopath: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        if server is not None:
            server.shutdown()  # one still importing would outlive this process by seconds
            server.set_priming(True)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``nopath`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, _interrupt) if main_thread else None
    previous_hook = sys.unraisablehook
    if main_thread:
        sys.unraisablehook = _unraisable
    _interrupted.clear()
    try:
        try:
            code = _run(argv)
        except BaseException:  # KeyboardInterrupt, raised once at most (see _interrupt), or wrapped
            if not _interrupted.is_set():
                raise
        else:
            if not _interrupted.is_set():  # else a library's bare ``except:`` swallowed it
                return code
        print("nopath: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        sys.unraisablehook = previous_hook
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def console() -> NoReturn:
    """The ``nopath`` console script and ``python -m nopath.cli``: :func:`main`, then exit.

    The process ends with ``os._exit`` once everything is cleaned up (:func:`_exit`):

    * after Ctrl-C: an interrupt that passed through an extension module's import
      (Pinocchio's runs Python code through the C API) leaves a flag set that would make
      the interpreter kill itself with SIGINT at exit instead of returning 130;
    * otherwise after the exit handlers (:mod:`atexit`: multiprocessing's finalisers and
      child processes, logging's flush) have run: the interpreter's own teardown, which
      frees every object of numba, SciPy and Pinocchio one at a time, takes 0.3 to 1.5 s
      of a cold ``nopath solve`` and does nothing the operating system does not.
    """
    code = main()
    if code != EXIT_INTERRUPTED:
        atexit._run_exitfuncs()
    _exit(code)


def _exit(code: int) -> NoReturn:
    """Flush stdout and stderr and end the process with ``code`` at once (120 when the output
    cannot be written, as the interpreter's own exit reports it)."""
    try:
        sys.stdout.flush()
    except (OSError, ValueError):  # a closed pipe (``nopath solve ... | head -c 1``)
        code = code or 120
    try:
        sys.stderr.flush()
    except (OSError, ValueError):
        pass
    os._exit(code)
