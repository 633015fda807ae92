"""Numbers on the command line, read with their range before any work starts.

:func:`number` gives argparse a ``type`` that reads an option's value as a finite real (or whole)
number within its allowed range, so that ``--runs 1e12``, ``--seed -1`` or ``--replay-tol-km nan``
end in one line naming the option, the value and what is allowed, with exit status 2, before a
solve or a flight begins. :class:`Parser` is the ``esail-opt`` argument parser: its errors are one
line, ``esail-opt: error: COMMAND: ...``.
"""

from __future__ import annotations

import argparse
import math


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the command, the problem, where to read more)."""

    def error(self, message: str):  # noqa: D401 -- argparse's hook
        command = self.prog.removeprefix("esail-opt").strip()
        where = f"{command}: " if command else ""
        self.exit(2, f"esail-opt: error: {where}{message} (see {self.prog} --help)\n")


def _show(value: float) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def number(
    low: float | None = None,
    high: float | None = None,
    *,
    integer: bool = False,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
):
    """An argparse ``type``: a finite number (``integer``: a whole number) in the range given (None: unbounded)."""
    kind = "a whole number" if integer else "a finite number"

    def allowed() -> str:
        if low is None and high is None:
            return kind
        lo = "(" if low_open or low is None else "["
        hi = ")" if high_open or high is None else "]"
        span = f"{lo}{'-inf' if low is None else _show(low)}, {'inf' if high is None else _show(high)}{hi}"
        return f"{kind} in {span}" + (f" {unit}" if unit else "")

    def parse(text: str):
        try:
            value = int(text, 10) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {kind}; allowed: {allowed()}") from None
        if not integer and not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text} is not {kind}; allowed: {allowed()}")
        below = low is not None and (value <= low if low_open else value < low)
        above = high is not None and (value >= high if high_open else value > high)
        if below or above:
            raise argparse.ArgumentTypeError(f"{text} is out of range; allowed: {allowed()}")
        return value

    parse.__name__ = "whole number" if integer else "number"  # argparse names the type in its messages
    return parse


MAX_RUNS = 1_000_000  # spacecraft of one ensemble (results about 100 bytes each; flown in chunks of 500)
MAX_SEED = 2**63 - 1
MAX_WORKERS = 1024
MAX_HOURS = 200 * 8766  # a wind record of 200 years

RUNS = number(1, MAX_RUNS, integer=True)
SEED = number(0, MAX_SEED, integer=True)
WORKERS = number(1, MAX_WORKERS, integer=True)
HOURS = number(1, MAX_HOURS, integer=True)
