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


def _cmd_solve(args: argparse.Namespace) -> int:
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solution import Solution
    from esail_opt.ocp.solve import solve

    problem = Problem.from_file(resolve_problem_path(args.file), args.set)
    warm = Solution.load(args.warm_start) if args.warm_start else None
    solution = solve(problem, warm_start=warm)
    summary = solution.summary()
    if args.out:
        from esail_opt.plots import solution_figures

        out = Path(args.out)
        summary["figures"] = [str(p) for p in solution_figures(solution, out)]
        solution.extra["figures"] = summary["figures"]
        solution.save(out)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(format_solution(summary))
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
    p.set_defaults(func=_cmd_solve)
    return parser


def main(argv: list[str] | None = None) -> int:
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
