"""The paper's delta* values in :mod:`nopath.resolution.paper` (and the Fig. 3 sample
counts in :class:`~nopath.resolution.DeltaOptions`) against the paper's ``.tex`` source.

The paper gives them in its text, not in a table (Section "Computing delta*" for the
sphere of Fig. 3, Section "Experimental Analysis" for S2-S6); the sentences are parsed
here, so a wrong transcription fails. The source is found in ``$NOPATH_PAPER_DIR``, else
in the first ``shared/paper`` folder above this file.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from nopath.cli.resolution import markdown_table, paper_json
from nopath.model.scene import load_scene
from nopath.resolution import PAPER_DELTA_STAR_DEG, PAPER_SPHERE, SPHERE_SCENE, DeltaOptions, DeltaReport, paper_delta

SCENES = Path(__file__).resolve().parents[1] / "data" / "scenes"
NUMBER = r"([0-9][0-9,]*(?:\.[0-9]+)?)"


def _paper_dir() -> Path | None:
    if os.environ.get("NOPATH_PAPER_DIR"):
        return Path(os.environ["NOPATH_PAPER_DIR"])
    for up in Path(__file__).resolve().parents:
        if (up / "shared" / "paper").is_dir():
            return up / "shared" / "paper"
    return None


@pytest.fixture(scope="module")
def tex() -> str:
    folder = _paper_dir()
    files = sorted(folder.glob("*.tex")) if folder else []
    if not files:
        pytest.skip("the paper's .tex source is not here (set NOPATH_PAPER_DIR)")
    text = "\n".join(f.read_text(encoding="utf-8") for f in files)
    return re.sub(r"\s+", " ", text)


def _number(s: str) -> float:
    return float(s.replace(",", ""))


def _search(pattern: str, tex: str) -> re.Match:
    m = re.search(pattern, tex)
    assert m, f"the paper no longer says {pattern!r}"
    return m


@pytest.fixture(scope="module")
def sphere(tex) -> dict[str, tuple[float, float]]:
    """method -> (delta* deg, runtime s) from "Algorithm 4 yields ... whereas the numerical ..."."""
    m = _search(r"Algorithm~\\ref\{alg:estimate_d\} yields a value of \$\\delta\^\\star = " + NUMBER
                + r"\^\\circ\$ and completes in " + NUMBER + r" seconds.*?numerical implementation of~\\eqref\{eq:delta_star\} "
                r"yields \$\\delta\^\\star = " + NUMBER + r"\^\\circ\$ and requires approximately " + NUMBER + " seconds", tex)
    a, ta, n, tn = map(_number, m.groups())
    return {"algorithm4": (a, ta), "numerical": (n, tn)}


@pytest.fixture(scope="module")
def scenes(tex) -> dict[str, float]:
    """scene -> delta* (deg) from "The resulting values of delta* for S_2 to S_6 are ..., respectively"."""
    m = _search(r"The resulting values of \$\\delta\^\\star\$ for \$S_(\d)\$ to \$S_(\d)\$ are (.*?)respectively", tex)
    first, last = int(m.group(1)), int(m.group(2))
    values = [_number(v) for v in re.findall(r"\$" + NUMBER + r"\^\\circ\$", m.group(3))]
    assert len(values) == last - first + 1, (m.group(0), values)
    return {f"s{k}": v for k, v in zip(range(first, last + 1), values)}


def test_sphere_values_match_the_paper(sphere):
    assert PAPER_SPHERE == sphere


def test_scene_values_match_the_paper(scenes):
    assert PAPER_DELTA_STAR_DEG == scenes


def test_fig3_sample_counts_are_the_papers(tex):
    """S = 200 face points, 80,000 configurations and 50 chord points (Fig. 3 comparison)."""
    m = _search(r"For Algorithm~\\ref\{alg:estimate_d\}, " + NUMBER + r" points are sampled uniformly from the obstacle "
                r"surface\. To numerically evaluate~\\eqref\{eq:delta_star\}, we sample " + NUMBER
                + r" random joint configurations.*? and " + NUMBER + r" points are sampled uniformly along the chord", tex)
    samples, configs, chord = map(_number, m.groups())
    defaults = DeltaOptions()
    assert (defaults.samples, defaults.configs, defaults.chord_points) == (samples, configs, chord)


def test_sphere_scene_is_the_papers(tex):
    """The bundled sphere scene: one sphere of the paper's radius (m)."""
    radius = _number(_search(r"a spherical obstacle of radius " + NUMBER + " m", tex).group(1))
    scene = load_scene(SCENES / f"{SPHERE_SCENE}.yaml")
    assert [(o.shape, o.radius) for o in scene.obstacles] == [("sphere", pytest.approx(radius))]


def test_rendered_paper_values_are_the_papers(sphere, scenes):
    """What ``nopath resolution --json`` and ``--markdown`` show as the paper's values."""
    assert paper_json(SPHERE_SCENE) == {m: {"delta_deg": d, "runtime_s": s} for m, (d, s) in sphere.items()}
    for name, deg in scenes.items():
        assert paper_json(name) == {"algorithm4": {"delta_deg": deg}}
        assert paper_delta(name) == {"algorithm4": (deg, None)}
    assert paper_json("two_link_torus") == {} and paper_delta("two_link_torus") == {}

    class _Scene:
        name = "s3"

    rep = DeltaReport("algorithm4", 0.1, "x", (), 200, 1.0, 0.9, (3, 3), 9)
    assert markdown_table([("s3.yaml", _Scene(), [rep])], "cmd").splitlines()[-1].endswith(f"| {scenes['s3']:.2f} |")
