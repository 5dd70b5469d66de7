"""flexswing.sweeps.chunks: a chunk's rows are a pure function of the chunk, equal to flexswing.simulate swing by swing."""

from __future__ import annotations

import pickle

import numpy as np
import pandas as pd
import pytest

import flexswing as fs
from flexswing.sweeps.chunks import TorqueChunk, compute_chunk, normalized_frame
from flexswing.sweeps.designs import GRID_COLUMNS
from flexswing.sweeps.work import prepare_sweep

from test_sweeps import GRID, _same_bits


def test_a_torque_chunk_is_its_swings_simulated_one_by_one():
    work = prepare_sweep(grid=GRID, chunk_size=4)
    chunk = work.chunks[1]
    assert isinstance(chunk, TorqueChunk) and (chunk.index, chunk.first, chunk.rows) == (1, 4, 4)
    frame, stats = compute_chunk(chunk)
    assert list(frame.columns) == list(GRID_COLUMNS)
    assert frame["swing"].tolist() == [4, 5, 6, 7]
    assert (stats["index"], stats["rows"], stats["swings"]) == (1, 4, 4) and stats["seconds"] > 0.0
    for k in range(4):
        r = fs.simulate(torque=fs.TrapezoidTorque(chunk.tmax_nm[k], chunk.tu_s[k], chunk.te_s[k]))
        assert frame["status"].iloc[k] == r.status.value
        assert frame["head_speed_mps"].iloc[k] == pytest.approx(r.head_speed_mps, rel=1e-9)
        assert frame["impact_time_s"].iloc[k] == pytest.approx(r.impact_time_s, rel=1e-9)
    again, _ = compute_chunk(chunk, threads=1)      # the threads change the time, not the bits
    _same_bits(again, frame)
    with pytest.raises(TypeError, match="not a sweep chunk"):
        compute_chunk("chunk 1")


def test_normalized_frame_orders_the_columns_and_fixes_their_dtypes():
    raw = pd.DataFrame({"swing": [1.0, 2.0], "status": [1, 2], "tmax_nm": [80, 100], "extra": [0, 0]})
    out = normalized_frame(raw, ("tmax_nm", "status", "swing"))
    assert list(out.columns) == ["tmax_nm", "status", "swing"]
    assert out["tmax_nm"].dtype == np.float64 and out["swing"].dtype == np.int64
    assert out["status"].tolist() == ["1", "2"]


def test_a_two_step_sweep_is_its_torques_simulated_one_by_one():
    """A family's rows: each swing's torque is family.sweep_torque(its values), run batched; each row equals
    simulate of that torque (head speed to 1e-12), the values not swept at the family's defaults."""
    family = fs.TwoStepFamily(ramp_bounds_s=(0.001, 0.004))
    work = prepare_sweep(grid={"t1": "80:120:20", "t2_nm": [40.0, 60.0], "ramp": [0.002]}, family=family,
                         chunk_size=4)
    names = ("t1_nm", "t2_nm", "switch_s", "tu_s", "ramp_s")
    assert work.columns[:5] == names and work.columns[5:] == GRID_COLUMNS[3:]
    frames = [compute_chunk(chunk)[0] for chunk in work.chunks]
    _same_bits(compute_chunk(pickle.loads(pickle.dumps(work.chunks[1])))[0], frames[1])   # as a Dask task gets it
    frame = pd.concat(frames, ignore_index=True)
    assert frame["t1_nm"].tolist() == [80.0, 80.0, 100.0, 100.0, 120.0, 120.0]     # t1-major, as the grid
    assert frame["t2_nm"].tolist() == [40.0, 60.0] * 3
    assert set(frame["switch_s"]) == {0.058} and set(frame["tu_s"]) == {0.116}     # the defaults: Tu / 2, Tu
    assert set(frame["ramp_s"]) == {0.002} and frame["swing"].tolist() == list(range(6))
    for k, row in frame.iterrows():
        torque = family.build(*(row[c] for c in names))
        r = fs.simulate(torque=torque)
        assert row["status"] == r.status.value == "impact"
        assert row["head_speed_mps"] == pytest.approx(r.head_speed_mps, rel=1e-12)
        assert row["impact_time_s"] == pytest.approx(r.impact_time_s, rel=1e-9)
        assert row["max_tip_deflection_m"] == pytest.approx(r.max_tip_deflection_m, rel=1e-9)
        assert row["warnings"] == "; ".join(r.warnings)
    # more torque, more speed: the physics, not just agreement
    hv = frame["head_speed_mps"].to_numpy().reshape(3, 2)
    assert np.all(np.diff(hv, axis=0) > 0.0) and np.all(np.diff(hv, axis=1) > 0.0)
