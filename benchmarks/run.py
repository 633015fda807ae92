"""Benchmarks of esail_opt, printed as tables with the machine's core count.

    python benchmarks/run.py            # all tables
    python benchmarks/run.py --quick    # fewer mesh sizes, no rockit

earth_mars: build time, solve time, IPOPT iterations and t_f against the mesh size for each
transcription, and the same problem solved with rockit (optional dependency rockit-meco) in the
same run, at equal accuracy (t_f within 0.01 day of the converged value), with the time ratio.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from esail_opt.astro.dynamics import CANONICAL  # noqa: E402
from esail_opt.ocp.problem import Problem  # noqa: E402
from esail_opt.ocp.solve import solve  # noqa: E402

PROBLEM = HERE.parent / "problems" / "earth_mars.toml"
ACCURACY_DAYS = 0.01


def _best_of(fn, repeats: int):
    best = None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        wall = time.perf_counter() - t
        if best is None or wall < best[0]:
            best = (wall, out)
    return best


def esail_table(quick: bool) -> tuple[list[dict], float]:
    ref = solve(Problem.from_file(PROBLEM, ["solver.segments=200"])).tf_days
    cases = [("hermite_simpson", n) for n in ((20, 40) if quick else (10, 20, 30, 40, 80))]
    cases += [("radau", n) for n in ((10, 15) if quick else (8, 10, 15, 20, 40))]
    rows = []
    for name, n in cases:
        p = Problem.from_file(PROBLEM, [f'solver.transcription="{name}"', f"solver.segments={n}"])
        wall, s = _best_of(lambda p=p: solve(p), 1 if quick else 3)
        rows.append(
            {
                "tool": "esail_opt",
                "transcription": name,
                "segments": n,
                "nodes": s.nodes,
                "build_s": s.build_seconds,
                "solve_s": s.solve_seconds,
                "wall_s": wall,
                "iterations": s.iterations,
                "tf_days": s.tf_days,
                "err_days": abs(s.tf_days - ref),
                "coast_days": s.coast_arcs_days[0][1] - s.coast_arcs_days[0][0] if s.coast_arcs_days else 0.0,
            }
        )
    return rows, ref


def rockit_table(ref: float, quick: bool) -> list[dict]:
    try:
        import rockit  # noqa: F401
    except ImportError:
        print("rockit is not installed (pip install rockit-meco): peer comparison skipped")
        return []
    from rockit_earth_mars import solve_with_rockit

    p = Problem.from_file(PROBLEM)
    a_c = p.sail.characteristic_acceleration_mm_s2 * 1e-3 / CANONICAL.acceleration_m_s2
    rows = []
    for n in (20, 40, 80):
        wall, r = _best_of(
            lambda n=n: solve_with_rockit(
                a_c, p.sail.radial_exponent, math.radians(p.sail.max_cone_angle_deg), 1.0, 1.524, n, 10.0
            ),
            1,
        )
        tf = r["tf"] * CANONICAL.time_days
        rows.append(
            {
                "tool": "rockit",
                "transcription": "radau3 (DirectCollocation)",
                "segments": n,
                "nodes": 3 * n + 1,
                "build_s": r["build_seconds"],
                "solve_s": r["solve_seconds"],
                "wall_s": wall,
                "iterations": r["iterations"],
                "tf_days": tf,
                "err_days": abs(tf - ref),
                "coast_days": float("nan"),
            }
        )
        if abs(tf - ref) < ACCURACY_DAYS:
            break
    return rows


def replay_table() -> None:
    """Replay time of the earth_mars plan, and the solve time each replay tolerance costs."""
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.nav.propagate import replay
    from esail_opt.nav.verify import solve_verified

    plan = plan_from_solution(solve(Problem.from_file(PROBLEM)))
    print(f"{'integrator':10s} {'replay_s':>9s} {'miss_km':>9s} {'miss_m_s':>9s}")
    for integrator in ("cvodes", "dop853"):
        wall, r = _best_of(lambda integrator=integrator: replay(plan, integrator), 3)
        print(f"{integrator:10s} {wall:9.3f} {r.miss_position_km:9.3f} {r.miss_velocity_m_s:9.5f}")
    print()
    print(f"{'tol_km':>7s} {'segments':>8s} {'rounds':>6s} {'solve_s':>8s} {'miss_km':>9s} {'miss_m_s':>9s}")
    for tol in (100.0, 10.0, 1.0):
        wall, o = _best_of(lambda tol=tol: solve_verified(Problem.from_file(PROBLEM), tol), 3)
        print(
            f"{tol:7.0f} {o.rounds[-1]['segments']:8d} {len(o.rounds):6d} {wall:8.3f} {o.replay.miss_position_km:9.3f} {o.replay.miss_velocity_m_s:9.5f}"
        )


def ensemble_table() -> None:
    """100-spacecraft active ensembles: the local process pool and a local Dask cluster."""
    from esail_opt.nav.montecarlo import run_ensemble
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.wind.omni import omni_dir, read_omni
    from esail_opt.wind.synthetic import SyntheticWind

    plan = plan_from_solution(solve(Problem.from_file(PROBLEM)))
    d = omni_dir()
    record = read_omni(d, gaps="stack") if d else SyntheticWind().sample(20 * 8766, seed=5)
    print(f"wind: {record.source}")
    print(f"{'executor':22s} {'runs':>5s} {'wall_s':>8s} {'within_70_RM':>13s}")
    for label, kwargs in (
        ("1 process", {"workers": 1, "chunks": 1}),
        (f"{os.cpu_count()} processes", {}),
        ("dask LocalCluster", {"scheduler": "dask-local"}),
    ):
        try:
            wall, res = _best_of(lambda kwargs=kwargs: run_ensemble(plan, record, 100, "active", seed=1, **kwargs), 1)
        except ImportError as exc:
            print(f"{label:22s} skipped ({exc})")
            continue
        print(f"{label:22s} {res.runs:5d} {wall:8.2f} {res.summary()['fraction_within_70_mars_radii']:13.2f}")


def print_table(rows: list[dict]) -> None:
    head = f"{'tool':10s} {'transcription':28s} {'seg':>4s} {'nodes':>5s} {'build_s':>8s} {'solve_s':>8s} {'wall_s':>8s} {'iter':>5s} {'tf_days':>11s} {'err_days':>9s} {'coast_d':>8s}"
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['tool']:10s} {r['transcription']:28s} {r['segments']:4d} {r['nodes']:5d} {r['build_s']:8.3f} {r['solve_s']:8.3f} "
            f"{r['wall_s']:8.3f} {r['iterations']:5d} {r['tf_days']:11.4f} {r['err_days']:9.4f} {r['coast_days']:8.2f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    print(
        "\nearth_mars (T&J 2009 / Mengali 2008): minimum time, cone model, a_c = 0.5 mm/s^2; wall = build + solve, best of 3"
    )
    rows, ref = esail_table(args.quick)
    print(f"converged t_f (HS, 200 segments): {ref:.4f} days\n")
    print_table(rows)
    print(
        "\nearth_mars plan replay (validating propagator) and solve time per replay tolerance (solve + replays, best of 3)"
    )
    replay_table()
    print("\nearth_mars active navigation, 100 spacecraft (T&J 2009 Sec. 6), wall time including the reference flight")
    ensemble_table()
    if not args.quick:
        peer = rockit_table(ref, args.quick)
        if peer:
            print()
            print_table(peer)
            ours = min((r for r in rows if r["err_days"] < ACCURACY_DAYS), key=lambda r: r["wall_s"])
            theirs = next((r for r in peer if r["err_days"] < ACCURACY_DAYS), peer[-1])
            print(
                f"\nat equal accuracy (|t_f - converged| < {ACCURACY_DAYS} day): esail_opt {ours['transcription']} "
                f"{ours['segments']} segments {ours['wall_s']:.3f} s; rockit {theirs['segments']} segments "
                f"{theirs['wall_s']:.3f} s; ratio rockit / esail_opt = {theirs['wall_s'] / ours['wall_s']:.1f}"
            )


if __name__ == "__main__":
    main()
