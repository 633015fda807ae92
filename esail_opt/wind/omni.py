"""Reader for NASA's OMNI2 hourly solar wind files (``omni2_YYYY.dat``, 55 fixed-width fields).

Only the fields esail_opt needs are read, by their byte ranges in the fixed-width record (a
negative value can touch its neighbour, so whitespace splitting is unsafe): year, day of year,
hour, proton density (cm^-3) and flow speed (km/s). A value at or above its fill (999.9, 9999.) is
missing. Gaps are either removed by *time-stacking*, as Toivanen & Janhunen (2009) did (the hours
with both values, concatenated), or *bridged* by linear interpolation in time.

Values come out in SI: density in m^-3, speed in m/s, times in hours since the first record.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np

from esail_opt.errors import DataError

RECORD_LENGTH = 327
_FIELDS = {"year": (0, 4), "doy": (4, 8), "hour": (8, 11), "density": (123, 129), "speed": (129, 135)}
_FILL = {"density": 999.9, "speed": 9999.0}
OMNI_ENV = "ESAIL_OMNI_DIR"


@dataclass(frozen=True)
class WindRecord:
    """An hourly solar wind series at 1 au (SI), possibly with gaps (NaN) unless stacked or bridged."""

    start: datetime
    hours: np.ndarray  # hours since ``start`` of each sample
    density_m3: np.ndarray
    speed_m_s: np.ndarray
    source: str = ""

    def __len__(self) -> int:
        return int(self.hours.size)

    @property
    def complete(self) -> np.ndarray:
        return np.isfinite(self.density_m3) & np.isfinite(self.speed_m_s)

    def stacked(self) -> "WindRecord":
        """The hours with both values, concatenated in order (T&J 2009, Sec. 3); hours renumbered."""
        ok = self.complete
        return WindRecord(self.start, np.arange(int(ok.sum()), dtype=float), self.density_m3[ok], self.speed_m_s[ok],
                          self.source + " (time-stacked)")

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
        return WindRecord(self.start, self.hours, out["density_m3"], out["speed_m_s"], self.source + " (bridged)")

    def datetime_at(self, hour: float) -> datetime:
        return self.start + timedelta(hours=float(hour))


def _parse_file(path: Path) -> tuple[np.ndarray, ...]:
    years, doys, hrs, dens, spd = [], [], [], [], []
    with path.open("r", errors="strict") as fh:
        for lineno, line in enumerate(fh, 1):
            line = line.rstrip("\n")
            if not line.strip():
                continue
            if len(line) < _FIELDS["speed"][1]:
                raise DataError(f"{path}: line {lineno} has {len(line)} characters; an OMNI2 record has {RECORD_LENGTH}")
            try:
                y, d, h = (int(line[a:b]) for a, b in (_FIELDS["year"], _FIELDS["doy"], _FIELDS["hour"]))
                n, v = (float(line[a:b]) for a, b in (_FIELDS["density"], _FIELDS["speed"]))
            except ValueError as exc:
                raise DataError(f"{path}: line {lineno} is not an OMNI2 record ({exc}): {line[:40]!r}") from exc
            if not (1 <= d <= 366 and 0 <= h <= 23 and 1960 <= y <= 2100):
                raise DataError(f"{path}: line {lineno}: year {y}, day {d}, hour {h} out of range "
                                "(year 1960-2100, day 1-366, hour 0-23)")
            years.append(y)
            doys.append(d)
            hrs.append(h)
            dens.append(np.nan if n >= _FILL["density"] or n <= 0 else n)
            spd.append(np.nan if v >= _FILL["speed"] or v <= 0 else v)
    if not years:
        raise DataError(f"{path}: no OMNI2 records")
    return tuple(np.array(a) for a in (years, doys, hrs, dens, spd))


def read_omni(paths, gaps: str = "keep") -> WindRecord:
    """Read one or several OMNI2 hourly files (or a directory of ``omni2_*.dat``) into one record.

    Parameters
    ----------
    paths
        A file, a directory, or a list of files; records are sorted by time.
    gaps
        "keep" (NaN where missing), "stack" (remove gaps by time-stacking) or "bridge" (interpolate).
    """
    if isinstance(paths, (str, Path)):
        p = Path(paths)
        if p.is_dir():
            files = sorted(p.glob("omni2_*.dat"))
            if not files:
                raise DataError(f"{p}: no omni2_*.dat files in this directory")
        else:
            files = [p]
    else:
        files = [Path(f) for f in paths]
    for f in files:
        if not f.exists():
            raise DataError(f"{f}: OMNI file not found")
    parts = [_parse_file(f) for f in files]
    y, d, h, n, v = (np.concatenate([p[i] for p in parts]) for i in range(5))
    start = datetime(int(y.min()), 1, 1)
    abs_hours = np.array([(datetime(int(yy), 1, 1) - start).total_seconds() / 3600.0 for yy in y]) + (d - 1) * 24.0 + h
    order = np.argsort(abs_hours, kind="stable")
    abs_hours, n, v = abs_hours[order], n[order], v[order]
    if np.any(np.diff(abs_hours) <= 0):
        raise DataError(f"{files[0].parent}: duplicate or unordered hours in the OMNI records")
    first = start + timedelta(hours=float(abs_hours[0]))
    record = WindRecord(first, abs_hours - abs_hours[0], n * 1e6, v * 1e3, ", ".join(f.name for f in files[:2]) + ("..." if len(files) > 2 else ""))
    if gaps == "stack":
        return record.stacked()
    if gaps == "bridge":
        return record.bridged()
    if gaps != "keep":
        raise ValueError(f"gaps = {gaps!r}; allowed: keep, stack, bridge")
    return record


def omni_dir() -> Path | None:
    """The OMNI data directory from $ESAIL_OMNI_DIR, or None when it is not set or missing."""
    value = os.environ.get(OMNI_ENV)
    if value and Path(value).is_dir():
        return Path(value)
    return None
