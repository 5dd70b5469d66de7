"""The geometrically exact engine (flexswing.simulator.exact, Exudyn): a short check, skipped without Exudyn.

Coarse settings keep it to a few seconds; docs/exact-engine.md has the converged figures
(benchmarks/exact_study.py).
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

import flexswing as fs
from flexswing.simulator import exact


@pytest.fixture(scope="module")
def exudyn():
    return pytest.importorskip("exudyn")


@pytest.fixture(scope="module")
def coarse_base(exudyn) -> exact.ExactSwing:
    """The base case on 4 elements at 0.2 ms (converged: Hv 17.8027 m/s, release 130.724 ms)."""
    return exact.simulate_exact(n_elements=4, dt_s=2.0e-4)


@pytest.mark.exact
def test_base_case_events_are_ordered_and_near_the_converged_swing(coarse_base):
    r = coarse_base
    assert r.status == "impact", r.message
    assert 0.0 < r.release_time_s < r.theta_im_time_s < r.impact_time_s
    # 4 elements and 0.2 ms are off the converged swing by ~0.13 ms and ~0.06 % in Hv.
    assert r.release_time_s == pytest.approx(0.130724, abs=3e-4)
    assert r.impact_time_s == pytest.approx(0.368524, abs=3e-4)
    assert r.head_speed_mps == pytest.approx(17.8027, rel=1e-3)
    assert r.theta_im_rad == pytest.approx(2.92243, abs=2e-3)
    x, y = r.head_position_m
    assert abs(x) < 1e-9 and y < 0.0
    h = r.histories
    assert h["time_s"][0] == 0.0 and all(b > a for a, b in zip(h["time_s"][:-1], h["time_s"][1:]))
    assert h["wrist_locked"][0] == 1.0 and h["wrist_locked"][-1] == 0.0
    assert h["tip_deflection_m"][0] < 0.0     # bent by gravity at the start


@pytest.mark.exact
def test_static_start_shape_is_the_modal_models(coarse_base):
    """The gravity sag in the start posture (8.3 mm, small) is the linear model's to 1e-3."""
    modal = fs.simulate(options=fs.SimulationOptions(end_time_s=0.01))
    for name in ("tip_deflection_m", "head_deflection_m"):
        assert coarse_base.history(name)[0] == pytest.approx(modal.history(name)[0], rel=1e-3)


@pytest.mark.exact
def test_energy_balance_closes(coarse_base):
    """Kinetic + gravity + strain energy minus the shoulder's work stays at its start value."""
    h = coarse_base.histories
    work = h["work_j"][-1]
    assert work > 40.0
    drift = h["total_energy_j"] - h["total_energy_j"][0] - h["work_j"]
    assert abs(drift).max() == pytest.approx(coarse_base.energy_drift_j)
    # The trapezoidal rule conserves energy to O(dt^2): 4e-4 J of 53 J at 0.2 ms.
    assert coarse_base.energy_drift_j < 2e-5 * work


@pytest.mark.exact
def test_stiff_shaft_agrees_with_the_modal_model(exudyn):
    """At EI 1e4 N m^2 the tip deflects ~1.3 mm and T L3^2/EI ~ 0.01: the linear model holds.

    Tolerances (docs/exact-engine.md): what is left between the models is the ~1 kHz
    content (second bending mode, and the cable's axial mode at EA = 1e7 N) that neither
    integrator phase-resolves at these steps: Hv moves by 1e-4 to 3e-4 between step sizes
    of either engine, and by 1.4e-4 from EA 1e7 to 3e7 N. These settings (4 elements,
    0.1 ms) give -4.8e-4 in Hv, 7 us in the release, 1e-4 rad in theta_im.
    """
    club = fs.Club(shaft_ei_nm2=1.0e4)
    r = exact.simulate_exact(club, n_elements=4, dt_s=1.0e-4)
    m = fs.simulate(club=club, options=fs.SimulationOptions(dt_s=1.0e-4))
    assert r.status == m.status.value == "impact"
    assert r.max_tip_deflection_m < 2e-3
    assert r.release_time_s == pytest.approx(m.release_time_s, abs=5e-5)
    assert r.impact_time_s == pytest.approx(m.impact_time_s, abs=5e-5)
    assert r.head_speed_mps == pytest.approx(m.head_speed_mps, rel=1e-3)
    assert r.theta_im_rad == pytest.approx(m.theta_im_rad, abs=1e-3)


