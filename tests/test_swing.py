"""The swing protocol over whole swings: start state, wrist phases, statuses, release events.

Figures quoted in comments were measured on this code (2 modes, base case unless said).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.simulator import dynamics, integrators, swing
from flexswing.core.modes import shaft_modes, uniform_shaft_modes
from flexswing.simulator.protocol import swing_protocol

PAPER = fs.SimulationOptions(shaft_model="linear")  # tests that compare with the paper's-model fixtures

NO_TORQUE = fs.TrapezoidTorque(tmax_nm=0.0)


def _rel(a, b):
    return abs(a - b) / abs(b)


def test_static_start_is_shaft_equilibrium():
    """InitialShaft.STATIC: at rest with the grip held, the modal forces balance (gravity vs strain)."""
    club, robot = fs.Club(), fs.Robot()
    arrays = dynamics.modal_system(robot, club, shaft_modes(club, 2), fs.TrapezoidTorque())
    y0 = swing.initial_state(arrays, fs.SimulationOptions())
    _, f = dynamics.mass_matrix_and_forces(arrays, 0.0, y0)
    # Each modal force is gs*A_i*cos(theta2) ~ 0.6 N, balanced to rounding.
    gravity_scale = robot.in_plane_gravity_mps2 * np.abs(arrays.first_moment).max()
    assert np.abs(f[2:]).max() <= 1e-12 * gravity_scale
    assert y0[2] < 0.0        # bent downwards (-Y0) by gravity with the club along +X0


# --- (d) locked wrist ----------------------------------------------------------------------

def test_locked_wrist_keeps_relative_angle(base_rk4):
    for r in (base_rk4, fs.simulate(release=fs.NeverRelease())):
        lock = r.wrist_locked
        assert lock.sum() > 50
        h = r.histories
        rel = h["theta2_rad"][lock] - h["theta1_rad"][lock]
        # theta1 and theta2 get identical increments in every stage: only rounding of
        # |theta| ~ 5 rad over a few hundred steps remains (~1e-13); 1e-12 asserted.
        assert np.abs(rel - rel[0]).max() <= 1e-12
        assert rel[0] == pytest.approx(-math.pi / 2, abs=1e-15)
        np.testing.assert_array_equal(h["omega1_rad_s"][lock], h["omega2_rad_s"][lock])
    # Base case: locked only before the release, free from it on (the release sample is
    # recorded in the free phase).
    t_rel = base_rk4.release_time_s
    np.testing.assert_array_equal(base_rk4.wrist_locked, base_rk4.time_s < t_rel)


# --- (i) statuses --------------------------------------------------------------------------

def test_statuses():
    r = fs.simulate(release=fs.NeverRelease())
    assert r.status is fs.SwingStatus.IMPACT and "impact" in r.message
    # Locked throughout, the club keeps lagging the arm by 90 degrees: theta1 = theta2 is
    # never reached and the message says so.
    assert math.isnan(r.theta_im_rad) and "arm leads the club" in r.message

    with pytest.raises(fs.SpecError) as info:
        fs.simulate(options=fs.SimulationOptions(n_modes=0))
    assert "rigid" in str(info.value) and "release" in str(info.value)

    # 1 N m: the shaft never swings through zero from below in 0.3 s.
    r = fs.simulate(torque=fs.TrapezoidTorque(tmax_nm=1.0), options=fs.SimulationOptions(end_time_s=0.3))
    assert r.status is fs.SwingStatus.NEVER_RELEASED
    assert "never released" in r.message and "0.3" in r.message
    assert np.all(r.histories["tip_deflection_m"] < 0.0)   # consistent: no zero crossing
    assert r.wrist_locked.all() and math.isnan(r.release_time_s)


# --- (j) release timing --------------------------------------------------------------------

def test_release_event_is_a_located_zero_crossing(base_rk4):
    ev = base_rk4.events["release"].state
    modes = shaft_modes(base_rk4.club, base_rk4.n_modes)
    m = 2 + modes.n_modes
    # Located on the step's interpolant to ~1e-15 in time: the tip deflection there is
    # ~1e-18 m; 1e-12 m asserted. It crosses from below, so its rate is positive.
    assert abs(ev[2:m] @ modes.tip_deflection) < 1e-12
    assert ev[m + 2:2 * m] @ modes.tip_deflection > 0.0
    tip = base_rk4.histories["tip_deflection_m"]
    before = base_rk4.time_s < base_rk4.release_time_s
    assert tip[before][-1] < 0.0


def test_fixed_release_times(base_rk4):
    """Release at the base zero crossing (134.5 ms here; the paper says 140) and +/- 20 ms.

    Measured Hv: 17.980 (zero crossing), 19.770 (-20 ms), 19.115 (+20 ms) m/s (DOP853:
    17.983, 19.796, 19.098): both
    fixed times give a *higher* Hv here, against the paper's Fig. 4; nothing asserted on
    that. What physics fixes: a fixed release at the zero-crossing time is the same swing;
    the torque ends at Tu = 116 ms, so every release after it gets the same work; each
    swing keeps its energy budget.
    """
    tz = base_rk4.release_time_s
    same = fs.simulate(release=fs.ReleaseAtTime(tz), options=PAPER)
    # Both runs share every step before the release; they differ only in the release
    # step's end state (Hermite interpolant vs an RK4 sub-step, local errors ~1e-8):
    # measured 5e-8 relative; 1e-6 asserted.
    assert _rel(same.head_speed_mps, base_rk4.head_speed_mps) < 1e-6
    work = base_rk4.histories["work_j"][-1]
    for shift in (-0.020, 0.020):
        r = fs.simulate(release=fs.ReleaseAtTime(tz + shift), options=PAPER)
        assert r.status is fs.SwingStatus.IMPACT
        assert r.release_time_s == pytest.approx(tz + shift, abs=1e-12)
        np.testing.assert_array_equal(r.wrist_locked, r.time_s < tz + shift)
        h = r.histories
        budget = h["total_energy_j"] - h["work_j"]
        # Off-timed releases leave a more violent free phase: measured 0.9e-3 and 1.0e-3 of
        # the work at 1 ms, falling ~28x per halving of the step (DOP853: 2e-10 J), so this
        # is truncation, not a leak; 2.5e-3 asserted.
        assert np.abs(budget - budget[0]).max() <= 2.5e-3 * work
        if tz + shift >= fs.TrapezoidTorque().tu_s:
            # Same locked motion while the torque acts: identical work up to rounding.
            assert h["work_j"][-1] == pytest.approx(work, rel=1e-12)


# --- shaft models, damping, the exact engine through simulate() ---------------------------

def test_shaft_model_keyword_overrides_the_options():
    a = fs.simulate(shaft_model="linear", options=fs.SimulationOptions(shaft_model="stiffened"), keep="events")
    b = fs.simulate(options=PAPER, keep="events")
    assert a.head_speed_mps == b.head_speed_mps and a.shaft_model == "linear"
    with pytest.raises(fs.SpecError) as info:
        fs.simulate(shaft_model="bent")
    assert info.value.field_name == "shaft_model"


def test_damping_dissipates_and_zero_damping_is_the_papers_model(base_rk4):
    """Modal damping C = 2 zeta omega Mq: with zeta = 0 the very same swing; with zeta > 0 the
    energy budget E - E0 - W only falls (dissipation >= 0) and does so by far more than the
    undamped swing's truncation error (3e-3 J)."""
    same = fs.simulate(options=fs.SimulationOptions(shaft_model="linear", damping_ratio=0.0))
    assert same.head_speed_mps == base_rk4.head_speed_mps
    r = fs.simulate(options=fs.SimulationOptions(shaft_model="linear", damping_ratio=0.05, dt_s=2.5e-4),
                    method="adaptive")
    h = r.histories
    budget = h["total_energy_j"] - h["work_j"]
    loss = budget[0] - budget
    assert loss[-1] > 0.1                                  # joules dissipated
    assert np.all(np.diff(loss) >= -1e-9)                  # never gained
    undamped = base_rk4.histories
    drift = np.abs((undamped["total_energy_j"] - undamped["work_j"]) - (undamped["total_energy_j"] - undamped["work_j"])[0]).max()
    assert loss[-1] > 30 * drift
    # The loss is the damping force's work, int qdot^T C qdot dt with C = 2 zeta omega_i Mq
    # (the modes are Mq-orthogonal): from the dense output on a fine grid, to 1e-6.
    modes = shaft_modes(r.club, 2)
    c = 2 * 0.05 * np.diag(modes.omega_rad_s) @ modes.modal_mass_kg
    t = np.linspace(0.0, r.time_s[-1], 40001)
    qd = r.at(t)[:, 6:8]
    power = np.einsum("ki,ij,kj->k", qd, c, qd)
    dissipated = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))
    assert loss[-1] == pytest.approx(dissipated, rel=1e-6)


