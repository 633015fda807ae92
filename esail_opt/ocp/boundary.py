"""Departure and arrival conditions as CasADi expressions (canonical units).

Times: the problem's epoch is the departure date (the window start when it is free); ``t_dep`` is
the departure time after it and ``t_arr`` the arrival time after it, both in TU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.astro.ephemeris import OrbitalElements, jd_from_iso, planet_elements
from esail_opt.ocp.problem import EndpointSpec, Problem
from esail_opt.astro.symbolic_ephemeris import body_state_function, planet_state_function
from esail_opt.units import AU_M


def epoch_jd(problem: Problem) -> float:
    """Julian date of the problem's epoch (departure date, or J2000 when no date is given)."""
    if problem.departure.date:
        return jd_from_iso(problem.departure.date)
    for spec in (problem.departure, problem.arrival):
        if spec.kind == "body" and spec.date:
            return jd_from_iso(spec.date)
    if problem.departure.kind == "elements":
        return jd_from_iso(problem.departure.epoch)
    return 2451545.0


def endpoint_elements(spec: EndpointSpec, jd0: float) -> OrbitalElements | None:
    """Elements of the body an endpoint refers to (planets: mean elements at the epoch)."""
    if spec.kind == "body":
        return planet_elements(spec.body, jd0)
    if spec.kind == "elements":
        return OrbitalElements(
            spec.semi_major_axis_au * AU_M, spec.eccentricity, math.radians(spec.inclination_deg),
            math.radians(spec.raan_deg), math.radians(spec.argument_of_perihelion_deg),
            math.radians(spec.mean_anomaly_deg), jd_from_iso(spec.epoch),
        )
    return None


@dataclass(frozen=True)
class Endpoint:
    """A resolved endpoint: a Function of time for moving targets, or fixed conditions."""

    spec: EndpointSpec
    state_function: ca.Function | None  # t [TU after the problem epoch] -> 6-state
    planar: bool
    # where a planet's state comes from ("standish", or "de421:<first JD>-<last JD>" of its table); part of
    # the NLP's structure key, since the state function is built into the NLP's expressions
    ephemeris: str = "standish"

    def state_at(self, t_tu: float) -> np.ndarray:
        return np.array(self.state_function(t_tu)).ravel()


def resolve_endpoint(spec: EndpointSpec, problem: Problem) -> Endpoint:
    """The endpoint's state function (moving targets) in the problem's epoch; planets from ``problem.ephemeris``."""
    jd0 = epoch_jd(problem)
    fn = None
    source = "standish"
    if spec.kind == "body":
        span = None
        if problem.ephemeris == "de421":
            from esail_opt.astro.jpl import spline_span

            span = problem.ephemeris_span_jd()
            table = spline_span(*span)
            source = f"de421:{table[0]:.1f}-{table[1]:.1f}"
        fn = planet_state_function(spec.body.lower(), jd0, problem.ephemeris, span)
    elif spec.kind == "elements":
        fn = body_state_function(endpoint_elements(spec, jd0), jd0)
    return Endpoint(spec, fn, problem.frame == "planar", source)


def fixed_state(spec: EndpointSpec) -> np.ndarray:
    pos = np.array(spec.position_au, dtype=float)
    vel = np.array(spec.velocity_km_s, dtype=float) * 1e3 / CANONICAL.speed_m_s
    return np.concatenate([pos, vel])


def circular_start(radius_au: float, planar: bool) -> np.ndarray:
    v = 1.0 / math.sqrt(radius_au)
    return np.array([radius_au, 0.0, 0.0, v]) if planar else np.array([radius_au, 0.0, 0.0, 0.0, v, 0.0])


def departure_data(ep: Endpoint) -> np.ndarray:
    """The numbers a departure condition compares with: the circular-orbit or fixed state (else none)."""
    if ep.planar or ep.spec.kind == "circular":
        return circular_start(ep.spec.radius_au, ep.planar)
    if ep.spec.kind == "state":
        return fixed_state(ep.spec)
    return np.zeros(0)


def arrival_data(ep: Endpoint) -> np.ndarray:
    """The numbers an arrival condition compares with: the radius, or the fixed state (else none)."""
    if ep.spec.kind in ("circular", "distance"):
        return np.array([ep.spec.radius_au])
    if ep.spec.kind == "state":
        return fixed_state(ep.spec)
    return np.zeros(0)


def departure_constraint(ep: Endpoint, x0, t_dep, to_cartesian=None, data=None):
    """Equality constraint g(x0, t_dep) = 0 of the departure (3-D: on the Cartesian state).

    ``data`` stands for :func:`departure_data` (a symbol of a built NLP), ``t_dep`` is in TU after
    the epoch the endpoint's state function was made for.
    """
    data = departure_data(ep) if data is None else data
    if ep.planar:
        return x0 - data
    x0 = to_cartesian(x0) if to_cartesian is not None else x0
    if ep.spec.kind in ("circular", "state"):
        return x0 - data
    return x0 - ep.state_function(t_dep)


def arrival_constraint(ep: Endpoint, xf, t_arr, to_cartesian=None, data=None):
    """Equality constraint g(xf, t_arr) = 0 of the arrival (3-D: on the Cartesian state); ``data`` as
    :func:`arrival_data`."""
    kind = ep.spec.kind
    data = arrival_data(ep) if data is None else data
    if ep.planar:
        r1 = data[0]
        if kind == "circular":
            return ca.vertcat(xf[0] - r1, xf[2], xf[3] - 1.0 / ca.sqrt(r1))
        return xf[0] - r1  # distance
    xf = to_cartesian(xf) if to_cartesian is not None else xf
    pos, vel = xf[0:3], xf[3:6]
    if kind == "circular":
        r1 = data[0]
        return ca.vertcat(ca.sumsqr(pos) - r1**2, ca.dot(pos, vel), ca.sumsqr(vel) - 1.0 / r1, pos[2], vel[2])
    if kind == "distance":
        return ca.sumsqr(pos) - data[0] ** 2
    if kind == "state":
        return xf - data
    return xf - ep.state_function(t_arr)