@pytest.mark.exact
def test_bad_settings_name_the_field(exudyn):
    with pytest.raises(fs.SpecError, match="n_elements"):
        exact.simulate_exact(n_elements=0)
    with pytest.raises(fs.SpecError, match="dt_s"):
        exact.simulate_exact(dt_s=0.01)


def test_missing_exudyn_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "exudyn", None)   # makes "import exudyn" fail
    with pytest.raises(ImportError, match=r'pip install -e "\.\[exact\]"'):
        exact.simulate_exact()
    assert math.isfinite(exact.DEFAULT_DT_S)


# --- planning on the exact engine ---------------------------------------------------------

PLAN_CLUB = fs.Club(shaft_ei_nm2=100.0)   # the paper's light club, at 38 m/s (tip ~0.09 m)


@pytest.fixture(scope="module")
def exact_plan(exudyn):
    return fs.plan(PLAN_CLUB, 38.0, options=fs.SimulationOptions(shaft_model="exact"))


@pytest.mark.exact
def test_plan_on_the_exact_engine_meets_its_tolerances_with_few_exact_swings(exact_plan):
    from flexswing.planning.planner import ENGINE_SPEED_TOLERANCE, ENGINE_THETA_TOLERANCE_RAD, POSTURE_ANGLE_RAD
    p = exact_plan
    assert p.status == "ok" and p.shaft_model == "exact", p.message
    assert 1 <= p.exact_swings <= 3 and len(p.corrections) == p.exact_swings
    stiffened = fs.plan(PLAN_CLUB, 38.0)   # the plan it started from (cached calibration)
    assert p.start_torque == stiffened.torque and p.start_plan.shaft_model == "stiffened"
    # An independent exact swing of the returned torque meets the conditions.
    check = exact.simulate_exact(PLAN_CLUB, p.torque)
    assert check.status == "impact"
    assert abs(check.head_speed_mps / 38.0 - 1.0) <= ENGINE_SPEED_TOLERANCE == 1e-3
    assert abs(check.theta_im_rad - POSTURE_ANGLE_RAD) <= ENGINE_THETA_TOLERANCE_RAD == 1e-3
    assert check.head_speed_mps == pytest.approx(p.head_speed_mps, rel=1e-12)
    assert check.release_time_s == pytest.approx(p.swing.release_time_s, abs=1e-12)
    assert p.swing.shaft_model == "exact" and p.swing.theta_im_rad == pytest.approx(p.theta_im_rad, abs=1e-12)
    # The stiffened plan is near the exact engine's (docs/validation.md: 0.5 % and 1 ms).
    assert p.tmax_nm == pytest.approx(stiffened.tmax_nm, rel=5e-3)
    assert p.tu_s == pytest.approx(stiffened.tu_s, abs=1e-3)


@pytest.mark.exact
def test_exact_plan_summary_says_it_was_made_on_the_exact_engine(exact_plan):
    s = exact_plan.summary()
    assert s["shaft_model"] == "exact" and s["status"] == "ok"
    e = s["exact"]
    assert e["exact_swings"] == exact_plan.exact_swings == len(e["corrections"])
    assert e["start_plan"]["tmax_nm"] == exact_plan.start_torque.tmax_nm and e["start_plan"]["shaft_model"] == "stiffened"
    assert e["corrections"][-1]["head_speed_mps"] == s["head_speed_mps"]
    assert s["release_time_s"] == exact_plan.swing.release_time_s and s["warnings"] == []
    assert "exact swing" in s["message"]
    json.dumps(s, allow_nan=False)


@pytest.mark.exact
def test_correction_from_the_linear_plan_converges_by_quasi_newton_steps(exudyn):
    """The linear plan is 0.8 % slow on the exact engine: a real correction, in a few swings."""
    from flexswing.planning.planner import correct_on_exact_engine
    linear = fs.plan(PLAN_CLUB, 38.0, options=fs.SimulationOptions(shaft_model="linear"))
    p = correct_on_exact_engine(linear)
    first_hv = p.corrections[0][2]
    assert abs(first_hv / 38.0 - 1.0) > 5e-3          # the start misses by more than 0.5 %
    assert p.status == "ok" and 2 <= p.exact_swings <= 5
    assert abs(p.e_hv_percent) <= 0.1 and abs(p.theta_im_error_rad) <= 1e-3


