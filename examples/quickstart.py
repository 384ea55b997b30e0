"""Prove a bundled scene infeasible from Python, then show the same at a coarse grid.

Run from the repository root:  python examples/quickstart.py
"""

import logging
import nopath

SCENES = nopath.scenes_dir()


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    scene = nopath.load_scene(SCENES / "two_link_torus.yaml")
    for cells in (36, 12):
        result = nopath.prove(scene, grid=scene.grid(cells), options=nopath.Options(seed=0))
        logging.info("%dx%d: %s (%s); %d collision checks in %.3f s", cells, cells, result.verdict,
                     result.reason, result.collision_checks, result.time_s)
    # At 12 cells (30 deg) the grid is too coarse: it wrongly joins the components,
    # exactly as the paper's Fig. 2e warns. The resolution issue adds delta* to choose it.


if __name__ == "__main__":
    main()
