"""``nopath verify FILE``: re-check a certificate with the independent verifier (:mod:`nopath.verify`).

Prints ``ACCEPTED`` and what the certificate proves, or ``REJECTED`` and the first
claim that failed (the cell's index, the claim, and what the verifier found). Exit
codes: 0 accepted, 1 rejected, 2 the file cannot be read (one line naming the file,
the field and its value).

Also here, for ``nopath check --certify --certificate FILE``: :func:`prove_and_write`,
the proof and its certification keeping what the certificate needs (the bitmap of
the proof, the certified cells) and writing it (:mod:`nopath.certify.certificate`).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

import numpy as np

from nopath.verdict import Result, Verdict

__all__ = ["add_arguments", "prove_and_write", "run"]


def add_arguments(c: argparse.ArgumentParser) -> None:
    """The arguments of ``nopath verify``."""
    c.add_argument("certificate", help="certificate JSON file (nopath check --certify --certificate FILE)")
    c.add_argument("--scene", default=None, metavar="YAML",
                   help="the scene file to check it on (default: the path the certificate names)")


def run(args: argparse.Namespace) -> int:
    from nopath.verify import verify_certificate

    t0 = time.perf_counter()
    out = verify_certificate(args.certificate, args.scene)
    print(f"{'ACCEPTED' if out.accepted else 'REJECTED'}: {out.message} ({time.perf_counter() - t0:.2f} s)")
    return 0 if out.accepted else 1


def prove_and_write(scene: Any, scene_path: str, certificate_path: str, *, grid: Any, options: Any,
                    ladder: bool, max_k: int | None, clearance: float, **prove_args: Any) -> Result:
    """:func:`nopath.prove.prove_problem` with ``certify=True`` that also writes the certificate of a
    certified verdict to ``certificate_path`` (a note on stderr when there is none to write)."""
    from nopath.certify.certificate import build_certificate, write_certificate
    from nopath.certify.distance import PairDistances
    from nopath.certify.verdict import certify_verdict
    from nopath.quotient import sub_grid
    from nopath.prove import prove_problem, uses_ladder

    t0 = time.perf_counter()
    robot, obstacles = scene.robot, scene.obstacles
    full = not uses_ladder(grid.ndim, ladder, max_k)
    state = np.zeros(grid.shape, dtype=np.uint8) if full else None  # the detector fills it in place
    states: dict[int, np.ndarray] = {}
    res = prove_problem(robot, obstacles, grid, scene.start, scene.goal, options, ladder=ladder, max_k=max_k,
                        state=state, states=None if full else states, **prove_args)
    k = res.proved_at
    if not full:
        state = None if k is None else states.get(k)
    distances = PairDistances(robot, obstacles)
    cert = certify_verdict(robot, obstacles, grid if full or k is None else sub_grid(grid, k), res, state,
                           clearance=clearance, deadline=t0 + options.timeout, distances=distances)
    cert.apply(res)
    if cert.certified and res.verdict in (Verdict.INFEASIBLE, Verdict.FEASIBLE):
        write_certificate(certificate_path, build_certificate(scene_path, distances, str(res.verdict), cert))
    else:
        print(f"nopath: note: no certificate written to {certificate_path}: the verdict is not certified",
              file=sys.stderr)
    return res
