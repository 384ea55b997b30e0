"""Static types: mypy, strict, on the files listed under ``[tool.mypy] files`` in pyproject.toml."""

import importlib.util
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_strict_reports_no_errors():
    assert importlib.util.find_spec("mypy") is not None, "mypy is not installed: pip install -e '.[test]'"
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml")],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )
    report = proc.stdout + proc.stderr
    print(report)
    assert proc.returncode == 0, f"mypy found errors:\n{report}"
    assert "Success: no issues found" in proc.stdout
