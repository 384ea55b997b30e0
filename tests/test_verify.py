"""nopath.verify: the independent verifier accepts every certificate nopath writes, and rejects
corrupted ones (a flipped cell, a moved obstacle, a widened cell, a cut or moved path).

Its own displacement bound is checked against the closed-form capsule chain of
``certify_truth``, and mutations show the tests would catch a bound that is too small:

* every ``M`` scaled by 0.9: the verifier accepts a constructed certificate whose blocked
  cell holds a free configuration
  (``test_a_bound_scaled_by_0_9_accepts_a_cell_that_holds_a_free_configuration``);
* a self-collision pair bounded by one link's motion alone: a false claim gets through
  (``test_dropping_the_other_links_bound_accepts_a_false_self_collision_claim``).
"""

import hashlib
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from bundled import SAME_COMPONENT_GOAL, TORUS
from certify_truth import CapsuleWorld, random_world
from nopath.cli import main
from nopath.model.scene import load_scene
from nopath.model.scenes import bundled_scene
from nopath.verify import check, geometry, verify_certificate


def _write(tmp_path: Path, scene, name: str, *extra: str) -> Path:
    out = tmp_path / f"{name}.json"
    assert main(["check", str(scene), "--certify", "--certificate", str(out), "--no-delta-check", *extra]) == 0
    assert out.is_file()
    return out


def _verify(path: Path, capsys) -> tuple[int, str]:
    capsys.readouterr()  # what came before (nopath check's report)
    code = main(["verify", str(path)])
    return code, capsys.readouterr().out



def _edit(path: Path, change) -> Path:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))
    return path


def _rehash(data: dict) -> None:
    """Let the certificate name the scene file as it is now (a forger's move)."""
    data["scene"]["sha256"] = hashlib.sha256(Path(data["scene"]["path"]).read_bytes()).hexdigest()


@pytest.fixture
def torus(tmp_path):
    """The torus scene copied where a test may edit it."""
    scene = tmp_path / "torus.yaml"
    shutil.copy(TORUS, scene)
    return scene


# -- every certificate nopath writes is accepted ------------------------------------------------

@pytest.mark.parametrize("scene", [TORUS, bundled_scene("s2"), bundled_scene("s5")], ids=["torus", "s2", "s5"])
def test_a_certified_infeasible_verdict_is_accepted(tmp_path, capsys, scene):
    cert = _write(tmp_path, scene, "cert")
    data = json.loads(cert.read_text())
    assert data["verdict"] == "infeasible" and data["blocked"]
    assert all(b["witness"]["kind"] == "depth" for b in data["blocked"])
    code, out = _verify(cert, capsys)
    assert code == 0 and out.startswith("ACCEPTED") and "no path exists" in out


@pytest.mark.parametrize("scene", [bundled_scene("longway3"), bundled_scene("sphere_delta")],
                         ids=["longway3", "sphere_delta"])
def test_a_certified_feasible_path_is_accepted(tmp_path, capsys, scene):
    cert = _write(tmp_path, scene, "cert")
    data = json.loads(cert.read_text())
    assert data["verdict"] == "feasible" and len(data["path"]) >= 2
    code, out = _verify(cert, capsys)
    assert code == 0 and out.startswith("ACCEPTED") and "segment test" in out


@pytest.mark.parametrize("eps", ["0.05", "0.3"])
def test_a_certified_clearance_verdict_is_accepted(tmp_path, capsys, eps):
    cert = _write(tmp_path, TORUS, "cert", "--clearance", eps)
    assert json.loads(cert.read_text())["clearance_m"] == float(eps)
    code, out = _verify(cert, capsys)
    assert code == 0 and f"no path keeps {eps} m of clearance" in out


