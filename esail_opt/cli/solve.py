"""Subcommands for transfers and their plans: ``problems``, ``solve``, ``replay``, ``export``, ``run``.

Thin over the library: :mod:`esail_opt.ocp` solves, :mod:`esail_opt.nav` writes and replays plans,
:mod:`esail_opt.plots` draws. Each handler returns an exit code and lets an
:class:`~esail_opt.errors.EsailError` reach the caller, which reports it in one line.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from esail_opt.cli.common import add_parser, plots, print_json
from esail_opt.cli.options import number


def _cmd_problems(args: argparse.Namespace) -> int:
    from esail_opt.ocp.catalog import shipped_problems
    from esail_opt.ocp.problem import Problem

    for f in shipped_problems():
        print(f"{f.stem:22s} {Problem.from_file(f).description}")
    return 0


def _cmd_bodies(args: argparse.Namespace) -> int:
    from esail_opt.astro.ephemeris import J2000_JD, PLANETS, planet_elements
    from esail_opt.astro.small_bodies import catalogue
    from esail_opt.units import AU_M

    if args.json:
        rows: list[dict] = [{"name": n, "class": "planet", "ephemerides": "standish, de421, spk"} for n in PLANETS]
        rows += [
            {
                "name": e.name,
                "class": e.body_class,
                "full_name": e.full_name,
                "aliases": list(e.aliases),
                **e.problem_elements(),
                "radius_km": None if e.radius_m is None else e.radius_m / 1e3,
                "gm_km3_s2": None if e.gm_m3_s2 is None else e.gm_m3_s2 / 1e9,
                "source": e.source,
                "solution": e.solution,
            }
            for e in catalogue().values()
        ]
        print_json(rows)
        return 0
    print(f"{'name':18s} {'class':8s} {'a_au':>8s} {'e':>6s} {'i_deg':>7s}  {'epoch':10s}  full name / source")
    for n in PLANETS:
        el = planet_elements(n, J2000_JD)
        print(
            f"{n:18s} {'planet':8s} {el.semi_major_axis_m / AU_M:8.3f} {el.eccentricity:6.3f} "
            f"{math.degrees(el.inclination_rad):7.2f}  {'J2000':10s}  ephemeris standish, de421 or spk"
        )
    for e in catalogue().values():
        keys = e.problem_elements()
        print(
            f"{e.name:18s} {e.body_class:8s} {keys['semi_major_axis_au']:8.3f} {keys['eccentricity']:6.3f} "
            f"{keys['inclination_deg']:7.2f}  {keys['epoch'][:10]:10s}  {e.full_name}; {e.solution.split(' (')[0]}"
        )
    print('\nuse as departure.body or arrival.body (kind = "body" or "flyby"); --json gives elements and sources')
    print('any other body: kind = "spk_body" with kernel (an SPK kernel of yours, e.g. from JPL Horizons) and naif_id')
    return 0


def coast_lines(arcs_days: list) -> str:
    """'none', or each coast arc as 'day a to b (length days)'."""
    if not arcs_days:
        return "none"
    return "; ".join(f"day {a:.2f} to {b:.2f} ({b - a:.2f} days)" for a, b in arcs_days)


SOLVE_FILES = ("solution.json", "solution.npz", "plan.json", "plan.csv", "plan.oem", "*.png")
"""What ``solve`` and ``run`` write into ``--out`` (and ``export`` beside the plan): the folder's own files."""


def output_folder(args: argparse.Namespace):
    """The checked ``--out`` folder of solve or run (None without --out), refused before any work."""
    from esail_opt.output_folder import OutputFolder

    if not args.out:
        return None
    folder = OutputFolder(args.out, "solve", SOLVE_FILES)
    folder.check()
    return folder


