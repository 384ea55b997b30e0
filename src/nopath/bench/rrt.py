"""The ``rrt`` suite: RRT-Connect alone, OMPL's per-state validator against the batch motion validator (issue 14).

For each scene and seed, RRT-Connect runs three times in one child process, on the
same checker, with the same seed and budget:

* ``old``: OMPL's ``DiscreteMotionValidator``, one Python callback per state, each
  checking every collision pair with the exact geometry, and OMPL's default range (the
  race before issue 14);
* ``batch``: :class:`~nopath.planning.motion_validator.BatchMotionValidator` (one call per
  motion at half a cell per joint, a sphere-cover pre-check, the exact check of what it
  flags), OMPL's default range;
* ``new``: the batch validator and :func:`~nopath.planning.race.rrt_range` (the race since).

The table gives, per scene and run: paths found, median time of RRT-Connect's
``solve`` (an unsolved run counts at its budget, so the median is then a lower bound,
marked ``≥``), the ratios old / batch and old / new, and the states checked per motion. The one-off
set-up of the new validator (building the sphere cover, and its first flags: the compiled
kernels' loading when numba is loaded in the process, else the NumPy kernels' first call,
:mod:`nopath.planning.sphere_cover`) is its own column: it is paid once per checker. Every path found is re-checked every
half cell with the exact geometry (both ways; a failure would be status
``INVALID_PATH``).

Scenes: the bundled ``s7_feasible`` (UR5) and ``s8_feasible`` (Panda); the first
MotionBenchMaker Panda ``cage`` problems (:data:`MBM_CAGE`, imported with
:mod:`nopath.model.moveit` into scene files in a temporary folder) when the data folder
is there (:func:`~nopath.model.mbm.default_mbm_data_dir`); and any scene files named in
the environment variable :data:`SCENES_ENV` (paths separated by ``:``).
"""

from __future__ import annotations

import os
import shutil
import statistics
import time
from pathlib import Path
from typing import Any

from nopath.bench import tables as tb
from nopath.bench.plan import Plan, SuiteResult
from nopath.bench.trials import tag, trial

__all__ = ["MBM_CAGE", "RRT_SCENES", "SCENES_ENV", "suite_rrt", "task_rrt"]

#: Bundled scenes of the suite.
RRT_SCENES = ("s7_feasible", "s8_feasible")
#: Environment variable with more scene files for the suite (``:``-separated paths).
SCENES_ENV = "NOPATH_BENCH_RRT_SCENES"
#: MotionBenchMaker Panda ``cage`` problems of the suite, per mode.
MBM_CAGE = {"tiny": (), "quick": (1, 2, 3, 4, 5), "full": tuple(range(1, 21))}
#: Mode -> (bundled scenes, seeds, budget of one RRT-Connect run in s).
_PLAN = {
    "tiny": (("s8_feasible",), (1,), 3.0),
    "quick": (RRT_SCENES, (1, 2, 3), 30.0),
    "full": (RRT_SCENES, tuple(range(1, 11)), 30.0),
}


def task_rrt(path: str, seeds: tuple[int, ...], budget: float) -> list[dict[str, Any]]:
    """RRT-Connect on the scene file ``path``, per seed: the per-state validator, then the batch one."""
    import numpy as np

    from nopath.model.scene import load_scene
    from nopath.planning.race import _cover, _RRTConnect

    scene = load_scene(path)
    checker = scene.checker()
    grid = scene.grid()
    start, goal = np.asarray(scene.start, dtype=float), np.asarray(scene.goal, dtype=float)
    t0 = time.perf_counter()
    cover = _cover(checker)
    if cover is not None:
        cover.flags(start[None])  # the first flags: the compiled kernels load here when numba is loaded
    setup_s = time.perf_counter() - t0
    runs = []
    for seed in seeds:
        for mode, batch, step in (("old", False, 0.0), ("batch", True, 0.0), ("new", True, None)):
            planner = _RRTConnect(scene, grid, checker, start, goal, None, seed, batch_motions=batch, range_rad=step)
            planner.solve(budget)
            mv = planner._validity.motions
            if mv is not None:
                motions, states = mv.motions, mv.points + planner._validity.calls
            else:
                motions = int(planner.si.getMotionValidator().getCheckedMotionCount())
                states = planner._validity.calls
            runs.append({"scene": Path(path).stem, "seed": seed, "validator": mode, "status": planner.status,
                         "solved": planner.path is not None, "rrt_s": planner.elapsed, "budget_s": budget,
                         "motions": motions, "states": states, "setup_s": setup_s if batch else 0.0,
                         "spheres": None if cover is None else cover.sphere_count})
    return runs


