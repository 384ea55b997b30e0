"""Benchmark harness (``nopath bench``): the paper's experiments and our baselines, one command.

    nopath bench [--suite NAME[,NAME...]] [--quick | --tiny] [--trials N] [--out DIR]

Suites (:data:`nopath.bench.suites.SUITES`), run in this order:

* ``table1``: S1-S6 at the paper's three resolutions (Table ``tab:statistics``):
  iterations, segmentation time, total time (mean ± std, median), collision checks,
  cells blocked by SpeedUp and peak memory, for every strategy side by side (ratio to
  ``default``) and beside the paper's MATLAB times. Full mode adds issue 7's stress
  scenes ``wall4`` and ``thin4`` at 36, 48 and 72 cells per joint, where bundled.
* ``sweeps``: Tables ``tab:d_vary`` and ``tab:ns_vary`` on S3 and S4.
* ``table4``: S7 and S8 through the quotient ladder (Table ``tab:statistics2``).
* ``table5``: feasible variants through the race (Table ``tab:feasible``), and the
  race's overhead on infeasible scenes against the detector alone and RRT-Connect alone.
* ``scaling``: one start/goal connectivity check from 36^4 to 144^4 cells on S2 and S3
  (and ``wall4`` in full mode), run-length union-find against ``scipy.ndimage.label``,
  with the default strategy's whole proof time and checks beside, and log-log fits.
* ``thin_thick``: S3 with 4/11 and 2.4 times the obstacle volume (Fig. ``fig:dis``).
* ``parallel``: collision checks on one thread against all cores (Fig. ``fig:np``).
* ``baselines``: nopath against (a) the paper strategy, (b) brute force, (c) A* in
  Algorithm 1, (d) RRT-Connect, in the same run, with the ratio to nopath.
* ``ompl``: nopath's OMPL planner against RRT-Connect in ``ompl.tools.Benchmark``; the
  log is parsed by ``ompl_benchmark_statistics`` into a Planner Arena database.
* ``speed``: issue 7's targets at 72 cells per joint (:mod:`nopath.bench.targets`).
* ``oracle``: the feasibility oracle's first query against a repeat (issue 3).
* ``mbm``: MotionBenchMaker's Panda and UR5 problems (issue 14; :mod:`nopath.bench.mbm`),
  from ``--data DIR`` (default ``$NOPATH_MBM_DATA`` or ``../shared/motionbenchmaker``);
  ``--modes race,rrt,rrt-baseline,check`` runs only some of its four ways.

Every trial runs in a child process of its own, one at a time (see
:mod:`nopath.bench.child`, which also says how peak memory is measured). With
``--out DIR`` each suite writes ``DIR/<suite>.md`` and its PNG plots; ``DIR/runs.json``
holds every run (a later run of some suites replaces their entries and keeps the
others); the ``ompl`` suite writes ``DIR/ompl.log`` (one more ``DIR/ompl_<scene>.log``
per further scene) and ``DIR/ompl.db``.

Modes (:data:`nopath.bench.plan.PLANS`):

* ``--tiny``: one scene (``two_link_torus``, 36x36), one trial, every suite and every
  output file, in seconds (the test suite runs it).
* ``--quick``: every suite at the smallest resolutions, 3 trials of nopath and 1 of the
  slow baselines, short budgets (the paper strategy 5 s, brute force 8 s, RRT-Connect
  2 s; S5's paper-strategy row is left out, since a budget cannot cut short its one
  30-second relabel): about 3.5 minutes on the 2-core development machine.
* full (neither flag): 30 trials of nopath at the paper's three resolutions, 10 of the
  slow baselines (120 s budget each), 30 seeds of the ladder, 10 races per scene, the
  36^4-144^4 scaling series. Estimated from per-row times measured in quick mode and
  the runs above it: nopath's own rows take well under an hour (S4 at 72^4, a few
  seconds a trial, dominates); the baselines run to their budgets (the paper strategy
  on S4 never finishes, brute force takes about a minute at 36^4 and 20 minutes at
  72^4 on the Kinova scenes, races on S3's feasible variant take 15 s or more):
  plan on 6 to 10 hours. ``--suite`` runs part of it.

The paper strategy needs a lot of memory on 5-D grids: about 9 GB peak at 36^5 for
S5, of which ``scipy.ndimage.label`` itself takes 0.23 GB; the rest is the
wrap-around label merge of :func:`~nopath.proof.segmentation.scipy_connected`. A row that
fails (a child killed for memory, say) is reported as such in its table and does not
stop the others.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import time
from dataclasses import replace
from pathlib import Path
from typing import Callable, Sequence

from nopath.bench.child import BenchError
from nopath.bench.mbm import MBM_MODES_ENV, MODE_NAMES, mbm_data_dir, mbm_modes
from nopath.bench.paper import PAPER_TABLE1
from nopath.bench.paper_tables import OUR_S1_GRIDS
from nopath.bench.plan import PLANS, Plan, SuiteResult
from nopath.bench.suites import SUITES
from nopath.exceptions import NopathError, SceneError
from nopath.model.mbm import MBM_DATA_ENV
from nopath.model.scenes import bundled_scene, scenes_dir
from nopath.proof.detector import STRATEGIES

__all__ = ["OUR_S1_GRIDS", "PAPER_TABLE1", "SCENES_DIR", "SUITES", "add_arguments", "header", "machine", "run",
           "run_suites"]

log = logging.getLogger(__name__)

#: The bundled scenes (:func:`nopath.scenes_dir`).
SCENES_DIR = scenes_dir()


def machine() -> str:
    """This machine in one line: CPU model, cores, memory, Python."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = ""
    try:
        mem = f", {os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2**30:.0f} GiB"
    except (ValueError, OSError, AttributeError):
        pass
    return f"{cpu}, {os.cpu_count()} cores{mem}, {platform.system()}, Python {platform.python_version()}"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``nopath bench``."""
    p.add_argument("--suite", default="all",
                   help=f"comma-separated suites, or 'all' (default): {', '.join(SUITES)}")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true",
                      help="every suite, smallest resolutions, few trials (about 3-4 min on 2 cores)")
    mode.add_argument("--tiny", action="store_true", help="one small scene, one trial, every output file (seconds)")
    p.add_argument("--trials", type=int, default=None,
                   help="seeds per row for every method (default: full 30, quick 3, tiny 1)")
    p.add_argument("--scenes", default=None, help="table1: comma-separated scene names (default s1..s6)")
    p.add_argument("--levels", default=None, help="table1: resolution rows 0,1,2 (default all; quick 0)")
    p.add_argument("--strategies", default=None, help=f"comma-separated, from: {', '.join(STRATEGIES)} (default all)")
    p.add_argument("--timeout", type=float, default=None, help="budget of one nopath run (s)")
    p.add_argument("--out", default=None, help="folder for <suite>.md, runs.json, PNG plots and the OMPL log")
    p.add_argument("--data", default=None,
                   help="mbm: the MotionBenchMaker data folder (default $NOPATH_MBM_DATA or ../shared/motionbenchmaker)")
    p.add_argument("--modes", default=None,
                   help=f"mbm: comma-separated ways to run each problem, from {','.join(MODE_NAMES)} (default all)")


def _names(value: str, flag: str, valid: Sequence[str]) -> list[str]:
    """The comma-separated names of a flag, each one of ``valid``."""
    names = [s.strip() for s in value.split(",") if s.strip()]
    if not names:
        raise NopathError(f"{flag}: give at least one name; valid: {', '.join(valid)}")
    for s in names:
        if s not in valid:
            raise NopathError(f"{flag}: unknown name '{s}'; valid: {', '.join(valid)}")
    return names


def _scenes(value: str) -> tuple[str, ...]:
    """``--scenes``: bundled scene names (:func:`nopath.model.scenes.bundled_scene`)."""
    names = [s.strip() for s in value.split(",") if s.strip()]
    for s in names:
        try:
            bundled_scene(s)
        except SceneError:
            raise NopathError(f"--scenes: no bundled scene '{s}' in {SCENES_DIR}") from None
    if not names:
        raise NopathError("--scenes: give at least one scene name, e.g. s1,s2")
    return tuple(names)


def _levels(value: str) -> tuple[int, ...]:
    """``--levels``: Table 1's resolution rows, from 0..2."""
    try:
        levels = tuple(int(x) for x in value.split(","))
    except ValueError:
        raise NopathError(f"--levels must be comma-separated integers from 0..2, got '{value}'") from None
    if any(not 0 <= lv <= 2 for lv in levels):
        raise NopathError(f"--levels must be in 0..2, got '{value}'")
    return levels