def solve_and_write(args: argparse.Namespace, folder=None, stage: Path | None = None):
    """Solve and verify by replay (unless --unverified lets an unverified one through); write into ``stage``.

    ``folder`` is the checked ``--out`` folder and ``stage`` its staging folder (:mod:`esail_opt.output_folder`):
    the summary names the files where they will be once the run succeeds.
    """
    from esail_opt.nav.io import save_plan
    from esail_opt.nav.verify import solve_verified
    from esail_opt.ocp.catalog import resolve_problem_path
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solution import Solution

    problem = Problem.from_file(resolve_problem_path(args.file), search_overrides(args))
    warm = Solution.load(args.warm_start) if getattr(args, "warm_start", None) else None
    outcome = solve_verified(
        problem, args.replay_tol_km, args.replay_tol_m_s, warm_start=warm, require=not args.unverified
    )
    solution, plan = outcome.solution, outcome.plan
    summary = outcome.summary()
    if stage is not None:
        summary["figures"] = [str(folder.final(p, stage)) for p in plots().solution_figures(solution, stage)]
        solution.extra.update(
            {
                k: summary[k]
                for k in ("figures", "verified", "verification", "replay_miss_position_km", "replay_miss_velocity_m_s")
                if k in summary
            }
        )
        solution.save(stage)
        summary["plan"] = str(folder.final(save_plan(plan, stage / "plan.json"), stage))
    return solution, plan, summary, outcome


def optimality_line(s: dict) -> str:
    """The evidence of the search in one line (what the ``optimality`` keys of the JSON say)."""
    o = s.get("optimality")
    if not o:
        return "single descent (solver.search = single): no other start tried"
    if "reason" in o:
        return f"single descent: {o['reason']}"
    text = f"search {o['search']}: {o['starts_tried']} starts, {o['verified_optima']} verified"
    if "verified_tf_spread_days" in o:
        text += f" (t_f spread {o['verified_tf_spread_days']:.2f} d)"
    if "other_transcription_agrees" in o:
        got, phased = o.get("other_transcription_tf_days"), o.get("other_transcription_phased_tf_days")
        if got is not None:
            value = f"{got:.2f} d"
        elif phased is not None:
            value = f"phased {phased:.2f} d"
        else:
            value = f"relaxed {o['other_transcription_relaxed_tf_days']:.2f} d"
        text += f"; other transcription {value}: {'agrees' if o['other_transcription_agrees'] else 'DISAGREES'}"
    return text


MISSION_FIGURES = (  # what the endpoints and objectives report, as the summary prints it
    ("departure_date", "departure", "{} (TDB) -> arrival {arrival_date}"),
    ("characteristic_acceleration_mm_s2", "a_c (sized)", "{:.6f} mm/s^2 (t_f asked: {sizing_tf_days:.4f} d)"),
    ("departure_c3_km2_s2", "departure C3", "{:.4f} km^2/s^2 (v_inf {departure_v_inf_km_s:.4f} km/s)"),
    ("arrival_v_inf_km_s", "arrival v_inf", "{:.4f} km/s"),
    ("sail_cutoff_date", "sail cut-off", "{} (day {sail_cutoff_day:.2f})"),
)


def mission_lines(s: dict) -> list[str]:
    """The lines of the mission figures the summary holds (sized a_c, C3, v_inf, cut-off)."""
    return [f"{label:<16s} {form.format(s[key], **s)}" for key, label, form in MISSION_FIGURES if key in s]


def format_solution(s: dict) -> str:
    lines = [
        f"problem          {s['problem']}",
        f"status           {s['status']} ({s['ipopt_status']})",
        f"tf_days          {s['tf_days']:.4f}",
        f"coast arcs       {coast_lines(s['coast_arcs_days'])}",
        f"phases           {' - '.join(s['phases'])}",
        f"transcription    {s['transcription']}, {s['nodes']} nodes",
        f"iterations       {s['iterations']}",
        f"build+solve_s    {s['build_seconds']:.3f} + {s['solve_seconds']:.3f} (wall {s['wall_seconds']:.3f})",
        f"max_violation    {s['max_constraint_violation']:.2e}",
        *mission_lines(s),
        f"verified         {'yes' if s['verified'] else 'NO'}: {s['verification']}",
        f"optimality       {optimality_line(s)}",
    ]
    lines += [f"figure           {f}" for f in s.get("figures", [])]
    if "plan" in s:
        lines.append(f"plan             {s['plan']}")
    return "\n".join(lines)


def _cmd_solve(args: argparse.Namespace) -> int:
    folder = output_folder(args)
    if folder is None:
        _, _, summary, _ = solve_and_write(args)
    else:
        with folder.writing() as stage:
            _, _, summary, _ = solve_and_write(args, folder, stage)
    if args.json:
        print_json(summary)
    else:
        print(format_solution(summary))
    return 0


