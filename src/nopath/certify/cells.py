"""Certified cell classes: free everywhere, blocked everywhere, or mixed (issue 12, item 1).

For a cell with centre ``c`` and widths ``h``, each pair's geometries move relative to
each other by at most ``M = M(h / 2)`` (m) anywhere in the cell
(:meth:`~nopath.certify.distance.PairDistances.cell_motion`). Then:

* **certified free** — every pair's clearance at ``c`` exceeds its ``M``: no
  configuration of the cell collides;
* **certified blocked** — some pair reaches deeper than its ``M`` into the other
  (:meth:`~nopath.certify.distance.PairDistances.depth`): every configuration of the
  cell collides;
* **mixed** — anything else; a proof must treat it as passable.

With ``clearance`` (m, the clearance verdict of item 5), a cell is also counted as
blocked when some pair's distance (an upper bound of it:
:meth:`~nopath.certify.distance.PairDistances.clearance_upper`) plus its ``M`` stays
below ``clearance``, or a ball reaches deeper than ``M - clearance``: no configuration
of the cell keeps that clearance from every obstacle.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from nopath.certify.distance import PairDistances

__all__ = ["CERT_BLOCKED", "CERT_FREE", "MIXED", "classify"]

#: Cell classes returned by :func:`classify`.
MIXED, CERT_FREE, CERT_BLOCKED = np.uint8(0), np.uint8(1), np.uint8(2)


def classify(distances: PairDistances, centres: npt.ArrayLike, widths: npt.ArrayLike, *,
             clearance: float = 0.0) -> npt.NDArray[np.uint8]:
    """Class of each cell: :data:`CERT_FREE`, :data:`CERT_BLOCKED` or :data:`MIXED`.

    Args:
        distances: The pairs to measure.
        centres: ``(m, n)`` cell centres (rad / m).
        widths: ``(n,)`` cell widths shared by every cell, or ``(m, n)`` one row per cell (rad / m).
        clearance: Required clearance (m); 0 for collision itself. With a positive one,
            "free" means "keeps this clearance from everything" and "blocked" means
            "cannot keep it".
    """
    centres = np.atleast_2d(np.asarray(centres, dtype=float))
    widths = np.asarray(widths, dtype=float)
    motion = distances.motion(0.5 * np.broadcast_to(widths, centres.shape))
    clear = distances.clearance(centres)
    out = np.full(len(centres), MIXED, dtype=np.uint8)
    free = np.all(clear - clearance > motion, axis=1)
    out[free] = CERT_FREE
    rest = np.flatnonzero(~free)
    if rest.size:
        # a ball that deep stays closer than the clearance to the other solid all over the cell
        blocked = np.any(distances.depth(centres[rest]) + clearance > motion[rest], axis=1)
        if clearance > 0:
            upper = distances.clearance_upper(centres[rest])
            blocked |= np.any(upper + motion[rest] < clearance, axis=1)
        out[rest[blocked]] = CERT_BLOCKED
    return out
