"""flexswing.sweeps.executors: serial or on Dask, the same bits; the run's arguments checked up front.

Moved unchanged from tests/test_sweeps.py; the argument checks are new.
"""

from __future__ import annotations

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
