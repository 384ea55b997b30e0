"""What ``nopath resolution`` renders (:mod:`nopath.cli.resolution`), from hand-made reports."""

from __future__ import annotations

import ast
import math
from pathlib import Path

from nopath.cli.resolution import format_report, markdown_table
from nopath.resolution import DeltaReport, ObstacleDelta

SRC = Path(__file__).resolve().parents[1] / "src" / "nopath" / "resolution"


class _Scene:
    def __init__(self, name: str):
        self.name = name


def _report(method: str) -> DeltaReport:
    a = ObstacleDelta("post", 0.2, 0.9, "rock", delta=math.radians(10), per_chain=(math.radians(10), None),
                      points=10, unreachable=3, hits=1234, max_jacobian=2.5)
    b = ObstacleDelta("wall", 0.3, note="out of reach: far away")
    return DeltaReport(method, math.radians(10), "post", (a, b), 200, 1.5, 0.9, (40, 40), 1600)


def test_text_block_of_algorithm4_with_the_papers_value():
    assert format_report("s2.yaml", _Scene("s2"), _report("algorithm4")).splitlines() == [
        "s2.yaml: delta* = 10.00 deg  (algorithm4, S = 200 points per face, 1.50 s)   [paper's S2: 41.79 deg]",
        "  obstacle         w (m)  gap (m) delta (deg)  detail",
        "  post *           0.200    0.900       10.00  chains [10.0, -] deg; unreachable 3/10, pierced 0",
        "  wall             0.300        -           -  chains [] deg; unreachable 0/0, pierced 0; out of reach: far away",
        "  grid at step <= 0.9 delta* = 9.00 deg: 40x40 = 1,600 cells, bitmap 1.60 kB",
    ]


def test_text_block_of_the_numerical_method_on_the_sphere():
    lines = format_report("sphere.yaml", _Scene("sphere_delta"), _report("numerical")).splitlines()
    assert lines[0] == "sphere.yaml: delta* = 10.00 deg  (numerical, 200 configurations, 1.50 s)   [paper: 6.97 deg in 170 s]"
    assert lines[2].endswith("1,234 configs cross it, max ||J|| 2.500 m/rad")
    assert lines[3].endswith("0 configs cross it; out of reach: far away")


def test_markdown_rows():
    table = markdown_table([("a.yaml", _Scene("sphere_delta"), [_report("algorithm4")]),
                            ("b.yaml", _Scene("mine"), [_report("numerical")])], "nopath resolution a.yaml b.yaml")
    lines = table.splitlines()
    assert lines[0].startswith("Machine: ") and lines[0].endswith("Command: `nopath resolution a.yaml b.yaml`")
    assert lines[-2:] == ["| sphere_delta | algorithm4 | 10.00 | post | 200 | 1.50 | 40x40 | 7.54 (in 15 s) |",
                          "| mine | numerical | 10.00 | post | 200 | 1.50 | 40x40 | - |"]


def test_the_library_never_prints_nor_sets_a_logger_level():
    """The CLI renders; :mod:`nopath.resolution` only logs, on its own loggers."""
    for path in sorted(SRC.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call):
                f = node.func
                name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
                assert name not in ("print", "setLevel", "disable"), f"{path.name}:{node.lineno} calls {name}()"
