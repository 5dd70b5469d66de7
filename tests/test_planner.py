"""The planner: the paper's method keeps its claim, the exact method meets its tolerances."""

import math
import re

import numpy as np
import pytest

import flexswing as fs
from flexswing.planning.planner import (EXACT_MAX_SIMULATIONS, POSTURE_ANGLE_RAD, PlanBounds, PlanningError, _CountingSwing,
                               calibrate, choose_root, plan, posture_roots)
from flexswing.simulator.swing import PreparedSwing

PAPER_OPTIONS = fs.SimulationOptions(shaft_model="linear")  # the paper's method is judged on the paper's model

SPEEDS = range(33, 43)
EVALUATION_CLUB = fs.Club(shaft_ei_nm2=100.0)  # the paper's Fig. 11 club: light club, EI 100


@pytest.fixture(scope="module")
def paper_plans():
    return {v: plan(EVALUATION_CLUB, float(v), method="paper", options=PAPER_OPTIONS) for v in SPEEDS}


@pytest.fixture(scope="module")
def exact_plans():
    """Plans on the default (stiffened) shaft model."""
    return {v: plan(EVALUATION_CLUB, float(v), method="exact") for v in SPEEDS}


def test_paper_method_keeps_the_papers_claim(paper_plans):
    # The paper (section 5, Fig. 11): |e_hv| <= 3 % over 33..42 m/s, and its step (5)
    # accepts a Tu only within 0.04 rad of the posture angle.
    worst_e = max(abs(p.e_hv_percent) for p in paper_plans.values())
    worst_theta = max(abs(p.theta_im_error_rad) for p in paper_plans.values())
    print(f"paper's method, EI 100: worst |e_hv| {worst_e:.2f} %, worst |theta_im error| {worst_theta:.4f} rad")
    assert all(p.status == "ok" for p in paper_plans.values())
    assert worst_e <= 3.0
    assert worst_theta <= 0.04
    assert all(p.simulations == 5 for p in paper_plans.values())


def test_paper_trials_are_five_1ms_steps_around_the_line(paper_plans):
    cal = calibrate(EVALUATION_CLUB, fs.Robot(), options=PAPER_OPTIONS)
    p = paper_plans[37]
    tus = [t[0] for t in p.trials]
    assert len(tus) == 5
    assert tus[2] == pytest.approx(cal.tu_line(37.0), abs=1e-15)
    assert [b - a for a, b in zip(tus, tus[1:])] == pytest.approx([1e-3] * 4, abs=1e-12)
    assert p.tmax_nm == pytest.approx(cal.tmax_line(37.0), abs=1e-12)


def test_exact_method_meets_its_tolerances(exact_plans):
    for v, p in exact_plans.items():
        assert p.status == "ok"
        assert abs(p.e_hv_percent) <= 0.05, v
        assert abs(p.theta_im_rad - POSTURE_ANGLE_RAD) <= 1e-4, v
        assert p.simulations <= EXACT_MAX_SIMULATIONS, v
    print("exact: simulations per plan", [p.simulations for p in exact_plans.values()])


def test_planned_swing_resimulated_through_simulate_reproduces_the_plan(exact_plans, paper_plans):
    for p, options in ((exact_plans[35], fs.SimulationOptions()), (paper_plans[40], PAPER_OPTIONS)):
        r = fs.simulate(club=EVALUATION_CLUB, torque=fs.TrapezoidTorque(p.tmax_nm, p.tu_s, p.te_s), options=options)
        # The same deterministic computation: agreement to rounding.
        assert r.head_speed_mps == pytest.approx(p.head_speed_mps, rel=1e-12)
        assert r.theta_im_rad == pytest.approx(p.theta_im_rad, rel=1e-12)


def test_out_of_range_speed_names_the_reachable_range():
    lo, hi = calibrate(EVALUATION_CLUB, fs.Robot()).reachable_speed_mps
    for speed in (hi + 5.0, max(lo - 5.0, 1.0)):
        with pytest.raises(PlanningError) as err:
            plan(EVALUATION_CLUB, speed)
        m = re.search(r"reaches Hv (\d+\.\d+)-(\d+\.\d+) m/s", str(err.value))
        assert m, str(err.value)
        assert float(m.group(1)) == pytest.approx(lo, abs=0.01)
        assert float(m.group(2)) == pytest.approx(hi, abs=0.01)


def test_a_club_whose_posture_cannot_be_met_says_so():
    bounds = PlanBounds(tmax_min_nm=20.0, tmax_max_nm=40.0, tu_min_s=0.05, tu_max_s=0.08)
    with pytest.raises(PlanningError, match="posture condition .* cannot be met"):
        plan(EVALUATION_CLUB, 35.0, bounds=bounds)