def _ring_scene(tmp_path: Path) -> Path:
    """A two-link capsule arm (joint 2 limited to +-2.5 rad) inside a ring of 24 disks that the
    outstretched arm cannot pass: a band of C-obstacle around q2 = 0 separates q2 = 1.5 from
    q2 = -1.5. Link 1 alone never touches a disk, so only the 2-joint level can prove it."""
    disks = "".join(f"  - {{name: d{i}, shape: cylinder, radius: 0.2, length: 1.0, position: "
                    f"[{1.35 * math.cos(i * math.pi / 12):.4f}, {1.35 * math.sin(i * math.pi / 12):.4f}]}}\n"
                    for i in range(24))
    scene = tmp_path / "ring.yaml"
    scene.write_text("name: ring\nrobot:\n  type: planar_chain\n  links:\n"
                     "    - {length: 0.6, width: 0.08, shape: capsule}\n    - {length: 0.8, width: 0.08, shape: capsule}\n"
                     "joints:\n  bounds:\n    joint2: [-2.5, 2.5]\nobstacles:\n" + disks
                     + "start: [0.0, 1.5]\ngoal: [0.0, -1.5]\nresolution: 36\n")
    return scene


@pytest.mark.parametrize("extra", [(), ("--clearance", "0.05")], ids=["collision", "clearance"])
def test_a_two_joint_proof_with_joint_limits_is_accepted(tmp_path, capsys, extra):
    """Hundreds of cells over both joints, with a limited joint (no wrap-around on it)."""
    cert = _write(tmp_path, _ring_scene(tmp_path), "cert", *extra)
    data = json.loads(cert.read_text())
    assert len(data["grid"]["shape"]) == 2 and data["grid"]["wraps"] == [True, False]
    assert len(data["blocked"]) > 100
    code, out = _verify(cert, capsys)
    assert code == 0 and out.startswith("ACCEPTED"), out


def test_a_two_joint_proof_with_a_band_cut_open_is_rejected(tmp_path, capsys):
    """Every claimed cell of one q1 column (of bitmap cells, any depth) removed: the band no longer closes."""
    cert = _write(tmp_path, _ring_scene(tmp_path), "cert")
    _edit(cert, lambda d: d.update(blocked=[b for b in d["blocked"] if b["cell"][0] >> b.get("depth", 0) != 5]))
    code, out = _verify(cert, capsys)
    assert code == 1 and "join the start's cell" in out


@pytest.fixture
def coarse_ring(tmp_path):
    """The ring at 12 cells per joint: its proof needs cells split down to a quarter of a bitmap cell."""
    scene = _ring_scene(tmp_path)
    scene.write_text(scene.read_text().replace("resolution: 36", "resolution: 12"))
    cert = _write(tmp_path, scene, "cert")
    depths = {b["depth"] for b in json.loads(cert.read_text())["blocked"]}
    assert max(depths) >= 2, depths
    return cert


def test_a_proof_with_split_cells_is_accepted(coarse_ring, capsys):
    code, out = _verify(coarse_ring, capsys)
    assert code == 0 and out.startswith("ACCEPTED") and "splits per cell" in out, out


