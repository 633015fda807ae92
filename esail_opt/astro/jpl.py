"""The planets from JPL's development ephemerides: DE421 as a package, or a user's SPK kernel.

Two sources, read by ``jplephem`` (optional: ``pip install esail_opt[jpl]``):

* ``ephemeris = "de421"``: the packaged DE421 (below);
* ``ephemeris = "spk"`` with ``ephemeris_kernel = PATH``: any SPK kernel of the planets' barycentres,
  such as JPL's de440s.bsp or de442.bsp (:class:`KernelSeries`), with the span its segments cover.

DE421 (Folkner, Williams & Boggs 2009, IPN Progress Report 42-178) comes as the Python package
``de421`` and is read by ``jplephem`` (its package-ephemeris reader, ``jplephem.ephem``). It covers
1899-12-04 .. 2200-02-01 (JD 2414992.5 .. 2524624.5, the span of the package's tables, checked by
tests/test_ephemeris.py). Its time scale is TDB; the package's Julian dates (TT) are read as TDB,
which differs by under 2 ms.

States are heliocentric, in the frame of the rest of the package: the planet's system barycentre
(for "earth" the Earth-Moon barycentre, as in Standish's Table 1) minus the Sun, rotated from the
ICRF (equatorial) to the ecliptic and equinox of J2000 by the IAU 1976 obliquity 84381.448 arcsec;
SI units (m, m/s).

Two uses, one series:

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
from struct import error as struct_error

import numpy as np

from esail_opt.errors import ProblemError
from esail_opt.units import DAY_S

COVERAGE_JD = (2414992.5, 2524624.5)  # DE421, TDB
OBLIQUITY_J2000_RAD = math.radians(84381.448 / 3600.0)
INSTALL_HINT = "install esail_opt[jpl] (jplephem, de421)"
DE421 = "de421"  # the source key of the packaged DE421; any other source key is the path of an SPK kernel
_SERIES = {
    "mercury": "mercury",
    "venus": "venus",
    "earth": "earthmoon",
    "mars": "mars",
    "jupiter": "jupiter",
    "saturn": "saturn",
    "uranus": "uranus",
    "neptune": "neptune",
}
PLANETS = tuple(_SERIES)
# NAIF integer codes of what a planet is here: its system barycentre (the Earth-Moon barycentre for
# "earth"), as in the JPL development ephemerides' SPK kernels; and the Sun
NAIF_ID = {"mercury": 1, "venus": 2, "earth": 3, "mars": 4, "jupiter": 5, "saturn": 6, "uranus": 7, "neptune": 8}
NAIF_SUN = 10
SPACING_DAYS = {
    "mercury": 0.5,
    "venus": 1.0,
    "earth": 2.0,
    "mars": 4.0,
    "jupiter": 4.0,
    "saturn": 4.0,
    "uranus": 4.0,
    "neptune": 4.0,
}
SPLINE_DEGREE = 5
_SPAN_MARGIN_DAYS = 40.0  # table margin beyond the requested span (a few spline intervals and guesses' slack)
_J2000_JD = 2451545.0

_c, _s = math.cos(OBLIQUITY_J2000_RAD), math.sin(OBLIQUITY_J2000_RAD)
ICRF_TO_ECLIPTIC = np.array([[1.0, 0.0, 0.0], [0.0, _c, _s], [0.0, -_s, _c]])


def available() -> bool:
    """True when jplephem and de421 can be imported."""
    return all(importlib.util.find_spec(m) is not None for m in ("jplephem", "de421"))


def reader_available() -> bool:
    """True when jplephem (the SPK reader) can be imported: what ``ephemeris = "spk"`` needs."""
    return importlib.util.find_spec("jplephem") is not None


def source_name(source: str) -> str:
    """How messages name a source: ``DE421`` or ``SPK kernel PATH``."""
    return "DE421" if source == DE421 else f"SPK kernel {source}"


@functools.lru_cache(maxsize=1)
def _ephemeris():
    try:
        import de421
        from jplephem.ephem import Ephemeris
    except ImportError as exc:
        raise ProblemError(
            f"ephemeris = 'de421' needs the optional packages jplephem and de421: {INSTALL_HINT}"
        ) from exc
    import warnings

    with warnings.catch_warnings():  # the package-ephemeris reader is deprecated upstream, not broken
        warnings.simplefilter("ignore")
        return Ephemeris(de421)


class _PackageSeries:
    """DE421 from its Python package: heliocentric ICRF states (km, km/day) of the planets."""

    def coverage_jd(self, key: str) -> tuple[float, float]:
        return COVERAGE_JD

    def state_km(self, key: str, jd: np.ndarray):
        eph = _ephemeris()
        p, v = eph.position_and_velocity(_SERIES[key], jd)
        ps, vs = eph.position_and_velocity("sun", jd)
        return p - ps, v - vs


class KernelSeries:
    """A user's SPK kernel read by jplephem: heliocentric ICRF states (km, km/day) of the planets it holds.

    Each planet's state relative to the Sun is the sum of the kernel's segments along the chain of
    centres from the planet's barycentre (:data:`NAIF_ID`) and from the Sun down to their common
    root (the solar-system barycentre in the JPL kernels). A pair of bodies may have several segments
    (consecutive spans); each date is evaluated in the segment that covers it. jplephem reads the SPK
    data types of the development ephemerides (Chebyshev types 2 and 3); other types are refused by name.
    """

    def __init__(self, path: str):
        self.path = path
        try:
            from jplephem.spk import SPK
        except ImportError as exc:
            raise ProblemError(f"ephemeris = 'spk' needs the optional package jplephem: {INSTALL_HINT}") from exc
        try:
            self.kernel = SPK.open(path)
        except FileNotFoundError as exc:
            raise ProblemError(f"ephemeris_kernel = {path!r}: file not found") from exc
        except (ValueError, OSError, struct_error) as exc:
            raise ProblemError(f"ephemeris_kernel = {path!r}: not an SPK kernel jplephem can read ({exc})") from exc
        self.segments: dict[int, list] = {}
        for seg in self.kernel.segments:
            self.segments.setdefault(int(seg.target), []).append(seg)

    def _chain(self, body: int) -> list[list]:
        """The segment lists from ``body`` down to the root of its chain of centres."""
        chain, seen = [], set()
        while body in self.segments and body not in seen:
            seen.add(body)
            segs = self.segments[body]
            chain.append(segs)
            body = int(segs[0].center)
        return chain

    def _root(self, body: int) -> int:
        chain = self._chain(body)
        return int(chain[-1][0].center) if chain else body

    def _check_body(self, key: str) -> tuple[int, int]:
        target = NAIF_ID[key]
        if target not in self.segments:
            held = sorted(self.segments)
            raise ProblemError(
                f"ephemeris_kernel = {self.path!r} holds no segment of {key} (NAIF {target}, its "
                f"barycentre); it holds NAIF {', '.join(map(str, held)) or 'nothing'}"
            )
        if self._root(target) != self._root(NAIF_SUN):
            raise ProblemError(
                f"ephemeris_kernel = {self.path!r}: {key} (NAIF {target}) and the Sun (NAIF {NAIF_SUN}) "
                "do not reach a common centre in it; a kernel of the planets relative to the Sun or the "
                "solar-system barycentre is needed"
            )
        for segs in self._chain(target) + self._chain(NAIF_SUN):
            bad = [s for s in segs if s.data_type not in (2, 3)]
            if bad:
                raise ProblemError(
                    f"ephemeris_kernel = {self.path!r}: segment {bad[0].target} of SPK data type "
                    f"{bad[0].data_type}; jplephem reads types 2 and 3 (the JPL planetary kernels)"
                )
        return target, NAIF_SUN

    def coverage_jd(self, key: str) -> tuple[float, float]:
        target, sun = self._check_body(key)
        lo, hi = -math.inf, math.inf
        for segs in self._chain(target) + self._chain(sun):
            lo = max(lo, min(s.start_jd for s in segs))
            hi = min(hi, max(s.end_jd for s in segs))
        return lo, hi

    def _to_root(self, body: int, jd: np.ndarray):
        p, v = np.zeros((3, jd.size)), np.zeros((3, jd.size))
        for segs in self._chain(body):
            done = np.zeros(jd.size, dtype=bool)
            for seg in segs:
                mask = ~done & (jd >= seg.start_jd) & (jd <= seg.end_jd)
                if mask.any():
                    pos, vel = seg.compute_and_differentiate(jd[mask])
                    p[:, mask] += np.reshape(pos, (3, -1))
                    v[:, mask] += np.reshape(vel, (3, -1))
                    done |= mask
            if not done.all():
                from esail_opt.astro.ephemeris import iso_from_jd

                raise ProblemError(
                    f"ephemeris_kernel = {self.path!r}: date {iso_from_jd(float(jd[~done][0]))} is outside "
                    f"its segments of NAIF {segs[0].target} relative to {segs[0].center}"
                )
        return p, v

    def state_km(self, key: str, jd: np.ndarray):
        target, sun = self._check_body(key)
        p, v = self._to_root(target, jd)
        ps, vs = self._to_root(sun, jd)
        return p - ps, v - vs


@functools.lru_cache(maxsize=8)
def _kernel(path: str, stamp: tuple) -> KernelSeries:
    return KernelSeries(path)


def series(source: str = DE421):
    """The reader of ``source``: ``"de421"`` (the package) or the path of an SPK kernel."""
    if source == DE421:
        return _PackageSeries()
    import os

    stamp: tuple[int, ...]
    try:
        st = os.stat(source)
        stamp = (st.st_mtime_ns, st.st_size)
    except OSError:
        stamp = ()
    return _kernel(source, stamp)


def coverage_jd(name: str, source: str = DE421) -> tuple[float, float]:
    """First and last Julian date (TDB) at which ``source`` gives the planet ``name``."""
    return series(source).coverage_jd(_known(name))


def _known(name: str) -> str:
    key = name.lower()
    if key not in _SERIES:
        raise ProblemError(
            f"body = {name!r} is not a planet of the JPL ephemerides here; allowed: {', '.join(PLANETS)}"
        )
    return key


def _check(name: str, jd, source: str = DE421) -> str:
    key = _known(name)
    lo, hi = coverage_jd(key, source)
    jd = np.asarray(jd, dtype=float)
    if jd.size and (jd.min() < lo or jd.max() > hi):
        from esail_opt.astro.ephemeris import iso_from_jd

        raise ProblemError(
            f"date {iso_from_jd(float(jd.min() if jd.min() < lo else jd.max()))} is outside "
            f"{source_name(source)} for {key} ({iso_from_jd(lo)[:10]} .. {iso_from_jd(hi)[:10]}); "
            "use ephemeris = 'standish' or another date"
        )
    return key


def planet_state(name: str, jd, source: str = DE421):
    """Heliocentric ecliptic J2000 position (m) and velocity (m/s) of a planet at Julian date(s) ``jd`` (TDB).

    ``jd`` is a number (arrays of shape (3,)) or an array of dates (arrays of shape (3, n));
    ``source`` is "de421" or the path of an SPK kernel (:func:`series`).
    """
    key = _check(name, jd, source)
    jd_arr = np.atleast_1d(np.asarray(jd, dtype=float))
    p, v = series(source).state_km(key, jd_arr)
    r = ICRF_TO_ECLIPTIC @ p * 1e3  # km -> m
    w = ICRF_TO_ECLIPTIC @ v * (1e3 / DAY_S)  # km/day -> m/s
    if np.ndim(jd) == 0:
        return r[:, 0], w[:, 0]
    return r, w


def spline_span(jd_start: float, jd_end: float, name: str | None = None, source: str = DE421) -> tuple[float, float]:
    """The table span for [jd_start, jd_end]: a margin either side, capped to the source's coverage
    (of planet ``name``; DE421's whole span when ``name`` is None)."""
    cover = COVERAGE_JD if name is None else coverage_jd(name, source)
    lo = max(cover[0], jd_start - _SPAN_MARGIN_DAYS)
    hi = min(cover[1], jd_end + _SPAN_MARGIN_DAYS)
    if not hi > lo:
        raise ProblemError(
            f"dates JD {jd_start:.1f} .. {jd_end:.1f} are outside {source_name(source)} (JD {cover[0]} .. {cover[1]})"
        )
    return lo, hi


@functools.lru_cache(maxsize=32)
def planet_position_spline(name: str, jd_start: float, jd_end: float, source: str = DE421):
    """CasADi Function jd -> heliocentric ecliptic J2000 position (m) over [jd_start, jd_end] (already a span of
    :func:`spline_span`): a B-spline of degree :data:`SPLINE_DEGREE` on the grid of :data:`SPACING_DAYS`.

    The grid is aligned to the start of the source's coverage, so every span of a planet samples the same dates.
    """

    key = _check(name, [jd_start, jd_end], source)
    first, last = coverage_jd(key, source)
    h = SPACING_DAYS[key]
    k0 = math.floor((jd_start - first) / h)
    k1 = math.ceil((jd_end - first) / h)
    grid = first + h * np.arange(k0, k1 + 1)
    grid = grid[(grid >= first) & (grid <= last)]
    r, _ = planet_state(key, grid, source)
    return position_interpolant(f"{key}_jpl", grid, r)


def position_interpolant(name: str, grid_jd: np.ndarray, positions_m: np.ndarray):
    """CasADi interpolant (days after J2000) -> position (m): a B-spline of degree :data:`SPLINE_DEGREE` through
    positions (3, n) sampled at Julian dates ``grid_jd`` (the planets here, a kernel's small body in
    :mod:`esail_opt.astro.spice_kernel`)."""
    import casadi as ca

    # the spline's argument is days after J2000 (numbers of order 10^4, not 2.4e6: no loss of digits)
    return ca.interpolant(
        name, "bspline", [grid_jd - _J2000_JD], np.ravel(positions_m.T, order="C"), {"degree": [SPLINE_DEGREE]}
    )


def spline_state(name: str, position):
    """CasADi Function jd -> (position m, velocity m/s) of a :func:`position_interpolant`: the velocity is the
    position's time derivative, so the two agree to the last digit."""
    import casadi as ca

    jd = ca.SX.sym("jd")
    r = position(jd - _J2000_JD)
    return ca.Function(name, [jd], [r, ca.jacobian(r, jd) / DAY_S])


def planet_state_expression(name: str, jd, span: tuple[float, float], source: str = DE421):
    """Position (m) and velocity (m/s) of a planet as CasADi expressions of ``jd`` (a Julian date expression).

    ``span`` = (first, last Julian date) the expression must be valid on (see :func:`spline_span`);
    the velocity is the time derivative of the position spline.
    """
    lo, hi = spline_span(*span, name, source)
    return _state_function(name.lower(), lo, hi, source)(jd)


@functools.lru_cache(maxsize=32)
def _state_function(name: str, lo: float, hi: float, source: str = DE421):
    return spline_state(f"{name}_jpl_state", planet_position_spline(name, lo, hi, source))
