"""Figures: files are written and carry the annotations a reader needs (titles, legends, letters, bounds)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from esail_opt import plots  # noqa: E402
from esail_opt.nav.arrival import MARS_RADIUS_M  # noqa: E402
from esail_opt.nav.montecarlo import EnsembleResult  # noqa: E402
from esail_opt.nav.plan import plan_from_solution  # noqa: E402
from esail_opt.nav.propagate import replay  # noqa: E402
from esail_opt.ocp.problem import Problem  # noqa: E402
from esail_opt.ocp.solve import solve  # noqa: E402

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


@pytest.fixture(scope="module")
def solution():
    return solve(Problem.from_file(PROBLEMS / "earth_mars.toml", ["solver.segments=20"]))


@pytest.fixture(scope="module")
def plan(solution):
    return plan_from_solution(solution)


def legend_texts(ax) -> list[str]:
    leg = ax.get_legend()
    assert leg is not None, "axes without a legend"
    return [t.get_text() for t in leg.get_texts()]


def texts(ax) -> list[str]:
    return [t.get_text() for t in ax.texts]


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def test_solution_figures_are_written(solution, tmp_path):
    paths = plots.solution_figures(solution, tmp_path)
    assert [p.name for p in paths] == ["trajectory.png", "controls.png", "sun_distance.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_trajectory_labels_orbits_sun_events_and_arcs(solution):
    ax = plots.build_trajectory_figure(solution).axes[0]
    labels = legend_texts(ax)
    assert "Earth orbit (1 au)" in labels and "Mars orbit (1.524 au)" in labels
    assert "Sun" in labels and "direction of flight" in labels
    assert plots.style.THRUST_LABEL in labels and plots.style.COAST_LABEL in labels
    assert any(lab.startswith("departure: day 0.0") for lab in labels)
    assert any(lab.startswith(f"arrival: day {solution.tf_days:.1f}") for lab in labels)
    arrows = [c for c in ax.texts if getattr(c, "arrow_patch", None) is not None and c.get_text() == ""]
    assert len(arrows) >= 5
    assert "t_f" in ax.get_title()


def test_trajectory_of_a_planet_transfer_names_the_planets_and_dates():
    s = solve(Problem.from_file(PROBLEMS / "earth_mars_3d.toml"))
    ax = plots.build_trajectory_figure(s).axes[0]
    labels = legend_texts(ax)
    assert any(lab.startswith("Earth orbit (a = 1.000 au") for lab in labels)
    assert any(lab.startswith("Mars orbit (a = 1.524 au") for lab in labels)
    assert "Mars at departure" in labels
    assert any(lab.startswith("departure: day 0.0, 20") for lab in labels)  # a calendar date
    assert "projected on the ecliptic" in ax.get_xlabel()


def test_controls_cover_the_whole_flight_with_cone_bound_and_coast_patch(solution):
    fig = plots.build_controls_figure(solution)
    throttle_ax, angle_ax = fig.axes[:2]
    assert fig._suptitle is not None and "controls" in fig._suptitle.get_text()
    assert all(ax.get_title() for ax in (throttle_ax, angle_ax))
    bound = solution.problem.sail.max_cone_angle_deg
    line = next(ln for ln in angle_ax.get_lines() if ln.get_label().startswith("cone bound"))
    assert np.allclose(line.get_ydata(), bound)
    assert line.get_linestyle() == "--"  # dashed
    assert "coast arc" in legend_texts(throttle_ax) and "coast arc" in legend_texts(angle_ax)
    assert any("cone bound" in t for t in legend_texts(angle_ax))
    assert "Sun line" in angle_ax.get_ylabel()
    starts = [ln.get_xdata()[0] for ln in throttle_ax.get_lines() if ln.get_label().startswith("throttle")]
    assert min(starts) == pytest.approx(0.0, abs=1e-9)  # from t = 0, not from the first Radau point
    ends = [ln.get_xdata()[-1] for ln in throttle_ax.get_lines() if ln.get_label().startswith("throttle")]
    assert max(ends) == pytest.approx(solution.tf_days, rel=1e-9)


def test_control_history_follows_the_interpolant(solution):
    hist = plots.transfer.control_history(solution)
    assert hist["source"] == "interpolant"
    thrust = [a for a in hist["arcs"] if a[0] == "thrust"]
    assert all(np.nanmax(np.abs(ang - solution.problem.sail.max_cone_angle_deg)) < 1.0 for _, _, _, ang, _ in thrust)


def test_sun_distance_figure_explains_arcs(solution):
    ax = plots.build_sun_distance_figure(solution).axes[0]
    labels = legend_texts(ax)
    assert "coast arc" in labels and plots.style.THRUST_LABEL in labels
    assert "(au)" in ax.get_ylabel() and "days" in ax.get_xlabel()


def test_replay_figure_explains_deviation_and_arrival_miss(plan, tmp_path):
    result = replay(plan)
    fig = plots.build_replay_figure(plan, result)
    right = fig.axes[1]
    labels = legend_texts(right)
    assert any("deviation along the way" in lab for lab in labels)
    assert any("arrival miss" in lab and f"{result.miss_position_km:.1f} km" in lab for lab in labels)
    box = " ".join(texts(right))
    assert f"{result.miss_position_km:.1f} km" in box and f"{result.miss_velocity_m_s:.3f} m/s" in box
    star = next(ln for ln in right.get_lines() if ln.get_label().startswith("arrival miss"))
    assert star.get_xdata()[0] == pytest.approx(result.tf_days)
    assert star.get_ydata()[0] == pytest.approx(result.miss_position_km)
    assert right.get_xlabel() and right.get_ylabel() and "(km)" in right.get_ylabel()
    path = plots.replay_figure(plan, result, tmp_path / "replay.png")
    assert path.stat().st_size > 10_000


def fake_ensemble() -> EnsembleResult:
    rng = np.random.default_rng(1)
    n = 12
    d_km = 10 ** rng.uniform(0.5, 2.0, n) * MARS_RADIUS_M / 1e3
    v = 10 ** rng.uniform(-0.5, 1.5, n)
    ratio = v / np.sqrt(2 * 4.282837e13 / (d_km * 1e3))
    return EnsembleResult(
        "active",
        n,
        0,
        "synthetic",
        40.0,
        0.4,
        {"distance_km": list(d_km), "relative_speed_m_s": list(v), "escape_ratio": list(ratio)},
    )


def test_ensemble_figure_letters_classes_and_labels_lines(tmp_path):
    result = fake_ensemble()
    ax = plots.build_ensemble_figure(result).axes[0]
    letters = set(texts(ax))
    assert set("ABCDEF") <= letters
    labels = legend_texts(ax)
    for name in ("v = v_esc", "v = 0.1 v_esc", "v = 0.01 v_esc", "v = 0.001 v_esc", "v = 1 m/s"):
        assert any(lab.startswith(name + " ") for lab in labels), name
    assert any("Mars surface" in lab for lab in labels)
    box = next(t for t in texts(ax) if "Table 2" in t)
    for c, count in result.classes.items():
        assert any(line.split()[:1] == [c] and line.split()[-1] == str(count) for line in box.splitlines()), c
    path = plots.ensemble_figure(result, tmp_path / "closest_approach.png")
    assert path.stat().st_size > 10_000


def test_physics_figures_define_their_symbols(tmp_path):
    acc = plots.build_acceleration_profiles()
    assert "payload fraction" in " ".join(t.get_text() for t in acc.texts)
    leg = next(ax.get_legend() for ax in acc.axes if ax.get_legend() is not None)
    assert all("eta" in t.get_text() and "kV" in t.get_text() for t in leg.get_texts())
    assert all("(" in ax.get_xlabel() for ax in acc.axes) and "mm/s" in acc.axes[0].get_ylabel()
    vec = plots.build_thrust_vectoring()
    caption = " ".join(t.get_text() for t in vec.texts)
    assert "Eq. (22)" in caption and "m_{ru}" in caption and "thrust per unit tether length" in caption
    assert "coning parameter" in vec.axes[0].get_legend().get_title().get_text()
    paths = plots.physics_figures(tmp_path)
    assert [p.name for p in paths] == ["acceleration_profiles.png", "thrust_vectoring.png"]


def _thrust_angles(solution):
    hist = plots.transfer.control_history(solution)
    arcs = [a for a in hist["arcs"] if a[0] == "thrust"]
    return np.concatenate([a[3] for a in arcs]), np.concatenate([a[4] for a in arcs])


def test_the_angle_is_signed_so_that_braking_toward_venus_is_negative():
    venus = solve(Problem.from_file(PROBLEMS / "earth_venus.toml"))
    angle, _ = _thrust_angles(venus)
    bound = venus.problem.sail.max_cone_angle_deg
    assert np.nanmedian(angle) < -0.5 * bound  # inward: thrust against the direction of flight
    assert np.nanmin(angle) >= -bound - 1.0
    ax = plots.build_controls_figure(venus).axes[1]
    assert ax.get_ylim()[0] <= -bound and "against it (braking)" in ax.get_title()


def test_a_3d_transfer_shows_its_out_of_plane_angle_and_view():
    s = solve(Problem.from_file(PROBLEMS / "earth_mars_3d.toml"))
    angle, out_of_plane = _thrust_angles(s)
    assert np.isfinite(out_of_plane[np.isfinite(angle)]).all()
    assert (
        0.0 < np.nanmax(np.abs(out_of_plane)) < 90.0
    )  # Mars' orbit is inclined 1.85 deg: some thrust leaves the plane
    fig = plots.build_controls_figure(s)
    assert len(fig.axes) == 3 and "out of the orbital plane" in fig.axes[2].get_title()
    side = plots.build_trajectory_figure(s).axes[1]
    assert "out-of-plane view" in side.get_title() and "z (au)" in side.get_ylabel()
    z_end = max(abs(ln.get_ydata()[-1]) for ln in side.get_lines() if len(ln.get_ydata()) > 2)
    assert 0.0 < z_end < 0.1  # Mars is within 0.05 au of the ecliptic


def test_a_flat_sail_plan_draws_finite_signed_pitch():
    s = solve(Problem.from_file(PROBLEMS / "earth_mars_flat.toml"))
    angle, out_of_plane = _thrust_angles(s)
    assert np.isfinite(angle).any() and np.nanmax(np.abs(angle)) <= 90.0
    assert np.nanmax(np.abs(out_of_plane)) == 0.0  # planar
