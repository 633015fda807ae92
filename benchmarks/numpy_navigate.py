"""The peer of ``esail-opt navigate PLAN --wind synthetic --mode active --runs N``: the same flights in numpy.

    PYTHONPATH=. python benchmarks/numpy_navigate.py PLAN [--runs 100] [--seed 0]

A whole process, as a user who writes the ensemble by hand would have it: it reads the plan and draws
the synthetic wind and the start hours with esail_opt (as the command does), sizes the sail the
same way (40 kV, 40 % over the design wind), then flies the nominal reference flight and the N
active flights with the vectorized numpy RK4 of ``benchmarks/ensemble_bench.py`` (a Python loop over
the steps). It prints the median arrival distance as JSON, for a check that it flew the same flights.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

VOLTAGE_V = 40e3
DESIGN_MARGIN = 0.4


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plan")
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    from ensemble_bench import inputs, numpy_flight

    from esail_opt.cli.navigation import wind_source
    from esail_opt.nav.io import load_plan
    from esail_opt.nav.montecarlo import REPLAN_SPARE_HOURS
    from esail_opt.nav.sizing import Sizing
    from esail_opt.physics.baseline import DESIGN_WIND

    plan = load_plan(args.plan)
    record = wind_source("synthetic", seed=args.seed)
    sail = Sizing("design-margin", DESIGN_MARGIN).sail(
        plan.sail["characteristic_acceleration_m_s2"], VOLTAGE_V, record.density_m3, record.speed_m_s, active=True
    )
    n_hours = int(math.ceil(plan.t_end_s / 3600.0 - 1e-9)) + REPLAN_SPARE_HOURS
    starts = np.random.default_rng(args.seed).integers(0, len(record) - n_hours, args.runs)
    density = np.stack([record.density_m3[h : h + n_hours] for h in starts], axis=1)
    speed = np.stack([record.speed_m_s[h : h + n_hours] for h in starts], axis=1)

    # the reference of Eq. (8): one spacecraft in the design wind at the nominal voltage, no voltage steps
    nominal = (np.full((n_hours, 1), DESIGN_WIND.density_m3), np.full((n_hours, 1), DESIGN_WIND.speed_m_s))
    _, z0, per_step, row, dens, spd = inputs(plan, sail, *nominal, np.zeros(1))
    t = per_step[4].size + 1
    no_steps = per_step[:5] + (np.zeros_like(per_step[5]),) + (np.zeros((1, t - 1)),)
    ref_states, _ = numpy_flight(plan, sail, z0, no_steps, row, dens, spd)
    reference = ref_states[:, 6, 0]

    _, z0, per_step, row, dens, spd = inputs(plan, sail, density, speed, reference)
    states, _ = numpy_flight(plan, sail, z0, per_step, row, dens, spd)
    end = np.asarray(plan.nominal_states)[:3, -1]  # the planned arrival position (m)
    miss = np.linalg.norm(states[-1, 0:3] - end[:, None], axis=0) / 1e3
    print(json.dumps({"runs": args.runs, "median_final_distance_from_the_plan_km": float(np.median(miss))}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
