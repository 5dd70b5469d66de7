"""The efficiency index (SwingResult.efficiency): the head's kinetic energy at impact over the shoulder's work
up to impact, checked against the swing's energy balance and an independent quadrature of the shoulder's power."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.core.impact import efficiency_index

TWO_STEP = fs.TorqueProfile.two_step(120.0, 80.0, 0.06, 0.12)


def energy_change_j(r: fs.SwingResult) -> float:
    """Kinetic + gravity + strain energy at impact less at the start (the impact row, the first step)."""
    row, h = r.impact_row(), r.histories
    return sum(row[k] - h[k][0] for k in ("kinetic_energy_j", "gravity_energy_j", "strain_energy_j"))


def power_quadrature_j(r: fs.SwingResult) -> float:
    """The shoulder's work as the trapezoid rule of Q1 omega1 over the steps up to impact (the work state unused)."""
    h, row = r.histories, r.impact_row()
    before = h["time_s"] < r.impact_time_s
    t = np.append(h["time_s"][before], r.impact_time_s)
    power = np.append(h["torque_nm"][before] * h["omega1_rad_s"][before], row["torque_nm"] * row["omega1_rad_s"])
    return float(np.trapezoid(power, t))


@pytest.mark.parametrize("torque", [fs.TrapezoidTorque(), TWO_STEP], ids=["trapezoid", "two-step"])
def test_efficiency_is_the_head_energy_over_the_work_the_energy_balance_confirms(torque):
    coarse, fine = (fs.simulate(torque=torque, options=fs.SimulationOptions(dt_s=dt)) for dt in (1.0e-3, 5.0e-4))
    for r in (coarse, fine):
        work = r.shoulder_work_at_impact_j
        assert work == pytest.approx(r.impact_row()["work_j"], rel=1e-12)   # the work state at the impact event
        # the head a point mass of the club's head mass, at Hv
        assert r.efficiency == pytest.approx(0.5 * r.club.head_mass_kg * r.head_speed_mps**2 / work, rel=1e-12)
        # The trapezoid rule of Q1 omega1 over 1 ms steps: O(dt^2), about 2e-5 of the work here.
        assert power_quadrature_j(r) == pytest.approx(work, rel=1e-4)
    # shoulder work = kinetic + gravity + strain energy change, to the integrator's accuracy: RK4's error
    # (1.5e-4 of the work at 1 ms for the trapezoid) falls by 2^4 or more when the step halves.
    errors = [abs(energy_change_j(r) - r.shoulder_work_at_impact_j) / r.shoulder_work_at_impact_j for r in (coarse, fine)]
    assert errors[0] < 3e-4 and errors[1] < errors[0] / 16.0
    assert summary_efficiency(coarse) == coarse.efficiency


def summary_efficiency(r: fs.SwingResult) -> float:
    return r.summary()["efficiency"]


def test_no_impact_no_efficiency_and_the_formula_refuses_no_work():
    never = fs.simulate(release=fs.NeverRelease(), options=fs.SimulationOptions(end_time_s=0.3))
    assert math.isnan(never.efficiency) and never.summary()["efficiency"] is None
    assert math.isnan(efficiency_index(40.0, 0.2, 0.0)) and math.isnan(efficiency_index(math.nan, 0.2, 10.0))
    assert efficiency_index(np.array([40.0, 20.0]), 0.2, 160.0).tolist() == [1.0, 0.25]
