"""Automatic initial guesses: a time-of-flight estimate and a spiral between the endpoints.

The flight time is estimated from the speed change between the endpoints' orbits and the largest
transverse acceleration the law can give at the mean distance (for the cone model a_c sin(cone)).
The state guess interpolates radius, longitude (with the number of revolutions that the mean
motion suggests) and out-of-plane height; the control guess points at the largest transverse
thrust. An outbound ("distance") arrival is guessed by integrating that control forward.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.ocp.endpoints.base import EndpointKind
from esail_opt.ocp.model import TransferModel

OUTBOUND = "outbound"  # the guess family of arrivals that reach a Sun distance (EndpointKind.guess)
LIMIT_DIVE_MARGIN = 2e-3  # the dive to the minimum Sun distance turns this fraction above it (an interior start)
# 3-D template guesses: when no departure date of the window phases the template's flight to the target
# within this, a guess also waits on the departure's orbit until it does (to within the second figure)
WAIT_MISMATCH_RAD = math.radians(30.0)
WAITED_MISMATCH_RAD = math.radians(5.0)
WAIT_SAMPLES = 24  # states of the guess along the wait


@dataclass
class Guess:
    """A guess as functions of normalized time s in [0, 1] of the whole transfer."""

    tf: float  # TU
    t_dep: float  # TU after the epoch
    times: np.ndarray  # TU after departure, increasing
    states: np.ndarray  # (nx, n)
    controls: np.ndarray  # (nu, n) at the same times

    def at(self, t: np.ndarray, which: str) -> np.ndarray:
        data = self.states if which == "x" else self.controls
        return np.vstack([np.interp(t, self.times, row) for row in data])


def guess_from_result(result) -> Guess:
    """A Guess (for warm starts) from a solved NLP (:class:`~esail_opt.ocp.nlp.NlpResult`)."""
    nu = max(p.controls.shape[0] for p in result.phases)
    arcs = [(p.kind, p.state_times, p.states, p.control_times, p.controls) for p in result.phases]
    return guess_from_arcs(arcs, nu, sum(p.duration for p in result.phases), result.t_dep)


def guess_from_arcs(arcs, nu: int, tf: float, t_dep: float) -> Guess:
    """A Guess from solved arcs: (kind, state_times, states, control_times, controls), times in TU.

    Coast arcs (no controls) get zero controls; shorter control vectors (full-throttle phases of a
    sail) are padded with a throttle of 1. Controls are interpolated onto the state times.
    """
    xs_t, xs, us_t, us = [], [], [], []
    for _kind, st, x, ct, c in arcs:
        xs_t.append(st)
        xs.append(x)
        if c.shape[0] == 0:
            us_t.append(st)
            us.append(np.zeros((nu, len(st))))
        else:
            us_t.append(ct)
            us.append(c if c.shape[0] >= nu else np.vstack([c, np.ones((nu - c.shape[0], c.shape[1]))]))
    tx, x = np.concatenate(xs_t), np.hstack(xs)
    tu, u = np.concatenate(us_t), np.hstack([c[:nu] for c in us])
    ox, ou = np.argsort(tx, kind="stable"), np.argsort(tu, kind="stable")
    tx, x = tx[ox], x[:, ox]
    u = np.vstack([np.interp(tx, tu[ou], row[ou]) for row in u])
    return Guess(tf, t_dep, tx, x, u)


def best_transverse_attitude(model: TransferModel, sign: float) -> tuple[np.ndarray, float]:
    """Attitude (RTN) of the largest transverse acceleration at 1 au, and that acceleration / a_c."""
    law = model.law
    a_c = law.characteristic_acceleration_m_s2
    if model.is_thrust_vector:
        ang = model.max_angle_rad
        return np.array([math.cos(ang), sign * math.sin(ang), 0.0]), math.sin(ang)
    pitch = np.linspace(0.0, model.max_angle_rad, 400)
    normals = np.vstack([np.cos(pitch), np.sin(pitch), 0 * pitch])
    transverse = law.acceleration_rtn(normals, 1.0, CANONICAL.length_m)[1] / a_c
    i = int(np.argmax(transverse))
    return np.array([math.cos(pitch[i]), sign * math.sin(pitch[i]), 0.0]), float(transverse[i])


def _control_vector(model: TransferModel, attitude: np.ndarray, coasting_relaxed: bool) -> np.ndarray:
    u = list(attitude[: model.n_attitude])
    if coasting_relaxed and not model.is_thrust_vector:
        u.append(1.0)
    return np.array(u)


def _cyl(state6: np.ndarray) -> tuple[float, float, float]:
    return math.hypot(state6[0], state6[1]), math.atan2(state6[1], state6[0]), state6[2]


def initial_guess(
    model: TransferModel,
    departure: EndpointKind,
    arrival: EndpointKind,
    coasting_relaxed: bool,
    t_dep: float = 0.0,
    n: int = 200,
) -> Guess:
    """A guess for the whole transfer (see the module docstring)."""
    planar = model.planar
    x0 = departure.guess_state(t_dep, 1.0)
    r0 = x0[0] if planar else float(np.linalg.norm(x0[:3]))
    a_c = model.law.characteristic_acceleration_m_s2 / CANONICAL.acceleration_m_s2
    if arrival.guess == OUTBOUND:
        return outbound_guesses(
            model, departure, arrival.mean_radius_au(), coasting_relaxed, reached=arrival.guess_reached()
        )[0]
    xt = arrival.guess_state(t_dep, r0)
    r1 = xt[0] if planar else float(np.linalg.norm(xt[:3]))
    sign = 1.0 if r1 >= r0 else -1.0
    attitude, transverse = best_transverse_attitude(model, sign)
    r_mean = 0.5 * (r0 + r1)
    a_mean = a_c * r_mean ** (-getattr(model.law, "radial_exponent", 1.0))
    dv = abs(1.0 / math.sqrt(r0) - 1.0 / math.sqrt(r1))
    if not planar:
        dv = math.hypot(dv, abs(xt[5] - x0[5]) + math.sqrt(1.0 / r_mean) * abs(_inclination(xt) - _inclination(x0)))
    tf = max(1.2 * dv / (a_mean * transverse), 0.5)
    s = np.linspace(0.0, 1.0, n)
    r = r0 + (r1 - r0) * s
    dtheta = np.concatenate([[0.0], np.cumsum(np.diff(s) * tf * (0.5 * (r[1:] + r[:-1])) ** -1.5)])
    if planar:
        states = np.vstack([r, dtheta, np.full(n, (r1 - r0) / tf), 1.0 / np.sqrt(r)])
    else:
        xt = arrival.guess_state(t_dep + tf, r0)
        _, th0, z0 = _cyl(x0)
        _, th1, z1 = _cyl(xt)
        sweep = dtheta[-1]
        revs = round((th0 + sweep - th1) / (2 * math.pi))
        th_end = th1 + 2 * math.pi * revs
        theta = th0 + (th_end - th0) * dtheta / max(sweep, 1e-9)
        z = z0 + (z1 - z0) * s
        vt = 1.0 / np.sqrt(r)
        vr = (r1 - r0) / tf
        c, sn = np.cos(theta), np.sin(theta)
        states = model.from_cartesian(
            np.vstack([r * c, r * sn, z, vr * c - vt * sn, vr * sn + vt * c, np.full(n, (z1 - z0) / tf)])
        )
    u = _control_vector(model, attitude, coasting_relaxed)
    return Guess(tf, t_dep, s * tf, states, np.repeat(u[:, None], n, axis=1))


def _inclination(x6: np.ndarray) -> float:
    h = np.cross(x6[:3], x6[3:6])
    return math.acos(max(-1.0, min(1.0, h[2] / np.linalg.norm(h))))


def outbound_guesses(
    model: TransferModel, departure: EndpointKind, radius: float, coasting_relaxed: bool, n: int = 400, reached=None
) -> list[Guess]:
    """Guesses for reaching a Sun distance, by forward integration of simple steering laws.

    The first spirals straight out with the largest transverse thrust; the others first brake
    (transverse thrust against the motion) down to a dive radius, then spiral out, for a "solar
    dive" optimum: one down to the minimum Sun distance itself (where the fastest way out usually
    turns, the limit active), and with ``solver.multistart`` = m, m more dive radii spread between the
    minimum Sun distance and the start. All are flown with the problem's own dynamics. ``reached``
    (a function of the canonical Cartesian state, zero where the arrival's condition is met, e.g.
    an escape energy) ends the spiral instead of the Sun distance ``radius``.
    """
    x0 = departure.guess_state(0.0, 1.0)
    if not model.planar:
        x0 = model.from_cartesian(x0[:, None])[:, 0]
    f = model.dynamics(coasting_relaxed)
    out = _control_vector(model, best_transverse_attitude(model, 1.0)[0], coasting_relaxed)
    brake = _control_vector(model, best_transverse_attitude(model, -1.0)[0], coasting_relaxed)
    dist = lambda x: float(np.linalg.norm(model.to_cartesian(np.asarray(x)[:, None])[:3, 0]))
    r_min, r_start = model.problem.path.min_sun_distance_au, dist(x0)
    m = model.problem.solver.multistart
    spread = [r_min + (r_start - r_min) * (k + 0.25) / m for k in range(m)]
    dives = [None] + ([r_min * (1.0 + LIMIT_DIVE_MARGIN)] + spread if 0.0 < r_min < r_start else [])
    guesses = []
    for r_dive in dives:
        legs: list[tuple[np.ndarray, Callable]] = [(brake, lambda t, x, rd=r_dive: dist(x) - rd)] if r_dive else []
        cart = lambda x: model.to_cartesian(np.asarray(x)[:, None])[:, 0]  # noqa: E731
        legs.append(
            (
                out,
                (lambda t, x, cart=cart: reached(cart(x))) if reached is not None else (lambda t, x: dist(x) - radius),
            )
        )
        t0, x, ts, xs, us = 0.0, x0, [], [], []
        for u, event in legs:
            event.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads the event attribute
            from scipy.integrate import solve_ivp  # imported where used: scipy is slow to import

            sol = solve_ivp(
                lambda t, y, u=u: np.array(f(y, u)).ravel(),
                (t0, t0 + 3000.0),
                x,
                events=event,
                rtol=1e-8,
                atol=1e-10,
                dense_output=True,
            )
            tt = np.linspace(t0, sol.t[-1], n // len(legs))
            ts.append(tt)
            xs.append(sol.sol(tt))
            us.append(np.repeat(u[:, None], len(tt), axis=1))
            t0, x = float(sol.t[-1]), sol.y[:, -1]
        times = np.concatenate(ts)
        times, idx = np.unique(times, return_index=True)
        guesses.append(Guess(t0, 0.0, times, np.hstack(xs)[:, idx], np.hstack(us)[:, idx]))
    return guesses


# --- 3-D guesses from a planar template --------------------------------------------------------


def planar_template_problem(problem, r_dep_au: float, r_arr_au: float):
    """The planar minimum-time problem between the endpoint radii (same sail, same settings): circle to circle,
    or to the arrival kind's ``template_kind`` (a flyby: the Sun distance, any velocity)."""
    from esail_opt.ocp.problem import EndpointSpec, ObjectiveSpec, Problem

    return Problem(
        name=f"{problem.name}_planar_template",
        frame="planar",
        departure=EndpointSpec(kind="circular", radius_au=r_dep_au),
        arrival=EndpointSpec(kind=problem.endpoint_class("arrival").template_kind, radius_au=r_arr_au),
        sail=problem.sail.replace(cutoff_date=None),  # the template has no calendar: no cut-off date
        path=problem.path,
        coasting=problem.coasting,
        objective=ObjectiveSpec(kind="minimum_time"),
        solver=dataclasses_replace(  # a planar problem has its polar coordinates only ("auto")
            problem.solver, mesh_tol=0.0, multistart=1, segments=min(problem.solver.segments, 40), coordinates="auto"
        ),
        source=problem.source,
    )


