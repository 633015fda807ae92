"""Subcommands for the solar wind and for flying plans through it: ``wind``, ``navigate``.

Thin over :mod:`esail_opt.wind` (records and statistics) and :mod:`esail_opt.nav.montecarlo`
(ensembles of spacecraft flying one plan).
"""

from __future__ import annotations

import argparse
import sys

from esail_opt.cli.common import add_parser, plots, print_json, progress_enabled
from esail_opt.cli.options import HOURS, RUNS, SEED, number
from esail_opt.errors import DataError

WIND_HELP = ("omni (the embedded OMNI2 1999-2018 record) | omni:DIR (NASA omni2_YYYY.dat files) | "
             "synthetic (calibrated to OMNI2, seeded) | nominal (the constant design wind)")
NAVIGATE_FILES = ("ensemble.json", "ensemble.csv", "closest_approach.png")
CLASS_LABELS = (">= 1", "0.1 - 1", "0.01 - 0.1", "0.001 - 0.01", "< 0.001", "residual < 1 m/s")
# esail_opt.nav.flight.MODES and "replan" (spelled out here: the command line does not import CasADi to parse)
_FLIGHT_MODES = ("passive", "active", "active-speed-gain", "active-orbital-speed")
NAV_MODES = _FLIGHT_MODES + tuple(m + "-extended" for m in _FLIGHT_MODES) + ("replan",)
MODE_HELP = ("passive: nominal voltage; active: T&J 2009 Eq. (8) voltage steps, the default reading "
             "(active-speed-gain-extended); active-speed-gain: Eq. (8) on the accelerometer-integrated propulsive speed "
             "gain against the plan's; active-orbital-speed: Eq. (8) on the orbital speed against the optimal "
             "orbit's; ...-extended: fly on past the arrival date, coasting, for 60 days while the closest "
             "approach is sought; replan: closed loop: daily position fixes and the accelerometer, the voltage servoed "
             "to the commanded thrust, the rest of the transfer re-solved from the estimated state to a rendezvous on the "
             "plan's arrival date (every 14 days, when the predicted miss passes --replan-threshold-km or 2 m/s, at every "
             "guidance boundary of the last 20 days)")


def wind_source(spec: str, hours: int | None = None, seed: int = 0):
    """A wind record from 'omni' (the embedded OMNI2 1999-2018 record), 'omni:DIR' (OMNI2 files; gaps
    time-stacked in both), 'synthetic' or 'nominal'."""
    from esail_opt.wind.omni import embedded_omni, read_omni
    from esail_opt.wind.synthetic import SyntheticWind, nominal_wind

    if spec.startswith("omni:"):
        return read_omni(spec[5:], gaps="stack")
    if spec == "omni":
        return embedded_omni(gaps="stack")
    if spec == "synthetic":
        return SyntheticWind().sample(hours or 20 * 8766, seed=seed)
    if spec == "nominal":
        return nominal_wind(hours or 20 * 8766)
    raise DataError(f"--wind {spec!r}: allowed: {WIND_HELP}")


def sample_csv(record, hours: int | None) -> str:
    """The record as CSV: a header with units, then plain numbers."""
    n = min(len(record), hours or len(record))
    rows = ["hours_since_start,density_m3,speed_m_s"]
    rows += [f"{record.hours[i]:.0f},{float(record.density_m3[i]):.6e},{float(record.speed_m_s[i]):.6e}" for i in range(n)]
    return "\n".join(rows) + "\n"


def _text(value) -> str:
    if value is None:
        return "n/a"
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def _cmd_wind(args: argparse.Namespace) -> int:
    from esail_opt.wind.statistics import wind_statistics

    record = wind_source(args.wind, args.hours, args.seed)
    if args.action == "stats":
        s = {"source": record.source, **wind_statistics(record)}
        if args.json:
            print_json(s)
        else:
            print("\n".join(f"{k:30s} {_text(v)}" for k, v in s.items()))
        return 0
    from esail_opt.io_atomic import write_text_atomic

    text = sample_csv(record, args.hours)
    if args.out:
        print(write_text_atomic(args.out, text))
    else:
        sys.stdout.write(text)
    return 0


