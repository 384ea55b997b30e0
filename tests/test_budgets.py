"""Issue 13, "Time budgets" and ``--threads``: what keeps ``--timeout`` and ``--threads`` honest.

Structural checks only (no timed thresholds): a step that cannot end by the deadline
is not started, the set-up counts against the budget, a grid that cannot be allocated
is refused before any work. The wall-clock measurements are ``nopath bench --suite budgets``.
"""

from __future__ import annotations

import importlib
import json
import time

import numpy as np
import pytest

from bundled import ROOT, TORUS
from nopath import GridTooLargeError, Options, OptionsError, load_scene
from nopath.cli import main
from nopath.model.collision import default_threads
from nopath.quotient import NOT_PROVEN, TOO_LARGE, LadderOptions, ladder
from nopath.verdict import Result, Verdict

SCENES = ROOT / "data" / "scenes"
quotient = importlib.import_module("nopath.quotient")
prove_module = importlib.import_module("nopath.prove")  # `nopath.prove` itself is the function


# -- --threads ----------------------------------------------------------------------------------
@pytest.mark.parametrize("threads", [0, -1, True, 1.5, "2"])
def test_options_refuse_a_thread_count_that_is_not_a_whole_number_from_1(threads):
    with pytest.raises(OptionsError, match="threads"):
        Options(threads=threads)


def test_cli_caps_threads_at_the_cores(capsys, monkeypatch):
    built = []
    real = prove_module.LinkwiseChecker.__init__

    def recording(self, robot, obstacles, threads=None):
        real(self, robot, obstacles, threads)
        built.append(self.threads)

    monkeypatch.setattr(prove_module.LinkwiseChecker, "__init__", recording)
    code = main(["check", str(SCENES / "s2.yaml"), "--threads", "1000", "--no-delta-check", "--json"])
    out, err = capsys.readouterr()
    assert code == 0 and json.loads(out)["verdict"] == "infeasible"
    assert f"--threads 1000 is more than the {default_threads()} cores" in err
    assert built and set(built) == {default_threads()}


# -- the text output (issue 13: the detector's own witness) ------------------------------------
def _feasible(verified: bool) -> Result:
    return Result(Verdict.FEASIBLE, "every cell is known", (4, 4), 16, path=np.zeros((5, 2)), path_verified=verified)


def test_text_output_does_not_call_an_unverified_grid_path_a_witness(capsys):
    from nopath.cli.check import _print_text

    _print_text("x.yaml", _feasible(False))
    out = capsys.readouterr().out
    assert "witness path" not in out and "grid path:        5 configurations" in out and "NOT verified" in out
    _print_text("x.yaml", _feasible(True))
    out = capsys.readouterr().out
    assert "witness path:     5 configurations" in out and "NOT" not in out


# -- the detector's set-up counts against the budget --------------------------------------------
def test_a_set_up_that_uses_the_whole_budget_answers_unknown_without_an_iteration(monkeypatch):
    real = prove_module.Detector

    class SlowSetUp(real):  # type: ignore[misc, valid-type]
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            time.sleep(0.3)

    monkeypatch.setattr(prove_module, "Detector", SlowSetUp)
    scene = load_scene(TORUS)
    res = prove_module.prove(scene, options=Options(timeout=0.1))
    assert res.verdict == Verdict.UNKNOWN and res.iterations == 0 and res.collision_checks == 0
    assert "time budget of 0.1 s ran out while setting up the bitmap" in res.reason


def test_an_unknown_for_lack_of_time_names_the_whole_budget():
    scene = load_scene(SCENES / "s4.yaml")
    res = prove_module.prove(scene, options=Options(timeout=0.05))
    assert res.verdict == Verdict.UNKNOWN and res.reason.startswith("time budget of 0.05 s ran out")


# -- memory: refused up front, or unknown at once -------------------------------------------------
def test_a_ladder_whose_first_level_cannot_be_allocated_is_refused_up_front(monkeypatch):
    """S8's levels 1 and 2 cannot touch an obstacle; level 3 (36^3 cells) cannot be allocated
    in 100 kB, so nothing can run: GridTooLargeError (exit 2), no level tried."""
    scene = load_scene(SCENES / "s8.yaml")
    monkeypatch.setattr(importlib.import_module("nopath.cspace.grid"), "available_memory_bytes", lambda: 100_000)
    monkeypatch.setattr(quotient, "Detector", lambda *a, **k: pytest.fail("a level ran"))
    with pytest.raises(GridTooLargeError, match="k = 3"):
        ladder(scene, LadderOptions(cells=36))