DEVIATION_NOTE = (
    "largest distance between the replayed path and the plan's collocation nodes along the way; "
    "the arrival miss above is measured against the target at t_f"
)


def format_replay(s: dict) -> str:
    return "\n".join(
        [
            f"plan                 {s['plan']} ({s['problem']})",
            f"tf_days              {s['tf_days']:.4f}",
            f"arrival miss         {s['miss_position_km']:.3f} km, {s['miss_velocity_m_s']:.5f} m/s "
            "(replayed final state minus the target's)",
            f"max_deviation_km     {s['max_deviation_from_nominal_km']:.3f} ({DEVIATION_NOTE})",
            f"coast arcs           {coast_lines(s['coast_arcs_days'])}",
            f"integrator           {s['integrator']}, {s['replay_seconds']:.3f} s",
        ]
    )


def _cmd_replay(args: argparse.Namespace) -> int:
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.propagate import replay

    plan = load_plan(args.plan)
    result = replay(plan, integrator=args.integrator)
    arcs = plan.coast_arcs_days
    summary = {
        "plan": str(args.plan),
        "problem": plan.problem,
        **result.summary(),
        "coast_arcs_days": arcs,
        "coast_days": [b - a for a, b in arcs],
    }
    if args.json:
        print_json(summary)
    else:
        print(format_replay(summary))
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from esail_opt.nav.io import export_csv, export_oem, load_plan

    source = Path(args.plan)
    target = Path(args.out) if args.out else source.with_suffix(f".{args.format}")
    plan = load_plan(source)
    path = export_csv(plan, target, source=source) if args.format == "csv" else export_oem(plan, target, source=source)
    print(path)
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    """The main job: solve, write the plan, load it back, replay it, print the summary table and plots."""
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.propagate import replay
    from esail_opt.ocp.catalog import resolve_problem_path

    if args.out is None:
        args.out = str(Path("out") / Path(resolve_problem_path(args.file)).stem)
    folder = output_folder(args)
    with folder.writing() as stage:
        _, _, summary, _ = solve_and_write(args, folder, stage)
        plan = load_plan(stage / "plan.json")  # fly what was written, as a user would
        result = replay(plan)
        figure = folder.final(plots().replay_figure(plan, result, stage / "replay.png"), stage)
    rows = [
        ("problem", summary["problem"]),
        ("status", f"{summary['status']} ({summary['ipopt_status']})"),
        ("verified", f"{'yes' if summary['verified'] else 'NO'}: {summary['verification']}"),
        ("tf_days", f"{summary['tf_days']:.3f}"),
        ("optimality", optimality_line(summary)),
        ("coast arcs", coast_lines(summary["coast_arcs_days"])),
        ("transcription", f"{summary['transcription']}, {summary['nodes']} nodes, {summary['iterations']} iterations"),
        ("solve_seconds", f"{summary['build_seconds'] + summary['solve_seconds']:.3f} (build + solve)"),
        ("plan", summary["plan"]),
        ("replay_miss_km", f"{result.miss_position_km:.3f} (replayed arrival minus the target, position)"),
        ("replay_miss_m_s", f"{result.miss_velocity_m_s:.5f} (the same, velocity)"),
        ("max_deviation_km", f"{result.max_deviation_km:.3f} (from the plan's nodes along the way, not at arrival)"),
        ("replay_seconds", f"{result.replay_seconds:.3f}"),
    ]
    width = max(len(k) for k, _ in rows)
    print("esail_opt main job: solve -> plan -> replay")
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
    for f in summary.get("figures", []) + [str(figure)]:
        print(f"  {'figure':<{width}}  {f}")
    return 0


def _verification_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--replay-tol-km",
        type=number(1e-3, 1e7),
        metavar="KM",
        help="position miss the replayed plan may have at the target (default: the problem's "
        "solver.replay_tol_km, 100 km); the mesh is refined until it is met",
    )
    p.add_argument(
        "--replay-tol-m-s",
        type=number(1e-6, 1e4),
        metavar="M_S",
        help="velocity miss allowed (default: the problem's solver.replay_tol_m_s, 0.1 m/s)",
    )
    p.add_argument(
        "--unverified",
        action="store_true",
        help="return a solution whose replay misses the tolerance, marked unverified, instead of failing",
    )
    search_option(p)


