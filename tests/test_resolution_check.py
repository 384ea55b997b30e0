"""The grid-against-delta* check of ``nopath check`` (:mod:`nopath.resolution.check`)."""

from __future__ import annotations

import logging
import math
import os
import sys

import pytest

from nopath.model.scene import load_scene
from nopath.resolution import ResolutionCheck, cache_dir, cache_key, cached_json, compare
from resolution_scenes import SCENES, one_link_scene, slab


def test_coarse_grid_is_named_and_nothing_changes_a_logger(monkeypatch, caplog):
    """Obstacles left out of delta* are debug detail here, without touching any logger's level."""
    changed = []
    set_level = logging.Logger.setLevel

    def recording(self, level):
        changed.append((sys._getframe(1).f_code.co_filename, self.name))
        set_level(self, level)

    monkeypatch.setattr(logging.Logger, "setLevel", recording)
    scene = one_link_scene([slab(), slab("far", x=(4.0, 4.3))])
    with caplog.at_level(logging.DEBUG):
        check = compare(scene, scene.grid(36), samples=50)
    assert not [c for c in changed if f"{os.sep}nopath{os.sep}" in c[0]], changed
    assert isinstance(check, ResolutionCheck) and check.limiting == "slab" and not check.cached
    assert check.too_coarse and [name for name, _ in check.coarse] == list(scene.grid(36).names)
    assert check.coarse[0][1] == pytest.approx(10.0) and check.delta_deg < 10.0
    assert "coarser than delta*" in check.message() and "--resolution auto" in check.message()
    assert check.to_dict() == {"delta_star_deg": check.delta_deg, "delta_star_limiting": "slab",
                               "coarser_than_delta_star": list(scene.grid(36).names)}
    left_out = [r for r in caplog.records if "left out of delta*" in r.getMessage()]
    assert left_out and all(r.levelno == logging.DEBUG for r in left_out)


def test_fine_grid_passes():
    scene = one_link_scene([slab()])
    check = compare(scene, scene.grid(int(2 * math.pi / 0.01)), samples=50)
    assert check is not None and not check.too_coarse and check.message() == ""


def test_no_delta_star_means_no_check():
    """A robot with prismatic joints has no delta* (rad): nothing to compare."""
    scene = load_scene(SCENES / "s1.yaml")
    assert compare(scene, scene.grid()) is None


def test_cache_folder_and_entries(tmp_path, monkeypatch):
    monkeypatch.delenv("NOPATH_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "nopath"
    monkeypatch.setenv("NOPATH_CACHE_DIR", str(tmp_path / "own"))
    assert cache_dir() == tmp_path / "own"
    assert cache_key(one_link_scene([slab()])) is None  # built in code: nothing to key on
    key = cache_key(load_scene(SCENES / "two_link_torus.yaml"), samples=50)
    assert key and key != cache_key(load_scene(SCENES / "two_link_torus.yaml"), samples=51)
    calls = []

    def compute():
        calls.append(1)
        return {"delta": 0.1}

    assert cached_json("delta", key, compute) == ({"delta": 0.1}, False)
    assert cached_json("delta", key, compute) == ({"delta": 0.1}, True)
    assert cached_json("delta", None, compute) == ({"delta": 0.1}, False)
    assert len(calls) == 2 and (tmp_path / "own" / "delta" / f"{key}.json").is_file()
