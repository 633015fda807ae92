"""How a flight arrives: the target's track, the closest approach and the classes of T&J 2009 Table 2.

Closest approach to the target (Toivanen & Janhunen 2009, Sec. 6): the point of the flight where
the speed relative to the target, divided by the target's escape speed at that distance, is
smallest. Table 2's classes: A (ratio >= 1), B [0.1, 1), C [0.01, 0.1), D [0.001, 0.01),
E (< 0.001) by that ratio, and F: relative speed under 1 m/s. A target without a known mass (a small
body of the elements kind, an orbit) has no escape speed: its closest approach is the point of
smallest distance and it has no classes A-E. Arrivals are counted in the target's own radius
(:func:`arrival_body`; :data:`DEFAULT_TARGET_RADIUS_M` where it has none). Used by the ensembles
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
DEFAULT_TARGET_RADIUS_M = 1.0e7  # the radius arrivals at a small body or an orbit are counted in (10,000 km)


def arrival_body(plan, radius_m: float | None = None) -> TargetBody:
    """The body a plan's flights approach, with the radius its arrivals are counted in.

    A planet gives its own mass and radius; a target without a body (an orbit, a small body of
    given elements) has no mass and the radius ``radius_m`` (default :data:`DEFAULT_TARGET_RADIUS_M`).
    ``radius_m`` given for a planet replaces its radius (its mass stays).
    """
    from esail_opt.nav.target import target_body

    if radius_m is not None and not (np.isfinite(radius_m) and radius_m > 0):
        raise ValueError(f"target radius = {radius_m!r} m; allowed: a positive number")
    body = target_body(plan)
    if body is None:
        name = str(plan.target.get("name") or f"{plan.target['kind']} target")
        return TargetBody(name, 0.0, float(radius_m or DEFAULT_TARGET_RADIUS_M))
    return body if radius_m is None else TargetBody(body.name, body.gm_m3_s2, float(radius_m))


def closest_approach(flight: EnsembleFlight, track: np.ndarray, body: TargetBody) -> dict:
    """Per spacecraft: distance (km), relative speed (m/s) and speed / escape speed at closest approach.

    Without a mass (``body.gm_m3_s2`` 0) the closest approach is the nearest point and there is no
    ``escape_ratio``.
    """
    rel = flight.states[:, :6, :] - track.T[:, :, None]
    dist = np.linalg.norm(rel[:, :3], axis=1)
    speed = np.linalg.norm(rel[:, 3:6], axis=1)
    idx = np.arange(dist.shape[1])
    out = {}
    if body.gm_m3_s2 > 0:
        ratio = speed / np.sqrt(2.0 * body.gm_m3_s2 / np.maximum(dist, body.radius_m * 1e-3))
        k = np.argmin(ratio, axis=0)
        out["escape_ratio"] = ratio[k, idx]
    else:
        k = np.argmin(dist, axis=0)
    return {
        "distance_km": dist[k, idx] / 1e3,
        "relative_speed_m_s": speed[k, idx],
        **out,
        "time_days": flight.times_s[k] / 86400.0,
        "final_distance_km": dist[-1] / 1e3,
        "min_distance_km": dist.min(axis=0) / 1e3,
    }


def classify(escape_ratio: np.ndarray | None, relative_speed_m_s: np.ndarray) -> dict:
    """Counts in Table 2's classes A-E (by speed over escape speed) and F (speed < 1 m/s); A-E None without a mass."""
    if escape_ratio is None:
        return {**{k: None for k in "ABCDE"}, "F": int(np.sum(np.asarray(relative_speed_m_s) < 1.0))}
    r = np.asarray(escape_ratio)
    return {
        "A": int(np.sum(r >= 1.0)),
        "B": int(np.sum((r < 1.0) & (r >= 0.1))),
        "C": int(np.sum((r < 0.1) & (r >= 0.01))),
        "D": int(np.sum((r < 0.01) & (r >= 0.001))),
        "E": int(np.sum(r < 0.001)),
        "F": int(np.sum(np.asarray(relative_speed_m_s) < 1.0)),
    }
