"""The ``certified`` suite: the resolution-level proof against the certified proof, per bundled scene (issue 12).

Each trial runs in a child process: ``nopath.prove(scene)`` at the scene's resolution,
then ``nopath.prove(scene, certify=True)`` with the same budget, and reports both side by
side: the verdict, whether it was certified for the continuous C-space, the finest cell
width the certificate used, the distance queries, the two times and their ratio.

Issue 12's targets: S2, S3, S5, S6, S7, S8 and the torus certified infeasible within 10x
their resolution-level proof or 30 s, whichever is larger; S1, S4, thin4 and wall4 within
120 s (or the clearance that was proved instead); every feasible scene's path certified.
"""

from __future__ import annotations

import time
from pathlib import Path

from nopath.bench import tables as tb
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.trials import tag, trial

__all__ = ["CERTIFIED_SCENES", "suite_certified", "task_certified"]

#: The bundled scenes of the suite, infeasible ones first.
CERTIFIED_SCENES = ("two_link_torus", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "thin4", "wall4",
                    "s3_feasible", "s4_feasible", "s6_feasible", "sphere_delta", "longway3")

#: Mode -> (scenes, budget of each proof in s).
_PLAN = {
    "tiny": (("two_link_torus",), 10.0),
    "quick": (CERTIFIED_SCENES, 30.0),
    "full": (CERTIFIED_SCENES, 120.0),
}


def task_certified(name: str, budget: float) -> list[dict]:
    """Prove the bundled scene ``name`` at its resolution, then prove and certify it (``budget`` s each)."""
    from nopath.model.scene import load_scene
    from nopath.model.scenes import bundled_scene
    from nopath.proof.detector import Options
    from nopath.prove import prove

    scene = load_scene(bundled_scene(name))
    options = Options(timeout=budget)
    checker = scene.checker()
    prove(load_scene(bundled_scene("two_link_torus")), certify=True)  # loads the kernels
    t0 = time.perf_counter()
    plain = prove(scene, options=options, checker=checker)
    t1 = time.perf_counter()
    certified = prove(scene, options=options, checker=checker, certify=True)
    t2 = time.perf_counter()
    return [{"scene": name, "grid": list(plain.resolution), "verdict": plain.verdict.value,
             "plain_s": t1 - t0, "certified_verdict": certified.verdict.value, "certified": certified.certified,
             "certify_reason": certified.certify_reason, "finest_cell_width": list(certified.finest_cell_width),
             "distance_queries": certified.distance_queries, "certified_s": t2 - t1}]


def _target(name: str, plain_s: float | None) -> float | None:
    """Issue 12's time target for a scene (s), or ``None`` for a feasible one (its path must be certified)."""
    if name in ("s1", "s4", "thin4", "wall4"):
        return 120.0
    if name.endswith("_feasible") or name in ("sphere_delta", "longway3"):
        return None
    return max(10.0 * (plain_s or 0.0), 30.0)


def suite_certified(plan: Plan, out: Path | None) -> SuiteResult:
    """Resolution-level against certified proofs on the bundled scenes (issue 12)."""
    scenes, budget = _PLAN[plan.mode]
    runs: list[dict] = []
    rows = []
    for name in scenes:
        rs = tag(trial(task_certified, name, budget, limit=4 * budget + 120.0), suite="certified", scene=name)
        runs += rs
        r = rs[0]
        if r.get("verdict") == "error":
            rows.append([name, "-", "error", "-", "-", "-", "-", "-", "-", "-", "-", r.get("error", "")[:80]])
            continue
        target = _target(name, r["plain_s"])
        widths = r["finest_cell_width"]
        finest = "-" if not widths else f"{min(widths):.3g}"
        within = None if target is None else bool(r["certified"] and r["certified_s"] <= target)
        if target is None:
            within = bool(r["certified"])
        rows.append([name, tb.dims(r["grid"]), r["verdict"], tb.fmt(r["plain_s"]), r["certified_verdict"],
                     "yes" if r["certified"] else "no", finest, f"{r['distance_queries']:,}", tb.fmt(r["certified_s"]),
                     tb.ratio(r["certified_s"], r["plain_s"]),
                     "path certified" if target is None else f"≤ {target:.3g} s", tb.met(within)])
    md = tb.table(["scene", "grid", "verdict", "proof (s)", "certified run", "certified", "finest cell (rad / m)",
                   "distance queries", "certified (s)", "certified / proof", "target", "met"], rows)
    reasons = "\n".join(f"- {r['scene']}: {r.get('certify_reason') or r.get('error', '')}" for r in runs)
    md += (f"\nBoth runs of a row share one collision checker; each has a budget of {budget:g} s, and the "
           "certified one spends what is left of it after the proof on the certificate. *finest cell*: the "
           "smallest width of the cells a certified infeasible verdict used (its level's joints), or the largest "
           "joint step of a certified path's segments. Why each verdict was or was not certified:\n\n"
           f"{reasons}\n")
    return SuiteResult("certified", "Certified verdicts: resolution-level proof against certified proof (issue 12)",
                       "seed 0", md, runs)
