"""Closed-loop guidance: the navigation model, the re-solve of the rest of the transfer, closed-loop flights."""

from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import PhysicalRangeError, PlanError
from esail_opt.nav.arrival import MARS, MARS_RADIUS_M, closest_approach, target_track
from esail_opt.nav.closed_loop import GuidanceSettings, fly_closed_loop, voltage_for_ratio
from esail_opt.nav.flight import fly_ensemble, reference_flight
from esail_opt.nav.guidance import build_guidance, plan_pitch_rad
from esail_opt.nav.montecarlo import run_ensemble
from esail_opt.nav.navigation_model import NavigationModel
from esail_opt.nav.plan import plan_from_solution
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.nav.truth import TruthModel
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import solve
from esail_opt.physics.baseline import DESIGN_WIND
from esail_opt.wind.omni import embedded_omni

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
MARGIN = 0.4  # T&J 2009's 40 kV active sail: 1.4 x the plan's a_c at V0 in the design wind (eta 0.60)


@pytest.fixture(scope="module")
def plan():
    return plan_from_solution(solve(Problem.from_file(PROBLEMS / "earth_mars.toml")))


@pytest.fixture(scope="module")
def sail(plan):
    return SailInWind.for_acceleration(plan.sail["characteristic_acceleration_m_s2"], 40e3, MARGIN)


@pytest.fixture(scope="module")
def record_available(sail):
    record = embedded_omni(gaps="stack")
    return sail.thrust_ratio(sail.max_voltage_v, record.density_m3, record.speed_m_s)


@pytest.fixture(scope="module")
def guidance(plan, sail, record_available):
    return build_guidance(plan, GuidanceSettings().far_cap(sail, record_available)[0])


def _miss(plan, flights):
    rel = flights.flight.states[-1, :6] - target_track(plan, flights.flight.times_s[-1:])[:, :]
    return np.linalg.norm(rel[:3], axis=0) / 1e3, np.linalg.norm(rel[3:], axis=0)


# --- the navigation model -----------------------------------------------------------------------------


def test_estimate_error_has_the_least_squares_spread():
    nav = NavigationModel(position_sigma_km=3.0, window_fixes=7, accelerometer_bias_m_s2=0.0)
    rng = np.random.default_rng(0)
    noise = np.stack([nav.draw(rng, 20 * 86400.0).fix_noise_m for _ in range(4000)], axis=2)
    err = nav.estimation_error(20 * 86400.0, noise, np.zeros((3, noise.shape[2])))
    tau = (np.arange(14, 21) - 20) * 86400.0  # the last seven daily fixes, relative to the estimate's time
    cov = np.linalg.inv(np.column_stack([np.ones(7), tau]).T @ np.column_stack([np.ones(7), tau])) * 3e3**2
    assert np.std(err[:3]) == pytest.approx(np.sqrt(cov[0, 0]), rel=0.03)  # about 2.0 km
    assert np.std(err[3:]) == pytest.approx(np.sqrt(cov[1, 1]), rel=0.03)  # about 6.6 mm/s
    assert abs(np.mean(err[:3])) < 0.05 * np.sqrt(cov[0, 0])


def test_accelerometer_bias_bends_the_estimate_as_a_parabola_fit_by_a_line():
    nav = NavigationModel(position_sigma_km=0.0, window_fixes=5, accelerometer_bias_m_s2=1e-8)
    b = np.array([[1e-8], [0.0], [-2e-8]])
    t = 10 * 86400.0
    err = nav.estimation_error(t, np.zeros((11, 3, 1)), b)
    tau = (np.arange(6, 11) - 10) * 86400.0
    slope, intercept = np.polyfit(tau, 0.5 * 1e-8 * tau**2, 1)
    assert err[0, 0] == pytest.approx(intercept, rel=1e-9) and err[3, 0] == pytest.approx(slope, rel=1e-9)
    assert err[2, 0] == pytest.approx(-2 * intercept, rel=1e-9) and err[1, 0] == 0.0


