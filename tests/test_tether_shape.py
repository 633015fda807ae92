"""Tests of esail_opt.physics.tether_shape against T&J 2017 Sec. 2, Bassetto et al. (2019) and the
values re-derived as docs/readings.md lists them."""

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from esail_opt.errors import EsailError, PhysicalRangeError
from esail_opt.physics.log_shape import (
    log_shape,
    log_shape_reference_length,
    shape_coefficients,
    spin_rate_window,
    tip_distance_for_length,
)
from esail_opt.physics.tether_shape import analytic_tether_shape, force_ratio, sail_coning_tangent, solve_tether_shape
from esail_opt.units import GRAM_FORCE_N, RPH_RAD_S

# T&J 2017 Sec. 2.2: L = 20 km, xi v = 0.5 mN/km, alpha = 45 deg, mu = 10 g/km, m_ru = 1 kg.
L_TJ = 20e3
XI_V = 0.5e-3 / 1e3
ALPHA = math.radians(45.0)
MU = 10e-3 / 1e3
M_RU = 1.0


def omega_for_period(minutes: float) -> float:
    return 2.0 * math.pi / (minutes * 60.0)


W125 = omega_for_period(125.0)
W70 = omega_for_period(70.0)

# Bassetto et al. (2019): 20 kV sail (Eq. 4, docs/readings.md), aluminium tether.
SIGMA = 9.3e-13
U_SW = 400e3
RHO_LIN = 1e-5
TAU_MAX = 0.1275
L_B = 2e3

_cache: dict = {}


def numeric(minutes: float, sign: int, m_ru: float = M_RU, n_points: int = 2001):
    key = (minutes, sign, m_ru, n_points)
    if key not in _cache:
        _cache[key] = solve_tether_shape(
            L_TJ, XI_V, sign * ALPHA, MU, m_ru, omega_for_period(minutes), n_points=n_points
        )
    return _cache[key]


def analytic(minutes: float, sign: int):
    return analytic_tether_shape(L_TJ, XI_V, sign * ALPHA, MU, M_RU, omega_for_period(minutes))


# ---------------------------------------------------------------------------------------------
# T&J 2017, numerical solution
# ---------------------------------------------------------------------------------------------


def test_root_tension_125_min_is_1p5_gram_force():
    # Fig. 3: "low tether tension of 1.5 grams" = root tension (docs/readings.md: shooting ~1.53 gf).
    t_plus = numeric(125.0, +1).root_tension_n / GRAM_FORCE_N
    t_minus = numeric(125.0, -1).root_tension_n / GRAM_FORCE_N
    assert max(t_plus, t_minus) == pytest.approx(1.53, rel=0.02)
    for t in (t_plus, t_minus):  # the printed "1.5" to its two significant figures
        assert 1.45 <= t < 1.55


@pytest.mark.parametrize("sign", [+1, -1])
def test_root_tension_70_min_is_5_gram_force(sign):
    # Fig. 4: "maximum tether tension of 5 grams" (docs/readings.md: shooting ~5.00 gf).
    assert numeric(70.0, sign).root_tension_n / GRAM_FORCE_N == pytest.approx(5.00, rel=0.02)


@pytest.mark.parametrize("minutes, sign", [(125.0, +1), (125.0, -1), (70.0, +1)])
def test_tension_grows_toward_root_by_centrifugal_force_only(minutes, sign):
    # The sail force is perpendicular to the tether (Eq. 7), so d|T|/dl = mu omega^2 rho cos(gamma)
    # and the tension is largest at the root.
    s = numeric(minutes, sign)
    omega = omega_for_period(minutes)
    assert np.argmax(s.tension_n) == 0 and s.root_tension_n == s.tension_n[0]
    assert np.all(np.diff(s.tension_n) < 0.0)
    dt_dl = -np.gradient(s.tension_n, s.arc_length_m)
    expected = MU * omega**2 * s.rho_m / np.sqrt(1.0 + s.tangent**2)
    assert np.max(np.abs(dt_dl - expected)[1:-1]) < 1e-4 * np.max(expected)


