"""Heliostationary E-sail: radial instability, P and PD voltage control, voltage limit and the
Lyapunov function of the Appendix (Bassetto, Mengali & Quarta 2019, Eqs. 16-26, 48-51), and the
``heliostationary`` subcommand."""

import argparse
import json
import math

import numpy as np
import pytest

from esail_opt.cli.attitude import register
from esail_opt.control.heliostationary import (
    RadialController,
    linear_radial_response,
    lyapunov_function,
    lyapunov_positivity_bound,
    lyapunov_saddle,
    mean_motion_rad_s,
    required_throttle_variation,
    simulate_radial,
)
from esail_opt.errors import PhysicalRangeError
from esail_opt.physics.thrust_law import sigma_design_kg_m_s
from esail_opt.units import AU_M, DAY_S, MU_SUN_M3_S2, YEAR_S

N_RATE = math.sqrt(MU_SUN_M3_S2 / AU_M**3)  # sqrt(mu / r^3) at 1 au, rad/s
NU0 = 0.01


def test_uncontrolled_error_grows_exponentially_at_sqrt_mu_over_r3():
    # Eq. (19): nu'' = (mu / r^3) nu, so nu = nu_0 cosh(n t) and log nu grows at n.
    hist = simulate_radial(RadialController(0.0, 0.0), 1e-6, 1.0 * YEAR_S)
    assert not hist.left_neighbourhood
    window = (hist.time_s * N_RATE > 3.0) & (hist.time_s * N_RATE < 6.0)  # cosh ~ exp/2 there
    rate = np.polyfit(hist.time_s[window], np.log(hist.nu[window]), 1)[0]
    assert rate == pytest.approx(N_RATE, rel=0.01)
    assert mean_motion_rad_s() == pytest.approx(N_RATE, rel=1e-14)
    # from a 1 % insertion error it leaves the neighbourhood (|nu| = 1) within a year
    assert simulate_radial(RadialController(0.0), NU0, 3 * YEAR_S).left_neighbourhood


@pytest.mark.parametrize("kp", [1.5, 2.0, 3.0])
def test_proportional_control_period_is_2_pi_over_omega_n(kp):
    # Eq. (23): omega_n = sqrt(mu (k_p - 1) / r^3); the nonlinear correction at nu_0 = 0.01 is O(nu_0^2).
    ctrl = RadialController(kp)
    hist = simulate_radial(ctrl, NU0, 4 * YEAR_S)
    exact = 2.0 * math.pi / (N_RATE * math.sqrt(kp - 1.0))
    assert ctrl.linear_period_s == pytest.approx(exact, rel=1e-14)
    assert hist.period_s == pytest.approx(exact, rel=1e-3)
    # "less (greater) than 1 year if k_p > 2 (1 < k_p < 2)"; k_p = 2: one (sidereal) year
    if kp == 2.0:
        assert hist.period_s == pytest.approx(YEAR_S, rel=1e-3)
    else:
        assert (hist.period_s < YEAR_S) == (kp > 2.0)
    # undamped: the error neither grows nor decays (the Lyapunov function is conserved)
    assert np.max(np.abs(hist.nu)) == pytest.approx(NU0, rel=0.02)


def test_proportional_control_voltage_variation_is_2_kp_nu0_eq21():
    ctrl = RadialController(2.0)
    hist = simulate_radial(ctrl, NU0, 2 * YEAR_S)
    # Eqs. (21), (23) with nu_dot_0 = 0: Delta V_max / V_bar = 2 k_p nu_0 (peak to peak)
    assert hist.throttle_range == pytest.approx(2.0 * 2.0 * NU0, rel=0.02)
    assert required_throttle_variation(ctrl, NU0)["throttle_range"] == pytest.approx(4.0 * NU0, rel=1e-12)
    # with an initial radial rate the amplitude is sqrt(nu_0^2 + (nu_dot_0 / omega_n)^2)
    rate = NU0 * ctrl.natural_frequency_rad_s
    assert required_throttle_variation(ctrl, NU0, rate)["throttle_range"] == pytest.approx(4.0 * math.sqrt(2) * NU0)


