"""The keys of a problem file: one descriptor per key, which reads, checks and documents it.

Every key of a problem (a TOML file, a ``--set`` override or a dataclass built in Python) is a
:class:`Key`: its name, type, unit, default, allowed range or choices and a sentence of what it
means. The problem (:mod:`esail_opt.ocp.problem`), the endpoint kinds (:mod:`esail_opt.ocp.endpoints`)
and the objectives (:mod:`esail_opt.ocp.objectives`) declare their keys with it, so one description
validates the input, names what is wrong in the house format (``FILE: section.key = VALUE ...;
allowed: ...``) and generates the reference page of the documentation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from esail_opt.errors import ProblemError
from esail_opt.frozen import frozen

FLOAT, INT, BOOL, TEXT, DATE, VECTOR3, TABLE = "float", "int", "bool", "text", "date", "vector3", "table"
KEY_TYPES = (FLOAT, INT, BOOL, TEXT, DATE, VECTOR3, TABLE)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@dataclass(frozen=True)
class Key:
    """One key of a problem section.

    Parameters
    ----------
    name
        The key as written in the file (``radius_au``): the unit is in the name.
    type
        One of :data:`KEY_TYPES`: a real number, an integer, true/false, text, an ISO date, three
        numbers, or a table.
    doc
        What the key means, in one or two sentences (the reference page prints it).
    default
        The value when the key is absent; ``None`` with ``required`` False: absent means "not set".
    required
        The key must be given (the message says so and what it is).
    low, high, low_open, high_open
        The allowed range of a number (open or closed at each end); ``None``: unbounded.
    choices
        The allowed values of a text key (or a function of no arguments giving them, for registries).
    """

    name: str
    type: str
    doc: str
    default: Any = None
    required: bool = False
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple | Callable[[], tuple] = ()

    def __post_init__(self) -> None:
        if self.type not in KEY_TYPES:
            raise ValueError(f"Key {self.name!r}: type = {self.type!r}; allowed: {', '.join(KEY_TYPES)}")

    def allowed_choices(self) -> tuple:
        return tuple(self.choices()) if callable(self.choices) else tuple(self.choices)

    def range_text(self) -> str:
        """The allowed range, as the messages and the reference print it: ``(0.001, 100.0]``."""
        if self.low is None and self.high is None:
            return ""
        lo = "(" if self.low_open or self.low is None else "["
        hi = ")" if self.high_open or self.high is None else "]"
        return f"{lo}{'-inf' if self.low is None else self.low}, {'inf' if self.high is None else self.high}{hi}"

    def coerce(self, value, where: str, source: str):
        """The value as this key holds it (an int read for a float key is a float); ProblemError if it cannot be."""
        t = self.type
        if t == BOOL:
            if isinstance(value, bool):
                return value
            raise ProblemError(f"{source}: {where} = {_show(value)} must be true or false")
        if t == INT:
            if isinstance(value, int) and not isinstance(value, bool):
                return value
            if isinstance(value, float) and math.isfinite(value) and value.is_integer() and abs(value) < 2**53:
                return int(value)  # 40.0 is the whole number 40 (sweep grids give floats)
            raise ProblemError(f"{source}: {where} = {_show(value)} must be an integer")
        if t == FLOAT:
            if _is_number(value) and math.isfinite(value):
                return float(value)
            raise ProblemError(f"{source}: {where} = {_show(value)} must be a finite number")
        if t in (TEXT, DATE):
            if isinstance(value, str):
                return value
            raise ProblemError(
                f"{source}: {where} = {_show(value)} must be a string"
                + (" (an ISO date such as '2030-01-15')" if t == DATE else "")
            )
        if t == VECTOR3:
            if isinstance(value, (list, tuple)):
                return tuple(value)
            raise ProblemError(f"{source}: {where} = {_show(value)} must be a list of numbers")
        if isinstance(value, Mapping):
            return frozen(value)
        raise ProblemError(f"{source}: {where} = {_show(value)} must be a table")

    def check(self, value, where: str, source: str) -> None:
        """Raise ProblemError when a value of the right type is out of this key's range or choices."""
        if value is None:
            if self.required:
                raise ProblemError(f"{source}: {where} is required: {self.doc}")
            return
        if self.type in (FLOAT, INT):
            if not _is_number(value) or not math.isfinite(value):
                raise ProblemError(f"{source}: {where} = {_show(value)} must be a finite number")
            below = self.low is not None and (value <= self.low if self.low_open else value < self.low)
            above = self.high is not None and (value >= self.high if self.high_open else value > self.high)
            if below or above:
                raise ProblemError(f"{source}: {where} = {value!r} is out of range; allowed: {self.range_text()}")
        elif self.type == VECTOR3:
            if len(value) != 3 or not all(_is_number(c) and math.isfinite(c) for c in value):
                raise ProblemError(f"{source}: {where} = {_show(list(value))} must be three finite numbers")
        elif self.type == DATE:
            from esail_opt.astro.ephemeris import jd_from_iso

            if not value:
                raise ProblemError(f"{source}: {where} is required (an ISO date such as '2030-01-15')")
            try:
                jd_from_iso(value)
            except ProblemError as exc:
                raise ProblemError(f"{source}: {where}: {exc}") from exc
        choices = self.allowed_choices()
        if choices and value not in choices:
            raise ProblemError(f"{source}: {where} = {value!r} is not allowed; choose one of: {', '.join(choices)}")

    def describe(self) -> str:
        """One line for the reference: type, unit from the name, default, range or choices."""
        parts = [self.type]
        if self.required:
            parts.append("required")
        elif self.default is not None:
            parts.append(f"default {self.default!r}")
        if self.range_text():
            parts.append(f"allowed {self.range_text()}")
        if self.allowed_choices():
            parts.append("one of " + ", ".join(self.allowed_choices()))
        return "; ".join(parts)


def _show(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def keys_by_name(keys) -> dict[str, Key]:
    return {k.name: k for k in keys}


class Section:
    """The keys of one problem section (an endpoint, the sail, the objective) as read-only attributes.

    A section holds only the keys that are set; an unset key reads as None. Two sections are equal
    when they hold the same keys and values. Which keys a section may hold, and their defaults, are
    decided by the kind (or law) it names, when the problem is validated.
    """

    __slots__ = ("_values",)
    known: tuple = ()  # the keys of every registered kind (a key outside them is unknown)

    def __init__(self, **values):
        object.__setattr__(self, "_values", frozen({k: v for k, v in values.items() if v is not None}))

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        try:
            return self._values[name]
        except KeyError:
            if name in self.known_keys():
                return None
            raise AttributeError(
                f"{type(self).__name__} has no key {name!r}; keys: {', '.join(self.known_keys())}"
            ) from None

    def __setattr__(self, name, value):
        raise TypeError(f"{type(self).__name__} is frozen; use .replace({name}=...)")

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and dict(other._values) == dict(self._values)

    def __hash__(self) -> int:
        return hash((type(self).__name__, self._values))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self._values.items())})"

    def __reduce__(self):
        return (_rebuild_section, (type(self), dict(self._values)))

    @classmethod
    def known_keys(cls) -> tuple:
        return cls.known() if callable(cls.known) else tuple(cls.known)

    def get(self, key: str, default=None):
        return self._values.get(key, default)

    def values(self) -> Mapping:
        """The keys that are set, and their values."""
        return self._values

    def replace(self, **changes) -> "Section":
        """A copy with ``changes`` (a value of None removes the key)."""
        merged = dict(self._values)
        merged.update(changes)
        return type(self)(**merged)


def _rebuild_section(cls, values):
    return cls(**values)
