"""flexswing.simulator.histories: the time histories by name, from the steps or from one event's state.

history_table serves both the step histories and SwingResult.impact_row, so the head speed
it computes from the impact event's state is the result's Hv; the energies it derives
balance the torque's work (the paper's undamped model).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from flexswing.simulator.dynamics import swing_system, with_torque
from flexswing.simulator.histories import history_table


def _system(result):
    _, system = swing_system(result.robot, result.club, result.options)
    return with_torque(system, result.torque)


def test_the_head_speed_from_the_impact_state_is_the_results_hv(base_rk4):
    ev = base_rk4.events["impact"]
    one = SimpleNamespace(time_s=np.array([ev.time_s]), states=np.asarray(ev.state, float)[None, :],
                          wrist_locked=np.array([False]))
    row = history_table(one, _system(base_rk4))
    assert row["head_speed_mps"][0] == pytest.approx(base_rk4.head_speed_mps, rel=1e-12)
    assert (row["head_x_m"][0], row["head_y_m"][0]) == pytest.approx(base_rk4.head_position_m, rel=1e-12, abs=1e-15)
    assert row["theta1_rad"][0] == ev.state[0] and row["time_s"][0] == ev.time_s
    assert 17.0 < row["head_speed_mps"][0] < 19.0                      # the base case (linear model): about 18 m/s


def test_the_step_histories_have_every_name_and_balance_the_energy(base_rk4):
    h = base_rk4.histories
    n = base_rk4.options.n_modes
    assert {"time_s", "theta1_rad", "theta2_rad", "head_speed_mps", "torque_nm", "total_energy_j", "work_j",
            "wrist_locked", "tip_deflection_m"} <= set(h)
    assert {f"q{i + 1}_m" for i in range(n)} | {f"q{i + 1}dot_mps" for i in range(n)} <= set(h)
    assert all(not v.flags.writeable for v in h.values())                         # read-only
    assert all(v.shape == h["time_s"].shape for v in h.values())
    np.testing.assert_allclose(h["total_energy_j"], h["kinetic_energy_j"] + h["gravity_energy_j"]
                               + h["strain_energy_j"], rtol=1e-13, atol=1e-12)
    torque = np.array([base_rk4.torque(t) for t in h["time_s"]])
    np.testing.assert_allclose(h["torque_nm"], torque, rtol=1e-13, atol=1e-12)
    # No damping: the energy gained is the torque's work, to the integrator's accuracy (RK4 at 1 ms).
    gained = h["total_energy_j"] - h["total_energy_j"][0]
    assert np.max(np.abs(gained - h["work_j"])) < 1e-3 * np.max(np.abs(h["work_j"]))
    assert 50.0 < np.max(h["work_j"]) < 60.0                           # about 54 J by the impact
