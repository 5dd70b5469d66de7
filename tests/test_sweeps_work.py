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


# Digests of default (trapezoid) sweeps computed before sweeps took a family (commit 1f8c312), the package
# version pinned: a folder made then resumes now.
DIGESTS_BEFORE_FAMILIES = {
    "grid": (dict(grid={"tmax": "80:120:20", "tu": "0.2:0.3:0.05"}, chunk_size=4),
             "9b35ce721aafe6b023a1cb2aba49d08260e4500834cdbb3e049b0b065d86dd98"),
    "grid_fixed": (dict(grid={"tu": [0.12, 0.13]}, tmax_nm=90.0, te_s=0.04),
                   "d33e6c1907cef88009bdfa56e1faec9e81ce0d9a64ad58a7903bf2809c8bffac"),
    "lhs": (dict(lhs=5, ranges={"tmax": "80:120", "te": (0.03, 0.05)}, seed=3, tu_s=0.116),
            "b1596148e4b8c4eff5b01a87189edca43ee3f6ac62241525804c08cf16cd5cb1"),
    "points": (dict(points={"tmax_nm": [90.0, 110.0], "tu": [0.116, 0.12]}),
               "9f7d830a5d28af32476c0447af157ffe50ea735352f9aa032e1091cfb34a2c61"),
}


@pytest.mark.parametrize("case", sorted(DIGESTS_BEFORE_FAMILIES))
def test_a_default_sweeps_digest_is_what_it_was_before_families(case):
    from flexswing.sweeps.work import _digest

    kwargs, before = DIGESTS_BEFORE_FAMILIES[case]
    work = prepare_sweep(**kwargs)
    assert _digest({**work.inputs, "flexswing_version": "pinned"}) == before
    assert "family" not in work.inputs and work.columns == GRID_COLUMNS
    # the trapezoid family, given or not (its plateau the te_s default), is the same sweep
    assert prepare_sweep(**kwargs, family=fs.TrapezoidFamily()).digest == work.digest


def test_a_family_sweeps_digest_covers_the_family():
    grid = {"t1": [80.0, 100.0]}
    work = prepare_sweep(grid=grid, family=fs.TwoStepFamily())
    assert work.inputs["family"]["name"] == "two_step"
    assert work.inputs["design"]["fixed"] == {"t2_nm": 100.0, "switch_s": 0.058, "tu_s": 0.116, "ramp_s": 0.001}
    other = prepare_sweep(grid=grid, family=fs.TwoStepFamily(t2_bounds_nm=(0.0, 400.0)))
    assert other.digest != work.digest
    assert prepare_sweep(grid=grid, family=fs.TwoStepFamily()).digest == work.digest


def test_a_family_sweep_refuses_what_its_family_cannot_build():
    with pytest.raises(SweepError, match="tmax_nm= sets a parameter the two_step family does not have"):
        prepare_sweep(grid={"t1": [80.0]}, tmax_nm=90.0, family=fs.TwoStepFamily())
    with pytest.raises(fs.SpecError, match=r"swing 1 \(t1_nm 100, .*switch_s 0.2.*not a two_step torque"):
        prepare_sweep(grid={"switch": [0.05, 0.2]}, family=fs.TwoStepFamily())       # Tu 0.116 s before the switch
    with pytest.raises(SweepError, match="family= is for a torque sweep"):
        prepare_sweep(catalog="clubs.csv", head_speeds_mps=[40.0], family=fs.TwoStepFamily())


def test_the_cor_is_not_digested_but_kept_by_the_work():
    """The ball speed is computed when the rows are read: a sweep's digest is the same for every cor."""
    work = prepare_sweep(grid=GRID, chunk_size=4)
    other = prepare_sweep(grid=GRID, chunk_size=4, options=fs.SimulationOptions(cor=0.6))
    assert other.digest == work.digest and "cor" not in other.inputs["options"]
    assert (work.cor, other.cor) == (fs.DEFAULT_COR, 0.6)
    assert other.result_columns == work.columns + ("ball_speed_mps",)
