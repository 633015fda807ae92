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

from esail_opt.dynamics import CANONICAL
from esail_opt.errors import SolveError
from esail_opt.ocp.boundary import epoch_jd, resolve_endpoint
from esail_opt.ocp.guess import Guess, guess_from_arcs, initial_guess, outbound_guesses, template_guesses
from esail_opt.ocp.mesh import refine_phases
from esail_opt.ocp.model import build_model
from esail_opt.ocp.nlp import NlpResult, PhaseSpec, solve_phases
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solution import Solution
from esail_opt.ocp.transcription import make_transcription

COAST_THRESHOLD = 0.5
SUNDMAN_POWER = 1.0  # mesh density ~ 1/r: dense near the Sun, still resolving a long outbound leg


def throttle_of(model, phase) -> np.ndarray:
    """Throttle at a phase's control points."""
    if phase.kind == "coast":
        return np.zeros(len(phase.control_tau))
    if model.is_cone:
        return np.linalg.norm(phase.controls[: model.n_attitude], axis=0)
    if phase.kind == "relaxed" and phase.controls.shape[0] > model.n_attitude:
        return phase.controls[model.n_attitude]
    return np.ones(phase.controls.shape[1])


def detect_arcs(model, relaxed: NlpResult, min_fraction: float = 0.01) -> list[tuple[str, float, float]]:
    """Thrust/coast arcs [(kind, start, end)] in TU from the relaxed solution's throttle."""
    ph = relaxed.phases[0]
    t = ph.control_times
    on = throttle_of(model, ph) >= COAST_THRESHOLD
    arcs: list[list] = []
    for i in range(len(t)):
        kind = "thrust" if on[i] else "coast"
        if arcs and arcs[-1][0] == kind:
            continue
        edge = t[0] if i == 0 else 0.5 * (t[i - 1] + t[i])
        if arcs:
            arcs[-1][2] = edge
        arcs.append([kind, edge, None])
    arcs[-1][2] = ph.t_start + ph.duration
    arcs[0][1] = 0.0
    total = arcs[-1][2]
    merged: list[list] = []
    for a in arcs:  # absorb arcs too short to matter into their neighbours
        if merged and (a[2] - a[1]) < min_fraction * total:
            merged[-1][2] = a[2]
        elif merged and merged[-1][0] == a[0]:
            merged[-1][2] = a[2]
        else:
            merged.append(a)
    return [tuple(a) for a in merged]


def simplify_arcs(result: NlpResult, min_fraction: float = 1e-3) -> list[tuple[str, float, float]]:
    """Arcs of a phased result without the phases that collapsed, neighbours of one kind merged."""
    total = sum(p.duration for p in result.phases)
    arcs: list[list] = []
    for p in result.phases:
        a, b = p.t_start, p.t_start + p.duration
        if p.duration < min_fraction * total:
            if arcs:
                arcs[-1][2] = b
            continue
        if arcs and arcs[-1][0] == p.kind:
            arcs[-1][2] = b
        else:
            arcs.append([p.kind, a, b])
    arcs[0][1] = 0.0
    return [tuple(a) for a in arcs]


def sundman_mesh(model, guess: Guess, t0: float, t1: float, n: int) -> np.ndarray:
    """Segment fractions of [t0, t1] evenly spaced in the regularized time s = int dt / r^SUNDMAN_POWER."""
    t = np.linspace(t0, t1, 40 * n + 1)
    x = guess.at(t, "x")
    r = np.linalg.norm(model.to_cartesian(x)[:3], axis=0)
    ds = np.diff(t) * (0.5 * (r[1:] + r[:-1])) ** -SUNDMAN_POWER
    s = np.concatenate([[0.0], np.cumsum(ds)])
    nodes = np.interp(np.linspace(0.0, s[-1], n + 1), s, t)
    mesh = np.diff(nodes) / (t1 - t0)
    return mesh / mesh.sum()


def phase_mesh(model, guess: Guess | None, t0: float, t1: float, n: int) -> np.ndarray:
    if model.problem.solver.mesh_spacing == "sundman" and guess is not None:
        return sundman_mesh(model, guess, t0, t1, n)
    return np.full(n, 1.0 / n)


