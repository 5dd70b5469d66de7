"""flexswing.planning.optimise: the two-step torque planned for a speed, its shape chosen by an objective."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.core.torque import TwoStepFamily, TwoStepShape
from flexswing.planning import planner
from flexswing.planning.optimise import peak_torque_nm, plan_optimised, trapezoid_as_two_step
from flexswing.planning.planner import POSTURE_ANGLE_RAD, PlanningError

SPEED = 40.0


@pytest.fixture(scope="module")
def efficient():
    return plan_optimised(head_speed_mps=SPEED)


def meets_the_command(p) -> None:
    """Within the exact planner's tolerances: |e_hv| <= 0.05 %, |theta_im - 3 pi/2| <= 1e-4 rad."""
    assert p.status == "ok"
    assert abs(p.head_speed_mps / SPEED - 1.0) <= planner.EXACT_SPEED_TOLERANCE
    assert abs(p.theta_im_rad - POSTURE_ANGLE_RAD) <= planner.EXACT_THETA_TOLERANCE_RAD


def test_the_efficient_two_step_plan_meets_its_command_and_simulate_swings_it(efficient):
    p = efficient
    meets_the_command(p)
    swing = fs.simulate(torque=p.torque, options=p.swing.options)
    assert swing.head_speed_mps == pytest.approx(p.head_speed_mps, rel=1e-9)
    assert swing.efficiency == pytest.approx(p.swing.efficiency, rel=1e-9)
    s = p.summary()
    names = ("t1_nm", "t2_nm", "switch_s", "tu_s", "ramp_s")
    assert tuple(s["family"]["parameters"]) == names and all(s[k] == s["family"]["parameters"][k] for k in names)
    assert TwoStepFamily().build(*(s[k] for k in names)) == p.torque
    assert s["objective"] == "efficiency" and s["objective_value"] == s["efficiency"] == p.swing.efficiency
    o = s["optimisation"]
    # The search starts at t1 = t2, one of its points: the optimum cannot be worse.
    assert o["start"]["t1_nm"] == o["start"]["t2_nm"] and o["start"]["t2_per_t1"] == 1.0
    assert p.swing.efficiency >= o["start"]["efficiency"]
    assert o["converged"] and 1 < o["evaluations"] <= 100 and s["simulations"] > o["evaluations"]
    assert s["t2_nm"] / s["t1_nm"] == pytest.approx(o["t2_per_t1"], rel=1e-12)
    assert s["switch_s"] / s["tu_s"] == pytest.approx(o["switch_fraction"], rel=1e-12)


def test_min_peak_torque_is_no_higher_than_its_start():
    p = plan_optimised(head_speed_mps=SPEED, objective="min-peak-torque")
    meets_the_command(p)
    o = p.optimisation
    assert peak_torque_nm(p.torque) == o["value"] <= o["start"]["value"]
    assert p.summary()["objective"] == "min-peak-torque" and math.isfinite(p.summary()["efficiency"])


def test_t1_equal_t2_is_the_trapezoid_and_plans_the_same_torque():
    """A trapezoid (Tmax, Tu, Te) is the two-step t1 = t2 = Tmax, ramps (Tu - Te)/2, tu = (Tu + Te)/2; planned
    from afar with t2/t1 = 1 and those ramps, the two-step meets the trapezoid plan's torque within what the
    planner's tolerances allow (both residuals within 0.4 of them, mapped through the Jacobian's inverse)."""
    te = 0.2   # a long plateau: ramps of some 20 ms, within the two-step's 0.1 s
    trapezoid = fs.plan(head_speed_mps=SPEED, te_s=te)
    t1, t2, switch, tu, ramp = trapezoid_as_two_step(trapezoid.torque)
    family = TwoStepFamily(ramp_bounds_s=(ramp, ramp))
    same = family.build(t1, t2, switch, tu, ramp)
    times = np.linspace(0.0, 0.4, 4001)
    assert max(abs(same(t) - trapezoid.torque(t)) for t in times) <= 1e-9 * t1
    shape = TwoStepShape(family, 1.0, 0.5)
    two_step = fs.plan(head_speed_mps=SPEED, family=shape, start=(100.0, 0.2))
    meets_the_command(two_step)

    def residual(x):
        r = fs.simulate(torque=shape.build(*x))
        return np.array([r.head_speed_mps / SPEED - 1.0, r.theta_im_rad - POSTURE_ANGLE_RAD])

    x0, steps = np.array([t1, tu]), np.array([0.05, 2e-5])
    jac = np.column_stack([(residual(x0 + d) - residual(x0 - d)) / (2 * d[k])
                           for k, d in enumerate(np.diag(steps))])
    slack = 0.8 * np.array([planner.EXACT_SPEED_TOLERANCE, planner.EXACT_THETA_TOLERANCE_RAD]) + 1e-6
    allowed = np.abs(np.linalg.inv(jac)) @ slack
    found = np.array(shape.values_of(two_step.torque))
    assert np.all(np.abs(found - x0) <= allowed), (found - x0, allowed)
    # plan_optimised with the shape fixed at t1 = t2 plans it too
    fixed = plan_optimised(head_speed_mps=SPEED, family=family, t2_per_t1_bounds=(1.0, 1.0),
                           switch_fraction_bounds=(0.5, 0.5), te_s=te)
    meets_the_command(fixed)
    v = fixed.parameters
    assert v["t1_nm"] == v["t2_nm"]
    assert np.all(np.abs(np.array([v["t1_nm"], v["tu_s"]]) - x0) <= allowed)


def test_out_of_reach_names_the_range_and_bad_input_is_refused():
    with pytest.raises(PlanningError, match=r"reaches Hv \d+\.\d\d-\d+\.\d\d m/s"):
        plan_optimised(head_speed_mps=140.0)
    with pytest.raises(fs.SpecError, match="objective"):
        plan_optimised(head_speed_mps=SPEED, objective="fastest")
    with pytest.raises(fs.SpecError, match="ramp_bounds_s"):
        plan_optimised(head_speed_mps=SPEED, family=TwoStepFamily(ramp_bounds_s=(0.001, 0.01)))
    with pytest.raises(fs.SpecError, match="t2_per_t1_bounds"):
        plan_optimised(head_speed_mps=SPEED, t2_per_t1_bounds=(2.0, 1.0))