def dataclasses_replace(obj, **changes):
    import dataclasses

    return dataclasses.replace(obj, **changes)


def _longitude(state6: np.ndarray) -> float:
    return math.atan2(state6[1], state6[0])


def template_radii(model: TransferModel, departure: EndpointKind, arrival: EndpointKind) -> tuple[float, float]:
    """Departure and arrival radii (canonical) of the planar template of a 3-D transfer: the departure's
    Sun distance at the epoch, the arrival's representative distance (a body's semi-major axis)."""
    r_dep = float(np.linalg.norm(departure.guess_state(0.0, 1.0)[:3]))
    return r_dep, arrival.mean_radius_au()


def template_guesses(
    model: TransferModel, departure: EndpointKind, arrival: EndpointKind, window: float, count: int, template
) -> list[Guess]:
    """3-D guesses built on ``template``, the solved planar minimum-time transfer between the radii.

    The template (a :class:`~esail_opt.ocp.solution.Solution` of :func:`planar_template_problem`
    with :func:`template_radii`) gives the flight time, the longitude swept and the controls.
    Departure dates are chosen in the window where the target's longitude at arrival best matches
    the swept longitude (the phasing of a rendezvous); ``count`` best-matching dates are returned. When
    even the best date misses by more than :data:`WAIT_MISMATCH_RAD`, one guess more waits on the
    departure's orbit until the target comes round (:func:`_after_waiting`).
    """
    r_dep, r_arr = template_radii(model, departure, arrival)
    tu = CANONICAL.time_days
    t_tpl = np.concatenate([p.state_times_days for p in template.phases]) / tu
    x_tpl = np.hstack([p.states for p in template.phases])
    t_tpl, idx = np.unique(t_tpl, return_index=True)
    x_tpl = x_tpl[:, idx]
    tf = template.tf_days / tu
    sweep = x_tpl[1, -1]
    guess_planar = template.as_guess_planar()

    candidates = np.linspace(0.0, window, max(2, int(window * tu) + 1)) if window > 0 else np.array([0.0])
    mismatch = []
    for td in candidates:
        lon_dep = _longitude(departure.guess_state(td, r_dep))
        if arrival.moving:
            lon_arr = _longitude(arrival.state_at(td + tf))
            mismatch.append(abs(math.remainder(lon_arr - lon_dep - sweep, 2 * math.pi)))
        else:
            mismatch.append(0.0)
    order = np.argsort(mismatch)
    chosen: list[float] = []
    for i in order:  # distinct dates (at least a tenth of the window apart)
        if all(abs(candidates[i] - c) > 0.1 * max(window, 1e-9) for c in chosen) or not chosen:
            chosen.append(float(candidates[i]))
        if len(chosen) >= count:
            break
    u = guess_planar.at(t_tpl, "u")
    u3 = np.vstack([u[:2], np.zeros((1, u.shape[1])), u[2:]]) if model.n_attitude == 3 else u
    guesses = []
    for td in chosen:
        x0 = departure.guess_state(td, r_dep)
        guesses.append(Guess(tf, td, t_tpl, _template_flight(model, x0, arrival, td, r_arr, tf, t_tpl, x_tpl), u3))
    if arrival.moving and min(mismatch) > WAIT_MISMATCH_RAD:
        # no date of the window is phased for the template: it is flown after coasting on the departure's orbit
        # until the target comes round (the relaxed solve then finds how to spend that time better)
        guesses.append(_after_waiting(model, departure, arrival, chosen[0], r_dep, r_arr, tf, t_tpl, x_tpl, sweep, u3))
    return guesses


