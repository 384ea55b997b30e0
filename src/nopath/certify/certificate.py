"""A certified verdict as a file that a third party re-checks (issue 12, item 7; ``nopath verify``).

``nopath check --certify --certificate FILE`` writes one JSON object (UTF-8, one
blocked cell or waypoint a line; floats are written exactly, as Python's shortest
round-trip repr). Version 2 holds:

* ``format``: ``"nopath-certificate"``; ``version``: ``2`` (version 1 had no ``depth``:
  every cell at depth 0);
* ``scene``: ``{"path": absolute path of the scene YAML, "sha256": hex digest of its
  bytes}`` (a verifier refuses a scene that changed; it re-measures every claim on the
  scene it loads anyway, so the digest is a clear early answer, not what makes it sound);
* ``verdict``: ``"infeasible"`` or ``"feasible"``; ``clearance_m``: the clearance
  ``EPS`` (m) of a clearance verdict ("no path keeps EPS from every obstacle"), else 0;
* for ``infeasible``, ``grid``: the cells the proof holds on, over the robot's first
  ``k`` active joints (the level of the proof): ``joints`` (names), ``lower`` (rad / m),
  ``step`` (cell widths, rad / m), ``shape`` (cells per joint) and ``wraps``. Cell
  ``i`` of joint ``j`` spans ``[lower_j + i step_j, lower_j + (i + 1) step_j]``; the
  joints after the ``k``-th take any value in their range. A cell of depth ``d`` lies on
  the grid ``2^d`` times finer: its widths are ``step_j / 2^d`` and its indices count
  those (the adaptive refinement of :mod:`nopath.certify.refine`);
* for ``infeasible``, ``blocked``: the certified-blocked cells, which separate start
  and goal with 3^n connectivity and wrap-around (closed boxes that overlap on every
  axis touch, whatever their sizes). Each is ``{"cell": [i_1 .. i_k], "depth": d,
  "robot": robot geometry name, "other": obstacle name or, with ``"self": true``, a
  robot geometry name, "witness": ...}`` with the witness either

  - ``{"kind": "depth", "ball_in": "robot" | "other", "centre": [x, y, z] (m, in that
    geometry's frame), "radius": r (m), "depth_m": ..., "bound_m": ...}``: a ball inside
    one geometry whose centre, at the cell's centre configuration, lies deeper than
    ``bound_m - r - clearance_m`` in the other's solid (``depth_m + clearance_m >
    bound_m``), ``bound_m`` being how far the pair can move within the cell
    (:mod:`nopath.certify.sdf`, :mod:`nopath.certify.cells`): anywhere in the cell the
    ball still overlaps the solid, or stays closer than ``clearance_m`` to it; or
  - ``{"kind": "clearance", "distance_m": d, "bound_m": M}``: the pair's distance at the
    centre plus ``M`` stays below ``clearance_m`` (the clearance verdict);
* for ``feasible``, ``path``: waypoints (rad / m, active-joint order) from the start to
  the goal whose every straight segment passes the segment test
  (:mod:`nopath.certify.segment`; wrapping joints go the short way round);
* ``reason``: what was certified, in words (informational).

``depth_m``, ``distance_m`` and ``bound_m`` are the writer's numbers, for a reader;
a verifier measures them again.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from nopath.certify.distance import PairDistances
from nopath.certify.sdf import inner_balls, signed_distance, supports_sdf
from nopath.certify.verdict import Certification
from nopath.model.robot import Robot

__all__ = ["FORMAT", "VERSION", "build_certificate", "scene_digest", "write_certificate"]

FORMAT, VERSION = "nopath-certificate", 2

FloatArray = npt.NDArray[np.float64]

#: Cells measured at once while the witnesses are chosen.
_BATCH = 4096


def scene_digest(path: str | Path) -> str:
    """SHA-256 hex digest of the bytes of the scene file at ``path``."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _poses(robot: Robot, config: FloatArray) -> tuple[pin.Data, pin.GeometryData]:
    """Forward kinematics and robot geometry placements at one configuration (rad / m)."""
    data, gdata = robot.model.createData(), pin.GeometryData(robot.geometry)
    pin.forwardKinematics(robot.model, data, robot.to_q(config[None])[:, 0])
    pin.updateGeometryPlacements(robot.model, data, robot.geometry, gdata)
    return data, gdata


def _deepest_ball(distances: PairDistances, j: int, config: FloatArray, bound: float) -> dict[str, Any]:
    """The depth witness of pair ``j`` at ``config``: the ball reaching deepest into the other solid."""
    robot, pair = distances.robot, distances.pairs[j]
    _, gdata = _poses(robot, config)
    geoms = robot.geometry.geometryObjects
    ends = {"robot": (geoms[pair.a].geometry, gdata.oMg[pair.a], distances.balls(pair.a))}
    if pair.self_pair:
        ends["other"] = (geoms[pair.b].geometry, gdata.oMg[pair.b], distances.balls(pair.b))
    else:
        obj = distances.obstacles[pair.b].geometry_object()
        ends["other"] = (obj.geometry, obj.placement, inner_balls(obj.geometry))
    best: dict[str, Any] = {"kind": "depth", "depth_m": -np.inf}
    for ball_in, solid_in in (("robot", "other"), ("other", "robot")):
        (_, ball_pose, (centres, radii)), (solid_shape, solid_pose, _) = ends[ball_in], ends[solid_in]
        if not supports_sdf(solid_shape) or len(radii) == 0:
            continue
        world = centres @ np.asarray(ball_pose.rotation).T + np.asarray(ball_pose.translation)
        local = (world - np.asarray(solid_pose.translation)) @ np.asarray(solid_pose.rotation)
        depth = radii - signed_distance(solid_shape, local)
        i = int(np.argmax(depth))
        if depth[i] > best["depth_m"]:
            best = {"kind": "depth", "ball_in": ball_in, "centre": [float(x) for x in centres[i]],
                    "radius": float(radii[i]), "depth_m": float(depth[i])}
    best["bound_m"] = bound
    return best