def test_stiffened_step_limit_allows_for_the_geometric_stiffness():
    """The stiffened model's RK4 limit takes the geometric stiffness at 80 rad/s: at or below
    the linear model's limit (higher frequencies), and just below it the swing runs."""
    lin = fs.largest_stable_step(n_modes=6, shaft_model="linear")
    stiff = fs.largest_stable_step(n_modes=6, shaft_model="stiffened")
    assert stiff <= lin
    r = fs.simulate(options=fs.SimulationOptions(dt_s=0.99 * stiff, n_modes=6), keep="events")
    assert r.status is fs.SwingStatus.IMPACT


def test_plan_chooses_a_stable_step_when_the_default_is_too_large():
    p = fs.plan(fs.Club(shaft_ei_nm2=100.0), 38.0, options=fs.SimulationOptions(n_modes=6))
    assert p.status == "ok" and "dt = " in p.message
    assert p.swing.options.dt_s < fs.largest_stable_step(n_modes=6, club=fs.Club(shaft_ei_nm2=100.0))
    with pytest.raises(fs.SpecError) as info:   # a step the user chose is kept, and named
        fs.plan(fs.Club(shaft_ei_nm2=100.0), 38.0, options=fs.SimulationOptions(n_modes=6, dt_s=2e-3))
    assert info.value.field_name == "SimulationOptions.dt_s"


