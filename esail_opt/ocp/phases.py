"""The thrust/coast structure of a transfer: arcs read off a relaxed solve, and the meshes of its phases.

Between the relaxed solve and the linked-phase solve of :mod:`esail_opt.ocp.solve`: the throttle at
the control points (:func:`throttle_of`), the arcs where it is on or off (:func:`detect_arcs`,
:func:`simplify_arcs`), and the phases with their meshes (:func:`phases_from_arcs`; uniform, or
spaced in dt/r, "sundman", for transfers that dive towards the Sun).
"""

from __future__ import annotations

import numpy as np

from esail_opt.ocp.guess import Guess
from esail_opt.ocp.nlp import NlpResult, PhaseSpec

COAST_THRESHOLD = 0.5
SUNDMAN_POWER = 1.0  # mesh density ~ 1/r: dense near the Sun, still resolving a long outbound leg


def throttle_of(model, phase) -> np.ndarray:
    """Throttle at a phase's control points."""
    if phase.kind == "coast":
        return np.zeros(len(phase.control_tau))
    if model.is_thrust_vector:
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
