"""Do the two transcriptions agree on the minimum? Random planar problems solved by both, at each search level.

    python benchmarks/optimality.py [--count 40] [--seed 23] [--search quick thorough single]

The seeded generator draws a characteristic acceleration in 0.2-3 mm/s^2, a cone (or pitch) limit in
5-60 deg, a circular target at 0.4-3 au, the cone model or the flat sail, and 20-60 segments, on the
earth_mars problem (planar, 1 au circular departure). Each problem is solved verified
(:func:`esail_opt.nav.verify.solve_verified`) with Hermite-Simpson and with Radau at each search
level. Printed, per level: how many problems both transcriptions verify, on how many their t_f agree
within 0.5 %, the largest disagreement, the problems one transcription fails, and the wall time;
then the cases that disagree. ``--out FILE`` writes every row as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from esail_opt.errors import EsailError
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.catalog import resolve_problem_path
from esail_opt.ocp.problem import Problem

AGREE = 0.005  # relative agreement of the two transcriptions' verified t_f


def random_problem(rng: np.random.Generator) -> list[str]:
    """The overrides of one random planar problem on earth_mars (the issue's generator)."""
    law = rng.choice(["cone", "flat"])
    return [
        f"sail.characteristic_acceleration_mm_s2={rng.uniform(0.2, 3.0):.3f}",
        f"sail.max_cone_angle_deg={rng.uniform(5.0, 60.0):.2f}",
        f"arrival.radius_au={rng.uniform(0.4, 3.0):.3f}",
        f'sail.law="{law}"',
        f"sail.radial_exponent={1.0 if law == 'flat' else 7 / 6!r}",
        f"solver.segments={rng.integers(20, 61)}",
    ]


def solve_one(overrides: list[str], transcription: str, search: str) -> dict:
    problem = Problem.from_file(
        resolve_problem_path("earth_mars"),
        overrides + [f'solver.transcription="{transcription}"', f'solver.search="{search}"'],
    )
    t = time.perf_counter()
    try:
        o = solve_verified(problem)
        return {"tf_days": o.solution.tf_days, "seconds": time.perf_counter() - t, "starts": len(o.starts or [])}
    except EsailError as exc:
        return {"error": str(exc).split(": ", 1)[-1][:160], "seconds": time.perf_counter() - t}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=40)
    parser.add_argument("--seed", type=int, default=23)
    parser.add_argument("--search", nargs="+", default=["quick"], choices=("single", "quick", "thorough"))
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    problems = [random_problem(rng) for _ in range(args.count)]
    rows = []
    print(f"{args.count} random planar problems (seed {args.seed}), {os.cpu_count()} cores")
    for level in args.search:
        t_level = time.perf_counter()
        agree, both, fail_one, worst, disagreements = 0, 0, 0, 0.0, []
        for i, overrides in enumerate(problems):
            hs, rd = solve_one(overrides, "hermite_simpson", level), solve_one(overrides, "radau", level)
            rows.append({"search": level, "index": i, "overrides": overrides, "hermite_simpson": hs, "radau": rd})
            if "tf_days" in hs and "tf_days" in rd:
                both += 1
                gap = abs(hs["tf_days"] - rd["tf_days"]) / min(hs["tf_days"], rd["tf_days"])
                worst = max(worst, gap)
                if gap <= AGREE:
                    agree += 1
                else:
                    disagreements.append((i, gap, hs["tf_days"], rd["tf_days"]))
            elif ("tf_days" in hs) != ("tf_days" in rd):
                fail_one += 1
                disagreements.append((i, None, hs.get("tf_days", hs.get("error")), rd.get("tf_days", rd.get("error"))))
        seconds = time.perf_counter() - t_level
        print(
            f"\nsearch {level}: both verified {both}/{args.count}, agree within {AGREE:.1%}: {agree}/{args.count}, "
            f"one transcription fails: {fail_one}, largest gap {worst:.2%}, wall {seconds:.1f} s "
            f"({seconds / (2 * args.count):.2f} s a solve)"
        )
        for i, gap, a, b in disagreements:
            what = f"{gap:.2%}" if gap is not None else "one fails"
            print(f"  problem {i:2d} ({what}): hermite_simpson {a}, radau {b}; {' '.join(problems[i])}")
    if args.out:
        args.out.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
