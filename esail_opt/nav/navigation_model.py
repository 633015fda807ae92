"""What the spacecraft knows of its own state: position fixes with noise and outages, plus the accelerometer.

The onboard estimate at a time t is a batch least-squares fit over the last ``window_fixes``
position fixes that were taken (one every ``fix_interval_days``, e.g. daily ranging and angles from
the ground, ``position_sigma_km`` 1-sigma per axis). Near solar conjunction, while the
Sun-Earth-spacecraft angle is below ``conjunction_angle_deg``, no fixes are taken (two to four weeks
for a Mars transfer; the ground station's track is the plan's departure orbit, Earth's for every
shipped problem): the estimate then rests on older fixes and the accelerometer. Between the fixes
the estimator propagates with gravity and the accelerometer's measured propulsive acceleration, so
the fit is a small correction (position and velocity, per axis) of that prediction. The
accelerometer errs by a constant bias (``accelerometer_bias_m_s2`` 1-sigma per axis, per
spacecraft), a scale-factor error (``accelerometer_scale_sigma``, per spacecraft: it errs by that
share of the thrust it measures) and a white noise (``accelerometer_noise_m_s2_rthz``); the error
acceleration e bends the prediction by e tau^2 / 2 over the window (the noise by its double integral).

Since the estimator is linear and its dynamic model is exact apart from these errors, the estimation
error does not depend on the true state: it is the same least-squares fit applied to the fix noise
and the accelerometer's error terms alone (:meth:`NavigationModel.estimation_error`). With the
defaults (3 km, 7 daily fixes) it is about 2.0 km in position and 6.6 mm/s in velocity, 1-sigma per
axis (the fit's covariance at the newest fix). The defaults of the accelerometer are assumptions of a
navigation-grade instrument after in-flight calibration (bias 1e-9 m/s^2, scale 1e-4, noise
1e-8 m/s^2/sqrt(Hz)); the conjunction angle of 3 deg is the usual limit of ranging near the Sun.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.errors import PhysicalRangeError
from esail_opt.units import DAY_S


@dataclass(frozen=True)
class NavigationDraw:
    """One spacecraft's navigation errors: fix noise (n_fixes, 3) m, bias (3,) m/s^2, scale (1,), noise walk (n_fixes, 6)."""

    fix_noise_m: np.ndarray
    bias_m_s2: np.ndarray
    scale: float
    walk: np.ndarray  # the double integral (m) and integral (m/s) of the accelerometer's noise at the fix times


