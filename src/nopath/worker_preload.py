"""Imported by the detector's fork server (:mod:`nopath.worker`): load the numba kernels
once, so that every worker forked later starts warm (:func:`nopath.priming.prime`).

The priming problems use a pure-numpy stand-in for the collision checker: the fork
server must not start OpenMP (Pinocchio's parallel checks), because a fork after
OpenMP has started can hang.
"""

from .priming import prime

prime()
