"""flexswing.sweeps.executors: serial or on Dask, the same bits; the run's arguments checked up front.

Moved unchanged from tests/test_sweeps.py; the argument checks are new.
"""

from __future__ import annotations

import os
import sys

import pandas as pd
import pytest

import flexswing as fs
import flexswing.sweeps as sweeps

from test_sweeps import GRID, _same_bits, grid_table  # noqa: F401 (grid_table: a fixture)
from test_sweeps_catalogs import catalog_run  # noqa: F401 (a fixture)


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



def test_the_run_arguments_are_checked_before_any_swing():
    work = sweeps.prepare_sweep(grid=GRID)
    with pytest.raises(fs.SpecError, match="progress"):
        sweeps.run_sweep(work, progress="loud")
    with pytest.raises(sweeps.SweepError, match="not both"):
        sweeps.run_sweep(work, dask_local=2, scheduler="tcp://localhost:8786")


def test_a_serial_run_in_memory_reports_its_cost(grid_table):
    table = sweeps.run_sweep(sweeps.prepare_sweep(grid=GRID, chunk_size=4), progress="none")
    _same_bits(table, grid_table)
    run, cost = table.attrs["sweep"]["run"], table.attrs["sweep"]["cost"]
    assert run["executor"] == "this process"
    assert (run["chunks_computed"], run["chunks_reused"]) == (3, 0)
    assert cost["swings"] == 9 and cost["statuses"] == {"impact": 9}


# --- a local cluster's size (issue 20, item 5) --------------------------------------------------------
from hypothesis import given, settings   # noqa: E402
from hypothesis import strategies as st   # noqa: E402

from flexswing.sweeps.executors import WORKER_MIN_BYTES, local_workers, machine_resources   # noqa: E402

GIB = 2**30


def test_a_thousand_workers_on_two_cores_are_capped_at_two():
    """--dask-local 1000 on 2 cores and 24 GiB gave each worker 24 MiB, and the nannies restarted them for ever."""
    workers, limit, note = local_workers(1000, 2, 24 * GIB)
    assert (workers, limit) == (2, 12 * GIB)
    assert note == ("a local Dask cluster of 1000 workers capped at 2: this process may use 2 cores "
                    "(one worker per core, threads_per_worker=1)")
    workers, limit, note = local_workers(64, 64, 2 * GIB)           # the memory is the bound
    assert workers == 4 and limit == GIB // 2 and "2.0 GiB of memory, 512 MiB a worker at least" in note
    assert local_workers(2, 16, 24 * GIB) == (2, 12 * GIB, None)    # nothing capped, nothing said
    with pytest.raises(sweeps.SweepError, match="needs at least 512 MiB a worker; this process may use 300 MiB"):
        local_workers(1, 4, 300 * 2**20)


@settings(max_examples=200, deadline=None)
@given(asked=st.integers(1, 1024), cores=st.integers(1, 512), memory=st.integers(WORKER_MIN_BYTES, 2**42))
def test_every_local_worker_has_a_core_and_its_memory(asked, cores, memory):
    workers, limit, note = local_workers(asked, cores, memory)
    assert 1 <= workers <= min(asked, cores) and workers * limit <= memory and limit >= WORKER_MIN_BYTES
    assert (note is None) == (workers == asked)


def test_the_machine_resources_are_this_process_s():
    cores, memory = machine_resources()
    assert 1 <= cores <= (os.cpu_count() or 1) and memory > WORKER_MIN_BYTES


def test_a_capped_cluster_says_so_in_one_line(monkeypatch, tmp_path, capsys):
    """The CLI prints the cap as one warning line and the summary names the cluster it ran on; the cluster
    itself is a stand-in (a real one is test_dask_gives_the_serial_bits', slow)."""
    pytest.importorskip("dask.distributed")
    import dask.distributed

    from flexswing.cli.main import main

    made = {}

    class FakeCluster:
        def __init__(self, n_workers, memory_limit, **kw):
            made.update(n_workers=n_workers, memory_limit=memory_limit)

        def close(self):
            pass

    class FakeClient:
        def __init__(self, cluster):
            pass

        def submit(self, fn, chunk, threads, **kw):
            import concurrent.futures
            f = concurrent.futures.Future()
            f.set_result(fn(chunk, threads))
            return f

        def close(self):
            pass

    monkeypatch.setattr(dask.distributed, "LocalCluster", FakeCluster)
    monkeypatch.setattr(dask.distributed, "Client", FakeClient)
    monkeypatch.setattr(dask.distributed, "as_completed", lambda futures: futures)
    monkeypatch.setattr(sweeps.executors, "machine_resources", lambda: (2, 24 * GIB))
    code = main(["sweep", "--grid", "tmax=80,90", "--dask-local", "1000", "--out", str(tmp_path / "d"),
                 "--no-progress"])
    out = capsys.readouterr()
    assert code == 0, out.err
    assert made == {"n_workers": 2, "memory_limit": 12 * GIB}
    assert out.err == ("flexswing sweep: warning: a local Dask cluster of 1000 workers capped at 2: this process may "
                       "use 2 cores (one worker per core, threads_per_worker=1)\n")
    assert "on a local Dask cluster of 2 workers (capped from 1000)" in out.out


# --- the folder's sweep compared before the club is built (issue 21, item 6) -----------------------------
def _no_club(monkeypatch):
    """Make building a club's swing (modes, the step's stability, the kernels) fail the test."""
    from flexswing.simulator import swing

    def built(*_, **__):
        raise AssertionError("the club's swing was built")

    monkeypatch.setattr(swing.PreparedSwing, "__init__", built)


