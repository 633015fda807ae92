"""Reader for NASA's OMNI2 hourly solar wind files (``omni2_YYYY.dat``, 55 fixed-width fields), and the
compact OMNI2 1999-2018 record shipped with esail_opt.

Only the fields esail_opt needs are read, by their byte ranges in the fixed-width record (a
negative value can touch its neighbour, so whitespace splitting is unsafe): year, day of year,
hour, proton temperature (K), proton density (cm^-3) and flow speed (km/s). A value at or above its
fill (9999999., 999.9, 9999.), or not positive, is missing. Gaps are either removed by
*time-stacking*, as Toivanen & Janhunen (2009) did (the hours with both density and speed,
concatenated), or *bridged* by linear interpolation in time.

Each value is first read as the exact integer the file prints (speed in km/s, density in
0.1 cm^-3, temperature in K: the OMNI2 formats F6.0, F6.1 and F9.0), then converted to SI by one
function, :func:`_si_from_counts`. The embedded record (:func:`embedded_omni`,
``esail_opt/data/omni2_1999_2018.npz``, written by ``scripts/derive_omni_record.py``) stores those
integers, so it gives bit for bit the record that :func:`read_omni` gives from the 20 yearly files.

Values come out in SI: density in m^-3, speed in m/s, temperature in K, times in hours since the
first record.
"""

from __future__ import annotations

import hashlib
import io
import os
from dataclasses import dataclass
from datetime import datetime, timedelta
from importlib import resources
from pathlib import Path
from typing import NamedTuple

import numpy as np

from esail_opt.errors import DataError

RECORD_LENGTH = 327
_FIELDS = {"year": (0, 4), "doy": (4, 8), "hour": (8, 11), "temperature": (114, 123), "density": (123, 129),
           "speed": (129, 135)}
# printed decimals of each value field (OMNI2 formats F9.0, F6.1, F6.0) and its fill in those units
_DECIMALS = {"temperature": 0, "density": 1, "speed": 0}
_FILL_COUNTS = {"temperature": 9_999_999, "density": 9_999, "speed": 9_999}
# SI factor of one printed unit, after dividing by 10**decimals: K, cm^-3 -> m^-3, km/s -> m/s
_SI_FACTOR = {"temperature": 1.0, "density": 1e6, "speed": 1e3}
MISSING = -1  # a missing value among the integer counts (the .npz stores its dtype's maximum instead)
OMNI_ENV = "ESAIL_OMNI_DIR"

EMBEDDED_FILE = "omni2_1999_2018.npz"
EMBEDDED_SHA256 = "053549ed486cef6c4bd3b45a8edc8f7ac92c38cfb92764e9b05db67ce509cf98"
EMBEDDED_SOURCE = "OMNI2 1999-2018 (embedded)"
# the .npz arrays: name -> (field, dtype); the missing sentinel is the dtype's maximum
EMBEDDED_ARRAYS = {"speed_km_s": ("speed", np.uint16), "density_0p1_cm3": ("density", np.uint16),
                   "temperature_k": ("temperature", np.uint32)}


@dataclass(frozen=True)
class WindRecord:
    """An hourly solar wind series at 1 au (SI), possibly with gaps (NaN) unless stacked or bridged.

    ``temperature_k`` (proton temperature, K) is optional and informative only: the models use
    density and speed, and the electron temperature stays at its design value. It is not part of
    :attr:`complete`, so a stacked record may still have NaN temperatures.
    """

    start: datetime
    hours: np.ndarray  # hours since ``start`` of each sample
    density_m3: np.ndarray
    speed_m_s: np.ndarray
    source: str = ""
    temperature_k: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.hours.size)

    @property
    def complete(self) -> np.ndarray:
        return np.isfinite(self.density_m3) & np.isfinite(self.speed_m_s)

    def stacked(self) -> "WindRecord":
        """The hours with both values, concatenated in order (T&J 2009, Sec. 3); hours renumbered."""
        ok = self.complete
        temperature = None if self.temperature_k is None else self.temperature_k[ok]
        return WindRecord(self.start, np.arange(int(ok.sum()), dtype=float), self.density_m3[ok], self.speed_m_s[ok],
                          self.source + " (time-stacked)", temperature)

    def bridged(self) -> "WindRecord":
        """Gaps filled by linear interpolation in time (in log space, so values stay positive)."""
        out = {}
        for name in ("density_m3", "speed_m_s"):
            v = getattr(self, name)
            ok = np.isfinite(v)
            if ok.sum() < 2:
                raise DataError(f"{self.source}: too few valid {name} values ({int(ok.sum())}) to bridge gaps")
            filled = v.copy()
            filled[~ok] = np.exp(np.interp(self.hours[~ok], self.hours[ok], np.log(v[ok])))
            out[name] = filled
        return WindRecord(self.start, self.hours, out["density_m3"], out["speed_m_s"], self.source + " (bridged)",
                          self.temperature_k)

    def datetime_at(self, hour: float) -> datetime:
        return self.start + timedelta(hours=float(hour))


