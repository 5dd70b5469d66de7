"""kinematics: the stick figure's points, by hand for a straight shaft, and against the swing's own head position."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.core import kinematics as K


def _state(theta1: float, theta2: float, q=(0.0, 0.0)) -> np.ndarray:
    """A state vector (theta1, theta2, q..., rates...) with zero rates."""
    n = len(q)
    return np.array([theta1, theta2, *q, 0.0, 0.0, *([0.0] * n), 0.0])


def test_straight_shaft_pointing_up_by_hand():
    robot, club = fs.Robot(), fs.Club()
    modes = fs.uniform_shaft_modes(club, 2)
    x = np.array([0.0, 0.5 * club.shaft_length_m, club.shaft_length_m])
    g = K.stick_geometry(robot, club, modes, _state(0.0, math.pi / 2), x)
    L1, L2, L3, rp = robot.arm_length_m, robot.grip_length_m, club.shaft_length_m, club.head_radius_m
    # arm along X0, grip and shaft along Y0
    assert g["shoulder"] == pytest.approx([0.0, 0.0])
    assert g["wrist"] == pytest.approx([L1, 0.0])
    assert g["shaft_root"] == pytest.approx([L1, L2])
    assert g["shaft"] == pytest.approx(np.array([[L1, L2], [L1, L2 + L3 / 2], [L1, L2 + L3]]))
    assert g["head_centre"] == pytest.approx([L1, L2 + L3 + rp])


def test_straight_shaft_at_general_angles_by_hand():
    robot, club = fs.Robot(arm_length_m=0.5, grip_length_m=0.2), fs.Club()
    modes = fs.uniform_shaft_modes(club, 2)
    th1, th2 = math.pi / 3, 3 * math.pi / 4     # arm at 60 deg, club at 135 deg
    x = np.linspace(0.0, club.shaft_length_m, 5)
    g = K.stick_geometry(robot, club, modes, _state(th1, th2), x)
    c1, s1 = 0.5, math.sqrt(3) / 2
    c2, s2 = -math.sqrt(0.5), math.sqrt(0.5)
    wrist = np.array([0.5 * c1, 0.5 * s1])
    root = wrist + 0.2 * np.array([c2, s2])
    assert g["wrist"] == pytest.approx(wrist)
    assert g["shaft_root"] == pytest.approx(root)
    assert g["shaft"] == pytest.approx(root + x[:, None] * np.array([c2, s2]))
    assert g["head_centre"] == pytest.approx(root + (club.shaft_length_m + club.head_radius_m) * np.array([c2, s2]))


def test_deflection_moves_the_shaft_along_the_normal():
    robot, club = fs.Robot(), fs.Club()
    modes = fs.uniform_shaft_modes(club, 2)
    q = (0.03, -0.01)
    x = np.array([0.0, 0.3, club.shaft_length_m])
    bent = K.stick_geometry(robot, club, modes, _state(0.0, 0.0, q), x)
    straight = K.stick_geometry(robot, club, modes, _state(0.0, 0.0), x)
    # theta2 = 0: the shaft lies along X0 and bends along Y0 by y(x) = q . phi(x)
    y = np.asarray(q) @ modes.shape(x)
    assert bent["shaft"][:, 0] == pytest.approx(straight["shaft"][:, 0])
    assert bent["shaft"][:, 1] - straight["shaft"][:, 1] == pytest.approx(y)
    assert y[0] == pytest.approx(0.0, abs=1e-12)                                # clamped at the root
    assert y[-1] == pytest.approx(np.asarray(q) @ modes.tip_deflection)
    assert bent["head_centre"] - straight["head_centre"] == pytest.approx([0.0, np.asarray(q) @ modes.head_deflection])


def test_rigid_shaft_has_no_deflection():
    robot, club = fs.Robot(), fs.Club()
    modes = fs.uniform_shaft_modes(club, 0)
    state = np.array([0.1, 0.2, 0.0, 0.0, 0.0])
    g = K.stick_geometry(robot, club, modes, state, np.array([0.0, club.shaft_length_m]))
    e2 = np.array([math.cos(0.2), math.sin(0.2)])
    assert g["shaft"][1] - g["shaft"][0] == pytest.approx(club.shaft_length_m * e2)


def test_head_point_at_impact_is_the_swings_head_position(base_rk4):
    frames = K.stick_frames(base_rk4, every_s=0.010, n_points=11)
    impact = [f for f in frames if f["kind"] == "impact"]
    assert len(impact) == 1 and impact[0]["time_s"] == base_rk4.impact_time_s
    assert impact[0]["head_centre"] == pytest.approx(np.array(base_rk4.head_position_m), abs=1e-12)
    assert abs(impact[0]["head_centre"][0]) <= 1e-9    # the head reaches the Y0 axis at impact


def test_sampled_states_every_step_until_impact_then_events(base_rk4):
    sampled = K.sampled_states(base_rk4, 0.010, events=("release", "theta_im", "impact"))
    swing = [s for s in sampled if s[0] == "swing"]
    assert len(swing) == math.ceil(base_rk4.impact_time_s / 0.010)
    times = np.array([t for _, t, _ in swing])
    nearest = [base_rk4.time_s[np.argmin(np.abs(base_rk4.time_s - 0.010 * k))] for k in range(len(swing))]
    assert times == pytest.approx(nearest) and np.all(np.abs(times - 0.010 * np.arange(len(swing))) <= 0.5e-3 + 1e-12)
    assert all(np.array_equal(state, base_rk4.states[np.searchsorted(base_rk4.time_s, t)]) for _, t, state in swing)
    kinds = [k for k, _, _ in sampled[len(swing):]]
    assert kinds[0] == "release" and kinds[-1] == "impact"
    assert sampled[len(swing)][1] == base_rk4.release_time_s


def test_stiffened_frames_are_foreshortened_as_the_model():
    """The stiffened model's stick figure: the head point at impact is the swing's own head
    position (which carries the 1/2 q P q inward shift), and the tip's inward shift is
    1/2 q S(L) q from the modal integral."""
    r = fs.simulate(options=fs.SimulationOptions(shaft_model="stiffened"))
    frames = K.stick_frames(r, every_s=0.010, n_points=11)
    impact = [f for f in frames if f["kind"] == "impact"][0]
    assert impact["head_centre"] == pytest.approx(np.array(r.head_position_m), abs=1e-12)
    modes = fs.uniform_shaft_modes(r.club, 2)
    q = np.array([0.3, -0.02])
    u = K.shortening_m(modes, q, np.array([0.0, r.club.shaft_length_m]))
    assert u[0] == 0.0
    assert u[1] == pytest.approx(0.5 * q @ modes.tip_shortening_per_m @ q, rel=1e-12)
