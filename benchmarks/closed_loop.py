"""Closed-loop guidance against the paper's voltage rule: arrival accuracy and wall time, side by side.

    PYTHONPATH=. python benchmarks/closed_loop.py [--runs 100] [--margin 1.0] [--seeds 1,2,3] [--quick]

The earth_mars plan (verified solve of ``problems/earth_mars.toml``) is flown by ``--runs``
spacecraft from random launch hours of the embedded OMNI2 record (the same hours for both modes of
one seed), with ``--mode active`` (T&J 2009 Eq. 8, our default reading) and ``--mode replan``
(:mod:`esail_opt.nav.closed_loop`), on the local cores and on a local Dask cluster, then at 20 kV,
in the synthetic wind, and the 3-D earth_mars_3d plan (a Mars rendezvous, real planet positions).
Each row gives the fraction within 1 Mars radius at under 5 m/s and within 10 Mars radii at
under 20 m/s, Table 2's classes, the re-solves, and the wall time of ``run_ensemble`` (the
ensemble only: wind arrays, chunks, flights, arrival statistics). ``--quick``: the first seed and
40 kV OMNI only.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def row(label, res) -> str:
    s = res.summary()
    c = s["classes"]
    return (f"| {label} | {100 * s['fraction_within_1_mars_radius_under_5_m_s']:.0f} % | "
            f"{100 * s['fraction_within_10_mars_radii_under_20_m_s']:.0f} % | "
            f"{c['A']} {c['B']} {c['C']} {c['D']} {c['E']} {c['F']} | {s['median_distance_km']:.0f} | "
            f"{s['median_relative_speed_m_s']:.2f} | {s['replans']} / {s['replan_failures']} | {s['wall_seconds']:.1f} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--margin", type=float, default=1.0)
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from esail_opt.nav.io import load_plan, save_plan
    from esail_opt.nav.montecarlo import run_ensemble
    from esail_opt.nav.verify import solve_verified
    from esail_opt.ocp.problem import Problem
    from esail_opt.wind.omni import embedded_omni
    from esail_opt.wind.synthetic import SyntheticWind

    seeds = [int(x) for x in args.seeds.split(",")][: 1 if args.quick else None]
    tmp = Path(tempfile.mkdtemp())
    plans = {}
    for name in ("earth_mars",) + (() if args.quick else ("earth_mars_3d",)):
        verified = solve_verified(Problem.from_file(ROOT / "problems" / f"{name}.toml"))
        plans[name] = load_plan(save_plan(verified.plan, tmp / f"{name}.json"))  # the plan as exported, read back
    omni = embedded_omni(gaps="stack")
    print(f"machine: {os.cpu_count()} cores; {args.runs} launches per row; margin {args.margin:g} "
          f"(the sail gives {1 + args.margin:g} x the plan's a_c at V0 in the design wind)")
    print("| case | <1 R_M, <5 m/s | <10 R_M, <20 m/s | A B C D E F | median km | median m/s | re-solves / not accepted | wall s |")
    print("|---|---|---|---|---|---|---|---|")
    ratios = []
    for seed in seeds:
        active = run_ensemble(plans["earth_mars"], omni, args.runs, "active", seed, margin=args.margin)
        closed = run_ensemble(plans["earth_mars"], omni, args.runs, "replan", seed, margin=args.margin)
        print(row(f"earth_mars, OMNI, 40 kV, seed {seed}, active", active))
        print(row(f"earth_mars, OMNI, 40 kV, seed {seed}, replan", closed))
        ratios.append(("local", closed.summary()["wall_seconds"] / active.summary()["wall_seconds"]))
    if not args.quick:
        seed = seeds[0]
        active = run_ensemble(plans["earth_mars"], omni, args.runs, "active", seed, margin=args.margin, scheduler="dask-local")
        closed = run_ensemble(plans["earth_mars"], omni, args.runs, "replan", seed, margin=args.margin, scheduler="dask-local")
        print(row(f"earth_mars, OMNI, 40 kV, seed {seed}, active, Dask local", active))
        print(row(f"earth_mars, OMNI, 40 kV, seed {seed}, replan, Dask local", closed))
        ratios.append(("dask-local", closed.summary()["wall_seconds"] / active.summary()["wall_seconds"]))
        for label, kwargs in (("20 kV", {"max_voltage_v": 20e3}),):
            print(row(f"earth_mars, OMNI, {label}, seed {seed}, replan",
                      run_ensemble(plans["earth_mars"], omni, args.runs, "replan", seed, margin=args.margin, **kwargs)))
        synthetic = SyntheticWind().sample(20 * 8766, seed=seed)
        print(row(f"earth_mars, synthetic, 40 kV, seed {seed}, replan",
                  run_ensemble(plans["earth_mars"], synthetic, args.runs, "replan", seed, margin=args.margin)))
        print(row(f"earth_mars_3d (Mars), OMNI, 40 kV, seed {seed}, active",
                  run_ensemble(plans["earth_mars_3d"], omni, args.runs, "active", seed, margin=args.margin)))
        print(row(f"earth_mars_3d (Mars), OMNI, 40 kV, seed {seed}, replan",
                  run_ensemble(plans["earth_mars_3d"], omni, args.runs, "replan", seed, margin=args.margin)))
    for where, r in ratios:
        print(f"wall time, replan / active ({where}): {r:.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
