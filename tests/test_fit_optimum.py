"""Issue 24: the fit's optimum agrees with a direct optimisation (scipy) on the same model to within the grid's step.

The grid's optimum (:func:`flexswing.sweeps.fit_summary` over a small head_g x EI grid of driver-R
at the average golfer's capacity) against the continuous one that benchmarks/bench_fit.py's
``direct_optimum`` finds in the same bounds (differential evolution, then a bounded Nelder-Mead):
the full-size figures are that benchmark's ``--check-optimum``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parent.parent / "benchmarks" / "bench_fit.py"
AXES = {"head_g": "185:215:5", "ei": "40:100:10"}
SWINGER = "average"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_fit", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow   # 49 plans and some 150 more for the optimiser (~20 s)
def test_direct_optimum_within_one_grid_step():
    import flexswing.sweeps as sweeps
    from flexswing.clubs.swingerfiles import read_swinger_preset

    bench = _bench()
    table = sweeps.run_sweep(bench.fit_work(AXES, [SWINGER]), None, progress="none")
    (summary,) = sweeps.fit_summary(table, tuple(AXES), [SWINGER])
    grid_best = summary["optimum"]
    assert grid_best is not None and set(table["status"]) == {"ok"}
    swinger = read_swinger_preset(SWINGER)
    # the optimiser's model is the fit's: the same club and plan at the grid's optimum give its ball speed, bit for bit
    assert bench.ball_speed_at(swinger, {k: grid_best[k] for k in AXES}) == grid_best["ball_speed_mps"]

    bounds = {"head_g": (185.0, 215.0), "ei": (40.0, 100.0)}
    direct = bench.direct_optimum(swinger, bounds)
    steps = bench.grid_steps(AXES)
    assert steps == {"head_g": 5.0, "ei": 10.0}
    check = bench.compare_optima(grid_best, direct, steps)
    # within one step on each axis (on an edge, the soft end of EI here, within a step of that edge)
    assert check["within_one_step"], (grid_best, direct, check)
    # a continuous optimum is at least the best grid point's speed (that point is in the bounds: the optimiser
    # found the peak), and at most a little above it (the surface is flat near its peak: a step off it costs mm/s)
    assert check["gain_small"], (grid_best, direct, check)
    assert all(lo <= direct[k] <= hi for k, (lo, hi) in bounds.items())
    assert np.isfinite(direct["ball_speed_mps"])