def test_every_root_is_found_and_the_rising_smallest_tu_is_chosen():
    # At Tmax 20 N m, EI 100, theta_im crosses 3 pi/2 twice in Tu (falling then rising).
    swing = _CountingSwing(PreparedSwing(EVALUATION_CLUB), PlanBounds().family(0.05))
    roots = posture_roots(swing, 20.0, PlanBounds())
    assert len(roots) >= 2
    assert {r.rising for r in roots} == {True, False}
    for r in roots:
        assert abs(r.theta_im_rad - POSTURE_ANGLE_RAD) < 1e-6
    chosen = choose_root(roots)
    assert chosen.rising
    assert chosen.tu_s == min(r.tu_s for r in roots if r.rising)


def test_calibration_is_cached_and_reports_its_fit():
    a = calibrate(EVALUATION_CLUB, fs.Robot())
    b = calibrate(fs.Club(shaft_ei_nm2=100.0), fs.Robot())  # equal values, new object
    assert a is b
    for line in (a.tmax_line, a.tu_line):
        assert 0.9 <= line.r_squared <= 1.0
        assert len(line.residuals) == line.n_points >= 3
    # Every calibration point meets the posture condition.
    assert all(abs(p.theta_im_rad - POSTURE_ANGLE_RAD) < 1e-6 for p in a.curve)


def test_club_given_by_ic_plans():
    club = fs.Club.from_moment_of_inertia(0.227, shaft_mass_kg=0.075, shaft_ei_nm2=100.0)
    assert club.moment_of_inertia_kgm2 == pytest.approx(0.227, rel=1e-12)
    p = plan(club, 38.0)
    assert abs(p.e_hv_percent) <= 0.05
    with pytest.raises(fs.SpecError, match="moment_of_inertia"):
        fs.Club.from_moment_of_inertia(0.01, shaft_mass_kg=0.075)


@pytest.mark.parametrize("kwargs, field", [
    ({"head_speed_mps": -3.0}, "head_speed_mps"),
    ({"head_speed_mps": math.nan}, "head_speed_mps"),
    ({"method": "newton"}, "method"),
    ({"te_s": -0.01}, "te_s"),
])
def test_bad_planner_input_names_the_field(kwargs, field):
    args = {"club": EVALUATION_CLUB, "head_speed_mps": 35.0, **kwargs}
    with pytest.raises(fs.SpecError) as err:
        plan(**args)
    assert field in str(err.value)


def test_plan_summary_has_the_documented_keys(exact_plans):
    s = exact_plans[35].summary()
    for key in ("status", "tmax_nm", "tu_s", "te_s", "head_speed_mps", "theta_im_rad", "e_hv_percent",
                "method", "simulations"):
        assert key in s
    fit = s["calibration"]["tmax_line"]
    assert 0.9 <= fit["r_squared"] <= 1.0 and len(fit["residuals"]) == fit["n_points"]


def test_a_plan_names_its_family_and_its_parameters(exact_plans):
    """The plan says which torque family it searched (the calibration's trapezoids, their bounds)
    and its torque's parameters by name; the family's JSON form rebuilds the family."""
    p = exact_plans[38]
    fam = p.torque_family
    assert fam == PlanBounds().family(0.05) and fam.build(p.tmax_nm, p.tu_s) == p.torque
    assert p.parameters == {"tmax_nm": p.tmax_nm, "tu_s": p.tu_s}
    s = p.summary()["family"]
    assert s["name"] == "trapezoid" and s["parameters"] == p.parameters and s["te_s"] == 0.05
    assert s["bounds"]["tu_s"] == {"unit": "s", "low": 0.05, "high": 0.6}
    assert fs.TorqueFamily.from_dict(s) == fam


