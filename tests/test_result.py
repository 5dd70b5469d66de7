"""SwingResult stands alone: JSON round trip, dense output from the step's interpolant, what is kept."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import flexswing as fs


def test_json_round_trip_rebuilds_the_result(base_rk4, tmp_path):
    path = tmp_path / "swing.json"
    base_rk4.to_json(path, include_histories=True)
    back = fs.SwingResult.from_json(path)
    assert back.summary() == base_rk4.summary()
    assert back.status is base_rk4.status and back.message == base_rk4.message
    assert back.integrator == base_rk4.integrator and back.torque == base_rk4.torque
    assert back.club == base_rk4.club and back.release == base_rk4.release and back.options == base_rk4.options
    for name, ev in base_rk4.events.items():
        assert back.events[name].time_s == ev.time_s
        np.testing.assert_array_equal(back.events[name].state, ev.state)
    assert set(back.histories) == set(base_rk4.histories)
    for name, values in base_rk4.histories.items():
        np.testing.assert_array_equal(back.histories[name], values)
    # Dense output survives too: identical states between the samples.
    ts = np.linspace(0.0, base_rk4.time_s[-1], 57)
    np.testing.assert_array_equal(back.at(ts), base_rk4.at(ts))
    # Plain JSON: no NaN tokens (a swing without theta_im writes null).
    never = fs.simulate(release=fs.NeverRelease())
    text = json.dumps(never.to_dict())
    assert "NaN" not in text and json.loads(text)["theta_im_rad"] is None
    assert math.isnan(fs.SwingResult.from_dict(json.loads(text)).theta_im_rad)


def test_torque_profile_round_trips(tmp_path):
    profile = fs.TorqueProfile.two_step(120.0, 60.0, 0.08, 0.2)
    r = fs.simulate(torque=profile, release=fs.ReleaseAtTime(0.15))
    back = fs.SwingResult.from_dict(json.loads(json.dumps(r.to_dict())))
    assert back.torque == profile


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_dense_output_is_the_steps_interpolant(method, base_rk4, base_adaptive):
    """At every sample the interpolant gives the recorded state; between samples it is
    4th-order (RK4, Hermite) or 7th-order (DOP853) accurate: against DOP853's own states
    at 1e-11 the RK4 interpolant is off by at most ~1e-4 rad (its step error), DOP853's
    interpolant by < 1e-8."""
    r = base_rk4 if method == "rk4" else base_adaptive
    np.testing.assert_allclose(r.at(r.time_s[:-1]), r.states[:-1], rtol=0, atol=1e-14)
    ts = 0.5 * (base_adaptive.time_s[1:] + base_adaptive.time_s[:-1])[::7]
    ts = ts[ts < min(base_rk4.time_s[-1], base_adaptive.time_s[-1])]
    ref = base_adaptive.at(ts)
    mid = fs.simulate(method="adaptive", integrator=fs.DOP853(rtol=1e-12, atol=1e-12),
                      options=fs.SimulationOptions(shaft_model="linear")).at(ts)
    assert np.abs(ref - mid)[:, :2].max() < 1e-8
    assert np.abs(base_rk4.at(ts) - ref)[:, :2].max() < 2e-3
    assert r.state_names()[0] == "theta1_rad" and len(r.state_names()) == r.states.shape[1]
    with pytest.raises(ValueError, match="outside"):
        r.at(r.time_s[-1] + 1.0)


def test_keep_events_only_same_events_no_histories(base_rk4):
    lean = fs.simulate(keep="events", options=fs.SimulationOptions(shaft_model="linear"))
    for name, ev in base_rk4.events.items():
        assert lean.events[name].time_s == ev.time_s
    assert lean.head_speed_mps == base_rk4.head_speed_mps
    assert dict(lean.histories) == {} and lean.dense is None
    with pytest.raises(KeyError, match="events only"):
        lean.history("head_speed_mps")
    assert lean.max_tip_deflection_m == base_rk4.max_tip_deflection_m  # tracked in the loop, kept either way
    with pytest.raises(ValueError, match="events only"):
        lean.at(0.1)
    with pytest.raises(fs.SpecError) as info:
        fs.simulate(keep="some")
    assert info.value.field_name == "keep" and "'events'" in str(info.value)


def test_validity_fields_round_trip_and_match_the_histories():
    """max_tip_deflection_m / max_tip_slope_rad are the largest |phi(L) q| and |phi'(L) q| over
    the samples up to and including the impact state; they and the warnings survive JSON."""
    r = fs.simulate(options=fs.SimulationOptions(shaft_model="stiffened"))
    t, h = r.time_s, r.histories
    before = t < r.impact_time_s
    tip = np.abs(h["tip_deflection_m"][before]).max()
    impact_q = r.events["impact"].state[2:4]
    modes = fs.uniform_shaft_modes(r.club, 2)
    tip = max(tip, abs(impact_q @ modes.tip_deflection))
    q = r.states[:, 2:4][before]
    slope = max(np.abs(q @ modes.tip_slope_per_m).max(), abs(impact_q @ modes.tip_slope_per_m))
    assert r.max_tip_deflection_m == pytest.approx(tip, rel=1e-12)
    assert r.max_tip_slope_rad == pytest.approx(slope, rel=1e-12)
    assert r.warnings and "tip deflection" in r.warnings[0]    # the base case bends the tip 0.24 m
    data = json.loads(json.dumps(r.summary()))
    assert data["max_tip_deflection_m"] == r.max_tip_deflection_m and data["warnings"] == list(r.warnings)
    assert data["shaft_model"] == "stiffened"
    back = fs.SwingResult.from_dict(json.loads(json.dumps(r.to_dict())))
    assert back.max_tip_slope_rad == r.max_tip_slope_rad and back.warnings == r.warnings
    calm = fs.simulate(club=fs.Club(shaft_ei_nm2=100.0), torque=fs.TrapezoidTorque(81.9, 0.33022))
    assert calm.warnings == () and json.loads(json.dumps(calm.summary()))["warnings"] == []
