"""Spinning E-sail attitude (Bassetto et al. 2019, Eqs. 27-47), modulation maps and the plan check
(Toivanen & Janhunen 2017, Sec. 4), and the ``attitude`` subcommand."""

import argparse
import json
import math

import numpy as np
import pytest

from esail_opt.cli.attitude import register
from esail_opt.control.attitude import (
    euler_from_pitch_clock,
    linear_attitude,
    linear_response,
    pitch_clock_from_euler,
    simulate_attitude,
    state_matrix,
)
from esail_opt.control.modulation import (
    FLAT_SAIL_MAX_SAIL_ANGLE_RAD,
    available_turn_rate_rad_s,
    conical_hat_amplitude,
    conical_hat_thrust,
    control_torque_slope,
    modulation_comparison_maps,
    sail_angle_from_thrust_angle,
)
from esail_opt.control.plan_check import check_plan
from esail_opt.control.spinning_sail import SpinningSail
from esail_opt.errors import PhysicalRangeError
from esail_opt.nav.plan import NavigationPlan, PlanSegment
from esail_opt.physics import coned_sail as cs
from esail_opt.units import AU_M, DAY_S, MU_SUN_M3_S2, RPH_RAD_S

# The example of Bassetto et al. after Eq. (44): N = 500, L = 2 km, I_t = 1000 kg m^2, lambda = -1/2,
# 40 rph, sigma(20 kV), u = 400 km/s (the SpinningSail defaults).
SAIL = SpinningSail()
PRINTED_M_SAIL = SpinningSail(m_coefficient_override=0.0026)
PITCH0 = math.radians(5.0)
CLOCK0 = math.radians(90.0)


@pytest.fixture(scope="module")
def fig4_run():
    return simulate_attitude(SAIL, PITCH0, CLOCK0, 1200.0)


# --- shape coefficient and linear model ----------------------------------------------------------------


def test_shape_coefficient_at_40_rph_is_computed_0_0053_and_h_matches_eq41():
    # docs/readings.md: Eq. (6) with the log shape gives M ~ 0.0053 at 40 rph, not the printed 0.0026.
    assert SAIL.m_coefficient == pytest.approx(0.0053, abs=2e-4)
    assert SAIL.p_coefficient == pytest.approx(1.0, abs=1e-3)  # "P ~ 1"
    # Eq. (41) writes M as ln(2) b / L (Eq. 14, small slopes b/x_t ~ 0.008): equal to 0.1 %
    assert SAIL.h == pytest.approx(SAIL.h_eq41, rel=1e-3)


def test_linear_periods_46_s_and_6_5_min_follow_from_the_computed_m():
    lin = linear_attitude(SAIL)
    assert lin.stable  # "stable ... characterized by imaginary poles" (below Eq. 43)
    assert lin.nutation_period_s == pytest.approx(46.0, rel=0.03)  # Fig. 4: pitch period 46 s
    assert lin.precession_period_s == pytest.approx(6.5 * 60.0, rel=0.03)  # "about 6.5 minutes"
    printed = linear_attitude(PRINTED_M_SAIL)  # the printed M = 0.0026 gives neither number
    assert printed.nutation_period_s > 1.1 * 46.0
    assert printed.precession_period_s > 1.8 * 6.5 * 60.0


@pytest.mark.parametrize("m_coef, lam", [(None, -0.5), (0.001, -0.9), (0.02, -0.1), (0.005, 0.3)])
def test_eigenvalues_of_eq43_are_the_two_circular_modes_of_eqs_34_39(m_coef, lam):
    # Eqs. (34)-(39) for z = phi + i theta give z'' + i (1 + lambda) z' + (h - lambda) z = 0: modes
    # exp(i sigma t~) with sigma^2 + (1 + lambda) sigma - (h - lambda) = 0.
    sail = SpinningSail(inertia_parameter=lam, m_coefficient_override=m_coef)
    h = sail.h
    a = state_matrix(h, lam)
    assert a.tolist() == [[0, lam, -h, 0], [-lam, 0, 0, -h], [1, 0, 0, 1], [0, 1, -1, 0]]
    disc = math.sqrt((1.0 + lam) ** 2 + 4.0 * (h - lam))
    sigma = (0.5 * (-(1.0 + lam) + disc), 0.5 * (-(1.0 + lam) - disc))
    lin = linear_attitude(sail)
    assert np.max(np.abs(lin.eigenvalues.real)) < 1e-12
    assert sorted(np.abs(lin.eigenvalues.imag)) == pytest.approx(sorted(2 * [abs(s) for s in sigma]), abs=1e-12)
    assert lin.body_frequencies == pytest.approx(sigma, abs=1e-12)
    # the pitch beats at sigma_1 - sigma_2; the spin axis turns in T_I at sigma_j + 1 (slow: precession)
    w = sail.spin_rate_rad_s
    assert lin.nutation_period_s == pytest.approx(2 * math.pi / (disc * w), rel=1e-12)
    assert lin.precession_period_s == pytest.approx(2 * math.pi / (min(abs(s + 1) for s in sigma) * w), rel=1e-12)


