"""flexswing.lab.virtual_robot: the hidden true club and motor that identification and plan correction are tested on."""

from __future__ import annotations

import numpy as np
import pytest

import flexswing as fs
from flexswing.core.specs import SpecError
from flexswing.lab.virtual_robot import VirtualRobot

TORQUE = fs.TrapezoidTorque(100.0, 0.12, 0.05)


def test_a_noiseless_robot_with_gain_one_is_the_stiffened_model():
    """Gain 1, no noise: the robot's (Hv, theta_im) are simulate()'s at the same stable step, to 1e-12."""
    robot = VirtualRobot()
    r = fs.simulate(torque=TORQUE, options=fs.SimulationOptions(shaft_model="stiffened"))
    hv, th = robot.swing(100.0, 0.12, 0.05)
    assert hv == pytest.approx(r.head_speed_mps, rel=1e-12)
    assert th == pytest.approx(r.theta_im_rad, rel=1e-12)


def test_the_gain_scales_the_applied_torque_not_the_logged_one():
    """A 1.05 motor swings as a 105 N m command; the log still holds the commanded 100 N m plateau."""
    robot = VirtualRobot(torque_gain=1.05, sample_hz=2000.0)
    strong = fs.simulate(torque=fs.TrapezoidTorque(105.0, 0.12, 0.05))
    assert robot.true_swing(TORQUE).head_speed_mps == pytest.approx(strong.head_speed_mps, rel=1e-12)
    m = robot.measure(TORQUE)
    assert m.sample_hz == pytest.approx(2000.0, rel=1e-9)
    assert m.torque_nm.max() == pytest.approx(100.0, rel=1e-12)
    assert m.time_s[-1] < strong.impact_time_s <= m.time_s[-1] + 1.0 / 2000.0   # up to the impact
    assert m.release_time_s == pytest.approx(strong.release_time_s, rel=1e-12)
    # the sampled angles are the swing's own interpolant at the sample times
    np.testing.assert_allclose(m.theta1_rad, strong.at(m.time_s)[:, 0], rtol=0, atol=1e-12)
    assert m.tip_deflection_m is not None and robot.measure(TORQUE, deflection=False).tip_deflection_m is None


def test_noise_has_the_stated_size_and_the_seed_repeats_it():
    quiet = VirtualRobot().measure(TORQUE)
    a = VirtualRobot(angle_noise_rad=1e-3, seed=4).measure(TORQUE)
    b = VirtualRobot(angle_noise_rad=1e-3, seed=4).measure(TORQUE)
    np.testing.assert_array_equal(a.theta1_rad, b.theta1_rad)
    assert np.std(a.theta1_rad - quiet.theta1_rad) == pytest.approx(1e-3, rel=0.2)
    robot = VirtualRobot(hv_noise=0.01, seed=1)
    first, second = robot.swing(100.0, 0.12), robot.swing(100.0, 0.12)
    assert first != second                                           # each call draws new noise
    assert abs(first[0] / VirtualRobot().swing(100.0, 0.12)[0] - 1.0) < 0.05


@pytest.mark.parametrize("kwargs, field", [({"torque_gain": 0.0}, "torque_gain"), ({"hv_noise": -1.0}, "hv_noise"),
                                           ({"sample_hz": 10.0}, "sample_hz"), ({"engine": "linear"}, "engine")])
def test_bad_settings_name_the_field(kwargs, field):
    with pytest.raises(SpecError, match=field):
        VirtualRobot(**kwargs)


def test_the_example_swing_states_its_hidden_errors_against_the_guess():
    """identify --example-file's swing: the truth is the guess off by EXAMPLE_ERRORS, and its notes say so."""
    from flexswing.lab.virtual_robot import EXAMPLE_ERRORS, example_swing

    guess = fs.Club(shaft_ei_nm2=100.0, head_mass_kg=0.2)
    measured, notes = example_swing(guess)
    ei = guess.shaft_ei_nm2 * EXAMPLE_ERRORS["ei"]
    assert f"hidden truth: EI {ei:.4g} N m^2 (the guess's 100 +8 %), head 210 g (200 g +5 %), torque gain 1.06" \
        in notes[1]
    assert measured.release_time_s is not None and measured.tip_deflection_m is not None
    assert f"{measured.time_s.size} samples at 1000 Hz" in notes[2] and all("\n" not in n for n in notes)
