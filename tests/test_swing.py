"""The swing protocol over whole swings: start state, wrist phases, statuses, release events.

Figures quoted in comments were measured on this code (2 modes, base case unless said).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing import dynamics, integrators, swing
from flexswing.modes import shaft_modes, uniform_shaft_modes
from flexswing.protocol import swing_protocol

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
