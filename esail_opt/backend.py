"""One code path for symbolic (CasADi) and numeric (float, numpy) evaluation.

Every physical law in esail_opt is written once with the functions of this module. When any argument
is a CasADi ``SX``, ``MX`` or ``DM`` the CasADi operation is used; otherwise numpy's. Range checks
(:func:`check_range`) apply to numeric inputs only: a symbol has no value to check.

Vectors are 3-element column vectors for CasADi and arrays whose *first* axis has length 3 for
numpy, so that ``(3, n)`` arrays evaluate a law for ``n`` points at once.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from esail_opt.errors import PhysicalRangeError

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*xs: Any) -> bool:
    """True when any argument is a CasADi matrix (SX, MX or DM)."""
    return any(isinstance(x, _CASADI_TYPES) for x in xs)


def _pick(*xs: Any):
    return ca if is_symbolic(*xs) else np


def sqrt(x):
    return _pick(x).sqrt(x)


def exp(x):
    return _pick(x).exp(x)


def log(x):
    return _pick(x).log(x)


def sin(x):
    return _pick(x).sin(x)


def cos(x):
    return _pick(x).cos(x)


def tan(x):
    return _pick(x).tan(x)


def arccos(x):
    return ca.acos(x) if is_symbolic(x) else np.arccos(x)


def arctan2(y, x):
    return ca.atan2(y, x) if is_symbolic(y, x) else np.arctan2(y, x)


def fmax(a, b):
    return ca.fmax(a, b) if is_symbolic(a, b) else np.maximum(a, b)


def fmin(a, b):
    return ca.fmin(a, b) if is_symbolic(a, b) else np.minimum(a, b)


def if_else(cond, a, b):
    """Elementwise ``a if cond else b`` (both branches are evaluated)."""
    if is_symbolic(cond, a, b):
        return ca.if_else(cond, a, b)
    return np.where(cond, a, b)


def vector(*components):
    """Stack scalar components into a vector (column for CasADi, first axis for numpy); 3 for RTN vectors."""
    if is_symbolic(*components):
        return ca.vertcat(*components)
    return np.stack(np.broadcast_arrays(*[np.asarray(c, dtype=float) for c in components]))


def components(v):
    """Split a 3-vector into its three components."""
    if is_symbolic(v):
        return v[0], v[1], v[2]
    v = np.asarray(v, dtype=float)
    return v[0], v[1], v[2]


def dot(a, b):
    """Scalar product of two 3-vectors."""
    ax, ay, az = components(a)
    bx, by, bz = components(b)
    return ax * bx + ay * by + az * bz


def cross(a, b):
    """Vector product of two 3-vectors."""
    ax, ay, az = components(a)
    bx, by, bz = components(b)
    return vector(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


def norm(v):
    """Euclidean norm of a 3-vector."""
    return sqrt(dot(v, v))


def scale(s, v):
    """Scalar (or per-point array) times a 3-vector."""
    if is_symbolic(s, v):
        return s * v
    s = np.asarray(s, dtype=float)
    v = np.asarray(v, dtype=float)
    missing = s.ndim - (v.ndim - 1)
    if missing > 0:  # a single vector times many scalars: broadcast the vector over the points
        v = v.reshape(v.shape + (1,) * missing)
    return s[None, ...] * v


def add(*vectors):
    """Sum of 3-vectors, broadcasting a single vector ``(3,)`` against point sets ``(3, n)``."""
    if is_symbolic(*vectors):
        total = vectors[0]
        for v in vectors[1:]:
            total = total + v
        return total
    arrays = [np.asarray(v, dtype=float) for v in vectors]
    ndim = max(a.ndim for a in arrays)
    return sum(a.reshape(a.shape + (1,) * (ndim - a.ndim)) for a in arrays)


def check_range(
    name: str,
    value: Any,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    unit: str = "",
) -> None:
    """Raise :class:`PhysicalRangeError` when a numeric ``value`` leaves its allowed range.

    Symbolic values are not checked. Arrays are checked element by element; the message quotes the
    first offending element.

    Parameters
    ----------
    name
        Parameter name as the user wrote it, quoted in the message.
    value
        Float, numpy array or CasADi expression.
    low, high
        Bounds of the allowed range (``None``: unbounded on that side).
    low_inclusive, high_inclusive
        Whether the bounds themselves are allowed.
    unit
        Unit appended to the numbers in the message.
    """
    if is_symbolic(value):
        return
    arr = np.asarray(value, dtype=float)
    bad = ~np.isfinite(arr)
    if low is not None:
        bad |= (arr < low) if low_inclusive else (arr <= low)
    if high is not None:
        bad |= (arr > high) if high_inclusive else (arr >= high)
    if np.any(bad):
        first = arr[bad].flat[0] if arr.ndim else float(arr)
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "[" if (low is not None and low_inclusive) else "("
        hb = "]" if (high is not None and high_inclusive) else ")"
        u = f" {unit}" if unit else ""
        raise PhysicalRangeError(f"{name} = {first:g}{u} is outside its physical range {lb}{lo}, {hi}{hb}{u}")
