"""Paths of the bundled scenes the tests share."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The two-link torus (infeasible) and a goal in its start's component (feasible).
TORUS = ROOT / "data" / "scenes" / "two_link_torus.yaml"
SAME_COMPONENT_GOAL = [1.2, -0.5]
