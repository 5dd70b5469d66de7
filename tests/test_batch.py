"""The batched swing loop (flexswing.simulator.batch, flexswing.core.kernels) against the scalar loop.

Each batched swing must equal ``flexswing.simulate`` of that swing: the same status, the
same events to 1e-12 (the step arithmetic is the scalar loop's, in the same order; only
sine and cosine come from a polynomial within an ulp or two of libm, so the states agree
to ~1e-15 and events to ~1e-15 s), and the planner's calibration built on it must find
the very same posture roots.
"""

from __future__ import annotations


import math

import numpy as np
import pytest

import flexswing
from flexswing.core import kernels as BK
from flexswing.simulator.batch import BATCH_COLUMNS, TORQUE_COLUMNS, batchable, run_batch, run_torques
from flexswing.core.specs import NeverRelease, ReleaseAtTime, SpecError
from flexswing.simulator.swing import PreparedSwing

EVENT_COLUMNS = ("head_speed_mps", "theta_im_rad", "release_time_s", "impact_time_s", "theta_im_time_s")


def _grid(n_side: int):
    tmax, tu = np.meshgrid(np.linspace(0.0, 480.0, n_side), np.linspace(0.05, 0.5, n_side))
    return tmax.ravel(), tu.ravel()


def _assert_same(a, b):
    assert list(a["status"]) == list(b["status"])
    for name in EVENT_COLUMNS:
        x, y = a[name], b[name]
        assert np.array_equal(np.isnan(x), np.isnan(y)), name
        ok = np.isfinite(y)
        assert np.all(np.abs(x[ok] - y[ok]) <= 1e-12 * np.maximum(1.0, np.abs(y[ok]))), name
    ok = np.isfinite(b["energy_error"])
    assert np.array_equal(ok, np.isfinite(a["energy_error"]))
    assert np.allclose(a["energy_error"][ok], b["energy_error"][ok], rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("model, ei, statuses", [
    ("stiffened", 80.0, {"impact", "no_impact"}),
    ("linear", 80.0, {"impact", "never_released", "no_impact"}),
    ("stiffened", 5.0, {"impact", "diverged", "inaccurate", "no_impact"}),
])
def test_batched_swings_equal_the_scalar_loop_swing_by_swing(model, ei, statuses):
    """100 random trapezoids from no torque to 500 N m, Tu 50-500 ms: impacts, no impact,
    never released (linear), and on a very soft shaft diverged and inaccurate swings."""
    prepared = PreparedSwing(club=flexswing.Club(shaft_ei_nm2=ei),
                             options=flexswing.SimulationOptions(shaft_model=model))
    rng = np.random.default_rng(1)
    tmax, tu = rng.uniform(0.0, 500.0, 100), rng.uniform(0.05, 0.5, 100)
    batched = run_batch(prepared, tmax, tu, 0.05, engine="batched")
    scalar = run_batch(prepared, tmax, tu, 0.05, engine="scalar")
    _assert_same(batched, scalar)
    assert statuses <= set(scalar["status"])


def test_one_swing_equals_simulate():
    r = flexswing.simulate(torque=flexswing.TrapezoidTorque(130.0, 0.2, 0.05), keep="events")
    df = flexswing.simulate_many(tmax_nm=130.0, tu_s=0.2, te_s=0.05)
    assert list(df.columns) == list(BATCH_COLUMNS)
    row = df.iloc[0]
    assert row["status"] == r.status.value
    for name in EVENT_COLUMNS + ("ball_speed_mps",):
        assert row[name] == pytest.approx(getattr(r, name), rel=1e-12, abs=1e-15)


def test_histories_on_request():
    df = flexswing.simulate_many(tmax_nm=[100.0, 140.0], tu_s=0.2, keep="steps")
    for row in df.itertuples():
        assert row.result.status.value == row.status
        assert row.result.impact_time_s == pytest.approx(row.impact_time_s, rel=1e-12)
        assert row.result.history("theta1_rad").shape[0] > 100
    assert "result" not in flexswing.simulate_many(tmax_nm=100.0).columns
    with pytest.raises(SpecError, match="keep"):
        flexswing.simulate_many(tmax_nm=100.0, keep="all")


def test_results_do_not_depend_on_threads_lanes_or_neighbours():
    """Each swing's arithmetic is its own lane's: bit for bit whichever swings share the run."""
    prepared = PreparedSwing()
    tmax, tu = _grid(20)
    whole = run_batch(prepared, tmax, tu, 0.05, threads=1)
    two = run_batch(prepared, tmax, tu, 0.05, threads=2)
    part = run_batch(prepared, tmax[37:101], tu[37:101], 0.05, threads=1)
    one = run_batch(prepared, tmax[50:51], tu[50:51], 0.05, threads=1)
    for name in EVENT_COLUMNS:
        assert np.array_equal(whole[name], two[name], equal_nan=True)
        assert np.array_equal(whole[name][37:101], part[name], equal_nan=True)
        assert np.array_equal(whole[name][50:51], one[name], equal_nan=True)


def test_calibration_finds_the_same_roots_as_one_swing_at_a_time(monkeypatch):
    from flexswing.planning import planner

    club = flexswing.Club(shaft_ei_nm2=100.0)
    batched = planner.calibrate.__wrapped__(club)
    monkeypatch.setattr(planner, "scan_errors_batched", lambda *a, **k: None)
    scalar = planner.calibrate.__wrapped__(club)
    key = [(p.tmax_nm, p.tu_s, p.head_speed_mps, p.theta_im_rad, p.rising) for p in scalar.all_roots]
    assert [(p.tmax_nm, p.tu_s, p.head_speed_mps, p.theta_im_rad, p.rising) for p in batched.all_roots] == key
    assert batched.simulations == scalar.simulations


def test_other_mode_counts_and_damping():
    tmax, tu = _grid(5)
    # (each mode count compiles its own loop, some 40 s: one besides the default two is checked)
    for options in (flexswing.SimulationOptions(n_modes=1), flexswing.SimulationOptions(damping_ratio=0.02)):
        prepared = PreparedSwing(options=options)
        _assert_same(run_batch(prepared, tmax, tu, 0.05, engine="batched"),
                     run_batch(prepared, tmax, tu, 0.05, engine="scalar"))


def test_unbatchable_swings_fall_back_and_bad_input_is_refused():
    adaptive = PreparedSwing(method="adaptive")
    assert not batchable(adaptive)
    auto = run_batch(adaptive, [100.0, 150.0], 0.12, 0.05)
    assert list(auto["status"]) == [flexswing.simulate(torque=flexswing.TrapezoidTorque(t, 0.12, 0.05),
                                                       method="adaptive").status.value for t in (100.0, 150.0)]
    with pytest.raises(SpecError, match="batched"):
        run_batch(adaptive, [100.0], 0.12, 0.05, engine="batched")
    with pytest.raises(SpecError, match="torques"):
        run_torques(PreparedSwing(), [flexswing.TrapezoidTorque(), 3.0])
    with pytest.raises(SpecError, match="tu_s"):
        run_batch(PreparedSwing(), [100.0, 100.0], [0.12, 0.01], 0.05)
    with pytest.raises(SpecError, match="tmax_nm"):
        run_batch(PreparedSwing(), [100.0, -1.0], 0.12, 0.05)
    with pytest.raises(SpecError):
        run_batch(PreparedSwing(), [100.0, 120.0], [0.12, 0.13, 0.14], 0.05)
    assert len(run_batch(PreparedSwing(), [], [], 0.05)["status"]) == 0


ROW_FIGURES = ("head_speed_mps", "release_time_s", "impact_time_s", "theta_im_rad", "theta_im_time_s",
               "max_tip_deflection_m", "max_tip_slope_rad", "ball_speed_mps")


def _torques():
    """Trapezoids, rectangles (jumps), two-step torques, a measured table with many knots, one past the end."""
    rng = np.random.default_rng(7)
    out = [flexswing.TrapezoidTorque(130.0, 0.2, 0.05), flexswing.TrapezoidTorque(150.0, 0.1, 0.1),
           flexswing.TrapezoidTorque(40.0, 0.2, 0.05),
           flexswing.TorqueProfile((0.0, 0.0, 0.15, 0.15), (0.0, 120.0, 120.0, 0.0)),
           flexswing.TorqueProfile((0.05, 0.25, 3.0), (0.0, 140.0, 140.0))]
    for _ in range(6):
        first, second = rng.uniform(40.0, 200.0, 2)
        switch = rng.uniform(0.03, 0.15)
        out.append(flexswing.TorqueProfile.two_step(first, second, switch, switch + rng.uniform(0.02, 0.2)))
    times = np.linspace(0.0, 0.3, 40)
    out.append(flexswing.TorqueProfile.from_table(times, 150.0 * np.sin(np.pi * times / 0.3) ** 2))
    return out


@pytest.mark.parametrize("release", [None, ReleaseAtTime(0.09), ReleaseAtTime(0.0), NeverRelease()],
                         ids=["zero-crossing", "at-time", "at-start", "never"])
def test_any_torque_and_release_rule_equal_simulate_swing_by_swing(release):
    """simulate_many(torques=[...]) gives simulate's events, extremes and validity warnings, row by row."""
    club = flexswing.Club(shaft_ei_nm2=800.0)   # the stronger torques bend it beyond the linear model's validated range
    options = flexswing.SimulationOptions(shaft_model="linear")
    torques = _torques()
    assert batchable(PreparedSwing(club=club, release=release, options=options))
    df = flexswing.simulate_many(club=club, torques=torques, release=release, options=options)
    assert list(df.columns) == list(TORQUE_COLUMNS)
    warned = 0
    for row, torque in zip(df.itertuples(), torques):
        r = flexswing.simulate(club=club, torque=torque, release=release, options=options, keep="events")
        assert row.torque is torque
        assert row.status == r.status.value
        for name in ROW_FIGURES:
            want, got = getattr(r, name), getattr(row, name)
            assert math.isnan(want) == math.isnan(got), name
            if math.isfinite(want):
                assert abs(got - want) <= 1e-12 * max(1.0, abs(want)), name
        assert row.energy_error == pytest.approx(r.energy_error, rel=1e-9, abs=1e-15) or math.isnan(r.energy_error)
        assert tuple(row.warnings) == r.warnings
        warned += bool(r.warnings)
    assert warned and warned < len(torques)


def test_trapezoid_rows_carry_the_extremes_and_warnings():
    soft = flexswing.Club(shaft_ei_nm2=40.0)
    options = flexswing.SimulationOptions(shaft_model="linear")
    df = flexswing.simulate_many(club=soft, tmax_nm=[60.0, 200.0], tu_s=0.12, options=options)
    assert list(df.columns) == list(BATCH_COLUMNS)
    for row in df.itertuples():
        r = flexswing.simulate(club=soft, torque=flexswing.TrapezoidTorque(row.tmax_nm, 0.12, 0.05),
                               options=options, keep="events")
        assert row.max_tip_deflection_m == pytest.approx(r.max_tip_deflection_m, rel=1e-12)
        assert row.max_tip_slope_rad == pytest.approx(r.max_tip_slope_rad, rel=1e-12)
        assert tuple(row.warnings) == r.warnings
    # the stiffer the shaft, the smaller its deflection: the extremes are the physics', not a placeholder
    stiff = flexswing.simulate_many(club=flexswing.Club(shaft_ei_nm2=400.0), tmax_nm=[60.0, 200.0], tu_s=0.12,
                                    options=options)
    assert np.all(stiff["max_tip_deflection_m"] < df["max_tip_deflection_m"])
    assert np.all(df["max_tip_deflection_m"].diff().iloc[1:] > 0)   # more torque, more bending


# --- validity (issue 20, item 4) ---------------------------------------------------------------
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tmax=st.lists(st.sampled_from([20.0, 100.0, 3000.0]) | st.floats(20.0, 3000.0), min_size=1, max_size=3),
       tu=st.floats(0.06, 0.5), ei=st.sampled_from([40.0, 80.0, 300.0]), torques=st.booleans())
