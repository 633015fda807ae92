"""Synthetic hourly solar wind, calibrated to the OMNI record, seeded and reproducible.

Speed and density are log-normal: ln V = m_V + s_V y_V(t), ln N = m_N + s_N y_N(t), where each
y is a unit-variance "seasonal" autoregression with the solar rotation period P = 27 days:

    y(t) = beta y(t - P) + sqrt(1 - beta^2) eta(t),   eta an Ornstein-Uhlenbeck process (time tau).

Its autocorrelation falls as exp(-lag / tau) over hours to days and comes back to beta after one
rotation: the 27-day recurrence of corotating streams. The two innovations eta_V, eta_N are
correlated so that corr(ln V, ln N) matches the record. The defaults are the statistics of the
OMNI2 hours 1999-2018 (see ``docs/readings.md``; ``tests/test_wind.py`` measures them); :meth:`SyntheticWind.calibrate` fits any record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime

import numpy as np

from esail_opt.wind.omni import WindRecord
from esail_opt.wind.recursion import recursion
from esail_opt.wind.statistics import RECURRENCE_HOURS, wind_statistics


@dataclass(frozen=True)
class SyntheticWind:
    """Parameters of the synthetic wind (ln of SI values; times in hours)."""

    log_speed_mean: float = 12.95606  # ln(m/s); OMNI2 1999-2018
    log_speed_std: float = 0.22698
    log_density_mean: float = 15.37929  # ln(m^-3)
    log_density_std: float = 0.67775
    correlation: float = -0.4852  # corr(ln V, ln N)
    speed_efold_hours: float = 57.4
    density_efold_hours: float = 26.9
    speed_recurrence: float = 0.500  # autocorrelation after one solar rotation
    density_recurrence: float = 0.287
    period_hours: float = RECURRENCE_HOURS

    @classmethod
    def calibrate(cls, record: WindRecord) -> "SyntheticWind":
        """Fit the parameters to a record's moments, correlation, e-folding times and recurrence."""
        s = wind_statistics(record)
        return cls(
            s["log_speed_mean"],
            s["log_speed_std"],
            s["log_density_mean"],
            s["log_density_std"],
            s["corr_log_speed_log_density"],
            s["speed_efold_hours"],
            s["log_density_efold_hours"],
            max(0.0, s["speed_acf_27d"]),
            max(0.0, s["log_density_acf_27d"]),
        )

    def innovation_correlation(self) -> float:
        """Correlation of the OU innovations that gives ``correlation`` between ln V and ln N."""
        bv, bn = self.speed_recurrence, self.density_recurrence
        rho_ou = self.correlation * (1.0 - bv * bn) / math.sqrt((1.0 - bv**2) * (1.0 - bn**2))
        a, b = 1.0 / self.speed_efold_hours, 1.0 / self.density_efold_hours
        return float(np.clip(rho_ou * (a + b) / (2.0 * math.sqrt(a * b)), -1.0, 1.0))

    def sample(self, hours: int, seed: int | None = 0, start: datetime = datetime(2030, 1, 1)) -> WindRecord:
        """``hours`` hourly samples; the same seed gives the same series."""
        rng = np.random.default_rng(seed)
        period = int(round(self.period_hours))
        burn = 8 * period
        n = hours + burn
        rho = self.innovation_correlation()
        e1 = rng.standard_normal(n)
        e2 = rho * e1 + math.sqrt(1.0 - rho**2) * rng.standard_normal(n)
        ys = []
        for e, tau, beta in (
            (e1, self.speed_efold_hours, self.speed_recurrence),
            (e2, self.density_efold_hours, self.density_recurrence),
        ):
            phi = math.exp(-1.0 / tau)
            eta = recursion(e, math.sqrt(1.0 - phi**2), phi)  # OU with unit variance
            y = recursion(eta, math.sqrt(1.0 - beta**2), beta, lag=period)  # seasonal AR, unit variance
            ys.append(y[burn:])
        speed = np.exp(self.log_speed_mean + self.log_speed_std * ys[0])
        density = np.exp(self.log_density_mean + self.log_density_std * ys[1])
        return WindRecord(start, np.arange(hours, dtype=float), density, speed, f"synthetic (seed {seed})")


def nominal_wind(
    hours: int, density_m3: float = 3.4e6, speed_m_s: float = 421e3, start: datetime = datetime(2030, 1, 1)
) -> WindRecord:
    """A constant wind (the T&J 2009 design wind by default) as a record."""
    return WindRecord(
        start, np.arange(hours, dtype=float), np.full(hours, density_m3), np.full(hours, speed_m_s), "nominal"
    )


__all__ = ["SyntheticWind", "nominal_wind"]