def _template_flight(model, x0, arrival, td, r_arr, tf, t_tpl, x_tpl) -> np.ndarray:
    """The planar template's states (model coordinates) rotated to start at the Cartesian state ``x0`` at ``td``."""
    xt = arrival.guess_state(td + tf, r_arr)
    s = t_tpl / tf
    r, th, vr, vt = x_tpl
    lon = _longitude(x0) + th
    c, sn = np.cos(lon), np.sin(lon)
    z = x0[2] + (xt[2] - x0[2]) * s
    vz = np.full_like(s, (xt[2] - x0[2]) / tf)
    return model.from_cartesian(np.vstack([r * c, r * sn, z, vr * c - vt * sn, vr * sn + vt * c, vz]))


def _after_waiting(model, departure, arrival, td, r_dep, r_arr, tf, t_tpl, x_tpl, sweep, u_tpl) -> Guess:
    """A guess that coasts on the departure's orbit for the wait that phases the template to the target, then
    flies it: the wait is the first (to a day) within one synodic period whose phase mismatch is within
    :data:`WAITED_MISMATCH_RAD`, else the best one."""
    from esail_opt.astro.kepler import propagate

    x0 = departure.guess_state(td, r_dep)
    r0 = float(np.linalg.norm(x0[:3]))
    synodic = 2 * math.pi / max(abs(r0**-1.5 - r_arr**-1.5), 1e-6)  # canonical: mean motion r^-1.5
    waits = np.arange(1.0, synodic * CANONICAL.time_days + 1.0) / CANONICAL.time_days
    coasted = [np.concatenate(propagate(x0[:3], x0[3:], float(w), 1.0)) for w in waits]
    miss = np.array(
        [
            abs(math.remainder(_longitude(arrival.state_at(td + w + tf)) - _longitude(x) - sweep, 2 * math.pi))
            for w, x in zip(waits, coasted)
        ]
    )
    k = int(np.argmax(miss <= WAITED_MISMATCH_RAD)) if (miss <= WAITED_MISMATCH_RAD).any() else int(np.argmin(miss))
    wait = float(waits[k])
    t_wait = np.linspace(0.0, wait, WAIT_SAMPLES, endpoint=False)
    x_wait = np.column_stack([np.concatenate(propagate(x0[:3], x0[3:], float(t), 1.0)) for t in t_wait])
    flight = _template_flight(model, coasted[k], arrival, td + wait, r_arr, tf, t_tpl, x_tpl)
    u_wait = np.repeat(u_tpl[:, :1], WAIT_SAMPLES, axis=1)
    if model.is_thrust_vector:  # a coast: w = 0
        u_wait[:] = 0.0
    else:  # a sail normal followed by its throttle: throttle 0
        u_wait[-1] = 0.0
    return Guess(
        wait + tf,
        td,
        np.concatenate([t_wait, wait + t_tpl]),
        np.hstack([model.from_cartesian(x_wait), flight]),
        np.hstack([u_wait, u_tpl]),
    )