class OmniCounts(NamedTuple):
    """OMNI2 records as the exact integers the files print, sorted by time.

    ``counts`` maps "speed" (km/s), "density" (0.1 cm^-3) and "temperature" (K) to int64 arrays,
    :data:`MISSING` where the value is fill or not positive.
    """

    start: datetime
    hours: np.ndarray
    counts: dict[str, np.ndarray]
    files: list[Path]


def _printed_count(text: str, decimals: int) -> int:
    """The printed decimal ``text`` as an integer in units of ``10**-decimals`` (exact, or ValueError)."""
    x = float(text) * 10**decimals
    k = round(x)
    if abs(x - k) > 1e-6 * max(1.0, abs(x)):
        raise ValueError(f"{text.strip()!r} has more than {decimals} decimals")
    return k


def _si_from_counts(counts: np.ndarray, field: str) -> np.ndarray:
    """SI values (NaN where missing) from the printed integers of ``field``; the one conversion of the module."""
    x = counts.astype(float) / 10 ** _DECIMALS[field] * _SI_FACTOR[field]
    x[counts == MISSING] = np.nan
    return x


def _parse_file(path: Path) -> tuple[np.ndarray, ...]:
    """Year, day of year, hour and the integer counts of temperature, density and speed of one file."""
    cols: dict[str, list[int]] = {name: [] for name in _FIELDS}
    with path.open("r", errors="strict") as fh:
        for lineno, line in enumerate(fh, 1):
            line = line.rstrip("\n")
            if not line.strip():
                continue
            if len(line) < _FIELDS["speed"][1]:
                raise DataError(f"{path}: line {lineno} has {len(line)} characters; an OMNI2 record has {RECORD_LENGTH}")
            try:
                y, d, h = (int(line[a:b]) for a, b in (_FIELDS["year"], _FIELDS["doy"], _FIELDS["hour"]))
                values = {f: _printed_count(line[slice(*_FIELDS[f])], _DECIMALS[f]) for f in _DECIMALS
                          if f != "temperature" or line[slice(*_FIELDS[f])].strip()}
            except ValueError as exc:
                raise DataError(f"{path}: line {lineno} is not an OMNI2 record ({exc}): {line[:40]!r}") from exc
            if not (1 <= d <= 366 and 0 <= h <= 23 and 1960 <= y <= 2100):
                raise DataError(f"{path}: line {lineno}: year {y}, day {d}, hour {h} out of range "
                                "(year 1960-2100, day 1-366, hour 0-23)")
            cols["year"].append(y)
            cols["doy"].append(d)
            cols["hour"].append(h)
            for f in _DECIMALS:  # a blank temperature (informative only) counts as missing
                k = values.get(f, MISSING)
                cols[f].append(MISSING if k >= _FILL_COUNTS[f] or k <= 0 else k)
    if not cols["year"]:
        raise DataError(f"{path}: no OMNI2 records")
    return tuple(np.array(cols[name], dtype=np.int64) for name in ("year", "doy", "hour", "temperature", "density", "speed"))


def _omni_files(paths) -> list[Path]:
    if isinstance(paths, (str, Path)):
        p = Path(paths)
        if p.is_dir():
            files = sorted(p.glob("omni2_*.dat"))
            if not files:
                raise DataError(f"{p}: no omni2_*.dat files in this directory")
            return files
        if not p.exists() and p.suffix != ".dat":
            raise DataError(f"{p}: folder does not exist; expected a folder of NASA OMNI2 hourly files "
                            "omni2_YYYY.dat, or one such file")
        files = [p]
    else:
        files = [Path(f) for f in paths]
    for f in files:
        if not f.exists():
            raise DataError(f"{f}: OMNI file not found; expected a NASA OMNI2 hourly file omni2_YYYY.dat "
                            "or a folder of them")
    return files


def read_omni_counts(paths) -> OmniCounts:
    """Read OMNI2 hourly files into the exact integers they print, sorted by time (see :class:`OmniCounts`).

    Parameters
    ----------
    paths
        A file, a directory of ``omni2_*.dat``, or a list of files.
    """
    files = _omni_files(paths)
    parts = [_parse_file(f) for f in files]
    y, d, h, t, n, v = (np.concatenate([p[i] for p in parts]) for i in range(6))
    start = datetime(int(y.min()), 1, 1)
    abs_hours = np.array([(datetime(int(yy), 1, 1) - start).total_seconds() / 3600.0 for yy in y]) + (d - 1) * 24.0 + h
    order = np.argsort(abs_hours, kind="stable")
    abs_hours = abs_hours[order]
    if np.any(np.diff(abs_hours) <= 0):
        raise DataError(f"{files[0].parent}: duplicate or unordered hours in the OMNI records")
    first = start + timedelta(hours=float(abs_hours[0]))
    counts = {"temperature": t[order], "density": n[order], "speed": v[order]}
    return OmniCounts(first, abs_hours - abs_hours[0], counts, files)


