"""Table 2 of Toivanen & Janhunen (2009) under each reading of their Eq. (8), beside the paper's; the cost of the margin.

Usage (from the repository root)::

    python benchmarks/table2_readings.py [--runs 100] [--seed 1] [--margin 0.4] [--no-margin-cost] [--json FILE]

Part 1, the readings: the earth_mars plan (problems/earth_mars.toml) flown by ``runs`` spacecraft
from random start hours (seed) of the embedded OMNI2 1999-2018 record (gaps time-stacked) at
V0 = 40 kV and 10 kV, thrust margin 0.4, in every navigation mode of :data:`esail_opt.nav.flight.MODES`:

* passive: the nominal voltage;
* active-speed-gain (a): Eq. (8) on the accelerometer-integrated propulsive speed gain against the
  plan's (the default of ``--mode active``);
* active-orbital-speed (b): Eq. (8) on the heliocentric speed against the optimal orbit's at the same time;
* each also ``-extended`` (c): flown on past the plan's arrival date, coasting, for 60 days, while the
  closest approach (the minimum of relative speed / escape speed, the paper's definition) is sought.

Printed per mode: the classes A-F, the fractions within 1 Mars radius at under 5 m/s, 10 Mars radii at
under 20 m/s and 70 Mars radii at under 80 m/s (at the closest approach), the median plain minimum
distance, and the commanded voltage against its limits over the thrust arcs.

Part 2, the margin cost: the plan is flown at full thrust, and the sail keeps a thrust margin for the
guidance. A sail that flies the same payload without margin has a_c (1 + margin): t_f of earth_mars
solved (verified, :func:`esail_opt.nav.verify.solve_verified`) with a_c = 0.5 (1 + margin) mm/s^2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PAPER = {
    40: {"A": 0, "B": 1, "C": 14, "D": 42, "E": 43, "F": 16},
    10: {"A": 7, "B": 32, "C": 37, "D": 19, "E": 5, "F": 3},
}
PAPER_FRACTIONS_40KV = "85 % within ~10 R_M at < 20 m/s; 100 % within ~70 R_M at < 80 m/s"
MODES = (
    "passive",
    "active-speed-gain",
    "active-orbital-speed",
    "passive-extended",
    "active-speed-gain-extended",
    "active-orbital-speed-extended",
)


def readings(plan, record, runs: int, seed: int, margin: float) -> dict:
    from esail_opt.nav.montecarlo import run_ensemble

    out = {}
    for kv in (40, 10):
        for mode in MODES:
            r = run_ensemble(plan, record, runs, mode, seed, kv * 1e3, margin)
            out[(kv, mode)] = r.summary()
    return out


def print_readings(res: dict, runs: int, seed: int, margin: float) -> None:
    short = {"passive": "pass", "active-speed-gain": "a:gain", "active-orbital-speed": "b:orbv"}
    label = lambda m: short[m.replace("-extended", "")] + ("+ext" if m.endswith("-extended") else "")
    for kv in (40, 10):
        print(
            f"\nTable 2 at V0 = {kv} kV ({runs} launches, seed {seed}, embedded OMNI, margin {margin:g});"
            " a: speed-gain reading, b: orbital-speed reading, +ext: flown 60 days past arrival"
        )
        print("class " + "".join(f"{label(m):>11s}" for m in MODES) + "      paper")
        for k in "ABCDEF":
            print(f"  {k}   " + "".join(f"{res[(kv, m)]['classes'][k]:11d}" for m in MODES) + f"{PAPER[kv][k]:11d}")
        rows = [
            ("<1 R_M, <5 m/s %", "fraction_within_1_mars_radius_under_5_m_s", 100),
            ("<10 R_M, <20 m/s %", "fraction_within_10_mars_radii_under_20_m_s", 100),
            ("<70 R_M, <80 m/s %", "fraction_within_70_mars_radii_under_80_m_s", 100),
            ("median CA, R_M", "median_distance_mars_radii", 1),
            ("median v_rel, m/s", "median_relative_speed_m_s", 1),
            ("median min dist, R_M", "median_min_distance_mars_radii", 1),
            ("at V0, % thrust", "fraction_at_max_voltage", 100),
            ("at 0, % thrust", "fraction_at_zero_voltage", 100),
            ("mean V/V0", "mean_voltage_fraction", 1),
            ("wall s", "wall_seconds", 1),
        ]
        for name, key, f in rows:
            print(f"{name:20s}"[:20] + "".join(f"{f * res[(kv, m)][key]:11.3g}" for m in MODES))
        if kv == 40:
            print(f"paper (40 kV, active): {PAPER_FRACTIONS_40KV}")


def margin_cost(margins=(0.0, 0.1, 0.2, 0.4)) -> list[dict]:
    import tomllib

    from esail_opt.nav.verify import solve_verified
    from esail_opt.ocp.problem import Problem

    data = tomllib.loads((ROOT / "problems" / "earth_mars.toml").read_text())
    rows = []
    for m in margins:
        a_mm = 0.5 * (1.0 + m)
        d = {**data, "sail": {**data["sail"], "characteristic_acceleration_mm_s2": a_mm}}
        v = solve_verified(Problem.from_dict(d, source=f"earth_mars a_c = {a_mm:g} mm/s^2"))
        rows.append(
            {
                "margin": m,
                "a_c_mm_s2": a_mm,
                "t_f_days": v.solution.tf_days,
                "verified": bool(v.verified),
                "coast_days": [b - a for a, b in v.solution.coast_arcs_days],
                "seconds": v.seconds,
            }
        )
    t_ref = rows[0]["t_f_days"]
    for r in rows:
        r["saving_days"] = t_ref - r["t_f_days"]  # what keeping the margin for guidance costs
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--margin", type=float, default=0.4)
    ap.add_argument("--no-margin-cost", action="store_true")
    ap.add_argument("--no-readings", action="store_true")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)

    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solve import solve
    from esail_opt.wind.omni import embedded_omni

    print(f"table2_readings: os.cpu_count() = {os.cpu_count()}, Python {sys.version.split()[0]}")
    report = {"cpu_count": os.cpu_count()}
    if not args.no_readings:
        plan = plan_from_solution(solve(Problem.from_file(ROOT / "problems" / "earth_mars.toml")))
        print(f"plan: earth_mars, t_f = {plan.t_end_s / 86400:.2f} d")
        record = embedded_omni(gaps="stack")
        res = readings(plan, record, args.runs, args.seed, args.margin)
        print_readings(res, args.runs, args.seed, args.margin)
        report["readings"] = {f"{kv}kV/{m}": s for (kv, m), s in res.items()}
    if not args.no_margin_cost:
        rows = margin_cost()
        print("\nmargin cost: earth_mars solved (verified) with a_c = 0.5 (1 + margin) mm/s^2")
        print("(a sail sized for the same payload without margin has a_c (1 + margin); the plan flies 0.5)")
        print("margin  a_c mm/s^2   t_f days  cost of the margin, days  coast days  verified  solve s")
        for r in rows:
            coast = ", ".join(f"{c:.1f}" for c in r["coast_days"]) or "-"
            print(
                f"{r['margin']:6.2f}  {r['a_c_mm_s2']:10.3f} {r['t_f_days']:10.2f} {r['saving_days']:25.2f}  "
                f"{coast:>10s}  {str(r['verified']):>8s} {r['seconds']:8.1f}"
            )
        report["margin_cost"] = rows
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
