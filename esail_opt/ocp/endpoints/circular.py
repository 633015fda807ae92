"""A circular ecliptic orbit of a given radius, its phase free (the circle-to-circle benchmarks).

Departure: the spacecraft leaves the circle at longitude 0 (planar: the polar state (r, 0, 0, v_c);
3-D: (r, 0, 0) with the circular velocity along +y). Arrival: it ends on the circle with the
circular velocity, anywhere on it (planar: r, v_r = 0, v_theta = v_c; 3-D: |r|, r . v = 0,
|v| = v_c and in the ecliptic). In a plan the target is the circle; the replay's miss is the radius
error and the velocity error against the circular velocity at the arrival point; the ensembles
approach a body on the circle at the plan's arrival point (the circle read as a rendezvous), the
planet whose mean orbit it is where one is within 1 %.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from esail_opt.ocp.endpoints.base import (
    ArrivalMiss,
    Boundary,
    BoundaryContext,
    TargetBody,
    circular_state,
    circular_velocity_miss,
)
from esail_opt.ocp.endpoints.radius import RadiusEndpoint, radius_key
from esail_opt.ocp.schema import DATE, Key
from esail_opt.units import AU_M, MU_SUN_M3_S2

RADIUS = radius_key("radius of the circular orbit")
DATE_KEY = Key("date", DATE, "calendar date of the departure (optional: dates the problem's figures and epoch)")


class CircularOrbit(RadiusEndpoint):
    kind = "circular"
    summary = "a circular ecliptic orbit of radius_au, phase free"
    target_kind = "circular"

    @classmethod
    def keys(cls, role):
        return (RADIUS, DATE_KEY) if role == "departure" else (RADIUS,)

    def data(self):
        return circular_state(self.radius, self.planar) if self.role == "departure" else super().data()

    def constraint(self, ctx: BoundaryContext) -> Boundary:
        if self.role == "departure":
            return Boundary.equal((ctx.x if ctx.planar else ctx.cartesian) - ctx.data)
        r1 = ctx.data[0]
        if ctx.planar:
            x = ctx.x
            return Boundary.equal(ca.vertcat(x[0] - r1, x[2], x[3] - 1.0 / ca.sqrt(r1)))
        pos, vel = ctx.cartesian[0:3], ctx.cartesian[3:6]
        return Boundary.equal(
            ca.vertcat(ca.sumsqr(pos) - r1**2, ca.dot(pos, vel), ca.sumsqr(vel) - 1.0 / r1, pos[2], vel[2])
        )

    def label(self):
        planet = planet_for_radius(self.radius)
        return f"{planet.capitalize()} orbit ({self.radius:g} au)" if planet else f"circular orbit ({self.radius:g} au)"

    @classmethod
    def target_text(cls, target):
        return (
            f"target: circular orbit {target['radius_m'] / AU_M:.3f} au, phase free:\n"
            "  miss = radius error and velocity error\n  against the circular velocity"
        )

    @classmethod
    def measure_miss(cls, target, epoch_jd, t_s, state):
        return ArrivalMiss(*circular_velocity_miss(state, target["radius_m"]))

    @classmethod
    def track(cls, target, plan, times_s):
        _, nominal = plan.nominal()
        arrival = nominal[:, -1]
        radius = target["radius_m"]
        lon0 = math.atan2(arrival[1], arrival[0])
        n = math.sqrt(MU_SUN_M3_S2 / radius**3)
        lon = lon0 + n * (np.asarray(times_s) - plan.t_end_s)
        v = math.sqrt(MU_SUN_M3_S2 / radius)
        zero = np.zeros_like(lon)
        return np.vstack([radius * np.cos(lon), radius * np.sin(lon), zero, -v * np.sin(lon), v * np.cos(lon), zero])

    @classmethod
    def body(cls, target):
        from esail_opt.astro.ephemeris import planet_body

        planet = planet_for_radius(target["radius_m"] / AU_M)
        return None if planet is None else TargetBody(planet.capitalize(), *planet_body(planet))


def planet_for_radius(radius_au: float) -> str | None:
    """The planet whose mean semi-major axis is within 1 % of ``radius_au`` (None if none is)."""
    from esail_opt.astro.ephemeris import J2000_JD, PLANETS, planet_mean_elements

    for name in PLANETS:
        a_au = planet_mean_elements(name, J2000_JD)[0] / AU_M
        if abs(a_au - radius_au) < 0.01 * a_au:
            return name
    return None
