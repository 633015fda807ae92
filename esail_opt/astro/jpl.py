"""The planets from the JPL development ephemeris DE421 (optional: ``pip install esail_opt[jpl]``).

DE421 (Folkner, Williams & Boggs 2009, IPN Progress Report 42-178) comes as the Python package
``de421`` and is read by ``jplephem`` (its package-ephemeris reader, ``jplephem.ephem``). It covers
1899-12-04 .. 2200-02-01 (JD 2414992.5 .. 2524624.5, the span of the package's tables, checked by
tests/test_ephemeris.py). Its time scale is TDB; the package's Julian dates (TT) are read as TDB,
which differs by under 2 ms.

States are heliocentric, in the frame of the rest of the package: the planet's system barycentre
(for "earth" the Earth-Moon barycentre, as in Standish's Table 1) minus the Sun, rotated from the
ICRF (equatorial) to the ecliptic and equinox of J2000 by the IAU 1976 obliquity 84381.448 arcsec;
SI units (m, m/s).

Two uses, one source:

* :func:`planet_state` evaluates the Chebyshev series directly (the replay and plan checks).
* :func:`planet_position_spline` is a smooth CasADi expression of time for the optimizer: an
  interpolating B-spline of degree 5 through heliocentric positions sampled from the series every
  :data:`SPACING_DAYS` (half a day for Mercury, 4 days for Mars and beyond) over the
  problem's span; the velocity is its time derivative, so position and velocity are consistent to
  the last digit, and the optimizer's Jacobians and Hessians are those of one C^4 curve. The
  Chebyshev segments themselves would reproduce DE421 exactly, but evaluated symbolically they need
  a segment look-up whose derivative is a step function (and only C^1 joins); the spline agrees
  with the series to better than 1 m and 0.03 mm/s for every planet at these spacings (measured
  over 2014-2022; see tests/test_ephemeris.py), far below anything a transfer design can resolve.
"""

from __future__ import annotations

import functools
import importlib.util
import math

import numpy as np

from esail_opt.errors import ProblemError
from esail_opt.units import DAY_S

COVERAGE_JD = (2414992.5, 2524624.5)  # DE421, TDB
OBLIQUITY_J2000_RAD = math.radians(84381.448 / 3600.0)
INSTALL_HINT = "install esail_opt[jpl] (jplephem, de421)"
_SERIES = {"mercury": "mercury", "venus": "venus", "earth": "earthmoon", "mars": "mars", "jupiter": "jupiter",
           "saturn": "saturn", "uranus": "uranus", "neptune": "neptune"}
PLANETS = tuple(_SERIES)
SPACING_DAYS = {"mercury": 0.5, "venus": 1.0, "earth": 2.0, "mars": 4.0, "jupiter": 4.0, "saturn": 4.0, "uranus": 4.0,
                "neptune": 4.0}
SPLINE_DEGREE = 5
_SPAN_MARGIN_DAYS = 40.0  # table margin beyond the requested span (a few spline intervals and guesses' slack)

_c, _s = math.cos(OBLIQUITY_J2000_RAD), math.sin(OBLIQUITY_J2000_RAD)
ICRF_TO_ECLIPTIC = np.array([[1.0, 0.0, 0.0], [0.0, _c, _s], [0.0, -_s, _c]])


def available() -> bool:
    """True when jplephem and de421 can be imported."""
    return all(importlib.util.find_spec(m) is not None for m in ("jplephem", "de421"))


@functools.lru_cache(maxsize=1)
def _ephemeris():
    try:
        import de421
        from jplephem.ephem import Ephemeris
    except ImportError as exc:
        raise ProblemError(f"ephemeris = 'de421' needs the optional packages jplephem and de421: {INSTALL_HINT}") from exc
    import warnings

    with warnings.catch_warnings():  # the package-ephemeris reader is deprecated upstream, not broken
        warnings.simplefilter("ignore")
        return Ephemeris(de421)


