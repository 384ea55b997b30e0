"""The sphere cover's compiled kernels (numba): forward kinematics and the pair flags.

:class:`~nopath.planning.sphere_cover.SphereCover` imports this module only when numba is
already loaded in the process, or once its NumPy kernels (:mod:`nopath.planning.cover_numpy`)
have taken longer than loading numba would (numba's first call costs about 0.8 s of a cold
process). Both compute the same flags.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

__all__ = ["flag_pairs", "sphere_centres"]


@numba.njit(cache=True)
def _forward(q: Any, k: int, parents: Any, jrot: Any, jtrans: Any, jkind: Any, jaxis: Any, jidx: Any,
             rot: Any, trans: Any, pr: Any, pt: Any, m: Any) -> None:  # pragma: no cover - compiled
    """World rotation and translation of every joint frame at configuration column ``k`` of ``q``
    (``pr``, ``pt``, ``m``: scratch, 3x3, 3 and 3x3)."""
    nj = parents.shape[0]
    for a in range(3):
        for b in range(3):
            rot[0, a, b] = 1.0 if a == b else 0.0
        trans[0, a] = 0.0
    for i in range(1, nj):
        p = parents[i]
        for a in range(3):
            pt[a] = trans[p, a]
            for b in range(3):
                acc = 0.0
                for c in range(3):
                    acc += rot[p, a, c] * jrot[i, c, b]
                pr[a, b] = acc
            for c in range(3):
                pt[a] += rot[p, a, c] * jtrans[i, c]
        kind = jkind[i]
        if kind == 1 or kind == 2:
            ang = q[jidx[i], k] if kind == 1 else math.atan2(q[jidx[i] + 1, k], q[jidx[i], k])
            x, y, z = jaxis[i, 0], jaxis[i, 1], jaxis[i, 2]
            cs, sn = math.cos(ang), math.sin(ang)
            t = 1.0 - cs
            m[0, 0], m[0, 1], m[0, 2] = t * x * x + cs, t * x * y - sn * z, t * x * z + sn * y
            m[1, 0], m[1, 1], m[1, 2] = t * x * y + sn * z, t * y * y + cs, t * y * z - sn * x
            m[2, 0], m[2, 1], m[2, 2] = t * x * z - sn * y, t * y * z + sn * x, t * z * z + cs
            for a in range(3):
                for b in range(3):
                    s2 = 0.0
                    for c2 in range(3):
                        s2 += pr[a, c2] * m[c2, b]
                    rot[i, a, b] = s2
                trans[i, a] = pt[a]
        else:
            d = q[jidx[i], k] if kind == 3 else 0.0
            for a in range(3):
                for b in range(3):
                    rot[i, a, b] = pr[a, b]
                s3 = pt[a]
                for c in range(3):
                    s3 += pr[a, c] * jaxis[i, c] * d
                trans[i, a] = s3


@numba.njit(cache=True, inline="always")
def _to_world(rot: Any, trans: Any, joint: int, local: Any, i: int, out: Any, o: int) -> None:  # pragma: no cover
    """``out[o] = rot[joint] @ local[i] + trans[joint]``."""
    for a in range(3):
        out[o, a] = (trans[joint, a] + rot[joint, a, 0] * local[i, 0] + rot[joint, a, 1] * local[i, 1]
                     + rot[joint, a, 2] * local[i, 2])


@numba.njit(cache=True, inline="always")
def _fk_buffers(nj: int) -> Any:  # pragma: no cover - compiled
    """Work arrays of :func:`_forward` for ``nj`` joints: rotations, translations and scratch."""
    return np.empty((nj, 3, 3)), np.empty((nj, 3)), np.empty((3, 3)), np.empty(3), np.empty((3, 3))


@numba.njit(cache=True, inline="always")
def _dist2(a: Any, i: int, b: Any, j: int) -> Any:  # pragma: no cover - compiled
    """Squared distance (m^2) between 3-D points ``a[i]`` and ``b[j]``."""
    dd = 0.0
    for c in range(3):
        e = a[i, c] - b[j, c]
        dd += e * e
    return dd


@numba.njit(cache=True, inline="always")
def _obstacle_gap(kind: int, orot: Any, otrans: Any, param: Any, b: int, p: Any, s: int) -> Any:  # pragma: no cover
    """Distance (m) from world point ``p[s]`` to primitive obstacle ``b`` (0 inside)."""
    x = y = z = 0.0
    for c in range(3):
        d = p[s, c] - otrans[b, c]
        x += orot[b, c, 0] * d
        y += orot[b, c, 1] * d
        z += orot[b, c, 2] * d
    if kind == 0:
        dx = max(abs(x) - param[b, 0], 0.0)
        dy = max(abs(y) - param[b, 1], 0.0)
        dz = max(abs(z) - param[b, 2], 0.0)
        return math.sqrt(dx * dx + dy * dy + dz * dz)
    if kind == 1:
        return max(math.sqrt(x * x + y * y + z * z) - param[b, 0], 0.0)
    dz = max(abs(z) - param[b, 1], 0.0)
    if kind == 2:
        dr = max(math.sqrt(x * x + y * y) - param[b, 0], 0.0)
        return math.sqrt(dr * dr + dz * dz)
    return max(math.sqrt(x * x + y * y + dz * dz) - param[b, 0], 0.0)


@numba.njit(cache=True)
def flag_pairs(q: Any, parents: Any, jrot: Any, jtrans: Any, jkind: Any, jaxis: Any, jidx: Any,
                s_joint: Any, s_centre: Any, s_radius: Any, g_range: Any, g_joint: Any, g_centre: Any, g_radius: Any,
                o_kind: Any, o_rot: Any, o_trans: Any, o_param: Any, o_centre: Any, o_radius: Any,
                p_kind: Any, p_a: Any, p_b: Any, out: Any) -> None:  # pragma: no cover - compiled
    """``out[k, p]``: whether the covers of pair ``p`` touch at configuration column ``k``."""
    rot, trans, pr, pt, m3 = _fk_buffers(parents.shape[0])
    ns = s_radius.shape[0]
    ng = g_radius.shape[0]
    sw = np.empty((ns, 3))
    gw = np.empty((ng, 3))
    for k in range(q.shape[1]):
        _forward(q, k, parents, jrot, jtrans, jkind, jaxis, jidx, rot, trans, pr, pt, m3)
        for s in range(ns):
            _to_world(rot, trans, s_joint[s], s_centre, s, sw, s)
        for g in range(ng):
            _to_world(rot, trans, g_joint[g], g_centre, g, gw, g)
        for p in range(p_kind.shape[0]):
            kind = p_kind[p]
            if kind == 2:
                out[k, p] = True
                continue
            a = p_a[p]
            b = p_b[p]
            if kind == 0:
                if math.sqrt(_dist2(gw, a, o_centre, b)) > g_radius[a] + o_radius[b]:
                    continue
                for s in range(g_range[a, 0], g_range[a, 1]):
                    r = s_radius[s] + o_radius[b]
                    if _dist2(sw, s, o_centre, b) > r * r:
                        continue
                    if _obstacle_gap(o_kind[b], o_rot, o_trans, o_param, b, sw, s) <= s_radius[s]:
                        out[k, p] = True
                        break
            else:
                if math.sqrt(_dist2(gw, a, gw, b)) > g_radius[a] + g_radius[b]:
                    continue
                hit = False
                for s in range(g_range[a, 0], g_range[a, 1]):
                    r = s_radius[s] + g_radius[b]
                    if _dist2(sw, s, gw, b) > r * r:  # this sphere is clear of all of b's
                        continue
                    for t in range(g_range[b, 0], g_range[b, 1]):
                        r = s_radius[s] + s_radius[t]
                        if _dist2(sw, s, sw, t) <= r * r:
                            hit = True
                            break
                    if hit:
                        break
                out[k, p] = hit


@numba.njit(cache=True)
def sphere_centres(q: Any, parents: Any, jrot: Any, jtrans: Any, jkind: Any, jaxis: Any, jidx: Any,
                    s_joint: Any, s_centre: Any, out: Any) -> None:  # pragma: no cover - compiled
    rot, trans, pr, pt, m3 = _fk_buffers(parents.shape[0])
    for k in range(q.shape[1]):
        _forward(q, k, parents, jrot, jtrans, jkind, jaxis, jidx, rot, trans, pr, pt, m3)
        for s in range(s_joint.shape[0]):
            _to_world(rot, trans, s_joint[s], s_centre, s, out[k], s)
