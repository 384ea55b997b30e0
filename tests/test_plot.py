"""The scene picture: C-space and workspace panels written to a PNG."""

from pathlib import Path

import numpy as np
import pytest

from nopath.exceptions import GridTooLargeError, NopathError, RobotError
from nopath.plot import MAX_PLOT_CHECKS, plot_scene
from nopath.model.robot_models import example_robot_data_dir
from nopath.model.scene import load_scene, scene_from_dict

ROOT = Path(__file__).resolve().parents[1]
TORUS = ROOT / "data" / "scenes" / "two_link_torus.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _check_png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 20_000  # two panels with colour, not a blank canvas


def test_two_link_torus(tmp_path):
    scene = load_scene(TORUS)
    out = tmp_path / "torus.png"
    plot_scene(scene, scene.grid(), out)
    _check_png(out)


def test_swapped_axes_and_coarse_grid(tmp_path):
    scene = load_scene(TORUS)
    out = tmp_path / "torus12.png"
    plot_scene(scene, scene.grid(12), out, axes=(1, 0))
    _check_png(out)


def test_slice_of_three_joints(tmp_path):
    scene = scene_from_dict({
        "name": "three_links",
        "robot": {"type": "planar_chain", "links": [{"length": 1.0, "width": 0.1}] * 2
                  + [{"length": 0.5, "width": 0.1, "shape": "capsule"}]},
        "obstacles": [{"shape": "box", "size": [0.2, 0.2], "position": [0.0, 1.2], "yaw": 0.3},
                      {"shape": "cylinder", "radius": 0.2, "position": [1.5, -1.0]}],
        "start": [0.0, 0.3, 0.3],
        "goal": [2.5, -0.3, 0.0],
        "resolution": 16,
    })
    out = tmp_path / "slice.png"
    plot_scene(scene, scene.grid(), out, axes=(1, 2))
    _check_png(out)


def test_too_many_checks_is_refused(tmp_path):
    scene = load_scene(TORUS)
    side = int(np.sqrt(MAX_PLOT_CHECKS)) + 2
    out = tmp_path / "big.png"
    with pytest.raises(GridTooLargeError, match="collision checks.*--resolution"):
        plot_scene(scene, scene.grid(side), out)
    assert not out.exists()


def test_bad_axes(tmp_path):
    scene = load_scene(TORUS)
    with pytest.raises(NopathError, match="two different joint"):
        plot_scene(scene, scene.grid(), tmp_path / "x.png", axes=(0, 0))


def test_three_d_robot(tmp_path):
    try:
        example_robot_data_dir()
    except RobotError:
        pytest.skip("example-robot-data is not installed")
    scene = scene_from_dict({
        "name": "kinova_plot",
        "robot": {"type": "example_robot_data", "name": "kinova"},
        "joints": {"active": ["j2s6s200_joint_1", "j2s6s200_joint_2"]},
        "obstacles": [{"shape": "box", "size": [0.3, 0.3, 0.3], "position": [0.5, 0.0, 0.4]},
                      {"shape": "sphere", "radius": 0.1, "position": [-0.4, 0.3, 0.5]},
                      {"shape": "cylinder", "radius": 0.05, "length": 0.6, "position": [0.0, -0.5, 0.3]}],
        "start": [0.0, 3.14],
        "goal": [1.5, 3.5],
        "resolution": 12,
    })
    out = tmp_path / "kinova.png"
    plot_scene(scene, scene.grid(), out)
    _check_png(out)
