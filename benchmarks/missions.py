"""The mission library: each shipped mission solved and verified, beside the published figure where one exists.

    PYTHONPATH=. python benchmarks/missions.py [--only NAME,...] [--masses 550,300,800]

Rows: the Uranus flybys of a 0.5 N E-sail at 550 (and 300, 800) kg total mass (a_c = 0.5 N / m,
thrust ~1/r), with and without the jettison near Saturn's distance, and the Neptune flybys with it; the earth_mars sail
sized for its own 587.2432 days and for 500 days; escape at 10 km/s; 100 au with a dive toward the Sun
to a minimum distance; rendezvous with Apophis and the other NEA/comet by name. Each row is ``esail-opt solve`` of a shipped problem with ``--set`` overrides
(printed), so it can be re-run alone. The published figures: Merikallio et al. (2013) and Janhunen et
al. (2014) for the flybys (travel time in years and the entry speed, which adds the planet's escape
speed to v_inf: entry = sqrt(v_inf^2 + v_esc^2)); Mengali et al. (2008) for earth_mars.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
THRUST_N = 0.5  # the E-sail of the flyby studies, at 1 au
YEAR_D = 365.25
ESCAPE_SPEED_KM_S = {"uranus": 21.3, "neptune": 23.5}  # at the 1-bar level (NASA planetary fact sheets)
PUBLISHED_FLYBY = {  # (planet, total mass kg): (travel time yr, entry speed km/s), Merikallio et al. 2013
    ("uranus", 300): (3.1, 36.0),
    ("uranus", 550): (5.3, 25.0),
    ("uranus", 800): (9.6, 20.0),
    ("neptune", 300): (4.6, 38.0),
    ("neptune", 550): (8.0, 28.0),
    ("neptune", 800): (14.9, 23.0),
}


def rows(masses: tuple[int, ...]) -> list[tuple[str, str, list[str], str]]:
    """(label, problem, overrides, published) of every row, the flybys at the given total masses (kg)."""
    out = []
    for planet in ("uranus", "neptune"):
        for mass in masses:
            a_c = THRUST_N / mass * 1e3
            years, entry = PUBLISHED_FLYBY[(planet, mass)]
            sets = [f"sail.characteristic_acceleration_mm_s2={a_c!r}"]
            if planet == "uranus":  # Neptune thrusting to the end: see neptune_flyby_jettison's note
                out.append((f"{planet} flyby {mass} kg", f"{planet}_flyby", sets, f"{years} yr, entry {entry:g} km/s"))
            out.append(
                (
                    f"{planet} flyby {mass} kg, jettison 9.5 au",
                    f"{planet}_flyby_jettison",
                    sets,
                    f"{years} yr, entry {entry:g} km/s",
                )
            )
    out.append(
        (
            "earth_mars sized for 587.2432 d",
            "earth_mars_sizing",
            ["objective.tf_days=587.2432", "sail.characteristic_acceleration_mm_s2=1.0"],
            "a_c 0.5 mm/s^2 (Mengali et al. 2008: 587 d)",
        )
    )
    out.append(("earth_mars sized for 500 d", "earth_mars_sizing", [], "none found"))
    out.append(("Apophis rendezvous", "apophis_rendezvous", [], "none checked"))
    out.append(("67P rendezvous", "comet_67p_rendezvous", [], "none checked"))
    out.append(("escape at 10 km/s", "escape_10kms", [], "none checked"))
    out.append(
        (
            "100 au with a solar dive",
            "outbound_100au",
            [],
            "about 15 yr for a 'medium-performance' sail, jettisoned at escape (Quarta & Mengali 2010)",
        )
    )
    return out


def figures(summary: dict, label: str) -> str:
    parts = [f"t_f {summary['tf_days']:.1f} d ({summary['tf_days'] / YEAR_D:.2f} yr)"]
    if "arrival_v_inf_km_s" in summary:
        v = summary["arrival_v_inf_km_s"]
        planet = label.split()[0]
        parts.append(f"v_inf {v:.2f} km/s")
        if planet in ESCAPE_SPEED_KM_S:
            parts.append(f"entry {math.hypot(v, ESCAPE_SPEED_KM_S[planet]):.1f} km/s")
    if "characteristic_acceleration_mm_s2" in summary:
        parts.append(f"a_c {summary['characteristic_acceleration_mm_s2']:.4f} mm/s^2")
    if "sail_cutoff_date" in summary:
        parts.append(f"cut-off {summary['sail_cutoff_date']} at {summary['sail_cutoff_sun_distance_au']:.2f} au")
    if "arrival_speed_km_s" in summary:
        parts.append(f"arrival speed {summary['arrival_speed_km_s']:.2f} km/s")
    if "asymptotic_speed_km_s" in summary:
        parts.append(
            f"v_inf(Sun) {summary['asymptotic_speed_km_s']:.3f} km/s at {summary['arrival_sun_distance_au']:.1f} au"
        )
    return ", ".join(parts)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="comma-separated labels' first words or problem names")
    ap.add_argument("--masses", default="550,300,800", help="total masses of the flybys, kg (default 550,300,800)")
    args = ap.parse_args()
    wanted = set(args.only.split(",")) if args.only else None
    print(f"# Mission library ({os.cpu_count()} cores)\n")
    print("| mission | problem and overrides | ours (verified) | published | wall s |\n|---|---|---|---|---|")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for label, name, sets, published in rows(tuple(int(m) for m in args.masses.split(","))):
        if wanted and name not in wanted and label.split()[0] not in wanted:
            continue
        cmd = [sys.executable, "-m", "esail_opt.cli", "solve", name, "--json"] + [a for s in sets for a in ("--set", s)]
        t0 = time.perf_counter()
        run = subprocess.run(cmd, capture_output=True, text=True, env=env)
        wall = time.perf_counter() - t0
        if run.returncode != 0:
            ours = "FAILED: " + (run.stderr.strip().splitlines() or ["?"])[-1][:160]
        else:
            s = json.loads(run.stdout)
            ours = figures(s, label) + ("" if s.get("verified") else " (UNVERIFIED)")
        shown = " ".join(f"--set {s}" for s in sets)
        print(f"| {label} | `{name}` {shown} | {ours} | {published} | {wall:.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
