"""What the spacecraft knows of its own state: position fixes with noise, plus the accelerometer.

The onboard estimate at a time t is a batch least-squares fit over the last ``window_fixes``
position fixes (one every ``fix_interval_days``, e.g. daily ranging and angles from the ground,
``position_sigma_km`` 1-sigma per axis). Between the fixes the estimator propagates with gravity and
the accelerometer's measured propulsive acceleration, so the fit is a small correction (position and
velocity, per axis) of that prediction. An accelerometer measures the thrust with a constant bias
(``accelerometer_bias_m_s2`` 1-sigma per axis, per spacecraft), which bends the prediction by
b tau^2 / 2 over the window.

Since the estimator is linear and its dynamic model is exact apart from the bias, the estimation
error does not depend on the true state: it is the same least-squares fit applied to the fix noise
and the bias term alone (:meth:`NavigationModel.estimation_error`). With the defaults (3 km, 7
daily fixes) it is about 1.1 km in position and 7 mm/s in velocity, 1-sigma per axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.errors import PhysicalRangeError
from esail_opt.units import DAY_S


@dataclass(frozen=True)
class NavigationModel:
    """Position fixes and accelerometer of the onboard navigation (SI at the boundaries)."""

    fix_interval_days: float = 1.0
    position_sigma_km: float = 3.0
    window_fixes: int = 7
    accelerometer_bias_m_s2: float = 1e-9

    def __post_init__(self) -> None:
        for name, value, lo, hi in (("fix_interval_days", self.fix_interval_days, 1.0 / 24.0, 30.0),
                                    ("position_sigma_km", self.position_sigma_km, 0.0, 1e5),
                                    ("accelerometer_bias_m_s2", self.accelerometer_bias_m_s2, 0.0, 1e-5)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and lo <= value <= hi):
                raise PhysicalRangeError(f"navigation model: {name} = {value!r} is out of range; allowed: [{lo}, {hi}]")
        if isinstance(self.window_fixes, bool) or not isinstance(self.window_fixes, int) or not 2 <= self.window_fixes <= 100:
            raise PhysicalRangeError(f"navigation model: window_fixes = {self.window_fixes!r}; allowed: a whole number in [2, 100]")

    @property
    def fix_interval_s(self) -> float:
        return self.fix_interval_days * DAY_S

    def draw(self, rng: np.random.Generator, duration_s: float) -> tuple[np.ndarray, np.ndarray]:
        """One spacecraft's fix noise (n_fixes, 3) in m, fixes at 0, interval, ..., and its bias (3,) in m/s^2."""
        n_fixes = int(math.floor(duration_s / self.fix_interval_s + 1e-9)) + 1
        noise = rng.normal(0.0, self.position_sigma_km * 1e3, (n_fixes, 3))
        bias = rng.normal(0.0, self.accelerometer_bias_m_s2, 3)
        return noise, bias

    def estimation_error(self, t_s: float, fix_noise_m: np.ndarray, bias_m_s2: np.ndarray) -> np.ndarray:
        """Error of the onboard state estimate at ``t_s`` (estimate minus truth), (6, n_craft) in m and m/s.

        ``fix_noise_m`` is (n_fixes, 3, n_craft), ``bias_m_s2`` (3, n_craft). Before the second fix
        the estimate is the fix alone (position) and the launch state (velocity error 0).
        """
        last = min(int(math.floor(t_s / self.fix_interval_s + 1e-9)), fix_noise_m.shape[0] - 1)
        first = max(0, last - self.window_fixes + 1)
        if last - first < 1:
            return np.concatenate([fix_noise_m[last], np.zeros_like(fix_noise_m[last])], axis=0)
        tau = np.arange(first, last + 1) * self.fix_interval_s - t_s  # fix times relative to t (<= 0)
        residual = fix_noise_m[first:last + 1] + 0.5 * bias_m_s2[None] * tau[:, None, None] ** 2
        design = np.column_stack([np.ones_like(tau), tau])
        coef = np.linalg.pinv(design) @ residual.reshape(tau.size, -1)  # (2, 3 * n_craft)
        n = fix_noise_m.shape[2]
        return np.concatenate([coef[0].reshape(3, n), coef[1].reshape(3, n)], axis=0)


__all__ = ["NavigationModel"]
