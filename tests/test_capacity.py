"""A club swung at a swinger's capacity (flexswing.planning.capacity): the posture condition met at the peak torque."""

import json
import math

import pytest

from flexswing import Club, plan
from flexswing.core.specs import ShaftModel, SimulationOptions, SpecError
from flexswing.core.swingers import Swinger
from flexswing.planning.capacity import capacity_scan, plan_at_capacity
from flexswing.planning.planner import POSTURE_ANGLE_RAD
from flexswing.simulator.swing import PreparedSwing
from flexswing.core.specs import DEFAULT_RELEASE

CLUB = Club(shaft_ei_nm2=100.0)


@pytest.fixture(scope="module")
def at_100():
    return plan_at_capacity(CLUB, Swinger(peak_torque_nm=100.0))


def test_the_posture_condition_is_met_at_the_peak_torque(at_100):
    p = at_100
    assert p.status == "ok"
    assert p.torque.tmax_nm == 100.0 and p.torque.te_s == Swinger().te_s
    assert abs(p.theta_im_rad - POSTURE_ANGLE_RAD) < 1e-6      # roots_in_tu keeps a root only within 1e-6 rad
    low, high = Swinger().capacity_family().tu_bounds_s
    assert low <= p.tu_s <= high
    # the plan's swing is the torque's own swing, bit for bit
    again = PreparedSwing(CLUB, Swinger().robot, DEFAULT_RELEASE, SimulationOptions()).simulate(p.torque)
    assert again.head_speed_mps == p.head_speed_mps
    assert p.simulations > len(capacity_scan(Swinger()))        # the scan, then the root's refinement


def test_the_trapezoid_planner_at_that_speed_finds_the_same_torque(at_100):
    """An independent path (the calibration's posture curve, then Newton on Hv and theta_im): planned for the
    capacity's head speed, it lands on the peak torque and the same Tu, within what its tolerances allow
    (|e_hv| <= 0.05 % moves Tmax by at most dTmax/dHv * 0.05 % Hv, about 0.2 N m here)."""
    p = plan(CLUB, at_100.head_speed_mps)
    assert abs(p.tmax_nm - 100.0) < 0.3
    assert abs(p.tu_s - at_100.tu_s) < 1.0e-3


def test_more_peak_torque_swings_faster_along_the_posture_curve(at_100):
    """Why the plan at the peak is the swinger's fastest: along the posture curve Hv rises with Tmax (Fig. 7)."""
    lower = plan_at_capacity(CLUB, Swinger(peak_torque_nm=90.0))
    higher = plan_at_capacity(CLUB, Swinger(peak_torque_nm=110.0))
    assert lower.head_speed_mps < at_100.head_speed_mps < higher.head_speed_mps


def test_a_two_step_swinger_puts_the_peak_on_the_larger_step():
    s = Swinger(peak_torque_nm=120.0, family="two-step", t2_per_t1=1.5, switch_fraction=0.6)
    p = plan_at_capacity(CLUB, s)
    assert p.status == "ok"
    values = p.torque.values_nm
    assert max(values) == 120.0 and values[1] == pytest.approx(80.0, rel=1e-12)
    assert p.torque.times_s[2] == pytest.approx(0.6 * p.tu_s, rel=1e-12)   # the switch at 0.6 tu
    assert abs(p.theta_im_rad - POSTURE_ANGLE_RAD) < 1e-6


def test_a_swinger_too_weak_for_the_posture_is_a_status_not_an_error():
    p = plan_at_capacity(CLUB, Swinger(peak_torque_nm=2.0))
    assert p.status == "posture_not_met" and p.torque is None and p.swing is None
    assert "no duration" in p.message and "2 N m" in p.message
    assert math.isnan(p.head_speed_mps) and math.isnan(p.ball_speed_mps) and math.isnan(p.tu_s)
    json.dumps(p.summary(), allow_nan=False)   # NaNs as null: JSON-ready


def test_the_summary_names_the_swinger_and_the_ball_speed(at_100):
    s = at_100.summary()
    assert s["swinger"] == "custom" and s["peak_torque_nm"] == 100.0 and s["family"] == "trapezoid"
    assert s["ball_speed_mps"] == pytest.approx(at_100.head_speed_mps * 1.83 * 0.2 / (0.2 + 0.04593), rel=1e-12)
    assert 0.0 < s["efficiency"] < 1.5


def test_bad_input_is_refused():
    with pytest.raises(SpecError, match="shaft_model"):
        plan_at_capacity(CLUB, Swinger(), options=SimulationOptions(shaft_model=ShaftModel.EXACT))
    with pytest.raises(SpecError, match="scan_points"):
        plan_at_capacity(CLUB, Swinger(), scan_points=2)
    with pytest.raises(SpecError, match="swinger"):
        plan_at_capacity(CLUB, "fast")
