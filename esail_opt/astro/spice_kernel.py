"""A body from a user's SPK kernel, read by NASA NAIF's SPICE toolkit (``spiceypy``): asteroids and comets.

JPL's small-body kernels (from Horizons or the SBDB) hold a body's state relative to the Sun as a
type 21 segment (modified difference arrays), which ``jplephem`` does not read; SPICE reads every SPK
data type. ``pip install esail_opt[spice]`` installs ``spiceypy`` (the CSPICE toolkit as a wheel).

States are heliocentric (NAIF 10, the Sun's centre) in SPICE's ``ECLIPJ2000`` frame, the ecliptic and
equinox of J2000 by the IAU 1976 obliquity, the frame of the rest of the package; SI units. Dates are
Julian dates read as TDB, SPICE's ephemeris time ``et = (jd - 2451545.0) * 86400`` s, so no leap-second
kernel is needed.

Two uses, one kernel:

* :meth:`KernelBody.state` evaluates the kernel directly (the replay and plan checks);
* :meth:`KernelBody.state_function` is a smooth CasADi expression of time for the optimizer, an
  interpolating B-spline (:func:`esail_opt.astro.jpl.position_interpolant`) through positions sampled every
  :meth:`KernelBody.spacing_days` (finer for bodies that pass close to the Sun), whose velocity is its
  time derivative, as for the planets of :mod:`esail_opt.astro.jpl`.
"""

from __future__ import annotations

import functools
import importlib.util
import math
import os
from pathlib import Path

import numpy as np

from esail_opt.errors import ProblemError
from esail_opt.units import AU_M, DAY_S, MU_SUN_M3_S2

INSTALL_HINT = "install esail_opt[spice] (spiceypy)"
NAIF_SUN = 10
FRAME = "ECLIPJ2000"
J2000_JD = 2451545.0
# sample spacing of the optimizer's spline: this at a perihelion of 1 au, scaled as the orbital period
# there (q^1.5), within the bounds (Mercury's 0.31 au gives 0.34 days; the planets' tables use 0.5 to 4)
SPACING_AT_1_AU_DAYS = 2.0
SPACING_BOUNDS_DAYS = (0.125, 4.0)
SPAN_MARGIN_DAYS = 40.0  # samples beyond the requested span (a few spline intervals and the guesses' slack)


def available() -> bool:
    """True when spiceypy can be imported: what ``kind = "spk_body"`` needs."""
    return importlib.util.find_spec("spiceypy") is not None


def _spice():
    try:
        import spiceypy
    except ImportError as exc:
        raise ProblemError(f"kind = 'spk_body' needs the optional package spiceypy: {INSTALL_HINT}") from exc
    return spiceypy


def _et(jd) -> np.ndarray:
    return (np.atleast_1d(np.asarray(jd, dtype=float)) - J2000_JD) * DAY_S


