"""``python -m nopath.cli``."""

from nopath.cli import console

console()
