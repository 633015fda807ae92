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
