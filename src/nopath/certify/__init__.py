"""Certified verdicts in the continuous C-space (issue 12): what holds between cell centres.

* :mod:`~nopath.certify.bounds`: how far a robot geometry can move within a cell or
  along a joint-space motion (m);
* :mod:`~nopath.certify.sdf`: exact signed distances to primitive obstacles, and balls
  inside robot shapes;
* :mod:`~nopath.certify.distance`: per-pair clearances and penetration depths at
  configurations;
* :mod:`~nopath.certify.cells`: certified-free, certified-blocked and mixed cells;
* :mod:`~nopath.certify.segment`: the segment test for a continuously collision-free path;
* :mod:`~nopath.certify.separation`: certified infeasibility, a layer of certified-blocked
  cells inside a bitmap proof's blocked cells, refined where mixed cells leak, or the
  smallest clearance proved when that is out of reach;
* :mod:`~nopath.certify.refine`: the adaptive 2^k-tree flood that refines only the cells it meets;
* :mod:`~nopath.certify.verdict`: certify a proof's verdict (``prove(..., certify=True)``,
  ``nopath check --certify``).
"""

from nopath.certify.bounds import DisplacementBounds
from nopath.certify.cells import CERT_BLOCKED, CERT_FREE, MIXED, classify
from nopath.certify.distance import PairDistances
from nopath.certify.segment import PathCertificate, certify_path
from nopath.certify.separation import SeparationCertificate, certify_separation
from nopath.certify.verdict import Certification, certify_verdict

__all__ = ["CERT_BLOCKED", "CERT_FREE", "MIXED", "Certification", "DisplacementBounds", "PairDistances", "PathCertificate",
           "SeparationCertificate", "certify_path", "certify_separation", "certify_verdict", "classify"]
