"""The catalogue of shipped problems: find a problem file by path or by its shipped name.

The problem files live in the top-level ``problems/`` folder of a clone and install as the package
data of ``esail_opt.problems`` (see pyproject.toml), so a name such as ``earth_mars`` resolves the
same way from a clone, an editable install or a wheel.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from esail_opt.errors import ProblemError


def shipped_problems_dir() -> Path:
    """The folder that holds the shipped ``*.toml`` problem files."""
    return Path(str(resources.files("esail_opt.problems")))


def shipped_problems() -> list[Path]:
    """Paths of every shipped problem file, sorted by name."""
    return sorted(shipped_problems_dir().glob("*.toml"))


def resolve_problem_path(name: str | Path) -> Path:
    """A problem file, given its path or the name of a shipped problem (``earth_mars``).

    A path that names an existing *file* wins; a folder of the same name (for example the output
    folder of an earlier ``esail-opt solve earth_mars --out earth_mars``) never shadows a shipped
    problem.

    Raises
    ------
    ProblemError
        When ``name`` is neither an existing file nor a shipped problem; the message lists both.
    """
    path = Path(name)
    if path.is_file():
        return path
    shipped = shipped_problems_dir() / f"{str(name).removesuffix('.toml')}.toml"
    if shipped.is_file():
        return shipped
    names = ", ".join(p.stem for p in shipped_problems())
    kind = "a folder, not a problem file" if path.is_dir() else "no such problem file"
    raise ProblemError(f"{name}: {kind}, nor the name of a shipped problem (shipped: {names})")
