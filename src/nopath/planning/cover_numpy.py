"""The sphere cover's kernels in NumPy: forward kinematics and the pair flags, vectorized
over a batch of configurations.

They compute what the compiled kernels (:mod:`nopath.planning.cover_kernels`) compute,
without numba: a cold process that plans (``nopath solve`` on a 6/7-joint arm, whose
detector runs in another process) saves numba's import and first call, about 0.8 s here,
and pays a few tenths of a millisecond more per motion checked. :class:`~nopath.planning.sphere_cover.SphereCover`
chooses between the two.

The flags are those of the compiled kernels: pair ``p`` (robot geometry ``a`` against
obstacle ``b``) is flagged when some sphere of ``a`` reaches ``b``'s primitive, pair ``p``
(``a`` against robot geometry ``b``) when some sphere of ``a`` touches some sphere of
``b``, and a pair without a cover always. The compiled kernels skip the work of pairs
whose bounding spheres are apart; that changes no flag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["ALWAYS", "BOX", "CAPSULE", "CYLINDER", "FIXED", "OBSTACLE_PAIR", "PRISMATIC", "Kinematics", "PairTables",
           "REVOLUTE", "REVOLUTE_UNBOUNDED", "SELF_PAIR", "SPHERE", "kinematics", "pair_tables", "world_points"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Joint kinds of the forward kinematics.
FIXED, REVOLUTE, REVOLUTE_UNBOUNDED, PRISMATIC = 0, 1, 2, 3
#: Obstacle primitives.
BOX, SPHERE, CYLINDER, CAPSULE = 0, 1, 2, 3
#: Pair kinds: robot geometry against obstacle, against robot geometry, or always flagged.
OBSTACLE_PAIR, SELF_PAIR, ALWAYS = 0, 1, 2


@dataclass(frozen=True)
class Kinematics:
    """Forward kinematics of a chain of fixed, revolute and prismatic joints, for batches of
    configurations.

    A revolute joint's rotation about unit axis ``a`` by angle ``t`` is ``A + (I - A) cos t
    + [a]x sin t`` (Rodrigues, ``A = a a^T``); each joint keeps those three matrices
    premultiplied by its placement, so a joint costs a few NumPy calls whatever the batch.

    Attributes:
        parents, kind, idx_q: Each joint's parent, kind and index in ``q``.
        rotation, translation: Each joint's placement in its parent's frame.
        basis: ``(nj, 3, 9)``: placement rotation times ``A``, ``I - A`` and ``[a]x``, flattened.
        slide: ``(nj, 3)``: placement rotation times a prismatic joint's axis.
    """

    parents: IntArray
    kind: IntArray
    idx_q: IntArray
    rotation: FloatArray
    translation: FloatArray
    basis: FloatArray
    slide: FloatArray

    def __call__(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World rotation ``(nj, m, 3, 3)`` and translation ``(nj, m, 3)`` (m) of every joint
        frame at the ``(nq, m)`` Pinocchio configurations ``q`` (a continuous joint as cos, sin)."""
        m = q.shape[1]
        nj = self.parents.shape[0]
        rot = np.empty((nj, m, 3, 3))
        trans = np.empty((nj, m, 3))
        rot[0] = _EYE
        trans[0] = 0.0
        weights = np.empty((m, 3))
        weights[:, 0] = 1.0
        for i in range(1, nj):
            p, k = self.parents[i], self.kind[i]
            np.matmul(rot[p], self.translation[i], out=trans[i])
            trans[i] += trans[p]
            if k == REVOLUTE or k == REVOLUTE_UNBOUNDED:
                j = self.idx_q[i]
                if k == REVOLUTE:
                    np.cos(q[j], out=weights[:, 1])
                    np.sin(q[j], out=weights[:, 2])
                else:
                    norm = np.hypot(q[j], q[j + 1])
                    np.divide(q[j], norm, out=weights[:, 1])
                    np.divide(q[j + 1], norm, out=weights[:, 2])
                np.matmul(rot[p], (weights @ self.basis[i]).reshape(m, 3, 3), out=rot[i])
            else:
                np.matmul(rot[p], self.rotation[i], out=rot[i])
                if k == PRISMATIC:
                    trans[i] += q[self.idx_q[i]][:, None] * (rot[p] @ self.slide[i])
        return rot, trans


_EYE = np.eye(3)


