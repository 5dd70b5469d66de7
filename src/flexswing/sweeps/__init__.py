"""Sweeps at scale: many swings of a club, or many clubs planned at many speeds, in resumable chunks.

Two kinds of work, one machinery (docs/sweeps.md):

* **Torques** of one club: a parameter *grid* (every combination of the values given for
  a torque family's parameters: the trapezoid's ``tmax_nm``, ``tu_s`` and ``te_s`` by
  default, ``family=TwoStepFamily()``'s ``t1_nm``, ``t2_nm``, ``switch_s``, ...), a seeded
  *Latin hypercube* design over ranges, or any list of *points*. Each chunk is one batched
  call (:func:`flexswing.simulator.batch.run_batch` for trapezoids, ``run_torques`` for the
  family's torques) on one :class:`~flexswing.simulator.swing.PreparedSwing`, so it runs in
  the batched kernel where that applies. One row per swing.
* A **catalog** of clubs (a CSV, one club per row, the club flags' long names as columns)
  planned at every commanded head speed by :func:`flexswing.planning.planner.plan`; the club's
  calibration is made once (:func:`flexswing.planning.planner.calibrate`, cached) and serves every
  speed. One row per plan; a speed out of reach is a row with its status and NaNs.

The work list is cut into deterministic chunks. With ``out=DIR`` each finished chunk is
written atomically to ``DIR/chunks/chunk-000123.parquet``, the inputs, their digest and the
package version to ``DIR/sweep.json``; a rerun with the same inputs computes only the
missing (or unreadable) chunks, a rerun with other inputs is refused unless ``force``. At
the end ``DIR/results.parquet`` and ``DIR/results.csv`` are assembled from the chunks in
chunk order. The chunks run in this process or as tasks on a Dask cluster
(``dask_local=N`` or ``scheduler=ADDRESS``); a task is a pure function of its chunk's
inputs, so the rows are the same, bit for bit, whichever ran them.

pandas, pyarrow, scipy and Dask are imported only when a sweep needs them.
"""

from flexswing.sweeps.designs import (MAX_AXIS_VALUES, MAX_SWINGS, parse_values, parse_grid_spec, parse_range_spec, axis_name, grid_points,
                                      lhs_points, GridSpecError, SweepError, GRID_COLUMNS, CATALOG_COLUMNS, AXES,
                                      MANIFEST, grid_columns, short_name, sweep_parameters)
from flexswing.sweeps.catalogs import CatalogClub, read_catalog
from flexswing.sweeps.chunks import compute_chunk, TorqueChunk, CatalogChunk
from flexswing.sweeps.work import prepare_fit, prepare_sweep, SweepWork
from flexswing.sweeps.fits import FitChunk, fit_summary, FLAT_FRACTION
from flexswing.sweeps.store import chunk_path
from flexswing.sweeps.executors import WorkersCappedWarning, run_sweep
from flexswing.sweeps.sweeps import sweep

__all__ = [
    "MAX_AXIS_VALUES",
    "MAX_SWINGS",
    "sweep",
    "prepare_sweep",
    "prepare_fit",
    "FitChunk",
    "fit_summary",
    "FLAT_FRACTION",
    "run_sweep",
    "compute_chunk",
    "SweepWork",
    "TorqueChunk",
    "CatalogChunk",
    "CatalogClub",
    "read_catalog",
    "parse_values",
    "parse_grid_spec",
    "parse_range_spec",
    "axis_name",
    "grid_points",
    "lhs_points",
    "chunk_path",
    "WorkersCappedWarning",
    "GridSpecError",
    "SweepError",
    "GRID_COLUMNS",
    "CATALOG_COLUMNS",
    "AXES",
    "MANIFEST",
    "grid_columns",
    "short_name",
    "sweep_parameters",
]
