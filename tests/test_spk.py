"""A user's own SPK kernel as the planets' ephemeris (``ephemeris = "spk"``, ``ephemeris_kernel``).

The tests write a real SPK file (DAF format, Chebyshev type-2 segments: what JPL's planetary kernels
hold) with the writer below: the Sun, the Earth-Moon barycentre and Mars' barycentre relative to the
solar-system barycentre, fitted to the packaged DE421. jplephem reads it back through the package's
reader, so a problem solved on the kernel must agree with the same problem solved on DE421 to the
fit's error (metres), and the replay must meet it.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro.ephemeris import jd_from_iso
from esail_opt.errors import ProblemError
from esail_opt.ocp.problem import Problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
jplephem = pytest.importorskip("jplephem", reason="jplephem is not installed (pip install esail_opt[jpl])")
pytest.importorskip("de421", reason="de421 is not installed (pip install esail_opt[jpl])")

J2000_JD = 2451545.0
DAY_S = 86400.0
RECORD_BYTES = 1024
WORDS_PER_RECORD = RECORD_BYTES // 8
FILE_RECORD = struct.Struct("<8sII60sIII8s603s28s297s")  # the DAF file record, little-endian IEEE
NAIF_SSB, NAIF_EMB, NAIF_MARS, NAIF_SUN = 0, 3, 4, 10
FRAME_J2000 = 1  # NAIF's code of the ICRF/J2000 equatorial frame
SPK_TYPE_CHEBYSHEV = 2
# (target, de421 series name, interval days, Chebyshev degree): fitted to well under a metre
BODIES = ((NAIF_SUN, "sun", 32.0, 11), (NAIF_EMB, "earthmoon", 16.0, 13), (NAIF_MARS, "mars", 16.0, 11))


def _type2_segment(series, first_jd: float, n: int, days: float, degree: int) -> np.ndarray:
    """Records [mid, radius, x coefficients, y, z] (seconds, km) of ``n`` intervals and the trailer."""
    nodes = np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))  # Chebyshev nodes on [-1, 1]
    records = []
    for k in range(n):
        mid_jd = first_jd + (k + 0.5) * days
        position = series(mid_jd + nodes * days / 2.0)  # (3, degree + 1), km
        coefficients = [np.polynomial.chebyshev.chebfit(nodes, position[i], degree) for i in range(3)]
        records.append(np.concatenate([[(mid_jd - J2000_JD) * DAY_S, days / 2.0 * DAY_S], *coefficients]))
    trailer = [(first_jd - J2000_JD) * DAY_S, days * DAY_S, 2 + 3 * (degree + 1), n]
    return np.concatenate([np.ravel(records), trailer])


def write_kernel(path: Path, first_jd: float, last_jd: float, bodies=BODIES) -> None:
    """Write an SPK kernel of ``bodies`` relative to the solar-system barycentre over [first_jd, last_jd]."""
    from jplephem.daf import DAF, FTPSTR

    from esail_opt.astro.jpl import _ephemeris

    eph = _ephemeris()  # the packaged DE421
    with open(path, "w+b") as f:
        free = 3 * WORDS_PER_RECORD + 1  # after the file record, one summary record and one name record
        f.write(
            FILE_RECORD.pack(
                b"DAF/SPK ",
                2,
                6,
                b"esail_opt test kernel".ljust(60),
                2,
                2,
                free,
                b"LTL-IEEE",
                b"\0" * 603,
                FTPSTR,
                b"\0" * 297,
            )
        )
        f.write(b"\0" * RECORD_BYTES + b" " * RECORD_BYTES)
        daf = DAF(f)
        for target, name, days, degree in bodies:
            n = int(np.ceil((last_jd - first_jd) / days))
            data = _type2_segment(lambda jd, s=name: eph.position(s, jd), first_jd, n, days, degree)
            start_s, end_s = (first_jd - J2000_JD) * DAY_S, (first_jd + n * days - J2000_JD) * DAY_S
            daf.add_array(
                f"{name} test".encode(), (start_s, end_s, target, NAIF_SSB, FRAME_J2000, SPK_TYPE_CHEBYSHEV), data
            )


@pytest.fixture(scope="module")
def kernel(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("spk") / "earth_mars_2030_2047.bsp"
    write_kernel(path, jd_from_iso("2030-01-01"), jd_from_iso("2047-01-01"))
    return path


def test_the_kernel_reproduces_de421_heliocentric_states(kernel):
    from esail_opt.astro import jpl

    jd = jd_from_iso("2031-01-01") + np.linspace(0.0, 5000.0, 401)
    for planet in ("earth", "mars"):
        r_spk, v_spk = jpl.planet_state(planet, jd, str(kernel))
        r_de, v_de = jpl.planet_state(planet, jd)
        assert np.abs(r_spk - r_de).max() < 1.0  # m: the fit's error (measured 0.60 Earth, 0.76 Mars)
        assert np.abs(v_spk - v_de).max() < 1e-4  # m/s (measured 7e-6, 6e-5)


def test_earth_mars_3d_on_the_kernel_solves_as_on_de421_and_replays(kernel):
    from esail_opt.nav.io import load_plan, save_plan
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.nav.propagate import replay
    from esail_opt.ocp.solve import solve

    on_de421 = solve(Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['ephemeris="de421"']))
    problem = Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['ephemeris="spk"', f'ephemeris_kernel="{kernel}"'])
    on_kernel = solve(problem)
    assert on_kernel.status == "solved" and on_kernel.max_violation < 1e-6
    assert on_kernel.tf_days == pytest.approx(on_de421.tf_days, abs=1e-3)
    assert on_kernel.departure_offset_days == pytest.approx(on_de421.departure_offset_days, abs=1e-2)
    plan = plan_from_solution(on_kernel)
    assert plan.target == {"kind": "planet", "name": "mars", "ephemeris": "spk", "kernel": str(kernel)}
    path = save_plan(plan, kernel.parent / "plan.json")
    r = replay(load_plan(path))
    assert r.miss_position_km < 100.0, r.summary()


def test_a_relative_kernel_path_is_read_beside_the_problem_file_then_in_the_current_folder(kernel, monkeypatch):
    text = (PROBLEMS / "earth_mars_3d.toml").read_text()
    problem_file = kernel.parent / "mine.toml"
    problem_file.write_text(f'ephemeris = "spk"\nephemeris_kernel = "{kernel.name}"\n' + text)
    assert Problem.from_file(problem_file).ephemeris_source == str(kernel)
    monkeypatch.chdir(kernel.parent)  # a shipped problem (no kernel beside it) with --set: the current folder
    shipped = Problem.from_file(
        PROBLEMS / "earth_mars_3d.toml", ['ephemeris="spk"', f'ephemeris_kernel="{kernel.name}"']
    )
    assert shipped.ephemeris_source == str(kernel)


def test_a_kernel_too_short_for_the_problem_is_refused_with_its_span(kernel):
    with pytest.raises(
        ProblemError,
        match=r"ephemeris = 'spk' covers 2030-01-01 .. 2047-01-\d\d for earth, but this "
        r"problem's dates reach 2030-09-01 .. 2056-04-22",
    ):
        Problem.from_file(
            PROBLEMS / "earth_mars_3d.toml",
            ['ephemeris="spk"', f'ephemeris_kernel="{kernel}"', "solver.max_tf_days=9000"],
        )


def test_a_kernel_without_the_target_planet_names_what_it_holds(kernel):
    with pytest.raises(
        ProblemError, match=r"holds no segment of jupiter \(NAIF 5, its barycentre\); it holds NAIF 3, 4, 10"
    ):
        Problem.from_file(
            PROBLEMS / "earth_mars_3d.toml",
            ['ephemeris="spk"', f'ephemeris_kernel="{kernel}"', 'arrival.body="jupiter"'],
        )


@pytest.mark.parametrize(
    "overrides, message",
    [
        (['ephemeris="spk"'], r"ephemeris = 'spk' needs ephemeris_kernel, the path of an SPK kernel"),
        (
            ['ephemeris="spk"', 'ephemeris_kernel="/nonexistent/de440s.bsp"'],
            r"ephemeris_kernel = '/nonexistent/de440s.bsp': file not found",
        ),
        (['ephemeris_kernel="de440s.bsp"'], r"ephemeris_kernel = 'de440s.bsp' applies to ephemeris = 'spk' only"),
    ],
)
def test_bad_kernel_settings_are_refused_by_name(overrides, message):
    with pytest.raises(ProblemError, match=message):
        Problem.from_file(PROBLEMS / "earth_mars_3d.toml", overrides)


def test_a_file_that_is_not_a_kernel_is_refused_by_name(tmp_path):
    bad = tmp_path / "not_a_kernel.bsp"
    bad.write_bytes(b"SPICE? no: " + b"x" * 2000)
    with pytest.raises(ProblemError, match=r"not_a_kernel.bsp': not an SPK kernel jplephem can read"):
        Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['ephemeris="spk"', f'ephemeris_kernel="{bad}"'])


def test_a_plan_on_a_kernel_that_is_gone_says_which_file(kernel, tmp_path):
    import shutil

    from esail_opt.nav.io import load_plan, save_plan
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.nav.propagate import replay
    from esail_opt.ocp.solve import solve

    moved = tmp_path / "moved.bsp"
    shutil.copy(kernel, moved)
    problem = Problem.from_file(
        PROBLEMS / "earth_mars_3d.toml", ['ephemeris="spk"', f'ephemeris_kernel="{moved}"', "solver.max_tf_days=1500"]
    )
    plan = plan_from_solution(solve(problem))
    save_plan(plan, tmp_path / "plan.json")
    moved.unlink()
    with pytest.raises(ProblemError, match=r"moved.bsp': file not found"):
        replay(load_plan(tmp_path / "plan.json"))
