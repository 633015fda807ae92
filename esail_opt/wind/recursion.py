"""Linear recursions y[n] = gain x[n] + coefficient y[n - lag], in numpy (what scipy.signal.lfilter did here).

The synthetic wind filters white noise through an AR(1) (lag 1) and a seasonal AR (lag = the solar
rotation in hours). Both are exact here, without a Python loop over samples: a seasonal recursion
runs over whole rotations at once (one vector step per lag), and an AR(1) over blocks, each block the
product with the lower-triangular matrix of powers of the coefficient plus its carry from the block
before. Importing scipy.signal for this cost a command more time than the flights it served.
"""

from __future__ import annotations

import numpy as np

AR1_BLOCK = 128  # samples per block of the AR(1): powers of the coefficient up to this stay well inside float range


def recursion(x: np.ndarray, gain: float, coefficient: float, lag: int = 1) -> np.ndarray:
    """y with y[n] = gain x[n] + coefficient y[n - lag] (y = 0 before the start), for |coefficient| < 1."""
    x = np.asarray(x, dtype=float)
    if lag < 1:
        raise ValueError(f"lag = {lag!r}: a positive number of samples")
    if lag > 1:
        return _seasonal(x, gain, coefficient, lag)
    return _ar1(x, gain, coefficient)


def _seasonal(x, gain, coefficient, lag):
    n = x.size
    rows = -(-n // lag)
    padded = np.zeros(rows * lag)
    padded[:n] = gain * x
    grid = padded.reshape(rows, lag)
    for j in range(1, rows):
        grid[j] += coefficient * grid[j - 1]
    return grid.ravel()[:n]


def _ar1(x, gain, coefficient):
    n = x.size
    block = min(AR1_BLOCK, max(n, 1))
    rows = -(-n // block)
    padded = np.zeros(rows * block)
    padded[:n] = gain * x
    k = np.arange(block)
    powers = np.where(k[:, None] >= k[None, :], coefficient ** np.clip(k[:, None] - k[None, :], 0, None), 0.0)
    within = padded.reshape(rows, block) @ powers.T  # each block as if it started from rest
    carry = coefficient ** (k + 1)  # how the previous block's last value reaches each sample
    last = 0.0
    for j in range(rows):
        within[j] += carry * last
        last = within[j, -1]
    return within.ravel()[:n]


__all__ = ["recursion"]
