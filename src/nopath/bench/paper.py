"""The paper's published numbers, transcribed from ``shared/paper/*.tex`` (its tables by label).

The numbers themselves live in ``paper.yaml`` beside this module (data, not code);
this module reads them once into the typed structures the suites use. Every time is
in seconds, measured by the paper on "a Lenovo ThinkPad laptop equipped with an Intel
Core i7-10510U CPU @ 1.80GHz x 8 with 16GB RAM under Ubuntu 18.04 LTS", in MATLAB.
Values are ``(mean, std)`` over 30 trials unless said otherwise.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "PAPER_ASTAR",
    "PAPER_MACHINE",
    "PAPER_PARALLEL_SPEEDUP",
    "PAPER_TABLE1",
    "PAPER_TABLE1_STATS",
    "PAPER_TABLE2",
    "PAPER_TABLE3",
    "PAPER_TABLE4",
    "PAPER_TABLE5",
    "SWEEP_D",
    "SWEEP_NS",
]

MeanStd = tuple[float, float]

_DATA: dict[str, Any] = yaml.safe_load((Path(__file__).with_name("paper.yaml")).read_text(encoding="utf-8"))

PAPER_MACHINE = "Intel Core i7-10510U @ 1.80 GHz (4 cores), 16 GB, MATLAB"


def _pair(v: list[float]) -> MeanStd:
    return (float(v[0]), float(v[1]))


#: Table ``tab:statistics``: scene -> [(cells per joint, ns, (iterations mean, std),
#: (segmentation mean, std), (total mean, std))], one entry per resolution row.
#: S1's printed middle and last y counts (36, 39) do not match its caption's 0.75 and
#: 0.5 unit steps; they are transcribed as printed (see ``bench.OUR_S1_GRIDS``).
PAPER_TABLE1_STATS: dict[str, list[tuple[tuple[int, ...], int, MeanStd, MeanStd, MeanStd]]] = {
    scene: [(tuple(r["cells"]), int(r["ns"]), _pair(r["iterations"]), _pair(r["segmentation_s"]),
             _pair(r["total_s"])) for r in rows]
    for scene, rows in _DATA["table1_stats"].items()
}

#: Table ``tab:statistics`` as means only: scene -> [(cells, iterations, segmentation s, total s)].
PAPER_TABLE1: dict[str, list[tuple[tuple[int, ...], float, float, float]]] = {
    scene: [(cells, it[0], seg[0], tot[0]) for cells, _ns, it, seg, tot in rows]
    for scene, rows in PAPER_TABLE1_STATS.items()
}

#: The d values of Table ``tab:d_vary`` (ns = 100) and the ns values of Table ``tab:ns_vary`` (d = 5).
SWEEP_D: tuple[int, ...] = tuple(_DATA["sweep_d"])
SWEEP_NS: tuple[int, ...] = tuple(_DATA["sweep_ns"])


def _sweep(table: dict[str, dict[int, list[list[float]]]], values: tuple[int, ...]
           ) -> dict[str, dict[int, dict[int, MeanStd]]]:
    """scene -> cells per joint -> swept value -> (mean, std)."""
    return {scene: {int(cells): dict(zip(values, map(_pair, row))) for cells, row in rows.items()}
            for scene, rows in table.items()}


#: Table ``tab:d_vary``: scene -> cells per joint -> d -> (mean, std) total time.
#: The paper prints S4, 48^4, d = 3 as "58.86.34"; it is read as 58.86.
PAPER_TABLE2: dict[str, dict[int, dict[int, MeanStd]]] = _sweep(_DATA["table2"], SWEEP_D)

#: Table ``tab:ns_vary``: scene -> cells per joint -> ns -> (mean, std) total time.
PAPER_TABLE3: dict[str, dict[int, dict[int, MeanStd]]] = _sweep(_DATA["table3"], SWEEP_NS)

#: Table ``tab:statistics2`` (ns = 100, d = 5, proven in the 3-D C-space of joints 1-3):
#: scene -> cells per joint -> (mean, std) total time.
PAPER_TABLE4: dict[str, dict[int, MeanStd]] = {
    scene: {int(cells): _pair(v) for cells, v in rows.items()} for scene, rows in _DATA["table4"].items()
}

#: Table ``tab:feasible``: feasible variant -> average RRT-Connect planning time (s).
#: The paper gives no feasible numbers for S7 and S8.
PAPER_TABLE5: dict[str, float] = {k: float(v) for k, v in _DATA["table5"].items()}

#: Section "Advantages of Segmentation over Search-Based Methods" (Fig. ``fig:astar``):
#: scene -> ((proposed low, high), (A* low, high)) total time ranges over its resolutions.
PAPER_ASTAR: dict[str, tuple[MeanStd, MeanStd]] = {
    scene: (_pair(v["proposed"]), _pair(v["astar"])) for scene, v in _DATA["astar"].items()
}

#: Section "Runtime Reduction" (Fig. ``fig:np``): S3 and S4 with Algorithm 2 parallelised on
#: four cores ran "about 2.4 times" faster.
PAPER_PARALLEL_SPEEDUP = 2.4
