"""Physics summary of the baseline sail designs of Toivanen & Janhunen (2009), Sec. 4.

Each design holds V0 in {10, 20, 30, 40} kV, the mass model of their Table 1, the reference density
n0 = 3.4 cm^-3, and the payload fraction solved so that the acceleration is 0.5 mm/s^2 in the design
wind (421 km/s, 12.15 eV). This is what the main job prints until a transfer is solved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.physics import coned_sail as cs
from esail_opt.physics.solar_wind import SolarWind, physical_acceleration_factor
from esail_opt.physics.thrust_law import SailDesign, sigma_design_kg_m_s
from esail_opt.units import AU_M

DESIGN_WIND = SolarWind(density_m3=3.4e6, speed_m_s=421.0e3, electron_temperature_ev=12.15)
DESIGN_ACCELERATION_M_S2 = 0.5e-3
BASELINE_VOLTAGES_V = (10e3, 20e3, 30e3, 40e3)


@dataclass(frozen=True)
class BaselineRow:
    max_voltage_kv: float
    payload_fraction: float
    thrust_per_length_mn_km: float
    tether_mass_g_km: float
    power_unit_mass_g_km: float
    acceleration_mm_s2: float
    radial_exponent_1p5au: float


def baseline_design(max_voltage_v: float) -> SailDesign:
    """The T&J (2009) design for ``max_voltage_v`` with the payload fraction solved for 0.5 mm/s^2."""
    return SailDesign(max_voltage_v=max_voltage_v).with_payload_for(
        DESIGN_ACCELERATION_M_S2, DESIGN_WIND.density_m3, DESIGN_WIND.speed_m_s, DESIGN_WIND.electron_temperature_ev
    )


def baseline_rows() -> list[BaselineRow]:
    rows = []
    w = DESIGN_WIND
    for v0 in BASELINE_VOLTAGES_V:
        d = baseline_design(v0)
        f = d.thrust_per_length_n_m(w.density_m3, w.speed_m_s, w.electron_temperature_ev)
        factor = physical_acceleration_factor(1.5 * AU_M, d, w)
        rows.append(
            BaselineRow(
                max_voltage_kv=v0 / 1e3,
                payload_fraction=d.payload_fraction,
                thrust_per_length_mn_km=f * 1e6,
                tether_mass_g_km=d.tether_mass_per_length_kg_m * 1e6,
                power_unit_mass_g_km=d.power_mass_per_length_kg_m * 1e6,
                acceleration_mm_s2=d.acceleration_m_s2(w.density_m3, w.speed_m_s, w.electron_temperature_ev) * 1e3,
                radial_exponent_1p5au=float(-np.log(factor) / np.log(1.5)),
            )
        )
    return rows


def summary() -> dict:
    """A JSON-ready physics summary of the baseline sail and of the thrust-vector laws."""
    from esail_opt.physics import log_shape as ls

    sigma = sigma_design_kg_m_s(20e3)
    w_min, w_max = ls.spin_rate_window(2000.0, sigma, 400e3, 1e-5, 0.1275)
    alphas = np.radians(np.linspace(0.0, 89.0, 8901))
    psi = np.degrees(cs.planar_thrust_angle_rad(alphas))
    rph = 2.0 * math.pi / 3600.0
    return {
        "designs": [row.__dict__ for row in baseline_rows()],
        "design_wind": DESIGN_WIND.__dict__,
        "flat_sail_max_thrust_angle_deg": float(psi.max()),
        "flat_sail_pitch_at_max_thrust_angle_deg": float(np.degrees(alphas[np.argmax(psi)])),
        "sigma_earth_20kv_kg_m_s": float(sigma),
        "spin_window_2km_rph": [float(w_min / rph), float(w_max / rph)],
    }


def format_summary(s: dict) -> str:
    """The summary as a plain-text table."""
    lines = [
        "Baseline E-sail designs (Toivanen & Janhunen 2009, Sec. 4): a0 = 0.5 mm/s^2 in the design wind",
        f"  n0 = {s['design_wind']['density_m3'] / 1e6:.2f} cm^-3, v = {s['design_wind']['speed_m_s'] / 1e3:.0f} km/s, "
        f"T_e = {s['design_wind']['electron_temperature_ev']:.2f} eV, two-line effective radius",
        "",
        f"  {'V0_kV':>6} {'eta':>7} {'thrust_mN_km':>13} {'tether_g_km':>12} {'power_g_km':>11} {'a0_mm_s2':>9} {'decay_exp':>9}",
    ]
    for r in s["designs"]:
        lines.append(
            f"  {r['max_voltage_kv']:6.0f} {r['payload_fraction']:7.4f} {r['thrust_per_length_mn_km']:13.5f} "
            f"{r['tether_mass_g_km']:12.3f} {r['power_unit_mass_g_km']:11.3f} {r['acceleration_mm_s2']:9.4f} "
            f"{r['radial_exponent_1p5au']:9.3f}"
        )
    lines += [
        "",
        f"  flat sail: largest thrust cone angle {s['flat_sail_max_thrust_angle_deg']:.2f} deg "
        f"at pitch {s['flat_sail_pitch_at_max_thrust_angle_deg']:.2f} deg",
        f"  Bassetto et al.: sigma_earth(20 kV) = {s['sigma_earth_20kv_kg_m_s']:.3e} kg/m/s, "
        f"spin window for L = 2 km: [{s['spin_window_2km_rph'][0]:.2f}, {s['spin_window_2km_rph'][1]:.2f}] rph",
    ]
    return "\n".join(lines)
