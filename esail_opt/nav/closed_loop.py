"""Closed-loop flights: onboard navigation, daily re-solves of the rest of the transfer, a voltage servo.

Many spacecraft fly at once, each with its own wind (hourly arrays), navigation noise and commands:

* **inner loop** (every step): the power unit sets the tether voltage so that the accelerometer
  measures the commanded thrust ratio |w| (:class:`~esail_opt.nav.sail_in_wind.SailInWind`: the
  thrust ratio at V0 in the hour's wind, power-limited by T&J 2009 Eq. 7, is what is available);
  when the wind cannot give it, the voltage sits at V0 and the thrust falls short. The attitude
  points the thrust along w (the cone model's direction);
* **outer loop** (at every guidance boundary, :mod:`esail_opt.nav.guidance`): the onboard estimate
  (:mod:`esail_opt.nav.navigation_model`) gives the predicted arrival miss of the current commands;
  the rest of the transfer is re-solved when a cadence has passed, when the predicted miss passes a
  threshold, and at every boundary of the end game.

The truth is the same hourly RK4 as the other ensembles (:mod:`esail_opt.nav.flight`), with the
physics layer's thrust law, flown to the plan's arrival date (the rendezvous is at a fixed date).
The commands hold from one guidance boundary to the next, so the hours between two boundaries are
flown in one call (the step, mapped over the spacecraft, accumulated over the block's steps with
``mapaccum``): about 600 calls instead of 14,000 for earth_mars, the same numbers bit for bit
(a truth step costs 3.8 us per spacecraft in CasADi's interpreter; 50 spacecraft flew in 6.8 s
instead of 9.0 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL, rk4_step
from esail_opt.astro.sail_dynamics import sail_rhs
from esail_opt.errors import PhysicalRangeError, PlanError
from esail_opt.nav.flight import EnsembleFlight
from esail_opt.nav.guidance import Guidance, build_guidance, miss_size
from esail_opt.nav.navigation_model import NavigationModel
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.physics.baseline import DESIGN_WIND
from esail_opt.physics.sail_thrust import SailThrust
from esail_opt.units import DAY_S

HOUR_S = 3600.0


@dataclass(frozen=True)
class GuidanceSettings:
    """When the outer loop re-solves, and how much of the sail's thrust it may command.

    ``cap_fraction``: the commands stay below this fraction of the thrust the sail gives at V0 in
    the design wind, so that the wind of most hours can deliver them (at 40 kV and margin 1, 0.6
    gives a cap of 1.2 times the plan's a_c; the OMNI2 hours give less than that at V0 in about
    2 % of the hours). Commanding up to the full design-wind thrust (1.0) left 12 of 100 OMNI2
    launches outside 1 Mars radius or above 5 m/s, 0.75 one, 0.6 none
    (``benchmarks/closed_loop.py``): late corrections that the wind could not deliver.

    The cadence and thresholds: re-solving weekly and at a predicted miss of 1,000 km or 1 m/s gave
    the same arrivals (98 of 100 within 1 Mars radius at under 5 m/s) in 1.6 times the wall time.
    """

    cadence_days: float = 14.0  # re-solve at least this often
    threshold_km: float = 1e4  # ... and when the predicted arrival miss passes this (position)
    threshold_m_s: float = 2.0  # ... or this (velocity)
    endgame_days: float = 20.0  # re-solve at every boundary in the last days
    cap_fraction: float = 0.6  # commands |w| <= cap_fraction x (thrust ratio at V0 in the design wind)

    def __post_init__(self) -> None:
        for name, lo, hi in (("cadence_days", 1e-3, 1e4), ("threshold_km", 0.0, 1e9), ("threshold_m_s", 0.0, 1e5),
                             ("endgame_days", 0.0, 1e4), ("cap_fraction", 1e-3, 1.0)):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise PhysicalRangeError(f"guidance: {name} = {v!r} is out of range; allowed: [{lo}, {hi}]")


@dataclass
class ClosedLoopFlights:
    """The flights, with what the guidance did per spacecraft."""

    flight: EnsembleFlight
    replans: np.ndarray  # (n,) re-solves adopted
    replan_failures: np.ndarray  # (n,) re-solves that did not reach the acceptance
    use: dict = field(default_factory=dict)  # per spacecraft: voltage and attitude against their limits


def _truth_step(thrust: SailThrust, sail: SailInWind) -> ca.Function:
    """One RK4 step of one spacecraft with the voltage servo: (z, w, density, speed, h) -> (z_next, saturated)."""
    z, w = ca.SX.sym("z", 7), ca.SX.sym("w", 3)
    density, speed, h = ca.SX.sym("density"), ca.SX.sym("speed"), ca.SX.sym("h")
    wanted = ca.sqrt(ca.dot(w, w) + 1e-30)
    available = sail.thrust_ratio(sail.max_voltage_v, density, speed)
    factor = ca.fmin(1.0, available / wanted)  # the servo reaches |w|, or V0 falls short

    def f(y):
        rhs, acc = sail_rhs(thrust, y[0:6], w, thrust_ratio=factor)
        return ca.vertcat(rhs, ca.norm_2(acc))

    z_next = rk4_step(f, z, h)
    saturated = ca.if_else(wanted > 1e-9, ca.if_else(available < wanted, 1.0, 0.0), 0.0)
    return ca.Function("closed_loop_step", [z, w, density, speed, h], [z_next, saturated])


def voltage_for_ratio(sail: SailInWind, ratio: np.ndarray, density_m3: np.ndarray, speed_m_s: np.ndarray) -> np.ndarray:
    """The voltage (V) that gives thrust ratio ``ratio`` in a wind (V0 where it cannot; 0 for ratio 0), by bisection."""
    v0 = sail.max_voltage_v
    lo, hi = np.full(np.shape(ratio), 600.0), np.full(np.shape(ratio), v0)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        low = sail.thrust_ratio(mid, density_m3, speed_m_s) < ratio
        lo, hi = np.where(low, mid, lo), np.where(low, hi, mid)
    v = 0.5 * (lo + hi)
    v = np.where(sail.thrust_ratio(v0, density_m3, speed_m_s) <= ratio, v0, v)
    return np.where(np.asarray(ratio) <= 1e-9, 0.0, v)


def fly_closed_loop(plan: NavigationPlan, sail: SailInWind, density_m3: np.ndarray, speed_m_s: np.ndarray,
                    seeds: list, settings: GuidanceSettings = GuidanceSettings(),
                    navigation: NavigationModel = NavigationModel(), start_hours: np.ndarray | None = None,
                    guidance: Guidance | None = None) -> ClosedLoopFlights:
    """Fly ``plan`` closed loop with one spacecraft per column of the hourly wind arrays (n_hours, n_craft).

    ``seeds`` (one per spacecraft, e.g. [ensemble seed, member index]) draw each spacecraft's
    navigation noise, so a spacecraft flies the same whatever chunk it is flown in.
    """
    density_m3 = np.atleast_2d(np.asarray(density_m3, dtype=float))
    speed_m_s = np.atleast_2d(np.asarray(speed_m_s, dtype=float))
    n_hours = int(math.ceil(plan.t_end_s / HOUR_S - 1e-9))
    n_craft = density_m3.shape[1]
    if density_m3.shape[0] < n_hours or density_m3.shape != speed_m_s.shape or len(seeds) != n_craft:
        raise PlanError(f"wind arrays of shape {density_m3.shape} / {speed_m_s.shape} and {len(seeds)} seeds do not "
                        f"cover the plan's {n_hours} hours for every spacecraft")
    ratio_v0 = float(sail.thrust_ratio(sail.max_voltage_v, DESIGN_WIND.density_m3, DESIGN_WIND.speed_m_s))
    g = guidance or build_guidance(plan, settings.cap_fraction * ratio_v0)
    largest = float(np.max(np.linalg.norm(g.reference_commands, axis=0)))
    if largest > g.cap * (1 + 1e-9):
        raise PlanError(f"guidance: the plan commands up to {largest:.3f} of its a_c, above the cap {g.cap:.3f} "
                        f"(cap_fraction {settings.cap_fraction:g} x the thrust ratio {ratio_v0:.3f} at V0 in the design "
                        f"wind); allowed: a sail margin of at least {largest / settings.cap_fraction - 1:.2f} (--margin), or a "
                        f"larger GuidanceSettings.cap_fraction")
    grid = g.grid_s
    t = np.unique(np.concatenate([np.arange(0.0, plan.t_end_s, HOUR_S), grid]))
    t = t[np.concatenate([[True], np.diff(t) > 1e-6])]
    decision_step = {int(np.argmin(np.abs(t - tb))): j for j, tb in enumerate(grid[:-1])}
    hour = np.minimum((t[:-1] // HOUR_S).astype(int), n_hours - 1)
    h_tu = np.diff(t) / CANONICAL.time_s

    draws = [navigation.draw(np.random.default_rng(s), plan.t_end_s) for s in seeds]
    fix_noise = np.stack([d[0] for d in draws], axis=2)
    bias = np.stack([d[1] for d in draws], axis=1)
    scale = np.array([CANONICAL.length_m] * 3 + [CANONICAL.speed_m_s] * 3)[:, None]

    step = _truth_step(g.thrust, sail).map(n_craft)
    flights_of = {}  # steps between two decisions -> the step accumulated over them (one call per block)
    starts = sorted(k for k in set(decision_step) | {0} if k < t.size - 1)
    block_end = dict(zip(starts, starts[1:] + [t.size - 1]))
    z = np.zeros((7, n_craft))
    z[:6] = g.reference_states[:, :1]
    states = np.empty((t.size, 7, n_craft))
    states[0] = z
    commands_norm = np.zeros((t.size - 1, n_craft))
    saturated = np.zeros((t.size - 1, n_craft))
    corrections = np.zeros((3, g.n_segments, n_craft))
    multipliers = np.zeros((6, n_craft))  # of the last adopted re-solve: its warm start
    replans = np.zeros(n_craft, dtype=int)
    failures = np.zeros(n_craft, dtype=int)
    last_replan = np.full(n_craft, -np.inf)
    max_cone = np.zeros(n_craft)
    w, w_norm = np.zeros((3, n_craft)), np.zeros(n_craft)
    for k in starts:
        j = decision_step.get(k)
        if j is not None:
            estimate = z[:6] + navigation.estimation_error(t[k], fix_noise, bias) / scale
            dx = estimate - g.reference_states[:, j:j + 1]
            miss = g.predicted_miss(j, dx, corrections)
            km = np.linalg.norm(miss[:3], axis=0) * CANONICAL.length_m / 1e3
            m_s = np.linalg.norm(miss[3:], axis=0) * CANONICAL.speed_m_s
            due = ((t[k] - last_replan >= settings.cadence_days * DAY_S - 1.0) | (km > settings.threshold_km)
                   | (m_s > settings.threshold_m_s) | (t[k] >= plan.t_end_s - settings.endgame_days * DAY_S))
            if due.any():
                idx = np.flatnonzero(due)
                new, new_miss, lam = g.resolve(j, dx[:, idx], corrections[:, :, idx], multipliers[:, idx])
                ok = g.acceptable(new_miss)
                adopt = miss_size(new_miss) < miss_size(miss[:, idx])  # else the current commands are kept
                corrections[:, :, idx[adopt]] = new[:, :, adopt]
                multipliers[:, idx[adopt]] = lam[:, adopt]
                replans[idx] += 1
                failures[idx[~ok]] += 1
                last_replan[idx] = t[k]
            w = g.reference_commands[:, j:j + 1] + corrections[:, j, :]
            w = g.project(w)
            w_norm = np.linalg.norm(w, axis=0)  # held until the next boundary
            cone = np.degrees(np.arctan2(np.hypot(w[1], w[2]), np.maximum(w[0], 1e-300)))
            max_cone = np.maximum(max_cone, np.where(w_norm > 1e-9, cone, 0.0))
        # the commands hold until the next decision: the truth flies that block of steps in one call
        end = block_end[k]
        n = end - k
        fly = flights_of.get(n)
        if fly is None:
            fly = flights_of[n] = step.mapaccum(n)
        hours = hour[k:end]
        # every input step-major, (1 or 3, n steps x n_craft): the step length too, per spacecraft
        z_all, sat = fly(z, np.tile(w, (1, n)), density_m3[hours].reshape(1, -1), speed_m_s[hours].reshape(1, -1),
                         np.repeat(h_tu[k:end], n_craft)[None, :])
        states[k + 1:end + 1] = np.asarray(z_all).reshape(7, n, n_craft).transpose(1, 0, 2)
        z = states[end]
        commands_norm[k:end] = w_norm
        saturated[k:end] = np.asarray(sat).reshape(n, n_craft)
    states[:, :3] *= CANONICAL.length_m
    states[:, 3:] *= CANONICAL.speed_m_s
    use = _use(sail, g, t, hour, commands_norm, saturated, density_m3, speed_m_s, max_cone)
    unrecorded = np.full((t.size, n_craft), np.nan)  # the voltage is found daily, in ``use``, not at every step
    flight = EnsembleFlight(t, states, unrecorded, np.zeros(n_craft) if start_hours is None else
                            np.asarray(start_hours), "replan", None, sail.max_voltage_v, plan.t_end_s)
    return ClosedLoopFlights(flight, replans, failures, use)


def _use(sail, g, t, hour, commands_norm, saturated, density, speed, max_cone) -> dict:
    """Voltage and attitude against their limits, per spacecraft, over the plan's thrust arcs.

    The thrust arcs are the guidance segments whose reference command is not zero (a coast of the
    plan stays a coast); the voltage that gives the commanded thrust is found once a day.
    """
    segment = np.clip(np.searchsorted(g.grid_s, t[:-1], side="right") - 1, 0, g.n_segments - 1)
    arcs = (np.linalg.norm(g.reference_commands, axis=0) > 1e-9)[segment][:, None]
    weight = np.diff(t)[:, None] * arcs
    total = np.maximum(weight.sum(axis=0), 1e-300)
    daily = np.arange(0, t.size - 1, 24)
    volts = voltage_for_ratio(sail, commands_norm[daily], density[hour[daily]], speed[hour[daily]])
    in_arcs = np.broadcast_to(arcs[daily], volts.shape)
    mean_v = np.sum(volts * in_arcs, axis=0) / np.maximum(in_arcs.sum(axis=0), 1) / sail.max_voltage_v
    return {
        "fraction_at_max_voltage": np.sum(weight * saturated, axis=0) / total,
        "fraction_at_zero_voltage": np.sum(weight * (commands_norm <= 1e-9), axis=0) / total,
        "mean_voltage_fraction": mean_v,
        "mean_command_fraction_of_cap": np.sum(weight * commands_norm, axis=0) / total / g.cap,
        "max_cone_angle_deg": max_cone,
        "cone_limit_deg": np.full(max_cone.shape, math.degrees(math.acos(g.cos_cone))),
    }


__all__ = ["ClosedLoopFlights", "GuidanceSettings", "fly_closed_loop", "voltage_for_ratio"]
