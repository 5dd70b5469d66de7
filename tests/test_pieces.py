"""flexswing.study.pieces: the computations several figures share, and the swing facts they record."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.planning.planner import POSTURE_ANGLE_RAD
from flexswing.study import pieces
from flexswing.study.grid import Grid


def test_up_to_impact_ends_on_the_impact_instant_with_the_swings_speed(base_rk4):
    h = pieces.up_to_impact(base_rk4)
    assert h["time_s"][-1] == base_rk4.impact_time_s
    assert h["head_speed_mps"][-1] == pytest.approx(base_rk4.head_speed_mps, rel=1e-12)
    assert h["time_s"][-2] < base_rk4.impact_time_s and np.all(np.diff(h["time_s"]) > 0.0)


def test_swing_facts_and_energy_of_the_base_case(base_rk4):
    r = base_rk4
    facts = pieces.swing_facts(r)
    th1, th2 = pieces.impact_angles(r)
    assert facts["head_speed_mps"] == r.head_speed_mps and facts["status"] == "impact"
    assert (facts["theta1_impact_rad"], facts["theta2_impact_rad"]) == (th1, th2) == tuple(r.events["impact"].state[:2])
    assert facts["arm_leads_at_impact"] == (th1 > th2)
    e = pieces.energy(r)
    # the head's own kinetic energy at impact is a part of the club's and arm's
    assert 0.0 < e["head_translational_energy_at_impact_j"] < e["kinetic_energy_at_impact_j"]
    assert e["head_translational_energy_at_impact_j"] == pytest.approx(0.5 * 0.2 * r.head_speed_mps ** 2, rel=1e-12)
    assert e["shoulder_work_by_tu_j"] <= e["shoulder_work_total_j"] + 1e-9     # no work after the torque ends
    assert e["max_strain_energy_j"] >= e["max_strain_energy_locked_j"] > 0.0
    assert e["head_energy_at_35_mps_j"] == pytest.approx(122.5, rel=1e-12)


def test_without_an_impact_the_facts_say_nan_and_the_record_is_whole():
    r = fs.simulate(torque=fs.TrapezoidTorque(5.0, 0.1), release=fs.NeverRelease(),
                    options=fs.SimulationOptions(shaft_model="linear", end_time_s=0.2))
    assert r.status.value != "impact"
    assert all(math.isnan(v) for v in pieces.impact_angles(r))
    assert pieces.swing_facts(r)["arm_leads_at_impact"] is None
    assert pieces.up_to_impact(r)["time_s"].size == r.histories["time_s"].size


def test_the_posture_case_meets_the_posture_condition():
    """cases(): the paper's base case and, at the same Tmax, the smallest rising-branch Tu meeting theta_im = 3 pi/2."""
    grid = Grid.quick_grid()
    (base, club, torque), (posture, club2, torque2) = pieces.cases(grid)
    assert (base, posture) == ("base", "posture") and club == club2 == fs.Club()
    assert (torque.tmax_nm, torque.tu_s) == (100.0, 0.116) and torque2.tmax_nm == 100.0
    r = fs.simulate(club2, torque2, options=grid.options())
    assert r.theta_im_rad == pytest.approx(POSTURE_ANGLE_RAD, abs=1e-6)
    assert pieces.line_dict(None) is None


def test_validity_facts_say_where_a_swing_stands_against_its_model(base_rk4):
    """The stiffened base case bends its tip by some 24 % of the shaft, beyond the 15 % that model was validated to:
    a claim on the stiffened model may not rest on it; on the paper's linear model every swing is scored."""
    from flexswing.study.base import BEYOND_MODEL
    lin = pieces.validity_facts(base_rk4)
    assert lin["scored"] is True and lin["shaft_model"] == "linear" and lin["validity"] == BEYOND_MODEL
    assert lin["max_tip_deflection_fraction"] == base_rk4.max_tip_deflection_m / base_rk4.club.shaft_length_m
    r = fs.simulate(options=fs.SimulationOptions(shaft_model="stiffened"))
    st = pieces.swing_facts(r)
    assert (st["validity"], st["scored"], st["shaft_model"]) == (BEYOND_MODEL, False, "stiffened")
    assert st["max_tip_deflection_fraction"] == pytest.approx(0.24, abs=0.01)   # as the report quotes it, to 1 %