def test_navigation_model_refuses_values_out_of_range():
    with pytest.raises(
        PhysicalRangeError, match=r"position_sigma_km = -1.0 is out of range; allowed: \[0.0, 100000.0\]"
    ):
        NavigationModel(position_sigma_km=-1.0)
    with pytest.raises(PhysicalRangeError, match=r"window_fixes = 1; allowed: a whole number in \[2, 100\]"):
        NavigationModel(window_fixes=1)
    with pytest.raises(PhysicalRangeError, match=r"guidance: cap_fraction = 1.5 is out of range"):
        GuidanceSettings(cap_fraction=1.5)


# --- the re-solve -------------------------------------------------------------------------------------


def test_projection_keeps_commands_within_the_cone_and_the_cap(guidance):
    rng = np.random.default_rng(1)
    w = rng.normal(0, 1.5, (3, 500))
    p = guidance.project(w)
    norm = np.linalg.norm(p, axis=0)
    cone = np.degrees(np.arctan2(np.hypot(p[1], p[2]), p[0]))
    assert np.all(norm <= guidance.cap * (1 + 1e-12))
    assert np.all(cone[norm > 1e-12] <= 20.0 + 1e-9)
    inside = guidance.project(p)
    assert np.allclose(inside, p, atol=1e-14)  # a command within the limits is kept


def test_resolve_reaches_the_target_in_the_linear_model_and_keeps_the_limits(guidance):
    j = 100
    dx = np.zeros((6, 3))
    dx[0, 1] = 2e4 * 1e3 / CANONICAL.length_m  # 20,000 km radially off the reference
    dx[4, 2] = 2.0 / CANONICAL.speed_m_s  # 2 m/s transverse
    new, miss, _ = guidance.resolve(j, dx, np.zeros((3, guidance.n_segments, 3)))
    assert np.all(guidance.acceptable(miss))
    km = np.linalg.norm(miss[:3], axis=0) * CANONICAL.length_m / 1e3
    assert np.all(km < 10.0)  # the bounds are the limits to first order; the exact projection moves it by a few km
    w = guidance.reference_commands[:, :, None] + new
    assert np.allclose(guidance.project(w), w, atol=1e-12)
    assert np.all(new[:, :j] == 0.0)  # the past is not re-planned


def test_an_unreachable_spacecraft_gets_its_smallest_miss_and_leaves_the_others_as_if_alone(guidance):
    """The re-solve is vectorized over the ensemble, each spacecraft with its own line search: one whose
    miss the limits cannot null (2 million km off, 60 days before arrival) leaves the Newton loop with the
    smallest miss it found, within the limits, and the spacecraft solved beside it get the commands they
    get alone."""
    j = guidance.arrivals[0].index - 60
    dx = np.zeros((6, 3))
    dx[0, 0] = 2e4 * 1e3 / CANONICAL.length_m  # reachable: 20,000 km radially off
    dx[1, 1] = 2e6 * 1e3 / CANONICAL.length_m  # unreachable in 60 days
    dx[4, 2] = 1.0 / CANONICAL.speed_m_s  # reachable: 1 m/s transverse
    zeros = np.zeros((3, guidance.n_segments, 3))
    together, miss, _ = guidance.resolve(j, dx, zeros)
    ok = guidance.acceptable(miss)
    assert ok[0] and ok[2] and not ok[1]
    unbounded = guidance.predicted_miss(j, dx[:, 1:2], zeros[:, :, 1:2])  # the miss of the reference commands
    assert guidance.miss_size(miss[:, 1:2])[0] < guidance.miss_size(unbounded)[0]  # it went as far as it could
    w = guidance.reference_commands[:, :, None] + together
    assert np.all(np.isfinite(w)) and np.allclose(guidance.project(w), w, atol=1e-12)
    for i in (0, 2):
        alone, miss_alone, _ = guidance.resolve(j, dx[:, i : i + 1], zeros[:, :, i : i + 1])
        assert np.allclose(alone[:, :, 0], together[:, :, i], rtol=1e-9, atol=1e-12)
        assert np.allclose(miss_alone[:, 0], miss[:, i], rtol=1e-6, atol=1e-15)


