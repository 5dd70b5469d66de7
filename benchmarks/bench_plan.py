"""Time to plan one head speed, cold (calibration included) and warm, for both planner methods.

    python benchmarks/bench_plan.py [--json PATH]

Cold: the club's calibration cache is cleared before the plan (numba is already warm, so
this is the planner's own cost). Warm: the calibration is cached; the median over the
speeds 33..42 m/s. Target: a warm exact plan <= 50 ms.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import flexswing as fs
from flexswing.planning.planner import calibrate, plan

WARM_EXACT_TARGET_MS = 50.0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)

    club = fs.Club(shaft_ei_nm2=100.0)
    fs.simulate(club=club)  # compile (or load from the disk cache) outside the timings
    speeds = [float(v) for v in range(33, 43)]
    figures = {}
    for method in ("paper", "exact"):
        calibrate.cache_clear()
        t0 = time.perf_counter()
        cold = plan(club, 38.0, method=method)
        cold_ms = (time.perf_counter() - t0) * 1e3
        warm, sims = [], []
        for v in speeds:
            t0 = time.perf_counter()
            p = plan(club, v, method=method)
            warm.append((time.perf_counter() - t0) * 1e3)
            sims.append(p.simulations)
        figures[method] = {
            "cold_ms": cold_ms,
            "calibration_simulations": cold.calibration_simulations,
            "warm_median_ms": statistics.median(warm),
            "warm_max_ms": max(warm),
            "simulations_per_plan_max": max(sims),
            "simulations_per_plan_median": statistics.median(sims),
        }
    ratio = figures["exact"]["cold_ms"] / figures["exact"]["warm_median_ms"]
    print(f"{'method':8s} {'cold [ms]':>10s} {'warm median [ms]':>17s} {'warm max [ms]':>14s} {'swings/plan':>12s}")
    for method, f in figures.items():
        print(f"{method:8s} {f['cold_ms']:10.1f} {f['warm_median_ms']:17.2f} {f['warm_max_ms']:14.2f} "
              f"{f['simulations_per_plan_max']:12d}")
    print(f"calibration: {figures['exact']['calibration_simulations']} swings; "
          f"cold / warm exact = {ratio:.0f}x (same run)")
    ok = figures["exact"]["warm_median_ms"] <= WARM_EXACT_TARGET_MS
    print(f"{'PASS' if ok else 'MISS'}: warm exact plan {figures['exact']['warm_median_ms']:.2f} ms "
          f"(target <= {WARM_EXACT_TARGET_MS:g} ms)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(figures, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
