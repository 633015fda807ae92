"""The earth_mars problem written in ASSET (asset-asrl, Georgia Tech), for a side-by-side timing.

Same formulation as esail_opt's relaxed solve and benchmarks/rockit_earth_mars.py: planar polar
dynamics in canonical units (au, mu_sun = 1, TU = 58.1324 days), the cone-model thrust-vector
fraction w with |w| <= 1 inside the 20 deg cone, free final time, circle-to-circle boundary
conditions, minimum t_f. Solved with ASSET's own interior-point solver PSIOPT on an LGL
collocation mesh (not IPOPT). ASSET is an optional benchmark dependency kept in its own virtual
environment (pip install asset-asrl); this file imports only asset_asrl, numpy and the standard
library, so it runs there without esail_opt:

    /path/to/asset-venv/bin/python benchmarks/asset_earth_mars.py --segments 128

Notes. The cone is written by default as |w_t| <= tan(20 deg) w_r, which is the same set as
esail_opt's w_r >= 0, w_t^2 <= tan^2 w_r^2 (--cone-form quadratic) but keeps its gradients at the
coast (w = 0); with the quadratic rows PSIOPT reaches the same t_f but never meets its KKT tolerance.
ASSET transcribes lazily, so build_seconds is near zero and the transcription is in solve_seconds.
LGL3 on N segments has N + 1 state nodes; t_f converges only about like 1/N to 1/N^2 (the
thrust-coast switches), reaching 0.01 day of 587.2431 at N = 128 (0.003 day; 80 is a marginal 0.0096).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import asset_asrl as ast
import numpy as np

vf = ast.VectorFunctions
oc = ast.OptimalControl
Args = vf.Arguments

# canonical units
MU_SUN = 1.32712440018e20  # m^3/s^2
AU = 1.495978707e11  # m
TU_DAYS = math.sqrt(AU**3 / MU_SUN) / 86400.0  # 58.1324 days
A_C = 0.5e-3 / (MU_SUN / AU**2)  # 0.5 mm/s^2 at 1 au, about 0.08425 canonical
EXPONENT = 7.0 / 6.0
CONE = math.radians(20.0)
R0, R1 = 1.0, 1.524
TF_GUESS = 10.0

# ODE input vector layout: [r, theta, v_r, v_t, t, w_r, w_t]
IR, ITH, IVR, IVT, IT, IWR, IWT = range(7)


class PolarESail(oc.ODEBase):
    """r' = v_r, theta' = v_t/r, v_r' = v_t^2/r - 1/r^2 + a w_r, v_t' = -v_r v_t/r + a w_t, a = a_c r^-7/6."""

    def __init__(self, a_c: float, exponent: float):
        XtU = oc.ODEArguments(4, 2)
        r, th, vr, vt = XtU.XVec().tolist()
        wr, wt = XtU.UVec().tolist()
        acc = a_c * (1.0 / r) ** exponent
        ode = vf.stack(
            [
                vr,
                vt / r,
                vt * vt / r - 1.0 / (r * r) + acc * wr,
                -1.0 * vr * vt / r + acc * wt,
            ]
        )
        super().__init__(ode, 4, 2)


def initial_guess(n: int = 100) -> list:
    tf = TF_GUESS
    out = []
    for t in np.linspace(0.0, tf, n):
        s = t / tf
        r = R0 + (R1 - R0) * s
        out.append(np.array([r, 0.8 * t, 0.0, 1.0 / math.sqrt(r), t, math.cos(CONE), math.sin(CONE)]))
    return out


def solve_with_asset(
    segments: int,
    transcription: str = "LGL3",
    tol: float = 1e-8,
    threads: int = 1,
    print_level: int = 3,
    cone_form: str = "linear",
) -> dict:
    t0 = time.perf_counter()
    ode = PolarESail(A_C, EXPONENT)
    phase = ode.phase(transcription, initial_guess(), segments)
    # boundary conditions (theta(t_f) free); t_0 = 0 fixed, t_f free
    phase.addBoundaryValue("Front", [IR, ITH, IVR, IVT, IT], [R0, 0.0, 0.0, 1.0 / math.sqrt(R0), 0.0])
    phase.addBoundaryValue("Back", [IR, IVR, IVT], [R1, 0.0, 1.0 / math.sqrt(R1)])
    # path constraints, g <= 0: |w|^2 <= 1 and the 20 deg cone about the Sun line
    tan_c = math.tan(CONE)
    w = Args(2)
    phase.addInequalCon("Path", w.squared_norm() - 1.0, [IWR, IWT])
    if cone_form == "quadratic":
        # literally esail_opt's / rockit's rows: w_r >= 0, w_t^2 <= tan^2 w_r^2. Their gradients vanish
        # at w = 0 (the coast), and PSIOPT then stalls (t_f right, KKT error ~0.1, NOTCONVERGED at MaxIters)
        phase.addLowerVarBound("Path", IWR, 0.0)
        phase.addInequalCon("Path", w[1] * w[1] - (tan_c * tan_c) * (w[0] * w[0]), [IWR, IWT])
    else:
        # the same set written as |w_t| <= tan(cone) w_r (w_r >= 0 follows): two linear rows that stay
        # independent at w = 0, so PSIOPT converges to its tolerances
        phase.addInequalCon("Path", w[1] - tan_c * w[0], [IWR, IWT])
        phase.addInequalCon("Path", -1.0 * w[1] - tan_c * w[0], [IWR, IWT])
    phase.addDeltaTimeObjective(1.0)

    phase.setThreads(threads, threads)
    opt = phase.optimizer
    opt.set_PrintLevel(print_level)
    opt.set_KKTtol(tol)
    opt.set_EContol(tol)
    opt.set_IContol(tol)
    opt.set_Bartol(tol)
    opt.set_MaxIters(1000)
    t_build = time.perf_counter()
    flag = phase.optimize()
    t_solve = time.perf_counter()

    traj = np.array(phase.returnTraj())
    tf = float(traj[-1, IT] - traj[0, IT])
    return {
        "tf": tf,
        "flag": str(flag),
        "converged": flag == ast.Solvers.ConvergenceFlags.CONVERGED,
        "build_seconds": t_build - t0,
        "solve_seconds": t_solve - t_build,
        "iterations": int(opt.LastIterNum),
        "traj": traj,
    }


def main() -> None:
    """A whole process, as a user of ASSET would run it: solve earth_mars on N segments, print t_f."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, default=128)
    parser.add_argument("--transcription", default="LGL3", help="LGL3 (default), LGL5, LGL7, Trapezoidal")
    parser.add_argument("--tol", type=float, default=1e-8)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument(
        "--cone-form",
        choices=("linear", "quadratic"),
        default="linear",
        help="linear: |w_t| <= tan(c) w_r (default); quadratic: w_r >= 0, w_t^2 <= tan^2(c) w_r^2",
    )
    parser.add_argument("--verbose", action="store_true", help="print PSIOPT's console")
    args = parser.parse_args()
    r = solve_with_asset(
        args.segments, args.transcription, args.tol, args.threads, 0 if args.verbose else 3, args.cone_form
    )
    print(
        json.dumps(
            {
                "tf_days": r["tf"] * TU_DAYS,
                "segments": args.segments,
                "transcription": args.transcription,
                "build_seconds": r["build_seconds"],
                "solve_seconds": r["solve_seconds"],
                "iterations": r["iterations"],
                "converged": bool(r["converged"]),
                "cone_form": args.cone_form,
            }
        )
    )


if __name__ == "__main__":
    main()
