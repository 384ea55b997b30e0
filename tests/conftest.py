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
