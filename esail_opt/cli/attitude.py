"""Subcommands ``attitude`` and ``heliostationary`` of ``esail-opt`` (Bassetto et al. 2019).

``register(subparsers)`` adds both to an argparse subparsers object; each handler returns an exit
code and raises :class:`esail_opt.errors.EsailError` (a bad option value names the option, the value
and the allowed range), which the caller reports.

* ``attitude``: the linear nutation and precession periods (Eq. 43) and the largest pitch of the
  nonlinear simulation (Euler's equations with the torque of Eq. 3);
* ``heliostationary``: the radial motion about the heliostationary point under P or PD voltage
  control (Eqs. 18-26), with an optional voltage limit.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from esail_opt.backend import check_range
from esail_opt.cli.common import add_parser, dumps, plots, print_json
from esail_opt.cli.options import number
from esail_opt.io_atomic import write_text_atomic
from esail_opt.units import RPH_RAD_S, YEAR_S

__all__ = ["register"]


def _emit(result: dict, args: argparse.Namespace, lines: list[str]) -> None:
    if args.json:
        print_json(result)
    else:
        print("\n".join(lines))


# --- attitude ---------------------------------------------------------------------------------------


def _attitude_sail(args: argparse.Namespace):
    from esail_opt.control.spinning_sail import SpinningSail
    from esail_opt.physics.thrust_law import sigma_design_kg_m_s

    check_range("--tethers", args.tethers, 3.0)
    check_range("--length-m", args.length_m, 0.0, low_inclusive=False, unit="m")
    check_range("--inertia-t", args.inertia_t, 0.0, low_inclusive=False, unit="kg m^2")
    check_range("--lambda", args.inertia_parameter, -1.0, 1.0, high_inclusive=False)
    check_range("--spin-rph", args.spin_rph, 0.0, low_inclusive=False, unit="rph")
    check_range("--voltage-kv", args.voltage_kv, 1.0, low_inclusive=False, unit="kV")
    if args.m_coefficient is not None:
        check_range("--m-coefficient", args.m_coefficient, 0.0, 1.0)
    return SpinningSail(
        tethers=int(args.tethers),
        length_m=args.length_m,
        transverse_inertia_kg_m2=args.inertia_t,
        inertia_parameter=args.inertia_parameter,
        spin_rate_rad_s=args.spin_rph * RPH_RAD_S,
        sigma_kg_m_s=float(sigma_design_kg_m_s(args.voltage_kv * 1e3)),
        m_coefficient_override=args.m_coefficient,
    )


def _cmd_attitude(args: argparse.Namespace) -> int:
    from esail_opt.control.attitude import linear_attitude, simulate_attitude

    check_range("--pitch-deg", args.pitch_deg, 0.0, 90.0, high_inclusive=False, unit="deg")
    check_range("--duration-s", args.duration_s, 0.0, low_inclusive=False, unit="s")
    sail = _attitude_sail(args)
    lin = linear_attitude(sail)
    hist = simulate_attitude(sail, math.radians(args.pitch_deg), math.radians(args.clock_deg), args.duration_s)
    result = {
        "m_coefficient": sail.m_coefficient,
        "p_coefficient": sail.p_coefficient,
        "h": sail.h,
        "eigenvalues_imag": sorted(float(e.imag) for e in lin.eigenvalues),
        "stable": lin.stable,
        "nutation_period_s": lin.nutation_period_s,
        "precession_period_s": lin.precession_period_s,
        "inertial_nutation_period_s": lin.inertial_nutation_period_s,
        "max_pitch_deg": hist.max_pitch_deg,
        "min_pitch_deg": float(hist.pitch_deg.min()),
        "initial_pitch_deg": args.pitch_deg,
        "duration_s": args.duration_s,
    }
    if args.out is not None:
        result["figures"] = [str(p) for p in plots().attitude_figures(hist, Path(args.out))]
        write_text_atomic(Path(args.out) / "attitude.json", dumps(result))
    lines = [
        f"shape coefficients (log shape at {args.spin_rph:g} rph): M = {sail.m_coefficient:.5f}, "
        f"P = {sail.p_coefficient:.5f}; h = {sail.h:.4f} (Eq. 41)",
        f"linear model (Eq. 43): {'stable' if lin.stable else 'UNSTABLE'}, "
        f"nutation (pitch) period {lin.nutation_period_s:.2f} s, "
        f"precession period {lin.precession_period_s:.1f} s ({lin.precession_period_s / 60:.2f} min)",
        f"nonlinear run, {args.duration_s:g} s from pitch {args.pitch_deg:g} deg: "
        f"pitch in [{result['min_pitch_deg']:.4f}, {hist.max_pitch_deg:.4f}] deg",
    ] + [f"  figure: {f}" for f in result.get("figures", [])]
    _emit(result, args, lines)
    return 0


# --- heliostationary --------------------------------------------------------------------------------


def _controller(args: argparse.Namespace):
    from esail_opt.control.heliostationary import RadialController

    check_range("--kp", args.kp, 0.0)
    if args.vmax_factor is not None:  # V_max must exceed the wind potential V_w (Eq. 4)
        nominal = RadialController()
        check_range(
            "--vmax-factor", args.vmax_factor, nominal.wind_potential_v / nominal.nominal_voltage_v, low_inclusive=False
        )
    limit = {"max_voltage_factor": args.vmax_factor}
    if args.zeta is None:
        return RadialController(proportional_gain=args.kp, **limit)
    check_range("--kp (with --zeta)", args.kp, 1.0, low_inclusive=False)
    check_range("--zeta", args.zeta, 0.0)
    return RadialController.with_damping(args.kp, args.zeta, **limit)


def _cmd_heliostationary(args: argparse.Namespace) -> int:
    from esail_opt.control.heliostationary import simulate_radial

    check_range("--insertion-error", args.insertion_error, -0.5, 0.5)
    check_range("--years", args.years, 0.0, 100.0, low_inclusive=False, unit="yr")
    ctrl = _controller(args)
    hist = simulate_radial(ctrl, args.insertion_error, args.years * YEAR_S)
    zeta = ctrl.damping_ratio
    damped = ctrl.linear_period_s / math.sqrt(1.0 - zeta**2) if zeta < 1.0 else math.nan
    result = {
        "proportional_gain": ctrl.proportional_gain,
        "derivative_gain": ctrl.derivative_gain,
        "damping_ratio": zeta,
        "linear_period_days": ctrl.linear_period_s / 86400.0,
        "linear_damped_period_days": damped / 86400.0,
        "simulated_period_days": hist.period_s / 86400.0,
        "throttle_range": hist.throttle_range,
        "max_throttle_deviation": hist.max_throttle_deviation,
        "voltage_range_kv": hist.voltage_range_v / 1e3,
        "saturated_fraction": float(hist.saturated.mean()),
        "final_error": hist.final_error,
        "left_neighbourhood": hist.left_neighbourhood,
        "simulated_years": float(hist.time_s[-1] / YEAR_S),
    }
    if args.out is not None:
        result["figures"] = [str(plots().heliostationary_figure(hist, Path(args.out)))]
        write_text_atomic(Path(args.out) / "heliostationary.json", dumps(result))
    lines = [
        f"control: k_p = {ctrl.proportional_gain:g}, k_d = {ctrl.derivative_gain:.4g}, zeta = {zeta:.4g}"
        + ("" if args.vmax_factor is None else f", V_max = {args.vmax_factor:g} V_bar"),
        f"oscillation period: simulated {result['simulated_period_days']:.2f} days, "
        f"linear 2 pi / omega_n = {result['linear_period_days']:.2f} days",
        f"voltage variation: max |u - 1| = {hist.max_throttle_deviation:.5f}, "
        f"range (Eq. 21) = {hist.throttle_range:.5f}, {result['voltage_range_kv']:.4f} kV with Eq. (4)",
        f"final error nu = {hist.final_error:.3e} after {result['simulated_years']:.3f} years"
        + (" (left the neighbourhood of the point)" if hist.left_neighbourhood else ""),
    ] + [f"  figure: {f}" for f in result.get("figures", [])]
    _emit(result, args, lines)
    return 0


# --- registration -----------------------------------------------------------------------------------


def register(subparsers) -> None:
    """Add the ``attitude`` and ``heliostationary`` subcommands to an argparse subparsers object."""
    p = add_parser(
        subparsers,
        "attitude",
        "spinning E-sail attitude: linear periods and a nonlinear run",
        """
  esail-opt attitude --pitch-deg 5 --spin-rph 40 --json
  esail-opt attitude --m-coefficient 0.0026 --out out/attitude   # the printed M of Bassetto et al.""",
        description="Spin-axis dynamics of a spinning E-sail (Bassetto et al. 2019, Eqs. 27-47): the "
        "linear nutation and precession periods (Eq. 43) and a nonlinear run.",
    )
    p.add_argument("--pitch-deg", type=number(), default=5.0, help="initial pitch angle alpha_n of the spin axis, deg")
    p.add_argument("--clock-deg", type=number(), default=90.0, help="initial clock angle delta_n, deg")
    p.add_argument("--spin-rph", type=number(), default=40.0, help="spin rate, revolutions per hour")
    p.add_argument(
        "--tethers", type=number(3, 100000, integer=True), default=500, help="number of tethers N (at least 3)"
    )
    p.add_argument("--length-m", type=number(), default=2000.0, help="tether length L, m")
    p.add_argument("--inertia-t", type=number(), default=1000.0, help="transverse moment of inertia I_t, kg m^2")
    p.add_argument(
        "--lambda",
        dest="inertia_parameter",
        type=number(),
        default=-0.5,
        help="inertia parameter lambda = (I_t - I_z)/I_t, in [-1, 1)",
    )
    p.add_argument("--voltage-kv", type=number(), default=20.0, help="tether voltage, kV (sets sigma of Eq. 4)")
    p.add_argument(
        "--m-coefficient",
        type=number(),
        default=None,
        help="shape coefficient M instead of the log-shape value (e.g. the printed 0.0026)",
    )
    p.add_argument("--duration-s", type=number(), default=1200.0, help="simulated time, s")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--out", default=None, metavar="DIR", help="write the figures and attitude.json here")
    p.set_defaults(func=_cmd_attitude)

    p = add_parser(
        subparsers,
        "heliostationary",
        "radial motion about a heliostationary point under voltage control",
        """
  esail-opt heliostationary --insertion-error 0.01 --kp 2
  esail-opt heliostationary --kp 2 --zeta 1 --vmax-factor 1.2 --json""",
        description="Radial motion of an E-sail about its heliostationary point under P or PD voltage "
        "control (Bassetto et al. 2019, Eqs. 16-26).",
    )
    p.add_argument(
        "--insertion-error",
        type=number(),
        default=0.01,
        help="initial radial error nu_0 = r/r_0 - 1 (dimensionless, in [-0.5, 0.5])",
    )
    p.add_argument("--kp", type=number(), default=2.0, help="proportional gain k_p (0: no control)")
    p.add_argument("--zeta", type=number(), default=None, help="damping ratio for PD control (needs k_p > 1)")
    p.add_argument("--years", type=number(), default=3.0, help="simulated time, years")
    p.add_argument("--vmax-factor", type=number(), default=None, help="voltage limit V_max / V_bar (default: no limit)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--out", default=None, metavar="DIR", help="write the figure and heliostationary.json here")
    p.set_defaults(func=_cmd_heliostationary)
