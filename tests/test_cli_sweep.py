"""``flexswing sweep``'s command line: flags reach the sweep, a second run with other inputs is refused, and every
bad command line (a catalog's bad cell, a malformed grid, random flags) is one line and exit 2.

The sweeps themselves (rows, resume, chunks, Dask) are tests/test_sweeps.py's.
"""

from __future__ import annotations

import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flexswing as fs
from test_sweeps import GRID_ARGS, _run


def test_fixed_values_and_club_flags(capsys, tmp_path):
    code, _, err = _run(capsys, "sweep", "--grid", "tu=0.2,0.3", "--tmax", 90, "--te", 0.04, "--ei", 100,
                        "--modes", 3, "--out", tmp_path / "f", "--no-progress")
    assert code == 0, err
    assert err == ""
    df = pd.read_parquet(tmp_path / "f" / "results.parquet")
    r = fs.simulate(club=fs.Club(shaft_ei_nm2=100.0), torque=fs.TrapezoidTorque(90.0, 0.3, 0.04),
                    options=fs.SimulationOptions(n_modes=3))
    assert df["tmax_nm"].tolist() == [90.0, 90.0] and df["te_s"].tolist() == [0.04, 0.04]
    assert df["head_speed_mps"].iloc[1] == pytest.approx(r.head_speed_mps, rel=1e-9)


def test_a_two_step_sweep_from_the_command_line(capsys, tmp_path):
    """--torque two-step: the grid's names are the family's, --tu sets its Tu, the rows equal simulate."""
    code, _, err = _run(capsys, "sweep", "--torque", "two-step", "--grid", "t1=80:120:20", "--grid", "t2=40,60",
                        "--tu", "0.12", "--out", tmp_path / "two", "--no-progress")
    assert code == 0, err
    df = pd.read_parquet(tmp_path / "two" / "results.parquet")
    assert list(df.columns[:5]) == ["t1_nm", "t2_nm", "switch_s", "tu_s", "ramp_s"] and len(df) == 6
    assert df["t1_nm"].tolist() == [80.0, 80.0, 100.0, 100.0, 120.0, 120.0] and set(df["tu_s"]) == {0.12}
    row = df.iloc[3]
    r = fs.simulate(torque=fs.TorqueProfile.two_step(100.0, 60.0, row["switch_s"], 0.12, row["ramp_s"]))
    assert row["head_speed_mps"] == pytest.approx(r.head_speed_mps, rel=1e-12) and row["status"] == "impact"
    again = _run(capsys, "sweep", "--torque", "two-step", "--grid", "t1=80:120:20", "--grid", "t2=40,60",
                 "--tu", "0.12", "--out", tmp_path / "two", "--no-progress")
    assert again[0] == 0 and "1 reused" in again[1]
    code, _, err = _run(capsys, "sweep", "--grid", "tmax=80:120:20", "--out", tmp_path / "two", "--no-progress")
    assert code == 2 and "another sweep" in err                     # a trapezoid sweep is another sweep


def test_other_inputs_are_refused_unless_force(tmp_path, capsys):
    out = tmp_path / "refuse"
    assert _run(capsys, "sweep", *GRID_ARGS, "--out", out, "--no-progress")[0] == 0
    code, stdout, err = _run(capsys, "sweep", "--grid", "tmax=80:120:20", "--out", out, "--no-progress")
    assert code == 2 and stdout == ""
    assert err.count("\n") == 1 and err.startswith("flexswing sweep: error: ")
    assert "another sweep" in err and "--force" in err and "design" in err and "(force=True)" not in err
    code, _, err = _run(capsys, "sweep", *GRID_ARGS, "--ei", 90, "--out", out, "--no-progress")
    assert code == 2 and "club" in err
    code, _, err = _run(capsys, "sweep", "--grid", "tmax=80:120:20", "--out", out, "--no-progress", "--force")
    assert code == 0, err
    assert len(pd.read_parquet(out / "results.parquet")) == 3
    assert sorted(p.name for p in (out / "chunks").iterdir()) == ["chunk-000000.parquet"]


