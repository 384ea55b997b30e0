"""A race whose answer is certified for the continuous C-space (issue 12, items 3 and 6).

:func:`race_certified` runs :func:`~nopath.planning.race.race` and then, within the same
time limit, asks whether its answer holds for the real robot, not only at the
half-cell checks the race made:

* ``feasible``: a path passes the segment test
  (:func:`~nopath.certify.segment.certify_path`). The candidates, in order: the winner's
  path, the other side's (the detector's grid witness when RRT-Connect won and the
  detector had one), then new RRT-Connect runs (seeds ``seed + 1``, ``seed + 2``, ...)
  while time is left. A segment that fails the test even after bisection is rerouted
  through a new waypoint pushed away from its closest obstacle (:func:`certify_rerouted`): the half-cell check
  misses collisions narrower than a half cell (RRT-Connect's paths on the Kinova shelves
  graze a shelf by a few mm between two checked states), and a detour of a few degrees
  usually clears them. The answer's path is the certified waypoints (the path with its
  detours and the test's bisection points): what is returned is what was certified;
* ``infeasible``: the detector's bitmap lives in its worker process, which the race
  closes, so the proof is made again in this process with what is left of the time
  limit and certified on its bitmap (:func:`~nopath.planning.ompl_planner.prove_certified`,
  as ``nopath check --certify`` does; with ``clearance`` > 0: "no path keeps EPS");
* ``unknown``: nothing to certify.

An answer that cannot be certified keeps its verdict, with ``certified`` false and the
reason. The certification shares the race's time limit: the answer comes within it
(plus the race's own :data:`~nopath.planning.race.ANSWER_SLACK`); a bisection gets only
as many halvings as the time left can pay for.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from nopath.certify.distance import PairDistances
from nopath.certify.segment import MAX_DEPTH, certify_path, joint_delta
from nopath.certify.verdict import Certification
from nopath.cspace.grid import Grid
from nopath.model.collision import LinkwiseChecker
from nopath.model.scene import Scene
from nopath.planning.ompl_planner import check_clearance, prove_certified
from nopath.planning.oracle import CertifiedAnswer
from nopath.planning.race import NOPATH, RRT, RaceResult, race, rrt_connect
from nopath.proof.detector import Options
from nopath.verdict import Verdict

__all__ = ["REROUTE_TRIES", "CertifiedRace", "RoutedPath", "certify_rerouted", "race_certified"]

FloatArray = npt.NDArray[np.float64]

#: Detour waypoints tried per failing segment before the path is given up.
REROUTE_TRIES = 32
#: Of those, pushes away from the closest obstacle (the rest are random).
PUSHES = 8
#: Points along a failing segment measured to find its closest approach.
PROBES = 7
#: Fewest halvings a segment is worth testing with; less time than that ends the certification.
MIN_DEPTH = 3


@dataclass
class CertifiedRace(CertifiedAnswer):
    """A race's answer with its certification (see the module docstring).

    Attributes:
        certified_side: Whose path was certified: ``"rrt_connect"`` or ``"nopath"`` (the
            detector's witness); ``None`` for an infeasible or uncertified answer.
        certify_time_s: Time the certification took after the race (s).
        certification: The whole :class:`~nopath.certify.verdict.Certification` (its path,
            or its blocked cells), for :func:`~nopath.certify.certificate.build_certificate`.
        distances: The pair distances it was measured with (``None`` when nothing was measured).
    """

    certified_side: str | None = None
    certify_time_s: float = 0.0
    certification: Certification | None = field(default=None, repr=False, compare=False)
    distances: PairDistances | None = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """:meth:`CertifiedAnswer.to_dict <nopath.planning.oracle.CertifiedAnswer.to_dict>` with
        ``certified_side`` and ``certify_time_s``."""
        out = super().to_dict()
        out.update(certified_side=self.certified_side, certify_time_s=self.certify_time_s)
        return out


@dataclass(frozen=True)
class RoutedPath:
    """Outcome of :func:`certify_rerouted`.

    Attributes:
        certified: Every segment passed the segment test (after bisection, some after a detour).
        waypoints: The certified waypoints (rad / m): the path, its detour waypoints and the
            bisection points; the prefix certified so far when not ``certified``.
        failed_segment: Index (in the input path) of the first segment that could not be
            certified, else ``None``.
        rerouted: Segments that passed only through a detour waypoint or with a moved end.
        reason: Why not certified (empty when certified).
    """

    certified: bool
    waypoints: FloatArray
    failed_segment: int | None
    rerouted: int
    reason: str = ""


class _Clock:
    """The deadline (``time.perf_counter()``, s) and what one configuration's distances cost."""

    def __init__(self, deadline: float):
        self.deadline = deadline
        self.per_config = 0.0  # s per configuration, the slowest seen

    def depth(self) -> int | None:
        """Halvings one segment may take in the time left: a bisection to depth ``k`` measures at
        most ``2^(k+1)`` configurations; ``None`` when not even :data:`MIN_DEPTH` fits."""
        left = self.deadline - time.perf_counter()
        if left <= 0:
            return None
        if self.per_config <= 0 or math.isinf(left):
            return MAX_DEPTH
        k = min(MAX_DEPTH, int(math.floor(math.log2(max(left / self.per_config, 1.0)))) - 1)
        return k if k >= MIN_DEPTH else None

    def segment(self, distances: PairDistances, path: FloatArray) -> FloatArray | None:
        """The certified waypoints after ``path[0]`` of the piecewise-straight ``path`` (bisected
        within the time left), or ``None``; :class:`TimeoutError` when no time is left."""
        depth = self.depth()
        if depth is None:
            raise TimeoutError
        t0, before = time.perf_counter(), distances.queries
        cert = certify_path(distances, path, max_depth=depth)
        configs = (distances.queries - before) / max(1, len(distances.pairs))
        if configs > 0:
            self.per_config = max(self.per_config, (time.perf_counter() - t0) / configs)
        return cert.waypoints[1:] if cert.certified else None


def _wrap_clip(q: FloatArray, wraps: npt.NDArray[np.bool_], lower: FloatArray, upper: FloatArray) -> FloatArray:
    """``q`` (rad / m) wrapped into ``[-pi, pi)`` on wrapping joints and clipped to the others' limits."""
    q = np.array(q, dtype=float)
    q[wraps] = (q[wraps] + math.pi) % (2 * math.pi) - math.pi
    q[~wraps] = np.clip(q[~wraps], lower[~wraps], upper[~wraps])
    return q


def _closest_approach(distances: PairDistances, a: FloatArray, b: FloatArray, wraps: npt.NDArray[np.bool_],
                      lower: FloatArray, upper: FloatArray) -> FloatArray:
    """The configuration (rad / m) of smallest clearance among :data:`PROBES` points inside ``a -> b``."""
    delta = joint_delta(a, b, wraps)
    ts = np.linspace(0.0, 1.0, PROBES + 2)[1:-1]
    probes = np.array([_wrap_clip(a + t * delta, wraps, lower, upper) for t in ts])
    return np.asarray(probes[int(np.argmin(distances.clearance(probes).min(axis=1)))])


def _moves(distances: PairDistances, near: FloatArray, length: float, rng: np.random.Generator, tries: int,
           wraps: npt.NDArray[np.bool_], lower: FloatArray, upper: FloatArray) -> list[FloatArray]:
    """``tries`` configurations (rad / m) near ``near`` that may clear its closest obstacle, best first.

    The first :data:`PUSHES` step away from it, along the finite-difference gradient of the
    smallest pair clearance at ``near`` (joint-space steps of 1 % to 30 % of ``length``,
    rad / m); the rest are normal noise around ``near``, of a spread from 2 % to 50 % of it.
    """
    h = 1e-3 * length
    steps = np.array([_wrap_clip(near + h * e, wraps, lower, upper) for e in np.eye(len(near))])
    here = distances.clearance(near).min()
    grad = (distances.clearance(steps).min(axis=1) - here) / h
    norm = float(np.linalg.norm(grad))
    out: list[FloatArray] = []
    if norm > 0:
        out += [_wrap_clip(near + f * length * grad / norm, wraps, lower, upper)
                for f in np.geomspace(0.01, 0.3, min(PUSHES, tries))]
    out += [_wrap_clip(near + rng.normal(0.0, f * length, len(near)), wraps, lower, upper)
            for f in np.geomspace(0.02, 0.5, tries - len(out))]
    return out


def certify_rerouted(distances: PairDistances, path: npt.ArrayLike, *, rng: np.random.Generator,
                     deadline: float = math.inf, tries: int = REROUTE_TRIES) -> RoutedPath:
    """Certify a path by the segment test, rerouting the segments that fail it.

    Each segment ``a -> b`` is tested (and bisected,
    :func:`~nopath.certify.segment.certify_path`). One that fails is rerouted
    (:func:`_moves`): when ``b`` is a waypoint inside the path whose own clearance is not
    positive, ``b`` is moved away from its obstacle, to the first ``w`` for which ``a -> w``
    passes (the next segment then starts at ``w``); otherwise ``a -> w -> b`` for the
    first waypoint ``w`` near the segment's closest approach whose two halves pass. Start
    and goal stay as they are.

    Args:
        distances: The robot's pair distances among the obstacles.
        path: ``(m, n)`` configurations (rad / m), start first.
        rng: Draws the random detour waypoints.
        deadline: ``time.perf_counter()`` value at which to give up.
        tries: Detour waypoints tried per failing segment.
    """
    path = np.atleast_2d(np.asarray(path, dtype=float))
    joints = distances.robot.joints
    wraps = np.array([j.wraps for j in joints], dtype=bool)
    lower, upper = np.array([j.lower for j in joints]), np.array([j.upper for j in joints])
    clock = _Clock(deadline)
    if len(path) == 1:
        ok = bool((distances.clearance(path) > 0).all())
        return RoutedPath(ok, path.copy(), None if ok else 0, 0, "" if ok else "its only configuration collides")
    pts = list(path)  # the path's own waypoints; a moved one is replaced here
    out: list[FloatArray] = [pts[0]]
    rerouted = s = 0
    try:
        for s in range(len(pts) - 1):
            a, b = pts[s], pts[s + 1]
            piece = clock.segment(distances, np.stack([a, b]))
            if piece is None:
                length = max(float(np.abs(joint_delta(a, b, wraps)).max()), 1e-3)
                inner = s + 1 < len(pts) - 1
                if inner and (distances.clearance(b) <= 0).any():  # b itself touches: move it
                    for w in _moves(distances, b, length, rng, tries, wraps, lower, upper):
                        piece = clock.segment(distances, np.stack([a, w]))
                        if piece is not None:
                            pts[s + 1] = w
                            break
                else:  # a detour through a new waypoint near the closest approach
                    near = _closest_approach(distances, a, b, wraps, lower, upper)
                    for w in _moves(distances, near, length, rng, tries, wraps, lower, upper):
                        piece = clock.segment(distances, np.stack([a, w, b]))
                        if piece is not None:
                            break
                rerouted += piece is not None
            if piece is None:
                return RoutedPath(False, np.asarray(out), s, rerouted,
                                  f"its segment {s} fails the segment test even after bisection and {tries} "
                                  "detours: it may touch an obstacle between its points")
            out.extend(piece)
    except TimeoutError:
        return RoutedPath(False, np.asarray(out), s, rerouted, "the time limit ran out during the segment test")
    return RoutedPath(True, np.asarray(out), None, rerouted)


def _path_certification(routed: RoutedPath, queries: int, time_s: float, what: str) -> Certification:
    """A :class:`Certification` of a path from :func:`certify_rerouted` (``what`` names the path)."""
    wp = routed.waypoints
    if not routed.certified:
        return Certification(False, f"{what}: {routed.reason}", (), queries, 0.0, None, None, time_s)
    steps = np.abs(np.diff(wp, axis=0)).max(axis=0) if len(wp) > 1 else np.zeros(wp.shape[1])
    detours = f", {routed.rerouted} of its segments rerouted" if routed.rerouted else ""
    return Certification(True, f"{what}{detours}: its {len(wp) - 1} straight segments are collision-free in "
                         "the continuous C-space (segment test)", tuple(float(x) for x in steps), queries, 0.0,
                         None, wp, time_s)


def _certify_feasible(scene: Scene, grid: Grid, checker: LinkwiseChecker, res: RaceResult, start: FloatArray,
                      goal: FloatArray, distances: PairDistances, deadline: float, seed: int | None
                      ) -> tuple[Certification, str | None]:
    """The first candidate path that passes (see the module docstring), and whose it is."""
    t0, before = time.perf_counter(), distances.queries
    rng = np.random.default_rng(0 if seed is None else seed)
    names = {RRT: "RRT-Connect's path", NOPATH: "the detector's grid path"}
    candidates: list[tuple[str, str, FloatArray]] = []
    if res.path is not None and res.winner in names:
        candidates.append((res.winner, names[res.winner], np.asarray(res.path, dtype=float)))
    det = res.detector
    if res.winner == RRT and det is not None and det.verdict == Verdict.FEASIBLE and det.path is not None:
        candidates.append((NOPATH, names[NOPATH], np.asarray(det.path, dtype=float)))
    failures: list[str] = []

    def attempt(what: str, path: FloatArray) -> Certification | None:
        routed = certify_rerouted(distances, path, rng=rng, deadline=deadline)
        cert = _path_certification(routed, distances.queries - before, time.perf_counter() - t0, what)
        if cert.certified:
            return cert
        failures.append(cert.reason)
        return None

    for side, what, path in candidates:
        cert = attempt(what, path)
        if cert is not None:
            return cert, side
    run = 0
    while deadline - time.perf_counter() > 0:
        run += 1
        run_seed = (0 if seed is None else seed) + run
        status, found, _ = rrt_connect(scene, deadline - time.perf_counter(), grid=grid, checker=checker,
                                       start=start, goal=goal, seed=run_seed)
        if found is None:
            failures.append(f"a new RRT-Connect run (seed {run_seed}) found no path ({status})")
            break
        cert = attempt(f"a new RRT-Connect run's path (seed {run_seed})", found)
        if cert is not None:
            return cert, RRT
    if not failures:
        failures.append("the time limit ran out before a path was certified")
    return Certification(False, "; ".join(failures), (), distances.queries - before, 0.0, None, None,
                         time.perf_counter() - t0), None


def _certify_infeasible(scene: Scene, grid: Grid, checker: LinkwiseChecker, start: FloatArray, goal: FloatArray,
                        options: Options, clearance: float, distances: PairDistances, deadline: float
                        ) -> Certification:
    """The proof made again in this process and certified on its bitmap (see the module docstring)."""
    left = deadline - time.perf_counter()
    if left <= 0:
        return Certification(False, "the time limit ran out before the proof was certified")
    res, cert = prove_certified(scene.robot, scene.obstacles, grid, start, goal,
                                dataclasses.replace(options, timeout=left), clearance=clearance, checker=checker,
                                distances=distances)
    if res.verdict != Verdict.INFEASIBLE:
        return Certification(False, f"the proof made again for its certificate ended {res.verdict}: {res.reason}",
                             distance_queries=cert.distance_queries)
    return cert


def race_certified(scene: Scene, time_limit: float, *, grid: Grid | None = None, options: Options = Options(),
                   start: Sequence[float] | np.ndarray | None = None, goal: Sequence[float] | np.ndarray | None = None,
                   seed: int | None = None, checker: LinkwiseChecker | None = None, clearance: float = 0.0,
                   distances: PairDistances | None = None) -> CertifiedRace:
    """:func:`~nopath.planning.race.race`, then its answer certified, all within ``time_limit`` (s).

    Args:
        clearance: ``EPS`` (m) of an ``infeasible`` certificate ("no path keeps ``EPS`` from
            every obstacle"; 0: no path at all). A path is certified collision-free.
        distances: The scene's pair distances to reuse (default: built here, before the race and
            within ``time_limit``).
        Others: as :func:`~nopath.planning.race.race`.

    Returns:
        The race's answer with its certification (see the module docstring).

    Raises:
        OptionsError: ``clearance`` is not a finite distance >= 0.
        Others: as :func:`~nopath.planning.race.race`.
    """
    clearance = check_clearance(clearance)
    t0 = time.perf_counter()
    deadline = t0 + float(time_limit)
    grid = grid or scene.grid()
    checker = checker or scene.checker()
    q_start = np.asarray(scene.start if start is None else start, dtype=float)
    q_goal = np.asarray(scene.goal if goal is None else goal, dtype=float)
    # built before the race (either answer needs it): its convex hulls and inner balls take
    # seconds on the Kinova meshes, which after the race could overrun the time limit
    distances = PairDistances(scene.robot, scene.obstacles) if distances is None else distances
    res = race(scene, max(0.0, deadline - time.perf_counter()), grid=grid, options=options, start=q_start,
               goal=q_goal, seed=seed, checker=checker)
    t_race = time.perf_counter()
    side = None
    if res.verdict == Verdict.FEASIBLE and res.path is not None:
        cert, side = _certify_feasible(scene, grid, checker, res, q_start, q_goal, distances, deadline, seed)
    elif res.verdict == Verdict.INFEASIBLE:
        cert = _certify_infeasible(scene, grid, checker, q_start, q_goal, options, clearance, distances, deadline)
    else:
        cert = Certification(False, f"the answer is {res.verdict}: nothing to certify")
    base = CertifiedAnswer.of(res, cert)
    out = CertifiedRace(**{f.name: getattr(base, f.name) for f in dataclasses.fields(CertifiedAnswer)},
                        certified_side=side, certify_time_s=time.perf_counter() - t_race, certification=cert,
                        distances=distances)
    out.time_s = time.perf_counter() - t0
    return out