@pytest.mark.parametrize(
    "minutes, sign, m_ru", [(125.0, +1, M_RU), (125.0, -1, M_RU), (70.0, -1, M_RU), (70.0, +1, 0.0)]
)
def test_shooting_solution_satisfies_equation_of_shape(minutes, sign, m_ru):
    # Recompute the force integrals of Eq. (13) (Eqs. 6, 11, 12) from the returned shape by an
    # independent trapezoid rule in rho, from each point to the tip, and compare u (Eq. 4).
    s = numeric(minutes, sign, m_ru)
    omega2 = omega_for_period(minutes) ** 2
    rho, u = s.rho_m, s.tangent
    c_a, s_a = math.cos(sign * ALPHA), math.sin(sign * ALPHA)
    root_w = np.sqrt(1.0 + u * u)

    def to_tip(h):
        return cumulative_trapezoid(h[::-1], rho[::-1], initial=0.0)[::-1] * -1.0

    g = MU * omega2 * to_tip(rho * root_w) + m_ru * omega2 * s.rho_tip_m  # Eq. (6)
    f_rho = -XI_V * to_tip((c_a - s_a * u) * u / root_w)  # Eq. (11)
    f_z = XI_V * to_tip((c_a - s_a * u) / root_w)  # Eq. (12)
    n = -1 if m_ru == 0.0 else None  # skip the 0/0 at a massless tip
    u_eq13 = f_z[:n] / (g + f_rho)[:n]
    assert np.max(np.abs(u_eq13 - u[:n])) < 1e-3 * np.max(np.abs(u))
    assert np.hypot(g + f_rho, f_z)[0] == pytest.approx(s.root_tension_n, rel=1e-3)


@pytest.mark.parametrize("minutes, sign", [(125.0, +1), (125.0, -1), (70.0, -1)])
def test_shooting_length_and_root_position(minutes, sign):
    s = numeric(minutes, sign)
    # Eq. (14): the arc length is L, measured here as the polygon through the returned points.
    assert np.sum(np.hypot(np.diff(s.rho_m), np.diff(s.z_m))) == pytest.approx(L_TJ, rel=1e-6)
    assert s.arc_length_m[0] == 0.0 and s.arc_length_m[-1] == pytest.approx(L_TJ, rel=1e-12)
    # The root lands on the spin axis; the tip at rho_L (< L because of the coning).
    assert abs(s.rho_m[0]) < 1e-9 * L_TJ
    assert s.rho_m[-1] == s.rho_tip_m < L_TJ
    assert np.all(np.diff(s.rho_m) > 0.0)
    # The tether bends downwind (+z, Eq. 9) and is flat at a massive tip (u = 0, Eq. 3).
    assert s.root_tangent > 0.0 and s.z_m[-1] > 0.0
    assert abs(s.tangent[-1]) < 1e-12


def test_tether_cones_downwind_for_zero_sail_angle():
    s = solve_tether_shape(L_TJ, XI_V, 0.0, MU, M_RU, W70)
    assert s.tangent[0] > 0.0 and np.all(s.z_m[1:] > 0.0)


def test_phi_zero_tether_cones_more_than_phi_pi():
    # Fig. 4: the tether at phi = 0 sees -alpha (wind with an inward radial component) and cones
    # more than the one at phi = pi (+alpha), as Eq. (21) predicts.
    for minutes in (70.0, 125.0):
        assert numeric(minutes, -1).root_tangent > numeric(minutes, +1).root_tangent
        assert analytic(minutes, -1).root_tangent > analytic(minutes, +1).root_tangent


def test_flat_limit_without_sail_force():
    for m_ru in (M_RU, 0.0):
        s = solve_tether_shape(L_TJ, 0.0, ALPHA, MU, m_ru, W70)
        assert np.all(s.tangent == 0.0) and np.all(s.z_m == 0.0)
        assert s.rho_tip_m == pytest.approx(L_TJ, rel=1e-12)
        expected = MU * W70**2 * L_TJ**2 / 2.0 + m_ru * W70**2 * L_TJ  # Eq. (6) at rho = 0
        assert s.root_tension_n == pytest.approx(expected, rel=1e-9)


def test_too_slow_spin_raises_physical_range_error():
    # 4 h period at -alpha: the wind's inward radial push beats the centrifugal force.
    with pytest.raises(PhysicalRangeError, match="spin_rate_rad_s") as info:
        solve_tether_shape(L_TJ, XI_V, -ALPHA, MU, M_RU, omega_for_period(240.0))
    assert isinstance(info.value, EsailError)


