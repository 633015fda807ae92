"""Subcommands for the solar wind and for flying plans through it: ``wind``, ``navigate``.

Thin over :mod:`esail_opt.wind` (records and statistics) and :mod:`esail_opt.nav.montecarlo`
(ensembles of spacecraft flying one plan).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from esail_opt.cli.common import add_parser, plots, print_json, progress_enabled
from esail_opt.cli.options import HOURS, RUNS, SEED, number
from esail_opt.errors import DataError

WIND_HELP = (
    "omni (the embedded OMNI2 1999-2018 record) | omni:DIR (NASA omni2_YYYY.dat files) | "
    "synthetic (calibrated to OMNI2, seeded) | nominal (the constant design wind)"
)
NAVIGATE_FILES = ("ensemble.json", "ensemble.csv", "closest_approach.png")
CLASS_LABELS = (">= 1", "0.1 - 1", "0.01 - 0.1", "0.001 - 0.01", "< 0.001", "residual < 1 m/s")
MODE_HELP = (
    "passive: the plan's commands at the nominal voltage (T&J 2009 Sec. 5); active: T&J 2009 Eq. (8) "
    "voltage steps (options --reading, --extend-days); closed-loop (or replan): onboard navigation (daily "
    "position fixes, the accelerometer), the voltage servoed to the commanded thrust, the rest of the transfer "
    "re-solved from the estimated state (every 14 days, when the predicted miss passes --replan-threshold-km or "
    "2 m/s, at every guidance boundary of the last 20 days), to the plan's arrival date or, when the wind set "
    "the spacecraft back, up to --delay-days later. The names of earlier versions (active-orbital-speed, "
    "active-speed-gain-extended, ...) are accepted"
)
SIZING_HELP = (
    "the sail: --margin M (the sail gives (1 + M) x the plan's acceleration at V0 in the design wind; "
    "default 0.4, T&J 2009's 40 kV active sail), --mean-margin M (over the mean of the wind record flown), "
    "--payload-fraction ETA, or --sizing paper (T&J 2009: passive, the record mean; active and closed "
    "loop, eta 0.60 at 40 kV and the same margin over the record mean at another V0)"
)


def _mode(text: str) -> str:
    from esail_opt.errors import EsailError
    from esail_opt.nav.modes import resolve_mode

    try:
        resolve_mode(text)
    except EsailError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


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
    rows += [
        f"{record.hours[i]:.0f},{float(record.density_m3[i]):.6e},{float(record.speed_m_s[i]):.6e}" for i in range(n)
    ]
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


def _navigate_settings(args: argparse.Namespace) -> dict:
    """The keyword arguments of run_ensemble that the options give (sizing, mode options, truth, guidance)."""
    from esail_opt.nav.modes import resolve_mode
    from esail_opt.nav.sizing import Sizing

    out: dict = {"reading": args.reading, "extend_days": args.extend_days}
    if args.sizing == "paper":
        out["sizing"] = Sizing("paper")
    elif args.mean_margin is not None:
        out["sizing"] = Sizing("mean-margin", args.mean_margin)
    elif args.payload_fraction is not None:
        out["sizing"] = Sizing("payload-fraction", args.payload_fraction)
    else:
        out["sizing"] = Sizing("design-margin", 0.4 if args.margin is None else args.margin)
    if args.target_radius_km is not None:
        out["target_radius_m"] = args.target_radius_km * 1e3
    closed = resolve_mode(args.mode, args.reading, args.extend_days).mode.closed_loop
    loop_options = {k: getattr(args, k) for k in CLOSED_LOOP_OPTIONS if getattr(args, k) is not None}
    if not closed:
        if loop_options:
            raise DataError(
                f"--mode {args.mode}: --{next(iter(loop_options)).replace('_', '-')} is an option of --mode closed-loop"
            )
        return out
    from esail_opt.nav.closed_loop import GuidanceSettings
    from esail_opt.nav.navigation_model import NavigationModel
    from esail_opt.nav.truth import TruthModel

    truth = TruthModel.ideal() if args.ideal_truth else TruthModel()
    truth_keys = {
        "pointing_bias_deg": "pointing_bias_deg",
        "pointing_noise_deg": "pointing_noise_deg",
        "thrust_error_fraction": "thrust_error_fraction",
        "truth_law": "law",
    }
    out["truth"] = replace(truth, **{field: loop_options[k] for k, field in truth_keys.items() if k in loop_options})
    out["navigation"] = NavigationModel(
        **{k: loop_options[k] for k in ("position_sigma_km", "fix_interval_days") if k in loop_options}
    )
    out["guidance"] = GuidanceSettings(
        threshold_km=args.replan_threshold_km,
        **{k: loop_options[k] for k in ("cap_fraction", "cap_quantile", "delay_days") if k in loop_options},
    )
    return out


CLOSED_LOOP_OPTIONS = (
    "pointing_bias_deg",
    "pointing_noise_deg",
    "thrust_error_fraction",
    "truth_law",
    "position_sigma_km",
    "fix_interval_days",
    "cap_fraction",
    "cap_quantile",
    "delay_days",
)


def _cmd_navigate(args: argparse.Namespace) -> int:
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.montecarlo import run_ensemble
    from esail_opt.output_folder import OutputFolder

    folder = OutputFolder(args.out, "navigate", NAVIGATE_FILES) if args.out else None
    settings = _navigate_settings(args)  # refuses bad combinations before any work
    if folder:
        folder.check()  # before any flight
    plan = load_plan(args.plan)
    record = wind_source(args.wind, None, args.seed)
    result = run_ensemble(
        plan,
        record,
        args.runs,
        args.mode,
        args.seed,
        args.voltage_kv * 1e3,
        scheduler=args.scheduler,
        checkpoint=args.checkpoint,
        progress=progress_enabled(args),
        replan_threshold_km=args.replan_threshold_km,
        **settings,
    )
    summary = result.summary()
    if folder:
        with folder.writing() as stage:
            paths = list(result.save(stage)) + [plots().ensemble_figure(result, stage / "closest_approach.png")]
        summary["files"] = [str(folder.final(p, stage)) for p in paths]
    if args.json:
        print_json(summary)
        return 0
    print_navigation_summary(summary, args.runs)
    return 0


def print_navigation_summary(summary: dict, runs: int) -> None:
    """The ensemble summary as text: the classes, the fractions in the target's radius, what the mode did."""
    c, body, sized = summary["classes"], summary["target_body"], summary["sizing"]
    flown = summary["settings"]
    mode = summary["mode"] + (
        f" (reading {flown['reading']}, {flown['extend_days']:g} days past the arrival)"
        if summary["mode"] == "active"
        else ""
    )
    print(f"{runs} spacecraft, {mode} navigation, wind {summary['wind']}, V0 = {summary['max_voltage_kv']:g} kV")
    print(
        f"sail: {sized['rule']}: payload fraction {sized['payload_fraction']:.3f}, margin {sized['design_margin']:.3f} "
        f"over the design wind, {sized['record_mean_margin']:.3f} over the record's mean"
    )
    if "truth" in flown:
        t, n = flown["truth"], flown["navigation"]
        print(
            f"truth: pointing bias {t['pointing_bias_deg']:g} deg, noise {t['pointing_noise_deg']:g} deg, thrust "
            f"{100 * (1 + t['thrust_error_fraction']):g} % of the model's, law {t['law']}; fixes {n['position_sigma_km']:g} km "
            f"every {n['fix_interval_days']:g} d"
        )
    radius = summary["target_radius_km"]
    print(f"closest approach to {body} (radius {radius:,.0f} km), classes of T&J 2009 Table 2")
    print("class  relative speed / escape speed   count")
    for k, label in zip("ABCDEF", CLASS_LABELS):
        count = "n/a" if c[k] is None else f"{c[k]:5d}"
        print(f"  {k}    {label:30s} {count:>5s}")
    if c["A"] is None:
        print(f"  ({body} has no mass in the plan: classes A-E need an escape speed)")
    one, many = (f"{body} radius", f"{body} radii") if c["A"] is not None else ("target radius", "target radii")
    print(
        f"median closest approach {summary['median_distance_km']:.0f} km ({summary['median_distance_target_radii']:.2f} "
        f"{many}), median relative speed {summary['median_relative_speed_m_s']:.2f} m/s"
    )
    for key, label in (
        ("fraction_within_1_target_radius_under_5_m_s", f"within 1 {one} at under 5 m/s"),
        ("fraction_within_10_target_radii_under_20_m_s", f"within 10 {many} at under 20 m/s"),
        ("fraction_within_70_target_radii_under_80_m_s", f"within 70 {many} at under 80 m/s"),
    ):
        print(f"{label:44s} {100 * summary[key]:5.1f} %")
    if summary.get("fraction_at_max_voltage") is not None:
        print(
            f"voltage over the thrust arcs: at V0 {100 * summary['fraction_at_max_voltage']:.1f} %, at 0 "
            f"{100 * summary['fraction_at_zero_voltage']:.1f} %, mean V / V0 {summary['mean_voltage_fraction']:.3f}"
        )
    if "median_arrival_delay_days" in summary:
        print(
            f"re-solves {summary['replans']}, not reaching the acceptance {summary['replan_failures']}; arrival delay "
            f"median {summary['median_arrival_delay_days']:g} d, at most {summary['max_arrival_delay_days']:g} d, "
            f"{100 * summary['fraction_arriving_late']:.0f} % late; thrust command mean "
            f"{100 * summary['mean_command_fraction_of_cap']:.1f} % of the cap, thrust angle at most "
            f"{summary['max_cone_angle_deg']:.2f} deg (limit {summary['cone_limit_deg']:.2f})"
        )
    print(f"wall time {summary['wall_seconds']:.1f} s")
    for f in summary.get("files", []):
        print(f"file: {f}")