def test_a_refused_sweep_builds_no_club(tmp_path, monkeypatch):
    """A folder holding another sweep is refused from the inputs' digest alone (it took 22-26 s: the club
    was built before the comparison)."""
    from flexswing.sweeps.store import manifest_data, open_store, write_manifest

    held = sweeps.prepare_sweep(grid=GRID, chunk_size=4)
    open_store(tmp_path, held, force=False)
    write_manifest(tmp_path, manifest_data(held, status="running"))
    _no_club(monkeypatch)
    with pytest.raises(sweeps.SweepError, match="holds another sweep.*they differ in: design"):
        fs.sweep(grid={"tmax": [90.0], "tu": [0.2]}, out=tmp_path, chunk_size=4)


def test_a_rerun_with_nothing_to_do_builds_no_club(tmp_path, monkeypatch, grid_table):
    fs.sweep(grid=GRID, out=tmp_path, chunk_size=4)
    _no_club(monkeypatch)
    again = fs.sweep(grid=GRID, out=tmp_path, chunk_size=4)
    assert again.attrs["sweep"]["run"]["chunks_computed"] == 0
    _same_bits(again, grid_table)


def test_a_bad_step_is_still_refused_before_any_swing_or_file(tmp_path):
    """The club's swing, built when the sweep runs, still refuses an unstable step before DIR is made, and in
    a folder of this sweep before a chunk is computed."""
    unstable = fs.SimulationOptions(dt_s=0.005)
    with pytest.raises(fs.SpecError, match="dt_s.*unstable"):
        fs.sweep(grid=GRID, options=unstable, out=tmp_path / "new")
    assert not (tmp_path / "new").exists()
    with pytest.raises(fs.SpecError, match="dt_s.*unstable"):
        fs.sweep(grid=GRID, options=unstable)


# --- the chunk size of a Dask sweep (issue 21, item 6) ----------------------------------------------------
@pytest.fixture
def two_cores(monkeypatch):
    from flexswing.sweeps import executors

    monkeypatch.setattr(executors, "machine_resources", lambda: (2, 8 * 2**30))


def test_a_dask_sweep_without_a_chunk_size_is_split_among_its_workers(two_cores):
    """One chunk of 5,000 swings on two workers left one idle (the README's example ran slower than serial)."""
    from flexswing.sweeps.executors import chunked_for

    work = sweeps.prepare_sweep(grid=GRID)                        # 9 swings: one chunk by default
    assert (work.inputs["chunk_size"], len(work.chunks)) == (5000, 1)
    for asked in (2, 8):                                          # 8 asked, capped at the 2 cores
        split = chunked_for(work, None, False, asked, None)
        assert [(c.first, c.rows) for c in split.chunks] == [(0, 5), (5, 4)]
        assert split.inputs["chunk_size"] == 5 and split.digest == sweeps.prepare_sweep(grid=GRID, chunk_size=5).digest
    assert chunked_for(work, None, False, None, None) is work                            # in this process: as cut
    given = sweeps.prepare_sweep(grid=GRID, chunk_size=9)
    assert chunked_for(given, None, False, 2, None) is given                             # given: kept
    clubs = pd.DataFrame({"name": ["a", "b", "c"], "ei": [100.0, 60.0, 80.0]})
    catalog = sweeps.prepare_sweep(catalog=clubs, head_speeds_mps=[40.0])
    assert [len(c.clubs) for c in chunked_for(catalog, None, False, 2, None).chunks] == [2, 1]
    assert [len(c.clubs) for c in catalog.chunks] == [3]


def test_a_folder_resumes_its_sweep_as_it_was_cut(tmp_path, two_cores):
    """A sweep begun on two workers (chunks of 5) resumes in this process, and the other way round, when no
    chunk size is given: the folder's own cut, not a refusal."""
    from flexswing.sweeps.executors import chunked_for
    from flexswing.sweeps.store import manifest_data, open_store, write_manifest

    held = sweeps.prepare_sweep(grid=GRID, chunk_size=5)
    open_store(tmp_path, held, force=False)
    write_manifest(tmp_path, manifest_data(held, status="running"))
    work = sweeps.prepare_sweep(grid=GRID)
    assert chunked_for(work, tmp_path, False, None, None).digest == held.digest
    assert chunked_for(work, tmp_path, False, 2, None).digest == held.digest
    assert chunked_for(work, tmp_path, True, None, None) is work                          # forced: afresh
    other = sweeps.prepare_sweep(grid={"tmax": [90.0]})
    assert chunked_for(other, tmp_path, False, 2, None) is other                          # another sweep: refused later
    assert chunked_for(sweeps.prepare_sweep(grid=GRID, chunk_size=3), tmp_path, False, None, None).inputs[
        "chunk_size"] == 3                                                                # given: refused later


@pytest.mark.slow   # a local Dask cluster of worker processes
def test_a_dask_sweep_is_cut_for_its_workers_and_resumes_here(tmp_path, grid_table):
    pytest.importorskip("dask.distributed")
    local = fs.sweep(grid=GRID, out=tmp_path, dask_local=2)
    summary = local.attrs["sweep"]
    workers = summary["run"]["executor"]
    assert summary["chunks"] == (2 if "2 workers" in workers else 1), workers
    _same_bits(local, grid_table)
    again = fs.sweep(grid=GRID, out=tmp_path)                   # this process, no chunk size: the folder's cut
    assert again.attrs["sweep"]["run"]["chunks_reused"] == summary["chunks"]
    assert again.attrs["sweep"]["run"]["chunks_computed"] == 0
