"""Algorithm 6: race RRT-Connect against nopath on an infeasible and a feasible query.

Run from the repository root:  python examples/race.py
"""

import logging
from pathlib import Path

from nopath import load_scene
from nopath.planning.race import race

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    torus = load_scene(SCENES / "two_link_torus.yaml")
    queries = [
        ("two_link_torus, infeasible", torus, None),
        ("two_link_torus, goal in the start's component", torus, [1.2, -0.5]),
        ("s2, infeasible", load_scene(SCENES / "s2.yaml"), None),
    ]
    for feasible_name in ("s3_feasible", "s4_feasible", "s6_feasible"):
        path = SCENES / f"{feasible_name}.yaml"
        if path.is_file():
            queries.append((feasible_name, load_scene(path), None))
    for label, scene, goal in queries:
        res = race(scene, 60.0, goal=goal)
        logging.info("%-45s %-10s won by %-11s in %.3f s", label, res.verdict, res.winner, res.time_s)


if __name__ == "__main__":
    main()
