"""Escape from the Sun: reach a given asymptotic (hyperbolic excess) speed, anywhere (arrival only).

The constraint at t_f is the two-body energy: v^2 - 2 mu / r >= v_inf^2, with v_inf =
``v_inf_km_s``, the speed the spacecraft keeps at infinity once it coasts (the sail jettisoned or
its thrust negligible). Its minimum time is the least time to an interstellar-precursor cruise
speed. The replay measures the asymptotic speed of the replayed final state and its shortfall
below ``v_inf_km_s`` (judged against ``solver.replay_tol_m_s``); no position is aimed at.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import EsailError
from esail_opt.ocp.endpoints.base import ArrivalMiss, Boundary, EndpointKind, circular_state
from esail_opt.ocp.schema import FLOAT, Key
from esail_opt.units import AU_M, MU_SUN_M3_S2

V_INF = Key(
    "v_inf_km_s",
    FLOAT,
    "the asymptotic speed to reach: the heliocentric hyperbolic excess speed",
    required=True,
    low=0.0,
    high=200.0,
    low_open=True,
)
V_INF_KEY = "asymptotic_speed_km_s"
GUESS_RADIUS_AU = 5.0  # the outbound steering-law guess flies this far before the energy is checked


def asymptotic_speed_m_s(state: np.ndarray) -> float:
    """sqrt(v^2 - 2 mu / r) of a state (m, m/s); 0 when the orbit is still bound."""
    r, v2 = float(np.linalg.norm(state[:3])), float(np.dot(state[3:], state[3:]))
    return math.sqrt(max(0.0, v2 - 2.0 * MU_SUN_M3_S2 / r))


class Escape(EndpointKind):
    kind = "escape"
    summary = "escape the Sun with asymptotic speed v_inf_km_s, anywhere (arrival only)"
    roles = ("arrival",)
    target_kind = "escape"
    target_fields = (("v_inf_m_s",), ())
    guess = "outbound"
    rendezvous_statistics = False

    @classmethod
    def keys(cls, role):
        return (V_INF,)

    @property
    def v_inf(self) -> float:
        return float(self["v_inf_km_s"]) * 1e3 / CANONICAL.speed_m_s

    def data(self):
        return np.array([self.v_inf**2])

    def constraint(self, ctx):
        c = ctx.cartesian
        energy = ca.sumsqr(c[3:6]) - 2.0 / ca.sqrt(ca.sumsqr(c[0:3]))  # mu = 1 (canonical)
        return Boundary(energy - ctx.data[0], (0.0,), (ca.inf,))

    def guess_reached(self):
        v2 = self.v_inf**2
        return lambda c: float(np.dot(c[3:6], c[3:6]) - 2.0 / np.linalg.norm(c[0:3]) - v2)

    def guess_state(self, t_tu, radius_hint):
        return circular_state(GUESS_RADIUS_AU, self.planar)

    def mean_radius_au(self):
        return GUESS_RADIUS_AU

    def report(self, cartesian, t_tu):
        si = np.concatenate([cartesian[:3] * CANONICAL.length_m, cartesian[3:6] * CANONICAL.speed_m_s])
        return {
            V_INF_KEY: asymptotic_speed_m_s(si) / 1e3,
            "arrival_sun_distance_au": float(np.linalg.norm(si[:3])) / AU_M,
        }

    def plan_target(self):
        return {"kind": "escape", "v_inf_m_s": float(self["v_inf_km_s"]) * 1e3}

    def label(self):
        return f"escape at {float(self['v_inf_km_s']):g} km/s"

    @classmethod
    def check_target(cls, target, check):
        if not check.real("target.v_inf_m_s", target["v_inf_m_s"]) > 0:
            check.bad("target.v_inf_m_s", target["v_inf_m_s"], "a positive speed (m/s)")

    @classmethod
    def target_text(cls, target):
        return f"target: escape, asymptotic speed {target['v_inf_m_s'] / 1e3:g} km/s\n  (miss = its shortfall)"

    @classmethod
    def measure_miss(cls, target, epoch_jd, t_s, state):
        v_inf = asymptotic_speed_m_s(state)
        return ArrivalMiss(0.0, max(0.0, target["v_inf_m_s"] - v_inf), extra={V_INF_KEY: v_inf / 1e3})

    @classmethod
    def meets(cls, miss, tolerance):
        return miss.velocity_m_s <= tolerance.velocity_m_s

    @classmethod
    def miss_text(cls, miss):
        return f"asymptotic speed {miss.extra[V_INF_KEY]:.4f} km/s, {miss.velocity_m_s:.4f} m/s short"

    @classmethod
    def tolerance_text(cls, tolerance):
        return f"{tolerance.velocity_m_s:g} m/s of the asymptotic speed"

    @classmethod
    def track(cls, target, plan, times_s):
        raise EsailError("plan target kind 'escape' has no body to approach; Monte Carlo needs a rendezvous target")
