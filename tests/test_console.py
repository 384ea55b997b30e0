"""The console script's exit (:func:`nopath.cli.console`): the exit handlers run and the output
is flushed, although the interpreter's own teardown is skipped (``os._exit``)."""

import json
import os
import subprocess
import sys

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
