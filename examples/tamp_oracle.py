"""A pick-and-place-like loop of feasibility queries in one scene, with an obstacle move.

Run from the repository root:  python examples/tamp_oracle.py
The oracle keeps its bitmap between queries: repeated and related queries get cheaper.
"""

import logging
import time
from pathlib import Path

import numpy as np

from nopath import load_scene
from nopath.planning.oracle import Oracle

SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "s2.yaml"


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    scene = load_scene(SCENE)
    rng = np.random.default_rng(0)
    checker = scene.checker()
    grid = scene.grid()

    def random_free_config():
        while True:
            q = rng.uniform(grid.lower, grid.upper)
            if checker.is_free(q):
                return q

    # "grasp" and "place" configurations a task planner would ask about, some repeated
    poses = [scene.start, scene.goal] + [random_free_config() for _ in range(4)]
    plan = [(0, 1), (0, 2), (2, 3), (0, 1), (3, 4), (4, 1), (0, 5), (0, 1), (5, 1)]
    with Oracle(scene, grid) as oracle:
        for k, (a, b) in enumerate(plan):
            t0 = time.perf_counter()
            res = oracle.query(poses[a], poses[b], time_limit=30.0)
            logging.info("query %d  pose %d -> %d: %-10s by %-11s %.4f s", k, a, b, res.verdict, res.winner,
                         time.perf_counter() - t0)
        logging.info("moving post_up out of the way: the oracle forgets every cell")
        oracle.move_obstacle("post_up", position=(0.0, 2.6, 0.0))
        res = oracle.query(poses[0], poses[1], time_limit=30.0)
        logging.info("query after the move  pose 0 -> 1: %s by %s in %.4f s", res.verdict, res.winner, res.time_s)


if __name__ == "__main__":
    main()