def kinematics(parents: IntArray, rotation: FloatArray, translation: FloatArray, kind: IntArray, axis: FloatArray,
               idx_q: IntArray) -> Kinematics:
    """The :class:`Kinematics` of joints given by parent, placement in the parent's frame
    (rotation, translation in m), kind, unit axis in the joint frame and index in ``q``."""
    nj = parents.shape[0]
    basis = np.zeros((nj, 3, 9))
    slide = np.zeros((nj, 3))
    for i in range(1, nj):
        a = axis[i]
        cross = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        outer = np.outer(a, a)
        basis[i] = [(rotation[i] @ outer).ravel(), (rotation[i] @ (_EYE - outer)).ravel(), (rotation[i] @ cross).ravel()]
        slide[i] = rotation[i] @ a
    return Kinematics(parents, kind, idx_q, rotation, translation, basis, slide)


def world_points(rot: FloatArray, trans: FloatArray, joint: IntArray, local: FloatArray) -> FloatArray:
    """``(len(joint), m, 3)`` world positions (m) of points given in their joints' frames."""
    out: FloatArray = (rot[joint] @ local[:, None, :, None])[..., 0] + trans[joint]
    return out


def _reduce(hit: npt.NDArray[np.bool_], owner: IntArray) -> tuple[IntArray, npt.NDArray[np.bool_]]:
    """For test rows sorted by ``owner`` (``hit``: ``(rows, m)``): the owners and, per owner
    and configuration, whether any of its rows hit (``(owners, m)``)."""
    change = np.empty(owner.shape[0], dtype=np.bool_)
    change[0] = True
    np.not_equal(owner[1:], owner[:-1], out=change[1:])
    starts = np.flatnonzero(change)
    return owner[starts], np.logical_or.reduceat(hit, starts, axis=0)


@dataclass(frozen=True)
class PairTables:
    """A cover's tests: one per pair on the bounding spheres of its two sides, and one per
    (pair, sphere[, sphere]) row on the spheres, run only for pairs whose bounding spheres
    meet at some configuration of the batch.

    Attributes:
        pair_count: Collision pairs.
        always: Pairs flagged always (no cover).
        o_pair, o_geometry, o_obstacle: Each robot-obstacle pair, its geometry and obstacle.
        o_rows: ``(pairs, 2)``: each one's sphere rows (first, end) in ``o_sphere``.
        o_sphere: The robot sphere of each sphere row, pair after pair.
        o_kind: The obstacle primitive of each sphere row.
        s_pair, s_first, s_second: Each self pair and its two geometries.
        s_rows: ``(pairs, 2)``: each one's rows (first, end) in ``s_a``, ``s_b``.
        s_a, s_b: The two robot spheres of each self row, pair after pair.
    """

    pair_count: int
    always: IntArray
    o_pair: IntArray
    o_geometry: IntArray
    o_obstacle: IntArray
    o_rows: IntArray
    o_sphere: IntArray
    o_kind: IntArray
    s_pair: IntArray
    s_first: IntArray
    s_second: IntArray
    s_rows: IntArray
    s_a: IntArray
    s_b: IntArray

    def flags(self, sw: FloatArray, s_radius: FloatArray, gw: FloatArray, g_radius: FloatArray, o_kind: IntArray,
              o_rot: FloatArray, o_trans: FloatArray, o_param: FloatArray, o_centre: FloatArray,
              o_radius: FloatArray) -> npt.NDArray[np.bool_]:
        """``(m, pairs)`` bool: the pairs whose covers touch, from the world centres (m) of
        the spheres (``sw``, ``(spheres, m, 3)``) and of the geometries' bounding spheres
        (``gw``, ``(geometries, m, 3)``), and the obstacles' primitives and bounding spheres."""
        m = sw.shape[1]
        out = np.zeros((m, self.pair_count), dtype=np.bool_)
        out[:, self.always] = True
        if self.o_pair.size:
            near = _meeting(gw[self.o_geometry] - o_centre[self.o_obstacle][:, None, :],
                            g_radius[self.o_geometry] + o_radius[self.o_obstacle])
            rows = _rows(self.o_rows[near])
            if rows.size:
                owner = np.repeat(near, self.o_rows[near, 1] - self.o_rows[near, 0])
                spheres, obstacles = self.o_sphere[rows], self.o_obstacle[owner]
                local = (sw[spheres] - o_trans[obstacles][:, None, :]) @ o_rot[obstacles]  # obstacle frame
                param = o_param[obstacles]
                kinds = self.o_kind[rows]
                gap = np.empty(local.shape[:2])
                for kind in np.unique(kinds):
                    sel = np.flatnonzero(kinds == kind)
                    gap[sel] = _gap(int(kind), local[sel], param[sel])
                who, hit = _reduce(gap <= s_radius[spheres][:, None], owner)
                out[:, self.o_pair[who]] = hit.T
        if self.s_pair.size:
            near = _meeting(gw[self.s_first] - gw[self.s_second], g_radius[self.s_first] + g_radius[self.s_second])
            rows = _rows(self.s_rows[near])
            if rows.size:
                owner = np.repeat(near, self.s_rows[near, 1] - self.s_rows[near, 0])
                a, b = self.s_a[rows], self.s_b[rows]
                e = sw[a] - sw[b]
                reach = (s_radius[a] + s_radius[b])[:, None]
                who, hit = _reduce(np.einsum("kmc,kmc->km", e, e) <= reach * reach, owner)
                out[:, self.s_pair[who]] = hit.T
        return out


