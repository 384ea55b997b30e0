"""nopath.bench.mbm: the ``mbm`` suite's plumbing on one problem, its WRONG counter, ``--data`` and ``--modes``."""

import contextlib
import io
import json
from dataclasses import replace

import pytest

from nopath.bench.mbm import (MBM_MODES_ENV, MODES, MbmPlan, mbm_data_dir, mbm_modes, mbm_plan, mbm_table, suite_mbm,
                              task_rrt_alone)
from nopath.bench.plan import PLANS
from nopath.bench.suites import SUITES
from nopath.cli import main
from nopath.exceptions import NopathError
from nopath.model.mbm import MBM_DATA_ENV, default_mbm_data_dir

HEAD = ("| robot | family | mode | problems | solved | unknown | errors | infeasible (wrong) | median wall (s) "
        "| p95 wall (s) |")


def _data_or_skip():
    try:
        return mbm_data_dir()
    except NopathError:
        pytest.skip(f"no MotionBenchMaker data folder at {default_mbm_data_dir()} (set ${MBM_DATA_ENV})")


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """``nopath bench --suite mbm --tiny --timeout 1 --data DATA --out OUT``: one Panda problem, 1 s budgets."""
    data = _data_or_skip()
    out = tmp_path_factory.mktemp("mbm")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(MBM_DATA_ENV, str(data))  # the harness sets it from --data; restored afterwards
        code, stdout, stderr = _run(["bench", "--suite", "mbm", "--tiny", "--timeout", "1", "--data", str(data),
                                     "--out", str(out)])
    assert code == 0, stderr
    return stdout, json.loads((out / "runs.json").read_text(encoding="utf-8"))["suites"]["mbm"]


def test_the_suite_is_registered():
    assert SUITES["mbm"] is suite_mbm


def test_one_problem_runs_every_mode_and_renders_the_table(tiny):
    stdout, suite = tiny
    runs = suite["runs"]
    assert [r["mode"] for r in runs] == list(MODES)
    assert {r["problem"] for r in runs} == {"panda_table_pick_0001"}
    assert all(r["budget_s"] == 1.0 and r["verdict"] in ("feasible", "unknown") for r in runs), runs
    assert all(r["wall_s"] > 0 for r in runs)
    baseline = next(r for r in runs if r["mode"] == "rrt baseline")
    assert baseline["validator"] == "baseline" and baseline["validity_calls"] > 0
    assert HEAD in stdout
    for mode in MODES:
        assert f"| panda | table_pick | {mode} | 1 |" in stdout
    assert "**Targets (issue 14)**" in stdout and "WRONG" not in stdout
    assert "Reproduce: `nopath bench --suite mbm --tiny --timeout 1.0 --data " in stdout


def _fake(mode, verdict, wall, family="cage", robot="panda", index=1):
    return {"suite": "mbm", "robot": robot, "family": family, "index": index, "problem": f"{robot}_{family}_{index:04d}",
            "mode": mode, "verdict": verdict, "wall_s": wall, "time_s": wall - 0.5}


def test_an_infeasible_answer_is_counted_and_flagged_wrong():
    runs = [_fake("race", "feasible", 1.2), _fake("race", "infeasible", 2.0, index=2),
            _fake("check", "unknown", 30.0), _fake("check", "infeasible", 4.0, index=2),
            _fake("check", "infeasible", 5.0, index=3)]
    md = mbm_table(runs, MbmPlan("quick"))
    rows = {tuple(c.strip() for c in line.split("|")[1:4]): line for line in md.splitlines()
            if line.startswith("| panda")}
    assert "| **1 WRONG** |" in rows[("panda", "cage", "race")]
    assert "| **2 WRONG** |" in rows[("panda", "cage", "check")]
    assert "| 1/2 |" in rows[("panda", "cage", "race")] and "| 0/3 |" in rows[("panda", "cage", "check")]
    assert md.startswith("**WRONG: 3 `infeasible` answer(s) on feasible problems**")
    assert "panda_cage_0002 (race)" in md
    target = next(line for line in md.splitlines() if line.startswith("| race solves every problem"))
    assert "**1 WRONG** infeasible" in target and target.endswith("| no |")


def test_no_infeasible_answer_no_wrong_marker():
    runs = [_fake("race", "feasible", 1.0), _fake("race", "feasible", 2.0, index=2)]
    md = mbm_table(runs, MbmPlan("quick"))
    assert "WRONG" not in md
    assert "| panda | cage | race | 2 | 2/2 | 0 | 0 | 0 | 1.500 | 1.950 |" in md


