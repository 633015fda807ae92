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

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import SolveError
from esail_opt.ocp.guess import (OUTBOUND, Guess, guess_from_result, initial_guess, outbound_guesses,
                                 planar_template_problem, template_guesses, template_radii)
from esail_opt.ocp.mesh import refined_mesh, segment_errors
from esail_opt.ocp.model import build_model
from esail_opt.ocp.nlp import NlpResult, PhaseSpec, solve_phases
from esail_opt.ocp.nlp_cache import NlpCache
from esail_opt.ocp.phases import detect_arcs, phase_mesh, phases_from_arcs, simplify_arcs
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solution import Solution
from esail_opt.ocp.transcription import make_transcription

def _same_layout_within_one(specs: list[PhaseSpec], warm_start: Solution, settings) -> bool:
    """Whether the warm start's phases differ from ``specs`` by at most one segment each (same kinds,
    same transcription): then its meshes are kept, so that the NLP built for them is re-solved."""
    phases = warm_start.phases
    return (warm_start.transcription == settings.transcription and len(phases) == len(specs)
            and all(p.kind == q.kind and abs(len(p.mesh) - len(q.mesh)) <= 1 for p, q in zip(phases, specs)))


MAX_REFINED_SEGMENTS = 1000  # local refinement stops before a mesh grows beyond this many segments


def refine_phases(model, transcription, result: NlpResult, departure, arrival, window: float,
                  cache: NlpCache | None = None):
    """Re-solve on refined meshes until every segment error is below ``solver.mesh_tol``; (result, totals)."""
    tol = model.problem.solver.mesh_tol
    totals = {"iterations": 0, "build_seconds": 0.0, "solve_seconds": 0.0, "max_segment_error": None}
    for _ in range(model.problem.solver.mesh_iterations):
        errs = [segment_errors(model, transcription, p) for p in result.phases]
        worst = max(float(e.max()) for e in errs)
        totals["max_segment_error"] = worst
        if worst <= tol:
            break
        specs = [PhaseSpec(p.kind, refined_mesh(p.mesh, e, tol), p.duration) for p, e in zip(result.phases, errs)]
        if sum(len(p.mesh) for p in specs) > MAX_REFINED_SEGMENTS:
            break  # the finest mesh allowed: keep this solution
        result = solve_phases(model, transcription, specs, departure, arrival, guess_from_result(result), window,
                              cache=cache)
        totals["iterations"] += result.iterations
        totals["build_seconds"] += result.build_seconds
        totals["solve_seconds"] += result.solve_seconds
    return result, totals


def _solve_by_continuation(problem: Problem, cache: NlpCache | None) -> Solution:
    """Continuation in the characteristic acceleration: 2^n a_c, ..., 2 a_c, then a_c itself."""
    n = problem.solver.continuation_steps
    a_c = problem.sail.characteristic_acceleration_mm_s2
    previous, iterations = None, 0
    for k in range(n, -1, -1):
        step = problem.with_overrides([f"sail.characteristic_acceleration_mm_s2={a_c * 2**k!r}", "solver.continuation_steps=0"])
        previous = solve(step, warm_start=previous, cache=cache)
        iterations += previous.iterations
    previous.problem = problem
    previous.iterations = iterations
    return previous


