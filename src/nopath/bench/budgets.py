"""The ``budgets`` suite (issue 13): does ``--timeout T`` hold, cold, on every bundled scene?

The rule: the answer comes within ``T + 0.5 s`` of wall time after start-up. Each row is
one fresh ``python -m nopath.cli check SCENE --timeout T --json`` process with an empty
delta* cache (``NOPATH_CACHE_DIR`` set to a new temporary folder: the delta* estimate
has to fit in the budget or be skipped). The numba kernels' on-disk cache is left as it
is (warm after the first run on a machine); their compile time is a one-off of the
install, not of a budget.

What is measured, per row (s), from just before the process is spawned
(``time.perf_counter()`` in the harness):

* ``answer``: when the JSON line arrives on the pipe (``nopath check`` flushes it as
  soon as it is printed);
* ``exit``: when the process has ended, the interpreter's shut-down included (0.3-0.6 s
  on the development machine; the answer is already out by then);
* ``start-up``: ``startup_s`` of the JSON, the process's own age when its budget started
  (read from ``/proc``: from the fork of the process, in 10 ms ticks), i.e. imports,
  scene loading, building the scene's collision checker and loading the compiled
  kernels (:mod:`nopath.cli.check` defines it);
* ``overrun = answer - start-up - T`` (the rule), and the same at the exit. The
  fork/exec before the process exists counts in ``answer`` and not in ``start-up``, so
  the overrun is, if anything, overstated.

Target: no overrun above :data:`TARGET_OVERRUN_S`. A few ``nopath solve --time-limit T``
rows (the race, and the certified race: ``--certify``, whose certificate shares the
limit) follow; ``solve`` reports no start-up of its own, so they subtract the median
start-up of the same scene's ``check`` rows (marked as such), and its answer is only
flushed at its exit.

Modes: ``tiny`` one scene at 0.5 s; ``quick`` every bundled scene at 0.5 and 2 s, two
``solve`` rows and three ``solve --certify`` rows (a few minutes on 2 cores); full every
bundled scene at 0.5, 2 and 10 s, four ``solve`` rows and the same ``--certify`` rows.
"""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import IO

from nopath.bench import tables as tb
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.variants import TORUS
from nopath.model.scenes import scenes_dir

__all__ = ["BUDGETS", "SOLVE_ROWS", "TARGET_OVERRUN_S", "run_cold", "suite_budgets"]

log = logging.getLogger(__name__)

#: Issue 13: the largest overrun of a budget after start-up (s).
TARGET_OVERRUN_S = 0.5
#: mode -> the budgets (s) every scene runs with.
BUDGETS: dict[str, tuple[float, ...]] = {"tiny": (0.5,), "quick": (0.5, 2.0), "full": (0.5, 2.0, 10.0)}
#: The certified race's rows: an infeasible proof it certifies, a feasible path it certifies,
#: and a proof it cannot certify in time (it must stop at the limit all the same).
_CERTIFY_ROWS = (("s3", 10.0, ("--certify",)), ("s4_feasible", 10.0, ("--certify",)),
                 ("wall4", 10.0, ("--certify",)))
#: mode -> ``nopath solve`` rows: (scene, time limit in s, more arguments).
SOLVE_ROWS: dict[str, tuple[tuple[str, float, tuple[str, ...]], ...]] = {
    "tiny": (),
    "quick": (("s2", 2.0, ()), ("s3", 2.0, ())) + _CERTIFY_ROWS,
    "full": (("s2", 2.0, ()), ("s3", 2.0, ()), ("s2", 10.0, ()), ("s3_feasible", 10.0, ())) + _CERTIFY_ROWS,
}
#: A child that has not answered this long after its budget is stopped and reported (s).
_GRACE_S = 180.0


