"""S7: prove the 6-DOF UR5 shelf task infeasible in the C-space of its first 3 joints.

The ladder (paper, "Scaling to Higher Dimensions") tries joints 1..k for k = 1, 2, ...
and stops at the first level whose sub-chain cannot join start and goal. For S7 that
is k = 3: the forearm cannot get into the shelf's port. The feasible variant, with
the panel moved aside, is then solved by RRT-Connect.

Run from the repository root:  python examples/quotient_6dof.py
"""

import logging
from pathlib import Path

from nopath import Options, load_scene
from nopath.quotient import LadderOptions, LevelReport, ladder
from nopath.planning.race import rrt_connect

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"


def log_level(report: LevelReport) -> None:
    logging.info("  k = %d  grid %-10s %-10s %7.3f s  %7d checks  %8d cells seeded  (%s)", report.k,
                 "x".join(map(str, report.grid.shape)), report.verdict, report.time_s, report.checks,
                 report.seeded_cells, report.reason)


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("nopath").setLevel(logging.WARNING)  # the per-level lines below say it all
    scene = load_scene(SCENES / "s7.yaml")
    for cells in (36, 48, 72):
        logging.info("S7 at %d cells per joint:", cells)
        result = ladder(scene, LadderOptions(cells=cells, timeout=60.0, detector=Options(seed=0)), progress=log_level)
        logging.info("  -> %s (proven at k = %s) in %.3f s\n", result.verdict, result.proved_at, result.time_s)
    feasible = load_scene(SCENES / "s7_feasible.yaml")
    status, path, seconds = rrt_connect(feasible, 30.0, seed=0)
    logging.info("S7 feasible variant: RRT-Connect %s in %.3f s (%d waypoints)", status, seconds,
                 0 if path is None else len(path))


if __name__ == "__main__":
    main()