@pytest.mark.parametrize("text, words", [
    ("name,ei,cpm\na,100,\nb,90,abc\n", ("row 2", "line 3", "column 'cpm'", "'abc' is not a number")),
    ("name,ei\na,100\nb,-5\n", ("row 2", "column 'ei'", "out of range")),
    ("name,ei,colour\na,100,red\n", ("line 1", "unknown column 'colour'")),
    ("name,club\na,no-such-club\n", ("row 1", "column 'club'", "unknown club preset")),
    ("name,head-g,head_mass\na,200,0.2\n", ("row 1", "column 'head-g'")),
    ("name,ei\n", ("no club",)),
])
def test_a_bad_catalog_names_file_row_and_column(tmp_path, capsys, text, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    code, stdout, err = _run(capsys, "sweep", "--catalog", path, "--head-speed", 40, "--out", tmp_path / "o")
    assert code == 2 and stdout == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(path) in err
    for w in words:
        assert w in err, (w, err)


# --- command-line errors -------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, words", [
    (["--out", "X"], "give the work"),
    ([*GRID_ARGS, "--lhs", "5", "--out", "X"], "not --grid and --lhs"),
    (["--grid", "tu=116", "--out", "X"], "tu=0.116"),
    (["--grid", "tmax=1:2", "--out", "X"], "START:STOP:STEP"),
    (["--grid", "tmax=80", "--grid", "tmax=90", "--out", "X"], "twice"),
    (["--grid", "tmax=80", "--tmax", "90", "--out", "X"], "both set"),
    (["--grid", "tu=0.04", "--out", "X"], "shorter than the plateau"),
    (["--grid", "tmax=80", "--te", "50", "--out", "X"], "te=0.05"),
    (["--grid", "tmax=80", "--ei", "-5", "--out", "X"], "--ei = -5.0 is out of range"),
    (["--grid", "tmax=80", "--chunk-size", "0", "--out", "X"], "--chunk-size"),
    (["--grid", "tmax=80", "--shaft-model", "exact", "--out", "X"], "exact"),
    (["--grid", "tmax=80", "--method", "paper", "--out", "X"], "planner"),
    (["--lhs", "5", "--out", "X"], "--range"),
    (["--lhs", "2.5", "--range", "tmax=1:2", "--out", "X"], "--lhs"),
    (["--range", "tmax=1:2", "--grid", "tmax=80", "--out", "X"], "--range goes with --lhs"),
    (["--catalog", "c.csv", "--out", "X"], "--head-speed"),
    (["--catalog", "c.csv", "--head-speed", "40", "--ei", "90", "--out", "X"], "--ei"),
    (["--catalog", "missing.csv", "--head-speed", "40", "--out", "X"], "cannot read the catalog"),
    (["--catalog", "c.csv", "--head-speed", "0:40:10", "--out", "X"], "--head-speed"),
    (["--grid", "tmax=80", "--dask-local", "2", "--scheduler", "tcp://x:1", "--out", "X"], "not allowed with"),
    (["--grid", "tmax=80"], "--out"),
    (["--torque", "two-step", "--grid", "tmax=80", "--out", "X"],
     "unknown name 'tmax': use t1 (N m), t2 (N m), switch (s), tu (s) or ramp (s)"),
    (["--torque", "two-step", "--grid", "t1=80", "--te", "0.04", "--out", "X"], "--te is a trapezoid's"),
    (["--torque", "two-step", "--grid", "t1=80", "--grid", "t1=90", "--out", "X"], "twice"),
    (["--torque", "two-step", "--grid", "switch=58", "--out", "X"], "switch=0.058"),
    (["--torque", "two-step", "--grid", "switch=0.2", "--out", "X"], "not a two_step torque"),
    (["--torque", "two-step", "--catalog", "c.csv", "--head-speed", "40", "--out", "X"], "catalog"),
    (["--torque", "square", "--grid", "tmax=80", "--out", "X"], "invalid choice"),
    (["--grid", "tmax=80", "--cor", "2", "--out", "X"], "--cor = 2.0 is out of range: allowed [0, 1]"),
    (["--catalog", "c.csv", "--head-speed", "40", "--cor", "-1", "--out", "X"], "--cor = -1.0 is out of range"),
])
def test_bad_command_lines_are_one_line_exit_2(tmp_path, capsys, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.csv").write_text("name,ei\na,100\n")
    code, stdout, err = _run(capsys, "sweep", *argv)
    assert code == 2, err
    assert stdout == "" and err.count("\n") == 1 and "Traceback" not in err
    assert words in err, err
    assert not (tmp_path / "X" / "results.parquet").exists()


SWEEP_FLAGS = ("--tmax", "--tu", "--te", "--chunk-size", "--modes", "--ei", "--head-mass", "--release", "--lhs",
               "--seed", "--dask-local", "--torque")
GRID_VALUES = st.one_of(st.sampled_from(["tmax=80", "tu=0.3", "te=0.04", "tmax=90:100:10", "tu=116", "tmax=1:2",
                                         "tu=0.2,0.3", "x=1", "tmax=", "=", "tmax=nan", "te=0.5", "tmax=-1:5:1",
                                         "t1=80", "switch=0.05", "t2=40,60"]),
                      st.text(max_size=12).map(lambda t: "tu=" + t))
FLAG_VALUES = st.sampled_from(["-1e-3", "-inf", "inf", "nan", "0", "1", "2", "", "abc", "0.2", "7", "1e300",
                               "zero", "never", "0.3", "100", "two-step", "trapezoid"])


@pytest.mark.slow   # fuzzing
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(grids=st.lists(GRID_VALUES, min_size=1, max_size=2),
       pairs=st.lists(st.tuples(st.sampled_from(SWEEP_FLAGS), FLAG_VALUES), max_size=2))
def test_random_sweep_command_lines_never_trace_back(tmp_path_factory, capsys, grids, pairs):
    argv = ["sweep", "--out", str(tmp_path_factory.getbasetemp() / "random"), "--force", "--no-progress"]
    for g in grids:
        argv += ["--grid", g]
    for flag, value in pairs:
        if flag == "--dask-local":
            continue      # a cluster per example is too slow here; the flag's parsing is tested above
        argv += [f"{flag}={value}" if value.startswith("-") else flag, *([] if value.startswith("-") else [value])]
    code, _, err = _run(capsys, *argv)
    assert code in (0, 2), (argv, err)
    assert "Traceback" not in err
    if code == 2:
        assert err.count("\n") == 1 and err.startswith("flexswing sweep: error: "), (argv, err)


@pytest.mark.slow   # a subprocess sweep
def test_two_writers_in_one_out_the_second_is_refused_naming_the_first(tmp_path, capsys):
    """Two sweeps with other inputs in one --out both exited 0 and mixed their files (a --force one too):
    now the second, --force or not, exits 2 in one line naming the first's pid and host, and the
    first's manifest and results describe it alone."""
    import json
    import os
    import socket
    import subprocess
    import sys
    import time

    from test_sweeps import _env

    out = tmp_path / "shared"
    first = ["--grid", "tmax=20:200:0.01", "--grid", "tu=0.2,0.3", "--chunk-size", "2000"]   # 36,002 swings
    proc = subprocess.Popen([sys.executable, "-m", "flexswing", "sweep", *first, "--out", str(out), "--no-progress"],
                            env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lock = out / ".flexswing.lock"
        deadline = time.monotonic() + 120
        while not (lock.exists() and lock.stat().st_size) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert proc.poll() is None, "the first sweep ended before the second started"
        for extra in ([], ["--force"]):
            code, stdout, err = _run(capsys, "sweep", "--grid", "tmax=80,90", "--out", out, "--no-progress", *extra)
            assert code == 2 and stdout == "" and err.count("\n") == 1, err
            assert f"is in use: a flexswing sweep (pid {proc.pid} on {socket.gethostname()}, since " in err
        stdout, err = proc.communicate(timeout=600)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    manifest = json.loads((out / "sweep.json").read_text())
    table = pd.read_parquet(out / "results.parquet")
    assert manifest["status"] == "complete" and manifest["rows"] == len(table) == 36002
    assert manifest["run"]["chunks_reused"] == 0 and not os.path.exists(out / ".flexswing.lock")


def test_the_compile_note_is_said_only_when_a_chunk_is_left(capsys, tmp_path, monkeypatch):
    """On a terminal, 'compiling the numerical kernels' came before the folder was compared: a refused sweep
    or a rerun with nothing to do said it too, then answered at once (issue 21, item 6)."""
    import flexswing.cli.sweep as cli_sweep

    said = []
    monkeypatch.setattr(cli_sweep, "announce_compilation", lambda: said.append(1))
    out = tmp_path / "g"
    argv = ["sweep", "--grid", "tmax=80", "--grid", "tu=0.2,0.3", "--out", out, "--no-progress"]
    assert _run(capsys, *argv)[0] == 0 and said == [1]
    assert _run(capsys, *argv)[0] == 0 and said == [1]                          # nothing to do: no note
    code, _, err = _run(capsys, *argv[:2], "tmax=90", *argv[3:])
    assert code == 2 and "holds another sweep" in err and said == [1]          # refused: no note