# ---------------------------------------------------------------------------------------------
# T&J 2017, analytical approximation
# ---------------------------------------------------------------------------------------------


def test_force_ratio_eq22():
    k = force_ratio(L_TJ, XI_V, MU, M_RU, W70)
    assert k == pytest.approx(2 * XI_V / ((MU * L_TJ + 2 * M_RU) * W70**2), rel=1e-14)
    assert k == pytest.approx(0.2031, abs=1e-4)


@pytest.mark.parametrize("sign", [+1, -1])
def test_analytic_root_tangent_within_1_percent_at_70_min(sign):
    # docs/readings.md: at 70 min the approximation of Eqs. (21)-(22) is within 1 % of the shooting.
    num, ana = numeric(70.0, sign), analytic(70.0, sign)
    assert ana.root_tangent == pytest.approx(num.root_tangent, rel=0.01)
    assert ana.rho_tip_m == pytest.approx(num.rho_tip_m, rel=1e-3)  # Eq. (19)
    assert ana.root_tension_n == pytest.approx(num.root_tension_n, rel=2e-3)


def test_analytic_root_tangent_fails_for_strong_coning_at_125_min():
    # docs/readings.md: k = 0.65 is not weak coning; Eq. (21) is ~12 % off at -alpha, a few % at +alpha.
    err_minus = 1.0 - analytic(125.0, -1).root_tangent / numeric(125.0, -1).root_tangent
    err_plus = 1.0 - analytic(125.0, +1).root_tangent / numeric(125.0, +1).root_tangent
    assert err_minus > 0.01
    assert 0.10 < err_minus < 0.14
    assert 0.01 < err_plus < 0.05


def test_analytic_shape_eqs_17_to_19():
    a = analytic(70.0, +1)
    u0, rho_l = a.root_tangent, a.rho_tip_m
    k = force_ratio(L_TJ, XI_V, MU, M_RU, W70)
    assert u0 == pytest.approx(2 * k * math.cos(ALPHA) / (2 + k * math.sin(ALPHA)), rel=1e-14)
    assert rho_l == pytest.approx(L_TJ * (1 - u0**2 / 6), rel=1e-14)
    assert a.tangent[0] == u0 and a.tangent[-1] == 0.0
    dz_drho = np.gradient(a.z_m, a.rho_m, edge_order=2)
    assert np.allclose(dz_drho, a.tangent, atol=1e-6 * u0)  # u = dz/drho (Eq. 3)
    assert a.arc_length_m[-1] == pytest.approx(L_TJ, rel=u0**4)  # Eq. (19) is O(u0^2)-exact


def test_sail_coning_tangent_eqs_23_24():
    k = force_ratio(L_TJ, XI_V, MU, M_RU, W70)
    mean_eq21 = 0.5 * (analytic(70.0, +1).root_tangent + analytic(70.0, -1).root_tangent)
    assert sail_coning_tangent(k, ALPHA, "average") == pytest.approx(mean_eq21, rel=1e-12)
    assert sail_coning_tangent(k, ALPHA, "effective") == pytest.approx(k * math.cos(ALPHA))
    # "essentially equal" for k << 1: they differ at O(k^2).
    ratio = sail_coning_tangent(k, ALPHA, "average") / sail_coning_tangent(k, ALPHA, "effective")
    assert 0.0 < ratio - 1.0 < k**2
    # and the average of the shooting tangents at +-alpha agrees within 1 % at 70 min
    mean_num = 0.5 * (numeric(70.0, +1).root_tangent + numeric(70.0, -1).root_tangent)
    assert sail_coning_tangent(k, ALPHA) == pytest.approx(mean_num, rel=0.01)


# ---------------------------------------------------------------------------------------------
# Bassetto, Mengali & Quarta (2019), logarithmic shape
# ---------------------------------------------------------------------------------------------


def test_spin_rate_window_for_2_km():
    # Printed [5.63, 45.74] rph with x_t the tip distance of the log shape (docs/readings.md).
    w_min, w_max = spin_rate_window(L_B, SIGMA, U_SW, RHO_LIN, TAU_MAX)
    assert w_min / RPH_RAD_S == pytest.approx(5.63, abs=0.02)
    assert w_max / RPH_RAD_S == pytest.approx(45.74, abs=0.02)
    # At omega_min Eqs. (9) and (11) give b / x_t = 0.4 exactly (paper, below Eq. 12).
    b = log_shape_reference_length(SIGMA, U_SW, RHO_LIN, w_min)
    assert b / tip_distance_for_length(L_B, SIGMA, U_SW, RHO_LIN, w_min) == pytest.approx(0.4, rel=1e-9)


