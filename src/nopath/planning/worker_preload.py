"""Imported by the detector's fork server (:mod:`nopath.planning.worker`): load the numba kernels
once, so that every worker forked later starts warm (:func:`nopath.planning.priming.prime`).

The priming problems use a pure-numpy stand-in for the collision checker: the fork
server must not start OpenMP (Pinocchio's parallel checks), because a fork after
OpenMP has started can hang.
"""

from nopath.planning.priming import prime

__all__: list[str] = []

prime()
