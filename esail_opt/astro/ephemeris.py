"""Embedded ephemerides: circular orbits, the planets' mean elements, small bodies from elements.

Planets follow the Keplerian elements and rates of E. M. Standish (JPL), *Keplerian Elements for
Approximate Positions of the Major Planets*, Table 1 (1800-2050 AD, mean ecliptic and equinox of
J2000): errors of tens of arcseconds and a few 10^4 km for the inner planets, ample for transfer
design and no download needed. States are heliocentric ecliptic J2000, SI (m, m/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from esail_opt.astro import kepler
from esail_opt.errors import ProblemError
from esail_opt.units import AU_M, DAY_S, MU_SUN_M3_S2

J2000_JD = 2451545.0

# a [au], e, I [deg], L [deg], long. perihelion [deg], long. node [deg]; then rates per Julian century.
_STANDISH_TABLE1 = {
    "mercury": (
        (0.38709927, 0.20563593, 7.00497902, 252.25032350, 77.45779628, 48.33076593),
        (0.00000037, 0.00001906, -0.00594749, 149472.67411175, 0.16047689, -0.12534081),
    ),
    "venus": (
        (0.72333566, 0.00677672, 3.39467605, 181.97909950, 131.60246718, 76.67984255),
        (0.00000390, -0.00004107, -0.00078890, 58517.81538729, 0.00268329, -0.27769418),
    ),
    "earth": (
        (1.00000261, 0.01671123, -0.00001531, 100.46457166, 102.93768193, 0.0),
        (0.00000562, -0.00004392, -0.01294668, 35999.37244981, 0.32327364, 0.0),
    ),
    "mars": (
        (1.52371034, 0.09339410, 1.84969142, -4.55343205, -23.94362959, 49.55953891),
        (0.00001847, 0.00007882, -0.00813131, 19140.30268499, 0.44441088, -0.29257343),
    ),
    "jupiter": (
        (5.20288700, 0.04838624, 1.30439695, 34.39644051, 14.72847983, 100.47390909),
        (-0.00011607, -0.00013253, -0.00183714, 3034.74612775, 0.21252668, 0.20469106),
    ),
    "saturn": (
        (9.53667594, 0.05386179, 2.48599187, 49.95424423, 92.59887831, 113.66242448),
        (-0.00125060, -0.00050991, 0.00193609, 1222.49362201, -0.41897216, -0.28867794),
    ),
    "uranus": (
        (19.18916464, 0.04725744, 0.77263783, 313.23810451, 170.95427630, 74.01692503),
        (-0.00196176, -0.00004397, -0.00242939, 428.48202785, 0.40805281, 0.04240589),
    ),
    "neptune": (
        (30.06992276, 0.00859048, 1.77004347, -55.12002969, 44.96476227, 131.78422574),
        (0.00026291, 0.00005105, 0.00035372, 218.45945325, -0.32241464, -0.00508664),
    ),
}
PLANETS = tuple(_STANDISH_TABLE1)
# Gravitational parameter (m^3/s^2) and mean radius (m) of each planet (JPL's planetary physical parameters,
# ssd.jpl.nasa.gov; GM of the planet's system, radius the volumetric mean): for closest approaches and
# the arrival statistics in the target body's own units. "earth" is the Earth (its Moon's GM not included).
PLANET_PHYSICAL = {
    "mercury": (2.2031868551e13, 2439.4e3),
    "venus": (3.24858592e14, 6051.8e3),
    "earth": (3.986004418e14, 6371.0084e3),
    "mars": (4.282837362e13, 3389.50e3),
    "jupiter": (1.266865349e17, 69911e3),
    "saturn": (3.79311879e16, 58232e3),
    "uranus": (5.7939399e15, 25362e3),
    "neptune": (6.8365299e15, 24622e3),
}
# the sources of planet states: these mean elements, or JPL's DE421 or a user's SPK kernel (esail_opt.astro.jpl,
# optional packages)
EPHEMERIDES = ("standish", "de421", "spk")


def jd_from_iso(date: str) -> float:
    """Julian date (TT, no leap-second care) of an ISO date ``YYYY-MM-DD[THH:MM[:SS]]``."""
    from datetime import datetime, timezone

    try:
        dt = datetime.fromisoformat(date.replace("Z", "+00:00"))
    except ValueError as exc:
        raise ProblemError(f"date = {date!r} is not an ISO date such as '2030-01-15' or '2030-01-15T12:00'") from exc
    if dt.tzinfo is None:
        dt = dt.replace(tzinfo=timezone.utc)
    j2000 = datetime(2000, 1, 1, 12, tzinfo=timezone.utc)
    return J2000_JD + (dt - j2000).total_seconds() / DAY_S


@dataclass(frozen=True)
class OrbitalElements:
    """Heliocentric classical elements at an epoch (SI lengths, rad angles, Julian date epoch)."""

    semi_major_axis_m: float
    eccentricity: float
    inclination_rad: float
    raan_rad: float
    argument_of_perihelion_rad: float
    mean_anomaly_rad: float
    epoch_jd: float

    def __post_init__(self) -> None:
        if not (self.semi_major_axis_m > 0.0 and 0.0 <= self.eccentricity < 1.0):
            raise ProblemError(
                f"orbital elements: semi_major_axis = {self.semi_major_axis_m:g} m and eccentricity = "
                f"{self.eccentricity:g}: need a > 0 and 0 <= e < 1 (elliptic orbits)"
            )

    def state(self, jd: float) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and velocity (m/s) at Julian date ``jd`` (two-body from the epoch)."""
        n = math.sqrt(MU_SUN_M3_S2 / self.semi_major_axis_m**3)
        m = self.mean_anomaly_rad + n * (jd - self.epoch_jd) * DAY_S
        return kepler.elements_to_state(
            self.semi_major_axis_m,
            self.eccentricity,
            self.inclination_rad,
            self.raan_rad,
            self.argument_of_perihelion_rad,
            m,
            MU_SUN_M3_S2,
        )

    @property
    def period_s(self) -> float:
        return 2.0 * math.pi * math.sqrt(self.semi_major_axis_m**3 / MU_SUN_M3_S2)


