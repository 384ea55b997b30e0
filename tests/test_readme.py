"""Every table the README quotes is the file a command wrote, word for word.

A README block between ``<!-- include: PATH -->`` and ``<!-- end include -->`` must equal
the file at PATH (relative to the repository root). After rerunning the command that
writes the file, refresh the README with ``python tests/test_readme.py --update``.
"""

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- include: (?P<path>[^ ]+) -->\n)(?P<body>.*?)(<!-- end include -->)", re.S)


def _blocks(text):
    return list(BLOCK.finditer(text))


def test_readme_quotes_the_result_files():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = _blocks(text)
    assert blocks, "the README quotes no result file"
    for m in blocks:
        path = ROOT / m["path"]
        assert path.is_file(), f"README quotes {m['path']}, which does not exist"
        assert m["body"] == path.read_text(encoding="utf-8"), (
            f"README's copy of {m['path']} is stale: run `python tests/test_readme.py --update`")


def update() -> None:
    readme = ROOT / "README.md"
    text = readme.read_text(encoding="utf-8")
    text = BLOCK.sub(lambda m: m[1] + (ROOT / m["path"]).read_text(encoding="utf-8") + m[4], text)
    readme.write_text(text, encoding="utf-8")


if __name__ == "__main__" and "--update" in sys.argv:
    update()
