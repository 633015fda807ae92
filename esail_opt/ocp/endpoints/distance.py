"""A Sun distance to reach, with any velocity (outbound missions: the heliopause, an escape radius).

Arrival only. The constraint is |r| = radius_au at t_f. A replayed plan reaches the distance at some
time: its miss is the arrival-time error (the distance still to go over the radial speed), judged
against ``solver.replay_tol_days``; there is no body to approach.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from esail_opt.errors import EsailError
from esail_opt.ocp.endpoints.base import ArrivalMiss, Boundary, time_to_radius_days
from esail_opt.ocp.endpoints.radius import RadiusEndpoint, radius_key
from esail_opt.units import AU_M

RADIUS = radius_key("Sun distance to reach")


class SunDistance(RadiusEndpoint):
    kind = "distance"
    summary = "reach Sun distance radius_au, any velocity (arrival only)"
    roles = ("arrival",)
    target_kind = "distance"
    guess = "outbound"  # flown out by simple steering laws (esail_opt.ocp.guess.outbound_guesses)

    @classmethod
    def keys(cls, role):
        return (RADIUS,)

    def constraint(self, ctx):
        if ctx.planar:
            return Boundary.equal(ctx.x[0] - ctx.data[0])
        return Boundary.equal(ca.sumsqr(ctx.cartesian[0:3]) - ctx.data[0] ** 2)

    def label(self):
        return f"Sun distance {self.radius:g} au"

    @classmethod
    def target_text(cls, target):
        return f"target: Sun distance {target['radius_m'] / AU_M:g} au\n  (miss = radius error only)"

    @classmethod
    def measure_miss(cls, target, epoch_jd, t_s, state):
        r = float(np.linalg.norm(state[:3]))
        return ArrivalMiss(abs(r - target["radius_m"]), 0.0, time_to_radius_days(state, target["radius_m"]))

    @classmethod
    def meets(cls, miss, tolerance):
        return abs(miss.time_days) <= tolerance.arrival_days

    @classmethod
    def tolerance_text(cls, tolerance):
        return f"{tolerance.arrival_days:g} days of the planned arrival"

    @classmethod
    def track(cls, target, plan, times_s):
        raise EsailError("plan target kind 'distance' has no body to approach; Monte Carlo needs a rendezvous target")
