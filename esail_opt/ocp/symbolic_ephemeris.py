"""Two-body positions of a body from its elements as CasADi expressions of time.

The departure or arrival date may be a decision variable, so the body's state must be
differentiable in time: Kepler's equation is solved by a fixed number of Newton steps, exact to
machine precision for the eccentricities of planets and most small bodies (e < 0.5). Canonical
units (au, TU, mu = 1); time ``t`` in TU from the elements' epoch.
"""

from __future__ import annotations

import math

import casadi as ca

from esail_opt.dynamics import CANONICAL
from esail_opt.ephemeris import OrbitalElements

_NEWTON_STEPS = 12


def body_state_function(elements: OrbitalElements, name: str = "body_state") -> ca.Function:
    """CasADi Function t [TU from epoch] -> 6-state (au, au/TU), heliocentric ecliptic J2000."""
    a = elements.semi_major_axis_m / CANONICAL.length_m
    e = elements.eccentricity
    n = math.sqrt(1.0 / a**3)
    t = ca.SX.sym("t")
    m = elements.mean_anomaly_rad + n * t
    big_e = m + e * ca.sin(m)
    for _ in range(_NEWTON_STEPS):
        big_e = big_e - (big_e - e * ca.sin(big_e) - m) / (1.0 - e * ca.cos(big_e))
    b = a * math.sqrt(1.0 - e * e)
    x_p, y_p = a * (ca.cos(big_e) - e), b * ca.sin(big_e)
    rate = n / (1.0 - e * ca.cos(big_e))
    vx_p, vy_p = -a * ca.sin(big_e) * rate, b * ca.cos(big_e) * rate
    co, so = math.cos(elements.raan_rad), math.sin(elements.raan_rad)
    cw, sw = math.cos(elements.argument_of_perihelion_rad), math.sin(elements.argument_of_perihelion_rad)
    ci, si = math.cos(elements.inclination_rad), math.sin(elements.inclination_rad)
    p_hat = ca.DM([co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si])
    q_hat = ca.DM([-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si])
    state = ca.vertcat(x_p * p_hat + y_p * q_hat, vx_p * p_hat + vy_p * q_hat)
    return ca.Function(name, [t], [state])
