"""``flexswing.sweep`` end to end (sweeps/sweeps.py): a grid's rows equal flexswing.simulate, the CLI writes the files.

The helpers here (GRID, _run, _same_bits, _env, the grid_table fixture) are shared by the
tests of the other sweeps modules (test_sweeps_designs, _catalogs, _chunks, _executors,
_store, _work) and by test_cli_sweep; the tests of designs, catalogs, the store and the
executors were moved unchanged from this file into those.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import flexswing as fs
from flexswing.cli.main import main

ROOT = Path(__file__).resolve().parent.parent


GRID = {"tmax": "80:120:20", "tu": "0.2:0.3:0.05"}           # 3 x 3 = 9 swings


GRID_ARGS = ["--grid", "tmax=80:120:20", "--grid", "tu=0.2:0.3:0.05"]


GRID_CONTRACT = ("tmax_nm", "tu_s", "head_speed_mps", "theta_im_rad", "release_time_s", "impact_time_s", "status")


CATALOG_CONTRACT = ("name", "head_speed_cmd_mps", "tmax_nm", "tu_s", "te_s", "head_speed_mps", "theta_im_rad",
                    "e_hv_percent", "status")


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def _same_bits(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Equal column by column, bit for bit (NaN included)."""
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    for c in a.columns:
        x, y = a[c].to_numpy(), b[c].to_numpy()
        if x.dtype.kind == "f":
            assert x.tobytes() == y.tobytes(), c
        else:
            assert list(x) == list(y), c


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("NUMBA_DISABLE_JIT", None)
    return env


# --- grids -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def grid_table() -> pd.DataFrame:
    return fs.sweep(grid=GRID)


def test_grid_rows_equal_simulate_swing_by_swing(grid_table):
    df = grid_table
    assert len(df) == 9
    assert df["tmax_nm"].tolist() == [80.0] * 3 + [100.0] * 3 + [120.0] * 3     # tmax-major
    assert df["tu_s"].tolist() == [0.2, 0.25, 0.3] * 3
    assert (df["te_s"] == 0.05).all() and df["swing"].tolist() == list(range(9))
    for k in (0, 4, 8):
        row = df.iloc[k]
        r = fs.simulate(torque=fs.TrapezoidTorque(row["tmax_nm"], row["tu_s"], row["te_s"]))
        assert row["status"] == r.status.value
        for col, want in (("head_speed_mps", r.head_speed_mps), ("theta_im_rad", r.theta_im_rad),
                          ("release_time_s", r.release_time_s), ("impact_time_s", r.impact_time_s)):
            assert row[col] == pytest.approx(want, rel=1e-9, abs=1e-12), col


def test_the_batched_call_gives_the_same_rows(grid_table):
    df = fs.simulate_many(tmax_nm=grid_table["tmax_nm"], tu_s=grid_table["tu_s"], te_s=0.05)
    for col in ("head_speed_mps", "theta_im_rad", "impact_time_s"):
        assert df[col].to_numpy().tobytes() == grid_table[col].to_numpy().tobytes()


def test_cli_grid_writes_the_three_files(tmp_path, capsys, grid_table, progress_lines):
    out = tmp_path / "grid"
    code, stdout, err = _run(capsys, "sweep", *GRID_ARGS, "--out", out, "--chunk-size", 4)
    assert code == 0, err
    assert "9 swings" in stdout
    assert "Traceback" not in err
    assert "chunk 3/3 done: 1 swings" in progress_lines[-1]    # a line per chunk off a terminal (on stderr)
    table = pd.read_parquet(out / "results.parquet")
    for col in GRID_CONTRACT:
        assert col in table.columns
    _same_bits(table, grid_table)
    csv_table = pd.read_csv(out / "results.csv")
    assert list(csv_table.columns) == list(table.columns)
    assert np.array_equal(csv_table["head_speed_mps"].to_numpy(), table["head_speed_mps"].to_numpy())  # exact floats
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["flexswing_version"] == fs.__version__ and manifest["chunks"] == 3
    assert manifest["status"] == "complete" and len(manifest["digest"]) == 64
    assert manifest["inputs"]["design"]["grid"] == {"tmax_nm": [80.0, 100.0, 120.0], "tu_s": [0.2, 0.25, 0.3]}
    assert manifest["inputs"]["club"]["shaft_ei_nm2"] == 80.0
    assert sorted(p.name for p in (out / "chunks").iterdir()) == [f"chunk-00000{k}.parquet" for k in range(3)]



