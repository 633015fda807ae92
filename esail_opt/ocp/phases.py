"""The thrust/coast structure of a transfer: arcs read off a relaxed solve, and the meshes of its phases.

Between the relaxed solve and the linked-phase solve of :mod:`esail_opt.ocp.solve`: the throttle at
the control points (:func:`throttle_of`), the arcs where it is on or off (:func:`detect_arcs`,
:func:`simplify_arcs`), and the phases with their meshes (:func:`phases_from_arcs`; uniform, or
spaced in dt/r, "sundman", for transfers that dive towards the Sun).
"""

from __future__ import annotations

import numpy as np

from esail_opt.ocp.cutoff import COAST_KINDS
from esail_opt.ocp.guess import Guess
from esail_opt.ocp.nlp import NlpResult, PhaseSpec

COAST_THRESHOLD = 0.5  # a lone control point between thrust and coast goes by this throttle
FULL_THROTTLE = 0.9  # a control point at this throttle or more thrusts ...
NO_THROTTLE = 0.1  # ... and at this or less coasts; in between it is partial
MIN_PARTIAL_POINTS = 2  # control points of a partial-throttle run that make it an arc of its own
PULSE_SPACING_TU = 1.5  # a partial-throttle run is flown as one thrust pulse per this much of it (about 87 days)
MAX_PULSES = 3  # ... and at most this many (more make the phased NLP hard to converge)
SUNDMAN_POWER = 1.0  # mesh density ~ 1/r: dense near the Sun, still resolving a long outbound leg


def throttle_of(model, phase) -> np.ndarray:
    """Throttle at a phase's control points."""
    if phase.kind in COAST_KINDS:
        return np.zeros(len(phase.control_tau))
    if model.is_thrust_vector:
        return np.linalg.norm(phase.controls[: model.n_attitude], axis=0)
    if phase.kind == "relaxed" and phase.controls.shape[0] > model.n_attitude:
        return phase.controls[model.n_attitude]
    return np.ones(phase.controls.shape[1])


def detect_arcs(
    model,
    relaxed: NlpResult,
    min_fraction: float = 0.01,
    pulse_spacing_tu: float | None = None,
    max_pulses: int | None = None,
) -> list[tuple[str, float, float]]:
    """Thrust/coast arcs [(kind, start, end)] in TU from the relaxed solution's throttle.

    A control point thrusts at a throttle of at least :data:`FULL_THROTTLE` and coasts at most
    :data:`NO_THROTTLE`. A run of :data:`MIN_PARTIAL_POINTS` or more points in between is a partial-
    throttle arc (a singular arc of the relaxed problem, e.g. under a narrow cone), which linked
    full-throttle phases can only fly as a pulse: a thrust arc of the same impulse (the integral of
    the throttle over the run) centred where the throttle is, between two coasts; the phased solve
    then places its switches. Single points in between (at a switch) go by :data:`COAST_THRESHOLD`.
    Arcs shorter than ``min_fraction`` of the transfer are absorbed by their neighbours.
    ``pulse_spacing_tu`` and ``max_pulses`` (default :data:`PULSE_SPACING_TU`, :data:`MAX_PULSES`) set
    how many pulses a partial-throttle run becomes.
    """
    spacing = PULSE_SPACING_TU if pulse_spacing_tu is None else pulse_spacing_tu
    most = MAX_PULSES if max_pulses is None else max_pulses
    ph = relaxed.phases[0]
    t = ph.control_times
    thr = throttle_of(model, ph)
    edges = np.concatenate([[0.0], 0.5 * (t[1:] + t[:-1]), [ph.t_start + ph.duration]])
    label = np.where(thr >= FULL_THROTTLE, "thrust", np.where(thr <= NO_THROTTLE, "coast", "partial"))
    runs: list[list] = []  # [label, first point, last point]
    for i, lab in enumerate(label):
        if runs and runs[-1][0] == lab:
            runs[-1][2] = i
        else:
            runs.append([lab, i, i])
    arcs: list[list] = []
    for lab, i0, i1 in runs:
        a, b = edges[i0], edges[i1 + 1]
        if lab == "partial" and i1 - i0 + 1 < MIN_PARTIAL_POINTS:
            lab = "thrust" if np.mean(thr[i0 : i1 + 1]) >= COAST_THRESHOLD else "coast"
        if lab != "partial":
            pieces = [(lab, a, b)]
        else:
            pieces = _pulses(t[i0 : i1 + 1], thr[i0 : i1 + 1], edges[i0 : i1 + 2], spacing, most)
        for kind, x, y in pieces:
            if y <= x:
                continue
            if arcs and arcs[-1][0] == kind:
                arcs[-1][2] = y
            else:
                arcs.append([kind, x, y])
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


def _pulses(
    t: np.ndarray, thr: np.ndarray, edges: np.ndarray, spacing: float, most: int
) -> list[tuple[str, float, float]]:
    """A partial-throttle run as thrust pulses between coasts: one pulse per ``spacing`` TU of the run (at
    least one, at most ``most``), each of the impulse of its share of the run, centred where its throttle is."""
    a, b = edges[0], edges[-1]
    count = min(most, max(1, int(round((b - a) / spacing))))
    bounds = np.linspace(a, b, count + 1)
    pieces, start = [], a
    for lo_b, hi_b in zip(bounds[:-1], bounds[1:]):
        w = np.clip(np.minimum(edges[1:], hi_b) - np.maximum(edges[:-1], lo_b), 0.0, None)  # overlap with this share
        impulse = float(np.sum(thr * w))
        centre = float(np.sum(thr * w * t) / impulse) if impulse > 0 else 0.5 * (lo_b + hi_b)
        lo, hi = max(lo_b, centre - impulse / 2), min(hi_b, centre + impulse / 2)
        pieces += [("coast", start, lo), ("thrust", lo, hi)]
        start = hi
    return pieces + [("coast", start, b)]


def has_partial_throttle(model, relaxed: NlpResult) -> bool:
    """Whether the relaxed solution has a run of partial throttle (flown as pulses by :func:`detect_arcs`)."""
    thr = throttle_of(model, relaxed.phases[0])
    partial = (thr > NO_THROTTLE) & (thr < FULL_THROTTLE)
    return bool(np.any(partial[1:] & partial[:-1]))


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