# --- nonlinear model -------------------------------------------------------------------------------------


def test_fig4_nonlinear_pitch_never_exceeds_its_initial_5_deg(fig4_run):
    # Bassetto Fig. 4: "The maximum value of alpha_n coincides with alpha_n0" (Omega_x0 = Omega_y0 = 0).
    assert fig4_run.max_pitch_deg <= 5.0 + 1e-6
    assert fig4_run.pitch_deg.min() < 4.5  # it does nutate


def test_fig4_nonlinear_periods_agree_with_the_linear_model(fig4_run):
    lin = linear_attitude(SAIL)
    p = fig4_run.pitch_deg
    t = fig4_run.time_s
    minima = [i for i in range(1, p.size - 1) if p[i] < p[i - 1] and p[i] <= p[i + 1]]
    period = (t[minima[-1]] - t[minima[0]]) / (len(minima) - 1)
    assert period == pytest.approx(lin.nutation_period_s, rel=0.01)  # 5 deg: nonlinear effects ~1 %
    # the precession dominates the inertial motion of the spin axis: its mean angular rate
    k = fig4_run.spin_axis_inertial
    angle = np.unwrap(np.arctan2(k[1], k[0]))
    rate = abs(angle[-1] - angle[0]) / (t[-1] - t[0])
    assert 2.0 * math.pi / rate == pytest.approx(lin.precession_period_s, rel=0.02)


def test_energy_and_momentum_about_the_sun_line_are_conserved(fig4_run):
    # The torque of Eq. (3) derives from the potential -C cos(alpha_n) and is normal to r_hat.
    c = SAIL.torque_coefficient_n_m
    assert np.ptp(fig4_run.energy_j) < 1e-9 * c
    h_r = fig4_run.sun_line_momentum_kg_m2_s
    assert np.ptp(h_r) < 1e-10 * abs(h_r[0])
    assert np.ptp(fig4_run.body_rate_rad_s[2]) < 1e-12 * SAIL.spin_rate_rad_s  # Eq. (40)


def test_linear_model_matches_the_nonlinear_one_for_small_pitch():
    # Eqs. (30)-(37) linearize equations that are odd in (phi, theta, Omega_x, Omega_y): the dropped
    # terms are cubic, so the pitch error relative to alpha_0 is O(alpha_0^2) - well below alpha_0,
    # and a quarter of it at half the pitch.
    errors = []
    for deg in (0.5, 0.25):
        a0 = math.radians(deg)
        nl = simulate_attitude(SAIL, a0, CLOCK0, 600.0, n_out=601)
        lin = linear_response(SAIL, a0, CLOCK0, nl.time_s)
        err = np.max(np.abs(nl.pitch_rad - lin["pitch_rad"])) / a0
        assert err < a0
        assert np.max(np.abs(nl.euler_rad[0] - lin["phi"])) / a0 < a0
        errors.append(err)
    assert errors[1] / errors[0] == pytest.approx(0.25, rel=0.05)