def test_linear_responses_are_eqs_23_and_26():
    t = np.linspace(0.0, 3.0 * YEAR_S, 50)
    nu_dot0 = 0.3 * NU0 * N_RATE
    p = RadialController(3.0)
    wn = p.natural_frequency_rad_s
    eq23 = NU0 * np.cos(wn * t) + nu_dot0 / wn * np.sin(wn * t)
    np.testing.assert_allclose(linear_radial_response(p, NU0, t, nu_dot0), eq23, atol=1e-12)
    pd = RadialController.with_damping(3.0, 1.0)
    assert pd.derivative_gain == pytest.approx(2.0 * math.sqrt(2.0))  # k_d = 2 sqrt(k_p - 1)
    eq26 = np.exp(-wn * t) * (NU0 + (nu_dot0 + wn * NU0) * t)
    np.testing.assert_allclose(linear_radial_response(pd, NU0, t, nu_dot0), eq26, atol=1e-12)


@pytest.mark.parametrize("kp", [1.5, 2.0, 3.0])
def test_critical_damping_follows_eq26_and_needs_kp_nu0_of_voltage(kp):
    ctrl = RadialController.with_damping(kp, 1.0)
    assert ctrl.damping_ratio == pytest.approx(1.0)
    hist = simulate_radial(ctrl, NU0, 3 * YEAR_S)
    wn = ctrl.natural_frequency_rad_s
    eq26 = np.exp(-wn * hist.time_s) * NU0 * (1.0 + wn * hist.time_s)
    # the nonlinear motion departs from Eq. (26) at O(nu_0^2)
    assert np.max(np.abs(hist.nu - eq26)) < 2.0 * NU0**2
    assert np.all(np.diff(hist.nu) <= 1e-15)  # no overshoot: monotonic decay
    # docs/readings.md: the largest voltage change is k_p nu_0 (printed: nu_0), at t = 0, never exceeded
    assert hist.max_throttle_deviation == pytest.approx(kp * NU0, rel=1e-9)
    # along Eq. (26), u - 1 = -nu_0 exp(-x) (k_p + (2 - k_p) x), x = omega_n t: for k_p > 2 the
    # voltage overshoots the nominal by (k_p - 2) exp(-(2 k_p - 2)/(k_p - 2)) nu_0
    overshoot = (kp - 2.0) * math.exp(-(2.0 * kp - 2.0) / (kp - 2.0)) if kp > 2.0 else 0.0
    assert hist.throttle_range == pytest.approx((kp + overshoot) * NU0, rel=1e-3)
    assert required_throttle_variation(ctrl, NU0)["max_throttle_deviation"] == pytest.approx(kp * NU0, rel=1e-9)
    assert abs(hist.final_error) < 1e-6


def test_voltage_limit_caps_the_voltage_and_follows_eq4():
    # sigma ~ max(0, V - V_w) (Eq. 4): the thrust factor u corresponds to V = V_w + u (V_bar - V_w).
    ctrl = RadialController(2.0, max_voltage_factor=1.01)
    hist = simulate_radial(ctrl, -NU0, 2 * YEAR_S)  # too close to the Sun: more thrust asked for
    assert hist.saturated.any()
    assert hist.voltage_v.max() <= 1.01 * ctrl.nominal_voltage_v * (1 + 1e-12)
    ratio = sigma_design_kg_m_s(hist.voltage_v) / sigma_design_kg_m_s(ctrl.nominal_voltage_v)
    np.testing.assert_allclose(ratio, hist.throttle, rtol=1e-12)
    # a limit that is never reached changes nothing
    free = simulate_radial(RadialController(2.0), NU0, 2 * YEAR_S)
    loose = simulate_radial(RadialController(2.0, max_voltage_factor=1.5), NU0, 2 * YEAR_S)
    assert not loose.saturated.any()
    np.testing.assert_allclose(loose.nu, free.nu, atol=1e-12)
    # the voltage can never go below zero (u >= 0): a large outward error saturates at V = 0
    far = simulate_radial(RadialController(3.0), 0.5, 0.5 * YEAR_S)
    assert far.throttle.min() == 0.0 and far.voltage_v.min() >= ctrl.wind_potential_v * (1 - 1e-12)


