"""The ``mbm-infeasible`` suite (issue 14, item 5): every infeasible MotionBenchMaker-like
variant of ``data/scenes/mbm_infeasible/`` proved by a fresh ``nopath check`` process.

Each trial starts ``python -m nopath.cli check SCENE --json`` as a new process (this
interpreter, this copy of nopath first on ``PYTHONPATH``) and times it from the spawn to
its exit, as ``time nopath check SCENE`` does: interpreter start, imports, scene and mesh
loading, the collision checker, the compiled kernels, the proof, and the grid's
comparison with delta*. Two caches on disk are warm, as after a user's first run:
numba's compiled kernels (one untimed run of the first scene) and each scene's delta*
estimate (:func:`nopath.resolution.check.compare` without a deadline, untimed; its time
is reported, since a first run pays it, up to the whole ``--timeout``). ``--tiny`` runs
one scene once with ``--no-delta-check``.

Target (issue 14): every variant proved ``infeasible`` within :data:`TARGET_S` s of wall
time, median of the trials. Each row also gives the median start-up (``startup_s``:
the process's age when the proof's budget started), the proof's own time, and the
share of the wall time that is start-up.
"""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import time
from pathlib import Path

from nopath.bench import tables as tb
from nopath.bench.plan import Plan, SuiteResult
from nopath.model.scenes import scenes_dir

__all__ = ["FOLDER", "TARGET_S", "check_cold", "suite_mbm_infeasible", "variants"]

log = logging.getLogger(__name__)

#: The variants' folder under the bundled scenes (``nopath/scenes/mbm_infeasible``).
FOLDER = "mbm_infeasible"
#: Issue 14: each variant proved within this wall time from a fresh process (s).
TARGET_S = 5.0
#: Trials per variant in each mode.
_TRIALS = {"tiny": 1, "quick": 3, "full": 5}
#: The one variant of ``--tiny`` (a proof at k = 1).
_TINY = "panda_table_post"
#: Wall-clock limit of one child (s): a run that passes it is stopped and reported as an error.
_CHILD_LIMIT = 300.0


def check_cold(name: str, *extra: str) -> dict:
    """``nopath check SCENE --json EXTRA...`` in a fresh process (``name`` relative to the bundled
    scenes, without ``.yaml``); its wall time (s, spawn to exit) and its answer's fields.

    Returns ``{"scene", "wall_s", "exit_code", "verdict", "proved_at", "checks", "time_s",
    "startup_s", "reason"}``; ``verdict`` ``"error"`` and ``error`` when no JSON came.
    """
    src = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p))
    args = [sys.executable, "-m", "nopath.cli", "check", str(scenes_dir() / f"{name}.yaml"), "--json", *extra]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(args, capture_output=True, text=True, env=env, timeout=_CHILD_LIMIT, check=False)
    except subprocess.TimeoutExpired:
        return {"scene": name, "verdict": "error", "error": f"passed {_CHILD_LIMIT:g} s"}
    run: dict = {"scene": name, "wall_s": time.perf_counter() - t0, "exit_code": proc.returncode}
    lines = [line for line in proc.stdout.splitlines() if line.startswith("{")]
    if not lines:
        err = proc.stderr.strip().splitlines()
        return {**run, "verdict": "error", "error": err[-1] if err else f"exit code {proc.returncode}"}
    answer = json.loads(lines[-1])
    run.update(verdict=answer.get("verdict"), proved_at=answer.get("proved_at"),
               checks=answer.get("collision_checks"), time_s=answer.get("time_s"),
               startup_s=answer.get("startup_s"), reason=answer.get("reason"))
    return run


def variants() -> list[str]:
    """The variants' names as :func:`check_cold` takes them (``mbm_infeasible/<stem>``), sorted."""
    return [f"{FOLDER}/{p.stem}" for p in sorted((scenes_dir() / FOLDER).glob("*.yaml"))]


def _warm_delta(name: str) -> float | None:
    """Estimate and cache the variant's delta* as ``nopath check`` compares it; the seconds it took."""
    from nopath.model.scene import load_scene
    from nopath.resolution.check import compare

    scene = load_scene(scenes_dir() / f"{name}.yaml")
    t0 = time.perf_counter()
    check = compare(scene, scene.grid())
    spent = time.perf_counter() - t0
    return None if check is None else (0.0 if check.cached else spent)


def _row(name: str, runs: list[dict], delta_s: float | None) -> list:
    walls = tb.values(runs, "wall_s")
    wall = tb.median(walls)
    startup = tb.median(tb.values(runs, "startup_s"))
    levels = sorted({str(r.get("proved_at")) for r in runs})
    ok = None if wall is None else (wall <= TARGET_S and all(r.get("verdict") == "infeasible" for r in runs))
    return [name.split("/", 1)[1], len(runs), tb.verdicts(runs), ", ".join(levels), tb.count(runs, "checks"),
            tb.fmt(wall), "-" if not walls else f"{min(walls):.2f}-{max(walls):.2f}", tb.fmt(startup),
            tb.median_time(runs), "-" if startup is None or not wall else f"{startup / wall:.0%}", tb.fmt(delta_s),
            tb.met(ok)]


def suite_mbm_infeasible(plan: Plan, out: Path | None) -> SuiteResult:
    """Each infeasible variant proved by fresh ``nopath check`` processes, side by side."""
    trials = _TRIALS.get(plan.mode, 3)
    names = [f"{FOLDER}/{_TINY}"] if plan.mode == "tiny" else variants()
    extra = ("--no-delta-check",) if plan.mode == "tiny" else ()
    if plan.mode != "tiny" and names:
        check_cold(names[0], "--no-delta-check")  # numba's kernel cache on disk warm (untimed)
    runs: list[dict] = []
    rows = []
    for name in names:
        delta_s = None if plan.mode == "tiny" else _warm_delta(name)
        mine = []
        for trial in range(trials):
            run = check_cold(name, *extra)
            run.update(trial=trial, suite="mbm-infeasible", delta_estimate_s=delta_s)
            log.info("mbm-infeasible: %s trial %d: %s in %.2f s", name, trial, run.get("verdict"),
                     run.get("wall_s", float("nan")))
            mine.append(run)
        runs += mine
        rows.append(_row(name, mine, delta_s))
    met = [r[-1] for r in rows]
    md = tb.table(["variant", "trials", "verdicts", "proved at k", "checks", "wall (s)", "wall range (s)",
                   "start-up (s)", "proof (s)", "start-up / wall", "delta* estimate, once (s)",
                   f"within {TARGET_S:g} s"], rows)
    md += (f"\nWall seconds of fresh `python -m nopath.cli check SCENE --json{' --no-delta-check' if extra else ''}` "
           "processes, from the spawn to the exit (medians); start-up is the process's age when the proof's "
           "budget began (imports, meshes, collision checker, kernels); proof is the `time_s` it reports. "
           + ("numba's kernel cache was warm; no delta* comparison (`--tiny`). " if extra else
              "numba's kernel cache and each scene's delta* cache were warm (the delta* column is what a first "
              "run of the scene pays on top, once, up to the whole `--timeout`; 0: it was cached already). ")
           + f"{met.count('yes')} of {len(met)} variants within {TARGET_S:g} s.\n")
    return SuiteResult("mbm-infeasible", "Infeasible MotionBenchMaker-like variants, each proved cold (issue 14)",
                       f"{trials} trial(s) per variant, seed 0", md, runs)
