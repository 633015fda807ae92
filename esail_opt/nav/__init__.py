"""Navigation: the plan a spacecraft flies, its files, its validating replay and its flights through the wind.

Above :mod:`esail_opt.ocp` (a plan is made from a Solution) and below :mod:`esail_opt.control`:

* :mod:`~esail_opt.nav.plan` (NavigationPlan), :mod:`~esail_opt.nav.io` (JSON, CSV, CCSDS OEM),
  :mod:`~esail_opt.nav.controls` (a plan's control interpolant and its thrust mapping);
* :mod:`~esail_opt.nav.propagate` (the validating replay), :mod:`~esail_opt.nav.target`,
  :mod:`~esail_opt.nav.verify` (a solve counts only when its plan replays within tolerance);
* :mod:`~esail_opt.nav.sail_in_wind`, :mod:`~esail_opt.nav.flight` (passive and active flights),
  :mod:`~esail_opt.nav.arrival` (closest approach, Table 2 classes);
* closed loop: :mod:`~esail_opt.nav.navigation_model` (onboard estimate from fixes and the
  accelerometer), :mod:`~esail_opt.nav.guidance` (the rest of the transfer re-solved from it),
  :mod:`~esail_opt.nav.closed_loop` (the flights: voltage servo, re-solves at a cadence, threshold, end game);
  :mod:`~esail_opt.nav.montecarlo` (ensembles on local processes or Dask).
"""
