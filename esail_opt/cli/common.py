"""Shared pieces of the ``esail-opt`` subcommands: help formatting, JSON output, progress, figures.

Nothing here computes physics; the subcommand modules parse, call the library and print.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the examples' line breaks and appends each option's default to its help."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if "%(default)" in text or default in (None, False, argparse.SUPPRESS) or action.option_strings == []:
            return text
        if isinstance(default, list) and not default:
            return text
        return f"{text} (default: %(default)s)"


def add_parser(
    sub, name: str, help_text: str, examples: str, description: str | None = None
) -> argparse.ArgumentParser:
    """A subcommand parser with the shared formatter and an ``examples:`` epilog."""
    return sub.add_parser(
        name,
        help=help_text,
        description=description or help_text[0].upper() + help_text[1:] + ".",
        epilog="examples:\n" + examples.strip("\n"),
        formatter_class=HelpFormatter,
    )


def json_safe(value):
    """A copy of ``value`` that JSON can write: NaN and infinities become ``None``, numpy scalars floats."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalar
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(value) -> str:
    """Strict JSON text (no NaN or Infinity tokens)."""
    return json.dumps(json_safe(value), indent=2, allow_nan=False)


def print_json(value) -> None:
    print(dumps(value))


def progress_enabled(args: argparse.Namespace) -> bool:
    """Progress on stderr: a bar on a terminal (not beside ``--json`` output there), plain lines elsewhere."""
    return not (getattr(args, "json", False) and sys.stderr.isatty())


def plots():
    """The figure module, with matplotlib on its file-only backend (imported only by commands that plot)."""
    import matplotlib

    matplotlib.use("Agg")
    from esail_opt import plots as module

    return module


def out_dir(path: str | None) -> Path | None:
    return Path(path) if path else None