def test_guidance_refuses_by_name_a_law_whose_control_it_cannot_re_solve(plan, monkeypatch):
    import dataclasses

    from esail_opt.physics import laws

    monkeypatch.setitem(laws.LAWS, "cone", dataclasses.replace(laws.LAWS["cone"], guidance=False))
    with pytest.raises(
        PlanError,
        match=r"closed-loop guidance cannot re-solve the controls of law 'cone'; it flies "
        r"plans of: flat, shaped, coned",
    ):
        build_guidance(plan, 1.4)


def test_a_sail_normal_plan_gets_commands_within_its_largest_thrust_angle(plan):
    import dataclasses

    a_c = plan.sail["characteristic_acceleration_m_s2"]
    flat = dataclasses.replace(
        plan,
        sail={"law": "flat", "characteristic_acceleration_m_s2": a_c, "radial_exponent": 1.0},
        control_layout=("n_R", "n_T"),
    )
    g = build_guidance(flat, 1.4)
    # Bassetto et al. 2019 Eq. (7): F ~ r + (r . n) n, so at a pitch alpha the thrust leaves the Sun line by
    # psi with tan psi = sin(alpha) cos(alpha) / (1 + cos^2 alpha); the guidance turns the sail as far as the plan does
    alpha = plan_pitch_rad(flat)
    psi = np.arctan(np.sin(alpha) * np.cos(alpha) / (1 + np.cos(alpha) ** 2))
    assert 0 < alpha < np.radians(90) and np.degrees(psi) <= 19.472  # at most the flat sail's 19.47 deg
    assert g.commands.max_angle_rad == pytest.approx(psi, abs=np.radians(0.05))
    w = g.project(np.random.default_rng(3).normal(0, 1, (3, 200)))
    angle = np.degrees(np.arctan2(np.hypot(w[1], w[2]), w[0]))
    assert np.all(angle[np.linalg.norm(w, axis=0) > 1e-12] <= np.degrees(g.commands.max_angle_rad) + 1e-9)


# --- closed-loop flights ------------------------------------------------------------------------------


def test_closed_loop_in_the_design_wind_meets_the_target(plan, sail, guidance):
    n_hours = int(np.ceil(guidance.grid_s[-1] / 3600))
    dens = np.full((n_hours, 2), DESIGN_WIND.density_m3)
    spd = np.full((n_hours, 2), DESIGN_WIND.speed_m_s)
    r = fly_closed_loop(
        plan,
        sail,
        dens,
        spd,
        [[0, 0], [0, 1]],
        GuidanceSettings(),
        NavigationModel.exact(),
        guidance=guidance,
        truth=TruthModel.ideal(),
    )
    km, m_s = _miss(plan, r)
    # the plan's own commands, averaged per day, would miss by 49,700 km and 4.7 m/s
    ref_km = np.linalg.norm(guidance.reference_miss[:3]) * CANONICAL.length_m / 1e3
    assert ref_km > 4e4
    assert np.all(km < 0.01 * MARS_RADIUS_M / 1e3) and np.all(m_s < 0.01)  # 34 km: ten thousand times closer
    assert np.all(r.replans > 0)


def test_closed_loop_beats_the_voltage_rule_in_observed_wind(plan, sail, guidance, record_available):
    record = embedded_omni(gaps="stack")
    n_hours = int(np.ceil(guidance.grid_s[-1] / 3600))
    starts = np.random.default_rng(1).integers(0, len(record) - n_hours, 6)
    dens = np.stack([record.density_m3[h : h + n_hours] for h in starts], axis=1)
    spd = np.stack([record.speed_m_s[h : h + n_hours] for h in starts], axis=1)
    # the truth is the guidance's model here (the errors of esail_opt.nav.truth: test_truth_errors_...)
    r = fly_closed_loop(
        plan,
        sail,
        dens,
        spd,
        [[1, i] for i in range(6)],
        guidance=guidance,
        record_available=record_available,
        truth=TruthModel.ideal(),
    )
    closed = closest_approach(r.flight, target_track(plan, r.flight.times_s), MARS)
    active = fly_ensemble(
        plan, sail, dens, spd, "active-speed-gain-extended", reference_flight(plan, sail).states[:, 6, 0]
    )
    rule = closest_approach(active, target_track(plan, active.times_s), MARS)
    assert np.median(closed["distance_km"]) < 0.1 * np.median(rule["distance_km"])
    within = (closed["distance_km"] < MARS_RADIUS_M / 1e3) & (closed["relative_speed_m_s"] < 5.0)
    assert within.sum() >= 4
    assert np.all(r.use["max_cone_angle_deg"] <= 20.0 + 1e-9)  # the attitude stays within the law's limit


