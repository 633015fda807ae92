"""Speed of esail_opt against its peers, in one run, with the machine's core count (issue "Speed").

    python benchmarks/speed.py [--repeat 3] [--jit]

Tables:
1. whole processes, the `import casadi, numpy` floor subtracted: the verified 1 km earth_mars solve of
   the command line against a rockit script (Radau-3, 80 intervals: t_f within 0.01 day of the
   converged value), and `--help`;
2. the default verified solve of every shipped planar problem against its unverified solve;
3. a warm re-solve of earth_mars with new numbers (a_c + 1 %, departure radius moved) against a
   fresh build and solve in the same process (primal, and primal + dual warm starts);
4. time per IPOPT iteration against the mesh, and the share of it spent in function evaluations
   (CasADi) against IPOPT itself (its linear algebra, MUMPS);
5. an 18-point acceleration sweep against one verified solve, and a 27-date launch-window scan of
   earth_mars_3d (whole processes);
6. ``esail-opt navigate PLAN --wind synthetic --mode active --runs 100`` against the same 100 flights
   in numpy (``benchmarks/numpy_navigate.py``; whole processes);
7. with ``--jit``: the build of the last round's NLP with its functions compiled (CasADi jit), against
   its interpreted build.
The user-facing rows (1, 5, 6) are also written to ``benchmarks/results.json`` with the cores, the
versions and the import floor (``--results PATH`` to write elsewhere; ``make bench`` runs this).
The in-process ensemble kernel against a hand-written numpy flight is `benchmarks/ensemble_bench.py`.
ASSET runs from ``$ESAIL_ASSET_PYTHON`` (a virtual environment with asset-asrl), or this interpreter if
it has it.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PY = sys.executable
CLI = str(Path(PY).with_name("esail-opt"))
RESULTS: dict = {"rows": []}  # what results.json holds


def record(command: str, seconds: float, peer: str | None = None, peer_seconds: float | None = None, **extra) -> None:
    """One row of results.json: a command's wall time, and its peer's where one runs beside it."""
    row = {"command": command, "wall_s": seconds, **extra}
    if peer is not None:
        row.update(peer=peer, peer_wall_s=peer_seconds)
    RESULTS["rows"].append(row)


def _process_seconds(cmd: list[str], repeat: int) -> tuple[float, str]:
    best, out = None, ""
    for _ in range(repeat):
        t = time.perf_counter()
        res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=1200)
        wall = time.perf_counter() - t
        if res.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed: {res.stderr[-500:]}")
        if best is None or wall < best:
            best, out = wall, res.stdout
    return best, out


def _versions() -> str:
    from importlib.metadata import PackageNotFoundError, version

    found = []
    for name in ("casadi", "numpy", "rockit-meco"):
        try:
            found.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            pass
    return ", ".join(found)


def processes(repeat: int) -> None:
    compiled = any((ROOT / "esail_opt" / "__pycache__").glob("*.pyc"))
    print(
        f"{_versions()}; esail_opt byte-compiled: {'yes' if compiled else 'no (run make, or python -m compileall esail_opt)'}; "
        f"PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', 'unset')}"
    )
    floor, _ = _process_seconds([PY, "-c", "import casadi, numpy"], repeat)
    ours, out = _process_seconds([CLI, "solve", "problems/earth_mars.toml", "--replay-tol-km", "1", "--json"], repeat)
    s = json.loads(out)
    print(f"import floor (python -c 'import casadi, numpy'): {floor:.3f} s")
    RESULTS["import_floor_s"] = floor
    print(f"{'command':62s} {'wall_s':>7s} {'-floor':>7s} {'tf_days':>10s} {'miss_km':>8s}")
    print(
        f"{'esail-opt solve earth_mars --replay-tol-km 1 --json':62s} {ours:7.3f} {ours - floor:7.3f} "
        f"{s['tf_days']:10.4f} {s['replay_miss_position_km']:8.3f}"
    )
    try:
        import rockit  # noqa: F401

        peer, out = _process_seconds([PY, str(HERE / "rockit_earth_mars.py"), "--segments", "80"], repeat)
        r = json.loads(out)
        print(
            f"{'rockit script (Radau-3, 80 intervals)':62s} {peer:7.3f} {peer - floor:7.3f} {r['tf_days']:10.4f} "
            f"{'n/a':>8s}"
        )
        print(
            f"ratio rockit / esail_opt (floor subtracted): {(peer - floor) / (ours - floor):.1f}; t_f differ by "
            f"{abs(r['tf_days'] - s['tf_days']):.4f} days"
        )
        record(
            "esail-opt solve earth_mars --replay-tol-km 1 --json",
            ours,
            "rockit Radau-3, 80 intervals",
            peer,
            ratio_floor_removed=(peer - floor) / (ours - floor),
            tf_days=s["tf_days"],
            peer_tf_days=r["tf_days"],
        )
    except ImportError:
        print("rockit is not installed (pip install -e '.[bench]'): peer skipped")
    asset_python = os.environ.get("ESAIL_ASSET_PYTHON", PY)
    probe = subprocess.run([asset_python, "-c", "import asset_asrl"], capture_output=True)
    if probe.returncode == 0:
        a_floor, _ = _process_seconds([asset_python, "-c", "import asset_asrl, numpy"], repeat)
        peer, out = _process_seconds([asset_python, str(HERE / "asset_earth_mars.py"), "--segments", "128"], repeat)
        r = json.loads(out.strip().splitlines()[-1])
        print(
            f"{'ASSET script (LGL3, 128 segments), whole process':62s} {peer:7.3f} {'':>7s} {r['tf_days']:10.4f} "
            f"{'n/a':>8s}"
        )
        print(
            f"  (ASSET's own import floor, python -c 'import asset_asrl, numpy': {a_floor:.3f} s; "
            f"whole processes: ASSET / esail_opt = {peer / ours:.2f})"
        )
        record(
            "esail-opt solve earth_mars --replay-tol-km 1 --json",
            ours,
            "ASSET LGL3, 128 segments",
            peer,
            ratio_whole_processes=peer / ours,
            tf_days=s["tf_days"],
            peer_tf_days=r["tf_days"],
        )
    else:
        print(
            "ASSET is not installed (pip install asset-asrl, or set ESAIL_ASSET_PYTHON to the python of a venv "
            "that has it): peer skipped"
        )
    helps, _ = _process_seconds([CLI, "--help"], repeat)
    print(f"{'esail-opt --help':62s} {helps:7.3f} {helps - floor:7.3f}")


def verified_vs_unverified(repeat: int) -> None:
    from esail_opt.nav.verify import solve_verified
    from esail_opt.ocp.catalog import shipped_problems
    from esail_opt.ocp.nlp_cache import PROCESS_CACHE
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solve import solve

    print(f"\n{'problem':18s} {'unverified_s':>12s} {'verified_s':>10s} {'ratio':>6s} {'rounds':>6s} {'miss_km':>8s}")
    for f in shipped_problems():
        p = Problem.from_file(f)
        if p.frame != "planar" or p.arrival.kind == "distance":
            continue
        t_u = t_v = None
        for _ in range(repeat):
            PROCESS_CACHE.clear()
            t = time.perf_counter()
            solve(p)
            t_u = min(t_u or 1e9, time.perf_counter() - t)
            PROCESS_CACHE.clear()
            t = time.perf_counter()
            o = solve_verified(p)
            t_v = min(t_v or 1e9, time.perf_counter() - t)
        print(
            f"{f.stem:18s} {t_u:12.3f} {t_v:10.3f} {t_v / t_u:6.2f} {len(o.rounds):6d} {o.replay.miss_position_km:8.2f}"
        )


def warm_resolve(repeat: int) -> None:
    from esail_opt.ocp.nlp_cache import PROCESS_CACHE
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solve import solve

    p = Problem.from_file(ROOT / "problems" / "earth_mars.toml")
    fresh = None
    for _ in range(repeat):
        PROCESS_CACHE.clear()
        t = time.perf_counter()
        s = solve(p)
        fresh = min(fresh or 1e9, time.perf_counter() - t)
    moved = p.with_overrides(["sail.characteristic_acceleration_mm_s2=0.505", "departure.radius_au=1.01"])
    print("\nwarm re-solve of earth_mars with a_c + 1 % and the departure radius 1.01 au (same process)")
    print(f"{'start':28s} {'seconds':>8s} {'iterations':>10s} {'tf_days':>10s} {'fresh/this':>10s}")
    print(f"{'fresh build and solve':28s} {fresh:8.4f} {s.iterations:10d} {s.tf_days:10.4f} {1.0:10.1f}")
    for label, duals in (("warm, primal", False), ("warm, primal and dual", True)):
        solve(moved, warm_start=s, warm_duals=duals)  # the first builds this structure's warm solver
        best, w = None, None
        for _ in range(max(repeat, 3)):
            t = time.perf_counter()
            w = solve(moved, warm_start=s, warm_duals=duals)
            best = min(best or 1e9, time.perf_counter() - t)
        print(f"{label:28s} {best:8.4f} {w.iterations:10d} {w.tf_days:10.4f} {fresh / best:10.1f}")


def iteration_costs() -> None:
    """A warm re-solve of the linked-phase NLP on each mesh: its IPOPT call, and the evaluations in it."""
    from esail_opt.ocp.nlp_cache import PROCESS_CACHE
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solve import solve

    print(f"\n{'segments':>8s} {'variables':>9s} {'iterations':>10s} {'ms/iter':>8s} {'functions':>9s} {'ipopt':>6s}")
    for n in (15, 30, 60, 120):
        PROCESS_CACHE.clear()
        p = Problem.from_file(ROOT / "problems" / "earth_mars.toml", [f"solver.segments={n}", "solver.tol=1e-10"])
        s = solve(p)
        w = solve(
            p, warm_start=s, warm_mode="plain"
        )  # only the linked-phase NLP, from its own solution's neighbourhood
        built = PROCESS_CACHE.latest()
        solver = built.solvers[next(k for k in built.solvers if k[0] == "plain")]
        st = solver.stats()
        funcs = sum(
            st.get(k, 0.0)
            for k in ("t_wall_nlp_f", "t_wall_nlp_g", "t_wall_nlp_grad_f", "t_wall_nlp_jac_g", "t_wall_nlp_hess_l")
        )
        it = max(1, st.get("iter_count", 1))
        print(
            f"{n:8d} {built.x.numel():9d} {it:10d} {1e3 * w.solve_seconds / it:8.3f} {funcs / w.solve_seconds:9.0%} "
            f"{1 - funcs / w.solve_seconds:6.0%}"
        )


def jit_cost() -> None:
    """What compiling the NLP (CasADi jit, gcc -O1) costs against building it interpreted, earth_mars 1 km."""
    import casadi as ca

    from esail_opt.nav.verify import solve_verified
    from esail_opt.ocp.nlp_cache import PROCESS_CACHE
    from esail_opt.ocp.problem import Problem

    PROCESS_CACHE.clear()
    solve_verified(Problem.from_file(ROOT / "problems" / "earth_mars.toml", ["solver.replay_tol_km=1"]))
    built = PROCESS_CACHE.latest()  # the last round's NLP
    problem = {"x": built.x, "f": built.f, "g": built.g_expr, "p": built.p_expr}
    opts = {"ipopt": {"print_level": 0, "sb": "yes"}, "print_time": False}
    t = time.perf_counter()
    ca.nlpsol("interpreted", "ipopt", problem, opts)
    interpreted = time.perf_counter() - t
    t = time.perf_counter()
    ca.nlpsol(
        "compiled", "ipopt", problem, {**opts, "jit": True, "compiler": "shell", "jit_options": {"flags": ["-O1"]}}
    )
    compiled = time.perf_counter() - t
    print(
        f"\nthe NLP of the last 1 km round ({built.x.numel()} variables): built {interpreted:.3f} s interpreted, "
        f"{compiled:.1f} s with its functions compiled (gcc -O1)"
    )


def sweep_vs_solve(repeat: int) -> None:
    one, _ = _process_seconds([CLI, "solve", "earth_mars", "--json"], repeat)
    grid, out = _process_seconds(
        [CLI, "sweep", "earth_mars", "--grid", "sail.characteristic_acceleration_mm_s2=0.3:2.0:18", "--json"], repeat
    )
    s = json.loads(out)["summary"]
    print(
        f"\none verified earth_mars solve {one:.3f} s; 18-point acceleration sweep {grid:.3f} s ({s['verified']} "
        f"verified): {grid / one:.1f} times one solve"
    )
    record(
        "esail-opt sweep earth_mars --grid sail.characteristic_acceleration_mm_s2=0.3:2.0:18 --json",
        grid,
        "esail-opt solve earth_mars --json (one point)",
        one,
        times_one_solve=grid / one,
        verified=s["verified"],
    )


LAUNCH_WINDOW = "departure.date=2030-01-01:2032-03-01:27"  # 27 dates over 26 months, as tests/test_sweep.py


def launch_window() -> None:
    """The 27-date launch-window scan of earth_mars_3d, one whole process (once: it is the long one)."""
    wall, out = _process_seconds([CLI, "sweep", "earth_mars_3d", "--grid", LAUNCH_WINDOW, "--json"], 1)
    s = json.loads(out)["summary"]
    print(
        f"launch-window scan of earth_mars_3d, {LAUNCH_WINDOW}: {wall:.1f} s, {s['verified']} of {s['points']} verified"
    )
    record(
        f"esail-opt sweep earth_mars_3d --grid {LAUNCH_WINDOW} --json", wall, verified=s["verified"], points=s["points"]
    )


def navigate_vs_numpy(repeat: int) -> None:
    """100 actively navigated flights in synthetic wind: the command against the same flights in numpy."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([CLI, "solve", "earth_mars", "--out", tmp + "/s"], capture_output=True, check=True, cwd=ROOT)
        plan = tmp + "/s/plan.json"
        ours, out = _process_seconds(
            [CLI, "navigate", plan, "--wind", "synthetic", "--mode", "active", "--runs", "100", "--json"], repeat
        )
        env_py = [PY, str(HERE / "numpy_navigate.py"), plan, "--runs", "100"]
        peer, peer_out = _process_seconds(env_py, repeat)
    ours_km = json.loads(out)["median_distance_km"]
    peer_km = json.loads(peer_out)["median_final_distance_from_the_plan_km"]
    print(f"\n{'command':62s} {'wall_s':>7s} {'median km':>10s}")
    print(f"{'esail-opt navigate PLAN --wind synthetic --mode active --runs 100':62s} {ours:7.3f} {ours_km:10.0f}")
    print(f"{'numpy RK4 of the same 100 flights (benchmarks/numpy_navigate.py)':62s} {peer:7.3f} {peer_km:10.0f}")
    floor = RESULTS.get("import_floor_s", 0.0)
    print(
        f"ratio numpy / esail-opt navigate: {peer / ours:.2f} whole processes, {(peer - floor) / (ours - floor):.2f} "
        f"with the import floor ({floor:.3f} s) removed"
    )
    record(
        "esail-opt navigate PLAN --wind synthetic --mode active --runs 100 --json",
        ours,
        "numpy RK4 of the same 100 flights",
        peer,
        ratio_whole_processes=peer / ours,
        ratio_floor_removed=(peer - floor) / (ours - floor),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--jit", action="store_true", help="also time compiling the NLP (about 20 s of gcc)")
    parser.add_argument("--results", default=str(HERE / "results.json"), help="where to write the rows as JSON")
    args = parser.parse_args()
    print(f"esail_opt speed benchmarks, {os.cpu_count()} cores, best of {args.repeat}")
    RESULTS.update(
        cores=os.cpu_count(),
        versions=_versions(),
        python=sys.version.split()[0],
        repeat=args.repeat,
        date=time.strftime("%Y-%m-%d %H:%M"),
    )
    processes(args.repeat)
    verified_vs_unverified(args.repeat)
    warm_resolve(args.repeat)
    iteration_costs()
    sweep_vs_solve(args.repeat)
    launch_window()
    navigate_vs_numpy(args.repeat)
    if args.jit:
        jit_cost()
    Path(args.results).write_text(json.dumps(RESULTS, indent=1) + "\n")
    print(f"\nrows written to {args.results}")


if __name__ == "__main__":
    main()
