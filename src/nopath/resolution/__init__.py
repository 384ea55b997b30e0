"""The bitmap's resolution: delta* (paper, Algorithm 4 and the numerical definition) and the coarse-grid check."""

from nopath.resolution.delta import *  # noqa: F401,F403
from nopath.resolution.delta import __all__  # noqa: F401
