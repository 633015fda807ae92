"""How a large ensemble scales with Dask workers: 10,000 spacecraft on a local cluster of 1 and 2 workers.

    PYTHONPATH=. python benchmarks/dask_scaling.py [--runs 10000] [--workers 1,2] [--mode active]

The earth_mars plan flown by ``--runs`` spacecraft from random launch hours of the embedded OMNI2
record, ``run_ensemble(..., scheduler="dask-local", workers=w)``: a real local cluster of w worker
processes, one thread each, the chunks (500 spacecraft each) scattered to them. Wall time of the
whole ensemble (cluster start included), the speed-up against one worker and its efficiency. The
results must not depend on the workers (checked: the same Table 2 classes).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10000)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--mode", default="active")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from esail_opt.nav.io import load_plan, save_plan
    from esail_opt.nav.montecarlo import run_ensemble
    from esail_opt.nav.verify import solve_verified
    from esail_opt.ocp.problem import Problem
    from esail_opt.wind.omni import embedded_omni

    verified = solve_verified(Problem.from_file(ROOT / "problems" / "earth_mars.toml"))
    plan = load_plan(save_plan(verified.plan, Path(tempfile.mkdtemp()) / "plan.json"))
    record = embedded_omni(gaps="stack")
    run_ensemble(plan, record, 4, args.mode, 0)  # the compiled flight into the disk cache, outside the timings
    print(f"machine: {os.cpu_count()} cores; {args.runs} spacecraft, mode {args.mode}, Dask local cluster")
    print("| workers | wall s | speed-up | efficiency | classes A-F |")
    print("|---|---|---|---|---|")
    base, classes = None, None
    for w in [int(x) for x in args.workers.split(",")]:
        t = time.perf_counter()
        res = run_ensemble(plan, record, args.runs, args.mode, 1, scheduler="dask-local", workers=w)
        wall = time.perf_counter() - t
        base = base or wall * w if w == 1 else base
        c = res.classes
        classes = classes or c
        speedup = (base / wall) if base else float("nan")
        print(f"| {w} | {wall:.1f} | {speedup:.2f} | {speedup / w:.0%} | {' '.join(str(c[k]) for k in 'ABCDEF')} |")
        assert c == classes, "the classes changed with the workers"
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
