"""Verified solves: a solution counts as solved only when its plan replays within tolerance.

The transfer solver (:mod:`esail_opt.ocp.solve`) converges on its own collocation mesh; whether the
answer flies is decided here, by the validating propagator (:mod:`esail_opt.nav.propagate`), an
integrator independent of the collocation. :func:`solve_verified` solves, turns the solution into a
plan, replays it, and while the replayed arrival misses the target by more than the tolerance
re-solves on a finer mesh, warm-started from the previous round, within a bound on rounds and
segments. The next mesh is sized from the convergence order of the collocation: a miss m at N
segments asks for N (m / tol)^(1/q) segments, q the order of the transcription (:func:`convergence_order`:
Hermite-Simpson 4, Radau 2d - 1 for d points, at most 5), times a margin of 1.15 and at least 1.2 N,
so that one refinement round is usually enough. From the second round on, q is the order the rounds
showed when that is lower (:func:`observed_order`): where a control has a kink inside a segment (a
thrust leaving its cone limit, a flat sail's pitch at a bound) the miss falls as N^-2 or slower, and
sizing by the transcription's order would take several rounds, each a new NLP. The tolerance depends
on the target:

* a body, a state or a circular orbit: position miss <= ``solver.replay_tol_km`` (default 100 km)
  and velocity miss <= ``solver.replay_tol_m_s`` (default 0.1 m/s);
* a Sun distance to reach: the arrival-time error <= ``solver.replay_tol_days`` (default 5 days).

A solution that cannot be verified raises :class:`~esail_opt.errors.SolveError` with the best miss
reached and what to try, unless the caller asks for it anyway (``require=False``): it is then
returned marked ``verified = False``. Every summary carries ``verified``, ``replay_miss_position_km``
and ``replay_miss_velocity_m_s``. Bounds: at most ``MAX_ROUNDS`` rounds and ``MAX_SEGMENTS``
segments, and ``REFINEMENT_MAX_ITER`` IPOPT iterations for each warm re-solve on a finer mesh (a round
that fails there records its ``refinement_error`` and ends the refinement of that start).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import EsailError, SolveError
from esail_opt.nav.plan import NavigationPlan, plan_from_solution
from esail_opt.nav.propagate import ReplayResult, replay
from esail_opt.nav.search import run_search
from esail_opt.ocp.nlp_cache import NlpCache
from esail_opt.ocp.objectives import OBJECTIVES
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solution import Solution
from esail_opt.ocp.solve import solve

MAX_ROUNDS = 6
MAX_SEGMENTS = 400
MARGIN = 1.15  # aim a little below the tolerance, so that one more round is enough
LOCAL_ERROR_SHARE = 0.1  # local refinement: each segment's state error at most this share of the tolerance
MIN_LOCAL_TOL = 1e-10  # canonical (15 m): below it local refinement is not tried (the mesh would explode)
# IPOPT iterations of a warm re-solve on a finer mesh: at most 60 in the solve, mission, search and sweep
# tests, 510 from a first mesh that missed by 144,000 km; a Mars flyby's ran solver.max_iter (3000, 100 s) to fail
REFINEMENT_MAX_ITER = 1000
MIN_OBSERVED_ORDER = 1.0  # a miss that fell more slowly than N^-1 is not taken as the rate of the next round


@dataclass(frozen=True)
class ReplayTolerance:
    """What a replayed arrival must meet: position and velocity misses, or (a Sun distance) the arrival time.

    Which of them counts is the target's endpoint kind's rule (:meth:`EndpointKind.meets`).
    """

    position_km: float
    velocity_m_s: float
    arrival_days: float
    target: Any = None  # the endpoint kind (a class) of the arrival, which judges a miss

    @classmethod
    def of(
        cls, problem: Problem, position_km: float | None = None, velocity_m_s: float | None = None
    ) -> "ReplayTolerance":
        s = problem.solver
        return cls(
            s.replay_tol_km if position_km is None else position_km,
            s.replay_tol_m_s if velocity_m_s is None else velocity_m_s,
            s.replay_tol_days,
            problem.endpoint_class("arrival"),
        )

    def met_by(self, result: ReplayResult) -> bool:
        return bool(self.target.meets(result.miss, self))

    def describe(self, result: ReplayResult | None = None) -> str:
        return self.target.tolerance_text(self)


@dataclass
class VerifiedSolve:
    """A solution, its plan and replay, and whether the replay met the tolerance."""

    solution: Solution
    plan: NavigationPlan
    replay: ReplayResult
    verified: bool
    tolerance: ReplayTolerance
    rounds: list = field(default_factory=list)  # per round: segments, misses, seconds
    seconds: float = 0.0  # wall time of every round: solves and replays
    starts: list = field(default_factory=list)  # what each start gave, when more than one was tried
    kept: str = ""  # the start whose optimum was kept
    search: dict = field(default_factory=dict)  # the evidence of the search (esail_opt.nav.search)

    def message(self) -> str:
        r = self.replay
        miss = self.tolerance.target.miss_text(r.miss)
        segs = self.rounds[-1]["segments"]
        verdict = "within" if self.verified else "NOT within"
        return (
            f"replayed miss {miss}, {verdict} {self.tolerance.describe(r)}, with {segs} segments "
            f"({len(self.rounds)} round{'s' if len(self.rounds) > 1 else ''})"
        )

    def summary(self) -> dict:
        """The solution's summary with the verification: ``verified`` and the replayed misses."""
        out = self.solution.summary()
        if not self.verified:
            out["status"] = "unverified"
        out.update(
            {
                "verified": self.verified,
                "replay_miss_position_km": self.replay.miss_position_km,
                "replay_miss_velocity_m_s": self.replay.miss_velocity_m_s,
                "replay_tolerance": {
                    "position_km": self.tolerance.position_km,
                    "velocity_m_s": self.tolerance.velocity_m_s,
                    "arrival_days": self.tolerance.arrival_days,
                },
                "verification": self.message(),
                "verification_rounds": self.rounds,
                "verified_solve_seconds": self.seconds,
            }
        )
        if self.replay.arrival_time_error_days is not None:
            out["replay_arrival_time_error_days"] = self.replay.arrival_time_error_days
        out.update({f"replay_{k}": v for k, v in self.replay.miss.extra.items()})
        if self.starts:
            out["starts"] = self.starts
            out["kept_start"] = self.kept
        if self.search:
            out["optimality"] = self.search
        return out


