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


#: A test that runs longer than this (s) is hung: its threads' tracebacks are printed and the
#: run ends, so that CI fails in minutes with a diagnosis instead of at its own time limit.
HUNG_TEST_S = 600


@pytest.fixture(autouse=True)
def _hang_watchdog():
    import faulthandler

    faulthandler.dump_traceback_later(HUNG_TEST_S, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()
