"""A Sun distance to reach, with any velocity or at least a given speed (the heliopause, an escape radius).

Arrival only. The constraint is |r| = radius_au at t_f, and with ``min_speed_km_s`` also |v| >= that
speed there. A replayed plan reaches the distance at some time: its miss is the arrival-time error
(the distance still to go over the radial speed), judged against ``solver.replay_tol_days``, and the
speed's shortfall below the floor, judged against ``solver.replay_tol_m_s``; there is no body to
approach.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import EsailError
from esail_opt.ocp.endpoints.base import ArrivalMiss, Boundary, time_to_radius_days
from esail_opt.ocp.endpoints.radius import RadiusEndpoint, radius_key
from esail_opt.ocp.schema import FLOAT, Key
from esail_opt.units import AU_M

RADIUS = radius_key("Sun distance to reach")
MIN_SPEED = Key(
    "min_speed_km_s",
    FLOAT,
    "the least heliocentric speed at that distance (absent: any)",
    low=0.0,
    high=500.0,
    low_open=True,
)
SPEED_KEY = "arrival_speed_km_s"


class SunDistance(RadiusEndpoint):
    kind = "distance"
    summary = "reach Sun distance radius_au, any velocity (arrival only)"
    roles = ("arrival",)
    target_kind = "distance"
    guess = "outbound"  # flown out by simple steering laws (esail_opt.ocp.guess.outbound_guesses)

    target_fields = (("radius_m",), ("min_speed_m_s",))

    @classmethod
    def keys(cls, role):
        return (RADIUS, MIN_SPEED)

    @property
    def min_speed(self) -> float | None:
        v = self.values.get("min_speed_km_s")
        return None if v is None else float(v) * 1e3 / CANONICAL.speed_m_s

    def data(self):
        return np.concatenate([super().data(), [] if self.min_speed is None else [self.min_speed**2]])

    def cache_key(self):
        return super().cache_key() + (self.min_speed is not None,)

    def constraint(self, ctx):
        at = ctx.x[0] - ctx.data[0] if ctx.planar else ca.sumsqr(ctx.cartesian[0:3]) - ctx.data[0] ** 2
        if self.min_speed is None:
            return Boundary.equal(at)
        floor = ca.sumsqr(ctx.cartesian[3:6]) - ctx.data[1]  # |v|^2 >= floor^2
        return Boundary(ca.vertcat(at, floor), (0.0, 0.0), (0.0, ca.inf))

    def report(self, cartesian, t_tu):
        return {SPEED_KEY: float(np.linalg.norm(cartesian[3:6])) * CANONICAL.speed_m_s / 1e3}

    def plan_target(self):
        out = super().plan_target()
        if self.min_speed is not None:
            out["min_speed_m_s"] = float(self.values["min_speed_km_s"]) * 1e3
        return out

    def label(self):
        return f"Sun distance {self.radius:g} au"

    @classmethod
    def target_text(cls, target):
        return f"target: Sun distance {target['radius_m'] / AU_M:g} au\n  (miss = radius error only)"

    @classmethod
    def measure_miss(cls, target, epoch_jd, t_s, state):
        r = float(np.linalg.norm(state[:3]))
        speed = float(np.linalg.norm(state[3:]))
        shortfall = max(0.0, target["min_speed_m_s"] - speed) if "min_speed_m_s" in target else 0.0
        return ArrivalMiss(
            abs(r - target["radius_m"]),
            shortfall,
            time_to_radius_days(state, target["radius_m"]),
            {SPEED_KEY: speed / 1e3},
        )

    @classmethod
    def meets(cls, miss, tolerance):
        return abs(miss.time_days) <= tolerance.arrival_days and miss.velocity_m_s <= tolerance.velocity_m_s

    @classmethod
    def tolerance_text(cls, tolerance):
        return f"{tolerance.arrival_days:g} days of the planned arrival"

    @classmethod
    def miss_text(cls, miss):
        return f"{miss.time_days:+.2f} days of arrival time (speed {miss.extra[SPEED_KEY]:.4f} km/s)"

    @classmethod
    def check_target(cls, target, check):
        super().check_target(target, check)
        if "min_speed_m_s" in target and not check.real("target.min_speed_m_s", target["min_speed_m_s"]) > 0:
            check.bad("target.min_speed_m_s", target["min_speed_m_s"], "a positive speed (m/s)")

    @classmethod
    def track(cls, target, plan, times_s):
        raise EsailError("plan target kind 'distance' has no body to approach; Monte Carlo needs a rendezvous target")
