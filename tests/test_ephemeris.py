"""The planets from Standish's mean elements and from JPL's DE421 (optional packages jplephem, de421)."""

from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.astro.ephemeris import jd_from_iso
from esail_opt.errors import ProblemError
from esail_opt.ocp.problem import Problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"

try:
    import de421  # noqa: F401
    import jplephem  # noqa: F401

    HAVE_JPL = True
except ImportError:
    HAVE_JPL = False
needs_jpl = pytest.mark.skipif(not HAVE_JPL, reason="jplephem and de421 are not installed (pip install esail_opt[jpl])")


@needs_jpl
def test_de421_coverage_constant_matches_the_package():
    from esail_opt.astro import jpl

    eph = jpl._ephemeris()
    assert (eph.jalpha, eph.jomega) == jpl.COVERAGE_JD


@needs_jpl
def test_de421_at_j2000_matches_the_rounded_positions_of_test_solve():
    # the heliocentric ecliptic J2000 positions at JD 2451545.0 that tests/test_solve.py checks Standish
    # against (JPL Horizons, rounded to 1e-4 au); DE421 meets them to their rounding (Earth: the
    # Earth-Moon barycentre, within 3e-5 au of the geocentre)
    from esail_opt.astro import jpl
    from esail_opt.units import AU_M

    earth, v = jpl.planet_state("earth", 2451545.0)
    mars, _ = jpl.planet_state("mars", 2451545.0)
    np.testing.assert_allclose(earth / AU_M, [-0.1771, 0.9672, 0.0], atol=1e-4)
    np.testing.assert_allclose(mars / AU_M, [1.3907, -0.0134, -0.0345], atol=1e-4)
    assert np.linalg.norm(v) == pytest.approx(30.29e3, rel=2e-3)


@needs_jpl
@pytest.mark.parametrize(
    "name, bound_km",
    [
        # Standish's Table 1 (1800-2050) gives for the EM barycentre 20" in longitude, 8" in latitude and
        # 6000 km in distance, for Mars 40", 2" and 25000 km: errors of order 10^4 km (Earth) to 10^5 km (Mars).
        # Measured every 30 days over 1950-2050: Earth 16 335 km (1978-05-04; longitude 22" at most, rms 8.5"),
        # Mars 101 691 km (2005-06-11; longitude 101" at most, rms 30", distance 38 000 km at most). The bounds
        # are a little above the measured values. (Mars' worst longitude error is about 2.5 times the table's
        # typical 40"; its rms is within it.)
        ("earth", 18_000.0),
        ("mars", 110_000.0),
    ],
)
def test_standish_against_de421_1950_to_2050(name, bound_km):
    from esail_opt.astro import ephemeris, jpl

    jd = np.arange(jd_from_iso("1950-01-01"), jd_from_iso("2050-01-01"), 30.0)
    r_jpl, v_jpl = jpl.planet_state(name, jd)
    standish = [ephemeris.planet_state(name, j) for j in jd]
    r_std = np.array([np.asarray(s[0], dtype=float) for s in standish]).T
    v_std = np.array([np.asarray(s[1], dtype=float) for s in standish]).T
    dr_km = np.linalg.norm(r_jpl - r_std, axis=0) / 1e3
    dv = np.linalg.norm(v_jpl - v_std, axis=0)
    assert dr_km.max() < bound_km
    assert dr_km.max() > 0.5 * bound_km  # the comparison sees the mean elements' error, not a frame error
    assert dv.max() < 10.0  # m/s (measured: Earth 2.2, Mars 8.4)


@needs_jpl
@pytest.mark.parametrize("name", ["mercury", "earth", "mars", "jupiter"])
def test_symbolic_de421_matches_jplephem_over_a_transfer_span(name):
    from esail_opt.astro import jpl
    from esail_opt.astro.symbolic_ephemeris import planet_state_function

    jd0 = jd_from_iso("2030-09-01")
    span = (jd0, jd0 + 365.0 + 1200.0)  # a departure window and a long transfer
    fn = planet_state_function(name, jd0, "de421", span)
    days = np.linspace(0.0, span[1] - jd0, 997)
    x = np.array(fn.map(days.size)(days / CANONICAL.time_days))
    r, v = jpl.planet_state(name, jd0 + days)
    dr_km = np.abs(x[:3] * CANONICAL.length_m - r).max() / 1e3
    dv_mm_s = np.abs(x[3:] * CANONICAL.speed_m_s - v).max() * 1e3
    assert dr_km < 1e-3 and dv_mm_s < 0.1  # required < 1 km and < 1 mm/s; measured metres and hundredths of mm/s


