"""The delivery at impact (issue 26, item 1) in the batched loop's rows: simulate_many, a sweep's torque rows.

Each row's six keys equal ``simulate(...).delivery.summary()`` of that swing. The impact
figures are :func:`~flexswing.simulator.histories.tip_readouts` of the same impact state;
the largest lag is the most negative tip deflection at the same RK4 steps. Bit equality is
not promised: the loops sum phi(L) . q in their own order (the kernels term by term, numpy's
matmul in BLAS's), at most a rounding per mode apart, so rows are held to 1e-12 relative
(measured: 2e-16).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import flexswing as fs
from flexswing.core.specs import ReleaseAtTime, SimulationOptions
from flexswing.simulator.result import DELIVERY_COLUMNS

RTOL = 1e-12


def _assert_rows_are_simulates(df: pd.DataFrame, results) -> None:
    for k, r in enumerate(results):
        assert df["status"].iloc[k] == r.status.value
        for key, want in r.delivery.summary().items():
            got = float(df[key].iloc[k])
            if want is None:
                assert math.isnan(got), (k, key, got)
            else:
                assert got == pytest.approx(want, rel=RTOL, abs=1e-15), (k, key)


@pytest.mark.parametrize("engine", ["batched", "scalar"])
def test_trapezoid_rows_carry_simulates_delivery_impact_never_released_and_no_impact(engine):
    """A release at 0.4 s comes after a hard swing's impact (never released: the largest lag up to
    the impact, no release-to-impact) but not a soft one's; a 0.15 s run sees no impact."""
    tmax = [60.0, 160.0]
    late = ReleaseAtTime(0.4)
    short = SimulationOptions(end_time_s=0.15)
    for release, options, statuses in ((None, None, {"impact"}), (late, None, {"impact", "never_released"}),
                                        (None, short, {"no_impact"})):
        df = fs.simulate_many(tmax_nm=tmax, tu_s=0.116, release=release, options=options, engine=engine)
        rs = [fs.simulate(torque=fs.TrapezoidTorque(a, 0.116), release=release, options=options) for a in tmax]
        assert set(df["status"]) == statuses
        _assert_rows_are_simulates(df, rs)
        released = df["release_time_s"].notna()
        # the largest lag is before the release (before the impact when never released)
        end = np.where(released, df["release_time_s"], df["impact_time_s"].fillna(np.inf))
        lag_t = df["max_lag_time_s"].to_numpy()
        assert np.all((lag_t[~np.isnan(lag_t)] <= end[~np.isnan(lag_t)]))
        assert df["release_to_impact_s"].to_numpy() == pytest.approx(
            (df["impact_time_s"] - df["release_time_s"]).to_numpy(), nan_ok=True, rel=1e-15)


def test_two_step_rows_carry_simulates_delivery():
    two = [fs.TorqueProfile.two_step(80.0, 140.0, 0.06, 0.12), fs.TorqueProfile.two_step(60.0, 120.0, 0.05, 0.10)]
    df = fs.simulate_many(torques=two)
    assert all(key in df.columns for key in DELIVERY_COLUMNS)
    _assert_rows_are_simulates(df, [fs.simulate(torque=t) for t in two])


def test_an_events_only_result_has_the_largest_lag_of_its_samples():
    """keep='events' keeps no samples, but its loop read the same steps: the same largest lag."""
    steps, events = fs.simulate(), fs.simulate(keep="events")
    assert events.delivery.max_lag_m > 0.05   # the base case lags by some 0.24 m before its release
    for key, want in steps.delivery.summary().items():
        assert events.delivery.summary()[key] == pytest.approx(want, rel=RTOL), key


def test_sweep_rows_carry_the_delivery_of_simulate_many():
    """Grid rows (trapezoid) and point rows (the two-step family) are the batched loop's."""
    df = fs.sweep(grid={"tmax": "5,100", "tu": "0.116"}, progress="none")
    many = fs.simulate_many(tmax_nm=[5.0, 100.0], tu_s=0.116)
    for key in DELIVERY_COLUMNS:
        assert df[key].to_numpy().tobytes() == many[key].to_numpy().tobytes(), key
    assert df["status"].iloc[0] != "impact" and np.isnan(df["lead_deflection_mm"].iloc[0])
    family = fs.TwoStepFamily()
    params = family.sweep_parameters
    values = {q.name: [q.default, q.default] for q in params}
    values[params[0].name] = [0.8 * params[0].default, params[0].default]
    points = fs.sweep(points=values, family=family, progress="none")
    torques = [family.sweep_torque(*(float(values[q.name][k]) for q in params)) for k in range(2)]
    _assert_rows_are_simulates(points, [fs.simulate(torque=t) for t in torques])


def test_a_resume_recomputes_a_chunk_written_without_the_delivery(tmp_path):
    """A folder of a sweep made before the delivery columns: its chunks' columns are not the sweep's,
    so they are computed again, never mixed with new ones."""
    grid = {"tmax": "80,100", "tu": "0.116"}
    first = fs.sweep(grid=grid, out=tmp_path / "s", chunk_size=1, progress="none")
    chunk = tmp_path / "s" / "chunks" / "chunk-000000.parquet"
    table = pq.read_table(chunk)
    old = table.drop_columns(list(DELIVERY_COLUMNS)).replace_schema_metadata(table.schema.metadata)
    pq.write_table(old, chunk)
    again = fs.sweep(grid=grid, out=tmp_path / "s", chunk_size=1, progress="none")
    run = again.attrs["sweep"]["run"]
    assert (run["chunks_computed"], run["chunks_reused"]) == (1, 1)
    for key in DELIVERY_COLUMNS:
        assert again[key].to_numpy().tobytes() == first[key].to_numpy().tobytes(), key
    assert list(pq.read_table(chunk).column_names) == list(table.column_names)
