"""Grid axes of a sweep: a problem key and the values it takes.

``KEY=START:STOP:COUNT`` gives COUNT evenly spaced numbers from START to STOP (both included);
``KEY=2030-01-01:2032-03-01:27`` (ISO dates) COUNT evenly spaced dates, as ISO dates;
``KEY=a,b,c`` (or a TOML list ``[a, b, c]``) an explicit list. KEY is a problem key
(``section.key``, :mod:`esail_opt.ocp.problem`); :func:`check_grid` checks every value against the
problem, as its own override, before any point is solved (a key the problem does not have, a value
of the wrong type or out of its range is refused with the problem's own message, whole).
"""

from __future__ import annotations

import datetime
import math
import tomllib
from dataclasses import dataclass

import numpy as np

from esail_opt.astro.ephemeris import iso_from_jd, jd_from_iso
from esail_opt.errors import ProblemError

MAX_POINTS = 10_000  # points of a grid (all axes together)


@dataclass(frozen=True)
class GridAxis:
    """One axis of a grid: a problem key and its values (numbers, or ISO dates as strings)."""

    key: str
    values: tuple

    @property
    def is_date(self) -> bool:
        return bool(self.values) and isinstance(self.values[0], str)

    def override(self, value) -> str:
        """The ``key=value`` override of one value (a TOML literal)."""
        if isinstance(value, bool):
            return f"{self.key}={'true' if value else 'false'}"
        return f'{self.key}="{value}"' if isinstance(value, str) else f"{self.key}={value!r}"


def _literal(text: str, spec: str):
    """A TOML literal (number, quoted string, true/false, list); a bare word is text, as ``--set`` reads it."""
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        if text.replace("_", "").replace("-", "").isalnum() and not text[:1].isdigit() and text[:1] not in "+-.":
            return text
        raise ProblemError(f"--grid {spec!r}: {text!r} is not a number, a quoted string, a word or a date") from None
    except RecursionError:
        raise ProblemError(f"--grid {spec!r}: the value is nested too deeply") from None


def parse_grid(spec: str) -> GridAxis:
    """The axis of ``KEY=START:STOP:COUNT``, a date range or ``KEY=a,b,c``; ProblemError names what is wrong."""
    if "=" not in spec:
        raise ProblemError(f"--grid {spec!r}: must read KEY=START:STOP:COUNT, KEY=DATE:DATE:COUNT or KEY=a,b,c")
    key, rest = (s.strip() for s in spec.split("=", 1))
    if "." not in key:
        raise ProblemError(
            f"--grid {spec!r}: KEY must be section.key (for example sail.characteristic_acceleration_mm_s2)"
        )
    parts = rest.split(":")
    if len(parts) == 3 and not rest.lstrip().startswith("["):
        start, stop, count = parts
        try:
            n = int(count)
        except ValueError:
            raise ProblemError(f"--grid {spec!r}: COUNT = {count!r} must be a whole number") from None
        if not 1 <= n <= MAX_POINTS:
            raise ProblemError(f"--grid {spec!r}: COUNT = {n} is out of range; allowed: 1 to {MAX_POINTS}")
        if "-" in start.strip()[1:] and "-" in stop.strip()[1:]:  # ISO dates
            a, b = jd_from_iso(start.strip()), jd_from_iso(stop.strip())
            return GridAxis(key, tuple(iso_from_jd(jd)[:10] for jd in np.linspace(a, b, n)))
        a, b = _literal(start, spec), _literal(stop, spec)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in (a, b)):
            raise ProblemError(f"--grid {spec!r}: START and STOP must be finite numbers or ISO dates")
        return GridAxis(key, tuple(float(f"{v:.12g}") for v in np.linspace(a, b, n)))  # 0.8, not 0.7999999999999999
    values = _literal(rest, spec) if rest.lstrip().startswith("[") else [_literal(v, spec) for v in rest.split(",")]
    if not isinstance(values, list) or not values or len(values) > MAX_POINTS:
        raise ProblemError(f"--grid {spec!r}: give 1 to {MAX_POINTS} values")
    values = [v.isoformat() if isinstance(v, (datetime.date, datetime.datetime)) else v for v in values]  # TOML dates
    for v in values:
        if isinstance(v, float) and not math.isfinite(v):
            raise ProblemError(f"--grid {spec!r}: {v!r} is not a finite number")
        if not isinstance(v, (int, float, str, bool)):
            raise ProblemError(f"--grid {spec!r}: {v!r} is not a number, a quoted string, a date or true/false")
    kinds = {type(v) is str for v in values}
    if len(kinds) > 1:
        raise ProblemError(f"--grid {spec!r}: the values mix text and numbers; give values of one type")
    return GridAxis(key, tuple(values))


def check_grid(problem, axes: list[GridAxis], extra=lambda values: []) -> None:
    """Raise ProblemError before any work when an axis's key or one of its values does not fit ``problem``.

    Each value is applied alone, as ``--set KEY=VALUE`` would be (with ``extra(values)``, further
    overrides a point adds), so the message is the problem's own: the key, the value, what is allowed.
    """
    check_axes(axes)
    for axis in axes:
        for value in axis.values:
            if isinstance(value, float) and not math.isfinite(value):
                raise ProblemError(f"--grid {axis.key}: the value {value!r} is not a finite number")
            try:
                problem.with_overrides([axis.override(value)] + extra((axis.key, value)))
            except ProblemError as exc:
                raise ProblemError(f"--grid {axis.key}: the value {value!r} does not fit the problem: {exc}") from None


def check_axes(axes: list[GridAxis]) -> None:
    """One or two axes, distinct keys, a grid of at most MAX_POINTS points."""
    if not 1 <= len(axes) <= 2:
        raise ProblemError(f"a sweep has one or two --grid axes, got {len(axes)}")
    if len({a.key for a in axes}) != len(axes):
        raise ProblemError(f"--grid keys must differ: {[a.key for a in axes]}")
    if math.prod(len(a.values) for a in axes) > MAX_POINTS:
        raise ProblemError(
            f"the grid has {math.prod(len(a.values) for a in axes)} points; allowed: at most {MAX_POINTS}"
        )
