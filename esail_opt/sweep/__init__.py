"""Trade studies: one problem solved over a grid of its keys, continued from point to point.

Above the navigation layer (every point is a verified solve, :mod:`esail_opt.nav.verify`) and below
the figures and the command line: :mod:`~esail_opt.sweep.grid` reads the grid axes
(``KEY=START:STOP:COUNT``, ISO date ranges, lists), :mod:`~esail_opt.sweep.run` solves the points
with continuation on local processes or a Dask cluster, checkpointed, into a :class:`SweepResult`.
"""

from esail_opt.sweep.grid import GridAxis, parse_grid
from esail_opt.sweep.run import SweepResult, sweep

__all__ = ["GridAxis", "parse_grid", "SweepResult", "sweep"]
