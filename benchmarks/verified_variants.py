"""Random variants of the shipped planar problems: each must be verified within tolerance, or a clear SolveError.

    python benchmarks/verified_variants.py [--count 100] [--seed 0]

Each variant draws a shipped planar problem (earth_mars, earth_mars_1mm, earth_venus, earth_mars_flat),
a characteristic acceleration, a cone (or pitch) limit, a target radius, a transcription and 10-60
segments, and is solved with `solve_verified` (the default tolerance: 100 km and 0.1 m/s). Printed:
the counts (verified within tolerance / SolveError / anything else, which must be 0), the largest
replay miss among the verified ones, and the distribution of the wall time.
"""

from __future__ import annotations

import argparse
import os
import time
from collections import Counter

import numpy as np

from esail_opt.errors import SolveError
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.catalog import resolve_problem_path
from esail_opt.ocp.problem import Problem

BASES = ("earth_mars", "earth_mars_1mm", "earth_venus", "earth_mars_flat")


def variant(rng: np.random.Generator) -> tuple[str, list[str]]:
    base = BASES[rng.integers(len(BASES))]
    overrides = [
        f"sail.characteristic_acceleration_mm_s2={rng.uniform(0.3, 2.0):.3f}",
        f"sail.max_cone_angle_deg={rng.uniform(10.0, 40.0):.2f}",
        f"arrival.radius_au={rng.choice([0.723, 1.3, 1.524, 2.0]):.3f}",
        f'solver.transcription="{rng.choice(["hermite_simpson", "radau"])}"',
        f"solver.segments={rng.integers(10, 61)}",
    ]
    return base, overrides


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    outcomes, times, misses = Counter(), [], []
    for i in range(args.count):
        base, overrides = variant(rng)
        problem = Problem.from_file(resolve_problem_path(base), overrides)
        t = time.perf_counter()
        try:
            o = solve_verified(problem)
            ok = o.verified and o.replay.miss_position_km <= 100.0 and o.replay.miss_velocity_m_s <= 0.1
            outcomes["verified within tolerance" if ok else "WRONG: verified but outside tolerance"] += 1
            misses.append(o.replay.miss_position_km)
        except SolveError as exc:
            outcomes["SolveError"] += 1
            first = str(exc).split(": ", 2)[-1][:100]
            print(f"  variant {i:3d} {base} {' '.join(overrides)}: SolveError: {first}")
        except Exception as exc:  # noqa: BLE001 - counted: must not happen
            outcomes[f"OTHER {type(exc).__name__}"] += 1
            print(f"  variant {i:3d} {base} {' '.join(overrides)}: {type(exc).__name__}: {exc}")
        times.append(time.perf_counter() - t)
    t = np.array(times)
    print(f"\n{args.count} random variants (seed {args.seed}), {os.cpu_count()} cores")
    for k, v in sorted(outcomes.items()):
        print(f"  {k:40s} {v:4d}")
    if misses:
        print(f"  largest replay miss among the verified: {max(misses):.1f} km")
    print(
        f"  wall time per variant: median {np.median(t):.2f} s, 90 % {np.percentile(t, 90):.2f} s, "
        f"max {t.max():.2f} s, total {t.sum():.1f} s"
    )


if __name__ == "__main__":
    main()
