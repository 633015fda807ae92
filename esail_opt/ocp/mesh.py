"""Mesh refinement driven by a local error estimate.

For every segment, the dynamics are integrated from the segment's first state with the segment's own
control interpolant (the transcription's polynomial through its control points); the difference from
the collocated end state is the segment's error (canonical units, max norm). All segments of a phase
are integrated at once, by the classical Runge-Kutta method on a common number of steps per segment,
doubled until two step counts agree within :data:`INTEGRATION_TOL` (the error of the finer one is then
about a fifteenth of that): one vectorized evaluation of the dynamics per stage for the whole phase,
instead of an adaptive integration per segment through Python. Segments above ``solver.mesh_tol`` are
split into ceil((error / tol)^(1/4)) + 1 equal parts (the state error of both transcriptions falls
at least as h^4) and the problem is re-solved warm, up to ``solver.mesh_iterations`` times.
"""

from __future__ import annotations

import math

import numpy as np

from esail_opt.ocp.cutoff import COAST_KINDS

INTEGRATION_TOL = 1e-12  # canonical (0.15 m): two step counts agreeing this well end the doubling
FIRST_STEPS = 8  # Runge-Kutta steps per segment of the first integration
MAX_STEPS = 4096  # the doubling stops here (reached only by dynamics that are not smooth within a segment)


def segment_errors(model, transcription, phase) -> np.ndarray:
    """Local state error of each segment of a solved phase (canonical units)."""
    coast = phase.kind in COAST_KINDS
    grid = transcription.grid(phase.mesh)
    n = grid.segments
    first = [grid.state_columns(k)[0] for k in range(n)]
    last = [grid.state_columns(k)[1] for k in range(n)]
    x0, x1 = phase.states[:, first], phase.states[:, last]
    # dx/ds on segment k (local time s in [0, 1]) is its duration times the dynamics
    span = phase.duration * np.asarray(grid.mesh, dtype=float)[None, :]
    f = model.dynamics(phase.kind == "relaxed", coast=coast).map(n)
    if coast:
        points = np.zeros((n, 0, 0))
    else:
        points = np.stack([phase.controls[:, grid.control_slice(k)] for k in range(n)])  # (n, nu, m)

    def rate(x: np.ndarray, s: float) -> np.ndarray:
        weights = np.array([float(w) for w in transcription.control_weights(s)]) if not coast else np.zeros(0)
        u = np.einsum("knm,m->nk", points, weights)
        return span * np.asarray(f(x, u))

    def integrate(steps: int) -> np.ndarray:
        x, h = x0.copy(), 1.0 / steps
        for i in range(steps):
            s = i * h
            k1 = rate(x, s)
            k2 = rate(x + 0.5 * h * k1, s + 0.5 * h)
            k3 = rate(x + 0.5 * h * k2, s + 0.5 * h)
            k4 = rate(x + h * k3, s + h)
            x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return x

    steps = FIRST_STEPS
    coarse = integrate(steps)
    while True:
        steps *= 2
        fine = integrate(steps)
        if steps >= MAX_STEPS or not np.all(np.isfinite(fine)) or np.max(np.abs(fine - coarse)) <= INTEGRATION_TOL:
            break
        coarse = fine
    return np.max(np.abs(fine - x1), axis=0)


def refined_mesh(mesh: np.ndarray, errors: np.ndarray, tol: float) -> np.ndarray:
    parts = []
    for h, e in zip(mesh, errors):
        n = 1 if e <= tol else int(math.ceil((e / tol) ** 0.25)) + 1
        parts.extend([h / n] * n)
    out = np.array(parts)
    return out / out.sum()
