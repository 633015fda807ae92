"""Statistics of an hourly solar wind record: moments, correlation, memory and recurrence."""

from __future__ import annotations

import numpy as np

RECURRENCE_HOURS = 27.0 * 24.0  # solar rotation seen from Earth, about 27 days


def autocorrelation(x: np.ndarray, max_lag: int) -> np.ndarray:
    """Autocorrelation of an evenly sampled series (NaN-free) for lags 0..max_lag, by FFT."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = x.size
    f = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[: max_lag + 1]
    return acf / acf[0] * n / (n - np.arange(max_lag + 1))


def e_folding_hours(acf: np.ndarray) -> float | None:
    """First lag (hours, interpolated) where the autocorrelation falls to 1/e."""
    below = np.flatnonzero(acf < np.exp(-1.0))
    if below.size == 0:
        return None  # the memory is longer than the lags computed
    i = int(below[0])
    a, b = acf[i - 1], acf[i]
    return float(i - 1 + (a - np.exp(-1.0)) / (a - b))


def wind_statistics(record) -> dict:
    """Means, medians, spreads, corr(ln V, ln N), e-folding times and the 27-day recurrence.

    Moments use the hours with both values; the memory statistics use the gap-bridged series. A
    series that does not vary (the constant nominal wind) has no correlation, memory or recurrence:
    those entries are ``None`` and ``undefined`` says why (never NaN or infinity).
    """
    ok = record.complete
    v = record.speed_m_s[ok] / 1e3
    n = record.density_m3[ok] / 1e6
    bridged = record.bridged() if not np.all(ok) else record
    lag = int(RECURRENCE_HOURS) + 24
    constant = [name for name, x in (("speed", v), ("density", n)) if np.ptp(x) == 0.0]
    out: dict[str, float | int | str | None] = {
        "hours": int(ok.sum()),
        "speed_mean_km_s": float(v.mean()),
        "speed_median_km_s": float(np.median(v)),
        "speed_std_km_s": float(v.std()),
        "density_mean_cm3": float(n.mean()),
        "density_median_cm3": float(np.median(n)),
        "density_std_cm3": float(n.std()),
        "log_speed_mean": float(np.log(v * 1e3).mean()),
        "log_speed_std": float(np.log(v).std()),
        "log_density_mean": float(np.log(n * 1e6).mean()),
        "log_density_std": float(np.log(n).std()),
        "corr_log_speed_log_density": None,
        "speed_efold_hours": None,
        "log_density_efold_hours": None,
        "speed_acf_27d": None,
        "log_density_acf_27d": None,
    }
    if not constant:
        out["corr_log_speed_log_density"] = float(np.corrcoef(np.log(v), np.log(n))[0, 1])
    if "speed" not in constant and bridged.speed_m_s.size > lag:
        acf_v = autocorrelation(bridged.speed_m_s, lag)
        out["speed_efold_hours"] = e_folding_hours(acf_v)
        out["speed_acf_27d"] = float(acf_v[int(RECURRENCE_HOURS)])
    if "density" not in constant and bridged.density_m3.size > lag:
        acf_n = autocorrelation(np.log(bridged.density_m3), lag)
        out["log_density_efold_hours"] = e_folding_hours(acf_n)
        out["log_density_acf_27d"] = float(acf_n[int(RECURRENCE_HOURS)])
    if constant:
        out["undefined"] = (
            f"constant {' and '.join(constant)}: the correlation and the memory statistics of a "
            "series that does not vary are undefined"
        )
    elif any(out[k] is None for k in ("speed_efold_hours", "log_density_efold_hours")):
        out["undefined"] = f"record shorter than {lag} hours: the memory statistics need a longer record"
    return out
