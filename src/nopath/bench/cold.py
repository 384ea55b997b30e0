"""The ``cold`` suite: ``nopath check`` against ``nopath solve`` as a user meets them, each a
fresh process (issue 13).

Every trial starts ``python -m nopath.cli check SCENE --json`` and ``... solve SCENE
--json`` as new processes, one after the other, and times each from its start to its
exit (wall seconds, as a user's shell sees it: interpreter start, imports, scene
loading, the fork server and the detector's worker process for ``solve``). numba's
kernel cache on disk is warm for both: one untimed run of each command per scene comes
first (not in ``--tiny``, which runs one trial on the torus to exercise the suite). The children run this interpreter with this copy of nopath (its ``src`` folder
first on ``PYTHONPATH``).

Target (issue 13, on s3): ``solve`` takes at most :data:`COLD_TARGET_S` s more than
``check``. :func:`cold_run` is also what Table 5 uses for its cold races
(:mod:`nopath.bench.paper_tables`).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from nopath.bench import tables as tb
from nopath.bench.plan import Plan, SuiteResult
from nopath.model.scenes import scenes_dir

__all__ = ["COLD_TARGET_S", "cold_run", "suite_cold"]

#: Issue 13's target: ``nopath solve`` at most this much slower than ``nopath check`` (s, wall).
COLD_TARGET_S = 0.5

#: Mode -> (scenes, trials per scene). s3 carries the target; the others show the same
#: comparison on a 2-joint torus and on s2 (a proof that needs RRT-Connect's hints less).
_COLD = {
    "tiny": (("two_link_torus",), 1),
    "quick": (("s3", "s2", "two_link_torus"), 3),
    "full": (("s3", "s2", "two_link_torus", "wall4"), 7),
}

#: Wall-clock limit of one child (s): a run that passes it is stopped and reported as an error.
_CHILD_LIMIT = 300.0


def _env() -> dict[str, str]:
    """The children's environment: this copy of nopath first on ``PYTHONPATH``."""
    src = str(Path(__file__).resolve().parents[2])
    return dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p))


def cold_run(command: str, scene: str, *extra: str) -> dict:
    """Run ``nopath COMMAND SCENE --json EXTRA...`` in a fresh process; its wall time and answer.

    Returns:
        ``{"command", "scene", "wall_s", "exit_code", "verdict", "time_s", ...}``: ``time_s``
        is what the command reports (``check``: the proof; ``solve``: the race), and for
        ``solve`` also ``winner``, ``head_start_s`` and ``reason``. A run that printed no
        JSON object gets ``verdict`` ``"error"`` and the last line of its stderr.
    """
    path = scenes_dir() / f"{scene}.yaml"
    args = [sys.executable, "-m", "nopath.cli", command, str(path), "--json", *extra]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(args, capture_output=True, text=True, env=_env(), timeout=_CHILD_LIMIT, check=False)
    except subprocess.TimeoutExpired:
        return {"command": command, "scene": scene, "verdict": "error", "error": f"passed {_CHILD_LIMIT:g} s"}
    wall = time.perf_counter() - t0
    out: dict = {"command": command, "scene": scene, "wall_s": wall, "exit_code": proc.returncode}
    lines = [line for line in proc.stdout.splitlines() if line.startswith("{")]
    if not lines:
        err = proc.stderr.strip().splitlines()
        return {**out, "verdict": "error", "error": err[-1] if err else f"exit code {proc.returncode}"}
    answer = json.loads(lines[-1])
    out.update(verdict=answer.get("verdict"), time_s=answer.get("time_s"))
    for key in ("winner", "head_start_s", "reason", "rrt_time_s"):
        if key in answer:
            out[key] = answer[key]
    return out


def _row(scene: str, checks: list[dict], solves: list[dict]) -> list:
    check, solve = tb.median(tb.values(checks, "wall_s")), tb.median(tb.values(solves, "wall_s"))
    diff = None if check is None or solve is None else solve - check
    return [scene, len(solves), tb.verdicts(checks), tb.verdicts(solves), tb.verdicts(solves, "winner"),
            tb.fmt(check), tb.fmt(solve), "-" if diff is None else f"{diff:+.2f}", tb.ratio(solve, check),
            tb.median_time(solves, "head_start_s"), tb.median_time(solves),
            f"≤ +{COLD_TARGET_S:g} s" if scene == "s3" else "-",
            tb.met(None if diff is None else diff <= COLD_TARGET_S) if scene == "s3" else "-"]


def suite_cold(plan: Plan, out: Path | None) -> SuiteResult:
    """``nopath check`` against ``nopath solve``, each in a fresh process, side by side."""
    scenes, trials = _COLD[plan.mode]
    runs: list[dict] = []
    rows = []
    for scene in scenes:
        if plan.mode != "tiny":
            cold_run("check", scene)  # numba's disk cache warm for both (untimed)
            cold_run("solve", scene)
        checks, solves = [], []
        for trial in range(trials):  # alternate, so both see the same machine load
            checks.append({**cold_run("check", scene), "trial": trial, "suite": "cold"})
            solves.append({**cold_run("solve", scene), "trial": trial, "suite": "cold"})
        runs += checks + solves
        rows.append(_row(scene, checks, solves))
    md = tb.table(["scene", "trials", "check verdicts", "solve verdicts", "solve winner", "check wall (s)",
                   "solve wall (s)", "solve - check (s)", "solve / check", "solve head start (s)",
                   "solve race time (s)", "target", "met"], rows)
    md += ("\nWall seconds of fresh processes (`python -m nopath.cli check|solve SCENE --json`), medians, "
           "alternating check and solve; numba's kernel cache on disk warm for both. `solve`'s head start is the "
           "time it ran the detector itself before (and while) its worker process started; its race time is what "
           "it reports as `time:`. Issue 13's target applies to s3.\n")
    return SuiteResult("cold", "Cold start: `nopath solve` against `nopath check`, fresh processes",
                       f"{trials} trial(s) per scene", md, runs)
