"""The C-space bitmap's geometry: cells per joint, their centres, and wrap-around.

Cell ``k`` of joint ``i`` spans ``[lo_i + k h_i, lo_i + (k + 1) h_i]`` with
``h_i = (hi_i - lo_i) / N_i`` and stands for its centre configuration
``lo_i + (k + 1/2) h_i`` (paper, Section "Preliminaries"). Joints without limits
span ``[-pi, pi)`` and wrap around: cell ``N_i - 1`` touches cell ``0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nopath.exceptions import ConfigurationError, GridTooLargeError

__all__ = ["Grid", "available_memory_bytes"]

#: Bitmap cell states. UNKNOWN cells count as free for segmentation (Algorithm 1, line 1).
UNKNOWN = np.uint8(0)
FREE = np.uint8(1)
BLOCKED = np.uint8(2)


def available_memory_bytes() -> int:
    """Memory the process may still allocate (bytes), from ``/proc/meminfo`` where present."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 8 * 1024**3


@dataclass(frozen=True)
class Grid:
    """An ``N_1 x ... x N_n`` tiling of the active joints' box.

    Attributes:
        names: Active joint names, in kinematic order.
        lower: Lower bound of each joint (rad or m).
        upper: Upper bound of each joint (rad or m).
        cells: Number of cells ``N_i`` per joint.
        wraps: Whether joint ``i`` has no limits and wraps around (then ``[lo, hi) = [-pi, pi)``).
    """

    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    cells: tuple[int, ...]
    wraps: tuple[bool, ...]

    def __post_init__(self) -> None:
        n = len(self.names)
        for field in ("lower", "upper", "cells", "wraps"):
            if len(getattr(self, field)) != n:
                raise ValueError(f"Grid.{field} has {len(getattr(self, field))} entries, expected {n}")
        for i, (lo, hi, c, w) in enumerate(zip(self.lower, self.upper, self.cells, self.wraps)):
            if not hi > lo:
                raise ValueError(f"joint '{self.names[i]}': upper bound {hi} must exceed lower bound {lo}")
            if int(c) != c or c < 1:
                raise ValueError(f"joint '{self.names[i]}': cells must be a positive integer, got {c}")
            if w and c < 3:
                raise ValueError(
                    f"joint '{self.names[i]}' wraps around and needs at least 3 cells, got {c}"
                )

    # -- shape -------------------------------------------------------------------------------
    @property
    def ndim(self) -> int:
        return len(self.cells)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(int(c) for c in self.cells)

    @property
    def size(self) -> int:
        return int(math.prod(self.shape))

    @property
    def step(self) -> np.ndarray:
        """Cell width ``h_i`` per joint (rad or m)."""
        step: np.ndarray = (np.asarray(self.upper) - np.asarray(self.lower)) / np.asarray(self.cells)
        return step

    def memory_bytes(self, bytes_per_cell: float = 1.0) -> int:
        """Bytes the bitmap takes at ``bytes_per_cell`` (1 for the state array)."""
        return int(math.ceil(self.size * bytes_per_cell))

    def check_fits(self, bytes_per_cell: float, *, what: str = "C-space bitmap") -> None:
        """Refuse (raise :class:`GridTooLargeError`) a grid whose working set would not fit.

        Args:
            bytes_per_cell: Working memory per cell of the planned computation (bytes).
            what: What is being allocated, for the message.
        """
        need = self.memory_bytes(bytes_per_cell)
        have = available_memory_bytes()
        if need > 0.8 * have:
            dims = "x".join(str(c) for c in self.cells)
            raise GridTooLargeError(
                f"{what} of {dims} = {self.size:,} cells needs about {need / 1e9:.2f} GB, "
                f"but only {have / 1e9:.2f} GB is available; use fewer cells per joint "
                f"(--resolution) or fewer active joints"
            )

    # -- conversions -------------------------------------------------------------------------
    def centres(self, index: np.ndarray) -> np.ndarray:
        """Centre configurations (rad / m) of cells given as an ``(m, n)`` integer array."""
        centres: np.ndarray = np.asarray(self.lower) + (np.asarray(index) + 0.5) * self.step
        return centres

    def centre_axes(self) -> list[np.ndarray]:
        """The centre values of every cell along each joint."""
        return [lo + (np.arange(c) + 0.5) * h for lo, c, h in zip(self.lower, self.cells, self.step)]

    def unravel(self, flat: np.ndarray) -> np.ndarray:
        """``(m,)`` flat cell indices to an ``(m, n)`` array of multi-indices."""
        return np.stack(np.unravel_index(np.asarray(flat, dtype=np.int64), self.shape), axis=-1)

    def ravel(self, index: np.ndarray) -> np.ndarray:
        """``(m, n)`` multi-indices to ``(m,)`` flat indices."""
        index = np.asarray(index, dtype=np.int64)
        flat: np.ndarray = np.ravel_multi_index(tuple(index.T), self.shape)
        return flat

    def cell_of(self, q: np.ndarray, *, label: str = "configuration") -> tuple[int, ...]:
        """The cell that contains configuration ``q`` (rad / m, active-joint order).

        Wrapping joints accept any angle (it is reduced to ``[-pi, pi)``); the others must
        lie within ``[lower, upper]``.

        Raises:
            ConfigurationError: ``q`` has the wrong length or lies outside a joint's limits.
        """
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape[0] != self.ndim:
            raise ConfigurationError(
                f"{label} has {q.shape[0]} values, expected {self.ndim} (one per active joint: "
                f"{', '.join(self.names)})", which=label
            )
        out = []
        for i, (v, lo, hi, c, w) in enumerate(zip(q, self.lower, self.upper, self.cells, self.wraps)):
            if not np.isfinite(v):
                raise ConfigurationError(f"{label}[{i}] ('{self.names[i]}') is {v}, not a finite number",
                                         which=label, joint=self.names[i], value=float(v))
            if w:
                v = (v - lo) % (hi - lo) + lo
            elif v < lo - 1e-12 or v > hi + 1e-12:
                raise ConfigurationError(
                    f"{label}[{i}] ('{self.names[i]}') = {v:.6g} lies outside the joint's limits "
                    f"[{lo:.6g}, {hi:.6g}]", which=label, joint=self.names[i], value=float(v), limits=(lo, hi)
                )
            k = int(math.floor((v - lo) / (hi - lo) * c))
            out.append(min(max(k, 0), c - 1))
        return tuple(out)

    def densify(self, configs: np.ndarray) -> np.ndarray:
        """Points along a path of configurations, every half cell at most.

        Wrapping joints take the short way round. A path is collision-free "at the
        grid's resolution" when every one of these points is.
        """
        configs = np.atleast_2d(np.asarray(configs, dtype=float))
        wraps = np.asarray(self.wraps)
        half = 0.5 * self.step
        out = [configs[:1]]
        for a, b in zip(configs[:-1], configs[1:]):
            delta = b - a
            delta = np.where(wraps, (delta + np.pi) % (2 * np.pi) - np.pi, delta)
            steps = max(1, int(np.ceil(np.max(np.abs(delta) / half))))
            pts = a + np.linspace(0.0, 1.0, steps + 1)[1:, None] * delta
            out.append(np.where(wraps, (pts + np.pi) % (2 * np.pi) - np.pi, pts))
        return np.vstack(out)

    def neighbour_offsets(self) -> np.ndarray:
        """All ``3^n - 1`` offsets of the full neighbourhood, as an ``(3^n - 1, n)`` array (cells;
        :func:`nopath.cspace.kernels.neighbour_offsets`)."""
        from nopath.cspace.kernels import neighbour_offsets  # numba: not for a process that only plans

        return neighbour_offsets(self.ndim)

    def shift(self, index: np.ndarray, offset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Add ``offset`` to ``(m, n)`` multi-indices with wrap-around.

        Returns:
            ``(shifted, valid)``: the shifted indices and a mask of those inside the grid.
        """
        shape = np.asarray(self.shape)
        out = np.asarray(index) + offset
        wraps = np.asarray(self.wraps)
        out = np.where(wraps, np.mod(out, shape), out)
        valid = np.all((out >= 0) & (out < shape), axis=-1)
        return out, valid
