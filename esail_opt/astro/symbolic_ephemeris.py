"""Positions of targets as CasADi expressions of time, for dates that are decision variables.

Planets follow Standish's elements with their rates (:func:`esail_opt.astro.ephemeris.planet_state`),
or JPL series (:mod:`esail_opt.astro.jpl`, a B-spline through DE421 or an SPK kernel, when ``ephemeris`` is
"de421" or "spk");
small bodies two-body motion from their elements; both go through the one Kepler solver of
:func:`esail_opt.astro.kepler.elements_to_state`. Canonical units (au, TU, mu = 1); ``t`` in TU after a
reference Julian date.
"""

from __future__ import annotations

import math

import casadi as ca

from esail_opt.astro import kepler
from esail_opt.astro.dynamics import CANONICAL
from esail_opt.astro.ephemeris import EPHEMERIDES, OrbitalElements, planet_state
from esail_opt.units import DAY_S


def _canonical(r, v):
    return ca.vertcat(r / CANONICAL.length_m, v / CANONICAL.speed_m_s)


def planet_state_function(
    name: str,
    jd_ref: float,
    ephemeris: str = "standish",
    span_jd: tuple[float, float] | None = None,
    kernel: str | None = None,
) -> ca.Function:
    """CasADi Function t [TU after jd_ref] -> canonical 6-state of a planet.

    ``ephemeris``: one of :data:`EPHEMERIDES`; for "de421" and "spk", ``span_jd`` = (first, last Julian
    date) the function must hold on (the problem's departure window and longest flight); for "spk",
    ``kernel`` is the path of the SPK kernel.
    """
    t = ca.SX.sym("t")
    jd = jd_ref + t * CANONICAL.time_s / DAY_S
    if ephemeris == "standish":
        r, v = planet_state(name, jd)
    elif ephemeris in ("de421", "spk"):
        from esail_opt.astro import jpl

        if ephemeris == "spk" and not kernel:
            raise ValueError("ephemeris = 'spk' needs the kernel's path")
        source = jpl.DE421 if ephemeris == "de421" else str(kernel)
        r, v = jpl.planet_state_expression(
            name, jd, span_jd if span_jd is not None else (jd_ref, jd_ref + 5000.0), source
        )
    else:
        raise ValueError(f"ephemeris = {ephemeris!r}; allowed: {', '.join(EPHEMERIDES)}")
    return ca.Function(f"{name}_state_{ephemeris}", [t], [_canonical(r, v)])


def body_state_function(elements: OrbitalElements, jd_ref: float, name: str = "body_state") -> ca.Function:
    """CasADi Function t [TU after jd_ref] -> canonical 6-state of a two-body orbit."""
    t = ca.SX.sym("t")
    n = math.sqrt(CANONICAL.mu_m3_s2 / elements.semi_major_axis_m**3)
    m = elements.mean_anomaly_rad + n * ((jd_ref - elements.epoch_jd) * DAY_S + t * CANONICAL.time_s)
    r, v = kepler.elements_to_state(
        elements.semi_major_axis_m,
        elements.eccentricity,
        elements.inclination_rad,
        elements.raan_rad,
        elements.argument_of_perihelion_rad,
        m,
        CANONICAL.mu_m3_s2,
    )
    return ca.Function(name, [t], [_canonical(r, v)])