def search_option(p: argparse.ArgumentParser) -> None:
    """``--search``: how far a verified solve searches for the minimum (the problem's solver.search)."""
    p.add_argument(
        "--search",
        choices=("single", "quick", "thorough"),
        help="single: one descent; quick: probe the other transcription (a warm start: a cold start) and "
        "follow it where it promises a shorter transfer; thorough: also continuation, a wider cone, more "
        "departure dates and basin hopping (default: the problem's solver.search, quick)",
    )


def search_overrides(args: argparse.Namespace) -> list[str]:
    """The --set overrides with --search applied."""
    return list(args.set) + ([f'solver.search="{args.search}"'] if getattr(args, "search", None) else [])


def register(sub) -> None:
    """Add the transfer and plan subcommands to an argparse subparsers object."""
    p = add_parser(
        sub,
        "problems",
        "list the shipped problems, one line each",
        """
  esail-opt problems""",
    )
    p.set_defaults(func=_cmd_problems)

    p = add_parser(
        sub,
        "bodies",
        "list the planets and the catalogued small bodies a problem can name",
        """
  esail-opt bodies
  esail-opt bodies --json""",
    )
    p.add_argument("--json", action="store_true", help="print every body with its elements (au, deg), size and source")
    p.set_defaults(func=_cmd_bodies)

    p = add_parser(
        sub,
        "solve",
        "solve a minimum-time transfer problem (TOML file or shipped name)",
        """
  esail-opt solve earth_mars --json
  esail-opt solve problems/earth_mars.toml --set sail.characteristic_acceleration_mm_s2=1.0 --out out/em1
  esail-opt solve earth_mars --replay-tol-km 1 --out out/em""",
    )
    p.add_argument(
        "file", metavar="PROBLEM", help="problem file, or the name of a shipped problem (esail-opt problems)"
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a problem key, e.g. --set solver.segments=60 (repeatable)",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="write solution.json, solution.npz, plan.json and the figures here "
        "(no files without it); the folder must be new, empty or an earlier solve's, and is replaced only "
        "when the solve succeeds",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--warm-start", metavar="DIR", help="start from the solution saved in DIR by an earlier --out")
    _verification_options(p)
    p.set_defaults(func=_cmd_solve)

    p = add_parser(
        sub,
        "replay",
        "replay a plan in the validating propagator and print the arrival miss",
        """
  esail-opt replay out/earth_mars/plan.json
  esail-opt replay out/earth_mars/plan.json --integrator dop853 --json""",
    )
    p.add_argument("plan", metavar="PLAN", help="plan.json written by `esail-opt solve --out` or `esail-opt run`")
    p.add_argument(
        "--integrator",
        choices=("cvodes", "dop853"),
        default="cvodes",
        help="CVODES (SUNDIALS, Adams, tolerance 1e-14) or scipy's DOP853",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_replay)

    p = add_parser(
        sub,
        "export",
        "export a plan's nominal trajectory as CSV or CCSDS OEM",
        """
  esail-opt export out/earth_mars/plan.json --format oem
  esail-opt export out/earth_mars/plan.json --format csv --out earth_mars.csv""",
    )
    p.add_argument("plan", metavar="PLAN", help="plan.json to export")
    p.add_argument(
        "--format",
        choices=("csv", "oem"),
        required=True,
        help="csv: time, state and control columns (throttle, cone and clock angles) with units; oem: CCSDS Orbit Ephemeris Message (needs the oem package)",
    )
    p.add_argument("--out", metavar="FILE", help="output file (default: beside the plan, with the format's suffix)")
    p.set_defaults(func=_cmd_export)

    p = add_parser(
        sub,
        "run",
        "the main job: solve a problem, write its plan, replay it, print and plot",
        """
  esail-opt run                               # earth_mars into out/earth_mars
  esail-opt run earth_venus --out out/venus""",
    )
    p.add_argument("file", metavar="PROBLEM", nargs="?", default="earth_mars", help="problem file or shipped name")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a problem key, e.g. --set solver.segments=60 (repeatable)",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="output folder (default: out/PROBLEM); it must be new, empty or an "
        "earlier solve's, and is replaced only when the run succeeds",
    )
    _verification_options(p)
    p.set_defaults(func=_cmd_run)
