"""NavigationPlan: what the spacecraft flies, built from a converged Solution.

A plan holds, in SI and named frames:

* the epoch (Julian date, TDB) of t = 0 and the ordered thrust and coast segments with their exact
  switching times (s after the epoch);
* per thrust segment, the control variables of the transcription at its control points and the
  rule that interpolates them (``hermite_simpson``: quadratic through node-midpoint-node;
  ``radau``: Lagrange polynomial through the Radau points of each mesh segment), so that a replay
  evaluates exactly the controls the optimizer used. The controls are, in the local RTN frame,
  the cone model's thrust-vector fraction (w_R, w_T[, w_N]) or a sail's normal (n_R, n_T[, n_N])
  followed by its throttle;
* the sail model (law name and parameters, the same physics layer that the optimizer used);
* the departure state and the target, and the nominal states at the nodes for reference;
* the esail_opt version and the plan schema version.

States are heliocentric ecliptic J2000 Cartesian: position (m) and velocity (m/s).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from esail_opt import __version__
from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import PlanError
from esail_opt.physics.vectoring import LAWS as THRUST_LAWS

PLAN_SCHEMA_VERSION = 1
FRAME = "heliocentric_ecliptic_j2000"
ATTITUDE_FRAME = "rtn"
INTERPOLATIONS = ("hermite_simpson", "radau")
LAWS = tuple(THRUST_LAWS)  # the names of the thrust-vector laws, as the physics layer registers them


@dataclass(frozen=True)
class PlanSegment:
    """One thrust or coast segment of a plan."""

    kind: str  # "thrust" | "coast"
    t_start_s: float
    t_end_s: float
    interpolation: str = ""  # thrust only: "hermite_simpson" | "radau"
    radau_degree: int = 0
    mesh: tuple = ()  # fractions of the segment, summing to 1
    control_tau: tuple = ()  # normalized times of the control points in [0, 1]
    controls: tuple = ()  # rows: control variables; columns: control points

    @property
    def duration_s(self) -> float:
        return self.t_end_s - self.t_start_s


@dataclass(frozen=True)
class NavigationPlan:
    """The schedule a spacecraft flies (see the module docstring)."""

    problem: str
    epoch_jd: float
    planar: bool
    sail: dict  # {"law": ..., parameters of the law in SI}
    control_layout: tuple  # names of the control rows
    segments: tuple  # PlanSegment, ordered and contiguous
    departure_state: tuple  # 6 numbers, m and m/s
    target: dict  # {"kind": ..., ...}; see esail_opt.nav.target
    nominal_times_s: tuple
    nominal_states: tuple  # 6 rows of len(nominal_times_s) numbers
    frame: str = FRAME
    attitude_frame: str = ATTITUDE_FRAME
    schema_version: int = PLAN_SCHEMA_VERSION
    esail_opt_version: str = __version__
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        validate_plan(self)

    @property
    def t_end_s(self) -> float:
        return self.segments[-1].t_end_s

    @property
    def tf_days(self) -> float:
        return self.t_end_s / 86400.0

    @property
    def coast_arcs_days(self) -> list[list[float]]:
        return [[s.t_start_s / 86400.0, s.t_end_s / 86400.0] for s in self.segments if s.kind == "coast"]

    def nominal(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.nominal_times_s), np.array(self.nominal_states)


def validate_plan(plan: NavigationPlan, source: str = "plan") -> None:
    """Raise PlanError naming the field when a plan is incomplete or inconsistent."""

    def bad(field_name: str, value, allowed: str):
        raise PlanError(f"{source}: field '{field_name}' = {value!r} is invalid; {allowed}")

    if plan.schema_version != PLAN_SCHEMA_VERSION:
        bad("schema_version", plan.schema_version, f"this esail_opt reads schema {PLAN_SCHEMA_VERSION}")
    if plan.frame != FRAME:
        bad("frame", plan.frame, f"expected '{FRAME}'")
    if not (isinstance(plan.epoch_jd, (int, float)) and math.isfinite(plan.epoch_jd)):
        bad("epoch_jd", plan.epoch_jd, "a finite Julian date")
    if plan.sail.get("law") not in LAWS:
        bad("sail.law", plan.sail.get("law"), f"allowed: {', '.join(LAWS)}")
    for key, value in plan.sail.items():
        if key != "law" and not (isinstance(value, (int, float)) and math.isfinite(value)):
            bad(f"sail.{key}", value, "a finite number")
    if not plan.segments:
        bad("segments", [], "at least one segment")
    t = 0.0
    for i, s in enumerate(plan.segments):
        name = f"segments[{i}]"
        if s.kind not in ("thrust", "coast"):
            bad(f"{name}.kind", s.kind, "'thrust' or 'coast'")
        for key in ("t_start_s", "t_end_s"):
            v = getattr(s, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                bad(f"{name}.{key}", v, "a finite number of seconds")
        if abs(s.t_start_s - t) > 1e-6 * max(1.0, abs(t)):
            bad(f"{name}.t_start_s", s.t_start_s, f"segments must be contiguous (previous end {t})")
        if not s.t_end_s > s.t_start_s:
            bad(f"{name}.t_end_s", s.t_end_s, f"times must increase (start {s.t_start_s})")
        t = s.t_end_s
        if s.kind == "thrust":
            if s.interpolation not in INTERPOLATIONS:
                bad(f"{name}.interpolation", s.interpolation, f"allowed: {', '.join(INTERPOLATIONS)}")
            mesh = np.asarray(s.mesh, dtype=float)
            if mesh.ndim != 1 or mesh.size == 0 or np.any(~np.isfinite(mesh)) or np.any(mesh <= 0) or abs(mesh.sum() - 1) > 1e-9:
                bad(f"{name}.mesh", list(s.mesh)[:5], "positive fractions summing to 1")
            tau = np.asarray(s.control_tau, dtype=float)
            if tau.ndim != 1 or np.any(~np.isfinite(tau)) or np.any(np.diff(tau) <= 0) or tau.min() < 0 or tau.max() > 1:
                bad(f"{name}.control_tau", list(s.control_tau)[:5], "strictly increasing times in [0, 1]")
            u = np.asarray(s.controls, dtype=float)
            if u.shape != (len(plan.control_layout), tau.size):
                bad(f"{name}.controls", f"shape {u.shape}", f"shape ({len(plan.control_layout)}, {tau.size})")
            if np.any(~np.isfinite(u)):
                bad(f"{name}.controls", "NaN or inf", "finite numbers")
            expected = tau.size == (2 * mesh.size + 1 if s.interpolation == "hermite_simpson" else s.radau_degree * mesh.size)
            if not expected:
                bad(f"{name}.control_tau", f"{tau.size} points", f"the layout of {s.interpolation} on {mesh.size} mesh segments")
    x0 = np.asarray(plan.departure_state, dtype=float)
    if x0.shape != (6,) or np.any(~np.isfinite(x0)):
        bad("departure_state", list(plan.departure_state), "six finite numbers (m, m/s)")
    nt = np.asarray(plan.nominal_times_s, dtype=float)
    ns = np.asarray(plan.nominal_states, dtype=float)
    if nt.ndim != 1 or np.any(np.diff(nt) < 0) or np.any(~np.isfinite(nt)):
        bad("nominal_times_s", "(not non-decreasing)", "non-decreasing finite times")
    if ns.shape != (6, nt.size) or np.any(~np.isfinite(ns)):
        bad("nominal_states", f"shape {ns.shape}", f"6 finite rows of {nt.size} values")
    if plan.target.get("kind") not in ("circular", "distance", "state", "elements", "planet"):
        bad("target.kind", plan.target.get("kind"), "allowed: circular, distance, state, elements, planet")
    if plan.target.get("kind") == "planet":
        from esail_opt.astro.ephemeris import PLANETS

        if plan.target.get("name") not in PLANETS:
            bad("target.name", plan.target.get("name"), f"allowed: {', '.join(PLANETS)}")


def _sail_parameters(law) -> dict:
    out = {"law": {"ConeModel": "cone", "FlatSail": "flat", "ShapedSail": "shaped", "ConedSail": "coned"}[type(law).__name__]}
    for f in dataclasses.fields(law):
        out[f.name] = float(getattr(law, f.name))
    return out


def plan_from_solution(solution) -> NavigationPlan:
    """The NavigationPlan of a converged Solution (a failed solve has no Solution to give)."""
    from esail_opt.nav.target import target_from_problem
    from esail_opt.ocp.model import build_model

    if getattr(solution, "status", None) != "solved":
        raise PlanError(f"a plan needs a converged solution; got status {getattr(solution, 'status', None)!r}")
    problem = solution.problem
    model = build_model(problem)
    day = 86400.0
    offset_s = solution.departure_offset_days * day
    n_att = model.n_attitude
    layout = [f"{'w' if model.is_cone else 'n'}_{c}" for c in "RTN"[:n_att]]
    if model.has_throttle_control:
        layout.append("throttle")
    segments = []
    for p in solution.phases:
        t0, t1 = p.t_start_days * day, p.t_end_days * day
        if p.kind == "coast":
            segments.append(PlanSegment("coast", t0, t1))
            continue
        u = np.asarray(p.controls, dtype=float)
        if model.has_throttle_control and u.shape[0] == n_att:  # a full-throttle phase: throttle = 1
            u = np.vstack([u, np.ones((1, u.shape[1]))])
        segments.append(PlanSegment(
            "thrust", t0, t1, solution.transcription, int(solution.radau_degree),
            tuple(float(m) for m in p.mesh), tuple(float(c) for c in p.control_tau), tuple(tuple(row) for row in u.tolist()),
        ))
    times, states = _nominal_cartesian(solution)
    return NavigationPlan(
        problem=problem.name,
        epoch_jd=float(solution.epoch_jd + solution.departure_offset_days),
        planar=model.planar,
        sail=_sail_parameters(model.law),
        control_layout=tuple(layout),
        segments=tuple(segments),
        departure_state=tuple(float(v) for v in states[:, 0]),
        target=target_from_problem(problem, offset_s),
        nominal_times_s=tuple(float(t) for t in times),
        nominal_states=tuple(tuple(float(v) for v in row) for row in states),
        metadata={"tf_days": solution.tf_days, "transcription": solution.transcription, "nodes": solution.nodes,
                  "max_constraint_violation": solution.max_violation},
    )


def _nominal_cartesian(solution) -> tuple[np.ndarray, np.ndarray]:
    ts, xs = [], []
    for i, p in enumerate(solution.phases):
        x = np.asarray(p.states, dtype=float)
        t = p.state_times_days * 86400.0
        if i > 0:  # phase boundaries are shared
            x, t = x[:, 1:], t[1:]
        cart = solution.cartesian(x)
        cart[:3] *= CANONICAL.length_m
        cart[3:] *= CANONICAL.speed_m_s
        ts.append(t)
        xs.append(cart)
    return np.concatenate(ts), np.hstack(xs)