def _plan(args: argparse.Namespace) -> Plan:
    """The mode's :class:`~nopath.bench.plan.Plan` with the flags applied."""
    plan = PLANS["tiny" if args.tiny else "quick" if args.quick else "full"]
    if args.trials is not None:
        if args.trials < 1:
            raise NopathError(f"--trials must be at least 1, got {args.trials}")
        plan = plan.with_trials(args.trials)
    if args.timeout is not None:
        if not args.timeout > 0:
            raise NopathError(f"--timeout must be a positive number of seconds, got {args.timeout}")
        plan = replace(plan, timeout=args.timeout)
    if args.scenes is not None:
        plan = replace(plan, table1_scenes=_scenes(args.scenes))
    if args.levels is not None:
        plan = replace(plan, table1_levels=_levels(args.levels))
    if args.strategies is not None:
        plan = replace(plan, strategies=tuple(_names(args.strategies, "--strategies", STRATEGIES)))
    return plan


def _command(args: argparse.Namespace, suite: str | None = None) -> str:
    """The command line that reproduces a run (of one suite, with ``suite``)."""
    parts = ["nopath bench"]
    if suite is not None:
        parts.append(f"--suite {suite}")
    elif args.suite != "all":
        parts.append(f"--suite {args.suite}")
    parts += ["--tiny"] if args.tiny else ["--quick"] if args.quick else []
    for flag in ("trials", "scenes", "levels", "strategies", "timeout", "data", "modes"):
        v = getattr(args, flag)
        if v is not None:
            parts.append(f"--{flag} {v}")
    return " ".join(parts)


