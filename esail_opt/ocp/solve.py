"""Solve a transfer: relaxed throttle to find the thrust/coast structure, then linked phases.

1. Solve with the throttle relaxed to [0, 1] (cone model: |w| <= 1) from the automatic guess, or
   from a warm start.
2. Read the thrust/coast structure off the throttle (a coast where it is below one half).
3. Re-solve as linked thrust and coast phases with free durations, so that every switch is an exact
   instant and every coast a Kepler arc; optionally refine the mesh where the local error estimate
   exceeds ``solver.mesh_tol``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import EsailError, ProblemError, SolveError
from esail_opt.ocp.endpoints.base import EndpointKind
from esail_opt.ocp.guess import (
    OUTBOUND,
    Guess,
    guess_from_result,
    initial_guess,
    outbound_guesses,
    planar_template_problem,
    template_guesses,
    template_radii,
)
from esail_opt.ocp.mesh import refined_mesh, segment_errors
from esail_opt.ocp.model import TransferModel, build_model
from esail_opt.ocp.nlp import NlpResult, PhaseSpec, solve_phases
from esail_opt.ocp.nlp_cache import NlpCache
from esail_opt.ocp.phases import detect_arcs, phase_mesh, phases_from_arcs, simplify_arcs
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solution import Solution
from esail_opt.ocp.transcription import Transcription, make_transcription


def _same_layout_within_one(specs: list[PhaseSpec], warm_start: Solution, settings) -> bool:
    """Whether the warm start's phases differ from ``specs`` by at most one segment each (same kinds,
    same transcription): then its meshes are kept, so that the NLP built for them is re-solved."""
    phases = warm_start.phases
    return (
        warm_start.transcription == settings.transcription
        and len(phases) == len(specs)
        and all(p.kind == q.kind and abs(len(p.mesh) - len(q.mesh)) <= 1 for p, q in zip(phases, specs))
    )


def _check_warm_start(problem: Problem, model, warm_start: Solution) -> None:
    """Refuse a warm start whose states are not this problem's (another frame or coordinates)."""
    if warm_start.frame != problem.frame or warm_start.coordinates != model.coordinates:
        raise ProblemError(
            f"{warm_start.problem.source}: a warm start of frame '{warm_start.frame}' ({warm_start.coordinates} "
            f"coordinates) cannot start {problem.source}, a '{problem.frame}' problem ({model.coordinates} "
            "coordinates); warm-start from a solution of the same frame and solver.coordinates"
        )


RESPACE_BASIN_LOSS = 0.002  # a Sundman re-spacing whose t_f rises by more than this share left its basin
MAX_REFINED_SEGMENTS = 1000  # local refinement stops before a mesh grows beyond this many segments


def refine_phases(
    model, transcription, result: NlpResult, departure, arrival, window: float, cache: NlpCache | None = None
):
    """Re-solve on refined meshes until every segment error is below ``solver.mesh_tol``; (result, totals)."""
    tol = model.problem.solver.mesh_tol
    totals: dict[str, Any] = {"iterations": 0, "build_seconds": 0.0, "solve_seconds": 0.0, "max_segment_error": None}
    for _ in range(model.problem.solver.mesh_iterations):
        errs = [segment_errors(model, transcription, p) for p in result.phases]
        worst = max(float(e.max()) for e in errs)
        totals["max_segment_error"] = worst
        if worst <= tol:
            break
        specs = [PhaseSpec(p.kind, refined_mesh(p.mesh, e, tol), p.duration) for p, e in zip(result.phases, errs)]
        if sum(len(p.mesh) for p in specs) > MAX_REFINED_SEGMENTS:
            break  # the finest mesh allowed: keep this solution
        result = solve_phases(
            model, transcription, specs, departure, arrival, guess_from_result(result), window, cache=cache
        )
        totals["iterations"] += result.iterations
        totals["build_seconds"] += result.build_seconds
        totals["solve_seconds"] += result.solve_seconds
    return result, totals


