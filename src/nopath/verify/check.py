"""``nopath verify``: re-check a certificate (:mod:`nopath.certify.certificate`) on its scene, from scratch.

An ``infeasible`` certificate is accepted when

1. its grid covers every active joint's range (a wrapping joint's ``2 pi`` exactly) on the
   robot's first ``k`` joints, the later ones free over their whole range;
2. every claimed cell is blocked everywhere: with the cell's centre ``c`` (later joints at
   the middle of their range) and half-widths (later joints: half their range), the pair
   can move by at most ``M = M_a (+ M_b for a robot pair)`` (:func:`~.geometry.lever_arms`),
   and the witness ball, inside one geometry, lies deeper than ``M - EPS`` in the other's
   solid (``radius - sd + EPS > M``, exact signed distances of primitives), or coal's
   distance (never below 0) plus ``M`` stays below ``EPS``; ``EPS`` is the clearance of a
   clearance verdict, else 0;
3. a breadth-first search from the start's cell through every cell *not* claimed does not
   reach the goal's cell (:func:`~.cells.joined`: claimed cells of depth ``d`` are ``2^d``
   times narrower than the grid's; cells touch when their closed boxes overlap, with
   wrap-around, so neighbours of any size count, 3^n connectivity).

A ``feasible`` one is accepted when its path runs from the start to the goal within the
joint limits and each straight segment ``(a, b)`` passes the segment test: for every
checked pair ``d(a) > 0``, ``d(b) > 0`` and ``d(a) + d(b) > M(b - a)``, ``d`` being coal's
distance (meshes: their convex hulls) less :data:`DISTANCE_TOL` (less ``EPS`` too with a
clearance). The first failing claim is reported.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from nopath.exceptions import NopathError
from nopath.model.scene import Scene, load_scene
from nopath.verify.cells import joined
from nopath.verify.geometry import PRIMITIVES, distance, holds_ball, hull, lever_arms, signed_distance

__all__ = ["DISTANCE_TOL", "MAX_CELLS", "MAX_DEPTH", "Verification", "verify_certificate"]

#: Taken off coal's distances used as lower bounds (m): GJK stops within its tolerance.
DISTANCE_TOL = 1e-5
#: Largest grid (cells) the search builds.
MAX_CELLS = 1 << 28
#: Deepest cell (halvings of a grid cell per joint) a certificate may claim.
MAX_DEPTH = 30
TAU = 2 * math.pi


@dataclass(frozen=True)
class Verification:
    """``accepted``, and what was checked or the first claim that failed (``message``)."""

    accepted: bool
    message: str


class _Reader:
    """Fields of the certificate file, each refused in one line naming file, field and value."""

    def __init__(self, path: Path):
        self.path = path
        try:
            self.data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise NopathError(f"{path}: not a readable JSON certificate ({exc})") from exc
        if not isinstance(self.data, dict) or self.data.get("format") != "nopath-certificate":
            raise NopathError(f"{path}: field 'format': expected 'nopath-certificate'")
        if self.data.get("version") not in (1, 2):
            raise NopathError(f"{path}: field 'version': {self.data.get('version')!r} (this verifier reads 1 and 2)")

    def get(self, obj: Any, key: str, kind: type | tuple[type, ...], where: str) -> Any:
        value = obj.get(key) if isinstance(obj, dict) else None
        if not isinstance(value, kind) or isinstance(value, bool) and kind in (int, float, (int, float)):
            raise NopathError(f"{self.path}: field '{where}{key}': {value!r} is not a valid {_name(kind)}")
        return value

    def numbers(self, obj: Any, key: str, where: str, size: int) -> np.ndarray:
        return self.vector(obj.get(key) if isinstance(obj, dict) else None, where + key, size)

    def vector(self, values: Any, field: str, size: int) -> np.ndarray:
        if not (isinstance(values, list) and len(values) == size and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values)):
            raise NopathError(f"{self.path}: field '{field}': {values!r} is not a list of {size} finite numbers")
        return np.asarray(values, dtype=float)


def _name(kind: type | tuple[type, ...]) -> str:
    return "/".join(k.__name__ for k in kind) if isinstance(kind, tuple) else kind.__name__


class _World:
    """The scene as the verifier sees it: geometries, poses, checked pairs, lever arms."""

    def __init__(self, scene: Scene):
        self.robot = robot = scene.robot
        self.geoms = list(robot.geometry.geometryObjects)
        self.names = {o.name: g for g, o in enumerate(self.geoms)}
        self.obstacles = {o.name: (o.collision_geometry(), o.placement()) for o in scene.obstacles}
        self.hulls = {name: hull(shape) for name, (shape, _) in self.obstacles.items()}
        self.robot_hulls = [hull(o.geometry) for o in self.geoms]
        moved = [o.name for g, o in enumerate(self.geoms) if robot.geometry_axes(g)]
        self.pairs = [(a, b, False) for a in moved for b in self.obstacles]
        self.pairs += [(self.geoms[a].name, self.geoms[b].name, True) for a, b in robot.self_pairs]
        self.checked = set(self.pairs)
        self.lever = lever_arms(robot)
        self.data, self.gdata = robot.model.createData(), pin.GeometryData(robot.geometry)

    def poses(self, config: np.ndarray) -> list[pin.SE3]:
        pin.forwardKinematics(self.robot.model, self.data, self.robot.to_q(config[None])[:, 0])
        pin.updateGeometryPlacements(self.robot.model, self.data, self.robot.geometry, self.gdata)
        return [pin.SE3(p) for p in self.gdata.oMg]

    def bound(self, pair: tuple[str, str, bool], half: np.ndarray) -> float:
        """How far (m) the pair's geometries move relative to each other when every joint ``k``
        moves by at most ``half[k]`` (rad / m)."""
        out = float(self.lever[self.names[pair[0]]] @ half)
        return out + float(self.lever[self.names[pair[1]]] @ half) if pair[2] else out

    def end(self, name: str, own: bool, poses: list[pin.SE3], lower: bool) -> tuple[Any, pin.SE3]:
        """Shape (a mesh's hull when ``lower``) and world pose of a robot geometry or an obstacle."""
        if own:
            g = self.names[name]
            return (self.robot_hulls[g] if lower else self.geoms[g].geometry), poses[g]
        shape, pose = self.obstacles[name]
        return (self.hulls[name] if lower else shape), pose

    def clearances(self, poses: list[pin.SE3], eps: float) -> np.ndarray:
        """Lower bounds (m) of every checked pair's distance, less ``eps``."""
        d: np.ndarray = np.array([distance(*self.end(a, True, poses, True), *self.end(b, own, poses, True))
                                  for a, b, own in self.pairs]) - DISTANCE_TOL - eps
        return d


def _cell_claim(world: _World, reader: _Reader, i: int, entry: Any, centre: np.ndarray, half: np.ndarray,
                eps: float) -> str | None:
    """Why the ``i``-th blocked cell's claim fails at ``centre``, or ``None`` when it holds."""
    where = f"blocked[{i}]."
    a, b = reader.get(entry, "robot", str, where), reader.get(entry, "other", str, where)
    own = reader.get(entry, "self", bool, where)
    pair = (a, b, own)
    if pair not in world.checked and not (own and (b, a, own) in world.checked):
        return f"{a} vs {b} is not a pair the scene checks"
    w = reader.get(entry, "witness", dict, where)
    kind, bound = w.get("kind"), world.bound(pair, half)
    poses = world.poses(centre)
    if kind == "clearance":
        if eps <= 0:
            return "a clearance witness without a clearance verdict"
        d = max(0.0, distance(*world.end(a, True, poses, False), *world.end(b, own, poses, False)))
        ok = d + bound < eps
        return None if ok else f"claims distance + bound < {eps:g} m; found {d:.6g} + {bound:.6g} m"
    if kind != "depth":
        raise NopathError(f"{reader.path}: field '{where}witness.kind': {kind!r} (valid: 'depth', 'clearance')")
    ball_in = w.get("ball_in")
    if ball_in not in ("robot", "other"):
        raise NopathError(f"{reader.path}: field '{where}witness.ball_in': {ball_in!r} (valid: 'robot', 'other')")
    c = reader.numbers(w, "centre", where + "witness.", 3)
    r = float(reader.get(w, "radius", (int, float), where + "witness."))
    (ball_shape, ball_pose), (solid, solid_pose) = (world.end(a, True, poses, False), world.end(b, own, poses, False))
    if ball_in == "other":
        (ball_shape, ball_pose), (solid, solid_pose) = (solid, solid_pose), (ball_shape, ball_pose)
    if not (r >= 0 and holds_ball(ball_shape, c, r)):
        return f"the witness ball (centre {c.tolist()}, radius {r:g} m) is not inside its geometry"
    if not isinstance(solid, PRIMITIVES):
        return f"the other geometry is a {type(solid).__name__}: no exact signed distance"
    sd = signed_distance(solid, solid_pose.actInv(ball_pose.act(c)))
    if r - sd + eps > bound:
        return None
    return f"claims depth > bound{f' - {eps:g} m' if eps else ''}; found depth {r - sd:.6g} m, bound {bound:.6g} m"


def _verify_infeasible(world: _World, reader: _Reader, scene: Scene, eps: float) -> Verification:
    robot, data = world.robot, reader.data
    grid = reader.get(data, "grid", dict, "")
    names = reader.get(grid, "joints", list, "grid.")
    k = len(names)
    if not 1 <= k <= robot.ndim or list(robot.joint_names[:k]) != names:
        return Verification(False, f"grid joints {names} are not the first joints of {list(robot.joint_names)}")
    lower, step = reader.numbers(grid, "lower", "grid.", k), reader.numbers(grid, "step", "grid.", k)
    shape = reader.numbers(grid, "shape", "grid.", k)
    if not (np.all(shape >= 1) and np.all(shape == np.round(shape)) and np.all(step > 0)):
        raise NopathError(f"{reader.path}: field 'grid': shape {shape.tolist()} / step {step.tolist()} "
                          "must be positive (shape: integers)")
    cells = tuple(int(s) for s in shape)
    if math.prod(cells) > MAX_CELLS:
        return Verification(False, f"grid of {math.prod(cells):,} cells is larger than the verifier's {MAX_CELLS:,}")
    wraps = [j.wraps for j in robot.joints[:k]]
    for j, lo, h, n in zip(robot.joints[:k], lower, step, cells):
        if j.wraps and abs(n * h - TAU) > 1e-9:
            return Verification(False, f"joint {j.name} wraps, but {n} cells of {h:g} rad do not span 2 pi")
        if not j.wraps and not (lo <= j.lower + 1e-12 and lo + n * h >= j.upper - 1e-12):
            return Verification(False, f"joint {j.name}: cells [{lo:g}, {lo + n * h:g}] do not cover "
                                f"its range [{j.lower:g}, {j.upper:g}]")
    later = robot.joints[k:]
    middle = np.array([(j.lower + j.upper) / 2 for j in later])
    claims = set()
    for i, entry in enumerate(reader.get(data, "blocked", list, "")):
        cell = reader.numbers(entry, "cell", f"blocked[{i}].", k)
        depth = entry.get("depth", 0) if isinstance(entry, dict) else 0
        if not (isinstance(depth, int) and not isinstance(depth, bool) and 0 <= depth <= MAX_DEPTH):
            raise NopathError(f"{reader.path}: field 'blocked[{i}].depth': {depth!r} (valid: 0 to {MAX_DEPTH})")
        size = shape * 2 ** depth  # a cell of depth d: 2^d times narrower
        if not (np.all(cell == np.round(cell)) and np.all(cell >= 0) and np.all(cell < size)):
            return Verification(False, f"blocked cell {i} {cell.tolist()} (depth {depth}): outside the grid "
                                f"{[int(n) for n in size]}")
        w = step * 2.0 ** -depth
        centre = np.concatenate([lower + (cell + 0.5) * w, middle])
        half = np.array([*(w / 2), *((j.upper - j.lower) / 2 for j in later)])
        why = _cell_claim(world, reader, i, entry, centre, half, eps)
        if why is not None:
            return Verification(False, f"blocked cell {i} {[int(c) for c in cell]} (depth {depth}) "
                                f"({entry['robot']} vs {entry['other']}): {why}")
        claims.add((int(depth), tuple(int(c) for c in cell)))

    def where(q: np.ndarray) -> np.ndarray:  # in grid-cell units, wrapped
        u = (q[:k] - lower) / step
        out: np.ndarray = np.clip(np.where(wraps, np.mod(u, shape), u), 0, shape)
        return out

    why = joined(cells, wraps, claims, where(scene.start), where(scene.goal))
    if why is not None:
        return Verification(False, why)
    what = "no path exists" if eps == 0 else f"no path keeps {eps:g} m of clearance"
    deepest = max(d for d, _ in claims) if claims else 0
    return Verification(True, f"{len(claims):,} cells of {'x'.join(map(str, cells))} over "
                        f"{', '.join(names)} (down to {2 ** deepest} splits per cell), each blocked everywhere, "
                        f"separate start and goal: {what}")


def _verify_feasible(world: _World, reader: _Reader, scene: Scene, eps: float) -> Verification:
    robot = world.robot
    rows = reader.get(reader.data, "path", list, "")
    path = np.array([reader.vector(r, f"path[{i}]", robot.ndim) for i, r in enumerate(rows)])
    wraps = np.array([j.wraps for j in robot.joints], dtype=bool)

    def delta(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d: np.ndarray = b - a
        d[wraps] = (d[wraps] + math.pi) % TAU - math.pi  # the short way round
        return d

    if len(path) == 0 or np.abs(delta(path[0], scene.start)).max() > 1e-9:
        return Verification(False, "the path does not start at the scene's start")
    if np.abs(delta(path[-1], scene.goal)).max() > 1e-9:
        return Verification(False, f"the path ends at {path[-1].tolist()}, not at the goal {scene.goal.tolist()}")
    lo = np.array([-np.inf if j.wraps else j.lower for j in robot.joints])
    hi = np.array([np.inf if j.wraps else j.upper for j in robot.joints])
    out = np.flatnonzero(np.any((path < lo - 1e-12) | (path > hi + 1e-12), axis=1))
    if len(out):
        return Verification(False, f"waypoint {out[0]} {path[out[0]].tolist()} is outside the joint limits")
    clear = [world.clearances(world.poses(q), eps) for q in path]
    for i in range(len(path)):
        if clear[i].min() <= 0:
            p = world.pairs[int(clear[i].argmin())]
            return Verification(False, f"waypoint {i}: {p[0]} vs {p[1]} at distance {clear[i].min() + eps:.6g} m")
    for i in range(len(path) - 1):
        dq = np.abs(delta(path[i], path[i + 1]))
        bound = np.array([world.bound(p, dq) for p in world.pairs])
        bad = np.flatnonzero(clear[i] + clear[i + 1] <= bound)
        if len(bad):
            p, j = world.pairs[int(bad[0])], int(bad[0])
            return Verification(False, f"segment {i} ({p[0]} vs {p[1]}): d(a) + d(b) = "
                                f"{clear[i][j] + clear[i + 1][j]:.6g} m <= bound {bound[j]:.6g} m")
    return Verification(True, f"the path's {len(path) - 1} straight segments pass the segment test")


def verify_certificate(path: str | Path, scene_path: str | Path | None = None) -> Verification:
    """Re-check the certificate at ``path`` (see the module docstring) on its scene, or on ``scene_path``.

    Raises:
        NopathError: The file cannot be read, or a field is missing or malformed.
    """
    reader = _Reader(Path(path))
    info = reader.get(reader.data, "scene", dict, "")
    where = Path(scene_path) if scene_path is not None else Path(reader.get(info, "path", str, "scene."))
    digest = reader.get(info, "sha256", str, "scene.")
    if not where.is_file():
        raise NopathError(f"{reader.path}: field 'scene.path': scene file {str(where)!r} does not exist")
    if hashlib.sha256(where.read_bytes()).hexdigest() != digest:
        return Verification(False, f"the scene {where} has changed since the certificate was written "
                            f"(its SHA-256 is not {digest[:12]}...)")
    scene = load_scene(where)
    eps = float(reader.get(reader.data, "clearance_m", (int, float), ""))
    if not (math.isfinite(eps) and eps >= 0):
        raise NopathError(f"{reader.path}: field 'clearance_m': {eps!r} (valid: a distance >= 0, m)")
    verdict = reader.data.get("verdict")
    if verdict == "infeasible":
        return _verify_infeasible(_World(scene), reader, scene, eps)
    if verdict == "feasible":
        return _verify_feasible(_World(scene), reader, scene, eps)
    raise NopathError(f"{reader.path}: field 'verdict': {verdict!r} (valid: 'infeasible', 'feasible')")
