"""How a flight arrives: the target's track, the closest approach and the classes of T&J 2009 Table 2.

Closest approach to the target (Toivanen & Janhunen 2009, Sec. 6): the point of the flight where
the speed relative to the target, divided by the target's escape speed at that distance, is
smallest. Table 2's classes: A (ratio >= 1), B [0.1, 1), C [0.01, 0.1), D [0.001, 0.01),
E (< 0.001) by that ratio, and F: relative speed under 1 m/s. Used by the ensembles
(:mod:`esail_opt.nav.montecarlo`) and the closed-loop guidance (:mod:`esail_opt.nav.guidance`).
"""

from __future__ import annotations

import numpy as np

from esail_opt.astro.ephemeris import planet_body
from esail_opt.nav.flight import EnsembleFlight
from esail_opt.nav.target import target_track  # noqa: F401 -- the track a closest approach is measured on
from esail_opt.ocp.endpoints.base import TargetBody

MARS_GM_M3_S2, MARS_RADIUS_M = planet_body("mars")
CLASS_EDGES = (1.0, 0.1, 0.01, 0.001)
MARS = TargetBody("Mars", MARS_GM_M3_S2, MARS_RADIUS_M)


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
