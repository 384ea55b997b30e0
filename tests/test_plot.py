"""The scene picture: the C-space data it draws, checked against a brute-force reference,
and the PNG it writes.

The reference is :func:`ground_truth.brute_force_free` (a plain serial Pinocchio check
of every cell centre against every pair) and a breadth-first search for components;
neither shares code with :mod:`nopath.plot` or the link-wise checker.
"""

from pathlib import Path

import numpy as np
import pytest

from ground_truth import bfs_labels, brute_force_free
from nopath.cli import main
from nopath.exceptions import GridTooLargeError, NopathError, RobotError
from nopath.model.robot_models import example_robot_data_dir
from nopath.model.scene import load_scene, scene_from_dict
from nopath.plot import BLOCKED_COLOUR, MAX_PLOT_CHECKS, cspace_slice, plot_scene, scene_figure

ROOT = Path(__file__).resolve().parents[1]
TORUS = ROOT / "data" / "scenes" / "two_link_torus.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

THREE_LINKS = {
    "name": "three_links",
    "robot": {"type": "planar_chain", "links": [{"length": 1.0, "width": 0.1}] * 2
              + [{"length": 0.5, "width": 0.1, "shape": "capsule"}]},
    "obstacles": [{"shape": "box", "size": [0.2, 0.2], "position": [0.0, 1.2], "yaw": 0.3},
                  {"shape": "cylinder", "radius": 0.2, "position": [1.5, -1.0]}],
    "start": [0.0, 0.3, 0.3],
    "goal": [2.5, -0.3, 0.0],
    "resolution": 10,
}
ONE_LINK = {
    "name": "one_link",
    "robot": {"type": "planar_chain", "links": [{"length": 1.0, "width": 0.08}]},
    "obstacles": [{"name": "post", "shape": "box", "size": [0.16, 0.16], "position": [0.6, 0.0]},
                  {"name": "wall", "shape": "box", "size": [0.1, 0.6], "position": [-0.5, 0.0]}],
    "start": [1.0],
    "goal": [-1.5],
    "resolution": 36,
}


def _check_png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 20_000  # two panels with colour, not a blank canvas


def _same_partition(labels: np.ndarray, reference: np.ndarray) -> None:
    """``labels`` and ``reference`` split the cells into the same components (0 = blocked)."""
    pairs = set(zip(labels.ravel().tolist(), reference.ravel().tolist()))
    assert len({a for a, _ in pairs}) == len(pairs) == len({b for _, b in pairs})  # a bijection
    assert all((a == 0) == (b == 0) for a, b in pairs)


def _cspace_image(fig) -> tuple[np.ndarray, np.ndarray]:
    """The C-space panel's image as drawn: its values and their RGB colours."""
    image = fig.axes[0].images[0]
    values = np.asarray(image.get_array())
    return values, image.to_rgba(values)[..., :3]


# -- the data the C-space panel draws ----------------------------------------------------------
def test_torus_cells_and_components_match_brute_force():
    scene = load_scene(TORUS)
    grid = scene.grid(24)
    cs = cspace_slice(scene, grid)
    want = brute_force_free(scene.robot, scene.obstacles, grid)
    assert cs.axes == (0, 1) and not cs.sliced
    assert 0.1 < want.mean() < 0.9  # both kinds of cells, so an inverted bitmap cannot pass
    np.testing.assert_array_equal(cs.free, want)
    reference = bfs_labels(want, grid.wraps)
    assert cs.count == reference.max() == 3  # the three sectors of the scene's description
    _same_partition(cs.labels, reference)
    assert (cs.start, cs.goal) == (grid.cell_of(scene.start), grid.cell_of(scene.goal))
    assert reference[cs.start] != reference[cs.goal]
    assert cs.state() == "start and goal NOT connected"


def test_swapped_axes_transpose_the_bitmap():
    scene = load_scene(TORUS)
    grid = scene.grid(12)
    cs = cspace_slice(scene, grid, axes=(1, 0))
    np.testing.assert_array_equal(cs.free, brute_force_free(scene.robot, scene.obstacles, grid).T)
    assert cs.start == grid.cell_of(scene.start)[::-1]


def test_slice_of_three_joints_is_the_start_plane():
    scene = scene_from_dict(THREE_LINKS)
    grid = scene.grid()
    cs = cspace_slice(scene, grid, axes=(1, 2))
    start = grid.cell_of(scene.start)
    want = brute_force_free(scene.robot, scene.obstacles, grid)[start[0]]
    assert cs.sliced and cs.free.shape == (10, 10)
    assert 0 < want.sum() < want.size
    np.testing.assert_array_equal(cs.free, want)
    _same_partition(cs.labels, bfs_labels(want, (grid.wraps[1], grid.wraps[2])))
    assert cs.goal == grid.cell_of(scene.goal)[1:]  # projected onto the slice


def test_one_joint_is_a_line_of_cells(tmp_path):
    scene = scene_from_dict(ONE_LINK)
    grid = scene.grid()
    cs = cspace_slice(scene, grid)
    want = brute_force_free(scene.robot, scene.obstacles, grid)
    assert cs.axes == (0,) and cs.free.shape == (36,)
    np.testing.assert_array_equal(cs.free, want)
    assert cs.count == 2  # two posts cut the circle of link angles into two arcs
    assert cs.state() == "start and goal NOT connected"
    assert cs.image().shape == (1, 36)
    out = tmp_path / "line.png"
    plot_scene(scene, grid, out)
    _check_png(out)


