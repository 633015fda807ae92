"""Thrust-vector laws: cone model, flat and shaped sails (Bassetto et al.), coned sail (T&J 2017)."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from esail_opt.errors import PhysicalRangeError
from esail_opt.physics import coned_sail as cs
from esail_opt.physics.attitude_frames import normal_from_pitch_clock, pitch_clock_from_normal
from esail_opt.physics.shaped_sail import flat_sail_thrust, flat_sail_thrust_magnitude, shaped_sail_torque
from esail_opt.physics.vectoring import ConedSail, ConeModel, FlatSail, ShapedSail
from esail_opt.units import AU_M


def _cone_angle_deg(acc):
    return math.degrees(math.atan2(math.hypot(acc[1], acc[2]), acc[0]))


def test_flat_sail_largest_cone_angle_19_47_deg_at_54_74_deg():
    # docs/readings.md / T&J 2017 Eq. (44): max thrust angle 19.47 deg at a pitch of 54.74 deg.
    law = FlatSail(1e-3)
    res = minimize_scalar(
        lambda p: -_cone_angle_deg(law.acceleration_rtn(normal_from_pitch_clock(p, 0.3), 1.0, AU_M)),
        bounds=(0.1, 1.5),
        method="bounded",
        options={"xatol": 1e-9},
    )
    assert math.degrees(res.x) == pytest.approx(54.7356, abs=1e-3)
    assert -res.fun == pytest.approx(19.4712, abs=1e-3)


def test_flat_sail_transverse_thrust_quarter_at_45_deg():
    acc = FlatSail(1e-3).acceleration_rtn(normal_from_pitch_clock(math.radians(45.0), 0.0), 1.0, AU_M)
    assert acc[1] == pytest.approx(0.25e-3, rel=1e-12)
    pitches = np.radians(np.linspace(1, 89, 881))
    transverse = FlatSail(1e-3).acceleration_rtn(normal_from_pitch_clock(pitches, 0.0), 1.0, AU_M)[1]
    assert math.degrees(pitches[np.argmax(transverse)]) == pytest.approx(45.0, abs=0.1)
    assert transverse.max() == pytest.approx(0.25e-3, rel=1e-6)


def test_flat_sail_magnitude_eq8_and_planar_thrust_angle_eq44():
    r_hat = np.array([1.0, 0.0, 0.0])
    for pitch in np.radians([0.0, 20.0, 45.0, 70.0]):
        n = normal_from_pitch_clock(pitch, 1.1)
        f = flat_sail_thrust(2.0, r_hat, n)
        assert np.linalg.norm(f) == pytest.approx(flat_sail_thrust_magnitude(2.0, math.cos(pitch)), rel=1e-12)
        assert math.radians(_cone_angle_deg(f)) == pytest.approx(float(cs.planar_thrust_angle_rad(pitch)), abs=1e-12)


def test_shaped_sail_reduces_to_flat_and_torque_vanishes_sun_facing():
    n = normal_from_pitch_clock(0.4, 2.0)
    a_flat = FlatSail(1e-3).acceleration_rtn(n, 0.7, 1.3 * AU_M)
    a_shaped = ShapedSail(1e-3, p_coefficient=1.0).acceleration_rtn(n, 0.7, 1.3 * AU_M)
    np.testing.assert_allclose(a_shaped, a_flat, rtol=1e-14)
    r_hat = np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(shaped_sail_torque(1.0, 2000.0, 0.005, r_hat, r_hat), 0.0, atol=1e-18)
    torque = shaped_sail_torque(1.0, 2000.0, 0.005, r_hat, n)
    assert np.dot(torque, n) == pytest.approx(0.0, abs=1e-15)  # k x r is perpendicular to the spin axis


def test_cone_model_magnitude_scales_as_r_to_minus_7_6():
    law = ConeModel(0.5e-3)
    d = np.array([math.cos(0.2), math.sin(0.2), 0.0])
    assert np.linalg.norm(law.acceleration_rtn(d, 1.0, 1.524 * AU_M)) == pytest.approx(
        0.5e-3 * 1.524 ** (-7 / 6), rel=1e-12
    )


def test_pitch_clock_round_trip():
    n = normal_from_pitch_clock(0.7, -2.1)
    p, c = pitch_clock_from_normal(n)
    assert (p, c) == pytest.approx((0.7, -2.1), abs=1e-14)


# --- Toivanen & Janhunen (2017), Secs. 3-4 -----------------------------------------------------------


@pytest.mark.parametrize("alpha_deg", [10.0, 45.0, 70.0])
@pytest.mark.parametrize("u_s", [-0.05, -0.15])
def test_torque_free_modulation_leaves_zero_torque_by_azimuth_quadrature(alpha_deg, u_s):
    alpha = math.radians(alpha_deg)
    a = cs.torque_free_amplitude(alpha, u_s)
    v_x, v_z = cs.wind_in_sail_frame(alpha)
    phi = np.linspace(0.0, 2 * math.pi, 4001)
    tau = cs.angular_torque_density(phi, cs.modulation(phi, a), v_x, v_z, u_s)
    total = np.trapezoid(tau, phi, axis=1)
    untrimmed = np.trapezoid(cs.angular_torque_density(phi, 1.0, v_x, v_z, u_s), phi, axis=1)
    assert abs(untrimmed[1]) > 1e-3  # there is a torque to cancel
    np.testing.assert_allclose(total, 0.0, atol=1e-12)
    g = cs.modulation(phi, a)
    assert g.min() >= 0.0 and g.max() <= 1.0 + 1e-15  # docs/readings.md: g in [0, 1] with signed u_s


def test_first_order_amplitude_matches_eq39_for_small_coning():
    alpha = math.radians(45.0)
    for u_s in (-1e-2, -1e-3):
        exact = cs.torque_free_amplitude(alpha, u_s)
        first = cs.torque_free_amplitude_first_order(alpha, u_s)
        assert abs(exact - first) / exact < 3 * abs(u_s) ** 2  # the error is O(u_s^2) relative


def test_second_order_amplitude_term_of_table1():
    # Table 1: a = -u_s tan(a) (1 + u_s tan(a) + (tan^2 a + 1/6) u_s^2 + ...), i.e. 0.026 at 45 deg and
    # |u_s| = 0.15. The Taylor coefficient of the exact root of Eq. (38) is read off at small u_s.
    alpha = math.radians(45.0)
    u_s = -1e-3
    a = cs.torque_free_amplitude(alpha, u_s)
    coefficient = (a / (-u_s) - 1.0 - u_s) / u_s**2  # tan(alpha) = 1
    assert coefficient == pytest.approx(1.0 + 1.0 / 6.0, rel=1e-2)
    assert coefficient * 0.15**2 == pytest.approx(0.026, abs=5e-4)


def test_numerical_sail_load_agrees_with_second_order_closed_forms():
    # Exact quadrature of Eqs. (32), (35) vs the integrated second-order densities: O(u_s^3) apart.
    alpha, u_s = math.radians(45.0), -0.05
    a = cs.torque_free_amplitude(alpha, u_s)
    load = cs.integrated_sail_load(alpha, u_s, a)
    x, z = cs.coned_thrust_coefficients(math.cos(alpha), math.sin(alpha), u_s)
    assert load.thrust[0] == pytest.approx(x * math.sin(alpha), abs=5e-4)
    assert load.thrust[2] == pytest.approx(z, abs=5e-4)
    assert cs.torque_free_amplitude_numerical(alpha, u_s) == pytest.approx(a, rel=2e-3)
    np.testing.assert_allclose(
        cs.integrated_sail_load(alpha, u_s, cs.torque_free_amplitude_numerical(alpha, u_s)).torque, 0.0, atol=1e-14
    )


def test_table1_fx_second_order_sign_follows_integration_not_print():
    # docs/readings.md: integrating Eq. (33) with Eq. (37) gives the F_x second-order term +0.019
    # (printed -0.019) at 45 deg, |u_s| = 0.15. F_x / (1/2 N xi L v sin a (1 + u_s tan a)) - 1.
    alpha, u_s = math.radians(45.0), -0.15
    x, _ = cs.coned_thrust_coefficients(math.cos(alpha), math.sin(alpha), u_s)
    second = (-x) / (0.5 * (1.0 - 0.15)) - 1.0
    assert second == pytest.approx(0.019, abs=3e-3)


def test_planar_coned_limit_thrust_angle_18_43_deg_at_45():
    assert math.degrees(cs.thrust_angle_rad(math.radians(45.0), 0.0)) == pytest.approx(18.435, abs=1e-3)
    radial, transverse = cs.radial_transverse_thrust(math.radians(45.0), 0.0)
    assert (radial, transverse) == pytest.approx((0.75, 0.25), abs=1e-12)


def test_coned_thrust_angle_depends_weakly_on_coning():
    # T&J 2017 below Eq. (44): the thrust angle is essentially that of the planar sail.
    alpha = math.radians(45.0)
    assert math.degrees(cs.thrust_angle_rad(alpha, -0.15)) == pytest.approx(18.43, abs=0.5)
    radial, transverse = cs.radial_transverse_thrust(alpha, -0.15)
    r1, t1 = cs.radial_transverse_thrust_first_order(alpha, -0.15)
    assert transverse == pytest.approx(t1, rel=0.02)
    assert radial == pytest.approx(r1, rel=0.02)


def test_coned_sail_law_reduces_to_flat_sail_without_coning():
    for pitch in (0.0, 0.3, 0.9):
        n = normal_from_pitch_clock(pitch, 0.5)
        np.testing.assert_allclose(
            ConedSail(1e-3, force_ratio_k=0.0).acceleration_rtn(n, 0.8, 1.2 * AU_M),
            FlatSail(1e-3).acceleration_rtn(n, 0.8, 1.2 * AU_M),
            rtol=1e-6,
            atol=1e-14,
        )


def test_coned_sail_law_costs_thrust_and_matches_component_functions():
    alpha = math.radians(40.0)
    n = normal_from_pitch_clock(alpha, 0.0)
    k = 0.2
    acc = ConedSail(1e-3, force_ratio_k=k).acceleration_rtn(n, 1.0, AU_M)
    radial, transverse = cs.radial_transverse_thrust(alpha, -k * math.cos(alpha))
    assert acc[0] == pytest.approx(1e-3 * radial, rel=1e-9)
    assert acc[1] == pytest.approx(1e-3 * transverse, rel=1e-9)
    assert np.linalg.norm(acc) < np.linalg.norm(FlatSail(1e-3).acceleration_rtn(n, 1.0, AU_M))


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: ConeModel(-1e-3), "characteristic_acceleration_m_s2"),
        (lambda: FlatSail(1e-3).acceleration_rtn(np.array([1.0, 0, 0]), 1.5, AU_M), "throttle"),
        (lambda: FlatSail(1e-3).acceleration_rtn(np.array([1.0, 0, 0]), 1.0, -AU_M), "r_m"),
        (lambda: ShapedSail(1e-3, p_coefficient=1.3), "p_coefficient"),
    ],
)
def test_vectoring_range_errors(call, name):
    with pytest.raises(PhysicalRangeError, match=name):
        call()
