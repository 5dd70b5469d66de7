"""flexswing.sweeps.work: a sweep's work checked up front, cut into deterministic chunks, its inputs digested."""

from __future__ import annotations

import numpy as np
import pytest

import flexswing as fs
from flexswing.sweeps.designs import GRID_COLUMNS, SweepError
from flexswing.sweeps.work import prepare_sweep

from test_sweeps import GRID


def test_a_grid_is_cut_into_chunks_in_order():
    work = prepare_sweep(grid=GRID, chunk_size=4)
    assert (work.kind, work.rows, work.unit, work.columns) == ("torques", 9, "swings", GRID_COLUMNS)
    assert [(c.index, c.first, c.rows) for c in work.chunks] == [(0, 0, 4), (1, 4, 4), (2, 8, 1)]
    tmax = np.concatenate([c.tmax_nm for c in work.chunks])
    assert tmax.tolist() == [80.0] * 3 + [100.0] * 3 + [120.0] * 3      # tmax-major, as the rows
    assert work.inputs["swings"] == 9 and work.inputs["chunk_size"] == 4
    assert work.describe_chunk({"index": 2, "rows": 1}) == "1 swings"


def test_the_digest_covers_the_inputs_and_nothing_else():
    work = prepare_sweep(grid=GRID, chunk_size=4)
    assert len(work.digest) == 64 and int(work.digest, 16) >= 0
    assert prepare_sweep(grid=GRID, chunk_size=4).digest == work.digest                        # deterministic
    assert prepare_sweep(grid=GRID, chunk_size=3).digest != work.digest                        # another cut
    assert prepare_sweep(grid=GRID, chunk_size=4, club=fs.Club(shaft_ei_nm2=90.0)).digest != work.digest
    assert prepare_sweep(grid={"tu": "0.2:0.3:0.05", "tmax": "80:120:20"}, chunk_size=4).digest == work.digest


@pytest.mark.parametrize("kwargs, error, words", [
    ({}, SweepError, "give one kind of work"),
    ({"grid": GRID, "lhs": 4}, SweepError, "not grid and lhs"),
    ({"grid": GRID, "head_speeds_mps": [40.0]}, SweepError, "head_speeds_mps is for a catalog"),
    ({"grid": GRID, "ranges": {"tmax": "20:200"}}, SweepError, "ranges= go with lhs=N"),
    ({"grid": GRID, "method": "paper"}, fs.SpecError, "'rk4' or 'adaptive' for a torque sweep"),
    ({"grid": GRID, "chunk_size": 0}, fs.SpecError, "chunk_size"),
    ({"grid": GRID, "options": fs.SimulationOptions(shaft_model="exact")}, fs.SpecError, "torque sweep"),
])
def test_bad_work_is_refused_before_any_swing(kwargs, error, words):
    with pytest.raises(error, match=words):
        prepare_sweep(**kwargs)
