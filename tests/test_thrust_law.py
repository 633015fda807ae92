"""Plasma thrust law and mass model: Toivanen & Janhunen (2009) Eqs. (1)-(7), Bassetto et al. Eq. (4)."""

import numpy as np
import pytest

from esail_opt.errors import PhysicalRangeError
from esail_opt.physics import thrust_law as tl
from esail_opt.physics.solar_wind import SolarWind, physical_acceleration_factor, power_law_factor
from esail_opt.units import AU_M

CM3 = 1.0e6


def test_thrust_per_length_at_1au_is_5e8_n_per_m():
    # T&J (2009) Sec. 1: ~5e-8 N/m at 10 kV, 400 km/s, 7.3 cm^-3, 12 eV with the two-line radius.
    # docs/readings.md: T_e in joules in both places gives about 5.2e-8 N/m.
    r_eff = tl.effective_radius_m(10e-6, 0.025, "two_line")
    f = tl.thrust_per_length_n_m(10e3, 7.3 * CM3, 400e3, 12.0, r_eff)
    assert f == pytest.approx(5.2e-8, rel=0.02)


def test_mengali_wire_radius_design_gives_half_mm_s2():
    # docs/readings.md: with r_w as effective radius, eta = 0.72, 10 kV, Mengali's wind: a0 close to 0.5 mm/s^2.
    design = tl.SailDesign(
        max_voltage_v=10e3, payload_fraction=0.72, reference_density_m3=7.3 * CM3, effective_radius="wire"
    )
    assert design.acceleration_m_s2(7.3 * CM3, 400e3, 12.0) == pytest.approx(0.5e-3, rel=0.01)


def test_payload_fraction_for_design_case_10kv_is_0_82():
    # T&J (2009) Sec. 4: eta = 0.82 at 10 kV gives 0.5 mm/s^2 in the design wind (n0 = 3.4 cm^-3, 421 km/s, 12.15 eV).
    design = tl.SailDesign(max_voltage_v=10e3).with_payload_for(0.5e-3, 3.4 * CM3, 421e3, 12.15)
    assert design.payload_fraction == pytest.approx(0.82, abs=0.005)
    assert design.acceleration_m_s2(3.4 * CM3, 421e3, 12.15) == pytest.approx(0.5e-3, rel=1e-12)


@pytest.mark.parametrize("voltage_kv, printed_eta", [(20, 0.80), (30, 0.76), (40, 0.70)])
def test_printed_payload_fractions_give_3_to_6_percent_more(voltage_kv, printed_eta):
    # docs/readings.md: the printed eta for 20-40 kV give 3-6 % more than 0.5 mm/s^2.
    design = tl.SailDesign(max_voltage_v=voltage_kv * 1e3, payload_fraction=printed_eta)
    excess = design.acceleration_m_s2(3.4 * CM3, 421e3, 12.15) / 0.5e-3 - 1.0
    assert 0.02 < excess < 0.07


def test_power_limited_voltage_follows_eq7():
    v0, n0 = 40e3, 3.4 * CM3
    assert tl.power_limited_voltage_v(v0, n0, 2.0 * CM3) == v0
    assert tl.power_limited_voltage_v(v0, n0, 8 * n0) == pytest.approx(v0 / 4.0, rel=1e-12)


def test_power_limited_voltage_keeps_ohmic_power_at_design_value():
    # Eq. (7) is Eq. (6) solved for V: the power sigma_I V at (n, V) equals that at (n0, V0).
    v0, n0, n = 30e3, 3.4 * CM3, 11.0 * CM3
    v = tl.power_limited_voltage_v(v0, n0, n)
    p = tl.oml_current_per_length_a_m(v, n, 10e-6) * v
    p0 = tl.oml_current_per_length_a_m(v0, n0, 10e-6) * v0
    assert p == pytest.approx(p0, rel=1e-12)


def test_tether_mass_per_length_four_line():
    # Eq. (4): 4.3 pi 4000 kg/m^3 (10 um)^2 = 5.40 g/km
    assert tl.tether_mass_per_length_kg_m(10e-6, 4000.0) == pytest.approx(5.403e-6, rel=1e-3)


def test_sigma_earth_at_20kv():
    # Bassetto et al. Eq. (4): 9.3e-13 kg/m/s at 20 kV, V_w = 1 kV, n = 5e6 m^-3.
    assert tl.sigma_design_kg_m_s(20e3) == pytest.approx(9.3e-13, rel=0.01)


def test_self_reefing_high_voltage_gains_with_speed():
    # T&J (2009) Fig. 4b: above the mean speed the 10 kV sail loses thrust, the 40 kV one gains.
    def accel(v0, speed):
        d = tl.SailDesign(max_voltage_v=v0).with_payload_for(0.5e-3, 3.4 * CM3, 421e3, 12.15)
        return d.acceleration_m_s2(3.4 * CM3, speed, 12.15)

    assert accel(10e3, 700e3) < accel(10e3, 500e3)
    assert accel(40e3, 700e3) > accel(40e3, 500e3)


def test_physical_radial_decay_exponent_between_1_22_and_1_25():
    # docs/readings.md: Eq. (3) with n ~ r^-2, constant v, T_e ~ r^(-1/3) decays as r^-(1.22..1.25), not 7/6.
    design = tl.SailDesign(max_voltage_v=20e3)
    for r_au in (0.7, 1.5, 5.0):
        f = physical_acceleration_factor(r_au * AU_M, design, SolarWind())
        exponent = -np.log(f) / np.log(r_au)
        assert 1.21 < exponent < 1.25
    assert power_law_factor(1.5 * AU_M, 7.0 / 6.0) == pytest.approx(1.5 ** (-7.0 / 6.0))


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: tl.thrust_per_length_n_m(10e3, -1.0, 400e3, 12.0, 5e-4), "density_m3"),
        (lambda: tl.thrust_per_length_n_m(0.0, 7e6, 400e3, 12.0, 5e-4), "voltage_v"),
        (lambda: tl.sigma_design_kg_m_s(500.0), "voltage_v - wind_potential_v"),
        (lambda: tl.SailDesign(payload_fraction=1.2), "payload_fraction"),
        (lambda: tl.SailDesign(max_voltage_v=10e3).with_payload_for(5e-3, 3.4e6, 421e3, 12.15), "payload_fraction"),
    ],
)
def test_out_of_range_inputs_name_the_parameter(call, name):
    with pytest.raises(PhysicalRangeError, match=name.replace("(", r"\(")):
        call()


def test_range_error_is_a_value_error_with_value_and_range():
    with pytest.raises(ValueError, match=r"density_m3 = -1 m\^-3 is outside its physical range \(0, inf\)"):
        tl.debye_length_m(1.0, 12.0) and tl.thrust_per_length_n_m(10e3, -1.0, 4e5, 12.0, 5e-4)
