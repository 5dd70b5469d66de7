"""The tasks of a sweep: a chunk of torques of one club (the batched loop) or of catalog clubs planned at every speed; a chunk's rows are a pure function of its inputs."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from flexswing.core.specs import (Club, ReleaseAtZeroCrossing, ReleaseRule, Robot, ShaftModel, SimulationOptions)
from flexswing.core.torque import TorqueFamily
from flexswing.sweeps.designs import CATALOG_COLUMNS, INT_COLUMNS, STRING_COLUMNS, grid_columns, trapezoid_sweep
from flexswing.sweeps.catalogs import CatalogClub
from flexswing.simulator.delivery import DELIVERY_COLUMNS


# --- chunks: the tasks -----------------------------------------------------------------------------
@dataclass(frozen=True)
class TorqueChunk:
    """Swings ``first`` .. ``first + len - 1`` of a torque sweep: one batched call on one PreparedSwing.

    ``values``: the swings' values of ``family``'s sweep parameters, by name in the family's
    order; each is also an attribute (``chunk.tmax_nm``).
    """

    index: int
    first: int
    club: Club
    robot: Robot
    release: ReleaseRule
    options: SimulationOptions
    method: str
    family: TorqueFamily
    values: dict

    def __getattr__(self, name: str):
        values = self.__dict__.get("values")
        if values is not None and name in values:
            return values[name]
        raise AttributeError(name)

    @property
    def rows(self) -> int:
        return len(next(iter(self.values.values())))


@dataclass(frozen=True)
class CatalogChunk:
    """Clubs of a catalog, each planned at every speed: one row per (club, speed), clubs outermost."""

    index: int
    clubs: tuple[CatalogClub, ...]
    speeds_mps: tuple[float, ...]
    robot: Robot
    options: SimulationOptions
    te_s: float
    method: str
    bounds: Any

    @property
    def rows(self) -> int:
        return len(self.clubs) * len(self.speeds_mps)


def normalized_frame(df, columns: Sequence[str]):
    """The frame with the columns in order and fixed dtypes (strings, int64, float64), as read back from parquet."""
    df = df.loc[:, list(columns)].copy()
    for c in columns:
        if c in STRING_COLUMNS:
            df[c] = df[c].astype(str)
        elif c in INT_COLUMNS:
            df[c] = df[c].astype("int64")
        else:
            df[c] = df[c].astype("float64")
    return df.reset_index(drop=True)


def family_torques(family: TorqueFamily, values) -> list:
    """The torques of a family at columns of its sweep parameters' values (``family.sweep_torque``, swing by swing)."""
    return [family.sweep_torque(*(float(v) for v in row)) for row in zip(*values.values())]


def _run_family(prepared, family: TorqueFamily, values, threads: int | None) -> dict:
    """The swings through the batched loop: the trapezoid's as arrays (run_batch, its knots built at
    once: building 5,000 TrapezoidTorques costs a tenth of a chunk), another family's torques through
    run_torques."""
    from flexswing.simulator.batch import run_batch, run_torques

    if trapezoid_sweep(family):
        return run_batch(prepared, values["tmax_nm"], values["tu_s"], values["te_s"], threads=threads)
    return run_torques(prepared, family_torques(family, values), threads=threads)


def _torque_rows(chunk: TorqueChunk, threads: int | None = None):
    import pandas as pd

    from flexswing.simulator.batch import warnings_of
    from flexswing.simulator.swing import PreparedSwing

    prepared = PreparedSwing(chunk.club, chunk.robot, chunk.release, chunk.options, chunk.method)
    cols = _run_family(prepared, chunk.family, chunk.values, threads)
    cols["warnings"] = ["; ".join(w) for w in warnings_of(prepared, cols)]
    columns = grid_columns(chunk.family)
    data = {name: (chunk.values[name] if name in chunk.values else cols[name]) for name in columns if name != "swing"}
    data["status"] = [str(s) for s in cols["status"]]
    data["swing"] = np.arange(chunk.first, chunk.first + chunk.rows, dtype=np.int64)
    return normalized_frame(pd.DataFrame(data), columns), chunk.rows


def _failure_status(message: str) -> str:
    if "out of reach" in message or "cannot be met" in message:
        return "out_of_reach"
    if "did not converge" in message:
        return "not_converged"
    return "not_planned"