def test_thrust_components_are_eqs_45_to_47(fig4_run):
    phi, theta, psi = fig4_run.euler_rad
    scale = 0.5 * SAIL.force_scale_n
    p = SAIL.p_coefficient
    cc = np.cos(phi) * np.cos(theta)
    fx = scale * (3 * p - 2) * cc * (np.sin(theta) * np.cos(psi) + np.sin(phi) * np.cos(theta) * np.sin(psi))
    fy = scale * (3 * p - 2) * cc * (np.sin(theta) * np.sin(psi) - np.sin(phi) * np.cos(theta) * np.cos(psi))
    fz = scale * (2 - p + (3 * p - 2) * cc**2)
    np.testing.assert_allclose(fig4_run.thrust_inertial_n, np.vstack([fx, fy, fz]), rtol=1e-12, atol=1e-15)
    # Fig. 5: the thrust on the (x_I, y_I) plane averages to about zero (three precession periods here)
    amplitude = np.max(np.abs(fig4_run.thrust_inertial_n[:2]))
    assert np.all(np.abs(fig4_run.thrust_inertial_n[:2].mean(axis=1)) < 0.1 * amplitude)


def test_pitch_clock_euler_relations_of_eqs_28_29():
    for a_deg, d_deg in ((5.0, 90.0), (30.0, 10.0), (12.0, 200.0), (60.0, 300.0)):
        a, d = math.radians(a_deg), math.radians(d_deg)
        phi, theta = euler_from_pitch_clock(a, d)
        assert math.cos(a) == pytest.approx(math.cos(phi) * math.cos(theta), abs=1e-15)  # Eq. (29)
        assert math.sin(d) == pytest.approx(math.sin(phi) / math.sin(a), abs=1e-12)
        # the cosine needs sin(alpha_n) in the denominator (printed: cos(alpha_n)), see attitude.py
        assert math.cos(d) == pytest.approx(-math.cos(phi) * math.sin(theta) / math.sin(a), abs=1e-12)
        back_a, back_d = pitch_clock_from_euler(phi, theta)
        assert (float(back_a), float(back_d)) == pytest.approx((a, d), abs=1e-12)
    phi, theta = euler_from_pitch_clock(PITCH0, CLOCK0)
    assert (phi, theta) == pytest.approx((PITCH0, 0.0), abs=1e-15)  # the Fig. 4 start


def test_sail_parameters_out_of_range_name_the_parameter():
    with pytest.raises(PhysicalRangeError, match="spin_rate_rad_s"):
        SpinningSail(spin_rate_rad_s=3.0 * RPH_RAD_S)  # below omega_min of Eq. (9)
    with pytest.raises(PhysicalRangeError, match="inertia_parameter"):
        SpinningSail(inertia_parameter=-1.5)  # I_z > 2 I_t is not an axisymmetric body
    with pytest.raises(PhysicalRangeError, match="pitch_rad"):
        simulate_attitude(SAIL, math.radians(95.0), 0.0, 10.0)


# --- torque-free modulation and rigid-tether models (T&J 2017 Sec. 4) -------------------------------------


def test_modulation_amplitude_matches_eq39_and_table1_for_small_coning():
    alpha_deg = np.array([10.0, 30.0, 45.0, 60.0])
    maps = modulation_comparison_maps(alpha_deg, [0.01])
    alpha, u_s = np.radians(maps["alpha_deg"]), maps["u_s"]
    t = np.tan(alpha)
    first = -u_s * t * (1.0 + u_s * t)  # Eq. (39)
    second = -u_s * t * (t**2 + 1.0 / 6.0) * u_s**2  # Table 1, row a: the O(u_s^2) term
    np.testing.assert_allclose((maps["amplitude"] - first) / second, 1.0, atol=0.02)


def test_realistic_amplitude_is_a_third_of_the_single_tether_and_half_the_conical_hat():
    # T&J 2017 Sec. 4.1 and conclusions ("3 times smaller"), with tan(Lambda) = |u_s| (reading "root").
    maps = modulation_comparison_maps([20.0, 45.0, 70.0], [0.002])
    np.testing.assert_allclose(maps["amplitude"] / maps["rigid_amplitude"], 1.0 / 3.0, rtol=0.01)
    np.testing.assert_allclose(maps["amplitude"] / maps["hat_amplitude"], 0.5, rtol=0.01)


