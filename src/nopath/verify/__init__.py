"""An independent verifier of certified verdicts (issue 12, item 7; ``nopath verify FILE``).

Deliberately small and separate from the code that writes the certificates
(:mod:`nopath.certify.certificate`): plain Pinocchio forward kinematics and coal
distances per cell, its own displacement bounds and signed distances
(:mod:`~nopath.verify.geometry`), a plain breadth-first search and the segment test
(:mod:`~nopath.verify.check`). It shares only the scene loading (:mod:`nopath.model`)
with the rest of nopath: no numba engine, nothing of ``nopath.certify``,
``nopath.proof`` or ``nopath.cspace``.
"""

from nopath.verify.check import Verification, verify_certificate

__all__ = ["Verification", "verify_certificate"]