def header(result: SuiteResult, command: str, elapsed: float) -> str:
    """The machine, the seeds and the command that reproduces a suite's tables."""
    return (f"### {result.title}\n\n"
            f"Machine: {machine()}. Seeds: {result.seeds}. Suite time {elapsed:.0f} s.  \n"
            f"Reproduce: `{command}`\n\n")


def run_suites(names: list[str], plan: Plan, out: Path | None,
               progress: Callable[[SuiteResult, float], None] | None = None) -> list[tuple[SuiteResult, float]]:
    """Run the named suites in order; each result with its wall time (s)."""
    results = []
    for name in names:
        t0 = time.perf_counter()
        log.info("suite %s (%s mode)", name, plan.mode)
        try:
            res = SUITES[name](plan, out)
        except BenchError as exc:  # one suite's failure is reported; the others still run
            log.warning("suite %s failed: %s", name, exc)
            res = SuiteResult(name, f"{name} (failed)", "-", f"The suite failed: {exc}\n",
                              [{"suite": name, "error": str(exc)}])
        results.append((res, time.perf_counter() - t0))
        if progress is not None:
            progress(res, results[-1][1])
    return results


def _document(args: argparse.Namespace, res: SuiteResult, elapsed: float) -> str:
    """A suite's markdown file: header, tables, and its failed rows."""
    doc = header(res, _command(args, res.name), elapsed) + res.markdown
    errors = sorted({r["error"] for r in res.runs if r.get("error")})
    if errors:
        doc += "\nFailed rows:\n" + "".join(f"- {e}\n" for e in errors)
    return doc


def _write_runs(args: argparse.Namespace, plan: Plan, out: Path, results: list[tuple[SuiteResult, float]],
                total: float) -> None:
    """``out/runs.json``: every run of these suites; other suites' runs already there are kept."""
    suites = {res.name: {"title": res.title, "seeds": res.seeds, "time_s": elapsed, "runs": res.runs,
                         "command": _command(args), "mode": plan.mode}
              for res, elapsed in results}
    path = out / "runs.json"
    try:  # a run of some suites keeps the other suites' runs already in the folder
        earlier = json.loads(path.read_text(encoding="utf-8")).get("suites", {}) if path.is_file() else {}
    except (OSError, ValueError, AttributeError):
        earlier = {}
    payload = {
        "machine": machine(),
        "command": _command(args),
        "mode": plan.mode,
        "total_s": total,
        "plan": dict(plan.__dict__),
        "suites": {**(earlier if isinstance(earlier, dict) else {}), **suites},
    }
    path.write_text(json.dumps(payload, indent=1, default=str), encoding="utf-8")
    log.info("wrote %s", out)


def run(args: argparse.Namespace) -> int:
    """``nopath bench``: run the suites, print their tables, write ``--out``."""
    names = list(SUITES) if args.suite == "all" else _names(args.suite, "--suite", SUITES)
    plan = _plan(args)
    if args.data is not None or (args.suite != "all" and "mbm" in names):  # checked before any suite runs
        os.environ[MBM_DATA_ENV] = str(mbm_data_dir(args.data))  # the mbm suite reads it
    if args.modes is not None:
        os.environ[MBM_MODES_ENV] = ",".join(mbm_modes(args.modes))  # checked here; the mbm suite reads it
    out = Path(args.out) if args.out else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    def progress(res: SuiteResult, elapsed: float) -> None:
        doc = _document(args, res, elapsed)
        print(doc, flush=True)
        if out is not None:
            (out / f"{res.name}.md").write_text(doc, encoding="utf-8")
            for fname, fig in res.figures.items():
                fig.savefig(out / fname)

    results = run_suites(names, plan, out, progress)
    total = time.perf_counter() - t0
    print(f"nopath bench: {len(results)} suite(s) in {total:.0f} s ({plan.mode} mode).", flush=True)
    if out is not None:
        _write_runs(args, plan, out, results, total)
    return 0