def test_realistic_sail_is_the_most_efficient_everywhere_on_the_fig6_map():
    # "both the mechanical coupling and the realistic tether shape increase the sail efficiency"
    maps = modulation_comparison_maps(np.linspace(0.0, 85.0, 35), np.linspace(0.0, 0.5, 26))
    ok = np.isfinite(maps["efficiency_difference_percent"])
    assert ok.sum() > 100
    assert np.all(maps["efficiency_difference_percent"][ok] >= -1e-9)
    ok_hat = np.isfinite(maps["hat_efficiency_difference_percent"])
    assert np.all(maps["hat_efficiency_difference_percent"][ok_hat] >= -1e-9)
    both = ok & ok_hat
    assert np.all(maps["rigid_efficiency"][both] <= maps["hat_efficiency"][both] + 1e-12)


def _straight_tether_quadrature(alpha, tan_cone, amplitude, n_phi=128, n_l=16):
    """Eqs. (32) and (35) summed over straight tethers (z = tan(Lambda) rho) by quadrature, per N xi L v."""
    v_x, v_z = cs.wind_in_sail_frame(alpha)
    c_g, s_g = 1.0 / math.hypot(1.0, tan_cone), tan_cone / math.hypot(1.0, tan_cone)
    x, w = np.polynomial.legendre.leggauss(n_l)
    arc, wl = 0.5 * (x + 1.0), 0.5 * w  # the fraction of the tether's length
    rho, z = arc * c_g, arc * s_g
    phi = np.linspace(0.0, 2.0 * math.pi, n_phi, endpoint=False)[:, None]
    g = 1.0 - amplitude * (1.0 + np.cos(phi))  # Eq. (37), branch +
    cp, sp = np.cos(phi), np.sin(phi)
    vpar = v_x * c_g * cp + v_z * s_g
    force = [g * (v_x - vpar * c_g * cp), -g * vpar * c_g * sp, g * (v_z - vpar * s_g)]
    lever = rho * s_g - z * c_g
    torque = [
        g * (rho * v_z * sp - vpar * lever * sp),
        g * (z * v_x - rho * v_z * cp + vpar * lever * cp),
        -g * rho * v_x * sp,
    ]
    mean = lambda h: float(np.mean(np.sum(h * wl, axis=1)))
    return np.array([mean(f) for f in force]), np.array([mean(tq) for tq in torque])


@pytest.mark.parametrize("alpha_deg, tan_cone", [(20.0, -0.05), (45.0, -0.1), (70.0, -0.03)])
def test_conical_hat_amplitude_and_thrust_by_quadrature_of_eqs_32_35(alpha_deg, tan_cone):
    alpha = math.radians(alpha_deg)
    a = float(conical_hat_amplitude(tan_cone, alpha))
    force, torque = _straight_tether_quadrature(alpha, tan_cone, a)
    np.testing.assert_allclose(torque, 0.0, atol=1e-14)  # torque-free
    untrimmed = _straight_tether_quadrature(alpha, tan_cone, 0.0)[1]
    assert abs(untrimmed[1]) > 1e-3
    v_hat = np.array(cs.wind_in_sail_frame(alpha))
    radial, transverse = conical_hat_thrust(alpha, tan_cone)
    assert float(radial) == pytest.approx(force[0] * v_hat[0] + force[2] * v_hat[1], rel=1e-12)
    assert float(transverse) == pytest.approx(abs(force[0] * v_hat[1] - force[2] * v_hat[0]), rel=1e-12)
    assert abs(force[1]) < 1e-14
    # small coning: the quoted amplitude 2 tan(Lambda) tan(alpha)
    small = float(conical_hat_amplitude(1e-4, alpha))
    assert small == pytest.approx(2e-4 * math.tan(alpha), rel=1e-3)


def test_conical_hat_without_coning_is_the_flat_sail():
    alpha = np.radians(np.linspace(1.0, 85.0, 30))
    radial, transverse = conical_hat_thrust(alpha, 0.0)
    flat_radial, flat_transverse = cs.radial_transverse_thrust(alpha, 0.0)
    np.testing.assert_allclose(radial, flat_radial, rtol=1e-12)
    np.testing.assert_allclose(transverse, flat_transverse, rtol=1e-12)


# --- plan check --------------------------------------------------------------------------------------------