def _solve_by_continuation(problem: Problem, cache: NlpCache | None) -> Solution:
    """Continuation in the characteristic acceleration: 2^n a_c, ..., 2 a_c, then a_c itself."""
    n = problem.solver.continuation_steps
    a_c = problem.sail.characteristic_acceleration_mm_s2
    previous: Solution | None = None
    iterations = 0
    for k in range(n, -1, -1):
        step = problem.with_overrides(
            [f"sail.characteristic_acceleration_mm_s2={a_c * 2**k!r}", "solver.continuation_steps=0"]
        )
        previous = solve(step, warm_start=previous, cache=cache)
        iterations += previous.iterations
    assert previous is not None  # continuation_steps >= 1: the loop ran
    previous.problem = problem
    previous.iterations = iterations
    return previous


@dataclass
class Structure:
    """The thrust/coast structure one relaxed solve found: its arcs, its t_f, and the result to seed a phased solve.

    ``arcs`` are (kind, start, end) in TU; ``relaxed_tf_days`` is the relaxed NLP's flight time (throttle
    in [0, 1] on the coarse mesh: a relaxation, so at or a little below the phased optimum of the same
    basin); ``transcription`` the one it was found in. :func:`solve` (``structure=``) continues it as
    linked phases in the problem's own transcription.
    """

    arcs: list
    relaxed: NlpResult
    seed: Guess
    transcription: str

    @property
    def relaxed_tf_days(self) -> float:
        return sum(p.duration for p in self.relaxed.phases) * CANONICAL.time_days

    @property
    def layout(self) -> str:
        """The arcs as a word: ``T-C-T`` (thrust, coast)."""
        return "-".join(kind[0].upper() for kind, _, _ in self.arcs)

    def pulse_variants(self, problem: Problem) -> list["Structure"]:
        """The same relaxed solve read with other pulse counts for its partial-throttle runs (none if it has none)."""
        from esail_opt.ocp.phases import PULSE_SPACING_TU, has_partial_throttle

        model = build_model(problem)
        if not has_partial_throttle(model, self.relaxed):
            return []
        out = []
        for spacing, most in ((PULSE_SPACING_TU / 2, 8), (4 * PULSE_SPACING_TU, 1)):
            arcs = detect_arcs(model, self.relaxed, pulse_spacing_tu=spacing, max_pulses=most)
            if arcs != self.arcs:
                out.append(Structure(arcs, self.relaxed, self.seed, self.transcription))
        return out


def solve(
    problem: Problem,
    warm_start: Solution | None = None,
    guess: Guess | None = None,
    warm_duals: bool = False,
    max_iter: int | None = None,
    warm_mode: str = "warm",
    cache: NlpCache | None = None,
    structure: Structure | None = None,
) -> Solution:
    """Solve a minimum-time transfer; raise SolveError when no converged solution is found.

    Parameters
    ----------
    problem
        A validated :class:`Problem`.
    warm_start
        A previous :class:`Solution` whose states and controls seed the solve (re-interpolated
        onto the new mesh); its thrust/coast structure is kept (no relaxed solve).
    guess
        An explicit initial guess (states in the model's coordinates), used instead of the
        automatic one: the relaxed solve starts from it (for example a neighbour's trajectory, or
        the rest of a plan that is being re-planned).
    warm_duals
        Also start IPOPT's multipliers from the warm start's (same structure only): fewer iterations
        for a small change of the numbers (earth_mars, a_c by 1 %: 8 instead of 12), more for a large
        one (a_c 0.4 -> 0.5 mm/s^2: 68 instead of 11), so it is for re-solves close to the last solution.
    max_iter
        A cap on IPOPT's iterations in each NLP, below the problem's ``solver.max_iter`` (for warm
        starts that should fail fast when they do not help).
    warm_mode
        IPOPT's options from a warm start (:data:`esail_opt.ocp.nlp.WARM_OPTIONS`): "warm" (a small
        barrier parameter: continuation by large steps) or "plain" (IPOPT's defaults: a finer mesh
        or a neighbouring grid point).
    cache
        Where built NLPs are kept and found (:class:`~esail_opt.ocp.nlp_cache.NlpCache`; default: the process's).
    structure
        A :class:`Structure` (of :func:`find_structures`, in this or the other transcription) to continue
        as linked phases, instead of solving for one.
    """
    t_all = time.perf_counter()
    if problem.solver.continuation_steps > 0 and warm_start is None and guess is None and structure is None:
        return _solve_by_continuation(problem, cache)
    run = _Run.of(problem, warm_start, warm_duals, max_iter, warm_mode, cache)
    starts: list[Guess | Structure]
    if structure is not None:
        starts = [structure]
    elif warm_start is not None:
        starts = [warm_start.as_guess(run.model)]
    elif guess is not None:
        starts = [guess]
    else:
        starts = list(run.automatic_starts())
    best, tried = None, []
    for k, start in enumerate(starts):
        try:  # a start that fails is recorded, and the others go on
            result = run.solve_start(start)
        except (EsailError, RuntimeError) as exc:  # RuntimeError: CasADi could not evaluate this start's NLP
            tried.append({"start": k, "error": _start_error(problem, k, exc)})
            continue
        tf = sum(p.duration for p in result.phases)
        tried.append({"start": k, "tf_days": tf * CANONICAL.time_days})
        if best is None or tf < sum(p.duration for p in best.phases):
            best = result
    if best is None:
        errors = [t["error"] for t in tried]
        raise SolveError(errors[-1] if len(errors) == 1 else f"all {len(errors)} starts failed; last: {errors[-1]}")
    solution = Solution.from_result(
        problem,
        run.model,
        best,
        run.transcription,
        problem.epoch_jd,
        iterations=run.iterations,
        build_seconds=run.build_seconds,
        solve_seconds=run.solve_seconds,
        wall_seconds=time.perf_counter() - t_all,
    )
    if len(tried) > 1:
        solution.extra["solve_starts"] = tried
    return solution


