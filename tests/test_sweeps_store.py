"""flexswing.sweeps.store: chunks written atomically with their sweep's digest; a rerun computes only the missing ones.

The resume, damaged-chunk and kill -9 tests are moved unchanged from tests/test_sweeps.py;
the direct tests of read_chunk and open_store are new.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
import pytest

import flexswing as fs
import flexswing.sweeps as sweeps
from flexswing.sweeps.chunks import compute_chunk
from flexswing.sweeps.store import manifest_data, open_store, read_chunk, write_chunk, write_manifest
from flexswing.sweeps.work import prepare_sweep

from test_files import no_hang
from test_sweeps import GRID, _env, _same_bits, grid_table  # noqa: F401 (grid_table: a fixture)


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



def test_a_stored_chunk_is_read_back_only_by_its_own_sweep(tmp_path):
    """The chunk carries its sweep's digest and its index: another sweep's chunk, or a file moved, is not read."""
    work = prepare_sweep(grid=GRID, chunk_size=4)
    other = prepare_sweep(grid=GRID, chunk_size=4, club=fs.Club(shaft_ei_nm2=90.0))
    frame, stats = compute_chunk(work.chunks[1])
    open_store(tmp_path, work, force=False)
    write_chunk(tmp_path, work, frame, stats)
    assert sweeps.chunk_path(tmp_path, 1) == tmp_path / "chunks" / "chunk-000001.parquet"
    back, meta = read_chunk(tmp_path, work, 1)
    _same_bits(back, frame)
    assert meta["digest"] == work.digest and (meta["index"], meta["rows"], meta["swings"]) == (1, 4, 4)
    assert read_chunk(tmp_path, other, 1) is None
    os.replace(sweeps.chunk_path(tmp_path, 1), sweeps.chunk_path(tmp_path, 0))
    assert read_chunk(tmp_path, work, 0) is None and read_chunk(tmp_path, work, 1) is None


def test_a_folder_of_another_sweep_is_refused_unless_forced(tmp_path):
    work = prepare_sweep(grid=GRID, chunk_size=4)
    other = prepare_sweep(grid=GRID, chunk_size=4, tmax_nm=None, te_s=0.06)
    open_store(tmp_path, work, force=False)
    write_manifest(tmp_path, manifest_data(work, status="running"))
    assert json.loads((tmp_path / "sweep.json").read_text())["digest"] == work.digest
    open_store(tmp_path, work, force=False)                   # the same sweep: resumed
    with pytest.raises(sweeps.SweepError, match="holds another sweep.*they differ in: design"):
        open_store(tmp_path, other, force=False)
    open_store(tmp_path, other, force=True)                   # forced: cleared
    assert not (tmp_path / "sweep.json").exists() and (tmp_path / "chunks").is_dir()


# --- DIR: one writer, nothing written through a link (issue 20, items 3 and 7) --------------------------
@pytest.mark.parametrize("name", ["results.csv", "results.parquet", "sweep.json", "chunks", "chunks/chunk-000000.parquet"])
def test_a_link_inside_the_folder_is_refused_and_what_it_points_to_untouched(tmp_path, name):
    """A link at DIR/results.csv or DIR/chunks wrote (or, with --force, deleted) outside DIR; now refused
    before anything is written, --force or not."""
    out, outside = tmp_path / "out", tmp_path / "outside"
    outside.mkdir()
    (outside / "chunk-000000.parquet").write_bytes(b"precious")
    (out / "chunks").mkdir(parents=True)
    target = outside if name == "chunks" else outside / "chunk-000000.parquet"
    if name == "chunks":
        (out / "chunks").rmdir()
    if name.startswith("chunks/"):   # a sweep's own chunk replaced by a link: refused when resuming
        fs.sweep(grid=GRID, out=out, progress="none")
        (out / name).unlink()
    os.symlink(target, out / name)
    with pytest.raises(OSError, match="is a symbolic link .*never through a link"):
        fs.sweep(grid=GRID, out=out, progress="none")
    if name.startswith("chunks/"):   # --force removes the link inside DIR (never its target) and writes a file
        assert len(fs.sweep(grid=GRID, out=out, force=True, progress="none")) == 9
        assert not (out / name).is_symlink() and (out / name).is_file()
    else:
        with pytest.raises(OSError, match="is a symbolic link .*never through a link"):
            fs.sweep(grid=GRID, out=out, force=True, progress="none")
    assert (outside / "chunk-000000.parquet").read_bytes() == b"precious"
    assert sorted(p.name for p in outside.iterdir()) == ["chunk-000000.parquet"]
    assert not (out / ".flexswing.lock").exists()                 # the lock goes with the refused run


def test_a_second_writer_is_refused_naming_the_first(tmp_path):
    """While DIR is locked (another sweep writing it), a sweep there, --force or not, is refused at once,
    and the first one's files are untouched."""
    from flexswing.common.files import folder_lock

    out = tmp_path / "busy"
    fs.sweep(grid=GRID, out=out, progress="none")
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    with folder_lock(out, "a flexswing sweep"):
        for force in (False, True):
            with pytest.raises(sweeps.SweepError, match=rf"is in use: a flexswing sweep \(pid {os.getpid()} on "):
                fs.sweep(grid={"tmax": "60,70"}, out=out, force=force, progress="none")
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert len(fs.sweep(grid=GRID, out=out, progress="none")) == 9   # free again: resumed


