"""Subcommand ``sweep``: a problem solved over a grid of its keys (trade curves, maps, launch windows).

Thin over :mod:`esail_opt.sweep` (the solves) and :mod:`esail_opt.plots.sweep` (the figures).
"""

from __future__ import annotations

import argparse

from esail_opt.cli.common import add_parser, plots, print_json, progress_enabled
from esail_opt.cli.options import WORKERS

SWEEP_FILES = ("sweep.json", "sweep.csv", "sweep.png", "launch_window.png", "plans")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from esail_opt.cli.solve import search_overrides
    from esail_opt.errors import EsailError, SolveError
    from esail_opt.ocp.catalog import resolve_problem_path
    from esail_opt.ocp.problem import Problem
    from esail_opt.output_folder import OutputFolder
    from esail_opt.sweep import parse_grid, sweep
    from esail_opt.sweep.grid import check_grid

    problem = Problem.from_file(resolve_problem_path(args.file), search_overrides(args))
    axes = [parse_grid(g) for g in args.grid]
    check_grid(problem, axes)
    if args.plans and not args.out:
        raise EsailError("--plans writes a plan per verified point into --out DIR/plans; give --out")
    folder = OutputFolder(args.out, "sweep", SWEEP_FILES) if args.out else None
    if folder:
        folder.check()  # before any work: a folder that cannot take the results costs nothing
    result = sweep(
        problem,
        axes,
        scheduler=args.scheduler,
        workers=args.workers,
        checkpoint=args.checkpoint,
        progress=progress_enabled(args),
    )
    summary = result.summary()
    if not summary["verified"]:
        first = next(r for r in result.rows if r["error"])
        raise SolveError(
            f"{problem.source}: no point of the sweep verified ({len(result.rows)} points; nothing "
            f"written); the first error, point {first['index']}: {first['error']}"
        )
    if folder:
        with folder.writing() as stage:
            written = result.save(stage, plans=args.plans) + plots().sweep_figures(result, stage)
        summary["files"] = [str(folder.final(p, stage)) for p in written if p.parent == stage] + (
            [str(folder.path / "plans")] if args.plans else []
        )
    if args.json:
        print_json({"summary": summary, "rows": result.rows})
        return 0
    keys = [a.key for a in axes]
    print(
        f"{result.problem}: {summary['points']} points, {summary['verified']} verified, {summary['failed']} failed, "
        f"{summary['wall_seconds']:.1f} s"
    )
    print("  ".join(f"{k:>24s}" for k in keys) + "   status       tf_days  coasts  coast_days  miss_km  start")
    for r in result.rows:
        cells = "  ".join(f"{str(r[k]):>24s}" for k in keys)
        tf = f"{r['tf_days']:9.2f}" if r["tf_days"] is not None else "        -"
        coast = f"{r['coast_days']:10.2f}" if r["coast_days"] is not None else "         -"
        miss = f"{r['replay_miss_position_km']:8.1f}" if r["replay_miss_position_km"] is not None else "       -"
        print(
            f"{cells}   {r['status']:10s} {tf}  {r['coast_arcs'] if r['coast_arcs'] is not None else '-':>6}  {coast}  "
            f"{miss}  {r['start']}" + (f"  (error {r['index']}, below)" if r["error"] else "")
        )
    for r in result.rows:  # every error whole
        if r["error"]:
            print(f"error {r['index']} (" + ", ".join(f"{k} = {r[k]}" for k in keys) + f"): {r['error']}")
        for note in r.get("notes") or []:
            print(f"note {r['index']}: {note}")
    if summary["best"]:
        print(best_line(summary["best"], keys))
    for f in summary.get("files", []):
        print(f"file: {f}")
    return 0


def best_line(best: dict, keys: list[str]) -> str:
    """The best point, as the launch-window figure marks it: where a date was scanned, the date it departs."""
    where = ", ".join(f"{k} = {best[k]}" for k in keys)
    if best.get("departure_date") and "departure.date" in keys:
        where = (
            f"departs {best['departure_date']}, arrives {best['arrival_date']} (the step of departure.date = "
            f"{best['departure.date']})"
        )
    return f"best: {where}: t_f = {best['tf_days']:.2f} days"


def register(sub) -> None:
    """Add the ``sweep`` subcommand to an argparse subparsers object."""
    p = add_parser(
        sub,
        "sweep",
        "solve a problem over a grid of its keys: trade curves, maps, launch windows",
        """
  esail-opt sweep earth_mars --grid sail.characteristic_acceleration_mm_s2=0.3:2.0:18
  esail-opt sweep earth_mars --grid sail.characteristic_acceleration_mm_s2=0.4:1.4:6 --grid sail.max_cone_angle_deg=10:35:6 --out out/map
  esail-opt sweep earth_mars_3d --grid departure.date=2030-01-01:2032-03-01:27 --out out/window --scheduler dask-local""",
    )
    p.add_argument("file", metavar="PROBLEM", help="problem file, or the name of a shipped problem")
    p.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="KEY=START:STOP:COUNT",
        help="a swept key: START:STOP:COUNT numbers, DATE:DATE:COUNT ISO dates, or a,b,c values (one or two --grid)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a problem key for every point (repeatable)",
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster: its scheduler address, or dask-local")
    p.add_argument(
        "--workers", type=WORKERS, metavar="N", help="local processes (default: the cores, at most the chains)"
    )
    p.add_argument(
        "--checkpoint", metavar="DIR", help="keep finished chains here; a rerun with the same inputs resumes"
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="write sweep.csv, sweep.json and the figures here (a new or empty folder, "
        "or an earlier sweep's, which a sweep that verifies a point replaces)",
    )
    p.add_argument("--plans", action="store_true", help="with --out: also write a plan per verified point (plans/)")
    p.add_argument("--json", action="store_true", help="print the summary and the rows as JSON")
    from esail_opt.cli.solve import search_option

    search_option(p)
    p.set_defaults(func=_cmd_sweep)
