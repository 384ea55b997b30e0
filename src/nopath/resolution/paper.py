"""The paper's delta* values, transcribed (Section "Computing delta*" and Section "Experimental Analysis").

Two sources in the paper's text (not a table):

* the sphere scene of Fig. 3 (``data/scenes/sphere_delta.yaml``): "Algorithm 4 yields a
  value of delta* = 7.54 deg and completes in 15 seconds on average, whereas the
  numerical implementation of eq. delta_star yields delta* = 6.97 deg and requires
  approximately 170 seconds";
* the scenes S2-S6: "The resulting values of delta* for S2 to S6 are 41.79 deg,
  15.44 deg, 15.25 deg, 23.51 deg, and 16.72 deg, respectively" (Algorithm 4).

``tests/test_resolution_paper.py`` parses both sentences from the paper's ``.tex``
source and checks these numbers against them.
"""

from __future__ import annotations

__all__ = ["PAPER_DELTA_STAR_DEG", "PAPER_SPHERE", "SPHERE_SCENE", "paper_delta"]

#: Name of the paper's sphere scene (Fig. 3).
SPHERE_SCENE = "sphere_delta"
#: The paper's sphere scene (Fig. 3): method -> (delta* in deg, runtime in s).
PAPER_SPHERE: dict[str, tuple[float, float]] = {"algorithm4": (7.54, 15.0), "numerical": (6.97, 170.0)}
#: The paper's delta* from Algorithm 4 for its scenes S2-S6 (deg).
PAPER_DELTA_STAR_DEG: dict[str, float] = {"s2": 41.79, "s3": 15.44, "s4": 15.25, "s5": 23.51, "s6": 16.72}


def paper_delta(scene_name: str) -> dict[str, tuple[float, float | None]]:
    """The paper's delta* for a scene: method -> (delta* in deg, runtime in s or None).

    ``{}`` for a scene the paper gives no delta* for. The sphere scene has both methods
    with their runtimes; S2-S6 have ``"algorithm4"`` only, without a runtime.
    """
    if scene_name == SPHERE_SCENE:
        return {method: (deg, sec) for method, (deg, sec) in PAPER_SPHERE.items()}
    if scene_name in PAPER_DELTA_STAR_DEG:
        return {"algorithm4": (PAPER_DELTA_STAR_DEG[scene_name], None)}
    return {}
