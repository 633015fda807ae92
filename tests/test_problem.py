"""Problem files: schema, validation errors that name the file and key, command-line overrides."""

from pathlib import Path

import pytest

from esail_opt.errors import ProblemError
from esail_opt.ocp.problem import Problem

PROBLEMS = sorted(Path(__file__).resolve().parents[1].joinpath("problems").glob("*.toml"))


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.stem)
def test_shipped_problem_files_load_and_are_documented(path):
    problem = Problem.from_file(path)
    assert problem.name == path.stem
    assert problem.description
    assert path.read_text().lstrip().startswith("#"), "each shipped problem opens with a comment describing it"


def _write(tmp_path, text):
    f = tmp_path / "p.toml"
    f.write_text(text)
    return f


def test_unknown_key_names_file_section_and_key(tmp_path):
    f = _write(tmp_path, '[sail]\nlaw = "cone"\ncharacteristic_accel = 0.5\n')
    with pytest.raises(
        ProblemError,
        match=r"p\.toml: unknown key 'sail\.characteristic_accel'; allowed keys in \[sail\]: law, characteristic_acceleration_mm_s2",
    ):
        Problem.from_file(f)


def test_bad_choice_names_value_and_allowed(tmp_path):
    f = _write(tmp_path, '[sail]\nlaw = "photon"\n')
    with pytest.raises(
        ProblemError, match=r"sail\.law = 'photon' is not allowed; choose one of: cone, flat, shaped, coned"
    ):
        Problem.from_file(f)


def test_out_of_range_value_names_key_value_and_range(tmp_path):
    f = _write(tmp_path, "[sail]\ncharacteristic_acceleration_mm_s2 = -0.5\n")
    with pytest.raises(
        ProblemError,
        match=r"sail\.characteristic_acceleration_mm_s2 = -0\.5 is out of range; allowed: \(0\.001, 100\.0\]",
    ):
        Problem.from_file(f)


def test_wrong_type_and_malformed_toml(tmp_path):
    with pytest.raises(ProblemError, match=r"solver\.segments = 'many' must be an integer"):
        Problem.from_file(_write(tmp_path, '[solver]\nsegments = "many"\n'))
    with pytest.raises(ProblemError, match=r"p\.toml: not valid TOML"):
        Problem.from_file(_write(tmp_path, "[sail\nlaw = 1\n"))
    with pytest.raises(ProblemError, match="problem file not found"):
        Problem.from_file(tmp_path / "missing.toml")


def test_planar_frame_refuses_ephemeris_endpoints(tmp_path):
    f = _write(tmp_path, 'frame = "planar"\n[arrival]\nkind = "body"\nbody = "mars"\n')
    with pytest.raises(ProblemError, match=r"arrival\.kind = 'body' needs frame = '3d'"):
        Problem.from_file(f)


def test_overrides_change_keys_and_are_validated():
    base = PROBLEMS[0].parent / "earth_mars.toml"
    p = Problem.from_file(base, ["sail.characteristic_acceleration_mm_s2=1.0", 'solver.transcription="radau"'])
    assert p.sail.characteristic_acceleration_mm_s2 == 1.0 and p.solver.transcription == "radau"
    assert p.with_overrides(["solver.segments=12"]).solver.segments == 12
    with pytest.raises(ProblemError, match=r"unknown key 'solver\.nodes'"):
        Problem.from_file(base, ["solver.nodes=30"])
    with pytest.raises(ProblemError, match="must read section.key=value"):
        Problem.from_file(base, ["solver.segments"])
    with pytest.raises(ProblemError, match=r"solver\.transcription = 'trapezoid' is not allowed"):
        Problem.from_file(base, ["solver.transcription=trapezoid"])


def test_round_trip_through_dict():
    p = Problem.from_file(PROBLEMS[0].parent / "earth_mars_3d.toml")
    assert Problem.from_dict(p.to_dict(), source=p.source) == p