def run_cold(command: str, scene: Path, budget: float, extra: tuple[str, ...] = ()) -> dict:
    """One fresh ``nopath check|solve`` process on ``scene`` with ``budget`` (s), more arguments
    ``extra``, and an empty delta* cache.

    Returns the run: its JSON answer's verdict, ``startup_s``, ``time_s`` and delta*
    fields, the exit code, and the harness's times from just before the spawn (s):
    ``answer_s`` when the JSON line arrived on the pipe, ``wall_s`` at the exit;
    ``error`` when the child failed or printed no JSON.
    """
    flag = "--timeout" if command == "check" else "--time-limit"
    argv = [sys.executable, "-m", "nopath.cli", command, str(scene), flag, repr(budget), *extra, "--json"]
    run: dict = {"suite": "budgets", "command": command, "scene": scene.stem, "budget_s": budget,
                 "args": list(extra)}
    lines: list[tuple[float, str]] = []
    with tempfile.TemporaryDirectory(prefix="nopath-budget-") as cache, \
            tempfile.TemporaryFile("w+", encoding="utf-8") as err:
        env = dict(os.environ, NOPATH_CACHE_DIR=cache)
        t0 = time.perf_counter()
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=err, text=True, env=env)
        assert proc.stdout is not None  # stdout=PIPE

        def read(stream: IO[str]) -> None:
            for line in stream:
                lines.append((time.perf_counter() - t0, line))

        reader = threading.Thread(target=read, args=(proc.stdout,), daemon=True)
        reader.start()
        try:
            proc.wait(timeout=budget + _GRACE_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            run["error"] = f"{command} {scene.stem}: no answer {_GRACE_S:.0f} s after the budget"
        run["wall_s"] = time.perf_counter() - t0
        reader.join()
        err.seek(0)
        stderr = err.read()
    run["exit"] = proc.returncode
    answers = [(t, ln) for t, ln in lines if ln.startswith("{")]
    if not answers:
        tail = (stderr.strip().splitlines() or ["no output"])[-1]
        run.setdefault("error", f"{command} {scene.stem} {flag} {budget:g}: exit {proc.returncode}: {tail}")
        return run
    run["answer_s"], answer = answers[-1][0], json.loads(answers[-1][1])
    for key in ("verdict", "reason", "startup_s", "time_s", "delta_star_deg", "delta_star_skipped", "certified"):
        run[key] = answer.get(key)
    return run


def _overrun(run: dict, startup: float | None) -> None:
    """Set ``after_startup_s``, ``overrun_s`` (at the answer) and ``exit_overrun_s`` (at the
    process's exit) of a run from its times and ``startup`` (s)."""
    if startup is None or run.get("answer_s") is None:
        return
    run["after_startup_s"] = run["answer_s"] - startup
    run["overrun_s"] = run["after_startup_s"] - run["budget_s"]
    run["exit_overrun_s"] = run["wall_s"] - startup - run["budget_s"]


def _delta(run: dict) -> str:
    if run.get("delta_star_skipped"):
        return "skipped"
    return "-" if run.get("delta_star_deg") is None else f"{run['delta_star_deg']:.2f} deg"


def _row(run: dict, startup_note: str = "") -> list:
    over = run.get("overrun_s")
    ok = None if over is None else over <= TARGET_OVERRUN_S
    verdict = run.get("verdict", "error")
    if "--certify" in run.get("args", ()) and "certified" in run:
        verdict += ", certified" if run["certified"] else ", not certified"
    return [" ".join([run["scene"], *run.get("args", ())]), f"{run['budget_s']:g}", verdict,
            tb.fmt(run.get("startup_used_s", run.get("startup_s"))) + startup_note,
            tb.fmt(run.get("answer_s")), tb.fmt(run.get("after_startup_s")), tb.fmt(over),
            tb.fmt(run.get("exit_overrun_s")),
            tb.ratio(run.get("after_startup_s"), run["budget_s"]), _delta(run), tb.met(ok)]


def suite_budgets(plan: Plan, out: Path | None) -> SuiteResult:
    """Every bundled scene with each budget of the mode, cold; then the ``solve`` rows."""
    budgets = BUDGETS[plan.mode]
    scenes = ([scenes_dir() / f"{TORUS}.yaml"] if plan.mode == "tiny"
              else sorted(scenes_dir().glob("*.yaml")))
    runs: list[dict] = []
    rows = []
    startups: dict[str, list[float]] = {}
    for scene in scenes:
        for budget in budgets:
            run = run_cold("check", scene, budget)
            if run.get("startup_s") is not None:
                startups.setdefault(scene.stem, []).append(float(run["startup_s"]))
            _overrun(run, run.get("startup_s"))
            log.info("budgets: check %s --timeout %g: %s", scene.stem, budget,
                     run.get("error") or f"{run.get('overrun_s', float('nan')):+.2f} s over")
            runs.append(run)
            rows.append(_row(run))
    solve_rows = []
    for name, limit, extra in SOLVE_ROWS[plan.mode]:
        run = run_cold("solve", scenes_dir() / f"{name}.yaml", limit, extra)
        startup = tb.median(startups.get(name, []))
        if startup is None:  # the scene had no check row: a check of its own gives the start-up
            probe = run_cold("check", scenes_dir() / f"{name}.yaml", 0.5)
            startup = probe.get("startup_s")
        run["startup_used_s"] = startup
        _overrun(run, startup)
        runs.append(run)
        solve_rows.append(_row(run, " *"))
    head = ["scene", "T (s)", "verdict", "start-up (s)", "answer (s)", "after start-up (s)", "overrun (s)",
            "overrun at exit (s)", "after start-up / T", "delta*", f"overrun <= {TARGET_OVERRUN_S:g} s"]
    overruns = tb.values(runs, "overrun_s")
    worst = max(runs, key=lambda r: r.get("overrun_s", float("-inf"))) if overruns else None
    failed = [r for r in runs if r.get("error")]
    md = ("Each row is a fresh `python -m nopath.cli check SCENE --timeout T --json` process with an empty "
          "delta* cache (`NOPATH_CACHE_DIR`). Times from just before the spawn: *answer* when the JSON line "
          "arrived, *at exit* when the process ended (the interpreter's shut-down included). Start-up is the "
          "process's age when its budget started (`startup_s`: imports, scene loading, the collision checker, "
          "the compiled kernels); overrun = answer - start-up - T.\n\n"
          + tb.table(head, rows))
    if solve_rows:
        md += ("\n`nopath solve SCENE --time-limit T [--certify] --json` (the race; with `--certify` the certified "
               "race, whose certificate shares the limit), cold; * start-up is the median of the same scene's "
               "`check` rows (`solve` reports none of its own).\n\n" + tb.table(head, solve_rows))
    if worst is not None:
        md += (f"\nWorst overrun: {worst['overrun_s']:+.2f} s ({worst['command']} {worst['scene']}, "
               f"T = {worst['budget_s']:g} s); target at most {TARGET_OVERRUN_S:g} s: "
               f"{tb.met(max(overruns) <= TARGET_OVERRUN_S)}"
               f" ({sum(o > TARGET_OVERRUN_S for o in overruns)} of {len(overruns)} rows over).\n")
    if failed:
        md += "\nRows without an answer: " + "; ".join(str(r["error"]) for r in failed) + "\n"
    return SuiteResult("budgets", "Time budgets kept, cold (issue 13)",
                       "seed 0 (the CLI's default)", md, runs)