def test_a_two_step_family_is_planned_from_a_start():
    """Any family with two free parameters is planned by the exact method's Newton iteration
    from a start torque: a two-step torque (t1 and the switch varied; the second level, the
    end and the ramp fixed) meets the exact method's tolerances; from a start that swings
    too fast (40.3 m/s) the plan shortens the first step and raises its level."""
    fam = fs.TwoStepFamily(t2_bounds_nm=(20.0, 20.0), tu_bounds_s=(0.4, 0.4))
    start = (75.0, 20.0, 0.2, 0.4, 1e-3)
    p = plan(EVALUATION_CLUB, 38.0, family=fam, start=start)
    assert p.status == "ok" and p.calibration is None and p.torque_family is fam
    assert abs(p.e_hv_percent) <= 0.05 and abs(p.theta_im_error_rad) <= 1e-4
    t1, t2, switch, tu, ramp = fam.values_of(p.torque)
    assert (t2, tu, ramp) == (20.0, 0.4, 1e-3) and switch < 0.2 and t1 > 75.0
    assert fs.simulate(club=EVALUATION_CLUB, torque=p.torque, options=p.swing.options).head_speed_mps == \
        pytest.approx(p.head_speed_mps, rel=1e-12)
    s = p.summary()
    assert s["family"]["name"] == "two_step" and s["family"]["parameters"]["switch_s"] == switch
    assert s["tmax_nm"] is None and s["calibration"] is None and s["calibration_simulations"] == 0
    with pytest.raises(fs.SpecError, match="method"):
        plan(EVALUATION_CLUB, 38.0, method="paper", family=fam, start=start)
    with pytest.raises(fs.SpecError, match="start"):
        plan(EVALUATION_CLUB, 38.0, start=start)


# --- hostile arguments (issue 20, item 8) -------------------------------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hostile import HOSTILE, raises_only_package_errors  # noqa: E402

SPEC_ARGUMENTS = ("club", "robot", "bounds", "release", "options")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(SPEC_ARGUMENTS + ("te_s", "fit_speed_range_mps")), value=HOSTILE)
def test_hostile_plan_arguments_are_spec_errors(name, value):
    """plan(), and correct_plan and next_trial through it, named a bad spec with an AttributeError or a
    TypeError from the calibration's cache ('unhashable'): each is a SpecError naming its argument."""
    given = {"club": fs.Club(shaft_ei_nm2=100.0), "head_speed_mps": 38.0, name: value}
    exc = raises_only_package_errors(lambda: fs.plan(**given))
    if name in SPEC_ARGUMENTS and value is not None:
        assert isinstance(exc, fs.SpecError) and exc.field_name == name, exc


def test_correct_plan_names_a_bad_robot():
    with pytest.raises(fs.SpecError) as err:
        fs.correct_plan(fs.Club(), 38.0, lambda a, b: (38.0, POSTURE_ANGLE_RAD), robot="robot")
    assert err.value.field_name == "robot"


def test_plans_differing_only_in_cor_share_one_calibration():
    """The coefficient of restitution moves no swing: a second plan at another cor finds the first's
    calibration in the cache, and gives the same torque with its own ball speed."""
    from flexswing.planning.planner import calibrate

    club = fs.Club(shaft_ei_nm2=95.0)
    a = fs.plan(club, 38.0, options=fs.SimulationOptions(cor=0.83))
    misses = calibrate.cache_info().misses
    b = fs.plan(club, 38.0, options=fs.SimulationOptions(cor=0.7))
    assert calibrate.cache_info().misses == misses
    assert (b.tmax_nm, b.tu_s) == (a.tmax_nm, a.tu_s)
    assert b.ball_speed_mps == pytest.approx(fs.ball_speed_mps(b.head_speed_mps, club.head_mass_kg, 0.7), rel=1e-12)


def test_the_calibration_grid_ends_on_the_largest_tmax():
    """PlanBounds.tmax_grid: the default grid is the plain 10 N m range (500 on it: no default result moves);
    a bound off the step (a swinger's peak, 112 N m) ends the grid, so that the reachable range is the bounds'."""
    assert np.array_equal(PlanBounds().tmax_grid(), np.arange(20.0, 500.0 + 1e-9, 10.0))
    grid = PlanBounds(tmax_max_nm=112.0).tmax_grid()
    assert grid[-2:].tolist() == [110.0, 112.0] and len(grid) == 11
    assert PlanBounds(tmax_min_nm=70.0, tmax_max_nm=70.0).tmax_grid().tolist() == [70.0]


@pytest.mark.parametrize("peak, low, step", [(150.0, 20.0, 10.0), (64.0, 20.0, 10.0), (40.0, 20.0, 5.0),
                                             (15.0, 7.5, 1.875), (0.3, 0.15, 0.1)])
def test_bounds_up_to_a_peak_keep_a_grid_below_it(peak, low, step):
    b = PlanBounds.up_to(peak, tu_max_s=0.5)
    assert (b.tmax_min_nm, b.tmax_step_nm, b.tmax_max_nm, b.tu_max_s) == (low, step, peak, 0.5)
    grid = b.tmax_grid()
    assert grid[-1] == peak and grid.max() <= peak and len(grid) >= 2 and (len(grid) >= 5 or step == 0.1)


def test_bounds_up_to_refuse_a_bad_peak():
    with pytest.raises(fs.SpecError, match="tmax_max_nm"):
        PlanBounds.up_to(0.0)
