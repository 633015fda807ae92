"""A problem written back as a TOML file: the inverse of :meth:`esail_opt.ocp.problem.Problem.from_file`.

The standard library reads TOML (``tomllib``) but does not write it. A problem holds few kinds of
value (text, numbers, true/false, lists of three numbers, and the one nested table
``solver.ipopt``), so this module writes those and refuses anything else by name; reading the text
back gives the same problem (``tests/test_builder.py`` checks it for every shipped problem).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

from esail_opt.errors import ProblemError


def _value(value: Any, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ProblemError(f"{where} = {value!r}: TOML problem files hold finite numbers only")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v, where) for v in value) + "]"
    raise ProblemError(f"{where} = {value!r:.60}: a {type(value).__name__} cannot be written to a problem file")


def _table(lines: list[str], header: str, table: Mapping) -> None:
    scalars = {k: v for k, v in table.items() if not isinstance(v, Mapping)}
    lines += ["", f"[{header}]"] + [f"{k} = {_value(v, f'{header}.{k}')}" for k, v in scalars.items()]
    for key, sub in table.items():
        if isinstance(sub, Mapping) and sub:
            _table(lines, f"{header}.{key}", sub)


def toml_text(data: Mapping) -> str:
    """The TOML text of a problem in its dictionary layout (:meth:`Problem.to_dict`).

    Top-level keys come first (empty text is left out), then one table per section.
    """
    lines = [f"{k} = {_value(v, k)}" for k, v in data.items() if not isinstance(v, Mapping) and v != ""]
    for key, table in data.items():
        if isinstance(table, Mapping):
            _table(lines, key, table)
    return "\n".join(lines).lstrip("\n") + "\n"
