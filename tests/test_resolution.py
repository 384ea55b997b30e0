"""delta* (paper, eq. delta_star and Algorithm 4) against closed forms, Fig. 2, and bad input.

Closed forms. One revolute link of length ``L`` about z at the origin, pointing along
``theta``; a slab (box) ``x in [r1, r2]``, ``|y| <= w / 2`` with ``r2 < L`` (the link passes
through it):

* eq. delta_star: ``||J(q, x_r)||`` of a point at distance ``rho`` from the joint is ``rho``,
  and the farthest point of the link inside the slab is the far corner, reached when the
  link passes through it, so ``delta* = w / sqrt(r2^2 + w^2 / 4)``. The numerical method
  is an infimum over sampled configurations, so it lies in
  ``[delta*, w / rho_low]`` where ``rho_low = r2 / cos(theta_c - D)``,
  ``theta_c = atan(w / (2 r2))`` and ``D = 2 pi * 25 / N``: the probability that none of
  ``N`` uniform angles falls within ``D`` below ``theta_c`` is ``e^-25``.
* Algorithm 4 with a single joint: ``p_l = (rc, -w/2)`` (centre of the face the sweep
  meets first, ``rc = (r1 + r2) / 2``), ``p_u = (x, w/2)`` on the opposite face, IK gives
  the link angles, so the entry is ``atan(w / (2 x)) + atan(w / (2 rc))``, smallest at
  ``x = r2``. With ``S`` uniform face samples (of which at least 80 % are reached), the
  largest sampled ``x`` is within ``dx = (r2 - r1) * 25 / (0.8 S)`` of ``r2`` except with
  probability ``e^-25``: the estimate lies in ``[f(r2), f(r2 - dx)]``.
* A link whose tip ends inside the slab (``r1 < L < r2``): ``max ||J|| = L`` exactly in
  every configuration that crosses it, so the numerical delta* is ``w / L`` to rounding.
* R_2: two such slabs of thickness ``w`` separated by a gap ``g < w`` (``y in [g/2,
  g/2 + w]`` and mirrored): ``delta* = g / sqrt(r2^2 + (g/2 + w)^2)``; Algorithm 4 scales
  each slab's angle by ``g / w``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import math

import numpy as np
import pytest

from nopath.cli.resolution import add_arguments, run
from nopath.exceptions import ResolutionError
from nopath.resolution import (
    DeltaOptions,
    IKOptions,
    algorithm4,
    auto_cells,
    chord_parameters,
    delta_star,
    numerical_delta,
    obstacle_gaps,
)
from nopath.model.obstacles import Obstacle
from nopath.model.scene import load_scene
from nopath.proof.segmentation import component_labels
from resolution_scenes import R1, R2, SCENES, W, L, one_link_scene, slab

RC = (R1 + R2) / 2
CONFIGS = 20_000
SAMPLES = 200


def numerical_bounds(width: float, corner_y: float) -> tuple[float, float]:
    """``[delta*, w / rho_low]`` for a link through the far corner ``(R2, corner_y)``."""
    true = width / math.hypot(R2, corner_y)
    theta_c = math.atan(corner_y / R2)
    d = 2 * math.pi * 25 / CONFIGS
    return true, width / (R2 / math.cos(theta_c - d))


def alg4_slab(x: float) -> float:
    return math.atan(W / (2 * x)) + math.atan(W / (2 * RC))


# -- closed forms -----------------------------------------------------------------------------
def test_numerical_single_slab_matches_closed_form():
    rep = numerical_delta(one_link_scene([slab()]), DeltaOptions(configs=CONFIGS))
    true, upper = numerical_bounds(W, W / 2)
    assert rep.obstacles[0].hits > 0
    assert true * (1 - 1e-9) <= rep.delta <= upper, (rep.delta, true, upper)


def test_numerical_tip_inside_slab_is_exact():
    rep = numerical_delta(one_link_scene([slab(x=(0.8, 1.2))]), DeltaOptions(configs=CONFIGS))
    assert rep.obstacles[0].max_jacobian == pytest.approx(L, rel=1e-9)
    assert rep.delta == pytest.approx(W / L, rel=1e-9)


def test_algorithm4_single_slab_matches_closed_form():
    rep = algorithm4(one_link_scene([slab()]), DeltaOptions(samples=SAMPLES))
    o = rep.obstacles[0]
    assert o.unreachable <= 0.2 * o.points
    dx = (R2 - R1) * 25 / (0.8 * SAMPLES)
    lo, hi = alg4_slab(R2), alg4_slab(R2 - dx)
    assert lo - 1e-6 <= rep.delta <= hi + 1e-6, (rep.delta, lo, hi)
    # Algorithm 4 is an estimate of eq. delta_star: here within its geometric bias
    # ((r2 / rc + 1) / 2 ~ 1.12 for this slab), never below the true value.
    true = W / math.hypot(R2, W / 2)
    assert true <= rep.delta <= 1.15 * true


def test_gap_narrower_than_thickness_sets_delta_both_methods():
    g, w = 0.02, 0.06
    a = slab("upper", y=(g / 2, g / 2 + w))
    b = slab("lower", y=(-g / 2 - w, -g / 2))
    scene = one_link_scene([a, b])
    gaps = obstacle_gaps(scene.obstacles)
    assert gaps["upper"] == (pytest.approx(g, abs=1e-9), "lower")

    num = numerical_delta(scene, DeltaOptions(configs=CONFIGS))
    true, upper = numerical_bounds(g, g / 2 + w)
    assert true * (1 - 1e-9) <= num.delta <= upper, (num.delta, true, upper)

    rep = algorithm4(scene, DeltaOptions(samples=SAMPLES))
    dx = (R2 - R1) * 25 / (0.8 * SAMPLES)
    # upper slab: p_l = (rc, g/2), p_u = (x, g/2 + w), smallest angle at x = r2;
    # lower slab: p_l = (rc, -g/2 - w), p_u = (x, -g/2), smallest at x = r1.
    up = lambda x: math.atan((g / 2 + w) / x) - math.atan(g / (2 * RC))  # noqa: E731
    down = lambda x: math.atan((g / 2 + w) / RC) - math.atan(g / (2 * x))  # noqa: E731
    by_name = {o.name: o for o in rep.obstacles}
    for name, lo, hi in (("upper", up(R2), up(R2 - dx)), ("lower", down(R1), down(R1 + dx))):
        o = by_name[name]
        assert o.gap == pytest.approx(g, abs=1e-9)
        assert lo - 1e-6 <= o.per_chain[0] <= hi + 1e-6, (name, o.per_chain[0], lo, hi)
        assert o.delta == pytest.approx(o.per_chain[0] * o.gap / o.thickness, rel=1e-12)
    assert rep.delta == min(o.delta for o in rep.obstacles)
    # Without the gap (R_1 only), delta* would be three times larger.
    assert rep.delta < 0.5 * min(o.per_chain[0] for o in rep.obstacles)


# -- the paper's Fig. 2 -----------------------------------------------------------------------
def brute_force(scene, cells):
    grid = scene.grid(cells)
    idx = np.array(list(itertools.product(*(range(c) for c in grid.cells))))
    free = (scene.checker(1).first_hits(grid.centres(idx)) < 0).reshape(grid.shape)
    labels, count = component_labels(free, grid.wraps)
    s, g = grid.cell_of(scene.start), grid.cell_of(scene.goal)
    return count, free[s], free[g], labels[s], labels[g]


@pytest.fixture(scope="module")
def torus():
    return load_scene(SCENES / "two_link_torus.yaml")


@pytest.mark.parametrize("method", ["algorithm4", "numerical"])
def test_fig2_grid_from_delta_star_is_equivalent(torus, method):
    rep = delta_star(torus, method, DeltaOptions(configs=CONFIGS))
    cells = auto_cells(torus, rep)
    assert cells == rep.cells
    assert all(step <= rep.safety * rep.delta + 1e-12 for step in torus.grid(cells).step)
    count, s_free, g_free, s_lab, g_lab = brute_force(torus, cells)
    assert count == 3 and s_free and g_free and s_lab != g_lab


def test_fig2_paper_30_degree_grid_breaks_equivalence(torus):
    rep = delta_star(torus, "numerical", DeltaOptions(configs=CONFIGS))
    assert math.radians(30) > rep.delta  # coarser than delta*
    count, s_free, g_free, s_lab, g_lab = brute_force(torus, 12)
    assert count < 3 or not (s_free and g_free)


# -- sphere benchmark (paper, Fig. 3) ---------------------------------------------------------
def test_sphere_scene_methods_agree_and_cli_reports(capsys):
    scene = load_scene(SCENES / "sphere_delta.yaml")
    assert not scene.checker(1).in_collision(np.array([scene.start, scene.goal])).any()
    p = argparse.ArgumentParser()
    add_arguments(p)
    assert run(p.parse_args([str(SCENES / "sphere_delta.yaml"), "--json", "--configs", "20000"])) == 0
    out = json.loads(capsys.readouterr().out)
    reps = {r["method"]: r for r in out["reports"]}
    assert set(reps) == set(out["paper"]) == {"algorithm4", "numerical"}  # values: test_resolution_paper.py
    a4, num = reps["algorithm4"]["delta_deg"], reps["numerical"]["delta_deg"]
    assert 0 < num and abs(a4 - num) / num < 0.5
    for r in reps.values():
        assert r["limiting"] == "sphere" and r["runtime_s"] > 0
        assert r["memory_bytes"] == math.prod(r["cells"])
    assert reps["algorithm4"]["samples"] == 200
    assert reps["algorithm4"]["obstacles"][0]["points"] > reps["algorithm4"]["obstacles"][0]["unreachable"]


# -- pieces ------------------------------------------------------------------------------------
@pytest.mark.parametrize("obstacle", [
    Obstacle("b", "box", position=(0.3, 0.1, 0.0), rpy=(0.2, 0.3, 0.4), size=(0.3, 0.2, 0.1)),
    Obstacle("s", "sphere", position=(0.3, 0.1, 0.0), radius=0.15),
    Obstacle("c", "cylinder", position=(0.3, 0.1, 0.0), rpy=(0.5, 0.0, 0.3), radius=0.1, length=0.3),
    Obstacle("k", "capsule", position=(0.3, 0.1, 0.0), rpy=(0.0, 0.7, 0.0), radius=0.1, length=0.3),
])
def test_chords_match_point_sampling(obstacle):
    import coal

    rng = np.random.default_rng(3)
    a = rng.uniform(-0.3, 0.9, (200, 3))
    b = rng.uniform(-0.3, 0.9, (200, 3))
    t0, t1, hit = chord_parameters(obstacle, a, b)
    geom, M = obstacle.collision_geometry(), obstacle.placement()
    ts = np.linspace(0, 1, 401)
    for i in range(len(a)):
        inside = []
        for t in ts:
            p = a[i] + t * (b[i] - a[i])
            local = M.actInv(p)
            req, res = coal.DistanceRequest(), coal.DistanceResult()
            d = coal.distance(geom, coal.Transform3s(), coal.Sphere(1e-9), coal.Transform3s(np.eye(3), local), req, res)
            inside.append(d <= 1e-9)
        inside = np.array(inside)
        if inside.any():
            assert hit[i]
            assert t0[i] <= ts[inside].min() + 1e-9 and t1[i] >= ts[inside].max() - 1e-9
            assert t0[i] >= ts[inside].min() - 1 / 400 - 1e-9 and t1[i] <= ts[inside].max() + 1 / 400 + 1e-9


# -- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("method", ["algorithm4", "numerical"])
def test_unreachable_obstacle_is_an_error(method):
    scene = one_link_scene([slab(x=(4.0, 4.3))])
    with pytest.raises(ResolutionError, match="out of reach"):
        delta_star(scene, method, DeltaOptions(configs=2000))


@pytest.mark.parametrize("method", ["algorithm4", "numerical"])
def test_unreachable_obstacle_is_reported_beside_a_reachable_one(method):
    scene = one_link_scene([slab(), slab("far", x=(4.0, 4.3))])
    rep = delta_star(scene, method, DeltaOptions(configs=CONFIGS))
    assert rep.unreached == ("far",)
    assert "out of reach" in rep.obstacles[1].note
    assert rep.limiting == "slab" and rep.delta == rep.obstacles[0].delta


@pytest.mark.parametrize("size", [(0.3, 0.0, 0.2), (0.3, 1e-9, 0.2)])
def test_degenerate_obstacle_is_an_error(size):
    scene = one_link_scene([dataclasses.replace(slab(), size=size)])
    for method in ("algorithm4", "numerical"):
        with pytest.raises(ResolutionError, match="thick at its thinnest"):
            delta_star(scene, method, DeltaOptions(configs=100))


def test_ik_failure_is_an_error():
    options = DeltaOptions(ik=IKOptions(max_iterations=1, max_step=1e-3, restarts=0))
    with pytest.raises(ResolutionError, match="IK failed"):
        algorithm4(one_link_scene([slab()]), options)


def test_other_bad_input():
    with pytest.raises(ResolutionError, match="no obstacles"):
        algorithm4(one_link_scene([]))
    with pytest.raises(ResolutionError, match="prismatic"):
        algorithm4(load_scene(SCENES / "s1.yaml"))
    with pytest.raises(ResolutionError, match="samples"):
        DeltaOptions(samples=0)
    with pytest.raises(ResolutionError, match="safety"):
        DeltaOptions(safety=1.5)
    with pytest.raises(ResolutionError, match="unknown delta"):
        delta_star(one_link_scene([slab()]), "magic")


def test_markdown_table_of_several_scenes_and_bad_markdown_path(tmp_path, capsys):
    from nopath.cli import main

    torus = str(SCENES / "two_link_torus.yaml")
    out = tmp_path / "delta.md"
    assert main(["resolution", torus, torus, "--method", "algorithm4", "--samples", "20",
                 "--markdown", str(out)]) == 0
    rows = [line for line in out.read_text(encoding="utf-8").splitlines() if line.startswith("| two_link_torus")]
    assert len(rows) == 2 and "nopath resolution" in out.read_text(encoding="utf-8")
    capsys.readouterr()
    assert main(["resolution", torus, "--markdown", str(tmp_path)]) == 2
    assert "--markdown must name a .md file" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["resolution", torus, "--method", "algorithm4", "--samples", "20",
                 "--markdown", str(blocker / "sub" / "t.md")]) == 2
    assert "cannot write" in capsys.readouterr().err


# -- the package ------------------------------------------------------------------------------
def test_package_exports_every_public_name():
    import importlib
    import pkgutil

    import nopath.resolution as package

    names = set(package.__all__)
    for info in pkgutil.iter_modules(package.__path__):
        module = importlib.import_module(f"nopath.resolution.{info.name}")
        assert set(module.__all__) <= names, (info.name, set(module.__all__) - names)
        for name in module.__all__:
            assert getattr(package, name) is getattr(module, name)
    assert not hasattr(package, "delta")  # delta.py was split (issue 11)


@pytest.mark.parametrize("seed", [-1, 2**63, 1.5, True])
def test_delta_options_refuse_a_seed_numpy_cannot_take(seed):
    with pytest.raises(ResolutionError, match="seed"):
        DeltaOptions(seed=seed)
