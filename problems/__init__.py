"""The shipped problem files, installed as the package data of ``esail_opt.problems``.

Each ``*.toml`` here is a documented, runnable case (schema: :mod:`esail_opt.ocp.problem`);
:mod:`esail_opt.ocp.catalog` finds them by name.
"""