def solve_verified(
    problem: Problem,
    tolerance_km: float | None = None,
    tolerance_m_s: float | None = None,
    warm_start: Solution | None = None,
    require: bool = True,
    first_max_iter: int | None = None,
    warm_mode: str = "warm",
    cache: NlpCache | None = None,
    guess=None,
) -> VerifiedSolve:
    """Solve ``problem`` and refine its mesh until the replayed plan meets the tolerance.

    A solve by continuation (``solver.continuation_steps`` > 0) is checked against a direct solve
    from the automatic guess, and a solve whose first mesh missed by more than ``HOPELESS``
    tolerances against a cold start on the final mesh: the better verified optimum is kept, and
    ``starts`` in the summary says what each start gave. When uniform refinement does not verify
    (and the problem sets no ``solver.mesh_tol``), the problem is solved again with local mesh
    refinement: every segment's local state error below ``LOCAL_ERROR_SHARE`` of the position
    tolerance. Uniform refinement converges at first order only where a control jumps inside a
    segment, such as the pitch of a flat sail that flips from one bound to the other.

    Parameters
    ----------
    problem
        A validated problem; its ``solver.replay_tol_*`` keys give the default tolerance.
    tolerance_km, tolerance_m_s
        Position and velocity tolerances of the replayed arrival (override the problem's).
    warm_start
        A previous solution to start from.
    require
        When True (the default) a solution that cannot be verified raises SolveError; when False
        it is returned with ``verified = False``.
    first_max_iter
        A cap on IPOPT's iterations in the first solve (not in the refinement rounds).
    warm_mode
        IPOPT's options of the first solve from ``warm_start`` (see :func:`esail_opt.ocp.solve.solve`).
    cache
        Where built NLPs are kept (:class:`~esail_opt.ocp.nlp_cache.NlpCache`; default: the process's).
    guess
        An explicit start (:class:`~esail_opt.ocp.guess.Guess`) for the primary solve's relaxed solve
        (for example a neighbour's trajectory that this problem can fly), instead of the automatic one.

    After the primary solve the search of ``solver.search`` runs (:mod:`esail_opt.nav.search`): the
    better verified optimum of every start is returned, with ``starts`` and ``optimality`` in its summary.

    Raises
    ------
    SolveError
        The solver did not converge, or (with ``require``) no round met the tolerance.
    """
    drive = OBJECTIVES[problem.objective.kind](problem.objective.values()).driver()
    if drive is not None:  # an objective solved as a sequence of problems (sizing)
        t_start = time.perf_counter()
        outcome = drive(
            problem,
            lambda step, warm: solve_verified(
                step, tolerance_km, tolerance_m_s, warm_start=warm, require=True, cache=cache
            ),
        )
        outcome.seconds = time.perf_counter() - t_start
        return outcome
    t_start = time.perf_counter()
    tolerance = ReplayTolerance.of(problem, tolerance_km, tolerance_m_s)
    try:
        outcome = _primary(problem, tolerance, warm_start, first_max_iter, warm_mode, cache, guess)
        failure = None
    except SolveError as exc:  # one failure is not "impossible": the search tries other starts first
        outcome, failure = None, exc
    refine = lambda p, solution: _refined(p, tolerance, solution, cache)  # noqa: E731
    outcome = run_search(problem, outcome, tolerance, refine, cache, warm_start is not None, failure)
    outcome.seconds = time.perf_counter() - t_start
    if not outcome.verified and require:
        raise SolveError(
            f"{problem.source}: {problem.name}: not verified: {outcome.message()}. Try more "
            "solver.segments, the radau transcription, or a looser solver.replay_tol_km; "
            "--unverified (API: require=False) returns the solution marked unverified"
        )
    return outcome


