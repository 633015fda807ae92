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

Validation
----------
The constructor validates (:func:`validate_plan`), and :func:`esail_opt.nav.io.load_plan` goes
through it, so the replay, the exports and the ensemble flights accept exactly the same plans. A
PlanError names the field, the value and what is allowed. Besides types (real numbers, not strings
or booleans; lists of the right shape; objects where objects belong), the plan is held to:

* ``epoch_jd`` between JD 2086308 and 2816788 (about the years 1000 to 3000);
* ``sail``: a registered law (:data:`esail_opt.physics.laws.LAWS`) with only that law's parameters
  (absent ones take the law's defaults and are written out), in the law's own ranges;
* ``control_layout`` the layout of the law: ``w_R, w_T[, w_N]`` for a thrust-vector law (the cone
  model), ``n_R, n_T[, n_N][, throttle]`` for the sails (3 attitude rows unless ``planar``);
* ``segments``: 1 to ``MAX_SEGMENTS`` (10 000), contiguous from t = 0 (within 1e-9 relative), each
  of positive duration, the whole plan at most ``MAX_SPAN_S`` (200 years of 365.25 days); coasts
  carry no controls; thrust segments carry a mesh of positive fractions (each at least ``MIN_MESH_FRACTION``, 1e-12)
  summing to 1 within 1e-9, a Radau degree of 1 to 9 (Radau only), the control points of the
  transcription on that mesh (``control_tau`` within 1e-9), and controls of shape
  (rows of the layout, control points);
* controls in the law's admissible set at every control point, within ``CONTROL_TOL`` (1e-6): a
  sail normal of unit length, a throttle in [0, 1]; a thrust-vector fraction with ``|w| <= 1`` inside the
  cone of half-angle ``max_cone_angle_rad`` about R (w_T^2 + w_N^2 <= tan^2(angle) w_R^2, w_R >= 0);
* at most ``MAX_CONTROL_POINTS`` (1 000 000) control points in all and ``MAX_NODES`` (1 000 000)
  nominal nodes;
* ``departure_state`` six finite numbers with a Sun distance between ``MIN_RADIUS_M`` (0.01 au) and
  ``MAX_RADIUS_M`` (10 000 au) and a speed of at most ``MAX_SPEED_M_S`` (1000 km/s);
* ``target``: a target kind of a registered endpoint kind (:data:`esail_opt.ocp.endpoints.TARGETS`)
  with exactly its fields, checked by that kind (radius_m > 0; a state of six finite numbers;
  elements with a > 0 and 0 <= e < 1; a planet of the ephemeris);
* ``nominal_times_s`` 1 to ``MAX_NODES`` finite non-decreasing times within the plan,
  ``nominal_states`` six finite rows of as many values.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from esail_opt import __version__
from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import PlanError
from esail_opt.frozen import frozen
from esail_opt.ocp.endpoints import TARGETS
from esail_opt.physics.laws import LAWS as THRUST_LAWS
from esail_opt.physics.laws import info_of

PLAN_SCHEMA_VERSION = 1
FRAME = "heliocentric_ecliptic_j2000"
ATTITUDE_FRAME = "rtn"

# Caps and tolerances of a plan (see the module docstring).
MAX_SPAN_S = 200 * 365.25 * 86400.0  # 200 years
MAX_SEGMENTS = 10_000
MAX_CONTROL_POINTS = 1_000_000  # control points (columns) over all thrust segments
MAX_NODES = 1_000_000  # nominal nodes
MIN_MESH_FRACTION = 1e-12
CONTROL_TOL = 1e-6
MIN_RADIUS_M = 0.01 * 149597870700.0  # 0.01 au
MAX_RADIUS_M = 1e4 * 149597870700.0  # 10 000 au
MAX_SPEED_M_S = 1e6
EPOCH_RANGE_JD = (2086308.0, 2816788.0)  # about the years 1000 to 3000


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
        sail = validate_plan(self)
        object.__setattr__(self, "sail", frozen(sail))  # every parameter of the law written out
        object.__setattr__(self, "target", frozen(self.target))  # nothing changes a validated plan
        object.__setattr__(self, "metadata", frozen(self.metadata))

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


def _show(value, limit: int = 80) -> str:
    """A short repr of ``value`` for a message (long values are cut)."""
    try:
        text = repr(value)
    except Exception:  # pragma: no cover - a repr that fails is itself a bad value
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _is_real(v) -> bool:
    """A real number (int or float, numpy too), not a bool or a string."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


class _Checker:
    """Raise PlanError in the house format: the source, the field, the value and what is allowed."""

    def __init__(self, source: str):
        self.source = source

    def bad(self, field_name: str, value, allowed: str):
        raise PlanError(f"{self.source}: field '{field_name}' = {_show(value)} is invalid; {allowed}")

    def real(self, field_name: str, value, allowed: str = "a finite number") -> float:
        if not _is_real(value) or not math.isfinite(float(value)):
            self.bad(field_name, value, allowed)
        return float(value)

    def text(self, field_name: str, value) -> str:
        if not isinstance(value, str):
            self.bad(field_name, value, "a string")
        return value

    def vector(self, field_name: str, value, allowed: str, max_size: int = MAX_NODES) -> np.ndarray:
        """A 1-D array of finite reals from a list, tuple or numeric numpy array."""
        if isinstance(value, np.ndarray):
            if value.ndim != 1 or value.dtype.kind not in "iuf":
                self.bad(field_name, f"array of shape {value.shape} and dtype {value.dtype}", allowed)
            if value.size > max_size:
                self.bad(field_name, f"{value.size} values", f"at most {max_size} values; {allowed}")
            out = value.astype(float)
        else:
            if not isinstance(value, (list, tuple)):
                self.bad(field_name, value, f"a list; {allowed}")
            if len(value) > max_size:
                self.bad(field_name, f"{len(value)} values", f"at most {max_size} values; {allowed}")
            for j, v in enumerate(value):
                if not _is_real(v):
                    self.bad(f"{field_name}[{j}]", v, f"a number; {allowed}")
            out = np.array(value, dtype=float).reshape(len(value))
        if not np.all(np.isfinite(out)):
            self.bad(field_name, "NaN or inf", f"finite numbers; {allowed}")
        return out

    def matrix(self, field_name: str, value, rows: int, cols: int, allowed: str) -> np.ndarray:
        """A (rows, cols) array of finite reals from nested lists or a numeric numpy array."""
        shape_text = f"shape ({rows}, {cols}): {allowed}"
        if isinstance(value, np.ndarray):
            if value.shape != (rows, cols) or value.dtype.kind not in "iuf":
                self.bad(field_name, f"array of shape {value.shape} and dtype {value.dtype}", shape_text)
            out = value.astype(float)
        else:
            if not isinstance(value, (list, tuple)) or len(value) != rows:
                self.bad(
                    field_name, value if not isinstance(value, (list, tuple)) else f"{len(value)} rows", shape_text
                )
            for i, row in enumerate(value):
                self.vector(f"{field_name}[{i}]", row, shape_text, max_size=cols)
                if len(row) != cols:
                    self.bad(f"{field_name}[{i}]", f"{len(row)} values", shape_text)
            out = np.array([np.asarray(row, dtype=float) for row in value]).reshape(rows, cols)
        if not np.all(np.isfinite(out)):
            self.bad(field_name, "NaN or inf", f"finite numbers; {allowed}")
        return out


def expected_layout(law: str, planar: bool, with_throttle: bool) -> tuple:
    """The control rows of a plan of ``law`` (thrust vector: w; sail normal: n, optionally followed by the throttle)."""
    return THRUST_LAWS[law].control_rows(planar, with_throttle)


def normalized_sail(sail, check: _Checker) -> dict:
    """The validated sail of a plan with every parameter of its law written out (defaults filled in)."""
    if not isinstance(sail, dict):
        check.bad("sail", sail, "an object {law, parameters}")
    law = sail.get("law")
    if not isinstance(law, str) or law not in THRUST_LAWS:
        check.bad("sail.law", law, f"allowed: {', '.join(THRUST_LAWS)}")
    cls = THRUST_LAWS[law].law_class
    allowed = {f.name: f for f in dataclasses.fields(cls)}
    params = {}
    for key, value in sail.items():
        if key == "law":
            continue
        if key not in allowed:
            check.bad(f"sail.{key}", value, f"an unknown parameter of law '{law}'; allowed: {', '.join(allowed)}")
        params[key] = check.real(f"sail.{key}", value, "a finite number (SI)")
    for name, f in allowed.items():
        if name not in params and f.default is dataclasses.MISSING:
            check.bad(f"sail.{name}", None, f"law '{law}' requires it (a finite number, SI)")
    try:
        obj = cls(**params)
    except (ValueError, TypeError, ArithmeticError) as exc:
        raise PlanError(
            f"{check.source}: field 'sail' = {_show(dict(sail))} is invalid for law '{law}': {exc}"
        ) from exc
    return {"law": law, **{name: float(getattr(obj, name)) for name in allowed}}


def _check_target(target, epoch_jd: float, check: _Checker) -> None:
    """The target's kind, its fields (required and optional, nothing else) and what its endpoint kind checks."""
    if not isinstance(target, dict):
        check.bad("target", target, "an object {kind, ...}")
    kind = target.get("kind")
    if not isinstance(kind, str) or kind not in TARGETS:
        check.bad("target.kind", kind, f"allowed: {', '.join(TARGETS)}")
    cls = TARGETS[kind]
    required, optional = cls.target_fields
    for key in target:
        if key != "kind" and key not in required and key not in optional:
            check.bad(
                f"target.{key}",
                target[key],
                f"an unknown field of a '{kind}' target; allowed: {', '.join(required + optional)}",
            )
    for key in required:
        if key not in target:
            check.bad(f"target.{key}", None, f"a '{kind}' target requires: {', '.join(required)}")
    cls.check_target(target, check)


def _check_controls(name: str, u: np.ndarray, sail: dict, layout: tuple, check: _Checker) -> None:
    """Every control point in the admissible set of the law (see the module docstring)."""
    n_att = len(layout) - (1 if layout[-1] == "throttle" else 0)
    a = u[:n_att]
    norm = np.sqrt(np.sum(a * a, axis=0))
    if THRUST_LAWS[sail["law"]].is_thrust_vector:
        j = int(np.argmax(norm))
        if norm[j] > 1 + CONTROL_TOL:
            check.bad(
                f"{name}.controls[:, {j}]",
                a[:, j].tolist(),
                f"a cone-model fraction with |w| <= 1 (tolerance {CONTROL_TOL:g})",
            )
        tan2 = math.tan(sail["max_cone_angle_rad"]) ** 2
        excess = np.sum(a[1:] ** 2, axis=0) - tan2 * a[0] ** 2
        for j in np.flatnonzero((excess > CONTROL_TOL) | (a[0] < -CONTROL_TOL))[:1]:
            check.bad(
                f"{name}.controls[:, {j}]",
                a[:, j].tolist(),
                "a fraction inside the cone of half-angle "
                f"max_cone_angle_rad = {sail['max_cone_angle_rad']:g} about R (w_T^2 + w_N^2 <= tan^2 w_R^2, "
                f"w_R >= 0; tolerance {CONTROL_TOL:g})",
            )
        return
    for j in np.flatnonzero(np.abs(norm - 1) > CONTROL_TOL)[:1]:
        check.bad(
            f"{name}.controls[:, {j}]", a[:, j].tolist(), f"a sail normal of unit length (tolerance {CONTROL_TOL:g})"
        )
    if layout[-1] == "throttle":
        for j in np.flatnonzero((u[-1] < -CONTROL_TOL) | (u[-1] > 1 + CONTROL_TOL))[:1]:
            check.bad(
                f"{name}.controls[{len(layout) - 1}, {j}]",
                float(u[-1, j]),
                f"a throttle in [0, 1] (tolerance {CONTROL_TOL:g})",
            )


def _control_points(interpolation: str, degree: int, mesh: np.ndarray) -> np.ndarray:
    from esail_opt.ocp.transcription import make_transcription

    return make_transcription(interpolation, degree).grid(mesh).control_tau


def _check_segment(i: int, s, sail: dict, layout: tuple, t_prev: float, check: _Checker) -> int:
    """Validate segment i (starting at ``t_prev``); return its number of control points."""
    name = f"segments[{i}]"
    if not isinstance(s, PlanSegment):
        check.bad(name, s, "a PlanSegment (an object with kind, t_start_s, t_end_s, ...)")
    if not isinstance(s.kind, str) or s.kind not in ("thrust", "coast"):
        check.bad(f"{name}.kind", s.kind, "'thrust' or 'coast'")
    t0 = check.real(f"{name}.t_start_s", s.t_start_s, "a finite number of seconds")
    t1 = check.real(f"{name}.t_end_s", s.t_end_s, "a finite number of seconds")
    if abs(t0 - t_prev) > 1e-9 * max(1.0, abs(t_prev)):
        where = "the plan starts at t = 0" if i == 0 else f"segments must be contiguous (previous end {t_prev})"
        check.bad(f"{name}.t_start_s", s.t_start_s, where)
    if not t1 > t0:
        check.bad(f"{name}.t_end_s", s.t_end_s, f"times must increase (start {s.t_start_s}): a positive duration")
    if t1 > MAX_SPAN_S:
        check.bad(f"{name}.t_end_s", s.t_end_s, f"a plan spans at most MAX_SPAN_S = {MAX_SPAN_S:g} s (200 years)")
    if not isinstance(s.interpolation, str):
        check.bad(f"{name}.interpolation", s.interpolation, "a string")
    if not isinstance(s.radau_degree, (int, np.integer)) or isinstance(s.radau_degree, (bool, np.bool_)):
        check.bad(f"{name}.radau_degree", s.radau_degree, "an integer")
    if s.kind == "coast":
        for key in ("mesh", "control_tau", "controls"):
            if not isinstance(getattr(s, key), (list, tuple, np.ndarray)) or len(getattr(s, key)) != 0:
                check.bad(f"{name}.{key}", getattr(s, key), "empty: a coast segment carries no controls")
        if s.interpolation != "":
            check.bad(f"{name}.interpolation", s.interpolation, "'' for a coast segment")
        return 0
    from esail_opt.ocp.transcription import TRANSCRIPTIONS

    if s.interpolation not in TRANSCRIPTIONS:
        check.bad(f"{name}.interpolation", s.interpolation, f"allowed: {', '.join(TRANSCRIPTIONS)}")
    if s.interpolation == "radau" and not 1 <= s.radau_degree <= 9:
        check.bad(f"{name}.radau_degree", s.radau_degree, "an integer from 1 to 9")
    mesh_text = f"positive fractions (each >= {MIN_MESH_FRACTION:g}) summing to 1 within 1e-9"
    mesh = check.vector(f"{name}.mesh", s.mesh, mesh_text, max_size=MAX_CONTROL_POINTS)
    if mesh.size == 0 or np.any(mesh < MIN_MESH_FRACTION) or abs(mesh.sum() - 1) > 1e-9:
        check.bad(f"{name}.mesh", list(s.mesh)[:5], mesh_text)
    tau = check.vector(
        f"{name}.control_tau", s.control_tau, "strictly increasing times in [0, 1]", max_size=MAX_CONTROL_POINTS
    )
    expected = _control_points(s.interpolation, int(s.radau_degree), mesh)
    if tau.shape != expected.shape or np.max(np.abs(tau - expected)) > 1e-9:
        check.bad(
            f"{name}.control_tau",
            f"{tau.size} points from {_show(tau.tolist()[:3], 40)}",
            f"the {expected.size} control points of {s.interpolation} on {mesh.size} mesh segments (within 1e-9)",
        )
    u = check.matrix(
        f"{name}.controls",
        s.controls,
        len(layout),
        tau.size,
        "rows of the control layout, columns at the control points",
    )
    _check_controls(name, u, sail, layout, check)
    return tau.size


def validate_plan(plan: NavigationPlan, source: str = "plan") -> dict:
    """Raise PlanError naming the field when a plan is incomplete, inconsistent or out of range.

    Parameters
    ----------
    plan
        The plan to check (see the module docstring for every rule and cap).
    source
        The name that opens every message (a file name, or ``plan``).

    Returns
    -------
    dict
        The plan's sail with every parameter of its law written out.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # a 1e300 overflows to inf, which is then refused
        return _validate(plan, _Checker(source))


def _validate(plan: NavigationPlan, check: _Checker) -> dict:
    if (
        not isinstance(plan.schema_version, int)
        or isinstance(plan.schema_version, bool)
        or plan.schema_version != PLAN_SCHEMA_VERSION
    ):
        check.bad("schema_version", plan.schema_version, f"this esail_opt reads schema {PLAN_SCHEMA_VERSION}")
    if plan.frame != FRAME:
        check.bad("frame", plan.frame, f"expected '{FRAME}'")
    if plan.attitude_frame != ATTITUDE_FRAME:
        check.bad("attitude_frame", plan.attitude_frame, f"expected '{ATTITUDE_FRAME}'")
    check.text("problem", plan.problem)
    check.text("esail_opt_version", plan.esail_opt_version)
    if not isinstance(plan.metadata, dict):
        check.bad("metadata", plan.metadata, "an object")
    if not isinstance(plan.planar, (bool, np.bool_)):
        check.bad("planar", plan.planar, "true or false")
    epoch = check.real("epoch_jd", plan.epoch_jd, "a finite Julian date")
    if not EPOCH_RANGE_JD[0] <= epoch <= EPOCH_RANGE_JD[1]:
        check.bad(
            "epoch_jd",
            plan.epoch_jd,
            f"a Julian date in [{EPOCH_RANGE_JD[0]}, {EPOCH_RANGE_JD[1]}] (years 1000 to 3000)",
        )
    sail = normalized_sail(plan.sail, check)
    layout = plan.control_layout
    if not isinstance(layout, (list, tuple)) or not all(isinstance(v, str) for v in layout):
        check.bad("control_layout", layout, "a list of control names")
    allowed_layouts = [expected_layout(sail["law"], bool(plan.planar), False)]
    if not THRUST_LAWS[sail["law"]].is_thrust_vector:
        allowed_layouts.append(expected_layout(sail["law"], bool(plan.planar), True))
    if tuple(layout) not in allowed_layouts:
        check.bad(
            "control_layout",
            list(layout),
            f"for law '{sail['law']}' and planar = {bool(plan.planar)}: "
            + " or ".join(str(list(v)) for v in allowed_layouts),
        )
    if not isinstance(plan.segments, (list, tuple)) or not plan.segments:
        check.bad("segments", plan.segments, "a list of at least one segment")
    if len(plan.segments) > MAX_SEGMENTS:
        check.bad("segments", f"{len(plan.segments)} segments", f"at most MAX_SEGMENTS = {MAX_SEGMENTS}")
    t, points = 0.0, 0
    for i, s in enumerate(plan.segments):
        points += _check_segment(i, s, sail, tuple(layout), t, check)
        if points > MAX_CONTROL_POINTS:
            check.bad(
                f"segments[{i}].controls",
                f"{points} control points so far",
                f"at most MAX_CONTROL_POINTS = {MAX_CONTROL_POINTS} in a plan",
            )
        t = float(s.t_end_s)
    x0 = check.vector("departure_state", plan.departure_state, "six finite numbers (m, m/s)", max_size=6)
    if x0.size != 6:
        check.bad("departure_state", plan.departure_state, "six finite numbers (m, m/s)")
    r0, v0 = float(np.linalg.norm(x0[:3])), float(np.linalg.norm(x0[3:]))
    if not MIN_RADIUS_M <= r0 <= MAX_RADIUS_M:
        check.bad(
            "departure_state",
            list(x0[:3]),
            f"a Sun distance |r| = {r0:g} m outside [{MIN_RADIUS_M:g}, {MAX_RADIUS_M:g}] m (0.01 au to 10 000 au)",
        )
    if v0 > MAX_SPEED_M_S:
        check.bad(
            "departure_state", list(x0[3:]), f"a speed |v| = {v0:g} m/s above MAX_SPEED_M_S = {MAX_SPEED_M_S:g} m/s"
        )
    nt = check.vector("nominal_times_s", plan.nominal_times_s, "non-decreasing finite times within the plan")
    if nt.size == 0 or np.any(np.diff(nt) < 0) or nt[0] < -1e-6 or nt[-1] > t * (1 + 1e-9) + 1e-6:
        check.bad(
            "nominal_times_s",
            f"{nt.size} times in [{nt.min() if nt.size else None}, {nt.max() if nt.size else None}]",
            f"1 to {MAX_NODES} non-decreasing times within the plan [0, {t}] s",
        )
    check.matrix("nominal_states", plan.nominal_states, 6, nt.size, "six rows (m, m/s) at the nominal times")
    _check_target(plan.target, epoch, check)
    return sail


def _sail_parameters(law) -> dict:
    out: dict[str, Any] = {"law": info_of(law).name}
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
    layout = list(model.law_info.control_rows(model.planar, model.has_throttle_control))
    segments = []
    for p in solution.phases:
        t0, t1 = p.t_start_days * day, p.t_end_days * day
        if p.kind == "coast":
            segments.append(PlanSegment("coast", t0, t1))
            continue
        u = np.asarray(p.controls, dtype=float)
        if model.has_throttle_control and u.shape[0] == n_att:  # a full-throttle phase: throttle = 1
            u = np.vstack([u, np.ones((1, u.shape[1]))])
        segments.append(
            PlanSegment(
                "thrust",
                t0,
                t1,
                solution.transcription,
                int(solution.radau_degree),
                tuple(float(m) for m in p.mesh),
                tuple(float(c) for c in p.control_tau),
                tuple(tuple(row) for row in u.tolist()),
            )
        )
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
        metadata={
            "tf_days": solution.tf_days,
            "transcription": solution.transcription,
            "nodes": solution.nodes,
            "max_constraint_violation": solution.max_violation,
        },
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
