"""The shoulder torque as a piecewise-linear profile: the trapezoid is one constructor."""

from __future__ import annotations

import numpy as np
import pytest

import flexswing as fs


def _trapezoid(t, tmax, tu, te):
    """The paper's trapezoid written out (the formula the profile replaced)."""
    r = 0.5 * (tu - te)
    if t <= 0.0 or t >= tu:
        return 0.0
    if t < r:
        return tmax * t / r
    if t <= r + te:
        return tmax
    return tmax * (tu - t) / r


@pytest.mark.parametrize("tmax, tu, te", [(100.0, 0.116, 0.05), (81.9, 0.33022, 0.05), (150.0, 0.05, 0.05),
                                          (40.0, 0.3, 0.0)])
def test_trapezoid_profile_is_the_trapezoid(tmax, tu, te):
    torque = fs.TrapezoidTorque(tmax, tu, te)
    ts = np.concatenate([np.linspace(-0.01, tu + 0.01, 2001), torque.corner_times_s, [0.0]])
    for t in ts:
        # The falling ramp is evaluated from its own knots: equal to rounding (1e-15 of Tmax).
        assert torque(t) == pytest.approx(_trapezoid(t, tmax, tu, te), abs=1e-13 * tmax)
    assert fs.TorqueProfile.trapezoid(tmax, tu, te) == torque.profile()


def test_a_trapezoid_profile_swings_like_the_trapezoid(base_rk4):
    r = fs.simulate(torque=fs.TrapezoidTorque().profile(), options=fs.SimulationOptions(shaft_model="linear"))
    assert r.head_speed_mps == base_rk4.head_speed_mps
    assert r.release_time_s == base_rk4.release_time_s


def test_two_step_and_table_profiles():
    two = fs.TorqueProfile.two_step(120.0, 60.0, 0.08, 0.2)   # 1 ms ramps
    assert two(0.04) == 120.0 and two(0.0805) == pytest.approx(90.0) and two(0.1) == 60.0 and two(0.2) == 60.0
    assert two(0.0) == 0.0 and two(0.201) == 0.0 and two(0.0005) == pytest.approx(60.0)
    table = fs.TorqueProfile.from_table([0.0, 0.1, 0.2], [0.0, 50.0, 0.0])
    assert table(0.05) == pytest.approx(25.0) and table(0.15) == pytest.approx(25.0)
    # The integrator steps onto every knot, so a two-step torque's work is exact to RK4's order.
    # The paper's model: this 120 N m pulse bends the shaft to 0.3 m at the tip, beyond the
    # stiffened model's range (its truncated mass matrix loses definiteness: it diverges).
    linear = fs.SimulationOptions(shaft_model="linear")
    r = fs.simulate(torque=two, release=fs.ReleaseAtTime(0.25), options=linear)
    assert r.status is fs.SwingStatus.IMPACT
    ref = fs.simulate(torque=two, release=fs.ReleaseAtTime(0.25), method="adaptive", options=linear)
    # The work done once the torque is off (t = 0.201 s), from each run's dense output:
    # RK4 at 1 ms against DOP853 at 1e-11, measured 1e-7 relative; 1e-6 asserted.
    assert r.at(0.21)[-1] == pytest.approx(ref.at(0.21)[-1], rel=1e-6)


@pytest.mark.parametrize("times, values, field", [
    ((0.0, 0.2, 0.1), (0.0, 1.0, 0.0), "TorqueProfile.times_s[2]"),
    ((0.0,), (0.0,), "TorqueProfile.times_s"),
    ((0.0, 0.1), (0.0, 1e9), "TorqueProfile.values_nm[1]"),
    ((0.0, float("nan")), (0.0, 1.0), "TorqueProfile.times_s[1]"),
])
def test_bad_profiles_name_the_entry(times, values, field):
    with pytest.raises(fs.SpecError) as info:
        fs.TorqueProfile(times, values)
    assert info.value.field_name == field


def test_family_names_its_parameters():
    fam = fs.TrapezoidFamily(te_s=0.05)
    names = [p.name for p in fam.parameters]
    assert names == ["tmax_nm", "tu_s"] and fam.parameters[1].low == 0.05
    assert fam.build(80.0, 0.3) == fs.TrapezoidTorque(80.0, 0.3, 0.05)


