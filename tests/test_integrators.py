"""The integrators over whole swings: energy budget, observed order, RK4 against DOP853, the step limit.

Figures quoted in comments were measured on this code (2 modes, base case unless said).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.simulator import dynamics, integrators, swing
from flexswing.core.modes import shaft_modes, uniform_shaft_modes
from flexswing.simulator.protocol import swing_protocol

NO_TORQUE = fs.TrapezoidTorque(tmax_nm=0.0)


def _rel(a, b):
    return abs(a - b) / abs(b)


# --- (a), (b) energy --------------------------------------------------------------------

@pytest.mark.parametrize("release", [fs.ReleaseAtTime(0.0), fs.NeverRelease()], ids=["free", "locked"])
def test_energy_conserved_without_torque(release):
    """No torque: gravity and the shaft's strain only exchange energy with the motion.

    Free wrist from t = 0 and, as a check that the brake does no work, the wrist locked
    throughout. Drift is measured against the largest kinetic energy reached (1.1 J free):
    the potential's zero is arbitrary, the energy exchanged is not. RK4 at 0.1 ms puts
    omega h at <= 0.07 for the highest mode; its energy error per unit time scales with
    (omega h)^4: measured 2.8e-9 of the kinetic energy over 0.3 s; 1e-8 asserted.
    """
    r = fs.simulate(torque=NO_TORQUE, release=release,
                    options=fs.SimulationOptions(dt_s=1e-4, end_time_s=0.3, post_impact_s=5.0, shaft_model="linear"))
    h = r.histories
    assert r.time_s[-1] == pytest.approx(0.3, abs=1e-12)   # the check covers the whole span
    np.testing.assert_array_equal(h["work_j"], 0.0)
    e = h["total_energy_j"]
    ke_max = h["kinetic_energy_j"].max()
    assert ke_max > 0.5                                     # gravity really drove the swing
    assert np.abs(e - e[0]).max() <= 1e-8 * ke_max


def test_energy_gained_equals_work_of_the_shoulder(base_rk4, base_half_step, base_quarter_step, base_adaptive):
    """E - W is constant: the brake does no work, friction is absent, the release is lossless.

    The shoulder does 53.7 J. RK4 drift of E - W at 1 / 0.5 / 0.25 ms: 7.4e-4, 2.6e-5,
    8.6e-7 J (a 4th-order method with errors falling faster here; 16x per halving is the
    floor). Asserted: below 1e-4 of the work at 1 ms, at least 12x smaller per halving
    (16 minus slack), and DOP853 at tolerance 1e-11 below 1e-8 of the work (2.4e-11 J seen).
    """
    drifts = []
    for r in (base_rk4, base_half_step, base_quarter_step, base_adaptive):
        assert r.status is fs.SwingStatus.IMPACT
        h = r.histories
        budget = h["total_energy_j"] - h["work_j"]
        drifts.append(np.abs(budget - budget[0]).max())
    work = base_rk4.histories["work_j"][-1]
    assert work == pytest.approx(base_adaptive.histories["work_j"][-1], rel=1e-4)
    assert 40.0 < work < 70.0        # docs/model.md: at most ~70 J from this pulse
    assert drifts[0] <= 1e-4 * work
    assert drifts[0] / drifts[1] >= 12.0 and drifts[1] / drifts[2] >= 12.0
    assert drifts[3] <= 1e-8 * work


# --- (c) order -----------------------------------------------------------------------------

def _final_state(release, dt, end=0.25):
    r = fs.simulate(release=release, options=fs.SimulationOptions(dt_s=dt, end_time_s=end, post_impact_s=5.0, shaft_model="linear"))
    assert r.time_s[-1] == pytest.approx(end, abs=1e-12)
    return r.states[-1, :-1]


def _observed_orders(release, dts, dt_ref):
    ref = _final_state(release, dt_ref)
    errs = np.array([np.abs(_final_state(release, dt) - ref).max() for dt in dts])
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    return slope, np.log2(errs[:-1] / errs[1:])


def test_rk4_observed_order_is_four():
    """Locked wrist, torque pulse with three corners stepped onto exactly: order 4.

    Final-state error at t = 0.25 s against dt = 1/64 ms: fitted slope 4.03 (pairs 4.02,
    4.04, 4.03). Stepping over a corner would drop the order to 2; [3.7, 4.3] asserted.
    """
    dts = np.array([1e-3, 5e-4, 2.5e-4, 1.25e-4])
    slope, pairs = _observed_orders(fs.NeverRelease(), dts, 1e-3 / 64)
    assert 3.7 <= slope <= 4.3
    assert np.all((pairs >= 3.7) & (pairs <= 4.3))


def test_rk4_order_free_wrist_at_least_four():
    """Free wrist from t = 0: the higher free-system frequencies (~700 rad/s) leave the
    errors pre-asymptotic down to 31 us: pairwise orders 4.8, 4.7, 4.5, approaching 4 from
    above. A method of order below 4 cannot show this; >= 3.7 asserted.
    """
    dts = np.array([2.5e-4, 1.25e-4, 6.25e-5, 3.125e-5])
    slope, pairs = _observed_orders(fs.ReleaseAtTime(0.0), dts, 1e-3 / 256)
    assert slope >= 3.7 and np.all(pairs >= 3.7)


# --- (e), (f), (g) agreement and convergence -----------------------------------------------

def test_rk4_agrees_with_adaptive(base_rk4, base_half_step, base_quarter_step, base_adaptive):
    """Hv 17.9798 (RK4, 1 ms) vs 17.9832 m/s (DOP853): 0.019 %; release times 1e-9 s apart.

    The contract: Hv within 0.5 %, release within 1 ms. Stronger: the RK4 error in Hv
    (against DOP853 at 1e-11) falls 18.6x and 18x per halving of the step (16x for order 4,
    event location on a 4th-order Hermite interpolant included); >= 10x asserted.
    """
    hv_ad = base_adaptive.head_speed_mps
    assert base_adaptive.status is fs.SwingStatus.IMPACT
    assert _rel(base_rk4.head_speed_mps, hv_ad) < 5e-3
    assert abs(base_rk4.release_time_s - base_adaptive.release_time_s) < 1e-3
    errs = [abs(r.head_speed_mps - hv_ad) for r in (base_rk4, base_half_step, base_quarter_step)]
    assert errs[0] / errs[1] >= 10.0 and errs[1] / errs[2] >= 10.0
    # The events too: impact and theta_im times agree to well within one step.
    assert abs(base_rk4.impact_time_s - base_adaptive.impact_time_s) < 1e-4
    assert abs(base_rk4.theta_im_time_s - base_adaptive.theta_im_time_s) < 1e-4


def test_halving_the_step_changes_hv_little(base_rk4, base_half_step):
    # Measured 0.018 %; the contract is 0.1 %.
    assert _rel(base_half_step.head_speed_mps, base_rk4.head_speed_mps) < 1e-3


def test_third_mode_changes_hv_little(base_rk4):
    # The third mode (clamped 241 Hz) is barely excited by a ~0.1 s pulse: Hv 17.9685 vs
    # 17.9798 m/s, 0.06 %; 1 % asserted.
    r3 = fs.simulate(options=fs.SimulationOptions(n_modes=3, shaft_model="linear"))
    assert r3.status is fs.SwingStatus.IMPACT
    assert _rel(r3.head_speed_mps, base_rk4.head_speed_mps) < 1e-2


# --- (h) step limit ------------------------------------------------------------------------

def test_step_too_large_is_refused_and_limit_is_real():
    limit = fs.largest_stable_step(n_modes=6, shaft_model="linear")
    with pytest.raises(fs.SpecError) as info:
        fs.simulate(options=fs.SimulationOptions(dt_s=1e-3, n_modes=6, shaft_model="linear"))
    msg = str(info.value)
    assert "dt_s" in msg and "0.001" in msg and f"{limit:.3g}" in msg
    assert info.value.field_name == "SimulationOptions.dt_s"
    # Interlacing: freeing the joints of a clamped shaft cannot lower its highest frequency,
    # so the limit is at or below 2.8 / omega_6 of the clamped shaft (3.776e-4 s vs 3.755e-4).
    w_top = uniform_shaft_modes(fs.Club(), 6).omega_rad_s[-1]
    assert limit <= 2.8 / w_top
    # Just below the limit the swing runs; just above it (5 %) RK4 blows up within 0.1 s.
    r = fs.simulate(options=fs.SimulationOptions(dt_s=0.99 * limit, n_modes=6, shaft_model="linear"))
    assert r.status is fs.SwingStatus.IMPACT
    club = fs.Club()
    modes = shaft_modes(club, 6)
    system = dynamics.modal_system(fs.Robot(), club, modes, fs.TrapezoidTorque())
    y0 = swing.initial_state(system, fs.SimulationOptions(n_modes=6))
    raw = integrators.integrate(system, swing_protocol(fs.NeverRelease(), modes), fs.RK4(1.05 * limit), y0, 0.5,
                                np.array(fs.TrapezoidTorque().corner_times_s), 0.3)
    assert raw.diverged and raw.time_s[-1] < 0.1




# --- (k) the compiled DOP853 against scipy's, an independent implementation --------------

def test_compiled_dop853_matches_scipy_solve_ivp():
    """The compiled DOP853 (Hairer's coefficients, scipy's step control) against scipy's own
    solve_ivp(DOP853) on the same equations, wrist locked, restarting at the torque corners:
    states at 0.1, 0.2 and 0.3 s agree to 1e-9 (measured 4e-13); the dense output between
    steps too."""
    from scipy.integrate import solve_ivp

    club, robot, torque = fs.Club(), fs.Robot(), fs.TrapezoidTorque()
    options = fs.SimulationOptions(end_time_s=0.3, post_impact_s=5.0, shaft_model="linear")
    r = fs.simulate(club, torque, robot, fs.NeverRelease(), options, integrator=fs.DOP853(1e-11, 1e-11))
    system = dynamics.modal_system(robot, club, shaft_modes(club, 2), torque)
    y = swing.initial_state(system, options)
    t = 0.0
    knots = [*torque.corner_times_s, 0.3]
    for t_next in knots:
        sol = solve_ivp(lambda tt, yy: dynamics.derivatives(system, tt, yy, True), (t, t_next), y,
                        method="DOP853", rtol=1e-11, atol=1e-11, dense_output=True)
        for probe in (0.1, 0.2, 0.3):
            if t < probe <= t_next:
                np.testing.assert_allclose(r.at(probe)[:-1], sol.sol(probe)[:-1], rtol=0, atol=1e-9)
        t, y = t_next, sol.y[:, -1]