def test_a_swept_swing_carries_the_warnings_simulate_gives():
    """A sweep row is never a plain success where simulate warns: the same extremes and the same warnings."""
    club = fs.Club()
    table = fs.sweep({"tmax": "3000,60", "tu": "0.3"}, club=club, progress="none")
    for _, row in table.iterrows():
        r = fs.simulate(club=club, torque=fs.TrapezoidTorque(row["tmax_nm"], row["tu_s"], row["te_s"]))
        assert row["max_tip_deflection_m"] == pytest.approx(r.max_tip_deflection_m, rel=1e-12)
        assert row["max_tip_slope_rad"] == pytest.approx(r.max_tip_slope_rad, rel=1e-12)
        assert row["warnings"] == "; ".join(r.warnings)
    assert table["warnings"].iloc[0].startswith("the tip deflection reached 0.883 m")
    assert table.attrs["sweep"]["cost"]["beyond_validity"] == sum(table["warnings"] != "")


# --- hostile arguments (issue 20, item 8) and validity (item 4) ----------------------------------
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hostile import HOSTILE, raises_only_package_errors  # noqa: E402


@settings(max_examples=30, deadline=None)
@given(out=HOSTILE.filter(lambda v: v is not None and not isinstance(v, str)))
def test_an_out_that_is_not_a_path_is_a_spec_error(out):
    """sweep(out=5) raised a bare TypeError from pathlib: a SpecError naming out, before any work."""
    exc = raises_only_package_errors(lambda: fs.sweep(grid={"tmax": [80.0]}, out=out, progress="none"))
    assert isinstance(exc, fs.SpecError) and exc.field_name == "out", exc


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tmax=st.lists(st.sampled_from([20.0, 60.0, 100.0, 400.0, 3000.0]) | st.floats(20.0, 3000.0),
                     min_size=1, max_size=3),
       tu=st.floats(0.06, 0.5), ei=st.sampled_from([40.0, 80.0, 300.0]))
@example(tmax=[3000.0, 60.0], tu=0.3, ei=80.0)      # the issue's: 88 % tip deflection, and one in range
def test_a_grid_row_never_hides_a_warning_simulate_gives(tmax, tu, ei):
    """Random swings, the extreme Tmax among them (some beyond the shaft model's validity): a grid
    sweep's row carries the warnings simulate gives for that swing, and the summary counts them."""
    club = fs.Club(shaft_ei_nm2=ei)
    table = fs.sweep({"tmax": sorted(set(tmax)), "tu": [tu]}, club=club, progress="none")
    for _, row in table.iterrows():
        r = fs.simulate(club=club, torque=fs.TrapezoidTorque(row["tmax_nm"], row["tu_s"], row["te_s"]))
        if r.warnings:
            assert row["warnings"] != "", (row["tmax_nm"], r.warnings)
        assert row["warnings"] == "; ".join(r.warnings)
    assert table.attrs["sweep"]["cost"]["beyond_validity"] == int((table["warnings"] != "").sum())


def test_a_sweeps_rows_end_with_the_ball_speed_and_another_cor_reuses_the_chunks(tmp_path):
    """ball_speed_mps is appended to a grid's rows when they are read (issue 24, item 3): it is simulate's,
    NaN without impact, and a rerun with another cor recomputes the column, not the chunks."""
    grid = {"tmax": "5,100", "tu": "0.116"}
    df = fs.sweep(grid=grid, out=tmp_path / "s", progress="none")
    from flexswing.sweeps import GRID_COLUMNS

    assert list(df.columns) == list(GRID_COLUMNS) + ["ball_speed_mps"]
    none, hit = df.itertuples()
    assert none.status != "impact" and np.isnan(none.ball_speed_mps)
    assert hit.ball_speed_mps == fs.simulate(keep="events").ball_speed_mps
    other = fs.sweep(grid=grid, out=tmp_path / "s", progress="none", options=fs.SimulationOptions(cor=0.5))
    assert other.attrs["sweep"]["run"]["chunks_reused"] == 1 and other.attrs["sweep"]["cor"] == 0.5
    assert other["head_speed_mps"].equals(df["head_speed_mps"])
    assert other["ball_speed_mps"].iloc[1] == pytest.approx(hit.ball_speed_mps * 1.5 / 1.83, rel=1e-12)
    assert pd.read_csv(tmp_path / "s" / "results.csv")["ball_speed_mps"].iloc[1] == pytest.approx(
        other["ball_speed_mps"].iloc[1], rel=1e-11)
