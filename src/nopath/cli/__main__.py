"""``python -m nopath.cli``."""

import sys

from nopath.cli import main

sys.exit(main())