def solve(problem: Problem, warm_start: Solution | None = None, guess: Guess | None = None,
          warm_duals: bool = False, max_iter: int | None = None, warm_mode: str = "warm",
          cache: NlpCache | None = None) -> Solution:
    """Solve a minimum-time transfer; raise SolveError when no converged solution is found.

    Parameters
    ----------
    problem
        A validated :class:`Problem`.
    warm_start
        A previous :class:`Solution` whose states and controls seed the solve (re-interpolated
        onto the new mesh).
    guess
        An explicit initial guess (states in the model's coordinates), used instead of the
        automatic one; for example the rest of a plan that is being re-planned.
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
    """
    t_all = time.perf_counter()
    if problem.solver.continuation_steps > 0 and warm_start is None and guess is None:
        return _solve_by_continuation(problem, cache)
    model = build_model(problem)
    departure = problem.endpoint("departure")
    arrival = problem.endpoint("arrival")
    settings = problem.solver
    transcription = make_transcription(settings.transcription, settings.radau_degree)
    window = problem.departure_window_days / CANONICAL.time_days
    relax = problem.coasting.allowed
    n = settings.segments
    # the relaxed solve only has to find the thrust/coast structure: half the mesh is enough
    n_relaxed = max(8, n // 2) if relax else n

    if warm_start is not None:
        starts = [warm_start.as_guess(model)]
    elif guess is not None:
        starts = [guess]
    elif arrival.guess == OUTBOUND:
        starts = outbound_guesses(model, departure, arrival.mean_radius_au(), relax)
    elif not model.planar:
        template = solve(planar_template_problem(problem, *template_radii(model, departure, arrival)), cache=cache)
        starts = template_guesses(model, departure, arrival, window, settings.multistart, template)
    else:
        starts = [initial_guess(model, departure, arrival, relax, 0.0)]

    best, errors, total_iter, total_build, total_solve = None, [], 0, 0.0, 0.0
    for guess in starts:
        try:
            if warm_start is not None and relax:
                # the warm solution already knows the thrust/coast structure: go to the phased solve
                result = None
                arcs = [(p.kind, p.t_start_days / CANONICAL.time_days, p.t_end_days / CANONICAL.time_days) for p in warm_start.phases]
            else:
                mesh = phase_mesh(model, guess, 0.0, guess.tf, n_relaxed)
                result = solve_phases(model, transcription, [PhaseSpec("relaxed" if relax else "thrust", mesh, guess.tf)],
                                      departure, arrival, guess, window, warm=warm_start is not None,
                                      multipliers=warm_start.multipliers if warm_duals else None, max_iter=max_iter,
                                      warm_mode=warm_mode, cache=cache)
                total_iter += result.iterations
                total_build += result.build_seconds
                total_solve += result.solve_seconds
                arcs = detect_arcs(model, result) if relax else None
        except SolveError as exc:
            errors.append(str(exc))
            continue
        if relax:
            for _ in range(3):  # re-solve as linked phases until no phase collapses to zero length
                seed = guess if result is None else guess_from_result(result)
                duals = warm_start.multipliers if (warm_duals and warm_start is not None and result is None) else None
                specs = phases_from_arcs(arcs, n, model, seed)
                if result is None and _same_layout_within_one(specs, warm_start, settings):
                    # the warm start's own phase meshes: the same NLP structure, re-solved with new numbers
                    specs = [PhaseSpec(p.kind, np.asarray(p.mesh, dtype=float), (p.t_end_days - p.t_start_days) / CANONICAL.time_days)
                             for p in warm_start.phases]
                result = solve_phases(model, transcription, specs, departure, arrival,
                                      seed, window, warm=warm_start is not None, multipliers=duals, max_iter=max_iter,
                                      warm_mode=warm_mode, cache=cache)
                total_iter += result.iterations
                total_build += result.build_seconds
                total_solve += result.solve_seconds
                simplified = simplify_arcs(result)
                if len(simplified) == len(result.phases):
                    break
                arcs = simplified
        if settings.mesh_spacing == "sundman":  # re-space the mesh on the solved trajectory, once
            seed = guess_from_result(result)
            specs = [PhaseSpec(p.kind, phase_mesh(model, seed, p.t_start, p.t_start + p.duration, len(p.mesh)), p.duration)
                     for p in result.phases]
            try:
                result = solve_phases(model, transcription, specs, departure, arrival, seed, window, warm=True, cache=cache)
            except SolveError as exc:
                errors.append(str(exc))
                continue
            total_iter += result.iterations
            total_build += result.build_seconds
            total_solve += result.solve_seconds
        if settings.mesh_tol > 0:
            result, extra = refine_phases(model, transcription, result, departure, arrival, window, cache)
            total_iter += extra["iterations"]
            total_build += extra["build_seconds"]
            total_solve += extra["solve_seconds"]
        tf = sum(p.duration for p in result.phases)
        if best is None or tf < sum(p.duration for p in best.phases):
            best = result
    if best is None:
        raise SolveError(errors[-1] if len(errors) == 1 else f"all {len(errors)} starts failed; last: {errors[-1]}")
    return Solution.from_result(
        problem, model, best, transcription, problem.epoch_jd,
        iterations=total_iter, build_seconds=total_build, solve_seconds=total_solve,
        wall_seconds=time.perf_counter() - t_all,
    )