def find_structures(problem: Problem, cache: NlpCache | None = None, guess: Guess | None = None) -> list:
    """The relaxed solves of the automatic starts (or of ``guess``): a :class:`Structure` or an error dict each.

    A relaxed solve is the cheap part of a solve that decides its basin: its t_f says whether a
    phased solve from it (:func:`solve` with ``structure=``) is worth making.
    """
    run = _Run.of(problem, None, False, None, "warm", cache)
    out: list[Structure | dict] = []
    for k, start in enumerate([guess] if guess is not None else run.automatic_starts()):
        try:
            out.append(run.structure(start))
        except (EsailError, RuntimeError) as exc:
            out.append({"start": k, "error": _start_error(problem, k, exc)})
    return out


def _start_error(problem: Problem, k: int, exc: Exception) -> str:
    if isinstance(exc, EsailError):
        return str(exc)
    return f"{problem.source}: the NLP of start {k} could not be evaluated ({str(exc).splitlines()[-1]})"


@dataclass
class _Run:
    """One solve's pieces and the effort its NLP solves cost, summed over every start."""

    model: TransferModel
    transcription: Transcription
    departure: EndpointKind
    arrival: EndpointKind
    window: float
    relax: bool
    segments: int
    relaxed_segments: int
    warm_start: Solution | None
    warm_duals: bool
    max_iter: int | None
    warm_mode: str
    cache: NlpCache | None
    iterations: int = 0
    build_seconds: float = 0.0
    solve_seconds: float = 0.0

    @classmethod
    def of(cls, problem: Problem, warm_start, warm_duals, max_iter, warm_mode, cache) -> "_Run":
        model = build_model(problem)
        if warm_start is not None:
            _check_warm_start(problem, model, warm_start)
        settings = problem.solver
        relax = problem.coasting.allowed
        n = settings.segments
        # the relaxed solve only has to find the thrust/coast structure: half the mesh is enough
        n_relaxed = max(8, n // 2) if relax else n
        return cls(
            model,
            make_transcription(settings.transcription, settings.radau_degree),
            problem.endpoint("departure"),
            problem.endpoint("arrival"),
            problem.departure_window_days / CANONICAL.time_days,
            relax,
            n,
            n_relaxed,
            warm_start,
            warm_duals,
            max_iter,
            warm_mode,
            cache,
        )

    def automatic_starts(self) -> list[Guess]:
        """The automatic guesses: a spiral, outbound steering laws, or (3-D) the planar template phased to the target."""
        model, problem = self.model, self.model.problem
        if self.arrival.guess == OUTBOUND:
            return outbound_guesses(
                model, self.departure, self.arrival.mean_radius_au(), self.relax, reached=self.arrival.guess_reached()
            )
        if not model.planar:
            template = solve(
                planar_template_problem(problem, *template_radii(model, self.departure, self.arrival)), cache=self.cache
            )
            return template_guesses(
                model, self.departure, self.arrival, self.window, problem.solver.multistart, template
            )
        return [initial_guess(model, self.departure, self.arrival, self.relax, 0.0)]

    def structure(self, guess: Guess) -> Structure:
        """The relaxed solve from ``guess``: the thrust/coast structure it finds."""
        mesh = phase_mesh(self.model, guess, 0.0, guess.tf, self.relaxed_segments)
        result = self.nlp([PhaseSpec("relaxed" if self.relax else "thrust", mesh, guess.tf)], guess, warm=False)
        arcs = (
            detect_arcs(self.model, result) if self.relax else [("thrust", 0.0, sum(p.duration for p in result.phases))]
        )
        return Structure(arcs, result, guess, self.transcription.name)

    def nlp(
        self, specs, guess, warm: bool, multipliers=None, warm_mode: str | None = None, capped: bool = True
    ) -> NlpResult:
        result = solve_phases(
            self.model,
            self.transcription,
            specs,
            self.departure,
            self.arrival,
            guess,
            self.window,
            warm=warm,
            multipliers=multipliers,
            max_iter=self.max_iter if capped else None,
            warm_mode=warm_mode or self.warm_mode,
            cache=self.cache,
        )
        self.iterations += result.iterations
        self.build_seconds += result.build_seconds
        self.solve_seconds += result.solve_seconds
        return result

    def solve_start(self, start) -> NlpResult:
        """From one start (a guess, or a found :class:`Structure`): the structure (relaxed solve), the linked
        phases, Sundman spacing, mesh refinement."""
        model, settings, warm_start = self.model, self.model.problem.solver, self.warm_start
        guess = start.seed if isinstance(start, Structure) else start
        result: NlpResult | None
        arcs: list | None
        if isinstance(start, Structure):
            result, arcs = start.relaxed, start.arcs
        elif warm_start is not None and self.relax:
            # the warm solution already knows the thrust/coast structure: go to the phased solve
            result = None
            arcs = [
                (p.kind, p.t_start_days / CANONICAL.time_days, p.t_end_days / CANONICAL.time_days)
                for p in warm_start.phases
            ]
        else:
            mesh = phase_mesh(model, guess, 0.0, guess.tf, self.relaxed_segments)
            result = self.nlp(
                [PhaseSpec("relaxed" if self.relax else "thrust", mesh, guess.tf)],
                guess,
                warm=warm_start is not None,
                multipliers=warm_start.multipliers if (self.warm_duals and warm_start) else None,
            )
            arcs = detect_arcs(model, result) if self.relax else None
        if self.relax:
            for _ in range(3):  # re-solve as linked phases until no phase collapses to zero length
                seed = guess if result is None else guess_from_result(result)
                duals = (
                    warm_start.multipliers if (self.warm_duals and warm_start is not None and result is None) else None
                )
                specs = phases_from_arcs(arcs, self.segments, model, seed)
                if result is None and warm_start is not None and _same_layout_within_one(specs, warm_start, settings):
                    # the warm start's own phase meshes: the same NLP structure, re-solved with new numbers
                    specs = [
                        PhaseSpec(
                            p.kind,
                            np.asarray(p.mesh, dtype=float),
                            (p.t_end_days - p.t_start_days) / CANONICAL.time_days,
                        )
                        for p in warm_start.phases
                    ]
                result = self.nlp(specs, seed, warm=warm_start is not None, multipliers=duals)
                simplified = simplify_arcs(result)
                if len(simplified) == len(result.phases):
                    break
                arcs = simplified
        assert result is not None  # a relaxed or phased solve ran
        if settings.mesh_spacing == "sundman":  # re-space the mesh on the solved trajectory, once
            seed = guess_from_result(result)
            specs = [
                PhaseSpec(p.kind, phase_mesh(model, seed, p.t_start, p.t_start + p.duration, len(p.mesh)), p.duration)
                for p in result.phases
            ]
            spaced = self.nlp(specs, seed, warm=True, warm_mode="warm", capped=False)
            before, after = (sum(p.duration for p in r.phases) for r in (result, spaced))
            if after <= before * (
                1.0 + RESPACE_BASIN_LOSS
            ):  # else the re-spaced solve left the basin: keep it unspaced
                result = spaced
        if settings.mesh_tol > 0:
            result, extra = refine_phases(
                model, self.transcription, result, self.departure, self.arrival, self.window, self.cache
            )
            self.iterations += extra["iterations"]
            self.build_seconds += extra["build_seconds"]
            self.solve_seconds += extra["solve_seconds"]
        return result
