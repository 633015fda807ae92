"""The closed loop with the paper's sails, every plan and target, and a truth that is not the guidance's model."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from esail_opt.errors import EsailError, PhysicalRangeError
from esail_opt.nav.arrival import DEFAULT_TARGET_RADIUS_M, MARS, closest_approach, target_track
from esail_opt.nav.closed_loop import GuidanceSettings, fly_closed_loop
from esail_opt.nav.io import save_plan
from esail_opt.nav.montecarlo import run_ensemble
from esail_opt.nav.navigation_model import NavigationModel
from esail_opt.nav.plan import plan_from_solution
from esail_opt.nav.sizing import Sizing, sizing_summary
from esail_opt.nav.truth import TruthModel
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import solve
from esail_opt.wind.omni import embedded_omni

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
# T&J 2009 Fig. 6: the payload fraction of the passively navigated sail whose mean thrust over the wind is the plan's
PAPER_PASSIVE_ETA = {10e3: 0.75, 20e3: 0.79, 30e3: 0.76, 40e3: 0.72}


@pytest.fixture(scope="module")
def record():
    return embedded_omni(gaps="stack")


@pytest.fixture(scope="module")
def plans():
    return {
        name: plan_from_solution(solve(Problem.from_file(PROBLEMS / f"{name}.toml")))
        for name in ("earth_mars", "earth_mars_flat", "asteroid_rendezvous", "earth_venus")
    }


# --- sizing -------------------------------------------------------------------------------------------


@pytest.mark.parametrize("voltage_v", sorted(PAPER_PASSIVE_ETA))
def test_paper_passive_sizing_gives_the_payload_fractions_of_fig_6(record, voltage_v):
    eta = Sizing("paper").payload_fraction(0.5e-3, voltage_v, record.density_m3, record.speed_m_s, active=False)
    # the paper's curve read to two digits, from its own OMNI years (1999-2008 in part); ours the embedded 1999-2018
    assert eta == pytest.approx(PAPER_PASSIVE_ETA[voltage_v], abs=0.015)


def test_the_papers_active_sail_is_a_margin_of_0_4_over_the_design_wind(record):
    # T&J 2009 Sec. 6: eta 0.60 at 40 kV, the sail navigated actively; 40 % over the design wind gives it
    eta = Sizing("design-margin", 0.4).payload_fraction(0.5e-3, 40e3)
    assert eta == pytest.approx(0.60, abs=0.01)
    paper = Sizing("paper")
    at_40 = paper.sail(0.5e-3, 40e3, record.density_m3, record.speed_m_s)
    at_10 = paper.sail(0.5e-3, 10e3, record.density_m3, record.speed_m_s)
    assert at_40.design.payload_fraction == pytest.approx(0.60, abs=1e-9)
    # at 10 kV the same margin over the record's mean thrust as the 40 kV sail (a larger design-wind margin)
    m40, m10 = (sizing_summary(s, record.density_m3, record.speed_m_s) for s in (at_40, at_10))
    assert m10["record_mean_margin"] == pytest.approx(m40["record_mean_margin"], rel=1e-6)
    assert m10["design_margin"] > m40["design_margin"] + 0.2


def test_a_sail_the_voltage_cannot_size_is_refused_with_the_limit(record):
    with pytest.raises(
        PhysicalRangeError,
        match=r"sizing design-margin 5: a sail at V0 = 10 kV cannot give 6 x a_c = "
        r"3 mm/s\^2 even without payload \(at most [0-9.]+ mm/s\^2\)",
    ):
        Sizing("design-margin", 5.0).sail(0.5e-3, 10e3)
    with pytest.raises(PhysicalRangeError, match=r"sizing kind = 'huge'; allowed: design-margin, mean-margin"):
        Sizing("huge", 1.0)
    with pytest.raises(EsailError, match=r"give the sail's margin \(0.4\) or its sizing \(paper\), not both"):
        run_ensemble(None, record, 2, "passive", margin=0.4, sizing=Sizing("paper"))


# --- every plan, every target -------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["earth_mars_flat", "asteroid_rendezvous", "earth_venus"])
@pytest.mark.parametrize("mode", ["passive", "active", "closed-loop"])
def test_every_law_and_target_flies_every_mode_with_finite_statistics_in_its_own_units(plans, record, name, mode):
    s = run_ensemble(plans[name], record, 2, mode, seed=3).summary()
    numbers = [v for k, v in s.items() if isinstance(v, float)]
    assert numbers and all(np.isfinite(numbers)), s
    expected = {
        "earth_venus": ("Venus", 6051.8),
        "earth_mars_flat": ("Mars", 3389.5),
        "asteroid_rendezvous": (None, DEFAULT_TARGET_RADIUS_M / 1e3),
    }[name]
    if expected[0]:
        assert s["target_body"] == expected[0]
    assert s["target_radius_km"] == pytest.approx(expected[1], rel=1e-3)
    assert ("fraction_within_1_mars_radius_under_5_m_s" in s) == (s["target_body"] == "Mars")
    if name == "asteroid_rendezvous":  # a body without a mass has no escape speed: no classes A-E, said so
        assert all(s["classes"][k] is None for k in "ABCDE") and isinstance(s["classes"]["F"], int)


def test_a_target_radius_set_by_the_user_counts_the_arrivals(plans, record):
    wide = run_ensemble(plans["asteroid_rendezvous"], record, 2, "passive", seed=3, target_radius_m=1e10).summary()
    assert wide["target_radius_km"] == 1e7
    assert wide["median_distance_target_radii"] == pytest.approx(wide["median_distance_km"] / 1e7)


# --- the truth ---------------------------------------------------------------------------------------


def _fly(plan, record, truth, settings=GuidanceSettings(), n=4, seed=5):
    from esail_opt.nav.sizing import DEFAULT_SIZING

    sail = DEFAULT_SIZING.sail(plan.sail["characteristic_acceleration_m_s2"], 40e3)
    hours = int(np.ceil(plan.t_end_s / 3600)) + 31 * 24
    starts = np.random.default_rng(seed).integers(0, len(record) - hours, n)
    dens = np.stack([record.density_m3[h : h + hours] for h in starts], axis=1)
    spd = np.stack([record.speed_m_s[h : h + hours] for h in starts], axis=1)
    available = sail.thrust_ratio(sail.max_voltage_v, record.density_m3, record.speed_m_s)
    r = fly_closed_loop(
        plan,
        sail,
        dens,
        spd,
        [[seed, i] for i in range(n)],
        settings,
        NavigationModel.exact(),
        record_available=available,
        truth=truth,
    )
    ca = closest_approach(r.flight, target_track(plan, r.flight.times_s), MARS)
    return ca, r


@pytest.mark.slow  # 16 s: two closed-loop ensembles
def test_an_uncalibrated_pointing_bias_costs_accuracy_and_the_accelerometer_trim_wins_it_back(plans, record):
    plan = plans["earth_mars"]
    biased = TruthModel(pointing_bias_deg=2.0, pointing_noise_deg=0.0, thrust_error_fraction=0.0)
    ideal, _ = _fly(plan, record, TruthModel.ideal())
    blind, _ = _fly(plan, record, biased, GuidanceSettings(calibrate_pointing=False))
    trimmed, _ = _fly(plan, record, biased)
    assert np.median(blind["distance_km"]) > 3 * np.median(ideal["distance_km"])
    assert np.median(trimmed["distance_km"]) < 0.5 * np.median(blind["distance_km"])
    assert all(np.isfinite(v).all() for v in trimmed.values())


def test_a_sail_weaker_than_the_model_arrives_later_rather_than_flying_by(plans, record):
    # a sail 10 % short of the model's thrust cannot keep the plan's date in most winds: with the date held the
    # spacecraft pass the target at tens of m/s; with the date free (30 days) they arrive later and slower
    weak = TruthModel(0.0, 0.0, -0.10)
    held, _ = _fly(plans["earth_mars"], record, weak, GuidanceSettings(delay_days=0.0), n=6)
    free, r = _fly(plans["earth_mars"], record, weak, n=6)
    delay = r.use["arrival_delay_days"]
    assert np.any(delay > 0) and np.all(delay <= GuidanceSettings().delay_days)
    assert np.median(free["relative_speed_m_s"]) < 0.5 * np.median(held["relative_speed_m_s"])
    assert np.median(free["distance_km"]) < np.median(held["distance_km"])


# --- the command line ---------------------------------------------------------------------------------


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "esail_opt.cli", *args], capture_output=True, text=True, timeout=600)


def test_navigate_closed_loop_reports_its_truth_sizing_and_target(plans, tmp_path):
    path = save_plan(plans["earth_venus"], tmp_path / "plan.json")
    res = _cli(
        "navigate",
        str(path),
        "--wind",
        "omni",
        "--runs",
        "2",
        "--mode",
        "closed-loop",
        "--pointing-bias-deg",
        "1",
        "--thrust-error-fraction",
        "-0.03",
        "--json",
    )
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert s["target_body"] == "Venus" and s["mode"] == "closed-loop"
    assert (
        s["settings"]["truth"]["pointing_bias_deg"] == 1.0 and s["settings"]["truth"]["thrust_error_fraction"] == -0.03
    )
    assert s["sizing"]["rule"] == "design-margin 0.4" and abs(s["sizing"]["design_margin"] - 0.4) < 1e-9
    text = _cli("navigate", str(path), "--wind", "omni", "--runs", "2", "--mode", "replan", "--sizing", "paper")
    assert text.returncode == 0, text.stderr
    assert "closest approach to Venus (radius 6,052 km)" in text.stdout and "Mars" not in text.stdout
    assert "sail: paper: payload fraction" in text.stdout and "truth: pointing bias 0.5 deg" in text.stdout


def test_navigate_refuses_options_of_another_mode_by_name(plans, tmp_path):
    path = save_plan(plans["earth_mars"], tmp_path / "plan.json")
    res = _cli("navigate", str(path), "--mode", "passive", "--pointing-bias-deg", "1")
    assert res.returncode != 0
    assert "--mode passive: --pointing-bias-deg is an option of --mode closed-loop" in res.stderr
    res = _cli("navigate", str(path), "--margin", "0.4", "--sizing", "paper")
    assert res.returncode == 2 and "not allowed with argument --margin" in res.stderr
    res = _cli("navigate", str(path), "--mode", "cruise")
    assert (
        res.returncode == 2
        and "navigation mode = 'cruise'; allowed: passive, active, closed-loop, replan" in res.stderr
    )


@pytest.mark.parametrize("name, label", [("earth_venus", "Venus radii"), ("asteroid_rendezvous", "radii of 10,000 km")])
def test_the_closest_approach_figure_is_drawn_in_the_targets_units(plans, record, name, label):
    from esail_opt.plots.navigation import build_ensemble_figure

    fig = build_ensemble_figure(run_ensemble(plans[name], record, 2, "passive", seed=3))
    assert label in fig.axes[0].get_xlabel() and "Mars" not in fig.axes[0].get_xlabel()
