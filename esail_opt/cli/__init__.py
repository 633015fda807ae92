"""The ``esail-opt`` command: one module per area, each thin over the library.

* :mod:`esail_opt.cli.solve`: ``problems``, ``solve``, ``replay``, ``export``, ``run`` (transfers, plans);
* :mod:`esail_opt.cli.sweep`: ``sweep`` (trade studies, launch windows);
* :mod:`esail_opt.cli.navigation`: ``wind``, ``navigate`` (solar wind, ensembles);
* :mod:`esail_opt.cli.attitude`: ``attitude``, ``heliostationary``; :mod:`esail_opt.cli.physics`: ``summary``.

Every failure a user can cause ends in one line on stderr, ``esail-opt: error: ...``, with exit
status 2 (``--debug`` shows the traceback); a solve that did not converge, or whose plan does not
replay within tolerance, exits with status 1. Ctrl-C stops the command with status 130. A bad option is refused by
the parser in one line before any work (:mod:`esail_opt.cli.options`), and an exception esail_opt
did not expect is one line too (status 70, the traceback with ``--debug``). Nothing else in the
package imports this one.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

from esail_opt import __version__
from esail_opt.cli import attitude, navigation, physics, solve, sweep
from esail_opt.cli.common import HelpFormatter
from esail_opt.cli.options import Parser
from esail_opt.errors import EsailError, SolveError

EXAMPLES = """examples:
  esail-opt run                                   # the main job: solve earth_mars, plan, replay, plots in out/
  esail-opt problems                              # the shipped problems
  esail-opt solve earth_mars --json               # solve one; summary as JSON
  esail-opt navigate out/plan.json --wind omni    # fly the plan through the observed solar wind
  esail-opt COMMAND --help                        # options and examples of one command"""


INTERNAL_ERROR = 70  # EX_SOFTWARE of sysexits.h: an exception esail_opt did not expect
TERMINATED = 143  # 128 + SIGTERM


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that every ``finally`` runs (pools end, nothing half-written)."""


def _terminated(signum, frame):
    raise Terminated()


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="esail-opt",
        formatter_class=HelpFormatter,
        epilog=EXAMPLES,
        description="Trajectory design for electric solar wind sail (E-sail) spacecraft: minimum-time transfers, "
        "navigation plans, their replay and flights through the observed solar wind.",
    )
    parser.add_argument("--version", action="version", version=f"esail-opt {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the Python traceback of an error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for area in (solve, sweep, navigation, attitude, physics):
        area.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``esail-opt`` with ``argv`` (default: the process's arguments); return the exit status."""
    os.environ.setdefault("MPLBACKEND", "Agg")  # files only: the command never opens a window
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    signal.signal(signal.SIGTERM, _terminated)  # an exit, so that worker pools and staging folders are cleaned up
    try:
        return args.func(args)
    except EsailError as exc:
        if args.debug:
            raise
        print(f"esail-opt: error: {exc}", file=sys.stderr)
        return 1 if isinstance(exc, SolveError) else 2
    except Terminated:
        print(
            "esail-opt: terminated (SIGTERM); files already written are complete, nothing was half-written",
            file=sys.stderr,
        )
        return TERMINATED
    except KeyboardInterrupt:
        print("esail-opt: interrupted; files already written are complete, nothing was half-written", file=sys.stderr)
        return 130
    except MemoryError:
        if args.debug:
            raise
        print(
            "esail-opt: error: out of memory; ask for less (fewer --runs, fewer grid points, fewer segments)",
            file=sys.stderr,
        )
        return 2
    except Exception as exc:  # noqa: BLE001 -- a bug of esail_opt: one line, and the way to the traceback
        if args.debug:
            raise
        print(
            f"esail-opt: internal error ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}); "
            "this is a bug of esail_opt: run the command again with --debug and report the traceback",
            file=sys.stderr,
        )
        return INTERNAL_ERROR
