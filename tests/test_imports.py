"""A race's parent process does not load the detector's machinery (issue 14).

``nopath solve`` runs RRT-Connect in its own process and the detector in a worker
process; on the quotient ladder (more than five joints) the parent runs no detector at
all. It needs the options, the ladder rule, the memory check of the first level and the
levels' reports, which live in light modules (:mod:`nopath.proof.options`,
:mod:`nopath.levels`); the detector, its strategies (SciPy's ``ndimage`` and ``sparse``),
the ladder's runner and the certifier stay out of it. Each check runs in a fresh
interpreter, since this one has loaded everything.
"""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

from nopath.cspace.grid import Grid
from nopath.levels import LevelReport, NOT_PROVEN
from nopath.verdict import Result, Verdict

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "data" / "scenes"

#: Modules of the detector's machinery that a race's parent must not import.
HEAVY = ("nopath.proof.detector", "nopath.proof.segmentation", "nopath.proof.strategies",
         "nopath.proof.strategies.default", "nopath.quotient", "scipy.ndimage", "scipy.sparse")

#: Python that prints, as the last line on stderr, the heavy modules loaded so far (every
#: ``nopath.certify`` module counts as heavy too).
_REPORT = f"""
import json, sys
heavy = sorted(m for m in sys.modules if m in {HEAVY!r} or m == "nopath.certify" or m.startswith("nopath.certify."))
print("HEAVY " + json.dumps(heavy), file=sys.stderr)
"""


def _python(code: str, timeout: float = 300.0) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT,
                          timeout=timeout)


def _heavy(proc: subprocess.CompletedProcess[str]) -> list[str]:
    lines = [line for line in proc.stderr.splitlines() if line.startswith("HEAVY ")]
    assert lines, f"no report (exit {proc.returncode}): {proc.stderr[-2000:]}"
    heavy: list[str] = json.loads(lines[-1][len("HEAVY "):])
    return heavy


def test_the_race_modules_import_without_the_detector():
    proc = _python("import nopath.cli.solve, nopath.planning.race, nopath.planning.worker\n" + _REPORT)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert _heavy(proc) == []


def test_options_and_the_ladder_rule_need_no_detector():
    """What the parent does before the race: options, the ladder rule, the first level's memory
    check on a 7-joint robot (S8)."""
    code = f"""
from nopath.levels import check_memory, uses_ladder
from nopath.model.scene import load_scene
from nopath.proof.options import DefaultTuning, Options
scene = load_scene({str(SCENES / 's8.yaml')!r})
options = Options(seed=3, timeout=5.0, tuning=DefaultTuning(random_share=0.5))
assert uses_ladder(scene.robot.ndim)
check_memory(scene.robot, scene.obstacles, scene.grid(), options, ladder=True)
""" + _REPORT
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert _heavy(proc) == []


def test_a_ladder_result_from_the_worker_unpickles_without_the_detector(tmp_path):
    """The worker sends its result back pickled; its level reports must name a light module."""
    grid = Grid(("j1", "j2"), (-3.0, -3.0), (3.0, 3.0), (8, 8), (False, False))
    level = Result(Verdict.FEASIBLE, "start and goal connected", (8,), 8)
    report = LevelReport(1, grid, NOT_PROVEN, "joints 1..1: connected", 0.1, 12, 0, level)
    res = Result(Verdict.INFEASIBLE, "joints 1..2 alone cannot join start and goal", (8, 8), 64, proved_at=2,
                 levels=[report])
    path = tmp_path / "result.pickle"
    path.write_bytes(pickle.dumps(res))
    code = f"""
import pickle
import nopath.planning.race
res = pickle.loads(open({str(path)!r}, "rb").read())
assert res.levels[0].to_dict()["verdict"] == "not_proven", res.levels
""" + _REPORT
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert _heavy(proc) == []


def _solve(scene: Path) -> tuple[subprocess.CompletedProcess[str], dict[str, object]]:
    code = f"""
from nopath.cli import main
code = main(["solve", {str(scene)!r}, "--json", "--time-limit", "60"])
print("EXIT", code, file=__import__("sys").stderr)
""" + _REPORT
    proc = _python(code, timeout=240.0)
    out = [line for line in proc.stdout.splitlines() if line.startswith("{")]
    assert proc.returncode == 0 and out, f"exit {proc.returncode}: {proc.stderr[-2000:]}"
    return proc, json.loads(out[-1])


def test_solve_on_a_seven_joint_scene_keeps_the_detector_in_its_worker():
    """S8 (feasible variant, 7 joints): the ladder runs in the worker; the parent answers
    without ever loading the detector."""
    proc, out = _solve(SCENES / "s8_feasible.yaml")
    assert "EXIT 0" in proc.stderr, proc.stderr[-2000:]
    assert out["verdict"] == "feasible" and out["path"], out
    assert _heavy(proc) == []


def test_solve_on_a_four_joint_scene_still_runs_the_head_start_here():
    """S2 (4 joints, infeasible): the detector's head start runs in this process, as before."""
    proc, out = _solve(SCENES / "s2.yaml")
    assert "EXIT 0" in proc.stderr, proc.stderr[-2000:]
    assert out["verdict"] == "infeasible" and out["winner"] == "nopath", out
    assert "nopath.proof.detector" in _heavy(proc)


def test_the_strategy_names_and_classes_agree():
    """One list of strategies (:data:`nopath.proof.options.STRATEGIES`): every name has a class
    of that name, and every strategy class is listed under its name."""
    from nopath.proof import detector, options, strategies
    from nopath.proof.strategies.base import Strategy

    def subclasses(cls: type[Strategy]) -> list[type[Strategy]]:
        return [c for sub in cls.__subclasses__() for c in (sub, *subclasses(sub))]

    named = {c for c in subclasses(Strategy) if c.__module__.startswith("nopath.")}
    assert {c.name for c in named} == set(options.STRATEGIES)
    for cls in named:
        assert strategies.strategy_class(cls.name) is cls
        assert cls.description == options.STRATEGIES[cls.name]
    assert detector.STRATEGIES is strategies.STRATEGIES is options.STRATEGIES
    assert detector.Options is options.Options
    assert detector.DefaultTuning is strategies.DefaultTuning is options.DefaultTuning