@pytest.mark.exact
def test_exact_engine_through_simulate_is_a_swing_result():
    """simulate(shaft_model="exact") runs the Exudyn engine (coarse here) and returns a SwingResult
    with the same figures as flexswing.simulator.exact.simulate_exact, validity fields and a JSON round trip."""
    pytest.importorskip("exudyn")
    from flexswing.simulator import exact
    from flexswing.simulator.swing import simulate_exact_result

    r = simulate_exact_result(options=fs.SimulationOptions(), n_elements=4, dt_s=2e-4)
    ex = exact.simulate_exact(n_elements=4, dt_s=2e-4)
    assert r.status is fs.SwingStatus.IMPACT and r.method == "exact" and r.shaft_model == "exact"
    assert r.head_speed_mps == ex.head_speed_mps and r.release_time_s == ex.release_time_s
    assert r.theta_im_rad == ex.theta_im_rad and r.max_tip_deflection_m == ex.max_tip_deflection_m
    assert r.history("tip_slope_rad").shape == r.time_s.shape
    back = fs.SwingResult.from_dict(json.loads(json.dumps(r.to_dict())))
    assert back.head_speed_mps == r.head_speed_mps and back.method == "exact"
    assert back.integrator == r.integrator
    with pytest.raises(ValueError, match="exact engine"):
        r.at(0.1)


def test_a_swing_that_breaks_its_energy_balance_is_reported_inaccurate():
    """Issue 10's case: a 1 kg head on a 19 g, EI 3.65 shaft; at a step RK4 finds stable the swing
    gains 55 % of the shoulder's work from nowhere (Hv 7.3 m/s); at 0.1 ms it keeps its balance
    to 1e-5 and gives Hv 3.49 m/s (0.03 ms: the same to 5e-5)."""
    bad = fs.Club(shaft_mass_kg=0.01868, shaft_ei_nm2=3.6525, head_mass_kg=1.0124, head_radius_m=0,
                  head_inertia_kgm2=1.43e-7)
    limit = fs.largest_stable_step(club=bad, n_modes=4, shaft_model="linear")

    def run(dt):
        return fs.simulate(club=bad, options=fs.SimulationOptions(
            n_modes=4, initial_shaft="straight", start_theta1_rad=0, end_time_s=20, dt_s=dt, shaft_model="linear"),
            keep="events")

    coarse, fine = run(0.99 * limit), run(1e-4)
    assert coarse.status is fs.SwingStatus.INACCURATE and abs(coarse.energy_error) > 0.1
    assert "energy balance" in coarse.message
    assert fine.status is fs.SwingStatus.IMPACT and abs(fine.energy_error) < 1e-4
    assert fine.head_speed_mps == pytest.approx(3.4898, rel=1e-3)
    base = fs.simulate(keep="events")
    assert base.status is fs.SwingStatus.IMPACT and abs(base.energy_error) < 1e-3


# --- hostile arguments (issue 20, item 8) -------------------------------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hostile import HOSTILE, raises_only_package_errors  # noqa: E402


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(["club", "torque", "robot", "release", "options"]),
       value=HOSTILE.filter(lambda v: v is not None))
def test_hostile_simulate_arguments_are_spec_errors(name, value):
    """simulate(options='x') ended in an AttributeError: each argument of the wrong type is a package error."""
    exc = raises_only_package_errors(lambda: fs.simulate(**{name: value}, keep="events"))
    assert exc is not None
    if name != "torque":
        assert exc.field_name == name, exc