def _check(name: str, jd) -> str:
    key = name.lower()
    if key not in _SERIES:
        raise ProblemError(f"body = {name!r} is not in DE421 here; allowed: {', '.join(PLANETS)}")
    jd = np.asarray(jd, dtype=float)
    if jd.size and (jd.min() < COVERAGE_JD[0] or jd.max() > COVERAGE_JD[1]):
        from esail_opt.astro.ephemeris import iso_from_jd

        raise ProblemError(f"date {iso_from_jd(float(jd.min() if jd.min() < COVERAGE_JD[0] else jd.max()))} is outside "
                           f"DE421 ({iso_from_jd(COVERAGE_JD[0])[:10]} .. {iso_from_jd(COVERAGE_JD[1])[:10]}); "
                           "use ephemeris = 'standish' or another date")
    return key


def planet_state(name: str, jd):
    """Heliocentric ecliptic J2000 position (m) and velocity (m/s) of a planet at Julian date(s) ``jd`` (TDB).

    ``jd`` is a number (arrays of shape (3,)) or an array of dates (arrays of shape (3, n)).
    """
    key = _check(name, jd)
    eph = _ephemeris()
    jd_arr = np.atleast_1d(np.asarray(jd, dtype=float))
    p, v = eph.position_and_velocity(_SERIES[key], jd_arr)
    ps, vs = eph.position_and_velocity("sun", jd_arr)
    r = ICRF_TO_ECLIPTIC @ (p - ps) * 1e3  # km -> m
    w = ICRF_TO_ECLIPTIC @ (v - vs) * (1e3 / DAY_S)  # km/day -> m/s
    if np.ndim(jd) == 0:
        return r[:, 0], w[:, 0]
    return r, w


def spline_span(jd_start: float, jd_end: float) -> tuple[float, float]:
    """The table span for [jd_start, jd_end]: a margin either side, capped to DE421's coverage."""
    lo = max(COVERAGE_JD[0], jd_start - _SPAN_MARGIN_DAYS)
    hi = min(COVERAGE_JD[1], jd_end + _SPAN_MARGIN_DAYS)
    if not hi > lo:
        raise ProblemError(f"dates JD {jd_start:.1f} .. {jd_end:.1f} are outside DE421 (JD {COVERAGE_JD[0]} .. {COVERAGE_JD[1]})")
    return lo, hi


@functools.lru_cache(maxsize=32)
def planet_position_spline(name: str, jd_start: float, jd_end: float):
    """CasADi Function jd -> heliocentric ecliptic J2000 position (m) over [jd_start, jd_end] (already a span of
    :func:`spline_span`): a B-spline of degree :data:`SPLINE_DEGREE` on the grid of :data:`SPACING_DAYS`.

    The grid is aligned to DE421's start, so every span of a planet samples the same dates.
    """
    import casadi as ca

    key = _check(name, [jd_start, jd_end])
    h = SPACING_DAYS[key]
    k0 = math.floor((jd_start - COVERAGE_JD[0]) / h)
    k1 = math.ceil((jd_end - COVERAGE_JD[0]) / h)
    grid = COVERAGE_JD[0] + h * np.arange(k0, k1 + 1)
    grid = grid[(grid >= COVERAGE_JD[0]) & (grid <= COVERAGE_JD[1])]
    r, _ = planet_state(key, grid)
    # the spline's argument is days after J2000 (numbers of order 10^4, not 2.4e6: no loss of digits)
    return ca.interpolant(f"{key}_de421", "bspline", [grid - 2451545.0], np.ravel(r.T, order="C"),
                          {"degree": [SPLINE_DEGREE]})


def planet_state_expression(name: str, jd, span: tuple[float, float]):
    """Position (m) and velocity (m/s) of a planet as CasADi expressions of ``jd`` (a Julian date expression).

    ``span`` = (first, last Julian date) the expression must be valid on (see :func:`spline_span`);
    the velocity is the time derivative of the position spline.
    """
    lo, hi = spline_span(*span)
    return _state_function(name.lower(), lo, hi)(jd)


@functools.lru_cache(maxsize=32)
def _state_function(name: str, lo: float, hi: float):
    import casadi as ca

    f = planet_position_spline(name, lo, hi)
    jd = ca.SX.sym("jd")
    r = f(jd - 2451545.0)
    return ca.Function(f"{name}_de421_state", [jd], [r, ca.jacobian(r, jd) / DAY_S])
