"""esail_opt: trajectory design for electric solar wind sail (E-sail) spacecraft.

The physics layer (:mod:`esail_opt.physics`, :mod:`esail_opt.wind`) implements the models of
Toivanen & Janhunen (2009, 2017) and Bassetto, Mengali & Quarta (2019). Every law accepts CasADi
symbols as well as floats and numpy arrays, so the optimizer and the propagator share one copy.
SI units at every public boundary.
"""

__version__ = "0.1.0"

from esail_opt.errors import EsailError, PhysicalRangeError  # noqa: E402,F401
