"""flexswing.core.swingers: a Swinger's checks, its torques at capacity (CapacityFamily) and the peak-torque bound."""

from __future__ import annotations

import dataclasses
import math

import pytest

from flexswing.core.specs import Robot, SpecError
from flexswing.core.swingers import CAPACITY_TU_BOUNDS_S, CapacityFamily, Swinger, check_within_peak
from flexswing.core.torque import TorqueProfile, TrapezoidTorque

TWO_STEP = Swinger(name="two", kind="golfer", peak_torque_nm=120.0, family="two-step", t2_per_t1=1.5,
                   switch_fraction=0.6, ramp_s=0.002)


@pytest.mark.parametrize("field, value, words", [
    ("kind", "android", "'robot' or 'golfer'"),
    ("family", "sine", "'trapezoid' or 'two-step'"),
    ("peak_torque_nm", 0.0, "N m"),
    ("peak_torque_nm", math.nan, "N m"),
    ("peak_torque_nm", "a lot", "N m"),
    ("te_s", CAPACITY_TU_BOUNDS_S[1], "below the longest Tu"),
    ("t2_per_t1", 0.0, ""),
    ("switch_fraction", 1.0, ""),
    ("switch_fraction", 0.0, ""),
    ("ramp_s", 0.5, "s"),
    ("robot", {"arm_length_m": 1.0}, "a Robot"),
    ("name", 5, "a string"),
])
def test_a_bad_field_is_a_spec_error_naming_it(field, value, words):
    with pytest.raises(SpecError) as info:
        Swinger(**{field: value})
    assert info.value.field_name == f"Swinger.{field}" and words in info.value.allowed


def test_the_family_is_spelt_either_way_and_kept_with_an_underscore():
    assert TWO_STEP.family == "two_step" and Swinger(family="two_step").family == "two_step"


def test_plateaus_put_the_peak_on_the_larger_step():
    assert TWO_STEP.plateaus_nm == pytest.approx((80.0, 120.0), rel=1e-15)       # t2 = 1.5 t1 is the peak
    falling = dataclasses.replace(TWO_STEP, t2_per_t1=0.5)
    assert falling.plateaus_nm == pytest.approx((120.0, 60.0), rel=1e-15)       # t1 is the peak
    assert dataclasses.replace(TWO_STEP, t2_per_t1=1.0).plateaus_nm == (120.0, 120.0)


def test_a_trapezoid_at_capacity_is_the_peak_for_tu_and_reads_back():
    s = Swinger(peak_torque_nm=90.0, te_s=0.04)
    family = s.capacity_family()
    assert isinstance(family, CapacityFamily) and family.tu_bounds_s == CAPACITY_TU_BOUNDS_S
    torque = family.build(0.25)
    assert torque == TrapezoidTorque(90.0, 0.25, 0.04) == s.torque_at_capacity(0.25)
    assert family.values_of(torque) == (0.25,)
    with pytest.raises(SpecError, match="at its peak"):   # another height is not this swinger's at capacity
        family.values_of(TrapezoidTorque(80.0, 0.25, 0.04))


def test_a_two_step_at_capacity_switches_at_its_fraction_and_reads_back():
    family = TWO_STEP.capacity_family()
    torque = family.build(0.3)
    assert torque == TorqueProfile.two_step(80.0, 120.0, 0.18, 0.3, 0.002)
    assert max(torque.values_nm) == pytest.approx(120.0, rel=1e-15)
    (tu,) = family.values_of(torque)
    assert tu == pytest.approx(0.3, rel=1e-12)
    with pytest.raises(SpecError):
        family.values_of(TorqueProfile.two_step(80.0, 120.0, 0.10, 0.3, 0.002))   # the switch at a third: not its shape
    with pytest.raises(SpecError):
        family.values_of(TrapezoidTorque(120.0, 0.3, 0.05))


def test_the_durations_allow_the_shape():
    """A trapezoid lasts at least its plateau; a two-step's steps are each at least a ramp long."""
    assert Swinger(te_s=0.1).capacity_family().tu_bounds_s[0] == 0.1
    wide = dataclasses.replace(TWO_STEP, ramp_s=0.05, switch_fraction=0.5)
    low = wide.capacity_family().tu_bounds_s[0]
    assert low == pytest.approx(0.1, rel=1e-5) and low > 0.1
    torque = wide.capacity_family().build(low)   # buildable at its shortest
    assert torque.times_s[-1] == pytest.approx(low + 0.05, rel=1e-12)


def test_capacity_family_summary_names_the_swinger_and_its_bounds():
    d = TWO_STEP.capacity_family().to_dict()
    assert d["name"] == "capacity" and d["swinger"] == "two"
    assert (d["bounds"]["tu_s"]["low"], d["bounds"]["tu_s"]["high"]) == TWO_STEP.capacity_family().tu_bounds_s


def test_check_within_peak_is_either_sign_and_exact_at_the_peak():
    s = Swinger(name="arm", peak_torque_nm=100.0)
    check_within_peak(s, TrapezoidTorque(100.0, 0.1, 0.05))          # at the peak: allowed
    check_within_peak(s, TorqueProfile.two_step(60.0, 100.0, 0.05, 0.1, 0.001))
    for torque in (TrapezoidTorque(100.001, 0.1, 0.05), TorqueProfile.two_step(50.0, 101.0, 0.05, 0.1, 0.001),
                   TorqueProfile.two_step(-150.0, 20.0, 0.05, 0.1, 0.001)):
        with pytest.raises(SpecError, match="swinger arm's peak torque, 100 N m"):
            check_within_peak(s, torque)


def test_to_dict_and_from_dict_round_trip():
    s = dataclasses.replace(TWO_STEP, robot=Robot(arm_length_m=0.6, arm_mass_kg=7.0), source="here")
    d = s.to_dict()
    assert d["robot"]["arm_length_m"] == 0.6 and d["family"] == "two_step"
    assert Swinger.from_dict(d) == s
    with pytest.raises(SpecError, match="a table of the robot's fields"):
        Swinger.from_dict({**d, "robot": 3})
