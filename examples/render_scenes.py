"""Render every bundled scene (C-space slice and workspace) into data/scenes/img/.

Run from the repository root:  python examples/render_scenes.py
The README shows these pictures.
"""

from __future__ import annotations

import logging
from pathlib import Path

from nopath.model.scene import load_scene
from nopath.plot import plot_scene

__all__ = ["main"]

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Write ``data/scenes/img/<scene>.png`` for every ``data/scenes/*.yaml``."""
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    out = ROOT / "data" / "scenes" / "img"
    out.mkdir(exist_ok=True)
    for path in sorted((ROOT / "data" / "scenes").glob("*.yaml")):
        scene = load_scene(path)
        cells = None if scene.robot.ndim == 2 else 36
        plot_scene(scene, scene.grid(cells), out / f"{path.stem}.png")


if __name__ == "__main__":
    main()
