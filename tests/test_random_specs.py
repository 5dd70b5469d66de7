"""Random and hostile specs through the API: a SpecError naming the field, or a swing; never another exception."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flexswing as fs
from flexswing.simulator.status import ENERGY_TOLERANCE

pytestmark = pytest.mark.slow   # fuzzing

# Values from everywhere: tiny, huge, negative, subnormal, not numbers at all.
ANY = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([5e-324, 1e-320, 0.0, -0.0, 1e300]),
                st.floats(min_value=1e-3, max_value=1e3), st.text(max_size=3), st.none(), st.booleans())
PLAUSIBLE = {"shaft_ei_nm2": st.floats(1.0, 2000.0), "shaft_mass_kg": st.floats(0.001, 0.3),
             "head_mass_kg": st.floats(0.0, 1.0), "head_radius_m": st.floats(0.0, 0.05),
             "shaft_length_m": st.floats(0.1, 1.5)}


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(field=st.sampled_from(sorted(PLAUSIBLE)), value=ANY)
def test_a_bad_club_field_is_a_spec_error_naming_it(field, value):
    try:
        club = fs.Club(**{field: value})
    except fs.SpecError as exc:
        assert exc.field_name == f"Club.{field}"
        return
    assert math.isfinite(getattr(club, field))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(values=st.fixed_dictionaries(PLAUSIBLE), n_modes=st.integers(1, 4))
def test_every_valid_club_swings_without_an_exception(values, n_modes):
    club = fs.Club(**values)
    try:
        r = fs.simulate(club=club, options=fs.SimulationOptions(n_modes=n_modes, end_time_s=1.0), keep="events")
    except fs.SpecError:   # e.g. the default step is above this club's stability limit: named, not a crash
        return
    assert r.status in set(fs.SwingStatus)
    if r.status is fs.SwingStatus.IMPACT:   # a reported success keeps its energy balance
        assert math.isfinite(r.head_speed_mps) and r.head_speed_mps > 0.0
        assert abs(r.energy_error) <= ENERGY_TOLERANCE


@settings(max_examples=60, deadline=None)
@given(ic=ANY, shaft_mass=ANY)
def test_club_from_moment_of_inertia_checks_every_argument(ic, shaft_mass):
    try:
        club = fs.Club.from_moment_of_inertia(ic, shaft_mass_kg=shaft_mass)
    except fs.SpecError:
        return
    assert club.moment_of_inertia_kgm2 == pytest.approx(float(ic), rel=1e-9)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tmax=st.floats(20.0, 500.0), tu=st.floats(0.06, 0.6), release=st.one_of(st.none(), st.floats(0.0, 0.8)),
       ei=st.floats(1.0, 300.0))
def test_no_event_of_a_reported_swing_comes_after_its_impact(tmax, tu, release, ei):
    """A release after the impact is no release (status never_released); a late theta_im is marked."""
    rule = fs.ReleaseAtZeroCrossing() if release is None else fs.ReleaseAtTime(release)
    try:
        r = fs.simulate(club=fs.Club(shaft_ei_nm2=ei), torque=fs.TrapezoidTorque(tmax, tu, min(0.05, tu)),
                        release=rule, keep="events")
    except fs.SpecError:
        return
    if math.isfinite(r.impact_time_s):
        assert not r.release_time_s > r.impact_time_s
        if r.status is fs.SwingStatus.IMPACT:
            assert math.isfinite(r.release_time_s)
        assert r.theta_im_after_impact == (r.theta_im_time_s > r.impact_time_s)
        assert r.summary()["theta_im_after_impact"] == r.theta_im_after_impact