def register(sub) -> None:
    """Add the ``wind`` and ``navigate`` subcommands to an argparse subparsers object."""
    p = add_parser(
        sub,
        "wind",
        "solar wind records: statistics or an hourly sample",
        """
  esail-opt wind stats --wind omni
  esail-opt wind stats --wind synthetic --seed 3 --json
  esail-opt wind sample --wind synthetic --hours 8766 --seed 1 --out wind.csv""",
    )
    p.add_argument(
        "action",
        choices=("stats", "sample"),
        help="stats: moments, correlation, memory, 27-day recurrence; sample: hourly CSV",
    )
    p.add_argument("--wind", default="synthetic", metavar="SOURCE", help=WIND_HELP)
    p.add_argument(
        "--hours",
        type=HOURS,
        metavar="N",
        help="length of a synthetic or nominal record, and of the sample (default: 20 years; "
        "a sample of OMNI: the whole record)",
    )
    p.add_argument("--seed", type=SEED, default=0, help="seed of the synthetic wind")
    p.add_argument("--out", metavar="FILE", help="sample: CSV file to write (default: standard output)")
    p.add_argument("--json", action="store_true", help="stats: print as JSON")
    p.set_defaults(func=_cmd_wind)

    p = add_parser(
        sub,
        "navigate",
        "fly a plan through a solar wind with many spacecraft (Monte Carlo)",
        """
  esail-opt navigate out/earth_mars/plan.json --wind omni --runs 100 --out out/nav
  esail-opt navigate out/earth_mars/plan.json --mode passive --runs 100 --json
  esail-opt navigate out/earth_mars/plan.json --mode closed-loop --wind omni --runs 100 --voltage-kv 20
  esail-opt navigate out/earth_mars/plan.json --mode closed-loop --wind omni --voltage-kv 10 --sizing paper
  esail-opt navigate out/earth_mars/plan.json --runs 1000 --scheduler dask-local --checkpoint out/ckpt""",
    )
    p.add_argument("plan", metavar="PLAN", help="plan.json written by `esail-opt solve --out` or `esail-opt run`")
    p.add_argument("--wind", default="synthetic", metavar="SOURCE", help=WIND_HELP)
    p.add_argument("--mode", type=_mode, default="active", metavar="{passive,active,closed-loop}", help=MODE_HELP)
    p.add_argument(
        "--reading",
        choices=("speed-gain", "orbital-speed"),
        help="active: the speed Eq. (8) compares (default speed-gain, the accelerometer-integrated gain)",
    )
    p.add_argument(
        "--extend-days",
        type=number(0.0, 115.0),
        metavar="DAYS",
        help="active: days flown on past the arrival date, coasting, while the closest approach is sought (default 60)",
    )
    p.add_argument("--runs", type=RUNS, default=100, help="number of spacecraft (launch dates drawn from the record)")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the launch dates (and of a synthetic wind)")
    p.add_argument("--voltage-kv", type=number(1.0, 100.0), default=40.0, help="maximum tether voltage V0, kV")
    sizing = p.add_mutually_exclusive_group()
    sizing.add_argument("--margin", type=number(0.0, 5.0), help=SIZING_HELP)
    sizing.add_argument("--mean-margin", type=number(0.0, 5.0), help="see --margin")
    sizing.add_argument("--payload-fraction", type=number(0.0, 0.99), help="see --margin")
    sizing.add_argument("--sizing", choices=("paper",), help="see --margin")
    p.add_argument(
        "--target-radius-km",
        type=number(0.0, 1e9, low_open=True),
        help="the radius arrivals are counted in (default: the planet's; 10,000 km for a small body or an orbit)",
    )
    loop = p.add_argument_group(
        "closed loop: the truth flown against the guidance's model, the navigation, the guidance"
    )
    loop.add_argument(
        "--pointing-bias-deg",
        type=number(0.0, 30.0),
        help="pointing bias of the thrust direction per spacecraft (default 0.5, esail_opt.nav.truth)",
    )
    loop.add_argument(
        "--pointing-noise-deg",
        type=number(0.0, 30.0),
        help="pointing noise, 1-sigma per axis, redrawn at every guidance boundary (default 1.0)",
    )
    loop.add_argument(
        "--thrust-error-fraction",
        type=number(-0.5, 0.5),
        help="the real sail's thrust over the model's, minus 1 (default -0.05: T&J 2009 Sec. 7)",
    )
    loop.add_argument(
        "--truth-law",
        choices=("plan", "coned"),
        help="the law the truth flies: the plan's, or the coned sail of T&J 2017 (k = 0.1)",
    )
    loop.add_argument(
        "--ideal-truth",
        action="store_true",
        help="the truth is the guidance's model (no pointing or thrust error; the options above still apply)",
    )
    loop.add_argument("--position-sigma-km", type=number(0.0, 1e5), help="1-sigma of a position fix (default 3 km)")
    loop.add_argument("--fix-interval-days", type=number(1.0 / 24.0, 30.0), help="days between fixes (default 1)")
    loop.add_argument(
        "--cap-fraction",
        type=number(1e-3, 1.0),
        help="plan the far commands within this fraction of the thrust at V0 in the design wind (default: "
        "the thrust at V0 that 80 %% of the record's hours give)",
    )
    loop.add_argument(
        "--cap-quantile",
        type=number(0.0, 0.5),
        help="the far commands within the thrust at V0 that all but this share of the record's hours give "
        "(default 0.2)",
    )
    loop.add_argument(
        "--delay-days",
        type=number(0.0, 115.0),
        help="the arrival may come up to this much later than the plan's (default 30)",
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster: its scheduler address, or dask-local")
    p.add_argument("--checkpoint", metavar="DIR", help="save finished chunks here; a rerun resumes")
    p.add_argument(
        "--replan-threshold-km",
        type=number(0.0, 1e9, low_open=True),
        default=1e4,
        help="closed loop: re-solve when the predicted arrival miss passes this, km (besides every 14 days and, "
        "in the last 20 days, at every guidance boundary)",
    )
    p.add_argument("--out", metavar="DIR", help="write ensemble.json, ensemble.csv and closest_approach.png here")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_navigate)