@example(tmax=[3000.0, 60.0], tu=0.3, ei=80.0, torques=False)
@example(tmax=[3000.0, 60.0], tu=0.3, ei=80.0, torques=True)
def test_simulate_many_never_drops_a_warning_simulate_gives(tmax, tu, ei, torques):
    """Each simulate_many row (trapezoids or torque profiles) warns exactly as simulate of that swing."""
    club = flexswing.Club(shaft_ei_nm2=ei)
    trapezoids = [flexswing.TrapezoidTorque(t, tu) for t in tmax]
    df = (flexswing.simulate_many(club, torques=[t.profile() for t in trapezoids]) if torques
          else flexswing.simulate_many(club, tmax_nm=tmax, tu_s=tu))
    for k, torque in enumerate(trapezoids):
        r = flexswing.simulate(club, torque)
        assert tuple(df["warnings"].iloc[k]) == r.warnings, (torque, r.warnings)


def test_torques_that_are_not_a_sequence_are_a_spec_error():
    for value in (5, 1.5, "two-step", {"a": 1}, True):
        with pytest.raises(SpecError) as err:
            flexswing.simulate_many(torques=value)
        assert err.value.field_name == "torques"


def test_rows_carry_the_ball_speed_of_their_options_cor_and_none_without_impact():
    from flexswing.core.impact import ball_speed_mps

    options = flexswing.SimulationOptions(shaft_model="linear", cor=0.6, end_time_s=0.3)
    df = flexswing.simulate_many(tmax_nm=[5.0, 150.0], tu_s=0.2, options=options)
    assert list(df.columns)[-1] == "ball_speed_mps"
    slow, fast = df.itertuples()
    assert slow.status != "impact" and math.isnan(slow.head_speed_mps) and math.isnan(slow.ball_speed_mps)
    assert fast.status == "impact"
    assert fast.ball_speed_mps == ball_speed_mps(fast.head_speed_mps, 0.2, 0.6)