def _mbm_cage(indices: tuple[int, ...], folder: Path) -> list[str]:
    """MotionBenchMaker Panda ``cage`` problems ``indices`` as scene files in ``folder`` (none
    without the data folder)."""
    import yaml

    from nopath.model.mbm import default_mbm_data_dir, iter_mbm_problems, mbm_robot
    from nopath.model.moveit import moveit_scene_spec, urdf_kinematics

    if not indices or not (default_mbm_data_dir() / "panda").is_dir():
        return []
    panda = mbm_robot("panda")
    model = urdf_kinematics(panda.urdf)
    paths = []
    for p in iter_mbm_problems("panda", families=["cage"], indices=indices):
        spec = moveit_scene_spec(p.scene, p.request, str(panda.urdf), str(panda.srdf), model=model,
                                 scene_source=p.scene_source, request_source=p.request_source, name=p.name)
        path = folder / f"{p.name}.yaml"
        path.write_text(yaml.safe_dump(spec, sort_keys=False))
        paths.append(str(path))
    return paths


def _scene_paths(names: tuple[str, ...], cage: tuple[int, ...], folder: Path) -> list[str]:
    from nopath.model.scenes import bundled_scene

    paths = [str(bundled_scene(n)) for n in names] + _mbm_cage(cage, folder)
    extra = os.environ.get(SCENES_ENV, "")
    return paths + [p for p in extra.split(":") if p]


def _median_s(runs: list[dict[str, Any]]) -> float | None:
    vals = [r["rrt_s"] if r["solved"] else r["budget_s"] for r in runs]
    return statistics.median(vals) if vals else None


def suite_rrt(plan: Plan, out: Path | None) -> SuiteResult:
    """RRT-Connect alone, per-state validator against batch validator, same seeds (issue 14)."""
    import tempfile

    names, seeds, budget = _PLAN[plan.mode]
    runs: list[dict[str, Any]] = []
    rows = []
    ratios = []
    folder = Path(tempfile.mkdtemp(prefix="nopath-bench-rrt-"))
    for path in _scene_paths(names, MBM_CAGE[plan.mode], folder):
        stem = Path(path).stem
        rs = tag(trial(task_rrt, path, seeds, budget, limit=3 * len(seeds) * budget + 120.0), suite="rrt",
                 scene=stem)
        runs += rs
        if rs[0].get("verdict") == "error":
            rows.append([stem] + ["-"] * 11 + [rs[0].get("error", "")[:80]])
            continue
        by = {m: [r for r in rs if r["validator"] == m] for m in ("old", "batch", "new")}
        med = {m: _median_s(g) for m, g in by.items()}
        unsolved = {m: statistics.median([0 if r["solved"] else 1 for r in g]) > 0 for m, g in by.items()}
        if med["old"] is not None and med["new"]:
            ratios.append(med["old"] / med["new"])
        cells = [stem]
        for m in ("old", "batch", "new"):
            cells += [f"{sum(r['solved'] for r in by[m])}/{len(by[m])}", ("≥ " if unsolved[m] else "") + tb.fmt(med[m])]
        cells += [tb.ratio(med["old"], med["batch"], lower_bound=unsolved["old"] and not unsolved["batch"]),
                  tb.ratio(med["old"], med["new"], lower_bound=unsolved["old"] and not unsolved["new"])]
        cells.append(" / ".join(tb.fmt(statistics.median([r["states"] / max(1, r["motions"]) for r in by[m]]), 1)
                                for m in ("old", "new")))
        cells.append(" / ".join(tb.fmt(1e6 * statistics.median([r["rrt_s"] / max(1, r["states"]) for r in by[m]]), 1)
                                for m in ("old", "new")))
        cells += [tb.fmt(by["new"][0]["setup_s"]), str(by["new"][0]["spheres"])]
        rows.append(cells)
    shutil.rmtree(folder, ignore_errors=True)
    md = tb.table(["scene", "old: paths", "old: median (s)", "batch: paths", "batch: median (s)", "new: paths",
                   "new: median (s)", "old / batch", "old / new", "states per motion (old / new)",
                   "us per state (old / new)", "new set-up (s)", "spheres"], rows)
    if ratios:
        md += f"\nMedian over the scenes of old / new: {statistics.median(ratios):,.1f}x.\n"
    md += (f"\nSeeds {', '.join(map(str, seeds))}; budget {budget:g} s per run; an unsolved run counts at its "
           "budget. *old*: OMPL's per-state validator (one Python callback per state, every pair, exact meshes) "
           "and OMPL's default range; *batch*: one call per motion, half a cell per joint, sphere-cover pre-check, "
           "exact check of the flagged pairs, OMPL's default range; *new*: the batch validator and nopath's range "
           "(a fifth of the mean joint range). *new set-up*: building the sphere cover (or reading it from the "
           "cache) and loading its kernel, once per checker, not in the medians. *panda_cage_NNNN*: "
           "MotionBenchMaker problems, imported from `../shared/motionbenchmaker` (or `$NOPATH_MBM_DATA`). "
           "More scene files: "
           f"`{SCENES_ENV}=a.yaml:b.yaml nopath bench --suite rrt`.\n")
    return SuiteResult("rrt", "RRT-Connect alone: per-state validator against batch motion validator (issue 14)",
                       ", ".join(f"seed {s}" for s in seeds), md, runs)
