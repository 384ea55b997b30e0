"""Rendering of ``nopath bench``: statistics over trial dicts, number formats, markdown
tables and matplotlib figures. Nothing here runs a trial.

A *run* is one trial dict (see :mod:`nopath.bench.tasks`); a statistic over runs skips
those without the key (a failed row, say).
"""

from __future__ import annotations

import math
import statistics
from typing import TYPE_CHECKING, Any, Sequence

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["count", "dims", "figure", "fmt", "largest", "mean_std", "median", "median_time", "met", "ratio",
           "table", "undecided", "values", "verdicts"]


def values(runs: list[dict], key: str) -> list[float]:
    """``key`` of every run that has it (not ``None``), as floats."""
    return [float(r[key]) for r in runs if r.get(key) is not None]


def fmt(x: float | None, digits: int = 3) -> str:
    """A number for a table: ``-`` for none, 2 significant digits below 0.01, thousands
    separators from 100, one decimal from 10, else ``digits`` decimals."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if x == 0:
        return "0"
    if abs(x) < 0.01:
        return f"{x:.2g}"
    if abs(x) >= 100:
        return f"{x:,.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.{digits}f}"


def median(vals: Sequence[float]) -> float | None:
    """The median, or ``None`` of nothing."""
    return statistics.median(vals) if vals else None


def count(runs: list[dict], key: str) -> str:
    """Median of a count over the runs, with thousands separators."""
    med = median(values(runs, key))
    return "-" if med is None else f"{med:,.0f}"


def largest(runs: list[dict], key: str) -> str:
    """The largest ``key`` over the runs, one decimal (peak memory, say)."""
    vals = values(runs, key)
    return fmt(max(vals), 1) if vals else "-"


def mean_std(vals: list[float], digits: int = 3) -> str:
    """``mean ± std`` (std 0 for one value), or ``-`` of nothing."""
    if not vals:
        return "-"
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
    return f"{fmt(statistics.fmean(vals), digits)} ± {fmt(sd, digits)}"


def undecided(runs: list[dict]) -> int:
    """How many runs ended without ``infeasible`` or ``feasible``."""
    return sum(r.get("verdict") not in ("infeasible", "feasible") for r in runs)


def median_time(runs: list[dict], key: str = "time_s") -> str:
    """Median time; marked ``>=`` when some run ran out of time (its time is a lower bound)."""
    med = median(values(runs, key))
    return ("≥ " if undecided(runs) else "") + fmt(med)


def ratio(num: float | None, den: float | None, lower_bound: bool = False) -> str:
    """``num / den`` as ``12.3x`` (``≥`` first for a lower bound), or ``-``."""
    if num is None or den is None or den <= 0:
        return "-"
    return ("≥ " if lower_bound else "") + f"{num / den:,.1f}x"


def verdicts(runs: list[dict], key: str = "verdict") -> str:
    """How often each value of ``key`` occurs: ``infeasible 3, unknown 1``."""
    counts: dict[str, int] = {}
    for r in runs:
        counts[str(r.get(key))] = counts.get(str(r.get(key)), 0) + 1
    return ", ".join(f"{v} {n}" for v, n in sorted(counts.items()))


def met(ok: bool | None) -> str:
    """A target's ``met`` cell: ``yes``, ``no``, or ``-`` when it does not apply."""
    return "-" if ok is None else ("yes" if ok else "no")


def table(head: list[str], rows: list[list[Any]]) -> str:
    """A markdown table."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def dims(shape: Sequence[int]) -> str:
    """A grid's shape as ``36x36x36``."""
    return "x".join(map(str, shape))


def figure(ncols: int = 1, width: float = 6.4, height: float = 4.2) -> tuple[Figure, list[Axes]]:
    """A matplotlib figure (no pyplot, no display) with ``ncols`` axes side by side: ``(fig, axes)``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height), dpi=100, layout="constrained")
    axes = [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]
    return fig, axes