def _check_planet(name: str) -> str:
    key = name.lower()
    if key not in _STANDISH_TABLE1:
        raise ProblemError(f"body = {name!r} is not an embedded planet; allowed: {', '.join(PLANETS)}")
    return key


def planet_body(name: str) -> tuple[float, float]:
    """(GM in m^3/s^2, mean radius in m) of a planet (:data:`PLANET_PHYSICAL`)."""
    return PLANET_PHYSICAL[_check_planet(name)]


def planet_mean_elements(name: str, jd) -> tuple[Any, Any, Any, Any, Any, Any]:
    """(a [m], e, I, Omega, omega, M [rad]) of a planet at ``jd`` from Standish's Table 1.

    ``jd`` may be a CasADi symbol (a free departure or arrival date).
    """
    base, rate = _STANDISH_TABLE1[_check_planet(name)]
    t = (jd - J2000_JD) / 36525.0
    a, e, inc, mean_long, long_peri, long_node = (b + r * t for b, r in zip(base, rate))
    deg = math.pi / 180.0
    return a * AU_M, e, inc * deg, long_node * deg, (long_peri - long_node) * deg, (mean_long - long_peri) * deg


def planet_elements(name: str, jd: float) -> OrbitalElements:
    """Mean elements of a planet at ``jd`` (Standish's Table 1) as OrbitalElements."""
    return OrbitalElements(*planet_mean_elements(name, jd), jd)


def planet_state(name: str, jd):
    """Heliocentric ecliptic J2000 position (m) and velocity (m/s) of a planet at ``jd``.

    The elements and their rates are evaluated at ``jd`` itself (not propagated two-body from an
    epoch), as Standish prescribes; ``jd`` may be a CasADi symbol.
    """
    return kepler.elements_to_state(*planet_mean_elements(name, jd), MU_SUN_M3_S2)


def iso_from_jd(jd: float) -> str:
    """ISO date-time (UTC-like, seconds) of a Julian date: the inverse of :func:`jd_from_iso`."""
    from datetime import datetime, timedelta, timezone

    j2000 = datetime(2000, 1, 1, 12, tzinfo=timezone.utc)
    return (j2000 + timedelta(days=jd - J2000_JD)).strftime("%Y-%m-%dT%H:%M:%S")


def circular_state(radius_m: float, phase_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """State on a circular ecliptic orbit of ``radius_m`` at true longitude ``phase_rad``."""
    v = math.sqrt(MU_SUN_M3_S2 / radius_m)
    c, s = math.cos(phase_rad), math.sin(phase_rad)
    return np.array([radius_m * c, radius_m * s, 0.0]), np.array([-v * s, v * c, 0.0])
