"""S8: prove the 7-DOF Panda workbench task infeasible in the C-space of its first 3 joints.

Levels 1 and 2 are skipped (links 1 and 2 cannot reach any obstacle); level 3 proves
that link 3 can never swing into the opening at the frame's near end. The feasible
variant, with the near end moved outwards, is then solved by RRT-Connect.

Run from the repository root:  python examples/quotient_7dof.py
"""

import logging
from pathlib import Path

from nopath import Options, load_scene
from nopath.quotient import LadderOptions, LevelReport, ladder
from nopath.planning.race import rrt_connect

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"


def log_level(report: LevelReport) -> None:
    logging.info("  k = %d  grid %-10s %-10s %7.3f s  %7d checks  (%s)", report.k,
                 "x".join(map(str, report.grid.shape)), report.verdict, report.time_s, report.checks, report.reason)


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("nopath").setLevel(logging.WARNING)  # the per-level lines below say it all
    scene = load_scene(SCENES / "s8.yaml")
    for cells in (36, 48, 72):
        logging.info("S8 at %d cells per joint:", cells)
        result = ladder(scene, LadderOptions(cells=cells, timeout=60.0, detector=Options(seed=0)), progress=log_level)
        logging.info("  -> %s (proven at k = %s) in %.3f s\n", result.verdict, result.proved_at, result.time_s)
    feasible = load_scene(SCENES / "s8_feasible.yaml")
    status, path, seconds = rrt_connect(feasible, 30.0, seed=0)
    logging.info("S8 feasible variant: RRT-Connect %s in %.3f s (%d waypoints)", status, seconds,
                 0 if path is None else len(path))


if __name__ == "__main__":
    main()