def _ints(values: object) -> IntArray:
    return np.asarray(values, dtype=np.int64)


def _meeting(e: FloatArray, reach: FloatArray) -> IntArray:
    """The rows ``k`` of ``e`` (``(k, m, 3)``, m) within ``reach[k]`` (m) at some configuration."""
    return np.flatnonzero((np.einsum("kmc,kmc->km", e, e) <= reach[:, None] ** 2).any(axis=1))


def _rows(ranges: IntArray) -> IntArray:
    """The row indices of ``(k, 2)`` ranges (first, end), concatenated."""
    lengths = ranges[:, 1] - ranges[:, 0]
    before = np.zeros_like(lengths)
    np.cumsum(lengths[:-1], out=before[1:])
    offsets = np.repeat(ranges[:, 0] - before, lengths)
    return offsets + np.arange(lengths.sum())


def _gap(kind: int, p: FloatArray, param: FloatArray) -> FloatArray:
    """Distances (m) from points ``p`` (``(k, m, 3)``, obstacle frame) to a primitive (0 inside)."""
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    gap: FloatArray
    if kind == BOX:
        gap = np.linalg.norm(np.maximum(np.abs(p) - param[:, None, :], 0.0), axis=-1)
    elif kind == SPHERE:
        gap = np.maximum(np.sqrt(x * x + y * y + z * z) - param[:, 0:1], 0.0)
    else:
        dz = np.maximum(np.abs(z) - param[:, 1:2], 0.0)
        if kind == CYLINDER:
            dr = np.maximum(np.sqrt(x * x + y * y) - param[:, 0:1], 0.0)
            gap = np.sqrt(dr * dr + dz * dz)
        else:  # capsule
            gap = np.maximum(np.sqrt(x * x + y * y + dz * dz) - param[:, 0:1], 0.0)
    return gap


def pair_tables(p_kind: IntArray, p_a: IntArray, p_b: IntArray, g_range: IntArray, o_kind: IntArray) -> PairTables:
    """The :class:`PairTables` of a cover's pairs.

    Args:
        p_kind, p_a, p_b: Each pair's kind, robot geometry (cover slot) and obstacle or
            second geometry (slot).
        g_range: ``(geometries, 2)``: each geometry's spheres (first, end).
        o_kind: Each obstacle's primitive.
    """
    obstacle = [p for p, kind in enumerate(p_kind) if kind == OBSTACLE_PAIR]
    self_pairs = [p for p, kind in enumerate(p_kind) if kind == SELF_PAIR]
    o_sphere: list[int] = []
    o_rows: list[tuple[int, int]] = []
    for p in obstacle:
        first = len(o_sphere)
        o_sphere.extend(range(g_range[p_a[p], 0], g_range[p_a[p], 1]))
        o_rows.append((first, len(o_sphere)))
    s_a: list[int] = []
    s_b: list[int] = []
    s_rows: list[tuple[int, int]] = []
    for p in self_pairs:
        first = len(s_a)
        for s in range(g_range[p_a[p], 0], g_range[p_a[p], 1]):
            others = range(g_range[p_b[p], 0], g_range[p_b[p], 1])
            s_a.extend([s] * len(others))
            s_b.extend(others)
        s_rows.append((first, len(s_a)))
    o_obstacle = _ints([p_b[p] for p in obstacle])
    owners = np.repeat(o_obstacle, [end - first for first, end in o_rows]) if obstacle else _ints([])
    return PairTables(len(p_kind), np.flatnonzero(_ints(p_kind) == ALWAYS), _ints(obstacle),
                      _ints([p_a[p] for p in obstacle]), o_obstacle, _ints(o_rows).reshape(-1, 2), _ints(o_sphere),
                      _ints(o_kind)[owners] if owners.size else _ints([]), _ints(self_pairs),
                      _ints([p_a[p] for p in self_pairs]), _ints([p_b[p] for p in self_pairs]),
                      _ints(s_rows).reshape(-1, 2), _ints(s_a), _ints(s_b))
