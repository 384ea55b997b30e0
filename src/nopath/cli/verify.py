"""``nopath verify FILE``: re-check a certificate with the independent verifier (:mod:`nopath.verify`).

Prints ``ACCEPTED`` and what the certificate proves, or ``REJECTED`` and the first
claim that failed (the cell's index, the claim, and what the verifier found). Exit
codes: 0 accepted, 1 rejected, 2 the file cannot be read (one line naming the file,
the field and its value).

Also here, for ``nopath check --certify --certificate FILE``: :func:`prove_writing`,
the proof and its certification keeping what the certificate needs (the bitmap of
the proof, the certified cells) and writing it (:mod:`nopath.certify.certificate`).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from nopath.verdict import Result, Verdict

if TYPE_CHECKING:
    from nopath.cspace.grid import Grid
    from nopath.model.scene import Scene
    from nopath.proof.detector import Options

__all__ = ["add_arguments", "prove_writing", "run"]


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


def prove_writing(scene_path: str, certificate_path: str) -> Callable[..., Result]:
    """:func:`nopath.prove.prove` with ``certify=True`` that also writes the certificate of a
    certified verdict to ``certificate_path`` (a note on stderr when there is none to write).

    The proof is the same; this keeps what the certificate needs, which ``prove`` drops: the
    bitmap the proof ended with and the certification's cells.
    """
    def prove(scene: Scene, *, grid: Grid | None = None, options: Options | None = None, ladder: bool | None = None,
              max_k: int | None = None, certify: bool = True, clearance: float = 0.0, **rest: Any) -> Result:
        from nopath.certify.certificate import build_certificate, write_certificate
        from nopath.certify.distance import PairDistances
        from nopath.certify.verdict import certify_verdict
        from nopath.proof.detector import Options
        from nopath.prove import prove_problem, uses_ladder
        from nopath.quotient import sub_grid

        t0 = time.perf_counter()
        options = Options() if options is None else options
        grid = scene.grid() if grid is None else grid
        robot, obstacles = scene.robot, scene.obstacles
        full = not uses_ladder(grid.ndim, ladder, max_k)
        state = np.zeros(grid.shape, dtype=np.uint8) if full else None  # the detector fills it in place
        states: dict[int, np.ndarray] = {}
        res = prove_problem(robot, obstacles, grid, scene.start, scene.goal, options, ladder=ladder, max_k=max_k,
                            state=state, states=None if full else states, **rest)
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
    return prove
