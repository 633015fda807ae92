"""How a flight arrives: the target's track, the closest approach and the classes of T&J 2009 Table 2.

Closest approach to the target (Toivanen & Janhunen 2009, Sec. 6): the point of the flight where
the speed relative to the target, divided by the target's escape speed at that distance, is
smallest. Table 2's classes: A (ratio >= 1), B [0.1, 1), C [0.01, 0.1), D [0.001, 0.01),
E (< 0.001) by that ratio, and F: relative speed under 1 m/s. Used by the ensembles
(:mod:`esail_opt.nav.montecarlo`) and the closed-loop guidance (:mod:`esail_opt.nav.guidance`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.errors import EsailError
from esail_opt.nav.flight import EnsembleFlight
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.target import target_state
from esail_opt.units import MU_SUN_M3_S2

MARS_GM_M3_S2 = 4.282837e13
MARS_RADIUS_M = 3389.5e3
CLASS_EDGES = (1.0, 0.1, 0.01, 0.001)


@dataclass(frozen=True)
class TargetBody:
    """Gravity and size of the body a plan aims at (Mars by default)."""

    name: str = "Mars"
    gm_m3_s2: float = MARS_GM_M3_S2
    radius_m: float = MARS_RADIUS_M


def target_track(plan: NavigationPlan, times_s: np.ndarray) -> np.ndarray:
    """Target states (6, n) at times after the plan epoch.

    A circular-orbit target is a body on that circle at the plan's arrival point at arrival (the
    reading of the circle-to-circle plan as a rendezvous); planets and small bodies come from the
    plan's target.
    """
    kind = plan.target["kind"]
    if kind in ("planet", "elements", "state"):
        return np.column_stack([target_state(plan.target, plan.epoch_jd, t) for t in times_s])
    if kind != "circular":
        raise EsailError(f"plan target kind {kind!r} has no body to approach; Monte Carlo needs a rendezvous target")
    _, nominal = plan.nominal()
    arrival = nominal[:, -1]
    radius = plan.target["radius_m"]
    lon0 = math.atan2(arrival[1], arrival[0])
    n = math.sqrt(MU_SUN_M3_S2 / radius**3)
    lon = lon0 + n * (np.asarray(times_s) - plan.t_end_s)
    v = math.sqrt(MU_SUN_M3_S2 / radius)
    zero = np.zeros_like(lon)
    return np.vstack([radius * np.cos(lon), radius * np.sin(lon), zero, -v * np.sin(lon), v * np.cos(lon), zero])


def closest_approach(flight: EnsembleFlight, track: np.ndarray, body: TargetBody) -> dict:
    """Per spacecraft: distance (km), relative speed (m/s) and speed / escape speed at closest approach."""
    rel = flight.states[:, :6, :] - track.T[:, :, None]
    dist = np.linalg.norm(rel[:, :3], axis=1)
    speed = np.linalg.norm(rel[:, 3:6], axis=1)
    ratio = speed / np.sqrt(2.0 * body.gm_m3_s2 / np.maximum(dist, body.radius_m * 1e-3))
    k = np.argmin(ratio, axis=0)
    idx = np.arange(dist.shape[1])
    return {
        "distance_km": dist[k, idx] / 1e3,
        "relative_speed_m_s": speed[k, idx],
        "escape_ratio": ratio[k, idx],
        "time_days": flight.times_s[k] / 86400.0,
        "final_distance_km": dist[-1] / 1e3,
        "min_distance_km": dist.min(axis=0) / 1e3,
    }


def classify(escape_ratio: np.ndarray, relative_speed_m_s: np.ndarray) -> dict:
    """Counts in Table 2's classes A-E (by speed over escape speed) and F (speed < 1 m/s)."""
    r = np.asarray(escape_ratio)
    return {
        "A": int(np.sum(r >= 1.0)),
        "B": int(np.sum((r < 1.0) & (r >= 0.1))),
        "C": int(np.sum((r < 0.1) & (r >= 0.01))),
        "D": int(np.sum((r < 0.01) & (r >= 0.001))),
        "E": int(np.sum(r < 0.001)),
        "F": int(np.sum(np.asarray(relative_speed_m_s) < 1.0)),
    }
