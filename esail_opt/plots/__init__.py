"""Figures written to files: physics maps, solutions, replays, ensembles, attitude.

Every figure has a ``build_*`` function that returns the matplotlib Figure (for notebooks and
tests) and a file-writing function (the names the command line calls) that saves and closes it;
styles are shared (:mod:`esail_opt.plots.style`). The top of the package: it draws what the
layers below computed and computes no physics of its own.

The backend is left to matplotlib (Agg on a machine without a screen; the command line selects
Agg itself), so that importing this package in a notebook keeps inline figures working.
"""

from esail_opt.plots.attitude import attitude_figures, heliostationary_figure
from esail_opt.plots.navigation import (
    build_ensemble_figure,
    build_replay_figure,
    ensemble_figure,
    replay_deviation,
    replay_figure,
)
from esail_opt.plots.physics import (
    acceleration_profiles,
    build_acceleration_profiles,
    build_thrust_vectoring,
    physics_figures,
    thrust_vectoring,
)
from esail_opt.plots.sweep import build_launch_window_figure, build_sweep_figure, sweep_figures
from esail_opt.plots.transfer import (
    build_controls_figure,
    build_sun_distance_figure,
    build_trajectory_figure,
    solution_figures,
)

__all__ = [
    "attitude_figures",
    "heliostationary_figure",
    "build_launch_window_figure",
    "build_sweep_figure",
    "sweep_figures",
    "acceleration_profiles",
    "build_acceleration_profiles",
    "build_controls_figure",
    "build_ensemble_figure",
    "build_replay_figure",
    "build_sun_distance_figure",
    "build_thrust_vectoring",
    "build_trajectory_figure",
    "ensemble_figure",
    "physics_figures",
    "replay_deviation",
    "replay_figure",
    "solution_figures",
    "thrust_vectoring",
]
