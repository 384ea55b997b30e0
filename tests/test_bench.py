"""The benchmark harness: ``nopath bench --tiny`` writes every output file, and each parses."""

import contextlib
import io
import itertools
import json
import sqlite3

import numpy as np
import pytest

from nopath.bench.baselines import astar_connected, brute_force
from nopath.bench.harness import SUITES
from nopath.bench.variants import obstacle_volume, scaled_obstacles
from nopath.cli import main
from nopath.exceptions import NopathError
from nopath.model.scene import load_scene
from nopath.model.scenes import bundled_scene
from nopath.proof.segmentation import RunSegmenter

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def tiny(tiny_bench):
    """The folder of the session's ``nopath bench --tiny --out DIR`` run (tests/conftest.py)."""
    assert tiny_bench.code == 0, tiny_bench.stderr
    assert set(tiny_bench.results) == set(SUITES)  # every suite ran, through the harness
    return tiny_bench.out


def test_every_suite_writes_a_markdown_table(tiny):
    for name in SUITES:
        text = (tiny / f"{name}.md").read_text(encoding="utf-8")
        assert "Machine:" in text and f"nopath bench --suite {name} --tiny" in text
        rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| ---")]
        assert len(rows) >= 2, name  # a header and at least one data row


def test_runs_json_holds_every_suite(tiny):
    data = json.loads((tiny / "runs.json").read_text(encoding="utf-8"))
    assert data["mode"] == "tiny" and set(data["suites"]) == set(SUITES)
    for name, suite in data["suites"].items():
        assert suite["runs"], name
    table1 = data["suites"]["table1"]["runs"]
    assert {r["strategy"] for r in table1} >= {"default", "paper"}
    assert all(r["verdict"] == "infeasible" and r["peak_rss_mb"] >= 0 for r in table1)


def test_plots_are_png(tiny):
    pngs = sorted(tiny.glob("*.png"))
    assert {p.name for p in pngs} >= {"table1.png", "sweeps.png", "scaling.png"}
    for p in pngs:
        assert p.read_bytes()[:8] == PNG_MAGIC


def test_ompl_log_parses_into_a_database_with_nopath_runs(tiny):
    log = (tiny / "ompl.log").read_text(encoding="utf-8")
    assert "infeasibility proven BOOLEAN" in log
    con = sqlite3.connect(tiny / "ompl.db")
    rows = con.execute("select plannerConfigs.name, runs.infeasibility_proven from runs join plannerConfigs "
                       "on runs.plannerid = plannerConfigs.id").fetchall()
    con.close()
    nopath = [r for r in rows if "NoPath" in r[0]]
    assert nopath and all(r[1] == 1 for r in nopath)
    assert any("RRTConnect" in r[0] and r[1] == 0 for r in rows)


def test_bad_suite_and_trials_are_refused(capsys):
    assert main(["bench", "--tiny", "--suite", "table9"]) == 2
    assert "--suite" in capsys.readouterr().err
    assert main(["bench", "--tiny", "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err


def test_scaled_obstacles_change_the_volume_by_the_factor():
    scene = load_scene(bundled_scene("two_link_torus"))
    v0 = sum(obstacle_volume(o) for o in scene.obstacles)
    for factor in (4 / 11, 2.4):
        v = sum(obstacle_volume(o) for o in scaled_obstacles(scene.obstacles, factor))
        assert v == pytest.approx(factor * v0, rel=1e-9)
    with pytest.raises(NopathError):
        scaled_obstacles(scene.obstacles, 0.0)


def test_astar_agrees_with_segmentation_on_random_bitmaps():
    rng = np.random.default_rng(0)
    for trial in range(30):
        shape = tuple(int(v) for v in rng.integers(3, 7, size=3))
        wraps = tuple(bool(v) for v in rng.integers(0, 2, size=3))
        free = rng.random(shape) > 0.55
        s = tuple(int(rng.integers(0, n)) for n in shape)
        g = tuple(int(rng.integers(0, n)) for n in shape)
        free[s] = free[g] = True
        found, expanded = astar_connected(free, wraps, s, g)
        assert found == RunSegmenter(shape, wraps).connected(free, s, g), trial
        assert 1 <= expanded <= int(free.sum())


def _flood_labels(free: np.ndarray, wraps: tuple[bool, ...]) -> np.ndarray:
    """Component labels (0 blocked) by a plain flood fill over all 3^n - 1 neighbours."""
    labels = np.zeros(free.shape, dtype=int)
    steps = [o for o in itertools.product((-1, 0, 1), repeat=free.ndim) if any(o)]
    for seed in zip(*np.nonzero(free)):
        if labels[seed]:
            continue
        labels[seed] = labels.max() + 1
        todo = [seed]
        while todo:
            cell = todo.pop()
            for o in steps:
                nb = tuple((c + d) % n if w else c + d for c, d, n, w in zip(cell, o, free.shape, wraps))
                if all(0 <= v < n for v, n in zip(nb, free.shape)) and free[nb] and not labels[nb]:
                    labels[nb] = labels[cell]
                    todo.append(nb)
    return labels


def test_brute_force_matches_the_torus_components():
    scene = load_scene(bundled_scene("two_link_torus"))
    grid = scene.grid()
    res = brute_force(scene.checker(), grid, scene.start, scene.goal, budget=60.0)
    cells = np.stack(np.unravel_index(np.arange(grid.size), grid.shape), axis=1)
    free = ~scene.checker().in_collision(grid.centres(cells)).reshape(grid.shape)
    labels = _flood_labels(free, grid.wraps)
    s, g = grid.cell_of(scene.start), grid.cell_of(scene.goal)
    assert res.checks == res.cells == grid.size and res.components == labels.max()
    assert res.verdict == ("feasible" if labels[s] == labels[g] else "infeasible")


def test_a_failing_task_is_reported_with_its_message():
    from nopath.bench.child import BenchError, in_child
    from nopath.bench.tasks import task_detector

    with pytest.raises(BenchError, match="no bundled scene 'no_such_scene'"):
        in_child(task_detector, ("no_such_scene", 1.0), None, [], limit=60.0)


def test_a_later_run_of_one_suite_keeps_the_other_suites_runs(tiny, tmp_path):
    import shutil

    out = tmp_path / "again"
    shutil.copytree(tiny, out)
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(["bench", "--tiny", "--suite", "certified", "--out", str(out)]) == 0
    data = json.loads((out / "runs.json").read_text(encoding="utf-8"))
    assert set(data["suites"]) == set(SUITES)
    assert "--suite certified" in data["suites"]["certified"]["command"]
    assert "--suite" not in data["suites"]["table1"]["command"]  # still the first run's entry
