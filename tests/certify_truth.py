"""Closed-form ground truth for the certified-verdict tests: planar chains of capsules among disks.

Independent of nopath's geometry code: a capsule link is the segment between two
joint points (numpy forward kinematics) swollen by its radius, a disk obstacle a
vertical cylinder through the whole plane of the links, so the clearance of a link
to a disk is the 2-D segment-to-point distance less both radii, and of two links the
segment-to-segment distance less both radii.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nopath.model.obstacles import Obstacle
from nopath.model.robot_models import LinkSpec, planar_chain


@dataclass(frozen=True)
class CapsuleWorld:
    lengths: tuple[float, ...]
    radii: tuple[float, ...]
    disks: tuple[tuple[float, float, float], ...]  # (x, y, radius), m
    bounds: dict | None = None  # joint name -> (lower, upper), rad
    self_collision: bool = False

    def robot(self):
        links = [LinkSpec(L, 2 * r, "capsule") for L, r in zip(self.lengths, self.radii)]
        return planar_chain(links, bounds=self.bounds, self_collision=self.self_collision)

    def obstacles(self):
        return tuple(Obstacle(f"disk{i}", "cylinder", position=(x, y, 0.0), radius=r, length=1.0)
                     for i, (x, y, r) in enumerate(self.disks))

    def joints(self, q: np.ndarray) -> np.ndarray:
        """``(m, links + 1, 2)`` joint points (m) of ``(m, links)`` configurations (rad)."""
        q = np.atleast_2d(q)
        theta = np.cumsum(q, axis=1)
        steps = np.stack([np.cos(theta), np.sin(theta)], axis=2) * np.asarray(self.lengths)[None, :, None]
        return np.concatenate([np.zeros((len(q), 1, 2)), np.cumsum(steps, axis=1)], axis=1)

    def clearance(self, q: np.ndarray) -> np.ndarray:
        """``(m,)`` smallest clearance (m) over every link/disk pair and (with self-collision)
        every non-adjacent link pair; negative means overlap."""
        p = self.joints(q)
        out = np.full(len(p), np.inf)
        for i, r in enumerate(self.radii):
            a, b = p[:, i], p[:, i + 1]
            for x, y, rho in self.disks:
                out = np.minimum(out, _point_segment(np.array([x, y]), a, b) - r - rho)
        if self.self_collision:
            n = len(self.radii)
            for i in range(n):
                for j in range(i + 2, n):
                    d = _segment_segment(p[:, i], p[:, i + 1], p[:, j], p[:, j + 1])
                    out = np.minimum(out, d - self.radii[i] - self.radii[j])
        return out


def _point_segment(c, a, b):
    """Distance (m) from point(s) ``c`` to the segments ``a -> b`` (rows)."""
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", c - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
    return np.linalg.norm(a + t[:, None] * ab - c, axis=1)


def _segment_segment(a, b, c, d):
    """2-D segment distance: zero when they cross, else the least endpoint-to-segment distance."""
    def cross(u, v):
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    d1, d2 = cross(b - a, c - a), cross(b - a, d - a)
    d3, d4 = cross(d - c, a - c), cross(d - c, b - c)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    best = np.minimum.reduce([_point_segment(a, c, d), _point_segment(b, c, d),
                              _point_segment(c, a, b), _point_segment(d, a, b)])
    return np.where(crossing, 0.0, best)


def random_world(rng: np.random.Generator, links: int, *, limits: bool, self_collision: bool = False,
                 disks: int = 3) -> CapsuleWorld:
    lengths = tuple(float(x) for x in rng.uniform(0.4, 1.0, links))
    radii = tuple(float(x) for x in rng.uniform(0.03, 0.1, links))
    reach = sum(lengths)
    placed = []
    while len(placed) < disks:
        r = float(rng.uniform(0.05, 0.25))
        ang, dist = rng.uniform(-math.pi, math.pi), rng.uniform(0.35, reach * 1.05)
        placed.append((float(dist * math.cos(ang)), float(dist * math.sin(ang)), r))
    bounds = None
    if limits:
        bounds = {f"joint{i + 1}": (float(-rng.uniform(1.5, 3.0)), float(rng.uniform(1.5, 3.0))) for i in range(links)}
    return CapsuleWorld(lengths, radii, tuple(placed), bounds, self_collision)
