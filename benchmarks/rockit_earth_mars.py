"""The earth_mars problem written in rockit (KU Leuven), for a side-by-side timing.

Same formulation as esail_opt's relaxed solve: planar polar dynamics in canonical units, the
cone-model thrust-vector fraction w with |w| <= 1 inside the 20 deg cone, free final time,
circle-to-circle boundary conditions, the same IPOPT options. rockit is an optional benchmark
dependency (pip install rockit-meco).
"""

from __future__ import annotations

import math
import time

import casadi as ca


def solve_with_rockit(
    a_c: float,
    exponent: float,
    cone_rad: float,
    r0: float,
    r1: float,
    segments: int,
    tf_guess: float,
    method: str = "collocation",
    tol: float = 1e-8,
) -> dict:
    from rockit import DirectCollocation, FreeTime, MultipleShooting, Ocp

    t0 = time.perf_counter()
    ocp = Ocp(T=FreeTime(tf_guess))
    r, th, vr, vt = ocp.state(), ocp.state(), ocp.state(), ocp.state()
    w = ocp.control(2)
    acc = a_c * (1.0 / r) ** exponent
    ocp.set_der(r, vr)
    ocp.set_der(th, vt / r)
    ocp.set_der(vr, vt**2 / r - 1.0 / r**2 + acc * w[0])
    ocp.set_der(vt, -vr * vt / r + acc * w[1])
    ocp.subject_to(ca.sumsqr(w) <= 1)
    ocp.subject_to(w[0] >= 0)
    ocp.subject_to(w[1] ** 2 <= math.tan(cone_rad) ** 2 * w[0] ** 2)
    for x, v in ((r, r0), (th, 0.0), (vr, 0.0), (vt, 1.0 / math.sqrt(r0))):
        ocp.subject_to(ocp.at_t0(x) == v)
    for x, v in ((r, r1), (vr, 0.0), (vt, 1.0 / math.sqrt(r1))):
        ocp.subject_to(ocp.at_tf(x) == v)
    s = ocp.t / tf_guess
    ocp.set_initial(r, r0 + (r1 - r0) * s)
    ocp.set_initial(th, 0.8 * tf_guess * s)
    ocp.set_initial(vt, 1.0 / ca.sqrt(r0 + (r1 - r0) * s))
    ocp.set_initial(w, ca.vertcat(math.cos(cone_rad), math.sin(cone_rad)))
    ocp.add_objective(ocp.T)
    ocp.solver(
        "ipopt",
        {
            "print_time": False,
            "expand": True,
            "ipopt": {"print_level": 0, "sb": "yes", "tol": tol, "mu_strategy": "adaptive"},
        },
    )
    if method == "collocation":
        ocp.method(DirectCollocation(N=segments, degree=3, scheme="radau"))
    else:
        ocp.method(MultipleShooting(N=segments, M=4, intg="rk"))
    t_build = time.perf_counter()
    sol = ocp.solve()
    t_solve = time.perf_counter()
    stats = sol.stats
    return {
        "tf": float(sol.value(ocp.T)),
        "build_seconds": t_build - t0,
        "solve_seconds": t_solve - t_build,
        "iterations": int(stats.get("iter_count", -1)),
    }


def main() -> None:
    """A whole process, as a user of rockit would run it: solve earth_mars on N Radau-3 intervals, print t_f."""
    import argparse
    import json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, default=80)
    args = parser.parse_args()
    # earth_mars in canonical units (au, TU, mu = 1): a_c = 0.5 mm/s^2 at 1 au, a ~ r^-7/6, 20 deg cone
    a_c_canonical = 0.5e-3 / (1.32712440018e20 / 1.495978707e11**2)
    r = solve_with_rockit(a_c_canonical, 7.0 / 6.0, math.radians(20.0), 1.0, 1.524, args.segments, 10.0)
    tu_days = math.sqrt(1.495978707e11**3 / 1.32712440018e20) / 86400.0
    print(json.dumps({"tf_days": r["tf"] * tu_days, "iterations": r["iterations"]}))


if __name__ == "__main__":
    main()
