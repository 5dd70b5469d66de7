"""``flexswing sweep`` and ``flexswing.sweep``: grids, Latin hypercubes and catalogs in resumable chunks, on Dask too.

Small sweeps (a few dozen swings, the default two modes) so that the file runs in well under
a minute: the rows equal flexswing.simulate and flexswing.plan, the output files have the
contract's columns, a rerun computes only the missing or damaged chunks, kill -9 loses
nothing, other inputs are refused (or --force), and a Dask cluster gives the same bits.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexswing as fs
import flexswing.sweeps as sweeps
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


def test_cli_grid_writes_the_three_files(tmp_path, capsys, grid_table):
    out = tmp_path / "grid"
    code, stdout, err = _run(capsys, "sweep", *GRID_ARGS, "--out", out, "--chunk-size", 4)
    assert code == 0, err
    assert "9 swings" in stdout
    assert "chunk 3/3 done: 1 swings" in err and "Traceback" not in err     # a line per chunk off a terminal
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


# --- resume ------------------------------------------------------------------------------------
def test_resume_computes_only_the_missing_chunk(tmp_path, grid_table):
    out = tmp_path / "resume"
    first = fs.sweep(grid=GRID, out=out, chunk_size=3)
    assert first.attrs["sweep"]["run"]["chunks_computed"] == 3
    kept = {k: sweeps.chunk_path(out, k).stat().st_mtime_ns for k in (0, 2)}
    sweeps.chunk_path(out, 1).unlink()
    again = fs.sweep(grid=GRID, out=out, chunk_size=3)
    run = again.attrs["sweep"]["run"]
    assert (run["chunks_computed"], run["chunks_reused"]) == (1, 2)
    assert {k: sweeps.chunk_path(out, k).stat().st_mtime_ns for k in (0, 2)} == kept
    _same_bits(again, grid_table)
    _same_bits(pd.read_parquet(out / "results.parquet"), grid_table)
    done = fs.sweep(grid=GRID, out=out, chunk_size=3)
    assert done.attrs["sweep"]["run"]["chunks_computed"] == 0


def test_a_damaged_chunk_is_recomputed(tmp_path, grid_table):
    out = tmp_path / "damaged"
    fs.sweep(grid=GRID, out=out, chunk_size=3)
    path = sweeps.chunk_path(out, 2)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])     # cut in half: unreadable
    sweeps.chunk_path(out, 0).write_bytes(b"not parquet at all")
    again = fs.sweep(grid=GRID, out=out, chunk_size=3)
    assert again.attrs["sweep"]["run"]["chunks_computed"] == 2
    _same_bits(again, grid_table)


@pytest.mark.slow   # subprocesses, killed
def test_kill_9_loses_nothing_and_doubles_nothing(tmp_path):
    out = tmp_path / "killed"
    argv = [sys.executable, "-m", "flexswing", "sweep", "--grid", "tmax=60:140:2", "--grid", "tu=0.2,0.25,0.3",
            "--dt", "0.0001", "--chunk-size", "2", "--out", str(out), "--no-progress"]    # 123 swings, 62 chunks
    chunks = out / "chunks"
    kills = 0
    for wanted in (4, 14):     # kill twice, at different moments
        proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=_env())
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and proc.poll() is None:
            if chunks.is_dir() and len(list(chunks.glob("chunk-*.parquet"))) >= wanted:
                break
            time.sleep(0.002)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait(timeout=60)
        proc.stderr.close()
    assert kills >= 1, "the sweep finished before it could be killed"
    before = len(list(chunks.glob("chunk-*.parquet")))
    done = subprocess.run(argv + ["--json"], capture_output=True, text=True, env=_env(), timeout=300)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["run"]["chunks_reused"] == before and summary["run"]["chunks_computed"] == 62 - before
    table = pd.read_parquet(out / "results.parquet")
    assert table["swing"].tolist() == list(range(123))          # none twice, none lost, in order
    assert not list(chunks.glob(".*.partial")) and not list(out.glob(".*.partial"))
    whole = fs.sweep(grid={"tmax": "60:140:2", "tu": "0.2,0.25,0.3"}, options=fs.SimulationOptions(dt_s=1e-4),
                     chunk_size=2)
    _same_bits(table, whole)
    assert pd.read_csv(out / "results.csv")["swing"].is_unique


# --- Latin hypercube ---------------------------------------------------------------------------
def test_latin_hypercube_is_seeded_and_stratified(tmp_path, capsys):
    a = sweeps.lhs_points(40, {"tmax": (20.0, 200.0), "tu": "0.1:0.5"}, seed=7)
    b = sweeps.lhs_points(40, {"tmax": (20.0, 200.0), "tu": "0.1:0.5"}, seed=7)
    c = sweeps.lhs_points(40, {"tmax": (20.0, 200.0), "tu": "0.1:0.5"}, seed=8)
    assert np.array_equal(a["tmax_nm"], b["tmax_nm"]) and not np.array_equal(a["tmax_nm"], c["tmax_nm"])
    for col, (lo, hi) in (("tmax_nm", (20.0, 200.0)), ("tu_s", (0.1, 0.5))):
        strata = np.floor((a[col] - lo) / (hi - lo) * 40).astype(int)
        assert sorted(strata) == list(range(40)), col          # one point in each of the 40 strata
    assert (a["te_s"] == 0.05).all()
    code, _, err = _run(capsys, "sweep", "--lhs", 12, "--seed", 7, "--range", "tmax=60:140", "--range", "tu=0.2:0.4",
                        "--out", tmp_path / "lhs", "--no-progress")
    assert code == 0, err
    df = pd.read_parquet(tmp_path / "lhs" / "results.parquet")
    want = sweeps.lhs_points(12, {"tmax": (60.0, 140.0), "tu": (0.2, 0.4)}, seed=7)
    assert df["tmax_nm"].to_numpy().tobytes() == want["tmax_nm"].tobytes()
    manifest = json.loads((tmp_path / "lhs" / "sweep.json").read_text())
    assert manifest["inputs"]["design"]["lhs"]["seed"] == 7


# --- the grid-spec parser ------------------------------------------------------------------------
def test_grid_specs_by_example():
    assert sweeps.parse_grid_spec("tmax=20:200:10")[1].tolist() == [20.0 + 10 * k for k in range(19)]
    name, tu = sweeps.parse_grid_spec("tu=0.1:0.5:0.01")
    assert name == "tu_s" and len(tu) == 41 and tu[0] == 0.1 and tu[-1] == 0.5 and tu[7] == 0.17
    assert sweeps.parse_grid_spec("te=0.05") == ("te_s", pytest.approx(np.array([0.05])))
    assert sweeps.parse_grid_spec("tu=0.1,0.12")[1].tolist() == [0.1, 0.12]
    assert sweeps.parse_grid_spec("TMAX_NM = 100:100:5")[1].tolist() == [100.0]
    assert sweeps.parse_grid_spec("tmax=20:25:10")[1].tolist() == [20.0]       # 25 is not on the grid
    with pytest.raises(sweeps.GridSpecError, match=r"tu=0\.116"):
        sweeps.parse_grid_spec("tu=116")
    with pytest.raises(sweeps.GridSpecError, match=r"tu=0\.1:0\.5:0\.01"):
        sweeps.parse_grid_spec("tu=100:500:10")
    for bad, words in (("speed=1:2:1", "unknown name"), ("tmax", "NAME=VALUES"), ("tmax=20:200", "START:STOP:STEP"),
                       ("tmax=20:200:0", "STEP must be above 0"), ("tmax=200:20:10", "below START"),
                       ("tmax=a:2:1", "not a number"), ("tmax=1:nan:1", "not finite"), ("tmax=-5", "out of range"),
                       ("tmax=0:5000:1e-6", "more than"), ("tu=0", "above 0"), ("te=", "no values")):
        with pytest.raises(sweeps.GridSpecError, match=words):
            sweeps.parse_grid_spec(bad)


@pytest.mark.slow   # fuzzing
@settings(max_examples=300, deadline=None)
@given(start=st.floats(0.0, 5000.0), span=st.floats(0.0, 5000.0), step=st.floats(1e-3, 6000.0))
def test_any_valid_range_gives_sorted_values_within_it(start, span, step):
    stop = min(start + span, 5000.0)
    spec = f"tmax={start!r}:{stop!r}:{step!r}"
    try:
        column, values = sweeps.parse_grid_spec(spec)
    except sweeps.GridSpecError as exc:
        assert (stop - start) / step >= sweeps.MAX_AXIS_VALUES, (spec, exc)
        return
    assert column == "tmax_nm" and values.size >= 1
    assert np.all(np.diff(values) > 0)
    assert values[0] >= start and values[-1] <= stop
    assert values[0] == pytest.approx(start, rel=1e-11, abs=1e-9)
    assert len(values) <= math.floor((stop - start) / step + 1e-9) + 1


@pytest.mark.slow   # fuzzing
@settings(max_examples=300, deadline=None)
@given(text=st.one_of(st.text(max_size=30),
                      st.lists(st.sampled_from(["tmax", "tu", "te", "x", "=", ":", ",", "0", "1", ".5", "-", "e9",
                                                "nan", "inf", "116", " ", "20", "200", "0.01"]), max_size=10)
                      .map("".join)))
def test_malformed_specs_raise_value_errors_with_a_message(text):
    try:
        column, values = sweeps.parse_grid_spec(text)
    except ValueError as exc:
        assert isinstance(exc, fs.SpecError) and str(exc)
    else:
        assert column in sweeps.AXES and values.size >= 1 and np.all(np.isfinite(values))


# --- catalogs ----------------------------------------------------------------------------------
CATALOG = """name,ei,shaft-mass,head_mass,club,cpm,head-g
stiff,100,0.075,0.2,,,
soft,60,,0.21,,,
fitted,,,,driver-R,250,205
"""


@pytest.fixture(scope="module")
def catalog_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("catalog")
    (folder / "clubs.csv").write_text(CATALOG)
    code = main(["sweep", "--catalog", str(folder / "clubs.csv"), "--head-speed", "38:40:2", "--out",
                 str(folder / "out"), "--chunk-size", "2", "--no-progress"])
    assert code == 0
    return folder


def test_catalog_plans_every_club_at_every_speed(catalog_run):
    df = pd.read_parquet(catalog_run / "out" / "results.parquet")
    for col in CATALOG_CONTRACT:
        assert col in df.columns
    assert list(pd.read_csv(catalog_run / "out" / "results.csv").columns) == list(df.columns)
    assert df["name"].tolist() == ["stiff", "stiff", "soft", "soft", "fitted", "fitted"]
    assert df["head_speed_cmd_mps"].tolist() == [38.0, 40.0] * 3
    assert (df["status"] == "ok").all()
    assert (df["e_hv_percent"].abs() <= 0.1).all()
    assert np.allclose(df["e_hv_percent"], 100 * (df["head_speed_mps"] / df["head_speed_cmd_mps"] - 1), atol=1e-9)
    assert (df["simulations"] > 0).all() and (df["calibration_simulations"] > 1000).all()
    p = fs.plan(fs.Club(shaft_ei_nm2=60.0, head_mass_kg=0.21), 40.0)
    assert df["tmax_nm"].iloc[3] == p.tmax_nm and df["tu_s"].iloc[3] == p.tu_s
    from flexswing.clubs.entries import club_from_entries
    from flexswing.clubs.files import read_preset
    fitted = club_from_entries({**read_preset("driver-R"), "cpm": 250.0, "head_g": 205.0}).club
    assert fs.plan(fitted, 38.0).tmax_nm == df["tmax_nm"].iloc[4]
    manifest = json.loads((catalog_run / "out" / "sweep.json").read_text())
    assert manifest["chunks"] == 2 and manifest["cost"]["plans"] == 6 and manifest["cost"]["clubs"] == 3
    assert manifest["inputs"]["clubs"][2]["entries"] == {"name": "fitted", "club": "driver-R", "cpm": 250.0,
                                                         "head_g": 205.0}


def test_a_speed_out_of_reach_is_a_row_not_a_crash(catalog_run):
    df = fs.sweep(catalog=catalog_run / "clubs.csv", head_speeds_mps=[40.0, 140.0])
    far = df[df["head_speed_cmd_mps"] == 140.0]
    assert len(far) == 3 and (far["status"] == "out_of_reach").all()
    assert far["tmax_nm"].isna().all() and far["message"].str.contains("out of reach").all()
    assert (df[df["head_speed_cmd_mps"] == 40.0]["status"] == "ok").all()


def test_a_catalog_from_a_dataframe(catalog_run):
    frame = pd.DataFrame({"name": ["a"], "EI": [100.0], "head-mass": [0.2]})
    df = fs.sweep(catalog=frame, head_speeds_mps=40.0)
    ref = pd.read_parquet(catalog_run / "out" / "results.parquet").iloc[1]
    assert df["tmax_nm"].iloc[0] == ref["tmax_nm"] and df["name"].iloc[0] == "a"


# --- Dask ----------------------------------------------------------------------------------------
@pytest.mark.slow
def test_dask_gives_the_serial_bits(tmp_path, grid_table):
    pytest.importorskip("dask.distributed")
    from dask.distributed import LocalCluster

    serial = fs.sweep(grid=GRID, out=tmp_path / "serial", chunk_size=2)
    local = fs.sweep(grid=GRID, out=tmp_path / "local", chunk_size=2, dask_local=2)     # processes, as --dask-local
    assert local.attrs["sweep"]["run"]["executor"] == "a local Dask cluster of 2 workers"
    _same_bits(local, serial)
    _same_bits(serial, grid_table)
    assert (tmp_path / "local" / "results.csv").read_bytes() == (tmp_path / "serial" / "results.csv").read_bytes()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        threads = fs.sweep(grid=GRID, out=tmp_path / "threads", chunk_size=2, scheduler=cluster.scheduler_address)
        assert "scheduler" in threads.attrs["sweep"]["run"]["executor"]
        _same_bits(threads, serial)


@pytest.mark.slow
def test_dask_runs_a_catalog_the_same(catalog_run):
    pytest.importorskip("dask.distributed")
    from dask.distributed import Client, LocalCluster

    frame = pd.DataFrame({"name": ["a", "b"], "ei": [100.0, 60.0], "head_mass": [0.2, 0.21]})
    serial = fs.sweep(catalog=frame, head_speeds_mps=[40.0], chunk_size=1)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        _same_bits(fs.sweep(catalog=frame, head_speeds_mps=[40.0], chunk_size=1, scheduler=client), serial)


def test_without_dask_the_message_says_how_to_install_it(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(sweeps.SweepError, match=r"pip install flexswing\[dask\]"):
        fs.sweep(grid=GRID, dask_local=2)