def test_sail_angle_inverts_the_planar_thrust_angle_eq44_on_its_monotonic_branch():
    alpha = np.radians(np.linspace(0.0, 54.73, 200))
    psi = cs.planar_thrust_angle_rad(alpha)
    np.testing.assert_allclose(sail_angle_from_thrust_angle(psi), alpha, atol=1e-9)
    # docs/readings.md: 18.43 deg at 45 deg; maximum 19.47 deg at 54.74 deg
    assert math.degrees(float(sail_angle_from_thrust_angle(math.radians(18.4349)))) == pytest.approx(45.0, abs=1e-3)
    top = float(sail_angle_from_thrust_angle(math.asin(1.0 / 3.0)))
    assert math.degrees(top) == pytest.approx(54.7356, abs=1e-3) and top == pytest.approx(FLAT_SAIL_MAX_SAIL_ANGLE_RAD)
    assert np.isnan(sail_angle_from_thrust_angle(math.radians(19.5)))


@pytest.mark.parametrize("u_s", [-0.05, -0.15])
@pytest.mark.parametrize("alpha_deg", [10.0, 45.0, 70.0])
def test_control_torque_slope_matches_quadrature_without_expansion(alpha_deg, u_s):
    # T&J 2017 Eq. (38): the torque is linear in a; check its slope against Eqs. (32)-(35) integrated
    # along the Eq. (17) shape without the u_s expansion (coned_sail.integrated_sail_load); the second-
    # order model neglects O(u_s^3).
    alpha = math.radians(alpha_deg)
    t0 = cs.integrated_sail_load(alpha, u_s, 0.0).torque[1]
    t1 = cs.integrated_sail_load(alpha, u_s, 0.5).torque[1]
    slope = float(control_torque_slope(alpha, u_s))
    assert abs(t1 - t0) / 0.5 == pytest.approx(slope, rel=abs(u_s) ** 3)
    assert slope == pytest.approx(0.25 * (math.cos(alpha) * (1 - u_s**2 / 6) - u_s * math.sin(alpha)), rel=1e-12)


def _circular_plan(law, controls_fn, days=60.0, mesh=30, radius_m=AU_M):
    """A thrust arc on a circular orbit (nominal states exact), Hermite-Simpson layout."""
    t_end = days * DAY_S
    tau = np.linspace(0.0, 1.0, 2 * mesh + 1)
    n_rate = math.sqrt(MU_SUN_M3_S2 / radius_m**3)
    speed = n_rate * radius_m
    tn = np.linspace(0.0, t_end, 4 * mesh + 1)
    ang = n_rate * tn
    states = np.vstack(
        [radius_m * np.cos(ang), radius_m * np.sin(ang), 0 * ang, -speed * np.sin(ang), speed * np.cos(ang), 0 * ang]
    )
    controls = controls_fn(tau * t_end)
    sail = (
        {"law": "cone", "characteristic_acceleration_m_s2": 5e-4}
        if law == "cone"
        else {"law": "flat", "characteristic_acceleration_m_s2": 5e-4}
    )
    layout = ("w_R", "w_T") if law == "cone" else ("n_R", "n_T")
    return NavigationPlan(
        problem="synthetic",
        epoch_jd=2451545.0,
        planar=True,
        sail=sail,
        control_layout=layout,
        segments=(
            PlanSegment(
                "thrust",
                0.0,
                t_end,
                "hermite_simpson",
                0,
                tuple([1.0 / mesh] * mesh),
                tuple(tau),
                tuple(map(tuple, controls)),
            ),
        ),
        departure_state=tuple(states[:, 0]),
        target={"kind": "circular", "radius_m": radius_m},
        nominal_times_s=tuple(tn),
        nominal_states=tuple(map(tuple, states)),
    )


REAL_SAIL = SpinningSail(transverse_inertia_kg_m2=SAIL.tether_axial_inertia_kg_m2 / 1.5)  # I_z = tethers


