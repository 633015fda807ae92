"""Re-planning, beyond Toivanen & Janhunen (2009): re-solve the rest of the transfer when the flight drifts.

The spacecraft flies its plan with the active navigation of Eq. (8) (or open loop, ``mode`` =
"passive"). Once a day the distance from the plan's own reference flight (the plan flown in the
design wind) is checked; when it passes the threshold the
rest of the transfer is re-solved as a minimum-time 3-D rendezvous from the actual state with the
target (for a circle-to-circle plan: the body on the arrival circle at the plan's arrival point),
and the new plan is flown from there, up to ``max_replans`` times. A re-solve that fails keeps the
current plan. Each re-solve costs an optimization, so this mode runs spacecraft one by one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.astro.ephemeris import iso_from_jd
from esail_opt.errors import EsailError
from esail_opt.nav.flight import EnsembleFlight, fly_ensemble, reference_flight
from esail_opt.nav.arrival import target_track
from esail_opt.nav.plan import NavigationPlan, plan_from_solution
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.units import AU_M, DAY_S

HOUR_S = 3600.0


@dataclass
class ReplannedFlight:
    flight: EnsembleFlight  # the stitched flight (one spacecraft), times after the original epoch
    replans: list  # (time_days, deviation_km, new_tf_days or None when the re-solve failed)


def replan_problem(plan: NavigationPlan, state_si: np.ndarray, t_s: float, segments: int = 30):
    """The minimum-time 3-D rendezvous from ``state_si`` at t_s (after the plan epoch) to the plan's target."""
    from esail_opt.ocp.problem import EndpointSpec, Problem, SailSpec, SolverSpec

    date = iso_from_jd(plan.epoch_jd + t_s / DAY_S)
    kind = plan.target["kind"]
    if kind == "circular":
        track = target_track(plan, np.array([t_s]))[:, 0]
        radius = plan.target["radius_m"]
        arrival = EndpointSpec(kind="elements", semi_major_axis_au=radius / AU_M, eccentricity=0.0,
                               mean_anomaly_deg=math.degrees(math.atan2(track[1], track[0])), epoch=date)
    elif kind == "planet":
        arrival = EndpointSpec(kind="body", body=plan.target["name"])
    else:
        raise EsailError(f"re-planning supports circular and planet targets, not {kind!r}")
    sail = plan.sail
    law = sail["law"]
    spec = SailSpec(law=law, characteristic_acceleration_mm_s2=sail["characteristic_acceleration_m_s2"] * 1e3,
                    radial_exponent=sail["radial_exponent"],
                    max_cone_angle_deg=math.degrees(sail.get("max_cone_angle_rad", math.radians(60.0))))
    departure = EndpointSpec(kind="state", position_au=tuple(float(v) for v in state_si[:3] / AU_M),
                             velocity_km_s=tuple(float(v) for v in state_si[3:6] / 1e3), date=date)
    ephemeris = plan.target.get("ephemeris", "standish") if kind == "planet" else "standish"
    return Problem(name=f"{plan.problem}_replan", frame="3d", ephemeris=ephemeris, departure=departure, arrival=arrival, sail=spec,
                   solver=SolverSpec(transcription="radau", segments=segments))


def remainder_guess(problem, plan: NavigationPlan, reference: EnsembleFlight, k: int):
    """The rest of the current plan (its reference flight from step k on) as a guess for the re-solve."""
    from esail_opt.nav.controls import controls_at
    from esail_opt.ocp.guess import Guess
    from esail_opt.ocp.model import build_model

    model = build_model(problem)
    t = reference.times_s[k:]
    x = reference.states[k:, :6, 0].T.copy()
    x[:3] /= CANONICAL.length_m
    x[3:] /= CANONICAL.speed_m_s
    u, on = controls_at(plan, np.minimum(t, plan.t_end_s))
    n_att = model.n_attitude
    att = np.vstack([u[:2], np.zeros((1, u.shape[1]))]) if (plan.planar and n_att == 3) else u[:n_att]
    if not model.is_cone:
        att = att / np.maximum(np.linalg.norm(att, axis=0), 1e-12)
        if model.problem.coasting.allowed:
            att = np.vstack([att, on.astype(float)])
    else:
        att = att * on
    tu = (t - t[0]) / CANONICAL.time_s
    return Guess(float(tu[-1]), 0.0, tu, model.from_cartesian(x), att)


def fly_with_replanning(plan: NavigationPlan, sail: SailInWind, density_m3: np.ndarray, speed_m_s: np.ndarray,
                        threshold_km: float = 1.0e5, max_replans: int = 5, mode: str = "active") -> ReplannedFlight:
    """Fly one spacecraft (hourly wind arrays long enough for the re-planned flight) with re-planning."""
    from esail_opt.ocp.solve import solve

    current, t_offset, hour0 = plan, 0.0, 0
    times, states, volts, replans = [], [], [], []
    for attempt in range(max_replans + 1):
        n_hours = int(math.ceil(current.t_end_s / HOUR_S - 1e-9))
        if hour0 + n_hours > density_m3.shape[0]:
            raise EsailError(f"the wind record is too short for the re-planned flight ({hour0 + n_hours} hours needed)")
        ref = reference_flight(current, sail)
        f = fly_ensemble(current, sail, density_m3[hour0:hour0 + n_hours, None], speed_m_s[hour0:hour0 + n_hours, None],
                         mode, ref.states[:, 6, 0])
        dev_km = np.linalg.norm(f.states[:, :3, 0] - ref.states[:, :3, 0], axis=1) / 1e3
        daily = np.isclose(np.mod(f.times_s, DAY_S), 0.0) & (f.times_s > 0) & (f.times_s < current.t_end_s - DAY_S)
        over = np.flatnonzero(daily & (dev_km > threshold_km))
        k = int(over[0]) if (over.size and attempt < max_replans) else f.times_s.size - 1
        times.append(t_offset + f.times_s[: k + 1])
        states.append(f.states[: k + 1, :, 0])
        volts.append(f.voltage_v[: k + 1, 0])
        if k == f.times_s.size - 1:
            break
        t_now = t_offset + f.times_s[k]
        try:
            problem = replan_problem(plan, f.states[k, :6, 0], t_now)
            new = plan_from_solution(solve(problem, guess=remainder_guess(problem, current, ref, k)))
        except EsailError:
            replans.append((t_now / DAY_S, float(dev_km[k]), None))
            rest = f.times_s.size
            times.append(t_offset + f.times_s[k + 1:rest])
            states.append(f.states[k + 1:rest, :, 0])
            volts.append(f.voltage_v[k + 1:rest, 0])
            break
        replans.append((t_now / DAY_S, float(dev_km[k]), (t_now + new.t_end_s) / DAY_S))
        current = replace(new, epoch_jd=plan.epoch_jd + t_now / DAY_S)
        t_offset, hour0 = t_now, hour0 + int(round(f.times_s[k] / HOUR_S))
    t = np.concatenate(times)
    x = np.concatenate(states)[:, :, None]
    v = np.concatenate(volts)[:, None]
    return ReplannedFlight(EnsembleFlight(t, x, v, np.zeros(1), "replan"), replans)
