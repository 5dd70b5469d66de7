"""The one status classifier (flexswing.simulator.status): its rules, vectorised, and the three paths agreeing."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.simulator.batch import run_batch
from flexswing.simulator.status import ENERGY_TOLERANCE, classify
from flexswing.simulator.swing import PreparedSwing

nan = math.nan


def test_one_call_decides_a_batch_in_the_documented_order():
    """Per swing: diverged; never released (no release, or one after the impact); no impact;
    impact; and inaccurate over the energy tolerance unless diverged."""
    v = classify(diverged=[True, False, False, False, False, False, True, False],
                 release_time_s=[0.13, nan, 0.40, 0.13, 0.13, 0.13, 0.40, 0.13],
                 impact_time_s=[nan, nan, 0.37, nan, 0.37, 0.37, 0.37, 0.37],
                 theta_im_time_s=[nan, nan, nan, nan, 0.38, nan, nan, 0.38],
                 energy_error=[0.5, 0.0, 0.0, 0.0, 1e-5, 1e-5, 0.0, 2 * ENERGY_TOLERANCE],
                 releases=True, end_time_s=1.5, last_time_s=[0.2] + [1.5] * 7)
    assert list(v.values()) == ["diverged", "never_released", "never_released", "no_impact", "impact",
                                "impact", "never_released", "inaccurate"]
    assert v.message(0) == "the state blew up at t = 0.2000 s"
    assert v.message(1) == "the wrist was never released before the end time 1.5 s"
    assert v.message(2) == ("the wrist was never released before impact: its release rule fired at 400.0 ms, "
                            "after the impact at 370.0 ms (Hv is the locked wrist's)")
    assert v.message(3) == "the head did not reach the Y0 axis before the end time 1.5 s"
    assert v.message(4) == "impact at t = 0.3700 s"
    assert v.message(5) == "impact at t = 0.3700 s; theta1 = theta2 was not reached (the arm leads the club)"
    assert v.message(6) == v.message(2)   # a late release overrides a divergence (its energy is then checked)
    assert v.message(7).startswith("the energy balance is off by 1 % (tolerance 0.5 %)")
    assert v.message(7).endswith("(impact at t = 0.3700 s)")
    assert np.isnan(v.energy_error[0]) and v.energy_error[6] == 0.0 and v.energy_error[7] == 2 * ENERGY_TOLERANCE
    assert np.isnan(v.kept_release_time_s[[1, 2, 6]]).all() and v.kept_release_time_s[0] == 0.13
    assert list(v.late_release) == [False, False, True, False, False, False, True, False]


def test_a_swing_without_a_release_rule_is_not_never_released():
    v = classify(diverged=[False, False], release_time_s=nan, impact_time_s=[0.41, nan], energy_error=nan,
                 releases=False, end_time_s=0.3)
    assert list(v.values()) == ["impact", "no_impact"]
    assert v.message(1) == "the head did not reach the Y0 axis before the end time 0.3 s"


def test_a_divergence_reason_replaces_the_default_message():
    v = classify(diverged=True, release_time_s=nan, impact_time_s=nan, energy_error=nan, releases=True,
                 end_time_s=1.5, divergence=("the solver failed in the swing at t = 0.1000 s (Newton)",))
    assert v.status() is fs.SwingStatus.DIVERGED and v.message() == "the solver failed in the swing at t = 0.1000 s (Newton)"


CASES = {   # (torque, end time): the status every path must give
    "impact": (fs.TrapezoidTorque(), 1.5),
    "never_released": (fs.TrapezoidTorque(tmax_nm=1.0), 0.3),   # the shaft never swings through zero
    "no_impact": (fs.TrapezoidTorque(), 0.2),                   # released, but 0.2 s is before the impact
}


@pytest.mark.parametrize("expected", list(CASES))
def test_the_scalar_batched_and_exact_paths_give_one_status(expected):
    """The same swing through simulate(), the batched loop and the exact engine: one status (and,
    where the message names no engine's own figure, one message)."""
    torque, end = CASES[expected]
    options = fs.SimulationOptions(end_time_s=end)
    scalar = fs.simulate(torque=torque, options=options)
    batched = run_batch(PreparedSwing(options=options), torque.tmax_nm, torque.tu_s, torque.te_s, engine="batched")
    assert scalar.status.value == batched["status"][0] == expected, scalar.message
    pytest.importorskip("exudyn")
    from flexswing.simulator import exact

    ex = exact.simulate_exact(torque=torque, options=options, n_elements=4, dt_s=2.0e-4)
    assert ex.status == expected, ex.message
    if expected != "impact":
        assert ex.message == scalar.message
