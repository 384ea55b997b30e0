"""The paper's numbers in ``nopath.bench.paper`` are those of the paper's LaTeX tables.

Each test parses one ``tabular`` of the paper's ``.tex`` (found by its ``\\label``) and
compares every number with the transcription, so a mistyped number fails here. The
paper's source is looked for in ``$NOPATH_PAPER_DIR`` and in a ``shared/paper`` folder
beside or above the checkout; without it the tests are skipped.
"""

import os
import re
from pathlib import Path

import pytest

from nopath.bench.paper import PAPER_TABLE1_STATS, PAPER_TABLE2, PAPER_TABLE3, PAPER_TABLE4, PAPER_TABLE5, SWEEP_D, \
    SWEEP_NS

ROOT = Path(__file__).resolve().parents[1]

#: A mean and standard deviation; the paper prints S4, 48^4, d = 3 as "58.86.34", read as 58.86.
PM = re.compile(r"(\d+\.\d+)(?:\.\d+)?\$\\pm\$(\d+\.\d+)")
#: A scenario name: "$S_3$" or "$\textbf{S}_{\textbf{3}}$".
SCENE = re.compile(r"S\}?_\{?(?:\\textbf\{)?(\d)")


def _paper_tex() -> str:
    candidates = [Path(os.environ["NOPATH_PAPER_DIR"])] if os.environ.get("NOPATH_PAPER_DIR") else []
    candidates += [base / "shared" / "paper" for base in (ROOT, *ROOT.parents)]
    for folder in candidates:
        texs = sorted(folder.glob("*.tex")) if folder.is_dir() else []
        if texs:
            return "\n".join(p.read_text(encoding="utf-8") for p in texs)
    pytest.skip("the paper's .tex is not here (set NOPATH_PAPER_DIR)")


@pytest.fixture(scope="module")
def tex() -> str:
    return _paper_tex()


def _rows(tex: str, label: str) -> list[list[str]]:
    """The cells of every row of the ``tabular`` in the table labelled ``label``."""
    end = tex.index(f"\\label{{{label}}}")
    start = tex.rindex("\\begin{table}", 0, end)
    body = tex[start:end]
    body = body[body.index("\\begin{tabular}"):body.index("\\end{tabular}")]
    body = "\n".join(line.split("%")[0] for line in body.splitlines())
    body = re.sub(r"\\begin\{tabular\}\{[^}]*\}|\\hline|\\cline\{[^}]*\}|\\rule\{[^}]*\}\{[^}]*\}", "", body)
    rows = [[c.strip() for c in chunk.split("&")] for chunk in body.split("\\\\")]
    return [r for r in rows if any(r)]


def _size(cell: str) -> tuple[int, ...]:
    """``36$\\times$20$\\times$36`` -> ``(36, 20, 36)``."""
    return tuple(int(v) for v in re.findall(r"\d+", cell))


def _pms(cells: list[str]) -> list[tuple[float, float]]:
    return [(float(m[1]), float(m[2])) for m in (PM.search(c) for c in cells) if m]


def _unwrap(cell: str) -> str:
    """The text of a ``\\multirow{n}{*}{text}`` cell (or the cell itself)."""
    m = re.match(r"\\multirow\{\d+\}\{\*\}\{(.*)\}$", cell)
    return m[1] if m else cell


def test_table1_statistics(tex):
    parsed: dict[str, list] = {}
    scene, ns = None, None
    for cells in _rows(tex, "tab:statistics"):
        if "times" not in cells[2]:
            continue  # the header
        first = _unwrap(cells[0])
        scene = f"s{SCENE.search(first)[1]}" if first else scene
        ns = int(_unwrap(cells[3])) if cells[3] else ns
        it, seg, tot = _pms(cells[5:])
        parsed.setdefault(scene, []).append((_size(cells[2]), ns, it, seg, tot))
    assert parsed == PAPER_TABLE1_STATS


@pytest.mark.parametrize("label, values, table", [("tab:d_vary", SWEEP_D, PAPER_TABLE2),
                                                  ("tab:ns_vary", SWEEP_NS, PAPER_TABLE3)])
def test_sweep_tables(tex, label, values, table):
    parsed: dict[str, dict] = {}
    scene = None
    for cells in _rows(tex, label):
        if "multicolumn" in "".join(cells):
            scene = f"s{SCENE.search(cells[1])[1]}"
        elif not cells[0]:  # the row of parameter values: $d=0$ & $d=3$ ...
            assert tuple(int(re.search(r"=(\d+)", c)[1]) for c in cells[1:]) == values
        else:
            parsed.setdefault(scene, {})[_size(cells[0])[0]] = dict(zip(values, _pms(cells[1:]), strict=True))
    assert parsed == table


def test_table4_ladder(tex):
    parsed: dict[str, dict] = {}
    scene = None
    for cells in _rows(tex, "tab:statistics2"):
        if "times" not in cells[2]:
            continue
        first = _unwrap(cells[0])
        scene = f"s{SCENE.search(first)[1]}" if first else scene
        (pm,) = _pms(cells[5:])
        parsed.setdefault(scene, {})[_size(cells[2])[0]] = pm
    assert parsed == PAPER_TABLE4


def test_table5_feasible(tex):
    parsed = {f"s{SCENE.search(cells[0])[1]}_feasible": float(cells[1])
              for cells in _rows(tex, "tab:feasible") if SCENE.search(cells[0])}
    assert parsed == PAPER_TABLE5


def test_the_parser_sees_a_wrong_number(tex):
    """The comparison is not vacuous: one number changed in the .tex is noticed."""
    wrong = tex.replace("224.46$\\pm$5.13", "224.47$\\pm$5.13")
    assert wrong != tex
    with pytest.raises(AssertionError):
        test_table1_statistics(wrong)