def test_spin_rate_window_with_x_t_equal_to_length_moves_omega_min_2_percent():
    w_min, w_max = spin_rate_window(L_B, SIGMA, U_SW, RHO_LIN, TAU_MAX)
    f_min, f_max = spin_rate_window(L_B, SIGMA, U_SW, RHO_LIN, TAU_MAX, tip_from_shape=False)
    assert f_min == pytest.approx(math.sqrt(5 * SIGMA * U_SW / (RHO_LIN * L_B)), rel=1e-14)
    assert 0.015 < 1.0 - f_min / w_min < 0.025
    assert f_max == pytest.approx(w_max, rel=1e-4)  # b << x_t at the fast end


def test_shape_coefficients_at_40_rph():
    w = 40.0 * RPH_RAD_S
    b = log_shape_reference_length(SIGMA, U_SW, RHO_LIN, w)
    x_t = tip_distance_for_length(L_B, SIGMA, U_SW, RHO_LIN, w)
    length, p, m = shape_coefficients(x_t, b)
    assert length == pytest.approx(L_B, rel=1e-9)  # quadrature of Eq. (1) vs the root finder
    assert p == pytest.approx(1.0, abs=1e-3)
    assert m == pytest.approx(0.0053, rel=0.03)  # docs/readings.md; the printed 0.0026 does not follow from Eq. (6)
    assert m > 0.004
    assert m == pytest.approx(b * math.log(2.0) / x_t, rel=0.02)  # Eq. (14)


def test_log_shape_eq10_and_flat_limit():
    x_t, b = 1500.0, 40.0
    x = np.linspace(0.0, x_t, 5)
    f, fp = log_shape(x_t, b, x)
    assert f[0] == 0.0 and f[-1] == pytest.approx(b * math.log(2.0), rel=1e-14)
    xi, h = x[1:-1], 1e-3
    central = (log_shape(x_t, b, xi + h)[0] - log_shape(x_t, b, xi - h)[0]) / (2 * h)
    assert np.allclose(fp[1:-1], central, rtol=1e-7)  # f' = df/dx (Eq. 13)
    assert fp[0] == b / x_t and fp[-1] == b / (2 * x_t)
    # Flat shape: L = x_t, P = 1, M = 0 (text after Eq. 6).
    assert shape_coefficients(x_t, 0.0) == pytest.approx((x_t, 1.0, 0.0), abs=1e-9)


# ---------------------------------------------------------------------------------------------
# Input checks
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("func", [solve_tether_shape, analytic_tether_shape])
def test_range_checks_name_the_parameter(func):
    with pytest.raises(ValueError, match="spin_rate_rad_s = 0"):
        func(L_TJ, XI_V, ALPHA, MU, M_RU, 0.0)
    with pytest.raises(ValueError, match="length_m = -1"):
        func(-1.0, XI_V, ALPHA, MU, M_RU, W70)
    with pytest.raises(ValueError, match="sail_angle_rad"):
        func(L_TJ, XI_V, math.pi / 2, MU, M_RU, W70)
    with pytest.raises(ValueError, match="remote_unit_mass_kg"):
        func(L_TJ, XI_V, ALPHA, MU, -1.0, W70)
    with pytest.raises(ValueError, match="force_per_length_n_m"):
        func(L_TJ, -XI_V, ALPHA, MU, M_RU, W70)
    with pytest.raises(ValueError, match="linear_density_kg_m"):
        func(L_TJ, XI_V, ALPHA, 0.0, M_RU, W70)


def test_log_shape_range_checks():
    with pytest.raises(ValueError, match="spin_rate = 0"):
        log_shape_reference_length(SIGMA, U_SW, RHO_LIN, 0.0)
    with pytest.raises(ValueError, match="length_m = -2000"):
        spin_rate_window(-L_B, SIGMA, U_SW, RHO_LIN, TAU_MAX)
    with pytest.raises(PhysicalRangeError, match="length_m"):  # L < b ln 2: no log shape
        tip_distance_for_length(L_B, SIGMA, U_SW, RHO_LIN, 1.0 * RPH_RAD_S)
