"""A small body from the user's own SPK kernel (``arrival.kind = "spk_body"``), read by SPICE (spiceypy).

The kernel is written here by SPICE's own writer (a type-13 Hermite segment, heliocentric, ECLIPJ2000)
from the catalogue's elements of Apophis sampled daily, so the kernel and the catalogue describe one
orbit: the kernel's states must reproduce the elements' to the interpolation's error (millimetres), the
optimizer's spline the kernel's, and a rendezvous solved on the kernel must equal the same rendezvous
solved on the catalogue elements, and replay against the kernel within the tolerance.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro.ephemeris import jd_from_iso
from esail_opt.astro.small_bodies import find_small_body
from esail_opt.errors import PlanError, ProblemError
from esail_opt.nav.io import load_plan, save_plan
from esail_opt.nav.propagate import replay
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.problem import Problem

spiceypy = pytest.importorskip("spiceypy", reason="spiceypy is not installed (pip install esail_opt[spice])")

APOPHIS_NAIF = 2099942
J2000_JD = 2451545.0
DAY_S = 86400.0
COVERAGE = ("2029-06-01", "2033-06-01")
HERMITE_DEGREE = 7
LAUNCH = "2030-07-19"  # the best departure of apophis_rendezvous's 2030 window, fixed here


@pytest.fixture(scope="module")
def kernel(tmp_path_factory) -> Path:
    elements = find_small_body("apophis").elements()
    jd = np.arange(jd_from_iso(COVERAGE[0]), jd_from_iso(COVERAGE[1]), 1.0)
    states_km = np.array([np.concatenate(elements.state(d)) for d in jd]) / 1e3
    et = (jd - J2000_JD) * DAY_S
    path = tmp_path_factory.mktemp("spk") / "apophis.bsp"
    handle = spiceypy.spkopn(str(path), "esail_opt test", 0)
    spiceypy.spkw13(
        handle, APOPHIS_NAIF, 10, "ECLIPJ2000", et[0], et[-1], "apophis", HERMITE_DEGREE, jd.size, states_km, et
    )
    spiceypy.spkcls(handle)
    return path


def _rendezvous(arrival: dict, source: str = "apophis_rendezvous_fixed_date") -> Problem:
    return Problem.from_dict(
        {
            "name": "apophis_fixed_date",
            "frame": "3d",
            "departure": {"kind": "body", "body": "earth", "date": LAUNCH},
            "arrival": arrival,
            "sail": {
                "law": "cone",
                "characteristic_acceleration_mm_s2": 1.0,
                "radial_exponent": 1.0,
                "max_cone_angle_deg": 35.0,
            },
            "coasting": {"allowed": True},
            "solver": {"transcription": "radau", "segments": 30, "search": "single"},
        },
        source,
    )


def _spk_arrival(kernel: Path, **changes) -> dict:
    return {**{"kind": "spk_body", "kernel": str(kernel), "naif_id": APOPHIS_NAIF, "body": "apophis"}, **changes}


def test_the_kernel_and_the_optimizers_spline_reproduce_the_elements_states(kernel):
    from esail_opt.astro.spice_kernel import kernel_body

    elements = find_small_body("apophis").elements()
    body = kernel_body(str(kernel), APOPHIS_NAIF)
    first, last = jd_from_iso(COVERAGE[0]), jd_from_iso(COVERAGE[1]) - 1.0
    assert body.coverage_jd == pytest.approx((first, last), abs=1e-9)
    dates = np.linspace(first + 40.3, last - 40.7, 23)  # between the kernel's samples
    r, v = body.state(dates)
    r0, v0 = np.array([elements.state(d)[0] for d in dates]).T, np.array([elements.state(d)[1] for d in dates]).T
    assert np.max(np.linalg.norm(r - r0, axis=0)) < 1.0  # m: a degree-7 Hermite fit of daily states
    assert np.max(np.linalg.norm(v - v0, axis=0)) < 1e-6  # m/s
    spline = body.state_function(first + 50.0, last - 50.0)
    rs = np.column_stack([np.array(spline(d)[0]).ravel() for d in dates])
    vs = np.column_stack([np.array(spline(d)[1]).ravel() for d in dates])
    assert np.max(np.linalg.norm(rs - r, axis=0)) < 1.0
    assert np.max(np.linalg.norm(vs - v, axis=0)) < 1e-5
    osculating = body.elements(elements.epoch_jd + 1500.0)
    assert osculating.semi_major_axis_m == pytest.approx(elements.semi_major_axis_m, rel=1e-9)
    assert osculating.eccentricity == pytest.approx(elements.eccentricity, abs=1e-9)
    assert osculating.inclination_rad == pytest.approx(elements.inclination_rad, abs=1e-9)


def test_a_rendezvous_on_the_kernel_equals_the_one_on_the_catalogue_elements_and_replays(kernel, tmp_path):
    on_kernel = solve_verified(_rendezvous(_spk_arrival(kernel)))
    on_elements = solve_verified(_rendezvous({"kind": "body", "body": "apophis"}))
    assert on_kernel.verified and on_elements.verified
    assert on_kernel.solution.tf_days == pytest.approx(on_elements.solution.tf_days, rel=1e-6)
    target = on_kernel.plan.target
    assert target == {"kind": "spk_body", "name": "apophis", "kernel": str(kernel.resolve()), "naif_id": APOPHIS_NAIF}
    plan = load_plan(save_plan(on_kernel.plan, tmp_path / "plan.json"))
    flown = replay(plan)
    jd = plan.epoch_jd + flown.times_s[-1] / DAY_S
    r, v = find_small_body("apophis").elements().state(jd)
    miss_km = np.linalg.norm(flown.states[:3, -1] - r) / 1e3
    assert miss_km <= 100.0  # the default tolerance, measured against the orbit itself
    assert miss_km == pytest.approx(on_kernel.summary()["replay_miss_position_km"], abs=0.01)


def test_an_spk_body_gets_the_catalogues_size_by_its_name(kernel):
    from esail_opt.ocp.endpoints.kernel_body import KernelBody

    body = KernelBody.body({"kind": "spk_body", "name": "apophis", "kernel": str(kernel), "naif_id": APOPHIS_NAIF})
    assert body is not None and body.radius_m == pytest.approx(find_small_body("apophis").radius_m)
    assert KernelBody.body({"kind": "spk_body", "name": "my rock", "kernel": str(kernel), "naif_id": 1}) is None


def test_a_relative_kernel_path_is_read_beside_the_problem_file(kernel, tmp_path):
    problem_file = kernel.parent / "apophis.toml"
    problem_file.write_text(
        f'name = "apophis"\nframe = "3d"\n[departure]\nkind = "body"\nbody = "earth"\ndate = "{LAUNCH}"\n'
        f'[arrival]\nkind = "spk_body"\nkernel = "{kernel.name}"\nnaif_id = {APOPHIS_NAIF}\n'
        '[sail]\nlaw = "cone"\ncharacteristic_acceleration_mm_s2 = 1.0\n'
    )
    problem = Problem.from_file(problem_file)
    assert problem.endpoint("arrival").kernel == str(kernel.resolve())


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"kernel": "no_such_file.bsp"}, r"arrival: kernel = '.*no_such_file\.bsp': file not found"),
        ({"naif_id": 2000433}, rf"holds no segment of naif_id = 2000433; it holds NAIF {APOPHIS_NAIF}"),
        ({"naif_id": -3}, r"arrival\.naif_id = -3 is out of range; allowed: a body's NAIF code in \[1, "),
        ({"naif_id": 2.5}, r"arrival\.naif_id = 2\.5 must be an integer"),
        ({"kernel": ""}, r"arrival\.kernel is empty; allowed: the path of an SPK kernel file"),
        ({"kernel": "."}, r"arrival: kernel = '.*' is a folder; allowed: the path of an SPK kernel file"),
    ],
)
def test_bad_spk_body_settings_are_refused_by_name(kernel, changes, message):
    with pytest.raises(ProblemError, match=message):
        _rendezvous(_spk_arrival(kernel) | changes)


def test_a_departure_outside_the_kernels_coverage_is_refused_with_its_span(kernel):
    problem = {"departure": {"kind": "body", "body": "earth", "date": "2035-01-01"}}
    data = _rendezvous(_spk_arrival(kernel)).to_dict()
    data.update(problem)
    with pytest.raises(
        ProblemError, match=r"the departure date 2035-01-01.* is outside kernel = .*\(2029-06-01 \.\. 2033-05-31\)"
    ):
        Problem.from_dict(data, "late")


def test_a_file_that_is_not_a_kernel_is_refused_with_spices_reason(tmp_path):
    bad = tmp_path / "notes.bsp"
    bad.write_text("not a kernel\n")
    with pytest.raises(ProblemError, match=r"not an SPK kernel SPICE can read \(SPICE\(INVALIDARCHTYPE\)"):
        _rendezvous(_spk_arrival(bad))


def test_a_plan_whose_kernel_is_gone_or_whose_code_is_bad_says_which(kernel, tmp_path):
    from esail_opt.ocp.endpoints.kernel_body import KernelBody

    gone = {"kind": "spk_body", "name": "apophis", "kernel": str(tmp_path / "gone.bsp"), "naif_id": APOPHIS_NAIF}
    with pytest.raises(PlanError, match=r"gone\.bsp'?: file not found"):
        KernelBody.target_state(gone, jd_from_iso(LAUNCH), 0.0)
    outside = {**gone, "kernel": str(kernel)}
    with pytest.raises(PlanError, match=r"is outside kernel = .* for NAIF 2099942"):
        KernelBody.target_state(outside, jd_from_iso("2040-01-01"), 0.0)


def test_a_kernel_of_the_body_about_another_centre_than_the_sun_is_refused(tmp_path):
    """A segment relative to the solar-system barycentre (NAIF 0) needs the Sun's segment too; without it the
    body's heliocentric state cannot be formed, and the message says what kernel is needed."""
    elements = find_small_body("apophis").elements()
    jd = np.arange(jd_from_iso("2030-01-01"), jd_from_iso("2030-03-01"), 1.0)
    states_km = np.array([np.concatenate(elements.state(d)) for d in jd]) / 1e3
    et = (jd - J2000_JD) * DAY_S
    path = tmp_path / "about_the_barycentre.bsp"
    handle = spiceypy.spkopn(str(path), "esail_opt test", 0)
    spiceypy.spkw13(handle, 2000433, 0, "ECLIPJ2000", et[0], et[-1], "eros", HERMITE_DEGREE, jd.size, states_km, et)
    spiceypy.spkcls(handle)
    with pytest.raises(
        ProblemError, match=r"NAIF 2000433 does not reach the Sun \(NAIF 10\) in it .*relative to the Sun"
    ):
        _rendezvous(_spk_arrival(path) | {"naif_id": 2000433, "body": "eros"}, "barycentric")
