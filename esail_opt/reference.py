"""The reference pages of the documentation, generated from the code so that they cannot drift from it.

* :func:`problem_file_reference`: every key of a problem file, section by section and kind by kind
  (endpoint kinds, thrust-vector laws, objectives), from the schema that validates the files
  (:mod:`esail_opt.ocp.schema`);
* :func:`cli_reference`: every command and option of ``esail-opt``, from its argument parser.

Both return Markdown; the documentation build (``docs/conf.py``) writes them into the site.
"""

from __future__ import annotations

import argparse

PROBLEM_INTRO = """\
A problem file is a TOML file with the sections below. Every key has its unit in its name (SI or the
unit the name says: `_au`, `_deg`, `_days`, `_km`, `_mm_s2`), and is checked when the file is read:
an unknown key, a value of the wrong type or out of its range, or a key that does not apply to the
chosen kind or law is refused with a message that names the file, the key, the value and what is
allowed. `esail-opt solve FILE --set section.key=value` overrides any key, and
`esail_opt.ProblemBuilder` builds the same sections in Python.

This page is generated from the schema in `esail_opt.ocp.schema` that validates the files.
"""


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _key_table(keys) -> list[str]:
    rows = ["| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
    for k in keys:
        allowed = k.range_text() or ", ".join(f"`{c}`" for c in k.allowed_choices())
        default = "required" if k.required else ("" if k.default is None else f"`{k.default!r}`")
        rows.append(f"| `{k.name}` | {k.type} | {_cell(default)} | {_cell(allowed)} | {_cell(k.doc)} |")
    return rows if len(rows) > 2 else ["(no keys besides `kind`)"]


def _kind_block(title: str, summary: str, keys, note: str = "") -> list[str]:
    lines = ["", f"### {title}", ""]
    if summary:
        lines += [summary.strip(), ""]
    if note:
        lines += [note, ""]
    return lines + _key_table(keys)


def problem_file_reference() -> str:
    """The problem file reference page (Markdown): every section, kind, law and key."""
    from esail_opt.ocp import endpoints, objectives
    from esail_opt.ocp import problem as p
    from esail_opt.physics import laws

    out = ["# Problem file reference", "", PROBLEM_INTRO, "## Top level", ""] + _key_table(p.TOP_KEYS)
    for role in ("departure", "arrival"):
        kinds = endpoints.kinds_for(role)
        out += [
            "",
            f"## [{role}]",
            "",
            f"`kind` is one of {', '.join(f'`{k}`' for k in kinds)}; each takes the keys of its table.",
            "",
        ]
        for kind in kinds:
            cls = endpoints.ENDPOINTS[kind]
            frames = " and ".join(f"`{f}`" for f in cls.frames)
            out += _kind_block(
                f'{role}: kind = "{kind}"',
                cls.summary or (cls.__doc__ or "").split("\n")[0],
                cls.keys(role),
                f"Frames: {frames}.",
            )
    out += ["", "## [sail]", "", "Keys of every law:", ""] + _key_table(p.SAIL_KEYS)
    for name, info in laws.LAWS.items():
        out += _kind_block(
            f'sail: law = "{name}"',
            f"{info.summary} ({info.reference})",
            p._law_keys(info),
            "Its own keys, besides those of every law:",
        )
    for section in ("path", "coasting"):
        out += ["", f"## [{section}]", ""] + _key_table(p.section_keys(section).values())
    out += [
        "",
        "## [objective]",
        "",
        f"`kind` is one of {', '.join(f'`{k}`' for k in objectives.OBJECTIVES)} (default `minimum_time`).",
        "",
    ]
    for kind, objective in objectives.OBJECTIVES.items():
        out += _kind_block(
            f'objective: kind = "{kind}"', (objective.__doc__ or "").strip().split("\n")[0], objective.keys()
        )
    out += ["", "## [solver]", ""] + _key_table(p.SOLVER_KEYS)
    return "\n".join(out) + "\n"


def _option_row(action: argparse.Action) -> str:
    names = ", ".join(f"`{s}`" for s in action.option_strings) or f"`{action.metavar or action.dest}`"
    if action.option_strings and action.nargs != 0 and action.metavar:
        names += f" {_cell(str(action.metavar))}"
    text = (action.help or "").replace("%(default)s", str(action.default)).replace("%%", "%")
    if action.choices and not isinstance(action.choices, dict):
        text += " (one of " + ", ".join(f"`{c}`" for c in action.choices) + ")"
    return f"| {names} | {_cell(text)} |"


def _parser_block(parser: argparse.ArgumentParser) -> list[str]:
    rows = [
        _option_row(a)
        for a in parser._actions
        if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction)) and a.help != argparse.SUPPRESS
    ]
    lines = ["", "| argument | meaning |", "|---|---|", *rows] if rows else ["", "No options besides `--help`."]
    if parser.epilog:
        lines += ["", "```text", parser.epilog.strip(), "```"]
    return lines


def cli_reference() -> str:
    """The command-line reference page (Markdown): every command of ``esail-opt`` and its options."""
    from esail_opt.cli import build_parser

    parser = build_parser()
    out = [
        "# Command-line reference",
        "",
        "Generated from the argument parser of `esail-opt` (`esail_opt.cli`). Every command also answers `--help`.",
        "",
        "```text",
        parser.format_usage().strip(),
        "```",
    ]
    out += _parser_block(parser)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, command in sub.choices.items():
        out += [
            "",
            f"## `esail-opt {name}`",
            "",
            _cell(command.description or ""),
            "",
            "```text",
            command.format_usage().strip(),
            "```",
            *_parser_block(command),
        ]
    return "\n".join(out) + "\n"