def test_lyapunov_function_eq51_is_a_first_integral_with_dv_dq1_equal_minus_g():
    kp = 2.0
    # Eq. (49): g(q1) = mu/r^3 ((1 - k_p) q1 - k_p q1^2) / (1 + q1)^2 and V = -int g dq1 + q2^2/2 (Eq. 50)
    q1 = np.linspace(-0.9, 2.0, 300)
    g = N_RATE**2 * ((1 - kp) * q1 - kp * q1**2) / (1 + q1) ** 2
    dq = 1e-6
    dv = (lyapunov_function(q1 + dq, 0.0, kp) - lyapunov_function(q1 - dq, 0.0, kp)) / (2 * dq)
    np.testing.assert_allclose(dv, -g, rtol=1e-6, atol=1e-9 * N_RATE**2)
    hist = simulate_radial(RadialController(kp), 0.3, 3 * YEAR_S)  # well into the nonlinear range
    v = lyapunov_function(hist.nu, hist.nu_rate_per_s, kp)
    assert np.ptp(v) < 1e-8 * v[0]


@pytest.mark.parametrize("kp", [1.5, 2.0, 4.0])
def test_lyapunov_function_is_positive_only_above_a_negative_bound(kp):
    # docs/readings.md: V > 0 near the origin only, for q1 above a negative bound (the stability is local).
    q_b = lyapunov_positivity_bound(kp)
    q_star = lyapunov_saddle(kp)
    assert -1.0 < q_b < q_star < 0.0
    assert q_star == pytest.approx(-(kp - 1.0) / kp)
    assert lyapunov_function(q_b, 0.0, kp) == pytest.approx(0.0, abs=1e-12 * N_RATE**2)
    above = np.concatenate([np.linspace(q_b, 0.0, 400)[1:-1], np.linspace(0.0, 5.0, 400)[1:]])
    assert np.all(lyapunov_function(above, 0.0, kp) > 0.0)
    below = np.linspace(-1.0 + 1e-9, q_b, 200)[:-1]
    assert np.all(lyapunov_function(below, 0.0, kp) < 0.0)
    # an orbit started at rest beyond the saddle q1* falls toward the Sun; one started between the
    # saddle and the origin stays on the near side of the saddle
    assert simulate_radial(RadialController(kp), q_star - 0.02, 5 * YEAR_S).left_neighbourhood
    inside = simulate_radial(RadialController(kp), 0.5 * q_star, 3 * YEAR_S)
    assert not inside.left_neighbourhood and inside.nu.min() > q_star


def test_controller_parameters_out_of_range_name_the_parameter():
    with pytest.raises(PhysicalRangeError, match="proportional_gain"):
        RadialController.with_damping(0.5, 1.0)  # zeta needs k_p > 1 (Eq. 25)
    with pytest.raises(PhysicalRangeError, match="max_voltage_factor"):
        RadialController(2.0, max_voltage_factor=0.01)  # below V_w / V_bar
    with pytest.raises(PhysicalRangeError, match="nu0"):
        simulate_radial(RadialController(2.0), -0.95, YEAR_S)


# --- CLI -------------------------------------------------------------------------------------------------


def _run(argv):
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_heliostationary_p_and_pd(tmp_path, capsys):
    assert _run(["heliostationary", "--json", "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    year_days = 2.0 * math.pi / N_RATE / DAY_S
    assert out["simulated_period_days"] == pytest.approx(year_days, rel=1e-3)
    assert out["throttle_range"] == pytest.approx(4.0 * NU0, rel=0.02)  # 2 k_p nu_0
    assert (tmp_path / "heliostationary.png").stat().st_size > 10_000
    assert _run(["heliostationary", "--json", "--zeta", "1", "--years", "4"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_throttle_deviation"] == pytest.approx(2.0 * NU0, rel=1e-9)  # k_p nu_0
    assert out["simulated_period_days"] is None  # critically damped: no oscillation
    assert abs(out["final_error"]) < 1e-6


def test_cli_heliostationary_text_and_bad_options(capsys):
    assert _run(["heliostationary", "--kp", "0", "--years", "1"]) == 0
    assert "left the neighbourhood" in capsys.readouterr().out
    with pytest.raises(PhysicalRangeError, match=r"--kp \(with --zeta\) = 0.5 is outside"):
        _run(["heliostationary", "--kp", "0.5", "--zeta", "1"])
    with pytest.raises(PhysicalRangeError, match=r"--vmax-factor = 0.01"):
        _run(["heliostationary", "--vmax-factor", "0.01"])
    with pytest.raises(PhysicalRangeError, match=r"--insertion-error = 0.9"):
        _run(["heliostationary", "--insertion-error", "0.9"])
