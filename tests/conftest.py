import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
# keep the delta* cache of `nopath check` (nopath.resolution.check) out of the user's home
os.environ.setdefault("NOPATH_CACHE_DIR", tempfile.mkdtemp(prefix="nopath-test-cache-"))

import pytest  # noqa: E402


@pytest.fixture(scope="module")
def forkserver():
    """The detector's fork server, started once per module that races or runs workers."""
    from nopath.planning.worker import warm_up

    warm_up()


class TinyBench:
    """One ``nopath bench --tiny --out DIR`` run: its folder and each suite's result, by name."""

    def __init__(self, out: Path) -> None:
        import contextlib
        import io

        from nopath.bench.suites import SUITES
        from nopath.cli import main

        self.out = out
        self.results: dict = {}

        def recording(name, suite):
            def run(plan, folder):
                self.results[name] = suite(plan, folder)
                return self.results[name]
            return run

        err = io.StringIO()
        with pytest.MonkeyPatch.context() as mp, contextlib.redirect_stdout(io.StringIO()), \
                contextlib.redirect_stderr(err):
            for name, suite in list(SUITES.items()):
                mp.setitem(SUITES, name, recording(name, suite))
            self.code = main(["bench", "--tiny", "--out", str(out)])
        self.stderr = err.getvalue()


@pytest.fixture(scope="session")
def tiny_bench(tmp_path_factory) -> TinyBench:
    """Every bench suite in tiny mode, run once per session (tests/test_bench.py checks the
    files it writes; tests/test_bench_soak.py reads the soak suite's result from it)."""
    return TinyBench(tmp_path_factory.mktemp("bench"))


#: A test that runs longer than this (s) is hung: its threads' tracebacks are printed and the
#: run ends, so that CI fails in minutes with a diagnosis instead of at its own time limit.
HUNG_TEST_S = 600


@pytest.fixture(autouse=True)
def _hang_watchdog():
    import faulthandler

    faulthandler.dump_traceback_later(HUNG_TEST_S, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()
