"""The benchmark harness (``nopath bench``) and its baselines. The library never imports it."""

from nopath.bench.harness import add_arguments, run

__all__ = ["add_arguments", "run"]
