"""Reader for NASA's OMNI2 hourly solar wind files (``omni2_YYYY.dat``, 55 fixed-width fields), and the
compact OMNI2 1999-2018 record shipped with esail_opt.

Only the fields esail_opt needs are read, by their byte ranges in the fixed-width record (a
negative value can touch its neighbour, so whitespace splitting is unsafe): year, day of year,
hour, proton temperature (K), proton density (cm^-3) and flow speed (km/s). Gaps are either removed
by *time-stacking*, as Toivanen & Janhunen (2009) did (the hours with both density and speed,
concatenated), or *bridged* by linear interpolation in time.

The reader is strict: every way a file can be wrong raises :class:`~esail_opt.errors.DataError`
naming the file, the line, the field, the value and what is allowed. The rules:

- **Text.** An OMNI2 file is printable ASCII, one record a line (``\\n`` or ``\\r\\n``); a byte
  outside ``0x20-0x7e`` (binary data, non-UTF-8 or other non-ASCII text) is refused with its line
  and column. Blank lines are allowed only at the end; a file with no record is refused.
- **Length.** Every record has exactly :data:`RECORD_LENGTH` (327) characters. A shorter or longer
  line (a column missing or added) is refused, since its fields would be read at shifted offsets.
- **Formats.** The fields read must be numbers of their Fortran format: year ``I4``, day ``I4``,
  hour ``I3`` (spaces, an optional sign, ASCII digits); temperature ``F9.0``, density ``F6.1``,
  speed ``F6.0`` (a decimal point followed by exactly that many decimals). A blank temperature
  (informative only) is missing; any other blank field is refused.
- **Time.** Year 1960-2100, day of year 1-365 (366 in a leap year), hour 0-23; when the file is
  named ``omni2_YYYY.dat`` every record must be of year YYYY. Each hour appears once across all
  the files read (a duplicate names both places).
- **Fill.** NASA writes a missing value as all nines (temperature 9999999., density 999.9, speed
  9999.). Any value at or above 0.99 of its fill (9,900,000 K, 990.0 cm^-3, 9900 km/s) is
  *missing*: such values are an edited or rounded fill, never a measurement (the 1999-2018
  maxima are 6.6e6 K, 98.2 cm^-3 and 1189 km/s).
- **Physical range.** A value that is neither fill nor physically possible at 1 au is an *error*,
  not a gap: a file holding one is corrupt or not OMNI2, and reading on would give a silently
  wrong wind. Allowed: speed 50-3000 km/s, density 0.1-500 cm^-3, temperature >= 1 K (see
  :data:`VALID_RANGE`); zero and negative values are refused.
- **Content.** A file (a year) with no hour of valid speed, no hour of valid density, or no hour
  with both, is refused by name: it would only give an empty record later.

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
import re
from dataclasses import dataclass
from datetime import datetime, timedelta
from importlib import resources
from pathlib import Path
from typing import NamedTuple

import numpy as np

from esail_opt.errors import DataError

RECORD_LENGTH = 327
_FIELDS = {
    "year": (0, 4),
    "doy": (4, 8),
    "hour": (8, 11),
    "temperature": (114, 123),
    "density": (123, 129),
    "speed": (129, 135),
}
# printed decimals of each value field (OMNI2 formats F9.0, F6.1, F6.0) and its fill in those units
_DECIMALS = {"temperature": 0, "density": 1, "speed": 0}
_FORMATS = {"year": "I4", "doy": "I4", "hour": "I3", "temperature": "F9.0", "density": "F6.1", "speed": "F6.0"}
_FILL_COUNTS = {"temperature": 9_999_999, "density": 9_999, "speed": 9_999}
NEAR_FILL = 0.99  # a value at or above this fraction of its fill is an (edited, rounded) fill: missing
_NEAR_FILL_COUNTS = {f: -(-_FILL_COUNTS[f] * 99 // 100) for f in _FILL_COUNTS}  # ceil(0.99 fill), exact
# physically possible values at 1 au, in the printed units (K, cm^-3, km/s); outside them and below
# the near-fill threshold a value is an error (see the module docstring)
VALID_RANGE = {"temperature": (1.0, 9_899_999.0), "density": (0.1, 500.0), "speed": (50.0, 3000.0)}
_UNITS = {"temperature": "K", "density": "cm^-3", "speed": "km/s"}
# SI factor of one printed unit, after dividing by 10**decimals: K, cm^-3 -> m^-3, km/s -> m/s
_SI_FACTOR = {"temperature": 1.0, "density": 1e6, "speed": 1e3}
MISSING = -1  # a missing value among the integer counts (the .npz stores its dtype's maximum instead)
OMNI_ENV = "ESAIL_OMNI_DIR"
YEARS = (1960, 2100)
_GAPS = ("keep", "stack", "bridge")

# Fortran I and F fields, right-justified; ASCII digits only (Python's int() and float() would also
# take "1_0", "nan", "1e3" or non-ASCII digits)
_INT_RE = re.compile(r" *[+-]?[0-9]+")
_FLOAT_RE = {0: re.compile(r" *[+-]?[0-9]+\."), 1: re.compile(r" *[+-]?[0-9]*\.[0-9]")}
_NOT_PRINTABLE = re.compile(rb"[^\x20-\x7e]")
_FILE_YEAR = re.compile(r"omni2_([0-9]{4})\.dat", re.IGNORECASE)

EMBEDDED_FILE = "omni2_1999_2018.npz"
EMBEDDED_SHA256 = "053549ed486cef6c4bd3b45a8edc8f7ac92c38cfb92764e9b05db67ce509cf98"
EMBEDDED_SOURCE = "OMNI2 1999-2018 (embedded)"
# the .npz arrays: name -> (field, dtype); the missing sentinel is the dtype's maximum
EMBEDDED_ARRAYS = {
    "speed_km_s": ("speed", np.uint16),
    "density_0p1_cm3": ("density", np.uint16),
    "temperature_k": ("temperature", np.uint32),
}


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
        if not ok.any():
            raise DataError(
                f"wind record {self.source or '(unnamed)'}: no hour with both density and speed "
                f"among its {len(self)} hours; nothing to stack"
            )
        temperature = None if self.temperature_k is None else self.temperature_k[ok]
        return WindRecord(
            self.start,
            np.arange(int(ok.sum()), dtype=float),
            self.density_m3[ok],
            self.speed_m_s[ok],
            self.source + " (time-stacked)",
            temperature,
        )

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
        return WindRecord(
            self.start, self.hours, out["density_m3"], out["speed_m_s"], self.source + " (bridged)", self.temperature_k
        )

    def datetime_at(self, hour: float) -> datetime:
        return self.start + timedelta(hours=float(hour))


def _check_gaps(gaps: str) -> None:
    """Refuse an unknown gap handling (a DataError, which is also a ValueError)."""
    if gaps not in _GAPS:
        raise DataError(f"gaps = {gaps!r}; allowed: " + ", ".join(_GAPS))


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
    if not _FLOAT_RE[decimals].fullmatch(text):
        raise ValueError(f"{text.strip()!r} is not a number with {decimals} decimals")
    sign = -1 if "-" in text else 1
    whole, _, frac = text.strip().lstrip("+-").partition(".")
    return sign * int((whole or "0") + frac)


def _printed(count: int, decimals: int) -> str:
    """A count as the file prints it (Fortran F: "9999.", "999.9")."""
    return f"{count / 10**decimals:.{decimals}f}" + ("." if decimals == 0 else "")


def _si_from_counts(counts: np.ndarray, field: str) -> np.ndarray:
    """SI values (NaN where missing) from the printed integers of ``field``; the one conversion of the module."""
    x = counts.astype(float) / 10 ** _DECIMALS[field] * _SI_FACTOR[field]
    x[counts == MISSING] = np.nan
    return x


def _days_in_year(year: int) -> int:
    return 366 if (year % 4 == 0 and year % 100 != 0) or year % 400 == 0 else 365


def _value_count(path: Path, lineno: int, line: str, field: str) -> int:
    """The printed integer of value ``field`` on one line: MISSING for (near-)fill, DataError if impossible."""
    a, b = _FIELDS[field]
    text = line[a:b]
    if field == "temperature" and not text.strip():
        return MISSING  # informative only: a blank temperature is missing
    d = _DECIMALS[field]
    try:
        k = _printed_count(text, d)
    except ValueError:
        raise DataError(
            f"{path}: line {lineno} is not an OMNI2 record: {field} {text!r} (characters {a + 1}-{b}) "
            f"is not a Fortran {_FORMATS[field]} number"
        ) from None
    if k >= _NEAR_FILL_COUNTS[field]:
        return MISSING
    lo, hi = VALID_RANGE[field]
    if not lo * 10**d - 1e-9 <= k <= hi * 10**d + 1e-9:
        unit = _UNITS[field]
        raise DataError(
            f"{path}: line {lineno}: {field} {text.strip()} {unit} is neither data nor fill; allowed "
            f"{lo:.10g}-{hi:.10g} {unit}, or the fill {_printed(_FILL_COUNTS[field], d)} (values >= "
            f"{_printed(_NEAR_FILL_COUNTS[field], d)} {unit} count as missing); the file is corrupt "
            "or not an OMNI2 hourly file"
        )
    return k


def _time_fields(path: Path, lineno: int, line: str) -> tuple[int, int, int]:
    """Year, day of year and hour of one record, checked against their formats and ranges."""
    out = []
    for name in ("year", "doy", "hour"):
        a, b = _FIELDS[name]
        text = line[a:b]
        if not _INT_RE.fullmatch(text):
            raise DataError(
                f"{path}: line {lineno} is not an OMNI2 record: {name} {text!r} (characters {a + 1}-{b}) "
                f"is not a Fortran {_FORMATS[name]} integer"
            )
        out.append(int(text))
    y, d, h = out
    if not YEARS[0] <= y <= YEARS[1]:
        raise DataError(f"{path}: line {lineno}: year {y} out of range; allowed {YEARS[0]}-{YEARS[1]}")
    if not 1 <= d <= _days_in_year(y):
        raise DataError(f"{path}: line {lineno}: day of year {d} out of range for {y}; allowed 1-{_days_in_year(y)}")
    if not 0 <= h <= 23:
        raise DataError(f"{path}: line {lineno}: hour {h} out of range; allowed 0-23")
    return y, d, h


def _parse_file(path: Path) -> tuple[np.ndarray, ...]:
    """Year, day of year, hour, the integer counts of temperature, density and speed, and the line numbers of one file.

    Raises
    ------
    DataError
        For anything that is not a well-formed OMNI2 hourly file (see the module docstring).
    """
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise DataError(
            f"{path}: cannot be read ({exc.strerror or exc}); expected a NASA OMNI2 hourly file omni2_YYYY.dat"
        ) from None
    names = ("year", "doy", "hour", "temperature", "density", "speed", "line")
    cols: dict[str, list[int]] = {name: [] for name in names}
    blank = 0  # the first blank line so far
    for lineno, raw in enumerate(data.split(b"\n"), 1):
        if raw.endswith(b"\r"):
            raw = raw[:-1]
        bad = _NOT_PRINTABLE.search(raw)
        if bad:
            raise DataError(
                f"{path}: line {lineno}, column {bad.start() + 1}: byte 0x{raw[bad.start()]:02x} is not "
                "printable ASCII; an OMNI2 file is ASCII text (is this a binary or non-UTF-8 file?)"
            )
        line = raw.decode("ascii")
        if not line.strip():
            blank = blank or lineno
            continue
        if blank:
            raise DataError(
                f"{path}: line {blank} is blank; an OMNI2 file has one record a line, blank lines only "
                "at its end (a lost record?)"
            )
        if len(line) != RECORD_LENGTH:
            raise DataError(
                f"{path}: line {lineno} has {len(line)} characters; an OMNI2 record has {RECORD_LENGTH} "
                f"({'a column missing' if len(line) < RECORD_LENGTH else 'a column added'}: the fields "
                "would be read at shifted positions)"
            )
        y, d, h = _time_fields(path, lineno, line)
        values = {f: _value_count(path, lineno, line, f) for f in _DECIMALS}
        for name, v in (("year", y), ("doy", d), ("hour", h), ("line", lineno), *values.items()):
            cols[name].append(v)
    if not cols["year"]:
        raise DataError(f"{path}: no OMNI2 records (empty file); expected lines of {RECORD_LENGTH} characters")
    out = {name: np.array(cols[name], dtype=np.int64) for name in names}
    m = _FILE_YEAR.fullmatch(path.name)
    if m and np.any(out["year"] != int(m.group(1))):
        i = int(np.flatnonzero(out["year"] != int(m.group(1)))[0])
        raise DataError(
            f"{path}: line {out['line'][i]}: year {out['year'][i]}, but the file is named for year "
            f"{m.group(1)}; every record of omni2_{m.group(1)}.dat must be of that year"
        )
    years = ", ".join(str(y) for y in np.unique(out["year"]))
    for what, ok in (
        ("speed", out["speed"] != MISSING),
        ("density", out["density"] != MISSING),
        ("speed and density", (out["speed"] != MISSING) & (out["density"] != MISSING)),
    ):
        if not ok.any():
            raise DataError(
                f"{path}: year {years} has no hour with a valid {what} (all {ok.size} records are fill); "
                "this year gives no solar wind: leave the file out, or get a complete copy from NASA"
            )
    return tuple(out[name] for name in names)


def _omni_files(paths) -> list[Path]:
    if isinstance(paths, (str, Path)):
        p = Path(paths)
        if p.is_dir():
            files = sorted(p.glob("omni2_*.dat"))
            if not files:
                raise DataError(
                    f"{p}: no omni2_*.dat files in this directory; expected NASA OMNI2 hourly files omni2_YYYY.dat"
                )
            return files
        if not p.exists() and p.suffix != ".dat":
            raise DataError(
                f"{p}: folder does not exist; expected a folder of NASA OMNI2 hourly files "
                "omni2_YYYY.dat, or one such file"
            )
        files = [p]
    else:
        files = [Path(f) for f in paths]
        if not files:
            raise DataError("no OMNI files given; expected NASA OMNI2 hourly files omni2_YYYY.dat or a folder of them")
    for f in files:
        if not f.exists():
            raise DataError(
                f"{f}: OMNI file not found; expected a NASA OMNI2 hourly file omni2_YYYY.dat or a folder of them"
            )
    return files


def read_omni_counts(paths) -> OmniCounts:
    """Read OMNI2 hourly files into the exact integers they print, sorted by time (see :class:`OmniCounts`).

    Parameters
    ----------
    paths
        A file, a directory of ``omni2_*.dat``, or a list of files.

    Raises
    ------
    DataError
        When a file is missing, unreadable or malformed (see the module docstring), or an hour appears twice.
    """
    files = _omni_files(paths)
    parts = [_parse_file(f) for f in files]
    y, d, h, t, n, v, line = (np.concatenate([p[i] for p in parts]) for i in range(7))
    which = np.concatenate([np.full(p[0].size, k) for k, p in enumerate(parts)])
    y0 = int(y.min())
    year_hours = {
        yy: (datetime(yy, 1, 1) - datetime(y0, 1, 1)).total_seconds() / 3600.0 for yy in map(int, np.unique(y))
    }
    abs_hours = np.array([year_hours[int(yy)] for yy in y]) + (d - 1) * 24.0 + h
    order = np.argsort(abs_hours, kind="stable")
    abs_hours = abs_hours[order]
    dup = np.flatnonzero(np.diff(abs_hours) <= 0)
    if dup.size:
        i, j = order[dup[0]], order[dup[0] + 1]
        raise DataError(
            f"{files[which[i]]}: line {line[i]} and {files[which[j]]}: line {line[j]} are both "
            f"year {y[i]}, day {d[i]}, hour {h[i]}; each hour must appear once (the same year given twice?)"
        )
    first = datetime(y0, 1, 1) + timedelta(hours=float(abs_hours[0]))
    counts = {"temperature": t[order], "density": n[order], "speed": v[order]}
    return OmniCounts(first, abs_hours - abs_hours[0], counts, files)


def _record_from_counts(
    start: datetime, hours: np.ndarray, counts: dict[str, np.ndarray], source: str, gaps: str
) -> WindRecord:
    _check_gaps(gaps)
    record = WindRecord(
        start,
        hours,
        _si_from_counts(counts["density"], "density"),
        _si_from_counts(counts["speed"], "speed"),
        source,
        _si_from_counts(counts["temperature"], "temperature"),
    )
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
    _check_gaps(gaps)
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
    _check_gaps(gaps)
    resource = Path(path) if path is not None else embedded_omni_path()
    try:
        data = resource.read_bytes()
    except (FileNotFoundError, NotADirectoryError) as exc:
        raise DataError(
            f"{resource}: the embedded OMNI2 record is missing (expected a file with sha256 "
            f"{EMBEDDED_SHA256}); reinstall esail_opt, or use the OMNI2 files with omni:DIR"
        ) from exc
    actual = hashlib.sha256(data).hexdigest()
    if actual != EMBEDDED_SHA256:
        raise DataError(
            f"{resource}: checksum mismatch, sha256 {actual}, expected {EMBEDDED_SHA256}; the embedded "
            "OMNI2 record is corrupt or was changed (reinstall esail_opt, or regenerate it with "
            "scripts/derive_omni_record.py)"
        )
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            start = datetime.fromisoformat(str(npz["start"].item()))
            arrays = {name: npz[name] for name in EMBEDDED_ARRAYS}
    except (KeyError, ValueError, OSError) as exc:
        raise DataError(
            f"{resource}: not an embedded OMNI2 record ({exc}); expected arrays start, " + ", ".join(EMBEDDED_ARRAYS)
        ) from exc
    counts = {}
    for name, (field, dtype) in EMBEDDED_ARRAYS.items():
        a = arrays[name]
        if a.dtype != dtype or a.ndim != 1 or a.size != arrays["speed_km_s"].size:
            raise DataError(
                f"{resource}: array {name} is {a.dtype}[{a.shape}]; expected 1-d {np.dtype(dtype)} "
                f"of {arrays['speed_km_s'].size} hours"
            )
        c = a.astype(np.int64)
        c[a == np.iinfo(a.dtype).max] = MISSING  # the dtype was checked above
        counts[field] = c
    hours = np.arange(arrays["speed_km_s"].size, dtype=float)
    return _record_from_counts(start, hours, counts, EMBEDDED_SOURCE, gaps)


def omni_dir() -> Path | None:
    """The OMNI data directory from $ESAIL_OMNI_DIR, or None when it is not set or missing."""
    value = os.environ.get(OMNI_ENV)
    if value and Path(value).is_dir():
        return Path(value)
    return None
