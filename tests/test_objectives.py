"""What a plan with parameters to spare optimises (flexswing.planning.objectives)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from flexswing.core.torque import TorqueProfile, TrapezoidTorque
from flexswing.planning.objectives import OBJECTIVES, objective_value, peak_torque_nm


def test_the_peak_torque_is_the_largest_knot_of_either_sign():
    assert peak_torque_nm(TrapezoidTorque(tmax_nm=89.0, tu_s=0.33, te_s=0.05)) == pytest.approx(89.0, abs=1e-12)
    assert peak_torque_nm(TorqueProfile.two_step(60.0, 220.0, 0.13, 0.165, 0.001)) == pytest.approx(220.0, abs=1e-12)
    assert peak_torque_nm(TorqueProfile([0.0, 0.1, 0.2], [0.0, -150.0, 0.0])) == pytest.approx(150.0, abs=1e-12)


def test_each_objective_reads_its_figure_of_the_plan():
    assert OBJECTIVES == ("efficiency", "min-peak-torque")
    plan = SimpleNamespace(swing=SimpleNamespace(efficiency=0.93), torque=TrapezoidTorque(tmax_nm=70.0))
    assert objective_value("efficiency", plan) == 0.93
    assert objective_value("min-peak-torque", plan) == pytest.approx(70.0, abs=1e-12)