def _calibration(entry: CatalogClub, chunk: CatalogChunk):
    """The club's calibration, made the way :func:`flexswing.planning.planner.plan` makes it, so that every
    plan of the club finds it in calibrate()'s cache instead of calibrating again."""
    from flexswing.planning.planner import calibrate
    from flexswing.simulator.swing import stable_options

    options = chunk.options
    if options.shaft_model is ShaftModel.EXACT:   # plan() plans on the stiffened model first
        options = dataclasses.replace(options, shaft_model=ShaftModel.STIFFENED)
    options, _ = stable_options(chunk.robot, entry.club, options)
    return calibrate(entry.club, chunk.robot, te_s=chunk.te_s, bounds=chunk.bounds, fit_speed_range_mps=(32.0, 43.0),
                     release=ReleaseAtZeroCrossing(), options=options)


def _catalog_rows_of(chunk: CatalogChunk):
    import pandas as pd

    from flexswing.planning.planner import PlanningError, plan

    rows, swings = [], 0
    nan = math.nan
    for entry in chunk.clubs:
        cal = _calibration(entry, chunk)
        swings += cal.simulations
        shop = entry.shop_quantities()
        for speed in chunk.speeds_mps:
            row = {"name": entry.name, "head_speed_cmd_mps": speed, "te_s": chunk.te_s,
                   "calibration_simulations": cal.simulations, "catalog_row": entry.row, **shop}
            try:
                p = plan(entry.club, speed, chunk.robot, chunk.method, te_s=chunk.te_s, bounds=chunk.bounds,
                         options=chunk.options)
            except PlanningError as exc:
                row.update(tmax_nm=nan, tu_s=nan, head_speed_mps=nan, theta_im_rad=nan, e_hv_percent=nan,
                           status=_failure_status(str(exc)), theta_im_error_rad=nan, release_time_s=nan,
                           impact_time_s=nan, max_tip_deflection_m=nan, max_tip_slope_rad=nan,
                           **dict.fromkeys(DELIVERY_COLUMNS, nan), warnings="", simulations=0, message=str(exc))
            else:
                row.update(tmax_nm=p.tmax_nm, tu_s=p.tu_s, te_s=p.te_s, head_speed_mps=p.head_speed_mps,
                           theta_im_rad=p.theta_im_rad, e_hv_percent=p.e_hv_percent, status=p.status,
                           theta_im_error_rad=p.theta_im_error_rad, release_time_s=p.swing.release_time_s,
                           impact_time_s=p.swing.impact_time_s, max_tip_deflection_m=p.swing.max_tip_deflection_m,
                           max_tip_slope_rad=p.swing.max_tip_slope_rad,
                           **{k: nan if v is None else v for k, v in p.swing.delivery.summary().items()},
                           warnings="; ".join(p.swing.warnings),
                           simulations=p.simulations + 1, message=p.message)
                swings += p.simulations + 1
            rows.append(row)
    return normalized_frame(pd.DataFrame(rows, columns=list(CATALOG_COLUMNS)), CATALOG_COLUMNS), swings


def compute_chunk(chunk, threads: int | None = None) -> tuple[Any, dict]:
    """One chunk's rows as a DataFrame, and its cost: a pure function of the chunk (the Dask task).

    Returns ``(frame, {"index", "rows", "swings", "seconds"})``; the frame has the sweep's
    columns with fixed dtypes, the same bits in whatever process it runs. ``threads``: the
    batched loop's threads (default: its own, one per core; a Dask task takes 1, the
    cluster's workers being the parallelism). Each swing is integrated on its own, so the
    thread count changes the time, not the bits.
    """
    t0 = time.perf_counter()
    if isinstance(chunk, TorqueChunk):
        frame, swings = _torque_rows(chunk, threads)
    elif isinstance(chunk, CatalogChunk):
        frame, swings = _catalog_rows_of(chunk)
    elif hasattr(chunk, "compute_rows"):   # a kind of chunk that computes its own rows (a fit's FitChunk)
        frame, swings = chunk.compute_rows(threads)
    else:
        raise TypeError(f"not a sweep chunk: {chunk!r}")
    return frame, {"index": chunk.index, "rows": len(frame), "swings": int(swings),
                   "seconds": time.perf_counter() - t0}