@pytest.mark.exact
def test_a_correction_that_does_not_converge_raises_a_clear_planning_error(exudyn):
    from flexswing.planning.planner import correct_on_exact_engine
    stiffened = fs.plan(PLAN_CLUB, 38.0)
    with pytest.raises(fs.PlanningError, match=r"did not converge for 38 m/s within 1 exact swing .*tolerances"):
        correct_on_exact_engine(stiffened, speed_tolerance=1e-7, theta_tolerance_rad=1e-7, max_swings=1)


@pytest.mark.exact   # it runs Exudyn: slow too (conftest), so the fast set never starts it
def test_a_two_step_torque_swings_on_the_exact_engine_as_on_the_stiffened_model(exudyn):
    """Any TorqueProfile, not only a trapezoid: a falling two-step torque (100 then 60 N m,
    10 ms ramps) on the stiff shaft of test_stiff_shaft_agrees_with_the_modal_model, within
    that test's tolerances for small deflections. (Ramps of 1 ms excite the ~1 kHz content that
    neither engine phase-resolves at these steps: Hv then differs by up to 2e-3.)"""
    club = fs.Club(shaft_ei_nm2=1.0e4)
    torque = fs.TorqueProfile.two_step(100.0, 60.0, 0.06, 0.12, ramp_s=0.01)
    r = exact.simulate_exact(club, torque, n_elements=4, dt_s=1.0e-4)
    m = fs.simulate(club=club, torque=torque, options=fs.SimulationOptions(dt_s=1.0e-4))
    assert r.status == m.status.value == "impact"
    assert r.max_tip_deflection_m < 2e-3
    assert r.release_time_s == pytest.approx(m.release_time_s, abs=5e-5)
    assert r.impact_time_s == pytest.approx(m.impact_time_s, abs=5e-5)
    assert r.head_speed_mps == pytest.approx(m.head_speed_mps, rel=1e-3)
    assert r.theta_im_rad == pytest.approx(m.theta_im_rad, abs=1e-3)
    # The steps land on every knot, and the shoulder torque is the profile's.
    t = r.history("time_s")
    for knot in torque.times_s[1:]:
        assert np.min(np.abs(t - knot)) < 1e-12
    assert np.array_equal(r.history("torque_nm"), [torque(x) for x in t])
    # ... and simulate(shaft_model="exact") takes it too (the SwingResult of the same swing).
    from flexswing.simulator.swing import simulate_exact_result

    s = simulate_exact_result(club, torque, n_elements=4, dt_s=1.0e-4)
    assert s.status is fs.SwingStatus.IMPACT and s.head_speed_mps == r.head_speed_mps and s.torque == torque


@pytest.mark.exact   # it runs Exudyn: slow too (conftest), so the fast set never starts it
def test_the_exact_engine_runs_the_protocol_table(exudyn):
    """The exact engine takes the compiled loop's event rows: an extra clock row's time is
    stepped onto, a release at a fixed time frees the wrist on the step that lands on it, and
    a modal row must say which deflection it watches."""
    from flexswing.core import kernels as K
    from flexswing.simulator.protocol import EventRule, Protocol

    base = exact.exact_protocol(fs.Club(), fs.ReleaseAtTime(0.13))
    rows = [EventRule(name, *(int(c) for c in base.table[e]), time_s=float(base.params[e]))
            for e, name in enumerate(base.names)]
    rows.insert(1, EventRule("at_200ms", K.WATCH_TIME, +1, K.PHASE_LOCKED | K.PHASE_FREE, K.ACTION_RECORD,
                             time_s=0.2))
    extended = Protocol.from_rules(tuple(rows), 1)
    assert extended.break_times_s == (0.13, 0.2)
    plain = exact.simulate_exact(release=fs.ReleaseAtTime(0.13), n_elements=4, dt_s=2.0e-4)
    r = exact.simulate_exact(release=fs.ReleaseAtTime(0.13), n_elements=4, dt_s=2.0e-4, protocol=extended)
    assert r.status == plain.status == "impact" and r.release_time_s == plain.release_time_s == 0.13
    locked = r.history("wrist_locked")
    assert locked[r.history("time_s") <= 0.13].all() and not locked[r.history("time_s") > 0.13].any()
    assert np.min(np.abs(r.history("time_s") - 0.2)) < 1e-12
    assert r.impact_time_s == pytest.approx(plain.impact_time_s, abs=1e-6)
    with pytest.raises(fs.SpecError, match="signal"):
        exact.simulate_exact(protocol=Protocol.from_rules((EventRule(
            "release", K.WATCH_MODAL, +1, K.PHASE_LOCKED, K.ACTION_RELEASE, weights=np.ones(1)),), 1))
