"""Batched swings against the scalar compiled loop, side by side in one run.

    python benchmarks/bench_batch.py [--swings N] [--rounds R] [--json PATH]

The base-case club (the default Club, Robot and SimulationOptions: the stiffened model,
RK4 at 1 ms, two modes, the zero-crossing release), events only, over a Tmax x Tu grid
around the paper's base case (Tmax 60-200 N m, Tu 0.08-0.2 s, Te 50 ms). In each of R
rounds, interleaved: the scalar compiled loop (``kernels.run_protocol`` on arrays
prepared once, one call per swing: the loop's own cost), the planner's path
(``PreparedSwing.head_speed_and_theta_im``: the loop plus its Python call), and
``batch.run_batch`` on one thread and on every core. CPU time of the process
(``time.process_time``) for the one-thread figures, wall time for the all-core figure;
the median of the per-round ratios is reported.

Targets (issue 11): batched on one core >= 5x the scalar compiled loop; >= 80,000 swings
per second on this 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np

import flexswing
from flexswing.core import kernels as K
from flexswing.simulator.batch import run_batch
from flexswing.simulator.protocol import IMPACT
from flexswing.simulator.swing import PreparedSwing
from flexswing.core.torque import TrapezoidTorque


def grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    side = int(round(np.sqrt(n)))
    tmax, tu = np.meshgrid(np.linspace(60.0, 200.0, side), np.linspace(0.08, 0.2, side))
    return tmax.ravel(), tu.ravel()


def scalar_loop(prepared: PreparedSwing, tmax, tu, te):
    """The scalar compiled loop alone, one call per swing (arrays allocated once)."""
    from flexswing.simulator.dynamics import with_torque

    opt, pk, proto, integ = prepared.options, prepared._packed, prepared.protocol, prepared.integrator
    dim = prepared._y0.shape[0]
    n_ev = proto.table.shape[0]
    out = (np.empty(2), np.empty((2, dim)), np.empty((2, dim)), np.empty(2, dtype=np.bool_), np.empty((1, 4, dim)),
           np.empty(1), np.empty(n_ev), np.empty((n_ev, dim)), np.zeros(n_ev, dtype=np.bool_), np.zeros(K.N_EXTREMES))
    systems = [with_torque(prepared.system, TrapezoidTorque(a, b, te)) for a, b in zip(tmax, tu)]
    breaks = [np.array(sorted(b for b in set(TrapezoidTorque(a, c, te).corner_times_s) if b < opt.end_time_s))
              for a, c in zip(tmax, tu)]
    settings, coeffs, y0 = integ.settings(), integ.coefficients(), prepared._y0
    impacts = np.empty(len(tmax))
    start = time.process_time()
    for k, (s, br) in enumerate(zip(systems, breaks)):
        K.run_protocol(settings, coeffs, integ.code, float(integ.first_step_s), y0, True, opt.end_time_s, br,
                              pk.buffer, pk.layout, pk.floats, pk.stiffened, s.torque_times_s, s.torque_values_nm,
                              proto.table, proto.params, proto.weights, opt.post_impact_s, False, *out)
        impacts[k] = out[6][proto.names.index(IMPACT)]
    return time.process_time() - start, impacts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--swings", type=int, default=40_000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    prepared = PreparedSwing()
    tmax, tu = grid(args.swings)
    n = len(tmax)
    te = 0.050
    sub = slice(0, n, max(1, n // 2000))          # the scalar loop on a spread 2,000 of them
    run_batch(prepared, tmax[:300], tu[:300], te, threads=1)   # compile / load both loops
    scalar_loop(prepared, tmax[:3], tu[:3], te)
    rows = []
    for r in range(args.rounds):
        t_scalar, impacts = scalar_loop(prepared, tmax[sub], tu[sub], te)
        per_scalar = t_scalar / len(impacts)
        t0 = time.process_time()
        for a, b in zip(tmax[sub][:500], tu[sub][:500]):
            prepared.head_speed_and_theta_im(TrapezoidTorque(float(a), float(b), te))
        per_planner = (time.process_time() - t0) / 500
        t0 = time.process_time()
        one = run_batch(prepared, tmax, tu, te, threads=1)
        per_one = (time.process_time() - t0) / n
        t0 = time.perf_counter()
        every = run_batch(prepared, tmax, tu, te)
        wall_all = time.perf_counter() - t0
        same = np.array_equal(one["impact_time_s"], every["impact_time_s"], equal_nan=True)
        agree = float(np.nanmax(np.abs(one["impact_time_s"][sub] - impacts)))
        rows.append({"scalar_us": per_scalar * 1e6, "planner_path_us": per_planner * 1e6,
                     "batched_one_core_us": per_one * 1e6, "ratio_one_core": per_scalar / per_one,
                     "swings_per_s_all_cores": n / wall_all, "threads_bit_identical": same,
                     "impact_time_vs_scalar_s": agree})
        print(f"round {r + 1}: scalar loop {per_scalar * 1e6:.1f} us, planner path {per_planner * 1e6:.1f} us, "
              f"batched one core {per_one * 1e6:.2f} us ({per_scalar / per_one:.1f}x), "
              f"all cores {n / wall_all:,.0f} swings/s; max |impact time - scalar| {agree:.1e} s")
    ratio = statistics.median(r["ratio_one_core"] for r in rows)
    rate = statistics.median(r["swings_per_s_all_cores"] for r in rows)
    print(f"median ratio, one core: {ratio:.1f}x (target 5x: {'PASS' if ratio >= 5 else 'MISS'})")
    print(f"median rate, {os.cpu_count()} cores: {rate:,.0f} swings/s (target 80,000: "
          f"{'PASS' if rate >= 80_000 else 'MISS'})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"flexswing": flexswing.__version__, "machine": platform.processor() or platform.machine(),
                       "cpus": os.cpu_count(), "swings": n, "rounds": rows, "median_ratio_one_core": ratio,
                       "median_swings_per_s": rate}, f, indent=1)


if __name__ == "__main__":
    main()