class KernelBody:
    """One body (``naif_id``) of an SPK kernel (``path``): its coverage, states and osculating elements.

    Raises ProblemError naming the file and what it holds when the file is missing, is not an SPK
    kernel, or holds no segment of the body.
    """

    def __init__(self, path: str, naif_id: int):
        sp = _spice()
        self.path, self.naif_id = str(path), int(naif_id)
        if Path(self.path).is_dir():
            raise ProblemError(f"kernel = {self.path!r} is a folder; allowed: the path of an SPK kernel file")
        if not Path(self.path).is_file():
            raise ProblemError(f"kernel = {self.path!r}: file not found")
        try:
            held = sorted(int(b) for b in sp.spkobj(self.path))
            cover = sp.spkcov(self.path, self.naif_id) if self.naif_id in held else None
        except sp.utils.exceptions.SpiceyError as exc:
            raise ProblemError(
                f"kernel = {self.path!r}: not an SPK kernel SPICE can read ({_first_line(exc)})"
            ) from None
        if cover is None:
            raise ProblemError(
                f"kernel = {self.path!r} holds no segment of naif_id = {self.naif_id}; it holds NAIF "
                f"{', '.join(map(str, held)) or 'nothing'}"
            )
        intervals = [sp.wnfetd(cover, i) for i in range(sp.wncard(cover))]
        self.coverage_jd = (
            J2000_JD + min(a for a, _ in intervals) / DAY_S,
            J2000_JD + max(b for _, b in intervals) / DAY_S,
        )
        _furnish(self.path)
        try:  # the body must reach the Sun through the kernels loaded (a heliocentric segment, or the SSB's)
            self._states(np.array([self.coverage_jd[0] + 0.5 * (self.coverage_jd[1] - self.coverage_jd[0])]))
        except ProblemError as exc:
            raise ProblemError(
                f"kernel = {self.path!r}: NAIF {self.naif_id} does not reach the Sun (NAIF {NAIF_SUN}) in it "
                f"({exc}); a kernel of the body relative to the Sun is needed"
            ) from None

    def _states(self, jd: np.ndarray) -> np.ndarray:
        sp = _spice()
        try:
            return np.array([sp.spkgeo(self.naif_id, float(et), FRAME, NAIF_SUN)[0] for et in _et(jd)])  # km, km/s
        except sp.utils.exceptions.SpiceyError as exc:
            raise ProblemError(_first_line(exc)) from None

    def check_dates(self, jd, what: str = "date") -> None:
        """ProblemError when a Julian date lies outside the kernel's coverage of the body."""
        from esail_opt.astro.ephemeris import iso_from_jd

        jd = np.atleast_1d(np.asarray(jd, dtype=float))
        lo, hi = self.coverage_jd
        if jd.size and (jd.min() < lo or jd.max() > hi):
            bad = float(jd.min() if jd.min() < lo else jd.max())
            raise ProblemError(
                f"{what} {iso_from_jd(bad)} is outside kernel = {self.path!r} for NAIF {self.naif_id} "
                f"({iso_from_jd(lo)[:10]} .. {iso_from_jd(hi)[:10]})"
            )

    def state(self, jd) -> tuple[np.ndarray, np.ndarray]:
        """Heliocentric ecliptic J2000 position (m) and velocity (m/s) at Julian date(s) ``jd`` (TDB).

        ``jd`` a number: arrays of shape (3,); an array of dates: (3, n).
        """
        self.check_dates(jd)
        s = self._states(np.atleast_1d(np.asarray(jd, dtype=float))).T * 1e3  # km -> m
        if np.ndim(jd) == 0:
            return s[:3, 0], s[3:, 0]
        return s[:3], s[3:]

    def elements(self, jd: float):
        """The osculating heliocentric elements (OrbitalElements) at ``jd``."""
        from esail_opt.astro.ephemeris import OrbitalElements

        r, v = self.state(jd)
        rp, e, inc, node, argp, m0, _, _ = _spice().oscelt(
            np.concatenate([r, v]) / 1e3, float(_et(jd)[0]), MU_SUN_M3_S2 / 1e9
        )
        if not e < 1.0:
            raise ProblemError(
                f"kernel = {self.path!r}: NAIF {self.naif_id} is on an open orbit (e = {e:.4f}) at JD {jd:.1f}; "
                "an elliptic orbit is needed"
            )
        return OrbitalElements(rp * 1e3 / (1.0 - e), e, inc, node, argp, m0, float(jd))

    def spacing_days(self) -> float:
        """The spline's sample spacing: :data:`SPACING_AT_1_AU_DAYS` scaled by the perihelion's period, bounded."""
        el = self.elements(self.coverage_jd[0] + 0.5 * (self.coverage_jd[1] - self.coverage_jd[0]))
        q_au = el.semi_major_axis_m * (1.0 - el.eccentricity) / AU_M
        return float(np.clip(SPACING_AT_1_AU_DAYS * q_au**1.5, *SPACING_BOUNDS_DAYS))

    def state_function(self, jd_start: float, jd_end: float):
        """CasADi Function jd -> (position m, velocity m/s) over [jd_start, jd_end] (Julian dates, TDB).

        A B-spline of the positions on a grid aligned to the start of the kernel's coverage (so every
        span of a body samples the same dates), with :data:`SPAN_MARGIN_DAYS` either side within it.
        """
        self.check_dates([jd_start, jd_end], "the transfer's span reaches")
        return _spline(self.path, _stamp(self.path), self.naif_id, jd_start, jd_end)


@functools.lru_cache(maxsize=16)
def _spline(path: str, stamp: tuple, naif_id: int, jd_start: float, jd_end: float):
    from esail_opt.astro.jpl import position_interpolant, spline_state

    body = kernel_body(path, naif_id)
    first, last = body.coverage_jd
    h = body.spacing_days()
    k0 = math.floor((max(first, jd_start - SPAN_MARGIN_DAYS) - first) / h)
    k1 = math.ceil((min(last, jd_end + SPAN_MARGIN_DAYS) - first) / h)
    grid = first + h * np.arange(k0, k1 + 1)
    grid = grid[(grid >= first) & (grid <= last)]
    r, _ = body.state(grid)
    return spline_state(f"naif{naif_id}_spk_state", position_interpolant(f"naif{naif_id}_spk", grid, r))


def _stamp(path: str) -> tuple:
    try:
        st = os.stat(path)
        return (st.st_mtime_ns, st.st_size)
    except OSError:
        return ()


@functools.lru_cache(maxsize=16)
def _body(path: str, stamp: tuple, naif_id: int) -> KernelBody:
    return KernelBody(path, naif_id)


def kernel_body(path: str, naif_id: int) -> KernelBody:
    """The :class:`KernelBody` of ``naif_id`` in the kernel at ``path`` (read again when the file changes)."""
    return _body(str(path), _stamp(str(path)), int(naif_id))


_FURNISHED: set = set()


def _furnish(path: str) -> None:
    """Load a kernel into SPICE's kernel pool once (the pool is the process's: SPICE has no other)."""
    key = (path, _stamp(path))
    if key not in _FURNISHED:
        sp = _spice()
        if any(k[0] == path for k in _FURNISHED):  # the file changed: the new one replaces the old
            sp.unload(path)
        sp.furnsh(path)
        _FURNISHED.add(key)


def _first_line(exc: Exception) -> str:
    """SPICE's short message and the first sentence of its explanation (its banner and traceback left out)."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip() and not set(ln.strip()) <= {"="}]
    lines = [ln for ln in lines if not ln.startswith("Toolkit version") and "-->" not in ln]
    text = " ".join(lines).replace(" -- ", ": ")
    return (text or type(exc).__name__)[:300]


__all__ = ["INSTALL_HINT", "KernelBody", "available", "kernel_body"]