def _primary(
    problem: Problem, tolerance: ReplayTolerance, warm_start, first_max_iter, warm_mode, cache, guess=None
) -> VerifiedSolve:
    """The first start and its fallbacks: a cold final mesh after a hopeless first one, local refinement, a
    direct solve beside a continuation."""
    outcome = _refined(
        problem,
        tolerance,
        solve(problem, warm_start=warm_start, guess=guess, max_iter=first_max_iter, warm_mode=warm_mode, cache=cache),
        cache,
    )
    if warm_start is None and guess is None and _first_mesh_was_hopeless(outcome):
        # the structure found on a mesh far too coarse can be a worse local optimum: solve the final
        # mesh from a cold start too, and keep the better verified optimum
        final = outcome.rounds[-1]["segments"]
        outcome = _also_try(
            outcome,
            f"refined from {problem.solver.segments} segments",
            f"cold on {final} segments",
            problem.with_overrides([f"solver.segments={final}"]),
            tolerance,
            cache,
        )
    local_tol = LOCAL_ERROR_SHARE * tolerance.position_km * 1e3 / CANONICAL.length_m
    if not outcome.verified and problem.solver.mesh_tol == 0.0 and local_tol >= MIN_LOCAL_TOL:
        # uniform refinement converges slowly where a control jumps inside a segment (a flat sail
        # whose pitch flips from one bound to the other): refine where the local error is, instead
        earlier, name = outcome.starts, outcome.kept or "uniform refinement"
        outcome = _also_try(
            outcome,
            name,
            f"local refinement (solver.mesh_tol = {local_tol:.3g})",
            problem.with_overrides([f"solver.mesh_tol={local_tol!r}"]),
            tolerance,
            cache,
        )
        outcome.starts = [s for s in earlier if s["start"] != name] + outcome.starts  # the uniform starts too
    if problem.solver.continuation_steps > 0 and warm_start is None and guess is None:
        outcome = _also_try(
            outcome, "continuation", "direct", problem.with_overrides(["solver.continuation_steps=0"]), tolerance, cache
        )
    return outcome


def convergence_order(problem: Problem) -> float:
    """The order q at which the replay miss falls with the segments N (as N^-q) for the problem's transcription.

    Hermite-Simpson is of order 4; Radau collocation with d points of order 2d - 1 at the mesh points
    (tests/test_transcription.py measures 4 and 5), taken at most :data:`MAX_ORDER`, since the plan's
    control interpolant, not only the collocation, sets the replayed error.
    """
    from esail_opt.ocp.transcription import make_transcription

    return make_transcription(problem.solver.transcription, problem.solver.radau_degree).order


def miss_ratio(tolerance: ReplayTolerance, result: ReplayResult) -> float:
    """How many tolerances the replayed arrival missed by (the arrival time, or the worse of position and velocity)."""
    if result.arrival_time_error_days is not None:
        return abs(result.arrival_time_error_days) / tolerance.arrival_days
    return max(result.miss_position_km / tolerance.position_km, result.miss_velocity_m_s / tolerance.velocity_m_s)


def observed_order(coarse: tuple[int, float], fine: tuple[int, float]) -> float | None:
    """The order q at which the miss fell between two rounds, (segments, miss) each: m_c / m_f = (N_f / N_c)^q.

    None when the finer round has no more segments or did not miss by less (no rate to read).
    """
    (n_coarse, m_coarse), (n_fine, m_fine) = coarse, fine
    if n_fine <= n_coarse or not 0.0 < m_fine < m_coarse:
        return None
    return math.log(m_coarse / m_fine) / math.log(n_fine / n_coarse)


def next_segments(
    segments: int,
    tolerance: ReplayTolerance,
    result: ReplayResult,
    order: float = 4.0,
    observed: float | None = None,
) -> int:
    """The mesh size that should meet the tolerance, from the miss at ``segments`` and the convergence ``order``.

    ``observed``: the order the previous rounds showed (:func:`observed_order`); when lower than ``order`` it is
    used instead (not below :data:`MIN_OBSERVED_ORDER`).
    """
    if observed is not None:
        order = min(order, max(MIN_OBSERVED_ORDER, observed))
    growth = min(3.0, max(1.2, MARGIN * miss_ratio(tolerance, result) ** (1.0 / order)))
    return int(round(segments * growth))


