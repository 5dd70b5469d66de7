"""The virtual performance test: a grid of clubs, each planned at each swinger's capacity, in resumable chunks.

A *fit* grids club entries (``head_g``, ``ei``, any numeric club flag's key: docs/clubs.md) on top
of a base club's entries, builds every grid point's club as each swinger holds it, and plans it
at the swinger's capacity (:func:`flexswing.planning.capacity.plan_at_capacity`: the torque at the
peak, its duration fixed by the posture condition, the scan's swings on the batched loop). One
row per (club, swinger), the grid's last axis fastest and the swingers in turn at each club; a club whose plan
fails is a row with its status and NaNs. The work runs through the sweeps' machinery
(:func:`~flexswing.sweeps.run_sweep`: chunks, digest, resume, Dask) and its rows are written as
``fit.parquet`` and ``fit.csv``. :func:`fit_summary` finds each swinger's optimum (the largest
ball speed) and how flat it is (the clubs within :data:`FLAT_FRACTION` of it).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from flexswing.core.specs import ReleaseRule, SimulationOptions
from flexswing.core.swingers import Swinger
from flexswing.simulator.delivery import DELIVERY_COLUMNS
from flexswing.sweeps.catalogs import CatalogClub

FIT_CHUNK_CLUBS = 32          # clubs per chunk of a fit (default)
MAX_FIT_CLUBS = 200_000       # grid points times swingers
FLAT_FRACTION = 0.005         # the optimum's flat range: clubs within 0.5 % of the best ball speed
# A fit's columns after its swinger and the grid's axes (FitChunk's rows); the ball speed is read-time (READ_COLUMNS).
PLAN_COLUMNS = ("tu_s", "tmax_nm", "te_s", "t1_nm", "t2_nm", "switch_s")
FIT_COLUMNS = ("name", "point", "head_mass_kg", "club_moment_of_inertia_kgm2", "shaft_ei_nm2", "frequency_cpm",
               "swingweight", "swingweight_gin", "moi_butt_kgcm2", "peak_torque_nm", "family") + PLAN_COLUMNS + (
               "head_speed_mps", "efficiency", "theta_im_rad", "theta_im_error_rad", "release_time_s",
               "impact_time_s", "max_tip_deflection_m", "max_tip_slope_rad") + DELIVERY_COLUMNS + (
               "warnings", "status", "message", "simulations")


def fit_columns(axes: Sequence[str]) -> tuple[str, ...]:
    """A fit's columns: ``swinger``, the grid's axes (club entry keys, e.g. ``head_g``, ``ei``), then FIT_COLUMNS."""
    return ("swinger",) + tuple(axes) + FIT_COLUMNS


@dataclass(frozen=True)
class FitChunk:
    """Clubs of a fit, each planned at its swinger's capacity: one row per (swinger, club)."""

    index: int
    items: tuple[tuple[Swinger, CatalogClub, tuple[float, ...]], ...]   # (swinger, club, its axis values)
    axes: tuple[str, ...]
    release: ReleaseRule
    options: SimulationOptions

    @property
    def rows(self) -> int:
        return len(self.items)

    @property
    def clubs(self) -> tuple[CatalogClub, ...]:
        return tuple(club for _, club, _ in self.items)

    def compute_rows(self, threads: int | None = None):
        """The chunk's rows and their cost in swings (:func:`fit_rows`; ``threads`` as a torque chunk's,
        unused: each scan is one club's few swings)."""
        return fit_rows(self)


def _torque_values(plan) -> dict[str, float]:
    """The plan's torque in PLAN_COLUMNS (NaN where the swinger's family has no such parameter)."""
    out = dict.fromkeys(PLAN_COLUMNS, math.nan)
    if plan.torque is None:
        return out
    out["tu_s"] = plan.tu_s
    if plan.swinger.family == "trapezoid":
        out.update(tmax_nm=plan.torque.tmax_nm, te_s=plan.torque.te_s)
    else:
        t1, t2 = plan.swinger.plateaus_nm
        out.update(t1_nm=t1, t2_nm=t2, switch_s=plan.swinger.switch_fraction * plan.tu_s)
    return out


def fit_rows(chunk: FitChunk):
    """The chunk's rows (a DataFrame in :func:`fit_columns` order) and the swings they cost."""
    import pandas as pd

    from flexswing.planning.capacity import plan_at_capacity
    from flexswing.sweeps.chunks import normalized_frame

    rows, swings = [], 0
    for swinger, entry, values in chunk.items:
        p = plan_at_capacity(entry.club, swinger, release=chunk.release, options=chunk.options)
        swings += p.simulations
        s = p.summary()
        rows.append({"swinger": swinger.name, **dict(zip(chunk.axes, values)), "name": entry.name,
                     "point": entry.row - 1, "head_mass_kg": entry.club.head_mass_kg,
                     "club_moment_of_inertia_kgm2": entry.club.moment_of_inertia_kgm2, **entry.shop_quantities(),
                     "peak_torque_nm": swinger.peak_torque_nm, "family": swinger.family, **_torque_values(p),
                     "head_speed_mps": p.head_speed_mps, "efficiency": s.get("efficiency", math.nan),
                     "theta_im_rad": p.theta_im_rad, "theta_im_error_rad": s["theta_im_error_rad"],
                     **{k: s.get(k, math.nan) for k in ("release_time_s", "impact_time_s", "max_tip_deflection_m",
                                                        "max_tip_slope_rad") + DELIVERY_COLUMNS},
                     "warnings": "; ".join(s.get("warnings", ())), "status": p.status, "message": p.message,
                     "simulations": p.simulations})
    columns = fit_columns(chunk.axes)
    frame = pd.DataFrame(rows, columns=list(columns)).replace({None: math.nan})
    return normalized_frame(frame, columns), swings


