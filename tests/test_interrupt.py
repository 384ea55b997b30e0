"""Issue 13: Ctrl-C (SIGINT) at any moment of ``nopath solve`` prints exactly one line,
``nopath: interrupted``, exits with 130, and leaves no child process traceback and no
shared-memory block behind.

The delays run from the imports (0.5 s) through the fork server's start and the race.
The first ~0.1 s of a run here (more on a loaded machine) is the interpreter's own
start-up (``site`` and the venv's ``.pth`` files) and ``import signal``, before nopath
can install its handler: a SIGINT there is Python's to report, so no delay is that short."""

import glob
import os
import signal
import subprocess
import sys
import time

import pytest

from bundled import ROOT

WALL4 = ROOT / "data" / "scenes" / "wall4.yaml"


def _shm_blocks() -> set[str]:
    return set(glob.glob("/dev/shm/psm_*"))


def _leaked(blocks: set[str]) -> set[str]:
    """The blocks no running process maps (others on this machine create blocks of their own)."""
    mapped = set()
    for maps in glob.glob("/proc/[0-9]*/maps"):
        try:
            with open(maps, encoding="utf-8", errors="replace") as fh:
                text = fh.read()
        except OSError:
            continue
        mapped |= {b for b in blocks if b in text}
    return {b for b in blocks if b not in mapped and os.path.exists(b)}


def _orphan_servers() -> set[int]:
    """Fork servers of this worktree's sources (their command line names its path) whose
    parent has gone (a run that did not end its server leaves it to init)."""
    pids = set()
    for d in glob.glob("/proc/[0-9]*"):
        try:
            with open(d + "/cmdline", "rb") as fh:
                cmd = fh.read().decode(errors="replace")
            with open(d + "/stat", encoding="ascii") as fh:
                ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        if "multiprocessing.forkserver" in cmd and str(ROOT / "src") in cmd and ppid == 1:
            pids.add(int(d.rsplit("/", 1)[1]))
    return pids


@pytest.mark.parametrize("group", [False, True], ids=["parent", "terminal"])
@pytest.mark.parametrize("delay", [0.5, 0.8, 1.5, 3.0, 4.5, 6.0, 10.0])
def test_ctrl_c_prints_one_line_and_cleans_up(delay, group):
    """``terminal``: SIGINT to the whole process group, as Ctrl-C at a terminal sends it (the
    fork server and the worker get it too); ``parent``: to the nopath process alone."""
    before, servers = _shm_blocks(), _orphan_servers()
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    # wall4 at 120^4: neither side decides within the longest delay, even on a quiet machine
    proc = subprocess.Popen([sys.executable, "-m", "nopath.cli", "solve", str(WALL4), "--resolution", "120"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, cwd=ROOT,
                            start_new_session=group)
    time.sleep(delay)
    assert proc.poll() is None, "the run ended before the interrupt: the test needs a slower query"
    if group:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert err.decode() == "nopath: interrupted\n", err.decode()
    assert proc.returncode == 130 and out == b""
    time.sleep(0.2)
    assert not _leaked(_shm_blocks() - before)
    assert not (_orphan_servers() - servers)  # the run's fork server ended with it


def _run_script(code: str, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env,
                          timeout=60)


_DURING_IMPORT = """
import os, signal, sys, time
from nopath import cli
sys.path.insert(0, sys.argv[1])
signal.signal(signal.SIGINT, cli._interrupt)
try:
    import slow_module
    print("imported", slow_module.DONE)
    time.sleep(5)
    print("not interrupted")
except KeyboardInterrupt:
    print("interrupted after", sys.modules.get("slow_module") is not None)
"""


def test_ctrl_c_during_an_import_waits_for_the_import(tmp_path):
    """A SIGINT that arrives while a module's body runs is raised once the import has returned
    (inside OMPL's nanobind initialisation a raise aborts the process), and not lost."""
    (tmp_path / "slow_module.py").write_text(
        "import os, signal, time\n"
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "end = time.perf_counter() + 0.2\n"
        "while time.perf_counter() < end:\n"
        "    pass\n"
        "DONE = True\n")
    run = _run_script(_DURING_IMPORT, str(tmp_path))
    assert run.returncode == 0, run.stderr
    assert run.stdout.split("\n")[:2] == ["imported True", "interrupted after True"], run.stdout


_DURING_OMPL = """
import os, signal, sys, threading
import numpy, pinocchio
from nopath import cli
signal.signal(signal.SIGINT, cli._interrupt)
threading.Timer(float(sys.argv[1]), os.kill, (os.getpid(), signal.SIGINT)).start()
try:
    import ompl.base, ompl.geometric
    threading.Event().wait(5)
    print("not interrupted")
except KeyboardInterrupt:
    print("interrupted")
"""


@pytest.mark.parametrize("delay", [0.004, 0.01, 0.016, 0.022, 0.028, 0.034])
def test_ctrl_c_during_the_ompl_import(delay):
    """The real case: OMPL's import takes about 40 ms here; a SIGINT raised inside its module
    initialisation used to end the process with ``terminate called after throwing an instance
    of 'nanobind::python_error'``."""
    run = _run_script(_DURING_OMPL, str(delay))
    assert run.returncode == 0 and run.stdout == "interrupted\n", (run.returncode, run.stdout, run.stderr[-500:])


_DURING_LLVMLITE = """
import importlib.util, os, signal, sys, time
from nopath import cli
spec = importlib.util.spec_from_file_location("part", sys.argv[1])
part = importlib.util.module_from_spec(spec)
spec.loader.exec_module(part)
signal.signal(signal.SIGINT, cli._interrupt)
try:
    done = part.build()
    print("built", done)
    time.sleep(5)
    print("not interrupted")
except KeyboardInterrupt:
    print("interrupted after", part.STATE)
"""


def test_ctrl_c_in_llvmlite_or_numba_code_waits_for_it_to_return(tmp_path):
    """Raised inside llvmlite (numba loading a kernel) the interrupt left a half-made object
    whose finaliser printed a traceback (CI, 0.5-parent): it is held back until that code
    returns. A module whose path holds ``/llvmlite/`` stands in for it."""
    folder = tmp_path / "llvmlite"
    folder.mkdir()
    (folder / "part.py").write_text(
        "import os, signal, time\n"
        "STATE = 'started'\n"
        "def build():\n"
        "    global STATE\n"
        "    os.kill(os.getpid(), signal.SIGINT)\n"
        "    end = time.perf_counter() + 0.2\n"
        "    while time.perf_counter() < end:\n"
        "        pass\n"
        "    STATE = 'finished'\n"
        "    return True\n")
    run = _run_script(_DURING_LLVMLITE, str(folder / "part.py"))
    assert run.returncode == 0, run.stderr
    assert run.stdout.split("\n")[:2] == ["built True", "interrupted after finished"], run.stdout


def test_after_ctrl_c_finalisers_print_nothing(capsys):
    """What a finaliser reports after the interrupt (an object it left half-made) is not
    printed; before it, the usual hook prints it."""
    from nopath import cli

    class HalfMade:
        def __del__(self):
            raise AttributeError("'PassBuilder' object has no attribute '_as_parameter_'")

    caught = []
    hook, sys.unraisablehook = sys.unraisablehook, caught.append
    try:
        HalfMade()  # its finaliser runs at once: the hook gets the interpreter's own record
    finally:
        sys.unraisablehook = hook
    (info,) = caught
    cli._interrupted.set()
    try:
        cli._unraisable(info)
    finally:
        cli._interrupted.clear()
    assert capsys.readouterr().err == ""
    cli._unraisable(info)
    assert "_as_parameter_" in capsys.readouterr().err
