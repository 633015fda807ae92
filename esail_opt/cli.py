"""The ``esail-opt`` command."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from esail_opt import __version__
from esail_opt.errors import EsailError


def _cmd_summary(args: argparse.Namespace) -> int:
    from esail_opt.baseline import format_summary, summary

    s = summary()
    figures = []
    if args.out is not None:
        from esail_opt.plots import physics_figures

        figures = [str(p) for p in physics_figures(Path(args.out))]
        s["figures"] = figures
        (Path(args.out) / "summary.json").write_text(json.dumps(s, indent=2))
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(format_summary(s))
        for f in figures:
            print(f"  figure: {f}")
    return 0


def shipped_problems_dir() -> Path:
    """The ``problems/`` folder beside the package (override with $ESAIL_PROBLEMS_DIR)."""
    import os

    return Path(os.environ.get("ESAIL_PROBLEMS_DIR", Path(__file__).resolve().parents[1] / "problems"))


def resolve_problem_path(name: str) -> Path:
    """A problem file path, or the name of a shipped problem (``earth_mars``)."""
    p = Path(name)
    if p.exists():
        return p
    shipped = shipped_problems_dir() / f"{name.removesuffix('.toml')}.toml"
    if shipped.exists():
        return shipped
    from esail_opt.errors import ProblemError

    names = ", ".join(sorted(f.stem for f in shipped_problems_dir().glob("*.toml")))
    raise ProblemError(f"{name}: no such problem file, nor a shipped problem (shipped: {names})")


def _cmd_problems(args: argparse.Namespace) -> int:
    from esail_opt.ocp.problem import Problem

    for f in sorted(shipped_problems_dir().glob("*.toml")):
        prob = Problem.from_file(f)
        print(f"{f.stem:22s} {prob.description}")
    return 0


def _solve_and_write(args: argparse.Namespace):
    """Solve (optionally refining until the replay meets --replay-tol-km); write files under --out."""
    from esail_opt.nav.io import save_plan
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solution import Solution
    from esail_opt.ocp.solve import solve

    problem = Problem.from_file(resolve_problem_path(args.file), args.set)
    refinement = None
    if getattr(args, "replay_tol_km", None):
        from esail_opt.nav.refine import solve_to_replay_tolerance

        refinement = solve_to_replay_tolerance(problem, args.replay_tol_km)
        solution, plan = refinement.solution, refinement.plan
    else:
        warm = Solution.load(args.warm_start) if getattr(args, "warm_start", None) else None
        solution = solve(problem, warm_start=warm)
        plan = plan_from_solution(solution)
    summary = solution.summary()
    if refinement is not None:
        summary["replay_refinement"] = {
            "tolerance_km": refinement.tolerance_km, "reached": refinement.reached, "message": refinement.message(),
            "rounds": [{"segments": h[0], "miss_position_km": h[1], "miss_velocity_m_s": h[2], "solve_seconds": h[3]}
                       for h in refinement.history],
        }
    if args.out:
        from esail_opt.plots import solution_figures

        out = Path(args.out)
        summary["figures"] = [str(p) for p in solution_figures(solution, out)]
        solution.extra.update({k: summary[k] for k in ("figures", "replay_refinement") if k in summary})
        solution.save(out)
        summary["plan"] = str(save_plan(plan, out / "plan.json"))
    return solution, plan, summary, refinement


def _cmd_solve(args: argparse.Namespace) -> int:
    _, _, summary, refinement = _solve_and_write(args)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(format_solution(summary))
        if refinement is not None:
            print(f"replay           {refinement.message()}")
    return 0 if refinement is None or refinement.reached else 3


def _cmd_replay(args: argparse.Namespace) -> int:
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.propagate import replay

    plan = load_plan(args.plan)
    result = replay(plan, integrator=args.integrator)
    summary = {"plan": str(args.plan), "problem": plan.problem, **result.summary(),
               "coast_arcs_days": plan.coast_arcs_days}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(format_replay(summary))
    return 0


def format_replay(s: dict) -> str:
    return "\n".join([
        f"plan                 {s['plan']} ({s['problem']})",
        f"tf_days              {s['tf_days']:.4f}",
        f"miss_position_km     {s['miss_position_km']:.3f}",
        f"miss_velocity_m_s    {s['miss_velocity_m_s']:.5f}",
        f"max_deviation_km     {s['max_deviation_from_nominal_km']:.3f} (from the plan's nominal nodes)",
        f"integrator           {s['integrator']}, {s['replay_seconds']:.3f} s",
    ])


def _cmd_export(args: argparse.Namespace) -> int:
    from esail_opt.nav.io import export_csv, export_oem, load_plan

    plan = load_plan(args.plan)
    target = Path(args.out) if args.out else Path(args.plan).with_suffix(f".{args.format}")
    path = export_csv(plan, target) if args.format == "csv" else export_oem(plan, target)
    print(path)
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    """The main job: solve, write the plan, replay it, print the summary table and write plots."""
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.propagate import replay
    from esail_opt.plots import replay_figure

    args.set = args.set or []
    out = Path(args.out)
    solution, _, summary, _ = _solve_and_write(args)
    plan = load_plan(out / "plan.json")  # fly what was written, as a user would
    result = replay(plan)
    figure = replay_figure(plan, result, out / "replay.png")
    rows = [
        ("problem", summary["problem"]),
        ("status", f"{summary['status']} ({summary['ipopt_status']})"),
        ("tf_days", f"{summary['tf_days']:.3f}"),
        ("coast_arcs_days", ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in summary["coast_arcs_days"]) or "none"),
        ("transcription", f"{summary['transcription']}, {summary['nodes']} nodes, {summary['iterations']} iterations"),
        ("solve_seconds", f"{summary['build_seconds'] + summary['solve_seconds']:.3f} (build + solve)"),
        ("plan", summary["plan"]),
        ("replay_miss_km", f"{result.miss_position_km:.3f}"),
        ("replay_miss_m_s", f"{result.miss_velocity_m_s:.5f}"),
        ("max_deviation_km", f"{result.max_deviation_km:.3f}"),
        ("replay_seconds", f"{result.replay_seconds:.3f}"),
    ]
    width = max(len(k) for k, _ in rows)
    print("esail_opt main job: solve -> plan -> replay")
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
    for f in summary.get("figures", []) + [str(figure)]:
        print(f"  {'figure':<{width}}  {f}")
    return 0


def format_solution(s: dict) -> str:
    arcs = ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in s["coast_arcs_days"]) or "none"
    lines = [
        f"problem          {s['problem']}",
        f"status           {s['status']} ({s['ipopt_status']})",
        f"tf_days          {s['tf_days']:.4f}",
        f"coast_arcs_days  {arcs}",
        f"phases           {' - '.join(s['phases'])}",
        f"transcription    {s['transcription']}, {s['nodes']} nodes",
        f"iterations       {s['iterations']}",
        f"build+solve_s    {s['build_seconds']:.3f} + {s['solve_seconds']:.3f} (wall {s['wall_seconds']:.3f})",
        f"max_violation    {s['max_constraint_violation']:.2e}",
    ]
    for f in s.get("figures", []):
        lines.append(f"figure           {f}")
    return "\n".join(lines)


def _wind_source(spec: str, hours: int | None = None, seed: int = 0):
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
    from esail_opt.errors import DataError

    raise DataError(f"--wind {spec!r}: allowed: omni (the embedded OMNI2 1999-2018 record), omni:DIR (a folder of "
                    "OMNI2 omni2_YYYY.dat files, or one file), synthetic, nominal")


def _cmd_wind(args: argparse.Namespace) -> int:
    from esail_opt.wind.statistics import wind_statistics

    record = _wind_source(args.wind, args.hours, args.seed)
    if args.action == "stats":
        s = {"source": record.source, **wind_statistics(record)}
        print(json.dumps(s, indent=2) if args.json else "\n".join(f"{k:30s} {v}" for k, v in s.items()))
        return 0
    from esail_opt.io_atomic import write_text_atomic

    n = min(len(record), args.hours or len(record))
    rows = ["hour,density_m3,speed_m_s"] + [f"{record.hours[i]:.0f},{record.density_m3[i]!r},{record.speed_m_s[i]!r}" for i in range(n)]
    text = "\n".join(rows) + "\n"
    if args.out:
        print(write_text_atomic(args.out, text))
    else:
        sys.stdout.write(text)
    return 0


def _cmd_navigate(args: argparse.Namespace) -> int:
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.montecarlo import run_ensemble

    plan = load_plan(args.plan)
    record = _wind_source(args.wind, None, args.seed)
    result = run_ensemble(plan, record, args.runs, args.mode, args.seed, args.voltage_kv * 1e3, args.margin,
                          scheduler=args.scheduler, checkpoint=args.checkpoint, progress=not args.json,
                          replan_threshold_km=args.replan_threshold_km)
    summary = result.summary()
    if args.out:
        from esail_opt.plots import ensemble_figure

        paths = result.save(args.out)
        summary["files"] = [str(p) for p in paths] + [str(ensemble_figure(result, Path(args.out) / "closest_approach.png"))]
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        c = summary["classes"]
        print(f"{args.runs} spacecraft, {args.mode} navigation, wind {summary['wind']}, V0 = {args.voltage_kv:g} kV, margin {args.margin:g}")
        print("class  speed/escape speed   count")
        for k, label in zip("ABCDEF", (">= 1", "0.1 - 1", "0.01 - 0.1", "0.001 - 0.01", "< 0.001", "residual < 1 m/s")):
            print(f"  {k}    {label:18s} {c[k]:5d}")
        print(f"median closest approach {summary['median_distance_km']:.0f} km ({summary['median_distance_mars_radii']:.1f} Mars radii), "
              f"median relative speed {summary['median_relative_speed_m_s']:.2f} m/s")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="esail-opt",
        description="Trajectory design for electric solar wind sail (E-sail) spacecraft.",
    )
    parser.add_argument("--version", action="version", version=f"esail-opt {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser("summary", help="print the physics summary of the baseline sail and write its figures")
    p.add_argument("--out", metavar="DIR", help="directory for summary.json and the figures")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_summary)

    p = sub.add_parser("problems", help="list the shipped problems, one line each")
    p.set_defaults(func=_cmd_problems)

    p = sub.add_parser("solve", help="solve a minimum-time transfer problem (TOML file or shipped name)")
    p.add_argument("file", metavar="FILE", help="problem file, or the name of a shipped problem")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a problem key, e.g. --set solver.segments=60 (repeatable)")
    p.add_argument("--out", metavar="DIR", help="write solution.json, solution.npz and the figures here")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--warm-start", metavar="DIR", help="start from the solution saved in DIR")
    p.add_argument("--replay-tol-km", type=float, metavar="X",
                   help="refine the mesh until the replayed arrival miss is below X km (exit code 3 if not reached)")
    p.set_defaults(func=_cmd_solve)

    p = sub.add_parser("replay", help="replay a plan in the validating propagator and print the arrival miss")
    p.add_argument("plan", metavar="PLAN", help="plan.json written by `esail-opt solve --out`")
    p.add_argument("--integrator", choices=("cvodes", "dop853"), default="cvodes")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_replay)

    p = sub.add_parser("export", help="export a plan's nominal trajectory as CSV or CCSDS OEM")
    p.add_argument("plan", metavar="PLAN")
    p.add_argument("--format", choices=("csv", "oem"), required=True)
    p.add_argument("--out", metavar="FILE", help="output file (default: beside the plan)")
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("wind", help="solar wind records: statistics or samples (omni:DIR, synthetic, nominal)")
    p.add_argument("action", choices=("stats", "sample"))
    p.add_argument("--wind", default="synthetic", help="omni:DIR | omni | synthetic | nominal (default synthetic)")
    p.add_argument("--hours", type=int, help="length of a synthetic or nominal record / of the sample")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", metavar="FILE", help="sample: CSV file to write")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_wind)

    p = sub.add_parser("navigate", help="fly a plan through a solar wind with many spacecraft (Monte Carlo)")
    p.add_argument("plan", metavar="PLAN")
    p.add_argument("--wind", default="synthetic", help="omni:DIR | omni | synthetic | nominal")
    p.add_argument("--mode", choices=("passive", "active", "replan"), default="active")
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--voltage-kv", type=float, default=40.0, help="maximum tether voltage V0 (default 40)")
    p.add_argument("--margin", type=float, default=0.4, help="thrust margin of the sail design (default 0.4)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler address, or dask-local")
    p.add_argument("--checkpoint", metavar="DIR", help="save finished chunks here; a rerun resumes")
    p.add_argument("--replan-threshold-km", type=float, default=1e5,
                   help="replan mode: re-solve when the flight is this far from its plan (default 1e5 km)")
    p.add_argument("--out", metavar="DIR", help="ensemble.json, ensemble.csv and the closest-approach plot")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_navigate)

    from esail_opt.cli_attitude import register as register_attitude

    register_attitude(sub)

    p = sub.add_parser("run", help="the main job: solve a problem, write its plan, replay it, print and plot")
    p.add_argument("file", metavar="FILE", nargs="?", default="earth_mars", help="problem (default: earth_mars)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--out", metavar="DIR", default="out", help="output directory (default: out)")
    p.add_argument("--replay-tol-km", type=float, metavar="X")
    p.set_defaults(func=_cmd_run)
    return parser


def main(argv: list[str] | None = None) -> int:
    import matplotlib

    matplotlib.use("Agg")  # files only: the command never opens a window
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except EsailError as exc:
        print(f"esail-opt: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