def test_cli_exit_codes_for_memory(capsys, monkeypatch):
    """Exit 2 when the first level does not fit; exit 3 (unknown, with the reason) when
    the ladder proved nothing up to a level that does not fit."""
    grid_module = importlib.import_module("nopath.cspace.grid")
    path = str(SCENES / "s8_feasible.yaml")
    monkeypatch.setattr(grid_module, "available_memory_bytes", lambda: 100_000)  # not even 36^3 x 4 bytes
    assert main(["check", path, "--no-delta-check", "--json"]) == 2
    err = capsys.readouterr().err
    assert "nopath: error:" in err and "k = 3" in err and "Traceback" not in err
    monkeypatch.setattr(grid_module, "available_memory_bytes", lambda: 4_000_000)  # level 3 fits, level 4 not
    code = main(["check", path, "--no-delta-check", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 3 and d["verdict"] == "unknown" and "level 4 (36x36x36x36 cells) does not fit in memory" in d["reason"]
    assert [lv["verdict"] for lv in d["levels"]][-2:] == [NOT_PROVEN, TOO_LARGE]


def test_a_level_whose_set_up_cannot_end_in_the_budget_is_not_started(monkeypatch):
    monkeypatch.setattr(quotient, "LEVEL_SETUP_NS_PER_CELL", 1e6)  # 36^3 cells: about 47 s
    monkeypatch.setattr(quotient, "Detector", lambda *a, **k: pytest.fail("the level was set up"))
    scene = load_scene(SCENES / "s8.yaml")
    res = ladder(scene, LadderOptions(timeout=10.0))
    assert res.verdict == Verdict.UNKNOWN and "would run out while setting up level 3" in res.reason
    assert res.levels[-1].k == 3 and res.levels[-1].verdict == Verdict.UNKNOWN and "not started" in res.levels[-1].reason


def test_levels_below_n_build_no_witness(monkeypatch):
    """Joined at level k < n proves nothing: no grid search over the level for a path."""
    scene = load_scene(SCENES / "s8_feasible.yaml")
    res = ladder(scene, LadderOptions(max_k=3))
    level = res.levels[-1]
    assert level.k == 3 and level.verdict == NOT_PROVEN
    assert level.result is not None and level.result.path is None


# -- the paper strategy: no relabel that cannot end by the deadline --------------------------------
def test_paper_strategy_gives_up_rather_than_start_a_relabel_past_the_deadline(monkeypatch):
    paper = importlib.import_module("nopath.proof.strategies.paper")
    labels = []
    monkeypatch.setattr(paper, "scipy_connected", lambda *a: labels.append(1) or True)
    monkeypatch.setattr(paper, "LABEL_NS_PER_NEIGHBOUR", 1e5)  # 36^4 cells x 81: about 13,600 s
    scene = load_scene(SCENES / "s2.yaml")
    res = prove_module.prove(scene, options=Options(strategy="paper", timeout=30.0))
    assert res.verdict == Verdict.UNKNOWN and res.iterations == 1 and labels == []


def test_paper_strategy_expects_its_longest_relabel_so_far():
    from nopath.proof.detector import Detector
    from nopath.proof.strategies.paper import LABEL_NS_PER_NEIGHBOUR

    scene = load_scene(SCENES / "s2.yaml")
    grid = scene.grid()
    det = Detector(scene.checker(1), grid, scene.start, scene.goal, Options(strategy="paper"))
    assert det.strategy.expected_label_s() == pytest.approx(grid.size * 81 * LABEL_NS_PER_NEIGHBOUR * 1e-9)
    det.connected()
    assert det.strategy.label_s > 0 and det.strategy.expected_label_s() == det.strategy.label_s
    assert det.connected(full=False) is True  # no time for a relabel: not shown separated


# -- the harness suite ------------------------------------------------------------------------------
def test_budgets_suite_is_registered_and_reports_a_failed_child():
    from nopath.bench.budgets import run_cold
    from nopath.bench.suites import SUITES

    assert "budgets" in SUITES
    run = run_cold("check", SCENES / "no_such_scene.yaml", 0.5)
    assert run["exit"] == 2 and "does not exist" in run["error"] and "overrun_s" not in run


@pytest.mark.parametrize("scene, cells", [("s2.yaml", "2000"), ("s8.yaml", "36")])
def test_cli_refuses_a_grid_that_cannot_be_allocated_before_any_work(capsys, monkeypatch, scene, cells):
    """The full grid (S2 at 2000^4 cells) or the ladder's first level that can block a cell (S8's
    36^3, in 100 kB of memory): exit 2, and not even the collision checker is built."""
    from nopath.model.scene import Scene

    if scene == "s8.yaml":
        monkeypatch.setattr(importlib.import_module("nopath.cspace.grid"), "available_memory_bytes", lambda: 100_000)
    monkeypatch.setattr(Scene, "checker", lambda *a, **k: pytest.fail("work started before the memory check"))
    assert main(["check", str(SCENES / scene), "--resolution", cells, "--no-delta-check"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nopath: error:") and "GB" in err and "Traceback" not in err


def test_the_budgets_suite_runs_the_certified_race_and_labels_its_rows():
    """``solve --certify`` is a mode whose certificate shares the time limit: the suite holds it
    to the same rule, and its rows say whether the answer was certified."""
    from nopath.bench.budgets import SOLVE_ROWS, _row

    assert any("--certify" in extra for _, _, extra in SOLVE_ROWS["quick"])
    run = {"scene": "s3", "budget_s": 10.0, "args": ["--certify"], "verdict": "infeasible", "certified": False,
           "answer_s": 12.0, "after_startup_s": 10.2, "overrun_s": 0.2, "exit_overrun_s": 0.3, "startup_used_s": 1.8}
    row = _row(run, " *")
    assert row[0] == "s3 --certify" and row[2] == "infeasible, not certified" and row[-1] == "yes"
    plain = _row({"scene": "s2", "budget_s": 2.0, "verdict": "infeasible", "certified": False})
    assert plain[0] == "s2" and plain[2] == "infeasible"
