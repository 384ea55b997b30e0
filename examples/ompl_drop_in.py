"""nopath as a drop-in OMPL planner: SimpleSetup, then a Benchmark against RRT-Connect.

Run from the repository root:  python examples/ompl_drop_in.py
Writes ompl_drop_in.log (an OMPL benchmark log; `ompl_benchmark_statistics` turns it
into a database that Planner Arena opens).
"""

import logging
from pathlib import Path

from ompl import geometric as og
from ompl import tools as ot

from nopath import load_scene
from nopath.planning.ompl_planner import BenchmarkRecorder, InfeasibilityPlanner, quiet_ompl
from nopath.planning.ompl_space import JointSpace

SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "s2.yaml"


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    quiet_ompl()
    scene = load_scene(SCENE)
    grid = scene.grid()
    checker = scene.checker()
    space = JointSpace(grid)  # SO2 for joints without limits, bounded reals otherwise
    si, validity = space.space_information(checker)

    ss = space.simple_setup(si, scene.start, scene.goal)
    planner = InfeasibilityPlanner(si, space, checker)
    ss.setPlanner(planner)
    status = ss.solve(30.0)
    logging.info("SimpleSetup.solve: %s (%s)", status.getStatus().name, planner.last_result.reason)

    bench = ot.Benchmark(ss, "s2")
    bench.addPlanner(InfeasibilityPlanner(si, space, checker))
    bench.addPlanner(og.RRTConnect(si))
    recorder = BenchmarkRecorder()  # adds "infeasibility proven" and nopath's counters to each run
    bench.setPostRunEvent(recorder.post_run)
    bench.benchmark(ot.Request(2.0, 4096.0, 5, 0.05, False, False, False))
    recorder.save(bench, "ompl_drop_in.log")
    for name, runs in recorder.runs.items():
        proven = sum(r["infeasibility proven BOOLEAN"] == "1" for r in runs)
        logging.info("%s: infeasibility proven in %d of %d runs", name, proven, len(runs))
    logging.info("wrote ompl_drop_in.log")


if __name__ == "__main__":
    main()