def _cmd_navigate(args: argparse.Namespace) -> int:
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.montecarlo import run_ensemble

    from esail_opt.output_folder import OutputFolder

    folder = OutputFolder(args.out, "navigate", NAVIGATE_FILES) if args.out else None
    if folder:
        folder.check()  # before any flight
    plan = load_plan(args.plan)
    record = wind_source(args.wind, None, args.seed)
    if args.margin is None:
        args.margin = 1.0 if args.mode == "replan" else 0.4
    result = run_ensemble(plan, record, args.runs, args.mode, args.seed, args.voltage_kv * 1e3, args.margin,
                          scheduler=args.scheduler, checkpoint=args.checkpoint, progress=progress_enabled(args),
                          replan_threshold_km=args.replan_threshold_km)
    summary = result.summary()
    if folder:
        with folder.writing() as stage:
            paths = list(result.save(stage)) + [plots().ensemble_figure(result, stage / "closest_approach.png")]
        summary["files"] = [str(folder.final(p, stage)) for p in paths]
    if args.json:
        print_json(summary)
        return 0
    c = summary["classes"]
    print(f"{args.runs} spacecraft, {args.mode} navigation, wind {summary['wind']}, V0 = {args.voltage_kv:g} kV, "
          f"margin {args.margin:g}" + (f" (flies {summary['flight_mode']})" if summary["flight_mode"] != args.mode else ""))
    print("closest approach, classes of T&J 2009 Table 2")
    print("class  relative speed / escape speed   count")
    for k, label in zip("ABCDEF", CLASS_LABELS):
        print(f"  {k}    {label:30s} {c[k]:5d}")
    print(f"median closest approach {summary['median_distance_km']:.0f} km ({summary['median_distance_mars_radii']:.1f} "
          f"Mars radii), median relative speed {summary['median_relative_speed_m_s']:.2f} m/s")
    for key, label in (("fraction_within_1_mars_radius_under_5_m_s", "within 1 Mars radius at under 5 m/s"),
                       ("fraction_within_10_mars_radii_under_20_m_s", "within 10 Mars radii at under 20 m/s"),
                       ("fraction_within_70_mars_radii_under_80_m_s", "within 70 Mars radii at under 80 m/s")):
        print(f"{label:40s} {100 * summary[key]:5.1f} %")
    if summary.get("fraction_at_max_voltage") is not None:
        print(f"voltage over the thrust arcs: at V0 {100 * summary['fraction_at_max_voltage']:.1f} %, at 0 "
              f"{100 * summary['fraction_at_zero_voltage']:.1f} %, mean V / V0 {summary['mean_voltage_fraction']:.3f}")
    if args.mode == "replan":
        print(f"re-solves {summary['replans']}, not reaching the acceptance {summary['replan_failures']}; thrust command "
              f"mean {100 * summary['mean_command_fraction_of_cap']:.1f} % of the cap, cone angle at most "
              f"{summary['max_cone_angle_deg']:.2f} deg (limit {summary['cone_limit_deg']:.2f})")
    print(f"wall time {summary['wall_seconds']:.1f} s")
    for f in summary.get("files", []):
        print(f"file: {f}")
    return 0


def register(sub) -> None:
    """Add the ``wind`` and ``navigate`` subcommands to an argparse subparsers object."""
    p = add_parser(sub, "wind", "solar wind records: statistics or an hourly sample", """
  esail-opt wind stats --wind omni
  esail-opt wind stats --wind synthetic --seed 3 --json
  esail-opt wind sample --wind synthetic --hours 8766 --seed 1 --out wind.csv""")
    p.add_argument("action", choices=("stats", "sample"),
                   help="stats: moments, correlation, memory, 27-day recurrence; sample: hourly CSV")
    p.add_argument("--wind", default="synthetic", metavar="SOURCE", help=WIND_HELP)
    p.add_argument("--hours", type=HOURS, metavar="N",
                   help="length of a synthetic or nominal record, and of the sample (default: 20 years; "
                        "a sample of OMNI: the whole record)")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the synthetic wind")
    p.add_argument("--out", metavar="FILE", help="sample: CSV file to write (default: standard output)")
    p.add_argument("--json", action="store_true", help="stats: print as JSON")
    p.set_defaults(func=_cmd_wind)

    p = add_parser(sub, "navigate", "fly a plan through a solar wind with many spacecraft (Monte Carlo)", """
  esail-opt navigate out/earth_mars/plan.json --wind omni --runs 100 --out out/nav
  esail-opt navigate out/earth_mars/plan.json --mode passive --runs 100 --json
  esail-opt navigate out/earth_mars/plan.json --mode replan --wind omni --runs 100 --voltage-kv 20
  esail-opt navigate out/earth_mars/plan.json --runs 1000 --scheduler dask-local --checkpoint out/ckpt""")
    p.add_argument("plan", metavar="PLAN", help="plan.json written by `esail-opt solve --out` or `esail-opt run`")
    p.add_argument("--wind", default="synthetic", metavar="SOURCE", help=WIND_HELP)
    p.add_argument("--mode", choices=NAV_MODES, default="active", help=MODE_HELP)
    p.add_argument("--runs", type=RUNS, default=100, help="number of spacecraft (launch dates drawn from the record)")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the launch dates (and of a synthetic wind)")
    p.add_argument("--voltage-kv", type=number(1.0, 100.0), default=40.0, help="maximum tether voltage V0, kV")
    p.add_argument("--margin", type=number(0.0, 5.0), default=None,
                   help="thrust margin: the sail gives (1 + margin) times the plan's acceleration at V0 in the design "
                        "wind (default: 0.4, the paper's sizing; 1.0 for --mode replan, which commands up to 0.6 of that)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster: its scheduler address, or dask-local")
    p.add_argument("--checkpoint", metavar="DIR", help="save finished chunks here; a rerun resumes")
    p.add_argument("--replan-threshold-km", type=number(0.0, 1e9, low_open=True), default=1e4,
                   help="replan mode: re-solve when the predicted arrival miss passes this, km (besides every 14 days and, "
                        "in the last 20 days, at every guidance boundary)")
    p.add_argument("--out", metavar="DIR", help="write ensemble.json, ensemble.csv and closest_approach.png here")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_navigate)
