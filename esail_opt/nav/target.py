"""The target of a plan, in SI: a circular orbit, a Sun distance, a fixed state or a body's elements.

``target_state(target, t_s)`` gives the target's heliocentric ecliptic J2000 state at t seconds
after the plan's epoch (moving targets only), for arrival misses and closest approaches. A planet
target names its ephemeris (``"ephemeris": "standish"`` or ``"de421"``, the problem's; absent in
older plans, which mean "standish"), so the replay measures the miss against the planet the
optimizer aimed at.
"""

from __future__ import annotations

import math

import numpy as np

from esail_opt.astro.ephemeris import OrbitalElements
from esail_opt.errors import PlanError
from esail_opt.units import AU_M, DAY_S


def target_from_problem(problem, departure_offset_s: float) -> dict:
    """The plan's target dictionary; times refer to the plan epoch (the actual departure)."""
    from esail_opt.ocp.boundary import endpoint_elements, epoch_jd, fixed_state
    from esail_opt.astro.dynamics import CANONICAL

    spec = problem.arrival
    if spec.kind in ("circular", "distance"):
        return {"kind": spec.kind, "radius_m": spec.radius_au * AU_M}
    if spec.kind == "state":
        x = fixed_state(spec)
        return {"kind": "state", "state": [float(v) for v in np.concatenate([x[:3] * CANONICAL.length_m, x[3:] * CANONICAL.speed_m_s])]}
    if spec.kind == "body":
        return {"kind": "planet", "name": spec.body.lower(), "ephemeris": problem.ephemeris}
    el = endpoint_elements(spec, epoch_jd(problem))
    return {
        "kind": "elements",
        "name": spec.body or "small body",
        "semi_major_axis_m": el.semi_major_axis_m,
        "eccentricity": el.eccentricity,
        "inclination_rad": el.inclination_rad,
        "raan_rad": el.raan_rad,
        "argument_of_perihelion_rad": el.argument_of_perihelion_rad,
        "mean_anomaly_rad": el.mean_anomaly_rad,
        "elements_epoch_jd": el.epoch_jd,
    }


def target_elements(target: dict) -> OrbitalElements:
    try:
        return OrbitalElements(
            target["semi_major_axis_m"], target["eccentricity"], target["inclination_rad"], target["raan_rad"],
            target["argument_of_perihelion_rad"], target["mean_anomaly_rad"], target["elements_epoch_jd"],
        )
    except KeyError as exc:
        raise PlanError(f"plan: field 'target.{exc.args[0]}' is missing; an 'elements' target needs all six elements and their epoch") from exc


def target_state(target: dict, epoch_jd: float, t_s: float) -> np.ndarray:
    """Target state (m, m/s) at t_s seconds after the plan epoch (elements and state targets)."""
    if target["kind"] == "state":
        return np.asarray(target["state"], dtype=float)
    if target["kind"] == "planet":
        # the plan's ephemeris (plans written before the field existed used Standish's elements)
        if target.get("ephemeris", "standish") == "de421":
            from esail_opt.astro.jpl import planet_state
        else:
            from esail_opt.astro.ephemeris import planet_state

        r, v = planet_state(target["name"], epoch_jd + t_s / DAY_S)
        return np.concatenate([r, v])
    if target["kind"] != "elements":
        raise PlanError(f"plan: target kind {target['kind']!r} has no state of its own")
    r, v = target_elements(target).state(epoch_jd + t_s / DAY_S)
    return np.concatenate([r, v])


def arrival_miss(target: dict, epoch_jd: float, t_s: float, state: np.ndarray) -> tuple[float, float]:
    """Position (m) and velocity (m/s) miss of ``state`` against the target at ``t_s``.

    For a circular-orbit target the miss is measured to the circular orbit through the arrival
    point: radius error and the velocity error against the circular velocity there; for a
    distance target only the radius counts.
    """
    pos, vel = state[:3], state[3:]
    r = float(np.linalg.norm(pos))
    if target["kind"] == "distance":
        return abs(r - target["radius_m"]), 0.0
    if target["kind"] == "circular":
        from esail_opt.units import MU_SUN_M3_S2

        radius = target["radius_m"]
        h = np.cross(pos, vel)
        t_hat = np.cross(h / np.linalg.norm(h), pos / r)
        v_circ = math.sqrt(MU_SUN_M3_S2 / radius) * t_hat
        return abs(r - radius), float(np.linalg.norm(vel - v_circ))
    x = target_state(target, epoch_jd, t_s)
    return float(np.linalg.norm(pos - x[:3])), float(np.linalg.norm(vel - x[3:]))
