"""delta* by direct evaluation of the paper's eq. delta_star (Section "Computing delta*"),

    delta* = inf_{q, x_r} min(w_obs, d_gap) / ||J(q, x_r)||,

on Pinocchio (``J`` is the linear Jacobian, m/rad, of body point ``x_r`` with respect to
the active joints, and ``||.||`` its spectral norm): random configurations, the link
segments that cross an obstacle (:func:`nopath.resolution.geometry.chord_parameters`),
``chord_points`` points along each chord inside it, and the largest ``||J(q, x_r)||``
there. The gap enters as in eq. delta_star: ``w`` is replaced by ``min(w, d_gap)``.
"""

from __future__ import annotations

import logging
import time
from typing import TYPE_CHECKING, Sequence

import numpy as np

from nopath.model.obstacles import Obstacle
from nopath.resolution.geometry import chord_parameters, outside_note
from nopath.resolution.ik import ChainKinematics
from nopath.resolution.report import DeltaOptions, DeltaReport, ObstacleDelta, build_report
from nopath.resolution.workspace import prepare, workspace_box

if TYPE_CHECKING:
    from nopath.model.scene import Scene

__all__ = ["Chord", "chord_hits", "max_jacobians", "numerical_delta"]

#: One chord: (obstacle index, segment index, t at entry, t at exit).
Chord = tuple[int, int, float, float]


def numerical_delta(scene: Scene, options: DeltaOptions = DeltaOptions(), *,
                    log_level: int = logging.WARNING) -> DeltaReport:
    """delta* by direct evaluation of eq. delta_star (paper, Section "Computing delta*"), in rad.

    ``options.configs`` configurations are drawn uniformly within the joint bounds. For each
    one, every link segment is intersected analytically with every obstacle
    (:func:`chord_parameters`); along each chord inside obstacle ``O``, ``options.chord_points``
    points ``x_r`` (entry and exit included) get ``||J(q, x_r)||_2`` from Pinocchio's joint
    Jacobians. ``delta_O = min(w_O, d_gap_O) / max ||J||`` and ``delta* = min_O delta_O``.
    Being an infimum over samples, it can only overestimate the true value, by at most
    the sampling error.

    Args:
        scene: The scene (:class:`nopath.model.scene.Scene`).
        options: Configuration count, chord points and seed.
        log_level: Level at which obstacles left out of delta* are logged.

    Raises:
        ResolutionError: As :func:`nopath.resolution.algorithm4.algorithm4`; an obstacle no
            sampled configuration crosses is reported, and if that holds for all of them
            the error says so.
    """
    t0 = time.perf_counter()
    kin, thickness, gaps = prepare(scene, options)
    rng = np.random.default_rng(options.seed)
    configs = kin.random_configs(options.configs, rng)
    ends = np.empty((len(configs), len(kin.segments), 2, 3))
    for i, c in enumerate(configs):
        ends[i] = kin.all_segment_ends(c)
    hits, counts = chord_hits(kin, scene.obstacles, ends)
    max_j = max_jacobians(kin, configs, ends, hits, len(scene.obstacles), options.chord_points)
    box = None
    per = []
    for oi, o in enumerate(scene.obstacles):
        gap, gap_to = gaps[o.name]
        rec = ObstacleDelta(o.name, thickness[o.name], gap, gap_to, hits=int(counts[oi]))
        if counts[oi] and max_j[oi] > 0:
            rec.max_jacobian = float(max_j[oi])
            rec.delta = rec.width / rec.max_jacobian
        else:
            if box is None:  # drawn only when needed: it takes draws from the same generator
                box = workspace_box(kin, np.asarray(scene.start, dtype=float), options, rng)
            rec.note = outside_note(o, *box) or (
                f"none of the {len(configs):,} random configurations puts a link segment through it; "
                f"it may be reachable only from a small set of configurations: raise DeltaOptions.configs")
        per.append(rec)
    return build_report(scene, "numerical", per, options.configs, t0, options, log_level)


def chord_hits(kin: ChainKinematics, obstacles: Sequence[Obstacle], ends: np.ndarray) -> tuple[dict[int, list[Chord]], np.ndarray]:
    """Which link segments cross which obstacles.

    Args:
        kin: The chain.
        obstacles: The scene's obstacles.
        ends: ``(configs, segments, 2, 3)`` world ends (m) of every segment per configuration.

    Returns:
        ``(hits, counts)``: configuration index -> its chords, and per obstacle the number
        of configurations with at least one segment through it.
    """
    n_configs, nseg = ends.shape[:2]
    usable = np.array([s.length > 0 for s in kin.segments])
    A = ends[:, :, 0].reshape(-1, 3)
    B = ends[:, :, 1].reshape(-1, 3)
    hits: dict[int, list[Chord]] = {}
    counts = np.zeros(len(obstacles), dtype=int)
    for oi, o in enumerate(obstacles):
        ta, tb, hit = chord_parameters(o, A, B)
        hit = hit.reshape(n_configs, nseg) & usable[None]
        counts[oi] = int(np.count_nonzero(hit.any(axis=1)))
        for ci, si in zip(*np.nonzero(hit)):
            flat = ci * nseg + si
            hits.setdefault(int(ci), []).append((oi, int(si), float(ta[flat]), float(tb[flat])))
    return hits, counts


def max_jacobians(kin: ChainKinematics, configs: np.ndarray, ends: np.ndarray, hits: dict[int, list[Chord]],
                  n_obstacles: int, chord_points: int) -> np.ndarray:
    """Per obstacle, the largest ``||J(q, x_r)||_2`` (m/rad) over ``chord_points`` points of every chord in it.

    Column ``k`` of ``J`` at body point ``x_r`` is ``v_k + w_k x (x_r - a)``, from the joint
    Jacobian of the segment's joint at its origin ``a``; 0 for an obstacle no chord crosses.
    """
    max_j = np.zeros(n_obstacles)
    ts = np.linspace(0.0, 1.0, chord_points)
    for ci, items in hits.items():
        kin.forward(configs[ci])
        v, w = kin.joint_frames()
        for oi, si, ta, tb in items:
            a, b = ends[ci, si]
            pts = a + (ta + (tb - ta) * ts)[:, None] * (b - a)
            r = pts - a
            cols = v[si].T[None] + np.cross(w[si].T[None], r[:, None, :])  # (P, n, 3): column k = v_k + w_k x r
            norm = float(np.max(np.linalg.norm(cols, ord=2, axis=(1, 2))))
            max_j[oi] = max(max_j[oi], norm)
    return max_j
