"""The verifier's search: do the claimed cells, of any sizes, separate the start from the goal?

A claimed cell ``(d, i)`` is a box of the level's grid refined ``2^d`` times along every
joint (``d = 0``: a grid cell). The claims define a partition of the grid: every grid
cell that holds a deeper claim is halved along each joint, again and again, until each
claim is a part of its own. Two parts touch when their closed boxes overlap on every
axis (wrap-around included), whatever their sizes. :func:`joined` is a breadth-first
search from the start's part through every unclaimed part; parts that are whole grid
cells are searched in bulk, one dilation at a time, the others one by one.

Written for the verifier alone: nothing here comes from :mod:`nopath.certify`.
"""

from __future__ import annotations

import itertools
import math
from typing import Iterable

import numpy as np

__all__ = ["Part", "joined"]

#: ``(depth, index on that depth's grid)``.
Part = tuple[int, tuple[int, ...]]


def _grow(mask: np.ndarray, wraps: list[bool]) -> np.ndarray:
    """``mask`` and its 3^k neighbours (wrapping where ``wraps``)."""
    for axis, wrap in enumerate(wraps):
        step = mask.copy()
        if wrap:
            step |= np.roll(mask, 1, axis) | np.roll(mask, -1, axis)
        else:
            s, m = np.moveaxis(step, axis, 0), np.moveaxis(mask, axis, 0)
            s[1:] |= m[:-1]
            s[:-1] |= m[1:]
        mask = step
    return mask


def joined(shape: tuple[int, ...], wraps: list[bool], claims: Iterable[Part], start: np.ndarray,
           goal: np.ndarray) -> str | None:
    """Why the unclaimed parts join ``start`` to ``goal`` (positions in grid-cell units,
    ``(q - lower) / step``), or ``None`` when the claims separate them."""
    claimed = set(claims)
    top = max((d for d, _ in claimed), default=0)
    split = {(e, tuple(i >> (d - e) for i in idx)) for d, idx in claimed for e in range(d)}
    if split & claimed:
        return f"claimed cell {sorted(split & claimed)[0]} holds other claimed cells"
    period = [n << top if w else 0 for n, w in zip(shape, wraps)]

    def box(p: Part) -> list[tuple[int, int]]:
        s = top - p[0]
        return [(i << s, (i + 1) << s) for i in p[1]]

    def touch(a: list[tuple[int, int]], b: list[tuple[int, int]]) -> bool:
        return all(any(lo1 <= hi2 + t and lo2 + t <= hi1 for t in ((0, p, -p) if p else (0,)))
                   for (lo1, hi1), (lo2, hi2), p in zip(a, b, period))

    def parts(cell: tuple[int, ...], near: list[tuple[int, int]]) -> list[Part]:
        """The parts inside grid cell ``cell`` whose boxes touch ``near``."""
        out, todo = [], [(0, cell)]
        while todo:
            p = todo.pop()
            if not touch(box(p), near):
                continue
            if p not in split:
                out.append(p)
                continue
            todo += [(p[0] + 1, tuple(2 * i + b for i, b in zip(p[1], bits)))
                     for bits in itertools.product((0, 1), repeat=len(shape))]
        return out

    def around(cell: tuple[int, ...]) -> set[tuple[int, ...]]:
        """Grid cell ``cell`` and its 3^k neighbours that exist."""
        out = set()
        for o in itertools.product((-1, 0, 1), repeat=len(shape)):
            c = [x + dx for x, dx in zip(cell, o)]
            c = [x % n if w else x for x, n, w in zip(c, shape, wraps)]
            if all(0 <= x < n for x, n in zip(c, shape)):
                out.add(tuple(c))
        return out

    def part_at(u: np.ndarray) -> Part:
        d = 0
        while True:
            idx = tuple(min(int(math.floor(x * 2 ** d)), (n << d) - 1) for x, n in zip(u, shape))
            if (d, idx) not in split:
                return d, idx
            d += 1

    s, g = part_at(np.asarray(start, dtype=float)), part_at(np.asarray(goal, dtype=float))
    for name, p in (("start", s), ("goal", g)):
        if p in claimed:
            return f"the {name} lies in claimed cell {p}"
    whole = np.ones(shape, dtype=bool)  # grid cells that are parts and not claimed
    for d, idx in claimed | split:
        if d == 0:
            whole[idx] = False
    cut = np.zeros(shape, dtype=bool)
    for d, idx in split:
        if d == 0:
            cut[idx] = True
    reached_cells = np.zeros(shape, dtype=bool)
    reached: set[Part] = set()
    queue: list[Part] = []
    new = np.zeros(shape, dtype=bool)

    def reach(p: Part) -> None:
        if p in claimed or p in reached or p[0] == 0 and reached_cells[p[1]]:
            return
        if p[0] == 0 and whole[p[1]]:
            new[p[1]] = reached_cells[p[1]] = True
        else:
            reached.add(p)
            queue.append(p)

    def at_goal() -> bool:
        return bool(reached_cells[g[1]]) if g[0] == 0 else g in reached

    reach(s)
    while (new.any() or queue) and not at_goal():
        if new.any():
            batch, front = new.copy(), new.copy()
            new[:] = False
            while front.any():  # whole grid cells, in bulk
                front = _grow(front, wraps) & whole & ~reached_cells
                reached_cells |= front
                batch |= front
            for cell in map(tuple, np.argwhere(_grow(batch, wraps) & cut).tolist()):
                for nb in around(cell):  # the parts of a halved cell that touch the cells just reached
                    if batch[nb]:
                        for p in parts(cell, box((0, nb))):
                            reach(p)
            continue
        p = queue.pop()
        near = box(p)
        for cell in around(tuple(i >> p[0] for i in p[1])):
            for q in parts(cell, near):
                reach(q)
    return "the unclaimed cells join the start's cell to the goal's" if at_goal() else None