def phases_from_arcs(arcs, segments: int, model=None, guess: Guess | None = None) -> list[PhaseSpec]:
    total = arcs[-1][2]
    specs = []
    for kind, a, b in arcs:
        n = max(4 if kind == "thrust" else 3, int(round(segments * (b - a) / total)))
        mesh = phase_mesh(model, guess, a, b, n) if model is not None else np.full(n, 1.0 / n)
        specs.append(PhaseSpec(kind, mesh, b - a))
    return specs


def guess_from_result(result: NlpResult) -> Guess:
    """A Guess (for warm starts) from a solved NLP: its states and controls against time."""
    nu = max(p.controls.shape[0] for p in result.phases)
    arcs = [(p.kind, p.state_times, p.states, p.control_times, p.controls) for p in result.phases]
    return guess_from_arcs(arcs, nu, sum(p.duration for p in result.phases), result.t_dep)


def _solve_by_continuation(problem: Problem) -> Solution:
    """Continuation in the characteristic acceleration: 2^n a_c, ..., 2 a_c, then a_c itself."""
    n = problem.solver.continuation_steps
    a_c = problem.sail.characteristic_acceleration_mm_s2
    previous, iterations = None, 0
    for k in range(n, -1, -1):
        step = problem.with_overrides([f"sail.characteristic_acceleration_mm_s2={a_c * 2**k!r}", "solver.continuation_steps=0"])
        previous = solve(step, warm_start=previous)
        iterations += previous.iterations
    previous.problem = problem
    previous.iterations = iterations
    return previous


def solve(problem: Problem, warm_start: Solution | None = None, guess: Guess | None = None) -> Solution:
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
    """
    t_all = time.perf_counter()
    if problem.solver.continuation_steps > 0 and warm_start is None and guess is None:
        return _solve_by_continuation(problem)
    model = build_model(problem)
    departure = resolve_endpoint(problem.departure, problem)
    arrival = resolve_endpoint(problem.arrival, problem)
    settings = problem.solver
    transcription = make_transcription(settings.transcription, settings.radau_degree)
    window = problem.departure.window_days / CANONICAL.time_days if problem.has_free_departure_date else 0.0
    relax = problem.coasting.allowed
    n = settings.segments
    # the relaxed solve only has to find the thrust/coast structure: half the mesh is enough
    n_relaxed = max(8, n // 2) if relax else n

    if warm_start is not None:
        starts = [warm_start.as_guess(model)]
    elif guess is not None:
        starts = [guess]
    elif arrival.spec.kind == "distance":
        starts = outbound_guesses(model, departure, arrival.spec.radius_au, relax)
    elif not model.planar:
        starts = template_guesses(model, departure, arrival, window, settings.multistart)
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
                                      departure, arrival, guess, window, warm=warm_start is not None)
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
                result = solve_phases(model, transcription, phases_from_arcs(arcs, n, model, seed), departure, arrival,
                                      seed, window, warm=warm_start is not None)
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
                result = solve_phases(model, transcription, specs, departure, arrival, seed, window, warm=True)
            except SolveError as exc:
                errors.append(str(exc))
                continue
            total_iter += result.iterations
            total_build += result.build_seconds
            total_solve += result.solve_seconds
        if settings.mesh_tol > 0:
            result, extra = refine_phases(model, transcription, result, departure, arrival, window)
            total_iter += extra["iterations"]
            total_build += extra["build_seconds"]
            total_solve += extra["solve_seconds"]
        tf = sum(p.duration for p in result.phases)
        if best is None or tf < sum(p.duration for p in best.phases):
            best = result
    if best is None:
        raise SolveError(errors[-1] if len(errors) == 1 else f"all {len(errors)} starts failed; last: {errors[-1]}")
    return Solution.from_result(
        problem, model, best, transcription, epoch_jd(problem),
        iterations=total_iter, build_seconds=total_build, solve_seconds=total_solve,
        wall_seconds=time.perf_counter() - t_all,
    )
