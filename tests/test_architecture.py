"""The house rules, checked on the import graph of esail_opt (every import, module level or deferred).

Layers from the ground up (docs/architecture.md): base (units, errors, backend, io_atomic, data),
physics, astro, wind, ocp, nav, control and sweep (side by side), plots, then at the top the Python API
(esail_opt.api), the command line (cli) and the documentation's reference pages (esail_opt.reference). A
module imports only its own layer and the layers below (wind beside astro: neither imports the other);
no two modules import each other, directly or around a longer circle; nothing imports the command line
but the reference pages, which document its parser. The one reach upward is the package's lazy facade:
``esail_opt.__getattr__`` loads esail_opt.api on first use, so that ``import esail_opt`` stays light.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "esail_opt"
BASE = {
    "esail_opt",
    "esail_opt.units",
    "esail_opt.errors",
    "esail_opt.backend",
    "esail_opt.io_atomic",
    "esail_opt.frozen",
    "esail_opt.output_folder",
    "esail_opt.data",
}
ALLOWED = {  # layer -> the layers it may import
    "base": {"base"},
    "physics": {"base", "physics"},
    "astro": {"base", "physics", "astro"},
    "wind": {"base", "physics", "wind"},
    "ocp": {"base", "physics", "astro", "ocp"},
    "nav": {"base", "physics", "astro", "wind", "ocp", "nav"},
    "control": {"base", "physics", "astro", "wind", "ocp", "nav", "control"},
    "sweep": {"base", "physics", "astro", "wind", "ocp", "nav", "sweep"},
    "plots": {"base", "physics", "astro", "wind", "ocp", "nav", "control", "sweep", "plots"},
    "api": {"base", "physics", "astro", "wind", "ocp", "nav", "control", "sweep", "plots", "api"},
    "cli": {"base", "physics", "astro", "wind", "ocp", "nav", "control", "sweep", "plots", "cli"},
    "reference": {"base", "physics", "astro", "wind", "ocp", "nav", "control", "sweep", "plots", "cli", "reference"},
}
FACADE = ("esail_opt", "esail_opt.api")  # the package root loads the API lazily (its module __getattr__)


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer(module: str) -> str:
    if module in BASE or module.startswith("esail_opt.data."):
        return "base"
    return module.split(".")[1]


def imports_of(path: Path, modules: set[str]) -> set[str]:
    """The esail_opt modules that ``path`` imports (``from pkg import mod`` counts as the module)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("esail_opt")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("esail_opt"):
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                found.add(sub if sub in modules else node.module)
    return found - {module_name(path)}


def graph() -> dict[str, set[str]]:
    files = [p for p in PACKAGE.rglob("*.py") if "problems" not in p.parts]
    modules = {module_name(p) for p in files}
    return {module_name(p): imports_of(p, modules) for p in files}


def test_every_module_is_in_a_known_layer():
    assert {layer(m) for m in graph()} <= set(ALLOWED)


def test_no_module_imports_a_layer_above_its_own():
    wrong = sorted(
        f"{m} -> {d}"
        for m, deps in graph().items()
        for d in deps
        if d != "esail_opt" and layer(d) not in ALLOWED[layer(m)] and (m, d) != FACADE
    )
    assert not wrong, "imports that reach up:\n" + "\n".join(wrong)


def test_nothing_imports_the_command_line():
    wrong = sorted(
        f"{m} -> {d}"
        for m, deps in graph().items()
        for d in deps
        if layer(d) == "cli" and layer(m) not in ("cli", "reference")
    )
    assert not wrong


def test_no_import_circles():
    g = graph()
    circles, state = [], {}

    def visit(m, stack):
        state[m] = "open"
        for d in sorted(g.get(m, ())):
            if d not in g or d == "esail_opt":
                continue
            if state.get(d) == "open":
                circles.append(" -> ".join(stack[stack.index(d) :] + [d]))
            elif d not in state:
                visit(d, stack + [d])
        state[m] = "done"

    for m in sorted(g):
        if m not in state:
            visit(m, [m])
    assert not circles, "import circles:\n" + "\n".join(circles)


def test_the_acceleration_mapping_exists_once():
    # the control vector becomes an acceleration only in physics/sail_thrust.py: no other module
    # calls a thrust law's acceleration_rtn with a control layout of its own
    callers = sorted(
        str(p.relative_to(PACKAGE))
        for p in PACKAGE.rglob("*.py")
        if ".law.acceleration_rtn(" in p.read_text(encoding="utf-8")
    )
    assert callers == ["physics/sail_thrust.py"], callers
