"""The ``certified`` suite: the resolution-level proof against the certified proof, per bundled scene (issue 12).

Each trial runs in a child process: ``nopath.prove(scene)`` at the scene's resolution,
then ``nopath.prove(scene, certify=True)`` with the same budget, and reports both side by
side: the verdict, whether it was certified for the continuous C-space, the finest cell
width the certificate used, the distance queries, the two times and their ratio.

A feasible scene also runs the race with its certification
(:func:`nopath.planning.certified_race.race_certified`, what ``nopath solve --certify``
does) with the same budget: its row is certified when the race's path or the detector's
witness is, and says whose path it was (the race's first, as ``solve`` answers with it)
and the certified race's time.

Issue 12's targets: S2, S3, S5, S6, S7, S8 and the torus certified infeasible within 10x
their resolution-level proof or 30 s, whichever is larger; S1, S4, thin4 and wall4 within
120 s (or the clearance that was proved instead); every feasible scene's path certified.
"""

from __future__ import annotations

import time
from pathlib import Path

from typing import TYPE_CHECKING, Any

from nopath.bench import tables as tb
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.trials import tag, trial

if TYPE_CHECKING:
    from nopath.model.collision import LinkwiseChecker
    from nopath.model.scene import Scene

__all__ = ["CERTIFIED_SCENES", "FEASIBLE_SCENES", "suite_certified", "task_certified"]

#: The bundled scenes of the suite, infeasible ones first.
CERTIFIED_SCENES = ("two_link_torus", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "thin4", "wall4",
                    "s3_feasible", "s4_feasible", "s6_feasible", "s7_feasible", "s8_feasible", "sphere_delta",
                    "longway3", "longway4")

#: The feasible scenes among them (every bundled one): their paths must be certified.
FEASIBLE_SCENES = ("s3_feasible", "s4_feasible", "s6_feasible", "s7_feasible", "s8_feasible", "sphere_delta",
                   "longway3", "longway4")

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
    row = {"scene": name, "grid": list(plain.resolution), "verdict": plain.verdict.value,
           "plain_s": t1 - t0, "certified_verdict": certified.verdict.value, "certified": certified.certified,
           "certify_reason": certified.certify_reason, "finest_cell_width": list(certified.finest_cell_width),
           "distance_queries": certified.distance_queries, "certified_s": t2 - t1,
           "clearance_bound_m": certified.clearance_bound_m}
    if name in FEASIBLE_SCENES:
        row.update(_race_row(scene, budget, checker))
    return [row]


def _race_row(scene: Scene, budget: float, checker: LinkwiseChecker) -> dict[str, Any]:
    """The certified race on a feasible scene (``budget`` s, seed 0), as ``race_*`` fields."""
    from nopath.planning.certified_race import race_certified
    from nopath.proof.detector import Options

    t0 = time.perf_counter()
    res = race_certified(scene, budget, options=Options(timeout=budget), seed=0, checker=checker)
    return {"race_verdict": res.verdict.value, "race_winner": res.winner, "race_certified": res.certified,
            "race_certified_side": res.certified_side, "race_certify_reason": res.certify_reason,
            "race_finest_cell_width": list(res.finest_cell_width), "race_distance_queries": res.distance_queries,
            "race_s": time.perf_counter() - t0, "race_certify_s": res.certify_time_s}


def _path_row(r: dict[str, Any]) -> tuple[bool, str, list[float], int, float]:
    """A feasible row's certified path: (certified, whose, finest widths, distance queries, time in s);
    the race's when it is certified, else the detector's."""
    if r.get("race_certified"):
        whose = {"rrt_connect": "race (RRT-Connect)", "nopath": "race (detector)"}[r["race_certified_side"]]
        return True, whose, r["race_finest_cell_width"], r["race_distance_queries"], r["race_s"]
    if r["certified"]:
        return True, "detector", r["finest_cell_width"], r["distance_queries"], r["certified_s"]
    return False, "none", r["finest_cell_width"], r["distance_queries"], r["certified_s"]


