"""Mesh refinement driven by a local error estimate.

For every segment, the dynamics are integrated (scipy DOP853, tight tolerances) from the segment's
first state with the transcription's own control interpolant; the difference from the collocated
end state is the segment's error (canonical units, max norm). Segments above ``solver.mesh_tol`` are
split into ceil((error / tol)^(1/4)) + 1 equal parts (the state error of both transcriptions falls
at least as h^4) and the problem is re-solved warm, up to ``solver.mesh_iterations`` times.
"""

from __future__ import annotations

import math

import numpy as np

from esail_opt.ocp.cutoff import COAST_KINDS


def segment_errors(model, transcription, phase) -> np.ndarray:
    """Local state error of each segment of a solved phase (canonical units)."""
    coast = phase.kind in COAST_KINDS
    f = model.dynamics(phase.kind == "relaxed", coast=coast)
    grid = transcription.grid(phase.mesh)
    errors = np.zeros(grid.segments)
    for k in range(grid.segments):
        i0, i1 = grid.state_columns(k)
        x0, x1 = phase.states[:, i0], phase.states[:, i1]

        def rhs(tau, x):
            u = np.zeros(0) if coast else grid.interpolate_controls(phase.controls, np.array([tau]))[:, 0]
            return phase.duration * np.array(f(x, u)).ravel()

        from scipy.integrate import solve_ivp  # imported where used: scipy is slow to import

        sol = solve_ivp(rhs, (grid.nodes[k], grid.nodes[k + 1]), x0, method="DOP853", rtol=1e-11, atol=1e-13)
        errors[k] = float(np.max(np.abs(sol.y[:, -1] - x1)))
    return errors


def refined_mesh(mesh: np.ndarray, errors: np.ndarray, tol: float) -> np.ndarray:
    parts = []
    for h, e in zip(mesh, errors):
        n = 1 if e <= tol else int(math.ceil((e / tol) ** 0.25)) + 1
        parts.extend([h / n] * n)
    out = np.array(parts)
    return out / out.sum()
