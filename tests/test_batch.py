"""The batched swing loop (flexswing.simulator.batch, flexswing.core.kernels) against the scalar loop.

Each batched swing must equal ``flexswing.simulate`` of that swing: the same status, the
same events to 1e-12 (the step arithmetic is the scalar loop's, in the same order; only
sine and cosine come from a polynomial within an ulp or two of libm, so the states agree
to ~1e-15 and events to ~1e-15 s), and the planner's calibration built on it must find
the very same posture roots.
"""

from __future__ import annotations


import numpy as np
import pytest

import flexswing
from flexswing.simulator.batch import BATCH_COLUMNS, batchable, run_batch
from flexswing.core.specs import ReleaseAtTime, SpecError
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
    for name in EVENT_COLUMNS:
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
    timed = PreparedSwing(release=ReleaseAtTime(0.1))
    assert not batchable(timed)
    auto = run_batch(timed, [100.0, 150.0], 0.12, 0.05)
    assert list(auto["status"]) == [flexswing.simulate(torque=flexswing.TrapezoidTorque(t, 0.12, 0.05),
                                                       release=ReleaseAtTime(0.1)).status.value
                                    for t in (100.0, 150.0)]
    with pytest.raises(SpecError, match="batched"):
        run_batch(timed, [100.0], 0.12, 0.05, engine="batched")
    with pytest.raises(SpecError, match="tu_s"):
        run_batch(PreparedSwing(), [100.0, 100.0], [0.12, 0.01], 0.05)
    with pytest.raises(SpecError, match="tmax_nm"):
        run_batch(PreparedSwing(), [100.0, -1.0], 0.12, 0.05)
    with pytest.raises(SpecError):
        run_batch(PreparedSwing(), [100.0, 120.0], [0.12, 0.13, 0.14], 0.05)
    assert len(run_batch(PreparedSwing(), [], [], 0.05)["status"]) == 0