def test_a_dangling_symlink_out_is_one_line(tmp_path):
    os.symlink(tmp_path / "gone", tmp_path / "out")
    with pytest.raises(sweeps.SweepError, match="is a symbolic link to .*gone.*, a folder that does not exist"):
        fs.sweep(grid=GRID, out=tmp_path / "out", progress="none")


LAYOUT_NAMES = ("results.csv", "results.parquet", "sweep.json", "chunks", "chunks/chunk-000000.parquet",
                "chunks/chunk-000001.parquet")
LAYOUT_KINDS = ("link_to_file", "link_to_dir", "dangling_link", "fifo", "directory")


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(layout=st.dictionaries(st.sampled_from(LAYOUT_NAMES), st.sampled_from(LAYOUT_KINDS), max_size=3),
       force=st.booleans())
def test_any_hostile_folder_layout_is_written_inside_or_refused(tmp_path_factory, layout, force):
    """Links, FIFOs and folders where a sweep writes: the sweep completes inside DIR or is refused in one
    error, never hangs, and nothing outside DIR changes."""
    base = tmp_path_factory.mktemp("layout")
    out, outside = base / "out", base / "outside"
    (outside / "sub").mkdir(parents=True)
    (outside / "file").write_bytes(b"precious")
    out.mkdir()
    for name, kind in sorted(layout.items(), key=lambda item: item[0].count("/")):
        path = out / name
        if "/" in name:
            if (out / "chunks").is_symlink() or ((out / "chunks").exists() and not (out / "chunks").is_dir()):
                continue
            (out / "chunks").mkdir(exist_ok=True)
        target = {"link_to_file": outside / "file", "link_to_dir": outside / "sub",
                  "dangling_link": outside / "gone"}.get(kind)
        if target is not None:
            os.symlink(target, path)
        elif kind == "fifo":
            os.mkfifo(path)
        else:
            path.mkdir()

    def snapshot():
        return sorted((str(p.relative_to(outside)), p.read_bytes() if p.is_file() else None)
                      for p in outside.rglob("*"))

    before = snapshot()
    with no_hang(60):
        try:
            df = fs.sweep(grid=GRID, chunk_size=4, out=out, force=force, progress="none")
        except (OSError, sweeps.SweepError) as exc:
            assert "\n" not in str(exc)
        else:
            assert len(df) == 9
            for name in ("results.csv", "results.parquet", "sweep.json"):
                assert (out / name).is_file() and not (out / name).is_symlink()
    assert snapshot() == before
    assert not (out / ".flexswing.lock").exists()


_FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, -0.0, 1e-5, 1e22, 5e-324]))
_TEXTS = st.text(alphabet=st.sampled_from(list('ab ,"\n\réD;')), max_size=6)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rows=st.lists(st.tuples(_FLOATS, st.integers(-2**62, 2**62), _TEXTS), min_size=0, max_size=8),
       name=_TEXTS.filter(bool))
def test_csv_text_is_pandas_to_csv_byte_for_byte(rows, name):
    """The sweep's results.csv writer: the text pandas writes (floats as repr, NaN empty, minimal quoting),
    for any floats, integers and strings, an odd column name included."""
    import pandas as pd

    from flexswing.sweeps.store import csv_text

    frame = pd.DataFrame({"x": pd.Series([r[0] for r in rows], dtype="float64"),
                          "n": pd.Series([r[1] for r in rows], dtype="int64"),
                          name: pd.Series([r[2] for r in rows], dtype=object)})
    assert csv_text(frame) == frame.to_csv(index=False, lineterminator="\n")


def test_csv_text_leaves_other_columns_to_pandas():
    import pandas as pd

    from flexswing.sweeps.store import csv_text

    frame = pd.DataFrame({"b": [True, False], "s": ["a", None], "f": pd.Series([1.5, 2.5], dtype="float32")})
    assert csv_text(frame) == frame.to_csv(index=False, lineterminator="\n")