def test_plan_check_fixed_thrust_angle_demands_the_360_deg_per_year_of_the_local_frame():
    psi = math.radians(10.0)
    plan = _circular_plan("cone", lambda t: np.vstack([np.full(t.size, math.cos(psi)), np.full(t.size, math.sin(psi))]))
    chk = check_plan(plan, REAL_SAIL)
    frame_deg_day = math.degrees(math.sqrt(MU_SUN_M3_S2 / AU_M**3)) * DAY_S  # 360 deg per sidereal year
    np.testing.assert_allclose(chk.demanded_rate_deg_day, frame_deg_day, rtol=1e-3)
    np.testing.assert_allclose(chk.frame_rate_deg_day, frame_deg_day, rtol=1e-3)
    np.testing.assert_allclose(chk.pitch_rate_deg_day, 0.0, atol=1e-9)
    np.testing.assert_allclose(np.radians(chk.sail_angle_deg), sail_angle_from_thrust_angle(psi), atol=1e-12)
    assert chk.flyable and chk.worst_margin > 1.0 and np.all(chk.reachable)
    np.testing.assert_allclose(chk.efficiency, 1.0 - chk.amplitude)


def test_plan_check_flags_a_turn_faster_than_the_torque_allows():
    a_end = math.radians(40.0)
    alpha_probe = np.radians(np.linspace(0.0, 40.0, 41))
    omega_max = float(np.min(available_turn_rate_rad_s(REAL_SAIL, alpha_probe, AU_M)["rate_rad_s"]))
    assert omega_max < 0.05 * REAL_SAIL.spin_rate_rad_s  # gyroscopic precession is valid for this sail
    for factor, flyable in ((0.5, True), (2.0, False)):  # demanded pitch rate = factor * Omega_max
        turn_s = a_end / (factor * omega_max)

        def normal(t, turn_s=turn_s):
            a = np.clip(t / turn_s, 0.0, 1.0) * a_end
            return np.vstack([np.cos(a), np.sin(a)])

        days = 2.0 * turn_s / DAY_S
        chk = check_plan(_circular_plan("flat", normal, days=days, mesh=40), REAL_SAIL)
        assert chk.flyable is flyable
        assert np.max(chk.pitch_rate_deg_day) == pytest.approx(math.degrees(factor * omega_max) * DAY_S, rel=1e-6)


@pytest.mark.parametrize("cone_deg, reachable", [(20.0, False), (19.0, True)])
def test_earth_mars_plan_at_a_20_deg_cone_asks_more_than_a_flat_sail_can_give(cone_deg, reachable):
    # docs/readings.md: Mengali's 20 deg cone bound vs the flat sail's largest thrust angle of 19.47 deg.
    from pathlib import Path

    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solve import solve

    path = Path(__file__).resolve().parents[1] / "problems" / "earth_mars.toml"
    plan = plan_from_solution(solve(Problem.from_file(path, [f"sail.max_cone_angle_deg={cone_deg}"])))
    chk = check_plan(plan, REAL_SAIL)
    assert bool(np.all(chk.reachable)) is reachable
    assert chk.flyable is reachable
    if reachable:
        top = float(sail_angle_from_thrust_angle(math.radians(cone_deg)))
        assert np.nanmax(chk.sail_angle_deg) == pytest.approx(math.degrees(top), abs=1e-3)
        assert np.max(chk.demanded_rate_deg_day) < 2.0  # a slow transfer: about the frame's 1 deg/day


# --- CLI -------------------------------------------------------------------------------------------------


def _run(argv):
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_attitude_json_and_figures(tmp_path, capsys):
    assert _run(["attitude", "--json", "--duration-s", "600", "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["nutation_period_s"] == pytest.approx(46.0, rel=0.03)
    assert out["precession_period_s"] == pytest.approx(390.0, rel=0.03)
    assert out["max_pitch_deg"] <= 5.0 + 1e-6
    assert out["m_coefficient"] == pytest.approx(0.0053, abs=2e-4)
    assert json.loads((tmp_path / "attitude.json").read_text())["stable"] is True
    for f in out["figures"]:
        assert (tmp_path / f.split("/")[-1]).stat().st_size > 10_000


def test_cli_attitude_text_and_bad_options(capsys):
    assert _run(["attitude", "--duration-s", "100"]) == 0
    assert "nutation (pitch) period" in capsys.readouterr().out
    with pytest.raises(PhysicalRangeError, match=r"--pitch-deg = 95 deg .*\[0, 90\)"):
        _run(["attitude", "--pitch-deg", "95"])
    with pytest.raises(PhysicalRangeError, match=r"--lambda = -2"):
        _run(["attitude", "--lambda", "-2"])