BASIN_LOSS = 0.002  # a refinement round whose t_f rises by more than this share left its basin
HOPELESS = 100.0  # a first mesh whose replay misses by this many tolerances says little about the optimum


def _first_mesh_was_hopeless(outcome: VerifiedSolve) -> bool:
    first = outcome.rounds[0]
    return len(outcome.rounds) > 1 and first["miss_position_km"] > HOPELESS * outcome.tolerance.position_km


def _also_try(
    outcome: VerifiedSolve,
    name: str,
    other: str,
    problem: Problem,
    tolerance: ReplayTolerance,
    cache: NlpCache | None = None,
) -> VerifiedSolve:
    """``outcome`` (called ``name``) against a cold solve of ``problem`` (called ``other``), refined
    until verified: the better verified optimum, with both in ``starts``."""
    starts: list[tuple[str, VerifiedSolve | str]] = [(name, outcome)]
    try:
        starts.append((other, _refined(problem, tolerance, solve(problem, cache=cache), cache)))
    except EsailError as exc:  # a start that fails is recorded with its error; the other is kept
        starts.append((other, str(exc)))
    return _keep_best(starts)


def _keep_best(starts: list) -> VerifiedSolve:
    """The better verified optimum of several starts, with what each gave recorded in ``starts``."""
    done = [(name, o) for name, o in starts if isinstance(o, VerifiedSolve)]
    name, outcome = min(done, key=lambda item: (not item[1].verified, item[1].solution.tf_days))
    outcome.starts = [
        {"start": n, "tf_days": o.solution.tf_days, "verified": o.verified}
        if isinstance(o, VerifiedSolve)
        else {"start": n, "error": o}
        for n, o in starts
    ]
    outcome.kept = name
    return outcome


def _refined(
    problem: Problem, tolerance: ReplayTolerance, solution: Solution, cache: NlpCache | None = None
) -> VerifiedSolve:
    """Replay ``solution``; while it misses, re-solve warm on a finer mesh (bounded rounds and segments)."""
    rounds: list[dict[str, Any]] = []
    misses: list[tuple[int, float]] = []  # (segments, miss in tolerances) of each round, for the observed order
    while True:
        t0 = time.perf_counter()
        plan = plan_from_solution(solution)
        result = replay(plan)
        segments = problem.solver.segments
        rounds.append(
            {
                "segments": segments,
                "miss_position_km": result.miss_position_km,
                "miss_velocity_m_s": result.miss_velocity_m_s,
                "tf_days": solution.tf_days,
                "solve_seconds": solution.wall_seconds,
                "replay_seconds": time.perf_counter() - t0,
            }
        )
        ok = tolerance.met_by(result)
        if ok or len(rounds) >= MAX_ROUNDS or segments >= MAX_SEGMENTS:
            break
        misses.append((segments, miss_ratio(tolerance, result)))
        rate = observed_order(*misses[-2:]) if len(misses) > 1 else None
        finer_segments = next_segments(segments, tolerance, result, convergence_order(problem), rate)
        problem = problem.with_overrides([f"solver.segments={min(MAX_SEGMENTS, finer_segments)}"])
        try:
            # the same numbers on a finer mesh; a warm re-solve still going at the cap has lost its way
            finer = solve(problem, warm_start=solution, warm_mode="plain", max_iter=REFINEMENT_MAX_ITER, cache=cache)
            basin_days = solution.tf_days * (1.0 + BASIN_LOSS)
            if finer.tf_days > basin_days:
                # the re-solve left the coarser mesh's basin (short thrust pulses collapsed): from a small
                # barrier, then from a cold start on this mesh; the better is kept, and the first to find
                # the basin again ends the retries
                rounds[-1]["basin_lost_days"] = finer.tf_days - solution.tf_days
                for again in (
                    lambda p=problem, s=solution: solve(
                        p, warm_start=s, warm_mode="warm", max_iter=REFINEMENT_MAX_ITER, cache=cache
                    ),
                    lambda p=problem: solve(p, cache=cache),
                ):
                    try:
                        other = again()
                    except SolveError:
                        continue
                    finer = other if other.tf_days < finer.tf_days else finer
                    if finer.tf_days <= basin_days:
                        break
            solution = finer
        except SolveError as exc:
            rounds[-1]["refinement_error"] = str(exc)
            break
    return VerifiedSolve(solution, plan, result, ok, tolerance, rounds)
