"""Subcommand ``summary``: the physics of the baseline sail designs (T&J 2009, 2017; Bassetto 2019)."""

from __future__ import annotations

import argparse

from esail_opt.cli.common import add_parser, dumps, plots, print_json


def _cmd_summary(args: argparse.Namespace) -> int:
    from esail_opt.io_atomic import write_text_atomic
    from esail_opt.output_folder import OutputFolder
    from esail_opt.physics.baseline import format_summary, summary

    folder = OutputFolder(args.out, "summary", ("summary.json", "*.png")) if args.out is not None else None
    if folder:
        folder.check()
    s = summary()
    figures = []
    if folder:
        with folder.writing() as stage:
            figures = [str(folder.final(p, stage)) for p in plots().physics_figures(stage)]
            s["figures"] = figures
            write_text_atomic(stage / "summary.json", dumps(s))
    if args.json:
        print_json(s)
    else:
        print(format_summary(s))
        for f in figures:
            print(f"  figure: {f}")
    return 0


def register(sub) -> None:
    p = add_parser(
        sub,
        "summary",
        "print the physics summary of the baseline sail and write its figures",
        """
  esail-opt summary
  esail-opt summary --out out/physics --json""",
    )
    p.add_argument("--out", metavar="DIR", help="write summary.json and the figures here")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_summary)