def test_a_split_cell_claimed_at_its_parent_size_is_rejected(coarse_ring, capsys):
    """The deepest claim moved up one depth (its parent, twice as wide): the bound outgrows the depth."""
    def coarsen(d):
        deepest = max(range(len(d["blocked"])), key=lambda i: d["blocked"][i]["depth"])
        b = d["blocked"][deepest]
        b["cell"], b["depth"] = [c // 2 for c in b["cell"]], b["depth"] - 1
        d["blocked"] = [b] + [x for i, x in enumerate(d["blocked"]) if i != deepest]
    _edit(coarse_ring, coarsen)
    code, out = _verify(coarse_ring, capsys)
    assert code == 1 and out.startswith("REJECTED: blocked cell 0") and "bound" in out, out


def test_a_split_cell_left_out_is_rejected(coarse_ring, capsys):
    """Every claim inside one bitmap cell of the band removed: the split cells no longer close it."""
    def drop(d):
        split = [b for b in d["blocked"] if b["depth"] > 0]
        home = [c >> split[0]["depth"] for c in split[0]["cell"]]
        d["blocked"] = [b for b in d["blocked"] if [c >> b["depth"] for c in b["cell"]] != home]
    _edit(coarse_ring, drop)
    code, out = _verify(coarse_ring, capsys)
    assert code == 1 and "join the start's cell" in out, out


def test_nested_claims_are_rejected(coarse_ring, capsys):
    """A claim that holds another claim (its parent cell) is refused: the parent is not blocked
    everywhere, and nested claims are no partition."""
    def nest(d):
        b = next(x for x in d["blocked"] if x["depth"] > 0)
        d["blocked"].append({**b, "cell": [c // 2 for c in b["cell"]], "depth": b["depth"] - 1})
    _edit(coarse_ring, nest)
    code, out = _verify(coarse_ring, capsys)
    assert code == 1 and "REJECTED" in out, out


def _cube_stl(path: Path, half: tuple[float, float, float]) -> None:
    """An ASCII STL box of half-sizes ``half`` (m) centred at its origin."""
    tris = []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for side in (-1, 1):
            quad = []
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis], p[u], p[v] = side * half[axis], a * half[u], b * half[v]
                quad.append(p)
            tris += [(quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])]
    path.write_text("solid box\n" + "".join(
        " facet normal 0 0 0\n  outer loop\n" + "".join(f"   vertex {x} {y} {z}\n" for x, y, z in t)
        + "  endloop\n endfacet\n" for t in tris) + "endsolid box\n")


def test_a_clearance_witness_on_a_mesh_obstacle_is_accepted(tmp_path, capsys, torus):
    """A mesh post has no closed-form signed distance: its blocked cell is written with a clearance
    witness (coal's distance plus the bound below EPS), which the verifier measures on the mesh."""
    _cube_stl(tmp_path / "cube.stl", (0.08, 0.08, 0.25))
    before = "{name: post_0,   shape: box, size: [0.16, 0.16], position: [0.6, 0.0]}"
    assert before in torus.read_text()
    torus.write_text(torus.read_text().replace(before, "{name: post_0, shape: mesh, file: cube.stl, position: [0.6, 0.0]}"))
    cert = _write(tmp_path, torus, "cert", "--clearance", "0.3")
    kinds = {b["other"]: b["witness"]["kind"] for b in json.loads(cert.read_text())["blocked"]}
    assert kinds.get("post_0") == "clearance"
    code, out = _verify(cert, capsys)
    assert code == 0 and "no path keeps 0.3 m of clearance" in out


def test_a_clearance_proof_among_mesh_obstacles_uses_distances_it_can_stand_by(tmp_path, capsys, torus):
    """The clearance verdict's "distance + M < EPS" needs an upper bound of the distance: with
    coal's penetration estimate on the mesh's hull (negative inside), the certify side claimed
    cells that the verifier, measuring the mesh itself, rejected (found 0 + 0.0876 m)."""
    _cube_stl(tmp_path / "cube.stl", (0.08, 0.08, 0.25))
    before = "{name: post_0,   shape: box, size: [0.16, 0.16], position: [0.6, 0.0]}"
    torus.write_text(torus.read_text().replace(before, "{name: post_0, shape: mesh, file: cube.stl, position: [0.6, 0.0]}"))
    cert = _write(tmp_path, torus, "cert", "--clearance", "0.05")
    code, out = _verify(cert, capsys)
    assert code == 0 and out.startswith("ACCEPTED"), out


@pytest.mark.parametrize("scene", [TORUS, bundled_scene("longway4")], ids=["torus", "longway4"])
def test_a_quotient_ladder_proof_is_accepted(tmp_path, capsys, scene):
    """With --max-k the ladder runs: the torus's proof holds on its joint-1 level, longway4's path
    comes from the full level."""
    cert = _write(tmp_path, scene, "cert", "--max-k", str(load_scene(scene).robot.ndim))
    code, out = _verify(cert, capsys)
    assert code == 0 and out.startswith("ACCEPTED")


def test_a_moved_scene_file_is_named_with_scene(tmp_path, capsys, torus):
    cert = _write(tmp_path, torus, "cert")
    elsewhere = tmp_path / "elsewhere.yaml"
    torus.rename(elsewhere)
    assert main(["verify", str(cert)]) == 2
    assert "field 'scene.path'" in capsys.readouterr().err
    assert main(["verify", str(cert), "--scene", str(elsewhere)]) == 0
    assert capsys.readouterr().out.startswith("ACCEPTED")


def test_an_uncertified_verdict_writes_no_certificate(tmp_path, capsys):
    """At 12 cells the torus's bitmap says feasible with a path through a post: not certified."""
    out = tmp_path / "cert.json"
    assert main(["check", str(TORUS), "--resolution", "12", "--certify", "--certificate", str(out),
                 "--no-delta-check"]) == 0
    assert not out.exists() and "no certificate written" in capsys.readouterr().err


# -- corrupted certificates are rejected ---------------------------------------------------------

def _free_cell_claim(data):
    """Claim the start's cell (collision-free: link 1 at 60 deg, between posts) blocked, with a real
    blocked cell's witness."""
    grid = data["grid"]
    cell = int((1.0472 - grid["lower"][0]) // grid["step"][0])
    data["blocked"].append({**data["blocked"][0], "cell": [cell]})
    return len(data["blocked"]) - 1, cell


def test_a_free_cell_claimed_blocked_is_rejected(tmp_path, capsys):
    cert = _write(tmp_path, TORUS, "cert")
    claimed = {}
    _edit(cert, lambda d: claimed.setdefault("at", _free_cell_claim(d)))
    i, cell = claimed["at"]
    code, out = _verify(cert, capsys)
    assert code == 1 and out.startswith(f"REJECTED: blocked cell {i} [{cell}]") and "found depth" in out


def test_a_blocked_cell_left_out_is_rejected(tmp_path, capsys):
    cert = _write(tmp_path, TORUS, "cert")
    _edit(cert, lambda d: d["blocked"].pop())
    code, out = _verify(cert, capsys)
    assert code == 1 and "join the start's cell" in out


def test_a_moved_obstacle_is_rejected(tmp_path, capsys, torus):
    cert = _write(tmp_path, torus, "cert")
    assert _verify(cert, capsys)[0] == 0
    text = torus.read_text()  # every post twice as far out: link 1 no longer reaches them
    for before, after in (("[0.6, 0.0]", "[1.2, 0.0]"), ("[-0.3, 0.5196]", "[-0.6, 1.0392]"),
                          ("[-0.3, -0.5196]", "[-0.6, -1.0392]")):
        assert before in text
        text = text.replace(before, after)
    torus.write_text(text)
    code, out = _verify(cert, capsys)
    assert code == 1 and "has changed" in out
    _edit(cert, _rehash)  # the digest alone is not what makes it sound: every claim is measured again
    code, out = _verify(cert, capsys)
    assert code == 1 and out.startswith("REJECTED: blocked cell 0") and "found depth" in out


def test_a_widened_cell_is_rejected(tmp_path, capsys):
    """Cells twice as wide (each claim now the coarse cell around it): the bound outgrows the depth."""
    cert = _write(tmp_path, bundled_scene("s2"), "cert")

    def widen(d):
        d["grid"]["step"] = [2 * s for s in d["grid"]["step"]]
        d["grid"]["shape"] = [n // 2 for n in d["grid"]["shape"]]
        for b in d["blocked"]:
            b["cell"] = [c // 2 for c in b["cell"]]
    _edit(cert, widen)
    code, out = _verify(cert, capsys)
    assert code == 1 and out.startswith("REJECTED: blocked cell 0") and "bound" in out


def test_a_grid_that_does_not_cover_the_joint_is_rejected(tmp_path, capsys):
    cert = _write(tmp_path, bundled_scene("s2"), "cert")
    _edit(cert, lambda d: d["grid"].update(step=[0.9 * s for s in d["grid"]["step"]]))
    code, out = _verify(cert, capsys)
    assert code == 1 and "do not span 2 pi" in out


@pytest.fixture
def feasible_torus(tmp_path, torus):
    """The torus with its goal in the start's component: a certified feasible path."""
    torus.write_text(torus.read_text().replace("goal: [3.1416, -0.5]", f"goal: {SAME_COMPONENT_GOAL}"))
    cert = _write(tmp_path, torus, "cert")
    assert json.loads(cert.read_text())["verdict"] == "feasible"
    return cert


def test_a_truncated_path_is_rejected(feasible_torus, capsys):
    assert _verify(feasible_torus, capsys)[0] == 0
    _edit(feasible_torus, lambda d: d["path"].pop())
    code, out = _verify(feasible_torus, capsys)
    assert code == 1 and "not at the goal" in out


def test_a_path_with_a_waypoint_moved_into_a_post_is_rejected(feasible_torus, capsys):
    """Link 1 at 0 rad lies across post_0, whatever the elbow does."""
    def move(d):
        d["path"][len(d["path"]) // 2] = [0.0, 0.0]
    _edit(feasible_torus, move)
    code, out = _verify(feasible_torus, capsys)
    assert code == 1 and "post_0" in out and out.startswith("REJECTED: waypoint")


def test_a_path_with_too_long_a_segment_is_rejected(feasible_torus, capsys):
    """Only the ends kept: the straight segment between them is not certified (it may be free,
    but the test cannot show it, and the verifier does not bisect)."""
    _edit(feasible_torus, lambda d: d.update(path=[d["path"][0], d["path"][-1]]) if len(d["path"]) > 2 else None)
    data = json.loads(feasible_torus.read_text())
    assert len(data["path"]) == 2
    code, out = _verify(feasible_torus, capsys)
    assert code == 1 and "segment 0" in out


def test_a_smaller_clearance_than_proved_is_rejected(tmp_path, capsys):
    """A clearance witness (coal's distance plus the bound below EPS) holds for EPS = 0.3 m on the
    torus's blocked cells but not for 0.05 m."""
    cert = _write(tmp_path, TORUS, "cert", "--clearance", "0.3")

    def as_clearance(d):
        for b in d["blocked"]:
            b["witness"] = {"kind": "clearance", "distance_m": 0.0, "bound_m": b["witness"]["bound_m"]}
    _edit(cert, as_clearance)
    assert _verify(cert, capsys)[0] == 0
    _edit(cert, lambda d: d.update(clearance_m=0.05))
    code, out = _verify(cert, capsys)
    assert code == 1 and "claims distance + bound < 0.05 m" in out


@pytest.mark.parametrize("content,field", [("not json", "not a readable JSON"),
                                           ('{"format": "other"}', "field 'format'"),
                                           ('{"format": "nopath-certificate", "version": 1, "scene": 3}',
                                            "field 'scene'")])
def test_an_unreadable_certificate_is_bad_input(tmp_path, capsys, content, field):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    assert main(["verify", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nopath: error:") and str(bad) in err and field in err and len(err.strip().splitlines()) == 1


def test_a_malformed_cell_names_its_field(tmp_path, capsys):
    cert = _write(tmp_path, TORUS, "cert")
    _edit(cert, lambda d: d["blocked"][1].update(cell="x"))
    assert main(["verify", str(cert)]) == 2
    assert "field 'blocked[1].cell': 'x'" in capsys.readouterr().err


def test_certificate_needs_certify(capsys):
    assert main(["check", str(TORUS), "--certificate", "x.json", "--no-delta-check"]) == 2
    assert "--certify" in capsys.readouterr().err


# -- the verifier's own bound --------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(4))
def test_the_bound_is_the_capsule_chains_closed_form(seed):
    """R[i, k] = L_k + ... + L_i + r_i: the lengths from joint k out to link i, plus its radius."""
    world = random_world(np.random.default_rng(seed), 4, limits=bool(seed % 2))
    lever = geometry.lever_arms(world.robot())
    L, r = np.asarray(world.lengths), np.asarray(world.radii)
    expect = np.array([[L[k:i + 1].sum() + r[i] if k <= i else 0.0 for k in range(4)] for i in range(4)])
    np.testing.assert_allclose(lever, expect, rtol=1e-12, atol=1e-12)


def test_the_bound_holds_the_true_motion_and_is_reached():
    """Sampled: no point of a capsule (its axis ends, swollen by the radius) moves farther than
    M = sum_k |dq_k| R[i, k]; for a straight chain turning at joint 1 the tip moves at R per rad."""
    rng = np.random.default_rng(5)
    world = random_world(rng, 3, limits=False)
    lever = geometry.lever_arms(world.robot())
    q = rng.uniform(-math.pi, math.pi, (2000, 3))
    dq = rng.uniform(-0.05, 0.05, (2000, 3))
    a, b = world.joints(q), world.joints(q + dq)
    for i, rad in enumerate(world.radii):
        for end in (i, i + 1):
            moved = np.linalg.norm(b[:, end] - a[:, end], axis=1)  # an end of the axis
            m = np.abs(dq) @ lever[i]
            # a point at the capsule's surface moves at most its axis point's motion + rad * turn
            turn = np.abs(dq[:, :i + 1].sum(axis=1))
            assert np.all(moved + rad * turn <= m + 1e-12)
    tiny = np.array([[1e-6, 0.0, 0.0]])
    tip = np.linalg.norm(world.joints(tiny)[0, -1] - world.joints(np.zeros((1, 3)))[0, -1])
    assert tip / 1e-6 + world.radii[2] == pytest.approx(lever[2, 0], rel=1e-6)  # the cap's outermost point


def _tip_world_scene(tmp_path: Path, e: float, h: float) -> tuple[Path, CapsuleWorld]:
    """A one-link capsule arm (L = 1 m, r = 0.02 m, wrapping) with a disk under its tip at 0 rad
    and one over its tip at pi, overlapping the tip's ball by ``e`` m at those angles."""
    L, r, rho = 1.0, 0.02, 0.1
    disks = ((L, -(rho + r) + e, rho), (-L, (rho + r) - e, rho))
    scene = tmp_path / "tip.yaml"
    scene.write_text(
        "name: tip\nrobot:\n  type: planar_chain\n  links:\n    - {length: 1.0, width: 0.04, shape: capsule}\n"
        "obstacles:\n" + "".join(f"  - {{name: disk{i}, shape: cylinder, radius: {rho}, length: 1.0, "
                                 f"position: [{x!r}, {y!r}]}}\n" for i, (x, y, _) in enumerate(disks))
        + "start: [1.5708]\ngoal: [-1.5708]\nresolution: 8\n")
    return scene, CapsuleWorld((L,), (r,), disks)


def _tip_certificate(scene: Path, h: float) -> dict:
    """Cells of width 2h centred at 0 and pi claimed blocked by the tip's ball."""
    n = round(math.pi / h)
    robot = load_scene(scene).robot
    obj = robot.geometry.geometryObjects[0]
    end = [0.0, 0.0, float(obj.geometry.halfLength)]
    if obj.placement.act(np.array(end))[0] < 0.5:  # the end at the tip (x = L), not at the joint
        end[2] = -end[2]
    witness = {"kind": "depth", "ball_in": "robot", "centre": end, "radius": 0.02}
    return {"format": "nopath-certificate", "version": 1,
            "scene": {"path": str(scene), "sha256": hashlib.sha256(scene.read_bytes()).hexdigest()},
            "verdict": "infeasible", "clearance_m": 0.0,
            "grid": {"joints": ["joint1"], "lower": [-h], "step": [2 * h], "shape": [n], "wraps": [True]},
            "blocked": [{"cell": [0], "robot": "link1", "other": "disk0", "self": False, "witness": witness},
                        {"cell": [n // 2], "robot": "link1", "other": "disk1", "self": False, "witness": witness}]}


def test_a_bound_scaled_by_0_9_accepts_a_cell_that_holds_a_free_configuration(tmp_path, monkeypatch):
    """The tip's ball overlaps the disk by e = 0.95 M at the cell's centre, where M = h (L + r)
    is the verifier's bound over the cell [-h, h]; at the cell's edge h the closed-form clearance
    is positive, so the claim "blocked everywhere" is false. The verifier rejects it; with its
    bound scaled by 0.9 (0.9 M < e) it would accept it."""
    h = math.pi / 64
    e = 0.95 * h * (1.0 + 0.02)
    scene, world = _tip_world_scene(tmp_path, e, h)
    assert world.clearance(np.array([[h]]))[0] > 0 and world.clearance(np.array([[0.0]]))[0] < 0
    cert = tmp_path / "tip.json"
    cert.write_text(json.dumps(_tip_certificate(scene, h)))
    out = verify_certificate(cert)
    assert not out.accepted and out.message.startswith("blocked cell 0 [0]")
    true_bound = geometry.lever_arms
    monkeypatch.setattr(check, "lever_arms", lambda robot: 0.9 * true_bound(robot))
    assert verify_certificate(cert).accepted  # the mutation lets a false claim through


def test_the_tip_certificate_is_accepted_where_the_claim_is_true(tmp_path):
    """The same construction with e = 1.05 M: every configuration of the cells collides, and the
    verifier accepts (so the test above fails only for the bound, not for the construction)."""
    h = math.pi / 64
    e = 1.05 * h * (1.0 + 0.02)
    scene, world = _tip_world_scene(tmp_path, e, h)
    theta = np.linspace(-h, h, 201)[:, None]
    assert np.all(world.clearance(theta) < 0) and np.all(world.clearance(theta + math.pi) < 0)
    cert = tmp_path / "tip.json"
    cert.write_text(json.dumps(_tip_certificate(scene, h)))
    out = verify_certificate(cert)
    assert out.accepted, out.message


def test_dropping_the_other_links_bound_accepts_a_false_self_collision_claim(tmp_path, monkeypatch):
    """Link 3's tip ball overlaps link 1 by 1 cm at the cell's centre. Within the cell, joint 1
    (0.01 rad cells) moves link 1 by at most M_a = 5 mm, but joints 2 and 3 (0.2 rad cells) move
    link 3 much more, and at a corner of the cell the closed-form clearance is positive. The
    verifier, bounding the pair by M_a + M_b, rejects the claim; with M_b dropped (a pair bounded
    by one geometry's motion alone) it would accept it and go on to the search."""
    L, r, d = (1.0, math.sqrt(0.61), 0.53), 0.04, 0.01  # joint 3 at (0.5, 0.6), link 3 pointing down
    q2 = math.atan2(0.6, -0.5)
    centre = np.array([0.0, q2, (-math.pi / 2 - q2) % (2 * math.pi)])
    assert L[2] == pytest.approx(0.6 - (2 * r - d))
    n = (628, 31, 31)
    step = [2 * math.pi / k for k in n]
    world = CapsuleWorld(L, (r, r, r), (), None, self_collision=True)
    corners = centre + np.array(np.meshgrid(*[[-s / 2, s / 2] for s in step])).reshape(3, -1).T
    assert world.clearance(centre[None])[0] < 0 and world.clearance(corners).max() > 0
    scene = tmp_path / "fold.yaml"
    scene.write_text("name: fold\nrobot:\n  type: planar_chain\n  self_collision: true\n  links:\n"
                     + "".join(f"    - {{length: {x!r}, width: {2 * r}, shape: capsule}}\n" for x in L)
                     + "obstacles: []\nstart: [0.5, 1.0, 1.0]\ngoal: [0.6, 1.0, 1.0]\nresolution: 8\n")
    obj = load_scene(scene).robot.geometry.geometryObjects[2]
    tip = [0.0, 0.0, float(obj.geometry.halfLength)]
    if obj.placement.act(np.array(tip))[0] < L[2] / 2:
        tip[2] = -tip[2]
    cert = tmp_path / "fold.json"
    cert.write_text(json.dumps({
        "format": "nopath-certificate", "version": 1,
        "scene": {"path": str(scene), "sha256": hashlib.sha256(scene.read_bytes()).hexdigest()},
        "verdict": "infeasible", "clearance_m": 0.0,
        "grid": {"joints": ["joint1", "joint2", "joint3"], "lower": list(centre - np.array(step) / 2),
                 "step": step, "shape": list(n), "wraps": [True] * 3},
        "blocked": [{"cell": [0, 0, 0], "robot": "link1", "other": "link3", "self": True,
                     "witness": {"kind": "depth", "ball_in": "other", "centre": tip, "radius": r}}]}))
    out = verify_certificate(cert)
    assert not out.accepted and out.message.startswith("blocked cell 0 [0, 0, 0]") and "found depth" in out.message

    def one_sided(self, pair, half):
        return float(self.lever[self.names[pair[0]]] @ half)
    monkeypatch.setattr(check._World, "bound", one_sided)
    out = verify_certificate(cert)
    assert not out.message.startswith("blocked cell"), out.message  # the false claim got through


def test_the_verifier_takes_a_ball_inside_a_closed_mesh_and_nothing_bigger():
    """Mesh links carry witness balls on their axis (nopath.certify.sdf.mesh_axis_balls); the verifier
    checks such a ball itself: its centre inside the closed mesh (ray parity), its radius within coal's
    distance to the surface."""
    from test_certify_sdf import _box_mesh

    from nopath.verify.geometry import holds_ball

    mesh, _, _ = _box_mesh((0.05, 0.04, 0.3))
    assert holds_ball(mesh, np.array([0.0, 0.0, 0.1]), 0.039)
    assert not holds_ball(mesh, np.array([0.0, 0.0, 0.1]), 0.041)  # wider than the box is thick
    assert not holds_ball(mesh, np.array([0.2, 0.0, 0.1]), 0.01)  # centre outside
    open_mesh, _, _ = _box_mesh((0.05, 0.04, 0.3), open_top=True)
    assert not holds_ball(open_mesh, np.array([0.0, 0.0, 0.1]), 0.01)  # no inside to speak of


def test_a_mesh_robot_proof_is_accepted_and_a_widened_ball_rejected(tmp_path, capsys):
    """S3 (Kinova meshes among bars): certified with balls on the links' axes; one ball made larger
    than the link is rejected."""
    cert = _write(tmp_path, bundled_scene("s3"), "cert")
    data = json.loads(cert.read_text())
    balls = [b for b in data["blocked"] if b["witness"].get("radius", 0) > 0]
    assert balls, "no axis ball among the witnesses"
    code, out = _verify(cert, capsys)
    assert code == 0 and out.startswith("ACCEPTED"), out
    target = balls[0]["cell"]

    def widen(d):
        for b in d["blocked"]:
            if b["cell"] == target:
                b["witness"]["radius"] += 0.05
    _edit(cert, widen)
    code, out = _verify(cert, capsys)
    assert code == 1 and "not inside its geometry" in out, out
