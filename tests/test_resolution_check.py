"""The grid-against-delta* check of ``nopath check`` (:mod:`nopath.resolution.check`)."""

from __future__ import annotations

import logging
import math
import os
import sys
import time

import pytest

import nopath

from nopath.model.scene import load_scene
from nopath.resolution import DeltaOptions, IKOptions, ResolutionCheck, algorithm4, cache_dir, cache_key, cached_json, compare
from nopath.resolution.ik import ChainKinematics, EstimateStopped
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
    package = os.path.dirname(nopath.__file__) + os.sep  # not any folder named nopath (a clone's)
    assert not [c for c in changed if c[0].startswith(package)], changed
    assert isinstance(check, ResolutionCheck) and check.limiting == "slab" and not check.cached
    assert check.too_coarse and [name for name, _ in check.coarse] == list(scene.grid(36).names)
    assert check.coarse[0][1] == pytest.approx(10.0) and check.delta_deg < 10.0
    assert "coarser than delta*" in check.message() and "--resolution auto" in check.message()
    assert check.to_dict() == {"delta_star_deg": check.delta_deg, "delta_star_limiting": "slab",
                               "coarser_than_delta_star": list(scene.grid(36).names), "delta_star_skipped": None}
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


# -- the deadline (issue 13: the delta* comparison inside --timeout) ----------------------------
def test_a_deadline_already_past_reads_the_cache_only(tmp_path, monkeypatch):
    """A missing estimate is not computed when the deadline has passed: nothing is run,
    nothing is cached, and the check says why (``delta_star_deg`` null in JSON)."""
    monkeypatch.setenv("NOPATH_CACHE_DIR", str(tmp_path))
    scene = load_scene(SCENES / "two_link_torus.yaml")
    calls = []
    monkeypatch.setattr("nopath.resolution.check.algorithm4", lambda *a, **k: calls.append(1))
    check = compare(scene, scene.grid(12), deadline=time.perf_counter())
    assert calls == [] and check is not None and check.skipped and check.delta_deg is None
    assert not check.too_coarse and check.message() == ""
    d = check.to_dict()
    assert d["delta_star_deg"] is None and d["coarser_than_delta_star"] is None and "budget" in d["delta_star_skipped"]
    assert not list(tmp_path.rglob("*.json"))


def test_a_cached_estimate_is_used_whatever_the_deadline(tmp_path, monkeypatch):
    monkeypatch.setenv("NOPATH_CACHE_DIR", str(tmp_path))
    scene = load_scene(SCENES / "two_link_torus.yaml")
    first = compare(scene, scene.grid(12))
    late = compare(scene, scene.grid(12), deadline=time.perf_counter() - 1.0)
    assert first is not None and late is not None and late.cached and not late.skipped
    assert late.delta_deg == first.delta_deg and late.too_coarse


def test_an_estimate_cut_short_by_the_deadline_is_not_cached(tmp_path, monkeypatch):
    """The deadline passes during Algorithm 4: IK stops it (IKOptions.stop), nothing is cached."""
    monkeypatch.setenv("NOPATH_CACHE_DIR", str(tmp_path))
    scene = load_scene(SCENES / "two_link_torus.yaml")
    polls = []
    real = ChainKinematics._attempt

    def slow_attempt(self, *args, **kwargs):
        polls.append(1)
        if len(polls) == 3:
            time.sleep(0.3)  # the deadline passes here, inside the estimate
        return real(self, *args, **kwargs)

    monkeypatch.setattr(ChainKinematics, "_attempt", slow_attempt)
    check = compare(scene, scene.grid(12), deadline=time.perf_counter() + 0.2)
    assert check is not None and check.skipped and check.delta_deg is None
    assert len(polls) == 3  # the attempt during which the deadline passed stopped at its first iteration
    assert not list(tmp_path.rglob("*.json"))


def test_ik_polls_stop_every_iteration():
    scene = load_scene(SCENES / "two_link_torus.yaml")
    answers = iter([False, False, True])
    with pytest.raises(EstimateStopped):
        algorithm4(scene, DeltaOptions(samples=5, ik=IKOptions(stop=lambda: next(answers))))
    assert IKOptions(stop=lambda: True) == IKOptions()  # stop is not part of what an estimate is


def test_check_json_reports_a_skipped_delta_star_and_the_start_up(tmp_path, monkeypatch, capsys):
    """`nopath check --timeout` with a cold cache: the proof runs, then the estimate is
    cut at the deadline (here: the budget is gone before it starts)."""
    import json

    from nopath.cli import main

    monkeypatch.setenv("NOPATH_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr("nopath.resolution.check.algorithm4",
                        lambda *a, **k: pytest.fail("delta* estimated after the budget ran out"))
    # the proof takes the whole budget: afterwards the deadline has passed
    import importlib

    module = importlib.import_module("nopath.prove")  # `nopath.prove` itself is the function
    real_prove = module.prove

    def slow_prove(*args, **kwargs):
        res = real_prove(*args, **kwargs)
        time.sleep(0.3)
        return res

    monkeypatch.setattr(module, "prove", slow_prove)
    code = main(["check", str(SCENES / "two_link_torus.yaml"), "--timeout", "0.2", "--json"])
    out, err = capsys.readouterr()
    d = json.loads(out)
    assert code in (0, 3) and d["delta_star_deg"] is None and "budget" in d["delta_star_skipped"]
    assert "not compared with delta*" in err
    assert d["startup_s"] is None or d["startup_s"] > 0
