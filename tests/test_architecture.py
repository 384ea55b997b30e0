"""The package's folders are the pipeline's stages, and imports flow one way.

model -> cspace -> proof -> ladder and entry point -> planning -> CLI, with the
harness (``nopath.bench``) on the side: a module may import only from its own stage
or an earlier one, and no library module imports the harness or the CLI. The test
reads every import statement (function-level ones too) with :mod:`ast`.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "nopath"

#: Stage of each top-level module or subpackage, in pipeline order.
RANK = {
    "exceptions": 0, "verdict": 0, "version": 0, "cache": 0,
    "cspace": 1,
    "model": 2,
    "verify": 2.5,  # the independent verifier: scene loading and nothing later (see the test below)
    "proof": 3,
    "certify": 4,
    "levels": 5,  # the quotient ladder's levels: reduction, options, reports (nopath.quotient runs them)
    "quotient": 5,
    "prove": 6,
    "resolution": 7,
    "planning": 8,
    "plot": 9,
    "bench": 10,
    "cli": 11,
    "": 12,  # nopath/__init__.py: the public API
}


def _stage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _modules() -> list[tuple[str, Path]]:
    out = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC.parent).with_suffix("")
        name = ".".join(rel.parts)
        out.append((name[: -len(".__init__")] if name.endswith(".__init__") else name, path))
    return out


def _imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "nopath":
            found.add(node.module)
            if node.module == "nopath":  # from nopath import x: x may be a stage
                found.update(f"nopath.{a.name}" for a in node.names if a.name in RANK)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "nopath")
    return found


def test_every_module_belongs_to_a_stage():
    unknown = sorted({_stage(name) for name, _ in _modules()} - set(RANK))
    assert not unknown, f"modules outside the known stages: {unknown}; add the stage to RANK in pipeline order"


@pytest.mark.parametrize("name,path", _modules(), ids=[m for m, _ in _modules()])
def test_imports_flow_one_way(name: str, path: Path):
    own = RANK[_stage(name)]
    backwards = sorted(m for m in _imports(path) if RANK.get(_stage(m), 0) > own)
    assert not backwards, f"{name} (stage {_stage(name) or 'nopath'}) imports a later stage: {backwards}"


#: What the independent verifier (``nopath verify``) may import: scene loading, nothing that
#: writes the certificates it checks (certify, proof, cspace).
VERIFIER_MAY_IMPORT = {"exceptions", "verdict", "version", "model", "verify"}


def test_the_verifier_shares_only_scene_loading():
    found = {(name, m) for name, path in _modules() if _stage(name) == "verify" for m in _imports(path)}
    assert found, "no nopath.verify modules found"
    offenders = sorted((name, m) for name, m in found if _stage(m) not in VERIFIER_MAY_IMPORT)
    assert not offenders, f"nopath.verify imports beyond scene loading: {offenders}"


def test_only_the_cli_imports_the_verifier():
    offenders = sorted(name for name, path in _modules() if _stage(name) not in ("verify", "cli")
                       and any(_stage(m) == "verify" for m in _imports(path)))
    assert not offenders, f"modules that import nopath.verify: {offenders}"


def test_the_library_never_imports_the_harness():
    offenders = sorted(name for name, path in _modules()
                       if _stage(name) not in ("bench", "cli")
                       and any(_stage(m) == "bench" for m in _imports(path)))
    assert not offenders, f"library modules that import nopath.bench: {offenders}"
