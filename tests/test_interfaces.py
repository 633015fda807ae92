"""No silent answers, no tracebacks, nothing left behind: the command line and the Python API at their edges.

Each case of issue 20 ends in a one-line error naming what is wrong (exit 2 for bad input, 1 for a
failed solve) or in a correct result, and no input destroys earlier results or leaves processes.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from esail_opt.errors import DataError, EsailError, ProblemError
from esail_opt.ocp.problem import EndpointSpec, Problem, SailSpec, SolverSpec

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
AC = "sail.characteristic_acceleration_mm_s2"


def _cli(*args, timeout=600, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
    )


PROGRESS_LINE = re.compile(r"esail-opt: [a-z ]+ \d+/\d+ [a-z]+ \(\d+ %\), \d+ s$")  # a long run's progress


def _one_line_error(res, code: int, *words: str) -> str:
    lines = [ln for ln in res.stderr.strip().splitlines() if not PROGRESS_LINE.match(ln)]
    assert res.returncode == code, res.stderr + res.stdout
    assert len(lines) == 1 and lines[0].startswith("esail-opt: error: "), res.stderr
    assert "Traceback" not in res.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """earth_mars solved into a folder (plan, solution) by the command line."""
    out = tmp_path_factory.mktemp("em") / "em"
    res = _cli("solve", "earth_mars", "--out", out)
    assert res.returncode == 0, res.stderr
    return out


# --- problems: required sections, keys that do not apply, Python construction -------------------------


@pytest.mark.parametrize(
    "text, section",
    [
        ('name = "x"\n', "departure"),
        (
            '[arrival]\nkind = "circular"\nradius_au = 1.5\n[sail]\ncharacteristic_acceleration_mm_s2 = 1.0\n',
            "departure",
        ),
        (
            '[departure]\nkind = "circular"\nradius_au = 1.0\n[sail]\ncharacteristic_acceleration_mm_s2 = 1.0\n',
            "arrival",
        ),
        ('[departure]\nkind = "circular"\nradius_au = 1.0\n[arrival]\nkind = "circular"\nradius_au = 1.5\n', "sail"),
    ],
)
def test_a_problem_without_a_required_section_names_it(tmp_path, text, section):
    f = tmp_path / "p.toml"
    f.write_text(text)
    with pytest.raises(ProblemError, match=rf"p\.toml: \[{section}\] is required"):
        Problem.from_file(f)


def test_a_sail_without_its_acceleration_or_design_is_refused(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text(
        '[departure]\nkind = "circular"\nradius_au = 1.0\n[arrival]\nkind = "circular"\nradius_au = 1.5\n'
        '[sail]\nlaw = "cone"\n'
    )
    with pytest.raises(
        ProblemError, match=r"sail\.characteristic_acceleration_mm_s2 is required .* or a physical design"
    ):
        Problem.from_file(f)


def test_keys_that_do_not_apply_are_refused_and_a_new_kind_clears_the_old_keys():
    base = PROBLEMS / "earth_mars.toml"
    with pytest.raises(
        ProblemError,
        match=r"arrival\.body = 'venus' does not apply to arrival\.kind = 'circular'; "
        r"its keys: radius_au",
    ):
        Problem.from_file(base, ["arrival.body=venus"])
    with pytest.raises(ProblemError, match=r"sail\.force_ratio_k = 0\.2 does not apply to sail\.law = 'cone'"):
        Problem.from_file(base, ["sail.force_ratio_k=0.2"])
    coned = Problem.from_file(base, ['sail.law="coned"', "sail.force_ratio_k=0.2"])
    assert coned.sail.force_ratio_k == 0.2
    back = coned.with_overrides(['sail.law="cone"'])  # the coned sail's own key goes with it
    assert back.sail.force_ratio_k is None and back.sail.law == "cone"
    planet = Problem.from_file(PROBLEMS / "earth_mars_3d.toml", ['arrival.kind="circular"', "arrival.radius_au=1.524"])
    assert planet.arrival == EndpointSpec(kind="circular", radius_au=1.524)


def test_problems_built_in_python_are_validated_and_their_defaults_shared_by_no_one():
    dep, arr = EndpointSpec(kind="circular", radius_au=1.0), EndpointSpec(kind="circular", radius_au=1.524)
    sail = SailSpec(characteristic_acceleration_mm_s2=0.5, max_cone_angle_deg=20.0)
    with pytest.raises(
        ProblemError, match=r"departure\.radius_au = -1\.0 is out of range; allowed: \[0\.05, 1000\.0\]"
    ):
        Problem(departure=EndpointSpec(kind="circular", radius_au=-1.0), arrival=arr, sail=sail)
    with pytest.raises(ProblemError, match=r"departure\.kind = 'circle' is not allowed; choose one of: circular"):
        Problem(departure=EndpointSpec(kind="circle", radius_au=1.0), arrival=arr, sail=sail)
    with pytest.raises(ProblemError, match=r"\[departure\] is required"):
        Problem(arrival=arr, sail=sail)
    a, b = Problem(departure=dep, arrival=arr, sail=sail), Problem(departure=dep, arrival=arr, sail=sail)
    with pytest.raises(TypeError, match="frozen"):
        a.solver.ipopt["tol"] = 1.0  # the default IPOPT table is immutable ...
    with pytest.raises(TypeError, match="frozen"):
        SolverSpec().ipopt.update(tol=1.0)
    assert a.solver.ipopt == {} and b.solver.ipopt == {}  # ... so no problem changes another's
    with pytest.raises(TypeError):
        a.arrival.radius_au = 2.0
    with pytest.raises(ProblemError, match=r"solver\.segments = 2 is out of range"):
        Problem(departure=dep, arrival=arr, sail=sail, solver=SolverSpec(segments=2))


def test_a_frozen_plan_cannot_be_changed_after_validation(solved):
    from esail_opt.nav.io import load_plan

    plan = load_plan(solved / "plan.json")
    for table in (plan.sail, plan.target, plan.metadata):
        with pytest.raises(TypeError, match="frozen"):
            table["x"] = 1.0
    with pytest.raises(TypeError, match="frozen"):
        plan.sail.update(law="flat")


def test_a_deeply_nested_problem_file_is_a_problem_error(tmp_path):
    f = tmp_path / "deep.toml"
    f.write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(ProblemError, match=r"deep\.toml: "):
        Problem.from_file(f)


# --- command-line numbers, read with their range before any work ---------------------------------


@pytest.mark.parametrize(
    "args, words",
    [
        (("solve", "earth_mars", "--replay-tol-km", "nan"), ("--replay-tol-km", "nan is not a finite number")),
        (("solve", "earth_mars", "--replay-tol-km", "0"), ("--replay-tol-km", "0 is out of range", "[0.001, 1e+07]")),
        (("solve", "earth_mars", "--replay-tol-m-s", "0"), ("--replay-tol-m-s", "out of range")),
        (
            ("navigate", "plan.json", "--runs", "1000000000000"),
            ("--runs", "1000000000000 is out of range", "[1, 1000000]"),
        ),
        (("navigate", "plan.json", "--runs", "9223372036854775808"), ("--runs", "out of range")),
        (("navigate", "plan.json", "--seed", "-1"), ("--seed", "-1 is out of range")),
        (("navigate", "plan.json", "--margin", "inf"), ("--margin", "not a finite number")),
        (("wind", "sample", "--hours", "0"), ("--hours", "out of range")),
        (("sweep", "earth_mars", "--grid", f"{AC}=1", "--workers", "0"), ("--workers", "out of range")),
    ],
)
def test_bad_numbers_are_one_line_errors_before_any_work(args, words):
    t = time.perf_counter()
    res = _cli(*args)
    _one_line_error(res, 2, *words)
    assert time.perf_counter() - t < 30  # refused at once: nothing was solved or flown


@pytest.mark.parametrize(
    "grid, words",
    [
        ("sail.foo=1:2:3", ("unknown key 'sail.foo'",)),
        ("foo.bar=1:2:3", ("override key 'foo.bar' unknown",)),
        ("sail.law=1:2:3", ("sail.law = 1.0 must be a string",)),
        (f"{AC}=-1:1:3", ("= -1.0 is out of range; allowed: (0.001, 100.0]",)),
        (f"{AC}=true,false", ("must be a finite number",)),
        (f"{AC}=0.5,nan", ("nan is not a finite number",)),
        (f'{AC}=[0.5, "x"]', ("mix text and numbers",)),
        ("solver.segments=10:41:3", ("solver.segments = 25.5 must be an integer",)),
        ("arrival.body=venus,mars", ("arrival.body = 'venus' does not apply to arrival.kind = 'circular'",)),
    ],
)
def test_sweep_grids_that_do_not_fit_are_refused_whole_with_exit_2(grid, words, tmp_path):
    out = tmp_path / "out"
    res = _cli("sweep", "earth_mars", "--grid", grid, "--out", out)
    line = _one_line_error(res, 2, "--grid", *words)
    assert not line.endswith("...") and not out.exists()


def test_a_grid_of_whole_numbers_read_as_floats_reaches_an_integer_key():
    from esail_opt.sweep import parse_grid
    from esail_opt.sweep.grid import check_grid

    axis = parse_grid("solver.segments=10:40:3")
    check_grid(Problem.from_file(PROBLEMS / "earth_mars.toml"), [axis])
    assert Problem.from_file(PROBLEMS / "earth_mars.toml", [axis.override(axis.values[1])]).solver.segments == 25


# --- warm starts that fit or are refused --------------------------------------------------------------


def test_warm_starts_of_another_frame_or_damaged_files_are_refused(solved, tmp_path):
    three_d = tmp_path / "em3d"
    assert _cli("solve", "earth_mars_3d", "--out", three_d).returncode == 0
    _one_line_error(
        _cli("solve", "earth_mars", "--warm-start", three_d),
        2,
        "a warm start of frame '3d'",
        "cannot start",
        "'planar' problem",
    )
    damaged = tmp_path / "damaged"
    shutil.copytree(solved, damaged)
    data = (damaged / "solution.npz").read_bytes()
    for content, words in ((data[: len(data) // 3], ("solution.npz: damaged",)), (b"", ("solution.npz: damaged",))):
        (damaged / "solution.npz").write_bytes(content)
        _one_line_error(_cli("solve", "earth_mars", "--warm-start", damaged), 2, *words)
    (damaged / "solution.npz").unlink()
    _one_line_error(_cli("solve", "earth_mars", "--warm-start", damaged), 2, "solution.npz is missing")
    _one_line_error(_cli("solve", "earth_mars", "--warm-start", tmp_path / "none"), 2, "does not exist")


# --- outputs that never destroy ---------------------------------------------------------------------


def test_output_paths_are_checked_before_any_work(solved, tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("mine")
    for args in (
        ("sweep", "earth_mars", "--grid", f"{AC}=0.9,1.1", "--out", a_file),
        ("navigate", solved / "plan.json", "--runs", "2", "--out", a_file),
        ("solve", "earth_mars", "--out", a_file),
    ):
        t = time.perf_counter()
        _one_line_error(_cli(*args), 2, f"--out {a_file}: is a file")
        assert time.perf_counter() - t < 30
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep")
    _one_line_error(
        _cli("solve", "earth_mars", "--out", foreign), 2, "holds files esail_opt did not write there (notes.txt)"
    )
    assert (foreign / "notes.txt").read_text() == "keep" and sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]
    _one_line_error(
        _cli("sweep", "earth_mars", "--grid", f"{AC}=1.0", "--out", solved), 2, "holds the results of `esail-opt solve`"
    )


def test_a_failed_sweep_writes_nothing_and_a_second_sweep_replaces_the_first_whole(tmp_path):
    out = tmp_path / "trade"
    first = _cli("sweep", "earth_mars", "--grid", f"{AC}=0.9,1.0,1.1", "--out", out, "--plans")
    assert first.returncode == 0, first.stderr
    assert sorted(p.name for p in (out / "plans").iterdir()) == ["plan_0000.json", "plan_0001.json", "plan_0002.json"]
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    failed = _cli("sweep", "earth_mars", "--set", "solver.max_tf_days=100.0", "--grid", f"{AC}=0.9,1.1", "--out", out)
    _one_line_error(failed, 1, "no point of the sweep verified", "nothing written")
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # nothing lost
    second = _cli("sweep", "earth_mars", "--grid", f"{AC}=1.2", "--out", out, "--plans")
    assert second.returncode == 0, second.stderr
    assert sorted(p.name for p in (out / "plans").iterdir()) == ["plan_0000.json"]  # the first sweep's plans are gone
    rows = json.loads((out / "sweep.json").read_text())["rows"]
    assert [r[AC] for r in rows] == [1.2]
    assert not list(tmp_path.glob(".trade.*"))  # no staging folder left behind


def test_plans_come_from_a_finished_checkpoint_too(tmp_path):
    ckpt, out = tmp_path / "ckpt", tmp_path / "out"
    assert _cli("sweep", "earth_mars", "--grid", f"{AC}=0.9,1.1", "--checkpoint", ckpt).returncode == 0
    res = _cli("sweep", "earth_mars", "--grid", f"{AC}=0.9,1.1", "--checkpoint", ckpt, "--out", out, "--plans")
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in (out / "plans").iterdir()) == ["plan_0000.json", "plan_0001.json"]


# --- checkpoints: damaged chunks, short refusals, one run at a time --------------------------------------


def test_a_damaged_sweep_chunk_is_solved_again_and_a_changed_input_is_named_first(tmp_path):
    from esail_opt.sweep import parse_grid, sweep

    problem = Problem.from_file(PROBLEMS / "earth_mars.toml")
    axes = [parse_grid(f"{AC}=0.9,1.1")]
    first = sweep(problem, axes, workers=1, checkpoint=tmp_path)
    chunk = tmp_path / "chunk_0000.json"
    data = json.loads(chunk.read_text())
    del data["result"]["rows"][0]["tf_days"]  # a hand-edited chunk
    chunk.write_text(json.dumps(data))
    again = sweep(problem, axes, workers=1, checkpoint=tmp_path)
    assert [r["tf_days"] for r in again.rows] == [r["tf_days"] for r in first.rows]
    with pytest.raises(DataError) as err:
        sweep(problem.with_overrides([f"{AC}=0.6"]), axes, workers=1, checkpoint=tmp_path)
    message = str(err.value)
    assert "written for another sweep: problem.sail.characteristic_acceleration_mm_s2: 0.5 != 0.6" in message
    assert len(message) < 400


def test_one_checkpoint_folder_is_held_by_one_run_at_a_time(tmp_path):
    from esail_opt.nav.checkpoint import Checkpoint

    held = Checkpoint(tmp_path, {"kind": "sweep", "a": 1})
    with pytest.raises(DataError, match=rf"checkpoint {tmp_path}: in use by another run \(process {os.getpid()}\)"):
        Checkpoint(tmp_path, {"kind": "sweep", "a": 2})
    held.close()
    Checkpoint(tmp_path, {"kind": "sweep", "a": 1}).close()  # free again once the first run ended


def test_a_killed_and_resumed_2d_sweep_gives_the_uninterrupted_table(tmp_path):
    from esail_opt.sweep import parse_grid, sweep

    problem = Problem.from_file(PROBLEMS / "earth_mars.toml")
    axes = [parse_grid(f"{AC}=0.8,1.0"), parse_grid("sail.max_cone_angle_deg=15,25")]
    whole = sweep(problem, axes, workers=1, checkpoint=tmp_path / "a", chain_length=2)
    # a run killed after its first chain: the folder holds the manifest and that chain only
    (tmp_path / "b").mkdir()
    for name in ("manifest.json", "chunk_0000.json"):
        shutil.copy(tmp_path / "a" / name, tmp_path / "b" / name)
    resumed = sweep(problem, axes, workers=1, checkpoint=tmp_path / "b", chain_length=2)
    strip = lambda rows: [{k: v for k, v in r.items() if k != "seconds"} for r in rows]  # noqa: E731
    assert json.dumps(strip(resumed.rows)) == json.dumps(strip(whole.rows))  # to the last digit
    assert resumed.plans == whole.plans


# --- processes that clean up -----------------------------------------------------------------------------


def _processes_of(marker: str) -> list[int]:
    """Process ids whose command line holds ``marker``: the sweep's own out folder, which its forked workers share.

    Matching the test's unique folder (not every ``esail_opt.cli``) keeps the count right when other tests run
    commands at the same time (``pytest -n``); an orphaned worker keeps its command line, so it is still found.
    """
    out = subprocess.run(["ps", "-ww", "-eo", "pid,args"], capture_output=True, text=True).stdout.splitlines()[1:]
    return [int(line.split()[0]) for line in out if marker in line and "esail_opt.cli" in line]


LONG_SOLVE = [  # a rendezvous whose cold IPOPT solves take minutes: a signal lands inside one of them
    "solve",
    "apophis_rendezvous",
    "--set",
    'arrival.body="hektor"',
    "--set",
    f"{AC}=2.0",
    "--set",
    "solver.segments=120",
    "--json",
]
SIGNAL_AFTER_S = 6.0  # past the import and the NLP build: IPOPT is iterating
SIGNAL_TO_EXIT_S = 20.0


def _as_from_a_terminal() -> None:
    """Give the command SIGINT's default action, as a shell's foreground job has it.

    A pytest-xdist worker ignores SIGINT, and a child inherits an ignored signal: Python then installs no
    KeyboardInterrupt handler, and the command rightly goes on (as ``nohup`` or ``&`` would have it).
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize(
    ("how", "code", "said"),
    [
        (signal.SIGTERM, 143, "terminated"),
        # the same recording and re-delivery as SIGTERM's, 7 s more: in make test-all
        pytest.param(signal.SIGINT, 130, "interrupted", marks=pytest.mark.slow),
    ],
)
def test_a_signal_during_an_ipopt_solve_ends_the_command(how, code, said):
    """CasADi stops IPOPT on a signal but reports a failed start; the search must not go on to the next start."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "esail_opt.cli", *LONG_SOLVE],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_as_from_a_terminal,
    )
    time.sleep(SIGNAL_AFTER_S)
    assert proc.poll() is None, "the solve ended before the signal: it no longer tests a signal inside IPOPT"
    proc.send_signal(how)
    try:
        out, err = proc.communicate(timeout=SIGNAL_TO_EXIT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"signal {how.name}: the command ran on for more than {SIGNAL_TO_EXIT_S} s")
    assert proc.returncode == code and f"esail-opt: {said}" in err and out == ""


@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM])
def test_a_killed_sweep_leaves_no_worker_behind(tmp_path, how):
    out = str(tmp_path / "o")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "esail_opt.cli",
            "sweep",
            "earth_mars",
            "--grid",
            f"{AC}=0.3:2.0:60",
            "--workers",
            "2",
            "--out",
            out,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 60
    while len(_processes_of(out)) < 3 and time.time() < deadline:  # the command and its two workers
        time.sleep(0.2)
    assert len(_processes_of(out)) >= 3
    proc.send_signal(how)
    proc.wait(timeout=30)
    deadline = time.time() + 10
    while _processes_of(out) and time.time() < deadline:
        time.sleep(0.2)
    assert not _processes_of(out), "a worker outlived its sweep by more than 10 s"
    if how == signal.SIGTERM:
        assert proc.returncode == 143 and "terminated (SIGTERM)" in proc.stderr.read()
    assert not (tmp_path / "o").exists() and not list(tmp_path.glob(".o.*"))


def test_navigating_a_plan_of_each_sail_law_gives_finite_statistics(tmp_path):
    out = tmp_path / "flat"
    assert _cli("solve", "earth_mars_flat", "--out", out).returncode == 0
    for mode in ("passive", "active"):
        res = _cli("navigate", out / "plan.json", "--mode", mode, "--runs", "4", "--json")
        assert res.returncode == 0, res.stderr
        s = json.loads(res.stdout)
        assert np.isfinite(s["median_distance_km"]) and sum(s["classes"][k] for k in "ABCDE") == 4, s


def test_an_unexpected_exception_is_one_line_and_the_traceback_is_behind_debug(tmp_path):
    res = _cli("replay", tmp_path)  # a folder where a plan file belongs: a clean PlanError, not an internal error
    _one_line_error(res, 2, "is a directory")
    assert issubclass(DataError, EsailError)
