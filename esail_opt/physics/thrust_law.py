"""Plasma thrust law and mass model of the E-sail.

Toivanen & Janhunen (2009), Eqs. (2)-(7), after Janhunen & Sandroos (2007) in the notation of
Mengali et al. (2008); the design parameter sigma of Bassetto, Mengali & Quarta (2019), Eq. (4).

All functions take SI values (V, m^-3, m/s, eV only where the name says ``_ev``) and accept CasADi
symbols as well as floats and numpy arrays (see :mod:`esail_opt.backend`). Numeric inputs are checked
against their physical range.

Readings adopted (see ``docs/readings.md``): in Eq. (3) the electron temperature enters in joules
(T_e[eV] times e), both under the square root and in the Debye length; Eq. (5) is the current per
wire and Eq. (6) carries the multiline factor k_t; Eq. (2) includes the (1 - eta) payload factor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from esail_opt import backend as bk
from esail_opt.units import (
    ELECTRON_MASS_KG,
    ELEMENTARY_CHARGE_C,
    EV_J,
    PROTON_MASS_KG,
    VACUUM_PERMITTIVITY_F_M,
)

EffectiveRadius = Literal["two_line", "wire"]

#: Numerical coefficient of the thrust law, Toivanen & Janhunen (2009), Eq. (3).
THRUST_COEFFICIENT = 6.18


def _check_wind(density_m3, speed_m_s, electron_temperature_ev) -> None:
    bk.check_range("density_m3", density_m3, 0.0, None, low_inclusive=False, unit="m^-3")
    bk.check_range("speed_m_s", speed_m_s, 0.0, None, low_inclusive=False, unit="m/s")
    bk.check_range("electron_temperature_ev", electron_temperature_ev, 0.0, None, low_inclusive=False, unit="eV")


def effective_radius_m(wire_radius_m, tether_width_m, kind: EffectiveRadius = "two_line"):
    """Effective electric radius of a tether.

    ``"two_line"``: geometric mean sqrt(r_w w_t), the two-line tether of Janhunen & Sandroos (2007)
    used by Toivanen & Janhunen (2009) below Eq. (3); ``"wire"``: the single-wire radius r_w used by
    Mengali et al. (2008).
    """
    bk.check_range("wire_radius_m", wire_radius_m, 0.0, None, low_inclusive=False, unit="m")
    if kind == "wire":
        return wire_radius_m
    if kind == "two_line":
        bk.check_range("tether_width_m", tether_width_m, 0.0, None, low_inclusive=False, unit="m")
        return bk.sqrt(wire_radius_m * tether_width_m)
    raise ValueError(f"effective radius kind = {kind!r} is not one of 'two_line', 'wire'")


def debye_length_m(density_m3, electron_temperature_ev):
    """Electron Debye length sqrt(eps0 T_e / (n e^2)) with T_e in joules (m)."""
    te_j = electron_temperature_ev * EV_J
    return bk.sqrt(VACUUM_PERMITTIVITY_F_M * te_j / (density_m3 * ELEMENTARY_CHARGE_C**2))


def thrust_per_length_n_m(
    voltage_v,
    density_m3,
    speed_m_s,
    electron_temperature_ev,
    effective_radius,
):
    """E-sail thrust per unit tether length sigma_F (N/m), Toivanen & Janhunen (2009), Eq. (3).

    Parameters
    ----------
    voltage_v
        Tether voltage V (V), > 0.
    density_m3
        Solar wind density n (m^-3), > 0.
    speed_m_s
        Solar wind speed v_sw (m/s), > 0.
    electron_temperature_ev
        Electron temperature T_e (eV), > 0; converted to joules inside.
    effective_radius
        Effective tether radius (m), see :func:`effective_radius_m`.

    Returns
    -------
    Thrust per unit length, N/m. About 5e-8 N/m at 10 kV, 400 km/s, 7.3 cm^-3, 12 eV with the
    two-line radius (Toivanen & Janhunen 2009, Sec. 1).
    """
    _check_wind(density_m3, speed_m_s, electron_temperature_ev)
    bk.check_range("voltage_v", voltage_v, 0.0, None, low_inclusive=False, unit="V")
    bk.check_range("effective_radius", effective_radius, 0.0, None, low_inclusive=False, unit="m")
    te_j = electron_temperature_ev * EV_J
    ion_energy_ratio = PROTON_MASS_KG * speed_m_s**2 / (ELEMENTARY_CHARGE_C * voltage_v)
    log_term = bk.log(2.0 * debye_length_m(density_m3, electron_temperature_ev) / effective_radius)
    numerator = (
        THRUST_COEFFICIENT * PROTON_MASS_KG * speed_m_s**2 * bk.sqrt(density_m3 * VACUUM_PERMITTIVITY_F_M * te_j)
    )
    return numerator / (ELEMENTARY_CHARGE_C * bk.sqrt(bk.exp(ion_energy_ratio * log_term) - 1.0))


def tether_mass_per_length_kg_m(wire_radius_m, wire_density_kg_m3, multiline_factor=4.3):
    """Tether mass per unit length sigma_mt = k_t pi rho_w r_w^2 (kg/m), Eq. (4) of T&J (2009).

    ``multiline_factor`` is k_t (4.3 for a four-line tether).
    """
    bk.check_range("wire_radius_m", wire_radius_m, 0.0, None, low_inclusive=False, unit="m")
    bk.check_range("wire_density_kg_m3", wire_density_kg_m3, 0.0, None, low_inclusive=False, unit="kg/m^3")
    bk.check_range("multiline_factor", multiline_factor, 1.0, None)
    return multiline_factor * 3.141592653589793 * wire_density_kg_m3 * wire_radius_m**2


def oml_current_per_length_a_m(voltage_v, density_m3, wire_radius_m):
    """OML electron current per unit length of one wire sigma_I = 2 r_w e n sqrt(2 e V / m_e) (A/m).

    Toivanen & Janhunen (2009), Eq. (5), valid for e V >> T_e.
    """
    bk.check_range("voltage_v", voltage_v, 0.0, None, unit="V")
    bk.check_range("density_m3", density_m3, 0.0, None, unit="m^-3")
    bk.check_range("wire_radius_m", wire_radius_m, 0.0, None, low_inclusive=False, unit="m")
    return (
        2.0
        * wire_radius_m
        * ELEMENTARY_CHARGE_C
        * density_m3
        * bk.sqrt(2.0 * ELEMENTARY_CHARGE_C * voltage_v / ELECTRON_MASS_KG)
    )


def power_unit_mass_per_length_kg_m(
    max_voltage_v, reference_density_m3, wire_radius_m, mass_to_power_kg_w, multiline_factor=4.3
):
    """Power-unit mass per tether length sigma_mb = beta k_t sigma_I(V0, n0) V0 (kg/m), Eq. (6).

    The power system (solar panels, electron gun) is sized to hold the maximum voltage V0 at the
    reference density n0: sigma_mb = 2 k_t beta n0 r_w sqrt(2 e^3 V0^3 / m_e).
    """
    bk.check_range("mass_to_power_kg_w", mass_to_power_kg_w, 0.0, None, unit="kg/W")
    current = oml_current_per_length_a_m(max_voltage_v, reference_density_m3, wire_radius_m)
    return mass_to_power_kg_w * multiline_factor * current * max_voltage_v


def power_limited_voltage_v(max_voltage_v, reference_density_m3, density_m3):
    """Tether voltage the power unit can hold: V = V0 min(1, (n0/n)^(2/3)) (V), T&J (2009), Eq. (7)."""
    bk.check_range("max_voltage_v", max_voltage_v, 0.0, None, low_inclusive=False, unit="V")
    bk.check_range("reference_density_m3", reference_density_m3, 0.0, None, low_inclusive=False, unit="m^-3")
    bk.check_range("density_m3", density_m3, 0.0, None, low_inclusive=False, unit="m^-3")
    return max_voltage_v * bk.fmin(1.0, (reference_density_m3 / density_m3) ** (2.0 / 3.0))


def acceleration_m_s2(thrust_per_length, power_mass_per_length, tether_mass_per_length, payload_fraction):
    """Spacecraft acceleration a = (1 - eta) sigma_F / (sigma_mb + sigma_mt) (m/s^2), T&J (2009), Eq. (2)."""
    bk.check_range("payload_fraction", payload_fraction, 0.0, 1.0, high_inclusive=False)
    return (1.0 - payload_fraction) * thrust_per_length / (power_mass_per_length + tether_mass_per_length)


def payload_fraction_for_acceleration(
    target_acceleration_m_s2, thrust_per_length, power_mass_per_length, tether_mass_per_length
):
    """Payload mass fraction eta that gives a target acceleration: the inverse of Eq. (2) of T&J (2009).

    Raises a range error (numeric input) when the sail cannot reach the target even with no payload.
    """
    eta = 1.0 - target_acceleration_m_s2 * (power_mass_per_length + tether_mass_per_length) / thrust_per_length
    bk.check_range("payload_fraction (solved for the target acceleration)", eta, 0.0, 1.0, high_inclusive=False)
    return eta


def sigma_design_kg_m_s(voltage_v, density_m3=5.0e6, wind_potential_v=1.0e3):
    """Design parameter sigma = 0.18 max(0, V - V_w) sqrt(eps0 m_p n) (kg/m/s), Bassetto et al. (2019), Eq. (4).

    The force per tether length at normal incidence is sigma u. Defaults: n = 5e6 m^-3 and
    V_w = 1 kV, the values of Bassetto et al. at 1 au; 20 kV gives about 9.3e-13 kg/m/s.
    """
    bk.check_range("voltage_v", voltage_v, 0.0, None, unit="V")
    bk.check_range("density_m3", density_m3, 0.0, None, low_inclusive=False, unit="m^-3")
    bk.check_range("wind_potential_v", wind_potential_v, 0.0, None, unit="V")
    if not bk.is_symbolic(voltage_v, wind_potential_v):
        bk.check_range(
            "voltage_v - wind_potential_v",
            voltage_v - wind_potential_v,
            0.0,
            None,
            low_inclusive=False,
            unit="V",
        )
    return (
        0.18
        * bk.fmax(0.0, voltage_v - wind_potential_v)
        * bk.sqrt(VACUUM_PERMITTIVITY_F_M * PROTON_MASS_KG * density_m3)
    )


@dataclass(frozen=True)
class SailDesign:
    """A physical E-sail design: tethers, voltage, power system and masses (SI).

    The default values are those of Toivanen & Janhunen (2009), Table 1 (after Mengali et al. 2008),
    with the design solar wind of their Sec. 4 (n0 = 3.4 cm^-3 reference density, 421 km/s,
    12.15 eV).
    """

    max_voltage_v: float = 10.0e3
    wire_radius_m: float = 10.0e-6
    tether_width_m: float = 0.025
    wire_density_kg_m3: float = 4000.0
    multiline_factor: float = 4.3
    mass_to_power_kg_w: float = 0.25
    payload_fraction: float = 0.72
    reference_density_m3: float = 3.4e6
    effective_radius: EffectiveRadius = "two_line"

    def __post_init__(self) -> None:
        bk.check_range("max_voltage_v", self.max_voltage_v, 0.0, None, low_inclusive=False, unit="V")
        bk.check_range("payload_fraction", self.payload_fraction, 0.0, 1.0, high_inclusive=False)
        bk.check_range("reference_density_m3", self.reference_density_m3, 0.0, None, low_inclusive=False)
        effective_radius_m(self.wire_radius_m, self.tether_width_m, self.effective_radius)
        tether_mass_per_length_kg_m(self.wire_radius_m, self.wire_density_kg_m3, self.multiline_factor)

    @property
    def radius_m(self) -> float:
        """Effective tether radius (m)."""
        return effective_radius_m(self.wire_radius_m, self.tether_width_m, self.effective_radius)

    @property
    def tether_mass_per_length_kg_m(self) -> float:
        return tether_mass_per_length_kg_m(self.wire_radius_m, self.wire_density_kg_m3, self.multiline_factor)

    @property
    def power_mass_per_length_kg_m(self) -> float:
        return power_unit_mass_per_length_kg_m(
            self.max_voltage_v,
            self.reference_density_m3,
            self.wire_radius_m,
            self.mass_to_power_kg_w,
            self.multiline_factor,
        )

    def voltage_v(self, density_m3, throttle=1.0):
        """Applied voltage: the throttle times the power-limited voltage of Eq. (7)."""
        return throttle * power_limited_voltage_v(self.max_voltage_v, self.reference_density_m3, density_m3)

    def thrust_per_length_n_m(self, density_m3, speed_m_s, electron_temperature_ev, throttle=1.0):
        """Thrust per tether length (N/m) in a given solar wind, with the power-limited voltage."""
        return thrust_per_length_n_m(
            self.voltage_v(density_m3, throttle), density_m3, speed_m_s, electron_temperature_ev, self.radius_m
        )

    def acceleration_m_s2(self, density_m3, speed_m_s, electron_temperature_ev, throttle=1.0):
        """Acceleration at normal incidence (m/s^2), Eq. (2), for a given solar wind."""
        return acceleration_m_s2(
            self.thrust_per_length_n_m(density_m3, speed_m_s, electron_temperature_ev, throttle),
            self.power_mass_per_length_kg_m,
            self.tether_mass_per_length_kg_m,
            self.payload_fraction,
        )

    def with_payload_for(
        self, target_acceleration_m_s2: float, density_m3: float, speed_m_s: float, electron_temperature_ev: float
    ) -> "SailDesign":
        """The same sail with the payload fraction that gives ``target_acceleration_m_s2`` in this wind."""
        from dataclasses import replace

        eta = payload_fraction_for_acceleration(
            target_acceleration_m_s2,
            self.thrust_per_length_n_m(density_m3, speed_m_s, electron_temperature_ev),
            self.power_mass_per_length_kg_m,
            self.tether_mass_per_length_kg_m,
        )
        return replace(self, payload_fraction=float(eta))