def _reasons(r: dict[str, Any]) -> str:
    """The certification's reasons of one run, in words (the detector's, then the race's)."""
    line = f"- {r['scene']}: {r.get('certify_reason') or r.get('error', '')}"
    if "race_verdict" in r:
        line += (f"; the certified race ({r['race_verdict']}, {r['race_winner'] or 'no one'} won, certification "
                 f"{r['race_certify_s']:.2f} s): {r['race_certify_reason']}")
    return line


def _target(name: str, plain_s: float | None) -> float | None:
    """Issue 12's time target for a scene (s), or ``None`` for a feasible one (its path must be certified)."""
    if name in ("s1", "s4", "thin4", "wall4"):
        return 120.0
    if name in FEASIBLE_SCENES:
        return None
    return max(10.0 * (plain_s or 0.0), 30.0)


def suite_certified(plan: Plan, out: Path | None) -> SuiteResult:
    """Resolution-level against certified proofs on the bundled scenes (issue 12)."""
    scenes, budget = _PLAN[plan.mode]
    runs: list[dict] = []
    rows = []
    for name in scenes:
        rs = tag(trial(task_certified, name, budget, limit=6 * budget + 120.0), suite="certified", scene=name)
        runs += rs
        r = rs[0]
        if r.get("verdict") == "error":
            rows.append([name, "-", "error", "-", "-", "-", "-", "-", "-", "-", "-", "-", "-", "-",
                         r.get("error", "")[:80]])
            continue
        target = _target(name, r["plain_s"])
        certified, whose, widths, queries, cert_s = (_path_row(r) if "race_verdict" in r else
                                                     (r["certified"], "-", r["finest_cell_width"],
                                                      r["distance_queries"], r["certified_s"]))
        finest = "-" if not widths else f"{min(widths):.3g}"
        eps = None if certified else r.get("clearance_bound_m")
        within = bool(certified) if target is None else bool(certified and cert_s <= target)
        rows.append([name, tb.dims(r["grid"]), r["verdict"], tb.fmt(r["plain_s"]), r["certified_verdict"],
                     "yes" if certified else "no", "-" if eps is None else f"{eps:.3g}", whose, finest,
                     f"{queries:,}", tb.fmt(cert_s),
                     tb.ratio(cert_s, r["plain_s"]), "-" if "race_s" not in r else tb.fmt(r["race_s"]),
                     "path certified" if target is None else f"≤ {target:.3g} s", tb.met(within)])
    md = tb.table(["scene", "grid", "verdict", "proof (s)", "certified run", "certified", "clearance proved (m)",
                   "path certified by", "finest cell (rad / m)", "distance queries", "certified (s)", "certified / proof",
                   "certified race (s)", "target", "met"], rows)
    reasons = "\n".join(_reasons(r) for r in runs)
    md += (f"\nThe runs of a row share one collision checker; each has a budget of {budget:g} s, and the "
           "certified one spends what is left of it after the proof on the certificate. A feasible row also runs "
           "the certified race (`nopath solve --certify`, seed 0, same budget, its time in *certified race*): "
           "*path certified by* says whose path passed the segment test, the race's when it did (then *finest "
           "cell*, *distance queries* and *certified (s)* are the race's), else the detector's witness. *finest "
           "cell*: the smallest width of the cells a certified infeasible verdict used (its level's joints), or "
           "the smallest of a certified path's largest joint steps. *clearance proved*: when a certified infeasible "
           "was out of reach, the smallest EPS for which \"no path keeps EPS from every obstacle\" was proved "
           "instead (every path comes within EPS of an obstacle). Why each verdict was or was not "
           "certified:\n\n"
           f"{reasons}\n")
    return SuiteResult("certified", "Certified verdicts: resolution-level proof against certified proof (issue 12)",
                       "seed 0", md, runs)