@dataclass(frozen=True)
class NavigationModel:
    """Position fixes and accelerometer of the onboard navigation (SI at the boundaries)."""

    fix_interval_days: float = 1.0
    position_sigma_km: float = 3.0
    window_fixes: int = 7
    accelerometer_bias_m_s2: float = 1e-9
    accelerometer_scale_sigma: float = 1e-4
    accelerometer_noise_m_s2_rthz: float = 1e-8
    conjunction_angle_deg: float = 3.0

    def __post_init__(self) -> None:
        for name, lo, hi in (
            ("fix_interval_days", 1.0 / 24.0, 30.0),
            ("position_sigma_km", 0.0, 1e5),
            ("accelerometer_bias_m_s2", 0.0, 1e-5),
            ("accelerometer_scale_sigma", 0.0, 0.1),
            ("accelerometer_noise_m_s2_rthz", 0.0, 1e-4),
            ("conjunction_angle_deg", 0.0, 30.0),
        ):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or not lo <= value <= hi
            ):
                raise PhysicalRangeError(f"navigation model: {name} = {value!r} is out of range; allowed: [{lo}, {hi}]")
        if (
            isinstance(self.window_fixes, bool)
            or not isinstance(self.window_fixes, int)
            or not 2 <= self.window_fixes <= 100
        ):
            raise PhysicalRangeError(
                f"navigation model: window_fixes = {self.window_fixes!r}; allowed: a whole number in [2, 100]"
            )

    @classmethod
    def exact(cls) -> "NavigationModel":
        """A spacecraft that knows its state exactly (for tests and comparisons)."""
        return cls(
            position_sigma_km=0.0,
            accelerometer_bias_m_s2=0.0,
            accelerometer_scale_sigma=0.0,
            accelerometer_noise_m_s2_rthz=0.0,
            conjunction_angle_deg=0.0,
        )

    @property
    def fix_interval_s(self) -> float:
        return self.fix_interval_days * DAY_S

    def n_fixes(self, duration_s: float) -> int:
        return int(math.floor(duration_s / self.fix_interval_s + 1e-9)) + 1

    def draw(self, rng: np.random.Generator, duration_s: float) -> NavigationDraw:
        """One spacecraft's navigation errors over a flight of ``duration_s`` (fixes at 0, interval, ...)."""
        n = self.n_fixes(duration_s)
        noise = rng.normal(0.0, self.position_sigma_km * 1e3, (n, 3))
        bias = rng.normal(0.0, self.accelerometer_bias_m_s2, 3)
        scale = float(rng.normal(0.0, self.accelerometer_scale_sigma))
        dt = self.fix_interval_s
        dv = np.cumsum(rng.normal(0.0, self.accelerometer_noise_m_s2_rthz * math.sqrt(dt), (n, 3)), axis=0)
        dv[0] = 0.0
        dp = np.concatenate([np.zeros((1, 3)), np.cumsum(0.5 * dt * (dv[1:] + dv[:-1]), axis=0)])
        return NavigationDraw(noise, bias, scale, np.concatenate([dp, dv], axis=1))

    def fixes_taken(self, fix_times_s: np.ndarray, spacecraft_m: np.ndarray, station_m: np.ndarray) -> np.ndarray:
        """Which fixes are taken (bool per fix): the Sun-Earth-spacecraft angle at least ``conjunction_angle_deg``.

        ``spacecraft_m`` and ``station_m`` (3, n_fixes): heliocentric positions at the fix times.
        """
        to_sun = -station_m
        to_craft = spacecraft_m - station_m
        cos = np.sum(to_sun * to_craft, axis=0) / np.maximum(
            np.linalg.norm(to_sun, axis=0) * np.linalg.norm(to_craft, axis=0), 1e-300
        )
        return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))) >= self.conjunction_angle_deg

    def estimation_error(
        self,
        t_s: float,
        fix_noise_m: np.ndarray,
        bias_m_s2: np.ndarray,
        taken: np.ndarray | None = None,
        walk: np.ndarray | None = None,
    ) -> np.ndarray:
        """Error of the onboard state estimate at ``t_s`` (estimate minus truth), (6, n_craft) in m and m/s.

        ``fix_noise_m`` is (n_fixes, 3, n_craft); ``bias_m_s2`` (3, n_craft) the accelerometer's error
        acceleration over the window (its bias plus its scale error times the thrust); ``taken`` (n_fixes,)
        which fixes were taken (default all); ``walk`` (n_fixes, 6, n_craft) the accelerometer noise's
        integrals (:meth:`draw`). Before the second fix the estimate is the fix alone (position) and the
        launch state (velocity error 0).
        """
        last = min(int(math.floor(t_s / self.fix_interval_s + 1e-9)), fix_noise_m.shape[0] - 1)
        ids = np.arange(last + 1) if taken is None else np.flatnonzero(taken[: last + 1])
        if ids.size == 0:
            ids = np.array([0])  # the launch fix
        ids = ids[-self.window_fixes :]
        if ids.size < 2:
            return np.concatenate([fix_noise_m[ids[-1]], np.zeros_like(fix_noise_m[ids[-1]])], axis=0)
        tau = ids * self.fix_interval_s - t_s  # fix times relative to t (<= 0)
        residual = fix_noise_m[ids] + 0.5 * bias_m_s2[None] * tau[:, None, None] ** 2
        if walk is not None:  # the noise's bend: D(tau) = dp(t + tau) - dp(t) - dv(t) tau
            frac = t_s / self.fix_interval_s - last
            nxt = min(last + 1, walk.shape[0] - 1)
            now = (1.0 - frac) * walk[last] + frac * walk[nxt]  # (6, n)
            residual = residual + walk[ids, :3] - now[None, :3] - now[None, 3:] * tau[:, None, None]
        design = np.column_stack([np.ones_like(tau), tau])
        coef = np.linalg.pinv(design) @ residual.reshape(tau.size, -1)  # (2, 3 * n_craft)
        n = fix_noise_m.shape[2]
        return np.concatenate([coef[0].reshape(3, n), coef[1].reshape(3, n)], axis=0)


__all__ = ["NavigationDraw", "NavigationModel"]
