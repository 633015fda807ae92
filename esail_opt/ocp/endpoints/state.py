"""A fixed heliocentric state: position and velocity given (3-D).

Departure: the transfer starts there (at ``date`` when given, else at the problem's epoch).
Arrival: the transfer ends there with that velocity. In a plan the target is the state (SI);
the miss is the distance and the velocity difference to it.
"""

from __future__ import annotations

import math

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import ProblemError
from esail_opt.ocp.endpoints.base import Boundary, EndpointKind, si_state
from esail_opt.ocp.schema import DATE, VECTOR3, Key

POSITION = Key("position_au", VECTOR3, "heliocentric ecliptic J2000 position, au (three numbers)", required=True)
VELOCITY = Key("velocity_km_s", VECTOR3, "heliocentric ecliptic J2000 velocity, km/s (three numbers)", required=True)
DATE_KEY = Key("date", DATE, "calendar date of the departure (optional)")
MIN_RADIUS_AU, MAX_RADIUS_AU = 0.05, 1000.0


class FixedState(EndpointKind):
    kind = "state"
    summary = "a fixed heliocentric position_au and velocity_km_s (3-D)"
    frames = ("3d",)
    target_kind = "state"
    target_fields = (("state",), ())

    @classmethod
    def keys(cls, role):
        return (POSITION, VELOCITY, DATE_KEY) if role == "departure" else (POSITION, VELOCITY)

    @classmethod
    def check(cls, values, problem, role, source):
        r_au = math.sqrt(sum(c * c for c in values["position_au"]))
        if not MIN_RADIUS_AU <= r_au <= MAX_RADIUS_AU:
            raise ProblemError(
                f"{source}: {role}.position_au = {list(values['position_au'])!r} is {r_au:.3g} au from "
                f"the Sun; allowed: {MIN_RADIUS_AU:g} to {MAX_RADIUS_AU:g} au"
            )

    def state(self) -> np.ndarray:
        pos = np.array(self["position_au"], dtype=float)
        vel = np.array(self["velocity_km_s"], dtype=float) * 1e3 / CANONICAL.speed_m_s
        return np.concatenate([pos, vel])

    def data(self):
        return self.state()

    def constraint(self, ctx):
        return Boundary.equal(ctx.cartesian - ctx.data)

    def guess_state(self, t_tu, radius_hint):
        return self.state()

    def plan_target(self):
        return {"kind": "state", "state": [float(v) for v in si_state(self.state())]}

    def label(self):
        return "the fixed state"

    @classmethod
    def check_target(cls, target, check):
        x = check.vector("target.state", target["state"], "six finite numbers (m, m/s)", max_size=6)
        if x.size != 6:
            check.bad("target.state", target["state"], "six finite numbers (m, m/s)")

    @classmethod
    def target_state(cls, target, epoch_jd, t_s):
        return np.asarray(target["state"], dtype=float)
