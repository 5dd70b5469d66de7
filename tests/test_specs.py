"""Specs: validation messages, from_dict, the club's moment of inertia, immutability."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

import flexswing as fs
from flexswing.core.specs import release_from_text

# (constructor, field named in the error, offending value, text of the allowed range)
BAD_VALUES = [
    (lambda: fs.Club(shaft_ei_nm2=-1), "Club.shaft_ei_nm2", -1, "[1, 100000] N m^2"),
    (lambda: fs.Club(shaft_length_m=0.0), "Club.shaft_length_m", 0.0, "[0.1, 3] m"),
    (lambda: fs.Club(head_mass_kg=math.nan), "Club.head_mass_kg", None, "[0, 5] kg"),
    (lambda: fs.Club(head_inertia_kgm2=-1e-3), "Club.head_inertia_kgm2", -1e-3, "[0, 1] kg m^2"),
    (lambda: fs.TrapezoidTorque(tu_s=0.01, te_s=0.05), "TrapezoidTorque.tu_s", 0.01, "[0.05, 5] s"),
    (lambda: fs.TrapezoidTorque(tmax_nm=-5.0), "TrapezoidTorque.tmax_nm", -5.0, "[0, 5000] N m"),
    (lambda: fs.TrapezoidTorque(tmax_nm="abc"), "TrapezoidTorque.tmax_nm", "abc", "[0, 5000] N m"),
    (lambda: fs.SimulationOptions(n_modes=7), "SimulationOptions.n_modes", 7, "an integer in [0, 6]"),
    (lambda: fs.SimulationOptions(n_modes=1.5), "SimulationOptions.n_modes", 1.5, "an integer in [0, 6]"),
    (lambda: fs.SimulationOptions(n_modes=True), "SimulationOptions.n_modes", True, "an integer in [0, 6]"),
    (lambda: fs.SimulationOptions(dt_s=0.1), "SimulationOptions.dt_s", 0.1, "[1e-07, 0.01] s"),
    (lambda: fs.SimulationOptions(end_time_s=0.0), "SimulationOptions.end_time_s", 0.0, "(0, 20] s"),
    (lambda: fs.SimulationOptions(initial_shaft="bent"), "SimulationOptions.initial_shaft", "bent",
     "'straight' or 'static'"),
    (lambda: fs.Robot(plane_tilt_rad=3), "Robot.plane_tilt_rad", 3, "[0, 1.5708] rad"),
    (lambda: fs.Robot(arm_length_m=0.0), "Robot.arm_length_m", 0.0, "(0, 5]"),
    (lambda: fs.Robot(gravity_mps2=math.inf), "Robot.gravity_mps2", math.inf, "[0, 100] m/s^2"),
    (lambda: fs.ReleaseAtTime(-0.1), "ReleaseAtTime.time_s", -0.1, "[0, 10] s"),
    (lambda: fs.ReleaseAtZeroCrossing("foot"), "ReleaseAtZeroCrossing.signal", "foot", "'tip' or 'head'"),
]


@pytest.mark.parametrize("build, field, value, allowed", BAD_VALUES, ids=[b[1] + "=" + repr(b[2]) for b in BAD_VALUES])
def test_bad_values_are_rejected_with_field_value_and_range(build, field, value, allowed):
    with pytest.raises(fs.SpecError) as info:
        build()
    err = info.value
    msg = str(err)
    assert err.field_name == field and field in msg
    assert allowed in msg and err.allowed.startswith(allowed)
    if value is not None:        # NaN != NaN: checked by its text below
        assert err.value == value and repr(value) in msg
    else:
        assert "nan" in msg
    assert isinstance(err, ValueError)


def test_boundary_values_are_accepted():
    # The closed ends of the ranges are allowed: a massless head, a rectangular pulse
    # (Tu = Te), a horizontal swing plane, the most modes.
    assert fs.Club(head_mass_kg=0.0, head_radius_m=0.0).head_inertia_kgm2 == 0.0
    pulse = fs.TrapezoidTorque(tu_s=0.05, te_s=0.05)
    assert pulse(0.0) == 0.0 and pulse(0.025) == pulse.tmax_nm and pulse(0.05) == 0.0
    assert fs.Robot(plane_tilt_rad=0.0).in_plane_gravity_mps2 == 0.0
    assert fs.SimulationOptions(n_modes=6).n_modes == 6
    opts = fs.SimulationOptions(n_modes=2.0)
    assert opts.n_modes == 2 and isinstance(opts.n_modes, int)


def test_trapezoid_shape():
    tq = fs.TrapezoidTorque(tmax_nm=100.0, tu_s=0.116, te_s=0.05)
    r = 0.033
    assert tq.ramp_s == pytest.approx(r, abs=1e-15)
    assert tq.corner_times_s == pytest.approx((r, r + 0.05, 0.116), abs=1e-15)
    # Linear ramps of slope Tmax / ramp, plateau Tmax, zero outside (0, Tu).
    assert tq(r / 2) == pytest.approx(50.0, rel=1e-14)
    assert tq(0.116 - r / 4) == pytest.approx(25.0, rel=1e-12)
    assert tq(0.06) == 100.0 and tq(-0.01) == 0.0 and tq(0.2) == 0.0
    # Impulse = Tmax (Tu + Te) / 2.
    # Gauss-Kronrod, split at the corners, is exact for a piecewise-linear integrand.
    impulse = sum(quad(tq, a, b)[0] for a, b in zip((0.0,) + tq.corner_times_s, tq.corner_times_s))
    assert impulse == pytest.approx(100.0 * (0.116 + 0.05) / 2, rel=1e-12)


@pytest.mark.parametrize("cls", [fs.Robot, fs.Club, fs.TrapezoidTorque, fs.SimulationOptions])
def test_from_dict_rejects_unknown_keys_and_round_trips(cls):
    spec = cls()
    data = dataclasses.asdict(spec)
    assert cls.from_dict(data) == spec
    with pytest.raises(fs.SpecError) as info:
        cls.from_dict({**data, "speed_typo": 3.0})
    assert "speed_typo" in str(info.value)
    assert info.value.field_name == f"{cls.__name__}.speed_typo"
    # The message lists the valid keys.
    for name in list(data)[:3]:
        assert name in str(info.value)


def test_club_moment_of_inertia_definition():
    """Ic about the shaft's grip end O': rod M3 L^2/3, head by parallel axes, solid-sphere Ip."""
    c = fs.Club(shaft_length_m=1.05, shaft_mass_kg=0.1, head_mass_kg=0.23, head_radius_m=0.03)
    ip = 0.4 * 0.23 * 0.03**2
    assert c.head_inertia_kgm2 == pytest.approx(ip, rel=1e-15)
    expected = 0.1 * 1.05**2 / 3 + 0.23 * (1.05 + 0.03) ** 2 + ip
    assert c.moment_of_inertia_kgm2 == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize("shaft_kg, head_kg", [(0.075, 0.20), (0.12, 0.25), (0.09, 0.0)])
def test_club_from_moment_of_inertia_round_trips(shaft_kg, head_kg):
    c = fs.Club(shaft_mass_kg=shaft_kg, head_mass_kg=head_kg)
    back = fs.Club.from_moment_of_inertia(c.moment_of_inertia_kgm2, shaft_mass_kg=shaft_kg)
    # A linear solve for Mp: exact to rounding (1e-16); 1e-12 asserted.
    assert back.head_mass_kg == pytest.approx(head_kg, abs=1e-12)
    assert back.moment_of_inertia_kgm2 == pytest.approx(c.moment_of_inertia_kgm2, rel=1e-14)


@pytest.mark.parametrize("ic", [0.01, 8.0])
def test_club_from_moment_of_inertia_rejects_impossible(ic):
    # 0.01 kg m^2 is below the bare 0.075 kg shaft's 0.025; 8 needs a head over 5 kg.
    with pytest.raises(fs.SpecError) as info:
        fs.Club.from_moment_of_inertia(ic, shaft_mass_kg=0.075)
    msg = str(info.value)
    assert "moment_of_inertia_kgm2" in msg and repr(ic) in msg and "[0.025, 5.279]" in msg


def test_release_from_text():
    assert release_from_text("zero") == fs.ReleaseAtZeroCrossing(fs.DeflectionSignal.TIP)
    assert release_from_text("zero-head").signal is fs.DeflectionSignal.HEAD
    assert release_from_text("never") == fs.NeverRelease()
    assert release_from_text(" 0.12 ") == fs.ReleaseAtTime(0.12)
    with pytest.raises(fs.SpecError) as info:
        release_from_text("soon")
    assert "soon" in str(info.value)


@pytest.mark.parametrize("spec, field", [
    (fs.Robot(), "arm_length_m"), (fs.Club(), "shaft_ei_nm2"), (fs.TrapezoidTorque(), "tmax_nm"),
    (fs.SimulationOptions(), "dt_s"), (fs.ReleaseAtTime(0.1), "time_s"), (fs.ReleaseAtZeroCrossing(), "signal"),
])
def test_specs_are_frozen(spec, field):
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(spec, field, getattr(spec, field))


def test_results_are_immutable(base_rk4):
    r = base_rk4
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.status = fs.SwingStatus.DIVERGED
    for name, arr in r.histories.items():
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError):
            arr[0] = 0.0
    for arr in (r.time_s, r.states, r.wrist_locked):
        assert not arr.flags.writeable
    for ev in r.events.values():
        assert not ev.state.flags.writeable
    with pytest.raises(TypeError):
        r.histories["theta1_rad"] = np.zeros(3)
    with pytest.raises(TypeError):
        r.events["release"] = None


def test_a_run_longer_than_the_step_budget_is_refused():
    # The history lives in memory: end_time / dt is bounded (2e6 steps) with a clear range.
    with pytest.raises(fs.SpecError) as err:
        fs.SimulationOptions(dt_s=1e-7, end_time_s=1.5)
    assert "dt_s" in str(err.value) and "7.5e-07" in str(err.value)
    assert fs.SimulationOptions(dt_s=1e-6, end_time_s=1.5).dt_s == 1e-6
