"""Minimum-time transfers: the published Earth-Mars optimum, every shipped problem, failures, persistence."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import SolveError
from esail_opt.nav.io import load_plan, save_plan
from esail_opt.nav.plan import plan_from_solution
from esail_opt.nav.propagate import replay
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solution import Solution
from esail_opt.ocp.solve import solve

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
MAX_REPLAY_MISS_KM = 100.0  # the raw first-mesh optimum of every shipped problem, replayed


@pytest.fixture(scope="module")
def earth_mars():
    return solve(Problem.from_file(PROBLEMS / "earth_mars.toml"))


def test_earth_mars_reproduces_mengali_2008(earth_mars):
    # Mengali et al. (2008) via T&J (2009) Sec. 1: 587 days, thrust-coast-thrust, coast of about 88 days.
    s = earth_mars
    assert s.status == "solved" and s.ipopt_status == "Solve_Succeeded"
    assert s.tf_days == pytest.approx(587.0, abs=1.0)
    assert [p.kind for p in s.phases] == ["thrust", "coast", "thrust"]
    ((start, end),) = s.coast_arcs_days
    assert end - start == pytest.approx(88.0, abs=2.0)
    assert s.max_violation < 1e-6


def test_earth_mars_hermite_simpson_agrees_with_radau(earth_mars):
    assert earth_mars.transcription == "radau"
    s = solve(
        Problem.from_file(
            PROBLEMS / "earth_mars.toml", ['solver.transcription="hermite_simpson"', "solver.segments=40"]
        )
    )
    assert s.transcription == "hermite_simpson"
    assert s.tf_days == pytest.approx(earth_mars.tf_days, abs=0.01)
    assert s.coast_arcs_days[0][0] == pytest.approx(earth_mars.coast_arcs_days[0][0], abs=0.1)


def test_final_time_converges_with_the_mesh():
    tf = [
        solve(Problem.from_file(PROBLEMS / "earth_mars.toml", [f"solver.segments={n}"])).tf_days for n in (10, 20, 40)
    ]
    assert abs(tf[2] - tf[1]) < abs(tf[1] - tf[0]) and abs(tf[2] - tf[1]) < 0.01


def test_coast_phase_is_a_kepler_arc(earth_mars):
    from esail_opt.astro import kepler
    from esail_opt.astro.dynamics import polar_to_cartesian

    coast = next(p for p in earth_mars.phases if p.kind == "coast")
    xs = polar_to_cartesian(coast.states[:, [0, -1]])
    dt = (coast.t_end_days - coast.t_start_days) / CANONICAL.time_days
    r, v = kepler.propagate(xs[:3, 0], xs[3:, 0], dt, 1.0)
    assert np.max(np.abs(r - xs[:3, 1])) * CANONICAL.length_m < 50e3  # collocated coast within 50 km of Kepler


def test_save_load_round_trip_and_warm_start(earth_mars, tmp_path):
    earth_mars.save(tmp_path)
    loaded = Solution.load(tmp_path)
    assert loaded.tf_days == earth_mars.tf_days
    assert loaded.coast_arcs_days == earth_mars.coast_arcs_days
    np.testing.assert_array_equal(loaded.phases[1].states, earth_mars.phases[1].states)
    warm = solve(Problem.from_file(PROBLEMS / "earth_mars.toml", ["solver.segments=60"]), warm_start=loaded)
    assert warm.tf_days == pytest.approx(earth_mars.tf_days, abs=0.01)
    assert warm.iterations < earth_mars.iterations


def test_mesh_refinement_meets_its_tolerance():
    from esail_opt.ocp.mesh import segment_errors
    from esail_opt.ocp.model import build_model
    from esail_opt.ocp.transcription import HermiteSimpson

    p = Problem.from_file(
        PROBLEMS / "earth_mars.toml",
        ['solver.transcription="hermite_simpson"', "solver.segments=16", "solver.mesh_tol=1e-7"],
    )
    s = solve(p)
    model = build_model(p)
    from esail_opt.ocp.nlp import PhaseResult

    worst = 0.0
    for ph in s.phases:
        pr = PhaseResult(
            ph.kind,
            ph.mesh,
            0.0,
            (ph.t_end_days - ph.t_start_days) / CANONICAL.time_days,
            ph.state_tau,
            ph.control_tau,
            ph.states,
            ph.controls,
        )
        worst = max(worst, float(segment_errors(model, HermiteSimpson(), pr).max()))
    assert worst < 1e-7
    assert s.nodes > 17


@pytest.mark.parametrize("transcription", ["hermite_simpson", "radau"])
def test_the_local_error_estimate_is_an_adaptive_integration_of_each_segment(transcription):
    """The batched Runge-Kutta estimate of every segment's error against scipy's DOP853 (rtol 1e-12), segment by
    segment, each with its own control polynomial: on a coarse mesh (errors above 1e-8) they agree to 1e-11."""
    from scipy.integrate import solve_ivp

    from esail_opt.ocp.mesh import segment_errors
    from esail_opt.ocp.model import build_model
    from esail_opt.ocp.nlp import PhaseResult
    from esail_opt.ocp.transcription import make_transcription

    p = Problem.from_file(
        PROBLEMS / "earth_mars.toml", [f'solver.transcription="{transcription}"', "solver.segments=12"]
    )
    s = solve(p)
    model, scheme = build_model(p), make_transcription(transcription)
    for ph in s.phases:
        duration = (ph.t_end_days - ph.t_start_days) / CANONICAL.time_days
        pr = PhaseResult(ph.kind, ph.mesh, 0.0, duration, ph.state_tau, ph.control_tau, ph.states, ph.controls)
        estimate = segment_errors(model, scheme, pr)
        grid = scheme.grid(np.asarray(ph.mesh))
        f = model.dynamics(False, coast=ph.kind == "coast")
        for k in range(grid.segments):
            i0, i1 = grid.state_columns(k)
            points = ph.controls[:, grid.control_slice(k)] if ph.kind != "coast" else None

            def rhs(t, x, span=duration * grid.mesh[k], points=points, f=f):
                u = np.zeros(0) if points is None else points @ np.array(scheme.control_weights(t), dtype=float)
                return span * np.array(f(x, u)).ravel()

            end = solve_ivp(rhs, (0.0, 1.0), ph.states[:, i0], method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
            assert estimate[k] == pytest.approx(np.max(np.abs(end - ph.states[:, i1])), abs=1e-11)
        assert estimate.max() > 1e-8  # a coarse mesh: errors large enough for the comparison to say something


def test_infeasible_transfer_raises_solve_error_with_status_and_hint():
    p = Problem.from_file(
        PROBLEMS / "earth_mars.toml", ["sail.characteristic_acceleration_mm_s2=0.02", "solver.max_tf_days=400.0"]
    )
    with pytest.raises(SolveError, match=r"IPOPT did not converge \(status \w+.*hint:"):
        solve(p)


@pytest.mark.parametrize(
    "name, tf_range",
    [
        ("earth_mars_1mm", (300, 587)),
        ("earth_venus", (200, 500)),
        ("earth_mars_flat", (587, 900)),
        ("asteroid_rendezvous", (200, 1500)),
        ("earth_mars_3d", (400, 800)),
        pytest.param("outbound_100au", (20.5 * 365.25, 22.5 * 365.25), marks=pytest.mark.slow),
        ("earth_mercury_3d", (280, 380)),  # about 325 d; 6 s in the suite
        ("earth_jupiter", (2200, 2500)),  # about 2355 d; 5 s in the suite
    ],
)
def test_every_shipped_problem_solves_from_a_cold_start_and_its_plan_replays(name, tf_range, tmp_path):
    problem = Problem.from_file(PROBLEMS / f"{name}.toml")
    s = solve(problem)
    assert s.status == "solved" and s.max_violation < 1e-6
    if name != "outbound_100au":  # a Sun-distance arrival is judged by its date (test_nav's outbound test)
        # the plan written, read back and flown by the validating propagator meets the target
        r = replay(load_plan(save_plan(plan_from_solution(s), tmp_path / "plan.json")))
        assert r.miss_position_km < MAX_REPLAY_MISS_KM, r.summary()
    assert tf_range[0] < s.tf_days < tf_range[1]
    target = problem.endpoint("arrival")
    if target.moving:
        # the arrival state is the target's state at the arrival date (rendezvous)
        t_arr = (s.departure_offset_days + s.tf_days) / CANONICAL.time_days
        final = s.cartesian(s.phases[-1].states[:, -1:])[:, 0]
        miss_km = np.linalg.norm(final[:3] - target.state_at(t_arr)[:3]) * CANONICAL.length_m / 1e3
        assert miss_km < 1.0
    if problem.has_free_departure_date:
        assert 0.0 <= s.departure_offset_days <= problem.departure_window_days
    summary = s.summary()
    if problem.is_dated:  # the calendar dates a user books a launch by, consistent with the day counts
        from esail_opt.astro.ephemeris import jd_from_iso

        assert abs(jd_from_iso(summary["departure_date"]) - s.departure_jd) < 1.0 / 1440.0 + 1e-9
        assert abs(jd_from_iso(summary["arrival_date"]) - (s.departure_jd + s.tf_days)) < 1.0 / 1440.0 + 1e-9
    else:  # circle to circle: the times are not dates, and no date is printed
        assert "departure_date" not in summary and "arrival_date" not in summary
    if name == "outbound_100au":
        # the solar dive: the way out first brakes toward the Sun, down to the limit or near it (which
        # of the local optima 7656-7862 d the multistart reaches depends on the CasADi version: the
        # limit is active at the best ones, 0.01-0.03 au above it at others), and never below it
        _, r = s.sun_distance_au()
        assert problem.path.min_sun_distance_au - 1e-6 <= r.min() < 0.95


def test_cli_solve_json_and_out(tmp_path):
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "esail_opt.cli",
            "solve",
            str(PROBLEMS / "earth_mars.toml"),
            "--out",
            str(tmp_path),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    saved = json.loads((tmp_path / "solution.json").read_text())["summary"]
    for s in (out, saved):
        assert s["status"] == "solved" and abs(s["tf_days"] - 587.0) <= 1.0
        assert len(s["coast_arcs_days"]) == 1
        for key in ("iterations", "solve_seconds", "nodes", "transcription", "figures"):
            assert key in s
    assert all(Path(f).exists() for f in out["figures"])


def test_cli_reports_bad_problem_key_without_traceback(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[sail]\nlaw = "cone"\ncone_deg = 20\n')
    res = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "solve", str(f)], capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 2
    assert "unknown key 'sail.cone_deg'" in res.stderr and "Traceback" not in res.stderr


def test_cli_lists_shipped_problems():
    res = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "problems"], capture_output=True, text=True, timeout=120
    )
    names = [line.split()[0] for line in res.stdout.splitlines()]
    assert sorted(names) == sorted(p.stem for p in PROBLEMS.glob("*.toml"))


def test_ephemeris_matches_known_j2000_positions():
    # Heliocentric ecliptic J2000 positions at JD 2451545.0 (JPL Horizons, rounded): Earth and Mars.
    from esail_opt.astro.ephemeris import planet_state
    from esail_opt.units import AU_M

    earth, _ = planet_state("earth", 2451545.0)
    mars, _ = planet_state("mars", 2451545.0)
    np.testing.assert_allclose(earth / AU_M, [-0.1771, 0.9672, 0.0], atol=2e-3)
    np.testing.assert_allclose(mars / AU_M, [1.3907, -0.0134, -0.0345], atol=2e-3)


def test_continuation_in_the_acceleration_reaches_the_same_optimum(earth_mars):
    s = solve(Problem.from_file(PROBLEMS / "earth_mars.toml", ["solver.continuation_steps=2"]))
    assert s.tf_days == pytest.approx(earth_mars.tf_days, abs=0.01)
    assert s.problem.solver.continuation_steps == 2 and s.problem.sail.characteristic_acceleration_mm_s2 == 0.5
