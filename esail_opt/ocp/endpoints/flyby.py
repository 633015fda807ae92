"""A flyby of a planet or a catalogued small body: meet its position at a free or fixed date, with any velocity (arrival only).

The spacecraft must be at the body's heliocentric position at the arrival date (free: minimum time,
or fixed by ``date``); its velocity is free, and the hyperbolic excess speed relative to the body,
v_inf = |v - v_body|, is what the flyby arrives with: the summary reports it as
``arrival_v_inf_km_s``, ``max_v_inf_km_s`` bounds it (an entry probe's heat shield, a capture
budget), and the ``maximum_v_inf`` objective (:mod:`esail_opt.ocp.objectives`) maximises it at a
fixed date. The replay measures the position miss only and reports the replayed v_inf beside it;
the tolerance is ``solver.replay_tol_km``. The body's gravity is not modelled (the heliocentric
patched-conic view of a flyby: the point of closest approach is chosen later, in the B-plane).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.ocp.endpoints.base import ArrivalMiss, Boundary
from esail_opt.ocp.endpoints.body import BODY, Planet
from esail_opt.ocp.endpoints.elements import _ELEMENTS_SI as ELEMENTS_SI
from esail_opt.ocp.endpoints.elements import SmallBody, check_elements, has_elements
from esail_opt.ocp.endpoints.moving import ARRIVAL_DATE
from esail_opt.ocp.schema import FLOAT, Key

MAX_V_INF = Key(
    "max_v_inf_km_s",
    FLOAT,
    "the largest arrival hyperbolic excess speed allowed (absent: any)",
    low=0.0,
    high=200.0,
    low_open=True,
)
V_INF_KEY = "arrival_v_inf_km_s"


class Flyby(Planet):
    kind = "flyby"
    summary = (
        "fly by a planet or small body: its position at the arrival date, any velocity; reports the arrival v_inf (3-D)"
    )
    roles = ("arrival",)
    target_kind = "flyby"
    target_fields = (("name",), ("ephemeris", "kernel", "max_v_inf_m_s") + ELEMENTS_SI)
    quantity_names = ("v_inf_squared",)
    rendezvous = False
    rendezvous_statistics = False
    template_kind = "distance"  # 3-D guesses: the planar template reaches the body's distance, any velocity

    @classmethod
    def keys(cls, role):
        return (BODY, ARRIVAL_DATE, MAX_V_INF)

    @property
    def max_v_inf(self) -> float | None:
        """The bound on v_inf in canonical speed units, or None."""
        v = self.values.get("max_v_inf_km_s")
        return None if v is None else float(v) * 1e3 / CANONICAL.speed_m_s

    def cache_key(self):
        return super().cache_key() + (self.max_v_inf is not None,)

    def data(self):
        bound = [] if self.max_v_inf is None else [self.max_v_inf**2]
        return np.concatenate([super().data(), bound])

    def _relative_velocity(self, ctx):
        return ctx.cartesian[3:6] - self.state_function(ctx.t_ephemeris)[3:6]

    def constraint(self, ctx):
        g = ctx.cartesian[0:3] - self.state_function(ctx.t_ephemeris)[0:3]
        lower, upper = [0.0] * 3, [0.0] * 3
        if self.fixed_arrival:
            g = ca.vertcat(g, ctx.t - ctx.data[0])
            lower, upper = lower + [0.0], upper + [0.0]
        if self.max_v_inf is not None:  # v_inf^2 - bound^2 <= 0, the bound a parameter
            g = ca.vertcat(g, ca.sumsqr(self._relative_velocity(ctx)) - ctx.data[-1])
            lower, upper = lower + [-ca.inf], upper + [0.0]
        return Boundary(g, tuple(lower), tuple(upper))

    def quantities(self, ctx):
        return {"v_inf_squared": ca.sumsqr(self._relative_velocity(ctx))}

    def report(self, cartesian, t_tu):
        return {V_INF_KEY: self.relative_speed_km_s(cartesian, t_tu)}

    def plan_target(self):
        out = {"kind": "flyby", "name": self.name}
        out.update(self.small_body_target() if self.small_body is not None else self.ephemeris_target())
        if self.max_v_inf is not None:
            out["max_v_inf_m_s"] = float(self.values["max_v_inf_km_s"]) * 1e3
        return out

    def label(self):
        return f"{super().label()} flyby"

    @classmethod
    def check_target(cls, target, check):
        if has_elements(target):  # a small body, by the elements the plan carries
            check.text("target.name", target["name"])
            check_elements(target, check)
        else:
            super().check_target(target, check)
        if "max_v_inf_m_s" in target and not check.real("target.max_v_inf_m_s", target["max_v_inf_m_s"]) > 0:
            check.bad("target.max_v_inf_m_s", target["max_v_inf_m_s"], "a positive speed (m/s)")

    @classmethod
    def target_text(cls, target):
        source = (
            "catalogue elements" if has_elements(target) else target.get("kernel", target.get("ephemeris", "standish"))
        )
        return f"target: {target['name'].capitalize()}'s position at t_f (flyby)\n  ({source}; miss = position only)"

    @classmethod
    def target_state(cls, target, epoch_jd, t_s):
        if has_elements(target):
            return SmallBody.target_state(target, epoch_jd, t_s)
        return super().target_state(target, epoch_jd, t_s)

    @classmethod
    def body(cls, target):
        return SmallBody.body(target) if has_elements(target) else super().body(target)

    @classmethod
    def measure_miss(cls, target, epoch_jd, t_s, state):
        x = cls.target_state(target, epoch_jd, t_s)
        v_inf = float(np.linalg.norm(state[3:] - x[3:]))
        excess = max(0.0, v_inf - target["max_v_inf_m_s"]) if "max_v_inf_m_s" in target else 0.0
        return ArrivalMiss(float(np.linalg.norm(state[:3] - x[:3])), excess, extra={V_INF_KEY: v_inf / 1e3})

    @classmethod
    def meets(cls, miss, tolerance):
        return miss.position_m / 1e3 <= tolerance.position_km and miss.velocity_m_s <= tolerance.velocity_m_s

    @classmethod
    def miss_text(cls, miss):
        return f"{miss.position_m / 1e3:.3f} km (position; v_inf {miss.extra[V_INF_KEY]:.4f} km/s)"

    @classmethod
    def tolerance_text(cls, tolerance):
        return f"{tolerance.position_km:g} km (a bounded v_inf: at most {tolerance.velocity_m_s:g} m/s above its bound)"