def test_the_rrt_target_is_the_ratio_of_the_cage_medians():
    runs = [_fake("rrt", "feasible", 1.5), _fake("rrt baseline", "feasible", 20.5),
            _fake("rrt", "feasible", 1.0, family="box"), _fake("rrt baseline", "feasible", 1.1, family="box")]
    md = mbm_table(runs, MbmPlan("quick"))
    row = next(line for line in md.splitlines() if line.startswith("| RRT-Connect alone on `cage`"))
    assert "| 20.0x | ≥ 10x | yes |" in row


@pytest.mark.parametrize("make", [lambda tmp: tmp / "missing", lambda tmp: tmp])
def test_data_that_is_not_a_motionbenchmaker_folder_is_one_line_and_exit_2(tmp_path, monkeypatch, make):
    monkeypatch.setenv(MBM_DATA_ENV, str(tmp_path))  # restored after the test, whatever the harness sets
    folder = make(tmp_path)
    code, stdout, stderr = _run(["bench", "--suite", "mbm", "--tiny", "--data", str(folder)])
    assert code == 2 and stdout == ""
    assert stderr.count("\n") == 1 and stderr.startswith("nopath: error: --data: ") and str(folder) in stderr


def test_all_suites_without_data_report_the_mbm_suite_skipped(tmp_path, monkeypatch):
    monkeypatch.setenv(MBM_DATA_ENV, str(tmp_path / "missing"))
    res = suite_mbm(PLANS["tiny"], None)
    assert res.runs and "skipped" in res.runs[0] and str(tmp_path / "missing") in res.markdown


def test_trials_and_timeout_set_problems_per_family_and_budget():
    assert mbm_plan(PLANS["quick"]).per_family == 5 and mbm_plan(PLANS["full"]).per_family is None
    assert mbm_plan(PLANS["quick"]).budget_s == 30.0
    changed = mbm_plan(replace(PLANS["quick"].with_trials(2), timeout=4.0))
    assert (changed.per_family, changed.budget_s) == (2, 4.0)


def test_an_unknown_validator_is_refused():
    with pytest.raises(NopathError, match="validator: unknown value 'fast'; valid: default, baseline"):
        task_rrt_alone("unused.yaml", 1.0, 0, "fast")


def test_modes_are_named_by_one_word_each_and_kept_in_table_order():
    assert mbm_modes("check,rrt-baseline, race") == ("race", "rrt baseline", "check")
    assert mbm_modes("race,race") == ("race",)
    with pytest.raises(NopathError, match="--modes: unknown mode 'rrt baseline'; valid: race, rrt, rrt-baseline, check"):
        mbm_modes("race,rrt baseline")
    with pytest.raises(NopathError, match="--modes: give at least one mode"):
        mbm_modes(" , ")


def test_the_plan_takes_its_modes_from_the_harness_variable(monkeypatch):
    monkeypatch.delenv(MBM_MODES_ENV, raising=False)
    assert mbm_plan(PLANS["quick"]).modes == MODES
    monkeypatch.setenv(MBM_MODES_ENV, "race,rrt")
    assert mbm_plan(PLANS["quick"]).modes == ("race", "rrt")
    assert mbm_plan(PLANS["quick"], modes="check").modes == ("check",)
    monkeypatch.setenv(MBM_MODES_ENV, "fast")
    with pytest.raises(NopathError, match=f"\\${MBM_MODES_ENV}: unknown mode 'fast'"):
        mbm_plan(PLANS["quick"])


def test_an_unknown_mode_on_the_command_line_is_one_line_and_exit_2(monkeypatch):
    monkeypatch.delenv(MBM_MODES_ENV, raising=False)
    code, stdout, stderr = _run(["bench", "--suite", "mbm", "--tiny", "--modes", "race,fast"])
    assert code == 2 and stdout == ""
    assert stderr == "nopath: error: --modes: unknown mode 'fast'; valid: race, rrt, rrt-baseline, check\n"


def test_only_the_modes_asked_for_run(tmp_path, monkeypatch):
    """``--modes race``: one cold ``nopath solve`` per problem, no RRT-alone child, no ``check``."""
    data = _data_or_skip()
    monkeypatch.setenv(MBM_DATA_ENV, str(data))
    monkeypatch.setenv(MBM_MODES_ENV, "")  # restored after the test, whatever the harness sets
    code, stdout, stderr = _run(["bench", "--suite", "mbm", "--tiny", "--timeout", "1", "--modes", "race",
                                 "--data", str(data), "--out", str(tmp_path)])
    assert code == 0, stderr
    runs = json.loads((tmp_path / "runs.json").read_text(encoding="utf-8"))["suites"]["mbm"]["runs"]
    assert [r["mode"] for r in runs] == ["race"]
    assert "| panda | table_pick | race | 1 |" in stdout and "| panda | table_pick | check |" not in stdout
    assert "median wall of a cold `nopath solve`" in stdout and "RRT-Connect alone on `cage`" not in stdout
    assert "--modes race" in stdout  # the reproduce line
