"""flexswing.sweeps.chunks: a chunk's rows are a pure function of the chunk, equal to flexswing.simulate swing by swing."""

from __future__ import annotations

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