def test_trapezoid_family_round_trips_its_torque_and_its_json():
    fam = fs.TrapezoidFamily(te_s=0.05, tmax_bounds_nm=(30.0, 300.0))
    tq = fam.build(80.0, 0.3)
    assert fam.values_of(tq) == (80.0, 0.3) and fam.named((80.0, 0.3)) == {"tmax_nm": 80.0, "tu_s": 0.3}
    # The planners work in N m and ms; the trapezoid's working vector is (Tmax, Tu * 1000) exactly.
    x = fam.working((80.0, 0.3))
    assert list(x) == [80.0, 0.3 * 1e3] and fam.values_at(x) == (80.0, x[1] * 1e-3)
    lo, hi = fam.working_bounds()
    assert list(lo) == [30.0, 0.05 * 1e3] and list(hi) == [300.0, 0.6 * 1e3]
    assert fam.working_steps() == (0.25, 0.25)
    assert fs.TorqueFamily.from_dict(fam.to_dict()) == fam
    with pytest.raises(fs.SpecError, match="te_s = 0.05"):
        fam.values_of(fs.TrapezoidTorque(80.0, 0.3, 0.06))


def test_two_step_family_names_bounds_and_fixes_its_parameters():
    fam = fs.TwoStepFamily(t2_bounds_nm=(40.0, 40.0), switch_bounds_s=(0.08, 0.08))
    assert [p.name for p in fam.parameters] == ["t1_nm", "t2_nm", "switch_s", "tu_s", "ramp_s"]
    assert [p.name for p in fam.free] == ["t1_nm", "tu_s"]          # the ramp is fixed by default
    tq = fam.build(120.0, 40.0, 0.08, 0.2, 1e-3)
    assert tq == fs.TorqueProfile.two_step(120.0, 40.0, 0.08, 0.2)
    assert tq(0.05) == 120.0 and tq(0.15) == 40.0 and tq(0.25) == 0.0
    assert fam.values_of(tq) == (120.0, 40.0, 0.08, 0.2, 1e-3)
    x = fam.working(fam.values_of(tq))
    assert list(x) == [120.0, 0.2 * 1e3]
    assert fam.values_at(x) == (120.0, 40.0, 0.08, x[1] * 1e-3, 1e-3)   # fixed ones at their bound
    assert fs.TorqueFamily.from_dict(fam.to_dict()) == fam
    with pytest.raises(fs.SpecError, match="two-step"):
        fam.values_of(fs.TrapezoidTorque())
    with pytest.raises(fs.SpecError, match="TwoStepFamily.tu_bounds_s"):
        fs.TwoStepFamily(tu_bounds_s=(0.3, 0.2))
    with pytest.raises(fs.SpecError, match="family.name"):
        fs.TorqueFamily.from_dict({"name": "sine"})


def test_a_family_gives_a_sweep_its_parameters_and_their_defaults():
    """What a sweep grids: the trapezoid's Tmax, Tu and its plateau; a two-step's five; each with the value a
    sweep takes when it does not sweep it (a fixed one at its bound, a default clipped to the bounds)."""
    trap = fs.TrapezoidFamily(te_s=0.06)
    assert [p.name for p in trap.sweep_parameters] == ["tmax_nm", "tu_s", "te_s"]
    assert [p.sweep_default for p in trap.sweep_parameters] == [100.0, 0.116, 0.06]
    assert trap.sweep_torque(90.0, 0.2, 0.04) == fs.TrapezoidTorque(90.0, 0.2, 0.04)
    two = fs.TwoStepFamily(tu_bounds_s=(0.01, 0.1), switch_bounds_s=(0.03, 0.03))
    assert [p.sweep_default for p in two.sweep_parameters] == [100.0, 100.0, 0.03, 0.1, 0.001]
    assert two.sweep_torque(80.0, 40.0, 0.03, 0.1, 0.001) == fs.TorqueProfile.two_step(80.0, 40.0, 0.03, 0.1)
    from flexswing.core.torque import Parameter

    assert Parameter("x_s", "s", 0.0, 2.0).sweep_default == 1.0             # no default: the middle
