"""esail_opt: trajectory design for electric solar wind sail (E-sail) spacecraft.

The physics layer (:mod:`esail_opt.physics`, :mod:`esail_opt.wind`) implements the models of
Toivanen & Janhunen (2009, 2017) and Bassetto, Mengali & Quarta (2019). Every law accepts CasADi
symbols as well as floats and numpy arrays, so the optimizer and the propagator share one copy.
SI units at every public boundary.

The Python API (:mod:`esail_opt.api`) is importable from here: ``esail_opt.ProblemBuilder``,
``esail_opt.load_problem``, ``esail_opt.solve``, ``esail_opt.save_plan``, ``esail_opt.load_plan``,
``esail_opt.replay``, ``esail_opt.export_csv``, ``esail_opt.export_oem``, ``esail_opt.write_figures``.
Each is loaded when first used, so that ``import esail_opt`` (and every command) stays light.
"""

__version__ = "0.1.0"

from esail_opt.errors import EsailError, PhysicalRangeError  # noqa: E402,F401

_API = (
    "Problem",
    "ProblemBuilder",
    "ReplayResult",
    "VerifiedSolve",
    "export_csv",
    "export_oem",
    "load_plan",
    "load_problem",
    "replay",
    "save_plan",
    "solve",
    "write_figures",
)


def __getattr__(name: str):
    if name in _API:
        from esail_opt import api

        return getattr(api, name)
    raise AttributeError(f"module 'esail_opt' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(list(globals()) + list(_API))