def _record_from_counts(start: datetime, hours: np.ndarray, counts: dict[str, np.ndarray], source: str,
                        gaps: str) -> WindRecord:
    if gaps not in ("keep", "stack", "bridge"):
        raise ValueError(f"gaps = {gaps!r}; allowed: keep, stack, bridge")
    record = WindRecord(start, hours, _si_from_counts(counts["density"], "density"),
                        _si_from_counts(counts["speed"], "speed"), source,
                        _si_from_counts(counts["temperature"], "temperature"))
    if gaps == "stack":
        return record.stacked()
    if gaps == "bridge":
        return record.bridged()
    return record


def read_omni(paths, gaps: str = "keep") -> WindRecord:
    """Read one or several OMNI2 hourly files (or a directory of ``omni2_*.dat``) into one record.

    Parameters
    ----------
    paths
        A file, a directory, or a list of files; records are sorted by time.
    gaps
        "keep" (NaN where missing), "stack" (remove gaps by time-stacking) or "bridge" (interpolate).
    """
    if gaps not in ("keep", "stack", "bridge"):
        raise ValueError(f"gaps = {gaps!r}; allowed: keep, stack, bridge")
    c = read_omni_counts(paths)
    source = ", ".join(f.name for f in c.files[:2]) + ("..." if len(c.files) > 2 else "")
    return _record_from_counts(c.start, c.hours, c.counts, source, gaps)


def embedded_omni_path():
    """The shipped record ``esail_opt/data/omni2_1999_2018.npz`` (an ``importlib.resources`` traversable)."""
    return resources.files("esail_opt") / "data" / EMBEDDED_FILE


def embedded_omni(gaps: str = "keep", path: str | Path | None = None) -> WindRecord:
    """The OMNI2 1999-2018 hourly record shipped with esail_opt (no download needed).

    175,320 hours from 1999-01-01T00, contiguous: NASA/GSFC OMNI2 hourly proton density, flow speed
    and proton temperature, stored as the integers the files print (see
    ``esail_opt/data/omni2_1999_2018.json`` for the provenance). The result equals, bit for bit,
    ``read_omni(dir, gaps)`` of the 20 yearly files; only the ``source`` string differs.

    Parameters
    ----------
    gaps
        "keep" (NaN where missing), "stack" (time-stacked) or "bridge" (interpolated).
    path
        Read this copy of the file instead of the package's (tests); it must have the same SHA256.

    Raises
    ------
    DataError
        When the file is missing, its SHA256 differs from the expected one, or its arrays are malformed.
    """
    if gaps not in ("keep", "stack", "bridge"):
        raise ValueError(f"gaps = {gaps!r}; allowed: keep, stack, bridge")
    resource = Path(path) if path is not None else embedded_omni_path()
    try:
        data = resource.read_bytes()
    except (FileNotFoundError, NotADirectoryError) as exc:
        raise DataError(f"{resource}: the embedded OMNI2 record is missing (expected a file with sha256 "
                        f"{EMBEDDED_SHA256}); reinstall esail_opt, or use the OMNI2 files with omni:DIR") from exc
    actual = hashlib.sha256(data).hexdigest()
    if actual != EMBEDDED_SHA256:
        raise DataError(f"{resource}: checksum mismatch, sha256 {actual}, expected {EMBEDDED_SHA256}; the embedded "
                        "OMNI2 record is corrupt or was changed (reinstall esail_opt, or regenerate it with "
                        "scripts/derive_omni_record.py)")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            start = datetime.fromisoformat(str(npz["start"].item()))
            arrays = {name: npz[name] for name in EMBEDDED_ARRAYS}
    except (KeyError, ValueError, OSError) as exc:
        raise DataError(f"{resource}: not an embedded OMNI2 record ({exc}); expected arrays start, "
                        + ", ".join(EMBEDDED_ARRAYS)) from exc
    counts = {}
    for name, (field, dtype) in EMBEDDED_ARRAYS.items():
        a = arrays[name]
        if a.dtype != dtype or a.ndim != 1 or a.size != arrays["speed_km_s"].size:
            raise DataError(f"{resource}: array {name} is {a.dtype}[{a.shape}]; expected 1-d {np.dtype(dtype)} "
                            f"of {arrays['speed_km_s'].size} hours")
        c = a.astype(np.int64)
        c[a == np.iinfo(dtype).max] = MISSING
        counts[field] = c
    hours = np.arange(arrays["speed_km_s"].size, dtype=float)
    return _record_from_counts(start, hours, counts, EMBEDDED_SOURCE, gaps)


def omni_dir() -> Path | None:
    """The OMNI data directory from $ESAIL_OMNI_DIR, or None when it is not set or missing."""
    value = os.environ.get(OMNI_ENV)
    if value and Path(value).is_dir():
        return Path(value)
    return None