# -- what the figure shows ----------------------------------------------------------------------
def test_figure_draws_blocked_cells_in_the_blocked_colour():
    scene = load_scene(TORUS)
    grid = scene.grid(24)
    want = brute_force_free(scene.robot, scene.obstacles, grid)
    fig = scene_figure(scene, grid)
    values, rgb = _cspace_image(fig)
    assert values.shape == (24, 24)  # rows: joint 2, columns: joint 1
    blocked = np.all(np.isclose(rgb, BLOCKED_COLOUR), axis=-1)
    np.testing.assert_array_equal(blocked, ~want.T)
    free_colours = {tuple(c) for c in rgb[want.T].round(3).tolist()}
    assert len(free_colours) == 3  # one colour per free component
    assert fig.axes[0].images[0].get_extent() == pytest.approx([-180, 180, -180, 180])
    assert "3 free components" in fig.axes[0].get_title()
    assert "NOT connected" in fig.axes[0].get_title()


def test_figure_of_a_slice_and_of_a_line():
    sliced = scene_from_dict(THREE_LINKS)
    grid = sliced.grid()
    values, rgb = _cspace_image(scene_figure(sliced, grid, axes=(1, 2)))
    want = brute_force_free(sliced.robot, sliced.obstacles, grid)[grid.cell_of(sliced.start)[0]]
    np.testing.assert_array_equal(np.all(np.isclose(rgb, BLOCKED_COLOUR), axis=-1), ~want.T)
    line = scene_from_dict(ONE_LINK)
    values, rgb = _cspace_image(scene_figure(line, line.grid()))
    want = brute_force_free(line.robot, line.obstacles, line.grid())
    np.testing.assert_array_equal(np.all(np.isclose(rgb, BLOCKED_COLOUR), axis=-1), ~want[None, :])


# -- the PNG ------------------------------------------------------------------------------------
def test_two_link_torus(tmp_path):
    scene = load_scene(TORUS)
    out = tmp_path / "torus.png"
    plot_scene(scene, scene.grid(), out)
    _check_png(out)


def test_swapped_axes_and_slice_png(tmp_path):
    scene = load_scene(TORUS)
    plot_scene(scene, scene.grid(12), tmp_path / "torus12.png", axes=(1, 0))
    _check_png(tmp_path / "torus12.png")
    sliced = scene_from_dict(THREE_LINKS)
    plot_scene(sliced, sliced.grid(), tmp_path / "slice.png", axes=(1, 2))
    _check_png(tmp_path / "slice.png")


def test_too_many_checks_is_refused(tmp_path):
    scene = load_scene(TORUS)
    side = int(np.sqrt(MAX_PLOT_CHECKS)) + 2
    out = tmp_path / "big.png"
    with pytest.raises(GridTooLargeError, match="collision checks.*--resolution"):
        plot_scene(scene, scene.grid(side), out)
    assert not out.exists()


def test_bad_axes(tmp_path):
    scene = load_scene(TORUS)
    for axes in ((0, 0), (0, 2), (0,)):
        with pytest.raises(NopathError, match="two different joint"):
            plot_scene(scene, scene.grid(), tmp_path / "x.png", axes=axes)
    line = scene_from_dict(ONE_LINK)
    with pytest.raises(NopathError, match="1 active joint"):
        plot_scene(line, line.grid(), tmp_path / "x.png", axes=(0, 1))
    assert not (tmp_path / "x.png").exists()


def test_cli_plots_one_joint_and_refuses_axes_it_cannot_use(tmp_path, capsys):
    import yaml

    path = tmp_path / "one_link.yaml"
    path.write_text(yaml.safe_dump(ONE_LINK), encoding="utf-8")
    out = tmp_path / "one.png"
    assert main(["plot", str(path), "--out", str(out)]) == 0
    _check_png(out)
    assert main(["plot", str(path), "--out", str(out), "--axes", "0", "1"]) == 2
    err = capsys.readouterr().err
    assert "1 active joint" in err and "without --axes" in err
    assert main(["plot", str(TORUS), "--out", str(out), "--axes", "0", "2"]) == 2
    assert "--axes 2 is not an active joint index; valid: 0..1" in capsys.readouterr().err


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
    grid = scene.grid()
    want = brute_force_free(scene.robot, scene.obstacles, grid)
    assert 0 < want.sum() < want.size
    np.testing.assert_array_equal(cspace_slice(scene, grid).free, want)
    out = tmp_path / "kinova.png"
    plot_scene(scene, grid, out)
    _check_png(out)


def test_cli_refuses_an_output_folder_that_does_not_exist(tmp_path, capsys):
    scene = str(Path(__file__).resolve().parents[1] / "data" / "scenes" / "two_link_torus.yaml")
    for out, words in ((str(tmp_path / "no" / "x.png"), "does not exist"), (str(tmp_path), "must name a .png"),
                       (str(tmp_path / "f.txt" / "x.png"), "is not a folder")):
        (tmp_path / "f.txt").write_text("", encoding="ascii")
        assert main(["plot", scene, "--out", out]) == 2
        err = capsys.readouterr().err.splitlines()
        assert len(err) == 1 and err[0].startswith("nopath: error: --out") and words in err[0], err
