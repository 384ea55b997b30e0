"""The console script's exit (:func:`nopath.cli.console`): the exit handlers run and the output
is flushed, although the interpreter's own teardown is skipped (``os._exit``)."""

import json
import os
import subprocess
import sys
import time

from bundled import ROOT, TORUS

_CONSOLE = """
import atexit, pathlib, sys
marker = pathlib.Path(sys.argv[1])
atexit.register(lambda: marker.write_text("exit handlers ran"))
sys.argv = ["nopath"] + sys.argv[2:]
from nopath.cli import console
console()
"""


def _console(*argv: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-c", _CONSOLE, *argv], capture_output=True, text=True, env=env,
                          timeout=300)


def test_the_console_runs_the_exit_handlers_and_flushes_its_answer(tmp_path):
    marker = tmp_path / "marker"
    out = _console(str(marker), "check", str(TORUS), "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["verdict"] == "infeasible"  # block-buffered into a pipe: flushed at exit
    assert marker.read_text() == "exit handlers ran"


def test_the_console_keeps_the_exit_code_of_bad_input(tmp_path):
    marker = tmp_path / "marker"
    out = _console(str(marker), "check", str(tmp_path / "missing.yaml"))
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.startswith("nopath: error: ") and out.stderr.count("\n") == 1
    assert marker.read_text() == "exit handlers ran"


_SWALLOWED = r"""
import os, signal, sys, time
import nopath.cli as cli

class Finalised:
    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C arrives while a finaliser runs
        for _ in range(100000):
            pass

def run(argv):
    Finalised()
    time.sleep(5)  # the command goes on: only a delivered interrupt ends it early
    print("finished")
    return 0

cli._run = run
sys.exit(cli.main([]))
"""


def test_a_ctrl_c_swallowed_by_a_finaliser_still_interrupts():
    """A KeyboardInterrupt raised inside ``__del__`` (llvmlite's, while numba loads) is
    printed as "Exception ignored" and lost; the CLI delivers it again."""
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", _SWALLOWED], capture_output=True, text=True, timeout=60)
    assert p.returncode == 130, p.stderr
    assert p.stderr == "nopath: interrupted\n"
    assert "finished" not in p.stdout
    assert time.perf_counter() - t0 < 4.5


def test_a_fresh_solve_loads_the_detector_kernels_before_its_time_limit():
    """A race on a small robot runs its first detector slice (0.3 s) in the solve process.
    Its numba kernels are start-up, as for check: loaded inside the slice, they took 1.5 to
    1.9 s of a 2 s limit, and S2 came back unknown."""
    p = subprocess.run([sys.executable, "-m", "nopath.cli", "solve", str(ROOT / "data" / "scenes" / "s2.yaml"),
                        "--time-limit", "1", "--json"], capture_output=True, text=True, timeout=120)
    answer = json.loads(p.stdout)
    assert (answer["verdict"], answer["winner"]) == ("infeasible", "nopath"), answer["reason"]
    assert answer["head_start_s"] < 0.6
