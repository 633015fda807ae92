"""Problems built in Python section by section, and problems written back to TOML."""

import tomllib

import pytest

import esail_opt as es
from esail_opt.errors import ProblemError
from esail_opt.ocp.catalog import shipped_problems
from esail_opt.ocp.problem import Problem


@pytest.mark.parametrize("path", shipped_problems(), ids=lambda p: p.stem)
def test_every_shipped_problem_reads_back_from_its_toml_text(path):
    problem = Problem.from_file(path)
    again = Problem.from_dict(tomllib.loads(problem.to_toml()), source="written")
    assert again.to_dict() == problem.to_dict()


def test_a_written_problem_file_is_what_the_command_reads(tmp_path):
    problem = es.load_problem("earth_mars", ["solver.segments=33", "sail.characteristic_acceleration_mm_s2=0.75"])
    path = problem.write_toml(tmp_path / "p.toml")
    read = Problem.from_file(path)
    assert read.solver.segments == 33 and read.sail.characteristic_acceleration_mm_s2 == 0.75
    assert read.to_dict() == problem.to_dict()


def _venus():
    return (
        es.ProblemBuilder("venus", description="a test transfer")
        .departure("circular", radius_au=1.0)
        .arrival("circular", radius_au=0.723)
        .sail("cone", characteristic_acceleration_mm_s2=1.5)
    )


def test_the_builder_gives_the_problem_the_same_file_gives(tmp_path):
    built = _venus().solver(segments=30).build()
    (tmp_path / "venus.toml").write_text(
        'name = "venus"\ndescription = "a test transfer"\n'
        '[departure]\nkind = "circular"\nradius_au = 1.0\n'
        '[arrival]\nkind = "circular"\nradius_au = 0.723\n'
        '[sail]\nlaw = "cone"\ncharacteristic_acceleration_mm_s2 = 1.5\n'
        "[solver]\nsegments = 30\n"
    )
    assert built.to_dict() == Problem.from_file(tmp_path / "venus.toml").to_dict()


@pytest.mark.parametrize(
    "step, message",
    [
        (
            lambda b: b.departure("circle", radius_au=1.0),
            "departure.kind = 'circle' is not allowed; choose one of: circular",
        ),
        (
            lambda b: b.departure("circular", radius_au=-1.0),
            "departure.radius_au = -1.0 is out of range; allowed: [0.05",
        ),
        (lambda b: b.departure("circular", radius_au=1.0, body="mars"), "departure.body = 'mars' does not apply"),
        (lambda b: b.departure("body", body="mars"), "departure.kind = 'body' needs frame = '3d'"),
        (lambda b: b.sail("conical", characteristic_acceleration_mm_s2=1.0), "sail.law = 'conical' is not allowed"),
        (lambda b: b.sail("cone", characteristic_acceleration_mm_s2="fast"), "must be a finite number"),
        (lambda b: b.sail("cone"), "sail.characteristic_acceleration_mm_s2 is required"),
        (lambda b: b.solver(segments=0), "solver.segments = 0 is out of range; allowed: [4, 2000]"),
        (lambda b: b.solver(segmentz=40), "unknown key 'solver.segmentz'"),
        (lambda b: b.objective("shortest"), "objective.kind = 'shortest'"),
    ],
)
def test_each_section_is_refused_by_name_the_moment_it_is_given(step, message):
    with pytest.raises(ProblemError, match=r"ProblemBuilder\('x'\)") as err:
        step(es.ProblemBuilder("x"))
    assert message in str(err.value)


def test_build_checks_the_sections_against_one_another():
    with pytest.raises(ProblemError, match=r"\[arrival\] is required"):
        es.ProblemBuilder("x").departure("circular", radius_au=1.0).sail(
            "cone", characteristic_acceleration_mm_s2=1
        ).build()
    with pytest.raises(ProblemError, match="sail.cutoff_date = '2031-01-01' needs a dated departure"):
        _venus().sail("cone", characteristic_acceleration_mm_s2=1.5, cutoff_date="2031-01-01").build()


def test_a_value_toml_cannot_hold_is_refused_by_name():
    from esail_opt.ocp.toml_text import toml_text

    with pytest.raises(ProblemError, match=r"sail.x = nan: TOML problem files hold finite numbers only"):
        toml_text({"sail": {"x": float("nan")}})
    with pytest.raises(ProblemError, match="a set cannot be written"):
        toml_text({"sail": {"x": {1, 2}}})


def test_text_with_quotes_and_unicode_survives_the_round_trip():
    problem = _venus().build()
    data = problem.to_dict()
    data["description"] = 'Erdbahn "nach" Venus \\ über 0.723 au'
    text = Problem.from_dict(data).to_toml()
    assert tomllib.loads(text)["description"] == data["description"]


def test_import_esail_opt_stays_light():
    import subprocess
    import sys

    code = "import sys, esail_opt; print(sorted(m for m in ('casadi', 'scipy', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    with pytest.raises(AttributeError, match="has no attribute 'solv'"):
        es.solv  # noqa: B018
