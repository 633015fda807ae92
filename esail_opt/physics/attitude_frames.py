"""Sail attitude in the local radial-transverse-normal (RTN) frame.

RTN: R along the Sun-spacecraft line (anti-sunward), T in the orbital plane toward the motion, N
along the orbital angular momentum. A sail attitude is its unit normal n, taken on the anti-sunward
side (n . R >= 0), or its pitch angle alpha (between n and R, the "sail angle" of Toivanen &
Janhunen 2017) and clock angle delta (from T toward N about R):
n = (cos alpha, sin alpha cos delta, sin alpha sin delta).
"""

from __future__ import annotations

from esail_opt import backend as bk


def normal_from_pitch_clock(pitch_rad, clock_rad):
    """Unit sail normal in RTN from pitch and clock angles (rad)."""
    bk.check_range("pitch_rad", pitch_rad, 0.0, 3.141592653589793 / 2.0)
    sp = bk.sin(pitch_rad)
    return bk.vector(bk.cos(pitch_rad), sp * bk.cos(clock_rad), sp * bk.sin(clock_rad))


def pitch_clock_from_normal(normal_rtn):
    """Pitch and clock angles (rad) of a unit sail normal given in RTN."""
    nr, nt, nn = bk.components(normal_rtn)
    return bk.arctan2(bk.sqrt(nt * nt + nn * nn), nr), bk.arctan2(nn, nt)


def radial_unit_rtn():
    """The Sun-spacecraft unit vector R in the RTN frame."""
    return bk.vector(1.0, 0.0, 0.0)
