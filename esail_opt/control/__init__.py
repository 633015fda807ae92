"""Attitude and orbit control of a spinning E-sail.

* :mod:`esail_opt.control.attitude` - rigid-body attitude dynamics of the axisymmetric spinning
  sail under its propulsive torque, and their linear stability (Bassetto, Mengali & Quarta 2019,
  Eqs. 27-47);
* :mod:`esail_opt.control.heliostationary` - radial dynamics about a heliostationary point, P and
  PD voltage control, the Lyapunov function of the Appendix (Bassetto et al. 2019, Eqs. 16-26,
  48-51);
* :mod:`esail_opt.control.plan_check` - what a navigation plan's attitude history costs in
  torque-free voltage modulation and whether the sail's torque can turn it fast enough
  (Toivanen & Janhunen 2017, Sec. 4), with the rigid-tether comparisons of their Fig. 6.
"""