def _blocked(distances: PairDistances, cert: Certification) -> list[dict[str, Any]]:
    """One entry per certified-blocked cell of ``cert``, each with its depth, pair and witness."""
    assert cert.blocked is not None  # a certified infeasible carries its cells
    robot = distances.robot
    k = len(cert.grid_shape)
    cells = np.asarray(cert.blocked, dtype=np.int64).reshape(-1, k)
    depths = (np.zeros(len(cells), dtype=np.int64) if cert.blocked_depth is None
              else np.asarray(cert.blocked_depth, dtype=np.int64))
    lower = np.asarray(cert.grid_lower, dtype=float)
    base = np.asarray(cert.grid_step or cert.finest_width, dtype=float)
    later = [0.5 * (j.lower + j.upper) for j in robot.joints[k:]]
    geoms = robot.geometry.geometryObjects
    out: list[dict[str, Any]] = []
    for depth in sorted({int(d) for d in depths}):
        step = base * 2.0 ** -depth
        widths = np.array([*step, *(j.upper - j.lower for j in robot.joints[k:])])  # later joints: anywhere
        motion = distances.cell_motion(widths)
        rows = cells[depths == depth]
        for lo in range(0, len(rows), _BATCH):
            batch = rows[lo:lo + _BATCH]
            centres = np.concatenate([lower + (batch + 0.5) * step,
                                      np.broadcast_to(later, (len(batch), len(later)))], axis=1)
            margin = distances.depth(centres) + cert.clearance_m - motion  # a ball this deep: closer than EPS
            clear = distances.clearance_upper(centres) if cert.clearance_m > 0 else None
            for i, cell in enumerate(batch):
                j = int(np.argmax(margin[i]))
                if margin[i, j] > 0:
                    witness = _deepest_ball(distances, j, centres[i], float(motion[j]))
                else:
                    assert clear is not None, "a certified-blocked cell without a deep enough ball"
                    j = int(np.argmax(cert.clearance_m - clear[i] - motion))
                    witness = {"kind": "clearance", "distance_m": float(clear[i, j]), "bound_m": float(motion[j])}
                pair = distances.pairs[j]
                other = geoms[pair.b].name if pair.self_pair else distances.obstacles[pair.b].name
                out.append({"cell": [int(c) for c in cell], "depth": depth, "robot": geoms[pair.a].name,
                            "other": other, "self": pair.self_pair, "witness": witness})
    return out


def build_certificate(scene_path: str | Path, distances: PairDistances, verdict: str,
                      cert: Certification) -> dict[str, Any]:
    """The certificate of a certified ``verdict`` (see the module docstring) as a JSON-ready dict.

    Args:
        scene_path: The scene YAML the verdict is about.
        distances: The scene's robot and obstacles, measured.
        verdict: ``"infeasible"`` or ``"feasible"``.
        cert: The certification of that verdict (``cert.certified`` must hold).

    Raises:
        ValueError: ``cert`` is not certified, or lacks what the verdict needs.
    """
    if not cert.certified:
        raise ValueError(f"only a certified verdict has a certificate ({cert.reason})")
    path = Path(scene_path).resolve()
    out: dict[str, Any] = {"format": FORMAT, "version": VERSION,
                           "scene": {"path": str(path), "sha256": scene_digest(path)},
                           "verdict": verdict, "clearance_m": float(cert.clearance_m), "reason": cert.reason}
    robot = distances.robot
    if verdict == "infeasible":
        if cert.blocked is None:
            raise ValueError("a certified infeasible verdict without its blocked cells")
        k = len(cert.grid_shape)
        out["grid"] = {"joints": list(robot.joint_names[:k]), "lower": list(cert.grid_lower),
                       "step": list(cert.grid_step or cert.finest_width), "shape": list(cert.grid_shape),
                       "wraps": [j.wraps for j in robot.joints[:k]]}
        out["blocked"] = _blocked(distances, cert)
    elif verdict == "feasible":
        if cert.path is None:
            raise ValueError("a certified feasible verdict without its path")
        out["path"] = np.asarray(cert.path, dtype=float).tolist()
    else:
        raise ValueError(f"verdict must be 'infeasible' or 'feasible', got {verdict!r}")
    return out


def write_certificate(path: str | Path, certificate: dict[str, Any]) -> None:
    """Write ``certificate`` (from :func:`build_certificate`) to ``path`` as JSON."""
    def value(key: str, v: Any) -> str:  # long lists one item a line, for a reader
        if key in ("blocked", "path"):
            return "[\n  " + ",\n  ".join(json.dumps(x) for x in v) + "\n ]"
        return json.dumps(v)

    body = ",\n".join(f" {json.dumps(k)}: {value(k, v)}" for k, v in certificate.items())
    Path(path).write_text("{\n" + body + "\n}\n", encoding="utf-8")
