"""The closed loop with the paper's sails: arrivals, Table 2, the margin trade, other plans and the cost.

    PYTHONPATH=. python benchmarks/closed_loop.py [--runs 100] [--seeds 1,2,3] [--trade-runs 50] [--quick]

Every row flies the verified plan of a shipped problem from random launch hours of the embedded
OMNI2 record (the same hours for every mode of one seed) and reports the share of the launches
within 1 target radius at under 5 m/s, within 10 radii at under 20 m/s, Table 2's classes, the
median miss, the arrival delay of the closed loop and the wall time of ``run_ensemble``.

1. earth_mars, closed loop, margin 0.4 over the design wind (T&J 2009's 40 kV active sail, eta
   0.60), the truth's default errors (esail_opt.nav.truth) on, on several seeds; the same with the
   truth the guidance's own model; with the errors 2 deg noise, 1 deg bias, a thrust 3 % short; at
   20 kV margin 0.4; at 10 kV with the paper's sizing; and the active ensemble beside it (the cost).
2. Table 2 at 40 and 10 kV, active navigation, the paper's sizing, beside the paper's classes.
3. The margin trade: margins 0.1-1.0 at 40 and 20 kV, the closed loop's arrivals against the
   transfer time a sail of that margin could fly with the same payload (a_c (1 + margin)).
4. Other plans: earth_mars_flat, asteroid_rendezvous and earth_venus under passive, active and
   closed-loop navigation, in the target's own radius.
``--quick``: one seed, 20 launches, sections 1 and 4 only.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PAPER_TABLE2 = {
    40: {"A": 0, "B": 1, "C": 14, "D": 42, "E": 43, "F": 16},
    10: {"A": 7, "B": 32, "C": 37, "D": 19, "E": 5, "F": 3},
}
TRADE_MARGINS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
OTHER_PLANS = ("earth_mars_flat", "asteroid_rendezvous", "earth_venus")
HEADER = (
    "| case | target | <1 R, <5 m/s | <10 R, <20 m/s | A B C D E F | median km | median m/s | "
    "delay d (median, max) | wall s |\n|---|---|---|---|---|---|---|---|---|"
)


def row(label: str, res) -> str:
    s = res.summary()
    c = s["classes"]
    classes = " ".join("-" if c[k] is None else str(c[k]) for k in "ABCDEF")
    delay = (
        f"{s['median_arrival_delay_days']:g}, {s['max_arrival_delay_days']:g}"
        if "median_arrival_delay_days" in s
        else "-"
    )
    return (
        f"| {label} | {s['target_body']} ({s['target_radius_km']:,.0f} km) | "
        f"{100 * s['fraction_within_1_target_radius_under_5_m_s']:.0f} % | "
        f"{100 * s['fraction_within_10_target_radii_under_20_m_s']:.0f} % | {classes} | "
        f"{s['median_distance_km']:.0f} | {s['median_relative_speed_m_s']:.2f} | {delay} | {s['wall_seconds']:.1f} |"
    )


def verified_plan(name: str, tmp: Path, overrides=()):
    from esail_opt.nav.io import load_plan, save_plan
    from esail_opt.nav.verify import solve_verified
    from esail_opt.ocp.problem import Problem

    outcome = solve_verified(Problem.from_file(ROOT / "problems" / f"{name}.toml").with_overrides(list(overrides)))
    return load_plan(save_plan(outcome.plan, tmp / f"{name}_{len(overrides)}.json")), outcome.solution.tf_days


def section_done_when(plan, omni, runs: int, seeds: list[int], report: dict) -> None:
    from esail_opt.nav.montecarlo import run_ensemble
    from esail_opt.nav.sizing import Sizing
    from esail_opt.nav.truth import TruthModel

    print("\n## 1. earth_mars, the closed loop with the paper's sails (embedded OMNI2)\n")
    print(HEADER)
    out = report.setdefault("done_when", {})
    ratios = []
    for seed in seeds:
        closed = run_ensemble(plan, omni, runs, "closed-loop", seed, margin=0.4)
        print(row(f"40 kV, margin 0.4, default truth, seed {seed}", closed))
        out[f"40kV_m0.4_seed{seed}"] = closed.summary()
        if seed == seeds[0]:
            active = run_ensemble(plan, omni, runs, "active", seed, margin=0.4)
            print(row(f"40 kV, margin 0.4, active (Eq. 8), seed {seed}", active))
            ratios.append(closed.wall_seconds / active.wall_seconds)
    seed = seeds[0]
    cases = (
        ("40 kV, margin 0.4, ideal truth", dict(margin=0.4, truth=TruthModel.ideal())),
        (
            "40 kV, margin 0.4, 2 deg noise, 1 deg bias, thrust -3 %",
            dict(
                margin=0.4, truth=TruthModel(pointing_bias_deg=1.0, pointing_noise_deg=2.0, thrust_error_fraction=-0.03)
            ),
        ),
        ("20 kV, margin 0.4, default truth", dict(margin=0.4, max_voltage_v=20e3)),
        ("10 kV, paper sizing, default truth", dict(sizing=Sizing("paper"), max_voltage_v=10e3)),
    )
    for label, kwargs in cases:
        r = run_ensemble(plan, omni, runs, "closed-loop", seed, **kwargs)
        print(row(f"{label}, seed {seed}", r))
        out[label] = r.summary()
    for r in ratios:
        print(f"\nwall time, closed loop / active: {r:.1f}x")
    report["cost_ratio"] = ratios


def section_table2(plan, omni, runs: int, seed: int, report: dict) -> None:
    from esail_opt.nav.montecarlo import run_ensemble
    from esail_opt.nav.sizing import Sizing

    print(f"\n## 2. Table 2, active navigation, the paper's sizing ({runs} launches, seed {seed})\n")
    print("| class | 40 kV ours | 40 kV paper | 10 kV ours | 10 kV paper |\n|---|---|---|---|---|")
    res = {
        kv: run_ensemble(plan, omni, runs, "active", seed, kv * 1e3, sizing=Sizing("paper")).summary()
        for kv in (40, 10)
    }
    for k in "ABCDEF":
        print(
            f"| {k} | {res[40]['classes'][k]} | {PAPER_TABLE2[40][k]} | {res[10]['classes'][k]} | {PAPER_TABLE2[10][k]} |"
        )
    for kv in (40, 10):
        diff = sum(abs(res[kv]["classes"][k] - PAPER_TABLE2[kv][k]) for k in "ABCDE")
        s = res[kv]["sizing"]
        print(
            f"\n{kv} kV: summed |ours - paper| over A-E = {diff}; eta {s['payload_fraction']:.3f}, margin "
            f"{s['design_margin']:.3f} over the design wind, {s['record_mean_margin']:.3f} over the record's mean; "
            f"D + E = {res[kv]['classes']['D'] + res[kv]['classes']['E']} (paper "
            f"{PAPER_TABLE2[kv]['D'] + PAPER_TABLE2[kv]['E']})"
        )
        report[f"table2_{kv}kV"] = {
            "ours": res[kv]["classes"],
            "paper": PAPER_TABLE2[kv],
            "summed_difference_A_E": diff,
            "sizing": s,
        }


def section_trade(plan, tf_days: float, omni, runs: int, seed: int, tmp: Path, report: dict) -> None:
    from esail_opt.nav.montecarlo import run_ensemble

    print(f"\n## 3. The margin trade (closed loop, default truth, {runs} launches, seed {seed})\n")
    print(
        "| margin | t_f with a_c (1 + margin), d | transfer-time cost, d | 40 kV: <1 R_M, <5 m/s | 40 kV: median delay d "
        "| 20 kV: <1 R_M, <5 m/s | 20 kV: median delay d |\n|---|---|---|---|---|---|---|"
    )
    rows = []
    a_mm = plan.sail["characteristic_acceleration_m_s2"] * 1e3
    for m in TRADE_MARGINS:
        _, faster = verified_plan("earth_mars", tmp, [f"sail.characteristic_acceleration_mm_s2={a_mm * (1 + m)!r}"])
        cells = {}
        for kv in (40, 20):
            try:
                s = run_ensemble(plan, omni, runs, "closed-loop", seed, kv * 1e3, margin=m).summary()
                cells[kv] = (
                    f"{100 * s['fraction_within_1_target_radius_under_5_m_s']:.0f} %",
                    f"{s['median_arrival_delay_days']:g}",
                )
            except Exception as exc:  # a sail the guidance refuses: say why in the table
                cells[kv] = (f"refused: {str(exc)[:60]}", "-")
        print(
            f"| {m:.1f} | {faster:.2f} | {tf_days - faster:.2f} | {cells[40][0]} | {cells[40][1]} | {cells[20][0]} | "
            f"{cells[20][1]} |"
        )
        rows.append(
            {
                "margin": m,
                "tf_days_at_larger_a_c": faster,
                "cost_days": tf_days - faster,
                "40kV": cells[40],
                "20kV": cells[20],
            }
        )
    report["trade"] = rows
    print(f"\nfigure: {trade_figure(rows, ROOT / 'docs' / 'figures' / 'margin_trade.png')}")


def _share(cell: str) -> float:
    """The share (0-1) of a trade table cell ("85 %"), NaN where the guidance refused the sail."""
    return float(cell.split()[0]) / 100 if cell.endswith("%") else float("nan")


def trade_figure(rows: list[dict], path: Path) -> Path:
    """The margin trade in one figure: arrivals within 1 target radius and the transfer-time cost, against the margin."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    margins = [r["margin"] for r in rows]
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for kv, style in (("40kV", "o-"), ("20kV", "s--")):
        ax.plot(
            margins,
            [100 * _share(r[kv][0]) for r in rows],
            style,
            label=f"closed loop, {kv[:-2]} kV: within 1 R_M, < 5 m/s",
        )
    ax.set_xlabel("sail margin over the design wind")
    ax.set_ylabel("launches arriving (%)")
    ax.set_ylim(0, 105)
    ax.grid(alpha=0.3)
    cost = ax.twinx()
    cost.plot(margins, [r["cost_days"] for r in rows], "k:", marker="^", label="transfer-time cost (d)")
    cost.set_ylabel("days a sail of that margin could save at full thrust")
    lines = ax.get_lines() + cost.get_lines()
    ax.legend(lines, [line.get_label() for line in lines], fontsize=8, loc="center right")
    ax.set_title("earth_mars: what the margin buys (embedded OMNI2, default truth errors)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def section_other_plans(omni, runs: int, seed: int, tmp: Path, report: dict) -> None:
    from esail_opt.nav.montecarlo import run_ensemble

    print(f"\n## 4. Other plans and targets ({runs} launches, seed {seed}, margin 0.4)\n")
    print(HEADER)
    for name in OTHER_PLANS:
        plan, _ = verified_plan(name, tmp)
        for mode in ("passive", "active", "closed-loop"):
            r = run_ensemble(plan, omni, runs, mode, seed, margin=0.4)
            print(row(f"{name}, {mode}", r))
            report[f"{name}_{mode}"] = r.summary()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--trade-runs", type=int, default=50)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    from esail_opt.wind.omni import embedded_omni

    t0 = time.perf_counter()
    seeds = [int(x) for x in args.seeds.split(",")]
    runs = 20 if args.quick else args.runs
    if args.quick:
        seeds = seeds[:1]
    print(f"closed_loop benchmark: os.cpu_count() = {os.cpu_count()}, Python {sys.version.split()[0]}")
    tmp = Path(tempfile.mkdtemp())
    omni = embedded_omni(gaps="stack")
    plan, tf_days = verified_plan("earth_mars", tmp)
    print(
        f"plan: earth_mars, t_f = {tf_days:.2f} d, a_c = {plan.sail['characteristic_acceleration_m_s2'] * 1e3:g} mm/s^2"
    )
    report: dict = {"cpu_count": os.cpu_count(), "runs": runs, "seeds": seeds}
    section_done_when(plan, omni, runs, seeds, report)
    if not args.quick:
        section_table2(plan, omni, runs, seeds[0], report)
        section_trade(plan, tf_days, omni, args.trade_runs, seeds[0], tmp, report)
    section_other_plans(omni, runs, seeds[0], tmp, report)
    print(f"\nbenchmark wall time {time.perf_counter() - t0:.0f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