@needs_jpl
def test_de421_velocity_is_the_derivative_of_the_position():
    import casadi as ca

    from esail_opt.astro.symbolic_ephemeris import planet_state_function

    jd0 = jd_from_iso("2031-01-01")
    fn = planet_state_function("mars", jd0, "de421", (jd0, jd0 + 800.0))
    t = ca.SX.sym("t")
    x = fn(t)
    d = ca.Function("d", [t], [ca.jacobian(x[:3], t) - x[3:]])
    assert max(abs(float(v)) for t_tu in (0.3, 2.0, 7.5) for v in d(t_tu).full().ravel()) < 1e-12


def test_ephemeris_key_is_validated():
    with pytest.raises(ProblemError, match=r"ephemeris = 'de430' is not allowed; choose one of: standish, de421"):
        Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['ephemeris="de430"'])
    assert Problem.from_file(PROBLEMS / "earth_mars_3d.toml").ephemeris == "standish"


def test_de421_without_the_packages_says_what_to_install(monkeypatch):
    from esail_opt.astro import jpl

    monkeypatch.setattr(jpl, "available", lambda: False)
    with pytest.raises(
        ProblemError,
        match=r"ephemeris = 'de421' needs the optional packages.*install esail_opt\[jpl\] \(jplephem, de421\)",
    ):
        Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['ephemeris="de421"'])


@needs_jpl
def test_de421_dates_outside_its_coverage_are_refused():
    with pytest.raises(ProblemError, match=r"ephemeris = 'de421' covers 1899-12-04 .. 2200-02-01.*solver.max_tf_days"):
        Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['ephemeris="de421"', 'departure.date="2195-01-01"'])


def test_old_plans_without_the_ephemeris_field_mean_standish():
    from esail_opt.astro.ephemeris import planet_state
    from esail_opt.nav.target import target_state

    x_old = target_state({"kind": "planet", "name": "mars"}, 2462745.5, 86400.0)
    r, v = planet_state("mars", 2462746.5)
    np.testing.assert_allclose(x_old, np.concatenate([r, v]))
    np.testing.assert_allclose(
        target_state({"kind": "planet", "name": "mars", "ephemeris": "standish"}, 2462745.5, 86400.0), x_old
    )


@needs_jpl
def test_earth_mars_3d_with_de421_solves_and_its_plan_replays_on_de421():
    from esail_opt.astro.ephemeris import iso_from_jd
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.nav.propagate import replay
    from esail_opt.ocp.solve import solve

    std = solve(Problem.from_file(PROBLEMS / "earth_mars_3d.toml"))
    problem = Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['ephemeris="de421"'])
    jpl = solve(problem)
    assert jpl.status == "solved" and jpl.max_violation < 1e-6
    plan = plan_from_solution(jpl)
    assert plan.target == {"kind": "planet", "name": "mars", "ephemeris": "de421"}
    r = replay(plan)
    assert r.miss_position_km < 100.0, r.summary()
    # measured: t_f 528.77 d (Standish 528.73 d), departure 2031-03-22T07:26 (Standish 06:51, 202.31 d vs
    # 202.29 d into the window), arrival states 121 900 km and 12.3 m/s apart (Mars' Standish error there)
    assert jpl.tf_days == pytest.approx(std.tf_days, abs=2.0)
    assert jpl.departure_offset_days == pytest.approx(std.departure_offset_days, abs=5.0)
    assert iso_from_jd(plan.epoch_jd)[:7] == "2031-03"
    arrival = problem.endpoint("arrival")
    t_arr = (jpl.departure_offset_days + jpl.tf_days) / CANONICAL.time_days
    final = jpl.cartesian(jpl.phases[-1].states[:, -1:])[:, 0]
    from esail_opt.astro import jpl as de421

    r_true, _ = de421.planet_state("mars", plan.epoch_jd + jpl.tf_days)  # the plan's epoch is the departure
    assert np.linalg.norm(final[:3] - arrival.state_at(t_arr)[:3]) * CANONICAL.length_m / 1e3 < 1.0
    assert np.linalg.norm(final[:3] * CANONICAL.length_m - r_true) / 1e3 < 1.0
    final_std = std.cartesian(std.phases[-1].states[:, -1:])[:, 0]
    gap_km = np.linalg.norm(final[:3] - final_std[:3]) * CANONICAL.length_m / 1e3
    assert 3e4 < gap_km < 3e5