def axis_rule(key: str) -> tuple:
    """The range a fit checks a gridded club entry against before any club is built: the entry's own limits
    in fitting units, else a positive number (an SI entry: the club's own checks then name a value it
    cannot take)."""
    from flexswing.clubs.entries import ENTRIES

    entry = {e.key: e for e in ENTRIES}[key]
    if entry.limits is not None:
        low, high, unit = entry.limits
        return (low, high, entry.low_open, unit, entry.file_text or key)
    return (0.0, math.inf, True, "", entry.file_text or key)


def fit_axis_values(key: str, text) -> np.ndarray:
    """A gridded club entry's values from ``START:STOP:STEP``, one value or a comma list (SweepError)."""
    from flexswing.sweeps.designs import parse_values

    return parse_values(str(text), key, where=f"--{key.replace('_', '-')}", rule=axis_rule(key))


def fit_chunks(spec: FitChunk, items, size: int) -> list[FitChunk]:
    """The (swinger, club) items cut into chunks of ``size``, each planned as ``spec``."""
    items = list(items)
    return [dataclasses.replace(spec, index=k, items=tuple(items[lo:lo + size]))
            for k, lo in enumerate(range(0, len(items), size))]


def _flat_range(rows, axes: Sequence[str], best: float) -> dict:
    flat = rows[rows["ball_speed_mps"] >= (1.0 - FLAT_FRACTION) * best]
    out = {"clubs": int(len(flat)), "fraction": FLAT_FRACTION}
    for c in axes:
        out[c] = [float(flat[c].min()), float(flat[c].max())]
    for c in ("swingweight_gin", "moi_butt_kgcm2", "club_moment_of_inertia_kgm2", "frequency_cpm"):
        out[c] = [float(flat[c].min()), float(flat[c].max())]
    return out


def fit_summary(table, axes: Sequence[str], swingers: Sequence[str]) -> list[dict]:
    """Each swinger's optimum: the club of the largest ball speed among its planned ("ok") rows, with its
    figures, the axes on whose edge it lies, and the flat range (every axis's span over the clubs within
    FLAT_FRACTION of that speed); and the best club whose swing stayed where the shaft model was
    validated (no warning; ``optimum_within_validity``, None when none did). A swinger with no planned
    club has ``optimum`` None and says why."""
    out = []
    for name in swingers:
        rows = table[(table["swinger"] == name)]
        ok = rows[(rows["status"] == "ok") & np.isfinite(rows["ball_speed_mps"])]
        statuses = {str(k): int(v) for k, v in rows["status"].value_counts().sort_index().items()}
        if ok.empty:
            out.append({"swinger": name, "clubs": int(len(rows)), "statuses": statuses, "optimum": None,
                        "flat": None, "reason": "no club of the grid was planned at this swinger's capacity"})
            continue
        best = ok.loc[ok["ball_speed_mps"].idxmax()]
        edges = [c for c in axes if float(best[c]) in (float(rows[c].min()), float(rows[c].max()))
                 and rows[c].nunique() > 1]
        valid = ok[ok["warnings"] == ""]
        out.append({"swinger": name, "clubs": int(len(rows)), "statuses": statuses,
                    "optimum": _club_figures(best, axes), "at_grid_edge": edges,
                    "flat": _flat_range(ok, axes, float(best["ball_speed_mps"])),
                    "beyond_validity": int(len(ok) - len(valid)),
                    "optimum_within_validity": (None if valid.empty else
                                                _club_figures(valid.loc[valid["ball_speed_mps"].idxmax()], axes))})
    return out


def _club_figures(row, axes: Sequence[str]) -> dict:
    """A fit row's club and its swing at capacity, JSON-ready: the axes' values, then the figures."""
    out = {c: float(row[c]) for c in axes}
    out.update({k: (row[k] if isinstance(row[k], str) else float(row[k])) for k in
                ("ball_speed_mps", "head_speed_mps", "efficiency", "head_mass_kg", "shaft_ei_nm2", "frequency_cpm",
                 "swingweight", "swingweight_gin", "moi_butt_kgcm2", "club_moment_of_inertia_kgm2", "tu_s",
                 "theta_im_error_rad", "max_tip_deflection_m", "warnings")})
    out["point"] = int(row["point"])
    return out


__all__ = ["FitChunk", "fit_rows", "fit_summary", "fit_columns", "fit_chunks", "fit_axis_values",
           "FIT_COLUMNS", "FIT_CHUNK_CLUBS", "FLAT_FRACTION", "MAX_FIT_CLUBS"]
