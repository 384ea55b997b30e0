"""Property-based fuzzing of what a user types: scene files and command lines.

Every input must end in a verdict (exit 0), unknown (exit 3) or bad input (exit 2, with
one ``nopath: error:`` line on stderr that names the scene file when the scene is at
fault): never a traceback, never exit 1.

The properties run ``nopath.cli.main(argv)`` in this process, with short budgets, on
mutations of the bundled scenes (wrong types, missing and extra keys, NaN, inf, huge and
negative numbers, wrong vector lengths, unknown robots, bad mesh files) and on argument
lists of ``check``, ``solve``, ``plot`` and ``resolution``. Examples are derandomized, so
that a run is repeatable; ``NOPATH_FUZZ_EXAMPLES=N`` runs N random examples per
property instead (to hunt for new crashes). A subprocess case checks the real console.

argparse's own errors (an option's value of the wrong type) print its usage line before
the ``error:`` line; those count as one error line too.
"""

from __future__ import annotations

import contextlib
import copy
import io
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nopath.cli import main
from nopath.model.scenes import bundled_scene

_HUNT = int(os.environ.get("NOPATH_FUZZ_EXAMPLES", "0"))


def _settings(examples: int) -> settings:
    """Derandomized ``examples`` examples, or ``NOPATH_FUZZ_EXAMPLES`` random ones."""
    return settings(max_examples=_HUNT or examples, deadline=None, derandomize=not _HUNT, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


#: Scenes to mutate: 2, 3 and 4 planar joints, quick to load and check; and a Kinova,
#: whose URDF takes about a second to load, so it gets a property of its own with few examples.
BASES = {name: yaml.safe_load(bundled_scene(name).read_text(encoding="utf-8"))
         for name in ("two_link_torus", "s1", "s2", "s3")}
PLANAR = ("two_link_torus", "s1", "s2")

WEIRD: list[Any] = [None, True, False, "", "abc", "nosuch", "kinova", "planar_chain", "urdf", "1e3", "auto",
                    -1, 0, 1, 2, 3, 0.5, -0.5, 1e300, -1e300, 1e-300, math.nan, math.inf, -math.inf,
                    2**31, 2**64, [], [1], [1, 2], [0.1, 0.2, 0.3], [1, 2, 3, 4, 5], [math.nan, 0.0],
                    [math.inf, 1.0], ["a", "b"], [[1]], {}, {"x": 1}, {"cells": math.inf}]


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with bad mesh files: garbage, empty, and a sub-folder."""
    d = tmp_path_factory.mktemp("fuzz")
    (d / "garbage.stl").write_text("not a mesh\n", encoding="ascii")
    (d / "empty.obj").write_bytes(b"")
    (d / "folder.stl").mkdir()
    return d


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path (keys and list indices) into a parsed YAML document."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, prefix + (i,))
    return out


def _at(doc: Any, path: tuple[Any, ...]) -> Any:
    for k in path:
        doc = doc[k]
    return doc


@st.composite
def mutated_scene(draw: st.DrawFn, names: tuple[str, ...] = PLANAR) -> tuple[str, Any]:
    """A bundled scene of ``names`` with one to three mutations."""
    name = draw(st.sampled_from(names))
    doc = copy.deepcopy(BASES[name])
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(doc)
        path = draw(st.sampled_from(paths))
        op = draw(st.sampled_from(["replace", "replace", "delete", "extra", "shorten", "mesh"]))
        if not path:  # the whole document
            doc = copy.deepcopy(draw(st.sampled_from(WEIRD))) if op == "replace" else doc
            continue
        parent, key = _at(doc, path[:-1]), path[-1]
        if op == "replace":
            parent[key] = copy.deepcopy(draw(st.sampled_from(WEIRD)))
        elif op == "delete":
            del parent[key]
        elif op == "extra" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["lenght", "self_colision", "cells", "foo", 3]))] = 1
        elif op == "shorten" and isinstance(parent[key], list) and parent[key]:
            parent[key] = parent[key][:-1]
        elif op == "mesh" and isinstance(doc, dict):
            bad = draw(st.sampled_from(["garbage.stl", "empty.obj", "folder.stl", "missing.stl", 5]))
            doc.setdefault("obstacles", [])
            if isinstance(doc["obstacles"], list):
                doc["obstacles"].append({"name": "m", "shape": "mesh", "file": bad})
    return name, doc


def _run(argv: list[str]) -> tuple[int, str, str]:
    """``main(argv)`` in this process: ``(exit code, stdout, stderr)``; argparse's exit is an exit code."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: usage and one "error:" line
            code = exc.code if isinstance(exc.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def _check_outcome(code: int, err: str, argv: list[str], scene_file: str | None = None) -> None:
    """The outcome rules of the module docstring."""
    assert "Traceback" not in err, (argv, err)
    assert code in (0, 2, 3), (argv, code, err)
    if code == 2:
        errors = [ln for ln in err.splitlines() if "error:" in ln]
        assert len(errors) == 1, (argv, err)
        assert err.rstrip("\n").splitlines()[-1] == errors[0], (argv, err)  # the error is the last line
        if scene_file is not None and errors[0].startswith("nopath: error:"):
            assert scene_file in errors[0], (argv, err)


def _check_scene(case: tuple[str, Any], folder: Path) -> None:
    name, doc = case
    path = folder / f"{name}_mutated.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    argv = ["check", str(path), "--timeout", "0.1", "--no-delta-check"]
    code, _, err = _run(argv)
    _check_outcome(code, err, argv, scene_file=str(path))


@_settings(100)
@given(case=mutated_scene())
def test_mutated_scenes_give_a_verdict_or_a_one_line_error(case: tuple[str, Any], files: Path) -> None:
    _check_scene(case, files)


@_settings(2)
@given(case=mutated_scene(("s3",)))
def test_a_mutated_urdf_scene_gives_a_verdict_or_a_one_line_error(case: tuple[str, Any], files: Path) -> None:
    _check_scene(case, files)


# -- command lines ----------------------------------------------------------------------------
SCENE_ARGS = [str(bundled_scene("two_link_torus")), "/nonexistent/scene.yaml", "/tmp", "README.md", ""]
NUMBERS = ["-1", "0", "1", "2", "3", "0.5", "1e300", "-1e300", "inf", "-inf", "nan", "abc", "99999999999999999999"]


def _options(draw: st.DrawFn, table: dict[str, list[str]]) -> list[str]:
    """Some of the options in ``table`` (option -> values; ``[]`` for a flag), in a drawn order."""
    argv: list[str] = []
    for opt in draw(st.lists(st.sampled_from(sorted(table)), max_size=4, unique=True)):
        argv.append(opt)
        if table[opt]:
            argv.append(draw(st.sampled_from(table[opt])))
    return argv


GRID = {"--resolution": ["auto", "8", "12", "0", "-3", "1", "2", "2147483648", "x", "1e3"],
        "--step": ["10", "30", "0", "-5", "nan", "inf", "1e-300", "abc"]}


@st.composite
def check_argv(draw: st.DrawFn) -> list[str]:
    opts = {"--ns": NUMBERS, "--d": NUMBERS, "--seed": NUMBERS, "--timeout": ["0.05", "0.1", "0", "-1", "nan", "x"],
            "--strategy": ["default", "paper", "nosuch"], "--threads": ["1", "2", "0", "-1", "x"],
            "--max-k": ["1", "2", "3", "0", "x"], "--no-ladder": [], "--json": []}
    grid = _options(draw, {k: v for k, v in GRID.items() if k != "--resolution"} | {"--resolution": ["8", "12", "0"]})
    argv = ["check", draw(st.sampled_from(SCENE_ARGS)), "--no-delta-check", *grid, *_options(draw, opts)]
    if "--timeout" not in argv:
        argv += ["--timeout", "0.1"]
    return argv


@_settings(60)
@given(argv=check_argv())
def test_check_arguments_give_a_verdict_or_a_one_line_error(argv: list[str]) -> None:
    code, _, err = _run(argv)
    _check_outcome(code, err, argv)


@st.composite
def resolution_argv(draw: st.DrawFn) -> list[str]:
    opts = {"--method": ["algorithm4", "numerical", "both", "nosuch"], "--safety": ["0.9", "0", "2", "nan", "-1"],
            "--seed": NUMBERS, "--json": []}
    argv = ["resolution", draw(st.sampled_from(SCENE_ARGS)), *_options(draw, opts),
            "--samples", draw(st.sampled_from(["2", "3", "0", "-1", "x"])),
            "--configs", draw(st.sampled_from(["20", "50", "0", "-2", "x"]))]
    return argv


@_settings(25)
@given(argv=resolution_argv())
def test_resolution_arguments_give_a_verdict_or_a_one_line_error(argv: list[str]) -> None:
    code, _, err = _run(argv)
    _check_outcome(code, err, argv)


@st.composite
def plot_argv(draw: st.DrawFn, out_dir: str) -> list[str]:
    out = draw(st.sampled_from([f"{out_dir}/x.png", "/nonexistent/dir/x.png", f"{out_dir}/x.jpg", out_dir,
                                f"{out_dir}/x.png/y.png"]))
    axes = draw(st.sampled_from([[], ["--axes", "0", "1"], ["--axes", "1", "1"], ["--axes", "0", "7"],
                                 ["--axes", "0"], ["--axes", "x", "1"]]))
    grid = _options(draw, {"--resolution": ["8", "0", "3000", "x"], "--step": GRID["--step"]})
    return ["plot", draw(st.sampled_from(SCENE_ARGS)), "--out", out, *axes, *grid]


@_settings(10)
@given(data=st.data())
def test_plot_arguments_give_a_picture_or_a_one_line_error(data: st.DataObject, files: Path) -> None:
    argv = data.draw(plot_argv(str(files)))
    code, _, err = _run(argv)
    _check_outcome(code, err, argv)


@st.composite
def solve_argv(draw: st.DrawFn) -> list[str]:
    opts = {"--ns": NUMBERS, "--d": NUMBERS, "--seed": NUMBERS, "--json": [],
            "--time-limit": ["0", "-1", "nan", "inf", "1e300", "x"]}
    argv = ["solve", draw(st.sampled_from(SCENE_ARGS)), *_options(draw, opts | GRID)]
    if "--time-limit" not in argv:
        argv += ["--time-limit", "0.3"]
    return argv


@_settings(4)
@given(argv=solve_argv())
def test_solve_arguments_give_an_answer_or_a_one_line_error(argv: list[str], forkserver: None) -> None:
    code, _, err = _run(argv)
    _check_outcome(code, err, argv)


# -- the real console -------------------------------------------------------------------------
def test_the_console_prints_one_line_and_exits_2(files: Path) -> None:
    bad = files / "bad_mesh.yaml"
    doc = copy.deepcopy(BASES["two_link_torus"])
    doc["obstacles"].append({"name": "m", "shape": "mesh", "file": "garbage.stl"})
    bad.write_text(yaml.safe_dump(doc), encoding="utf-8")
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1] / "src"))
    proc = subprocess.run([sys.executable, "-m", "nopath.cli", "check", str(bad), "--no-delta-check"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"nopath: error: {bad}: field 'obstacles[4].file': "), proc.stderr
    assert "garbage.stl" in lines[0]