def test_a_sail_too_small_for_the_plan_is_refused_with_what_to_change(plan):
    small = SailInWind.for_acceleration(plan.sail["characteristic_acceleration_m_s2"], 40e3, 0.1)
    record = embedded_omni(gaps="stack")
    available = small.thrust_ratio(small.max_voltage_v, record.density_m3, record.speed_m_s)
    n_hours = int(np.ceil(plan.t_end_s / 3600)) + 31 * 24
    wind = np.full((n_hours, 1), DESIGN_WIND.density_m3), np.full((n_hours, 1), DESIGN_WIND.speed_m_s)
    with pytest.raises(
        PlanError,
        match=r"guidance: the plan commands up to 1.000 of its a_c, above the far cap 0\.\d+ "
        r"\(the thrust ratio at V0 that 80% of the record's hours give\); the sail needs "
        r"more margin \(--margin, --mean-margin\) or a larger cap \(--cap-fraction\)",
    ):
        fly_closed_loop(plan, small, *wind, [[0, 0]], record_available=available)


def test_voltage_for_ratio_inverts_the_thrust_law(sail):
    dens = np.array([2e6, 5e6, 2e7])
    spd = np.array([350e3, 450e3, 700e3])
    available = sail.thrust_ratio(sail.max_voltage_v, dens, spd)  # the dense wind is power-limited (Eq. 7)
    wanted = np.array([0.8, 1.0, 0.9 * available[2]])
    v = voltage_for_ratio(sail, wanted, dens, spd)
    assert np.allclose(sail.thrust_ratio(v, dens, spd), wanted, rtol=1e-6)
    assert voltage_for_ratio(sail, np.array([1.1 * available[2]]), dens[2:], spd[2:])[0] == sail.max_voltage_v
    assert voltage_for_ratio(sail, np.array([0.0]), dens[:1], spd[:1])[0] == 0.0


def test_closed_loop_ensemble_is_the_same_in_any_chunking(plan):
    record = embedded_omni(gaps="stack")
    one = run_ensemble(plan, record, 4, "replan", seed=2, margin=MARGIN, chunks=1, workers=1)
    two = run_ensemble(plan, record, 4, "replan", seed=2, margin=MARGIN, chunks=2, workers=2)
    assert one.members.keys() == two.members.keys()
    # the same flights: the linear algebra of 4 or 2 spacecraft at once rounds differently, and the
    # re-solves' stopping tests pass that on, to well under a metre and a millimetre per second
    for key in ("distance_km", "final_distance_km", "min_distance_km"):
        assert np.allclose(one.members[key], two.members[key], rtol=0, atol=1e-3), key
    assert np.allclose(one.members["relative_speed_m_s"], two.members["relative_speed_m_s"], rtol=0, atol=1e-3)
    assert one.members["replans"] == two.members["replans"]
    s = one.summary()
    assert s["replans"] > 0 and s["max_cone_angle_deg"] <= s["cone_limit_deg"] + 1e-9
    assert 0.0 <= s["fraction_within_1_mars_radius_under_5_m_s"] <= 1.0


def test_closed_loop_ensemble_resumes_from_its_checkpoint(plan, tmp_path):
    record = embedded_omni(gaps="stack")
    first = run_ensemble(plan, record, 2, "replan", seed=4, margin=MARGIN, chunks=2, workers=1, checkpoint=tmp_path)
    saved = {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir() if p.name != ".lock"}
    assert len(saved) >= 3  # the manifest and the two chunks
    again = run_ensemble(plan, record, 2, "replan", seed=4, margin=MARGIN, chunks=2, workers=1, checkpoint=tmp_path)
    assert again.members == first.members
    assert {
        p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir() if p.name != ".lock"
    } == saved  # nothing flown again
