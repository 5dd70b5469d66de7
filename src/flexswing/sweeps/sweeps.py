"""Sweeps at scale: many swings of a club, or many clubs planned at many speeds, in resumable chunks.

Two kinds of work, one machinery (docs/sweeps.md):

* **Torques** of one club: a parameter *grid* (every combination of the values given for
  ``tmax_nm``, ``tu_s`` and ``te_s``), a seeded *Latin hypercube* design over ranges, or
  any list of *points*. Each chunk is one :func:`flexswing.simulator.batch.run_batch` call on one
  :class:`~flexswing.simulator.swing.PreparedSwing`, so it runs in the batched kernel where that
  applies. One row per swing.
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

from __future__ import annotations

import dataclasses
import enum
import hashlib
import io
import json
import math
import os
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from flexswing.common.files import LocatedFileError, atomic_write
from flexswing.core.specs import (Club, ReleaseAtZeroCrossing, ReleaseRule, Robot, ShaftModel, SimulationOptions,
                                  SpecError)
from flexswing.core.torque import TrapezoidTorque

# --- the torque parameters -------------------------------------------------------------------
AXES = ("tmax_nm", "tu_s", "te_s")                  # the order of a grid's product (te varies fastest)
SHORT_NAMES = {"tmax": "tmax_nm", "tu": "tu_s", "te": "te_s"}
_SHORT_OF = {v: k for k, v in SHORT_NAMES.items()}
DEFAULT_TORQUE = {"tmax_nm": TrapezoidTorque.tmax_nm, "tu_s": TrapezoidTorque.tu_s, "te_s": 0.050}
# column -> (low, high, low_open, unit, what)
_RULES = {
    "tmax_nm": (0.0, 5000.0, False, "N m", "Tmax"),
    "tu_s": (0.0, 5.0, True, "s", "Tu"),
    "te_s": (0.0, 5.0, False, "s", "Te"),
    "head_speed_mps": (0.0, 150.0, True, "m/s", "the head speed"),
}
MAX_AXIS_VALUES = 100_000
MAX_SWINGS = 20_000_000
GRID_CHUNK_SWINGS = 5000      # swings per chunk of a torque sweep (default)
CATALOG_CHUNK_CLUBS = 4       # clubs per chunk of a catalog sweep (default)

# Output columns: the contract first, then the extras.
GRID_COLUMNS = ("tmax_nm", "tu_s", "te_s", "head_speed_mps", "theta_im_rad", "release_time_s", "impact_time_s",
                "status", "theta_im_time_s", "energy_error", "swing")
CATALOG_COLUMNS = ("name", "head_speed_cmd_mps", "tmax_nm", "tu_s", "te_s", "head_speed_mps", "theta_im_rad",
                   "e_hv_percent", "status", "theta_im_error_rad", "release_time_s", "impact_time_s",
                   "simulations", "calibration_simulations", "catalog_row", "message")
_STRING_COLUMNS = ("status", "name", "message")
_INT_COLUMNS = ("swing", "simulations", "calibration_simulations", "catalog_row")

MANIFEST = "sweep.json"
FORMAT = "flexswing-sweep/1"
_META_KEY = b"flexswing.sweep"


class GridSpecError(SpecError):
    """A grid, range or value list that cannot be read: the message says what is wrong and how to write it."""

    def __init__(self, field_name: str, value: Any, allowed: str, message: str | None = None):
        super().__init__(field_name, value, allowed)
        self.message = message or f"{field_name} = {value!r}: {allowed}"
        self.args = (self.message,)

    def __str__(self) -> str:
        return self.message

    def __reduce__(self):
        return type(self), (self.field_name, self.value, self.allowed, self.message)


class SweepError(ValueError):
    """A sweep that cannot run as asked: a DIR holding another sweep, Dask missing, a scheduler out of reach."""


# --- value lists: START:STOP:STEP, a value, a comma list ------------------------------------------
def axis_name(text: str, label: str = "grid") -> str:
    """The column a grid name stands for: tmax -> tmax_nm, tu -> tu_s, te -> te_s (column names too)."""
    key = str(text).strip().lower().replace("-", "_")
    if key in SHORT_NAMES:
        return SHORT_NAMES[key]
    if key in AXES:
        return key
    raise GridSpecError(label, text, "tmax, tu or te",
                        f"{label}: unknown name {str(text).strip()!r}: use tmax (N m), tu (s) or te (s)")


def _float(text: str, where: str, spec: str) -> float:
    try:
        x = float(text)
    except (TypeError, ValueError):
        raise GridSpecError(where, spec, "numbers",
                            f"{where} {spec!r}: {str(text).strip()!r} is not a number") from None
    if not math.isfinite(x):
        raise GridSpecError(where, spec, "finite numbers", f"{where} {spec!r}: {str(text).strip()!r} is not finite")
    return x


def _ms_hint(spec: str, short: str) -> str:
    """``tu=116`` -> ``tu=0.116``: the same spec with every number divided by 1000."""
    def div(m):
        return f"{float(m.group(0)) / 1000:g}"
    return f"{short}=" + re.sub(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", div, spec)


def _check_values(column: str, values: np.ndarray, where: str, spec: str) -> None:
    """Every value within the column's range; a Tu or Te beyond 5 s is taken for milliseconds."""
    lo, hi, lo_open, unit, what = _RULES[column]
    short = _SHORT_OF.get(column, column)
    for v in np.atleast_1d(values):
        v = float(v)
        if (lo_open and v <= lo) or v < lo:
            above = "above" if lo_open else "at least"
            raise GridSpecError(where, spec, f"{above} {lo:g} {unit}",
                                f"{where} {spec!r}: {what} {v:g} {unit} is out of range: it must be {above} "
                                f"{lo:g} {unit} and at most {hi:g} {unit}")
        if v > hi:
            if unit == "s" and v <= 5000.0:
                raise GridSpecError(where, spec, f"at most {hi:g} s",
                                    f"{where} {spec!r}: {short} is in seconds, and {v:g} s is beyond {hi:g} s; "
                                    f"for milliseconds give {_ms_hint(spec, short)}")
            raise GridSpecError(where, spec, f"at most {hi:g} {unit}",
                                f"{where} {spec!r}: {what} {v:g} {unit} is out of range: at most {hi:g} {unit}")


def parse_values(text: str, column: str, *, label: str = "grid", where: str | None = None) -> np.ndarray:
    """The values a text gives: ``START:STOP:STEP`` (STOP included when it lands on the grid,
    to 1e-9 of a step), one value (``0.05``) or a comma list (``0.1,0.12``), in the column's
    unit (tmax_nm: N m; tu_s, te_s: s; head_speed_mps: m/s).

    A range gives sorted values within [START, STOP], rounded to 12 significant digits (so
    ``0.1:0.3:0.1`` is 0.1, 0.2, 0.3); a list keeps its order. Raises :class:`GridSpecError`
    (a SpecError, so a ValueError) whose message begins with ``where`` (default: the label
    and the name) and says what is wrong.

    >>> parse_values("20:60:20", "tmax_nm").tolist()
    [20.0, 40.0, 60.0]
    >>> parse_values("0.1,0.12", "tu_s").tolist()
    [0.1, 0.12]
    """
    if column not in _RULES:
        raise GridSpecError(label, column, ", ".join(_RULES), f"{label}: unknown column {column!r}")
    spec = str(text).strip()
    short = _SHORT_OF.get(column, column)
    if where is None:
        where = f"{label} {short}" if column in AXES else label
    form = "START:STOP:STEP, one value or a comma list"
    if not spec:
        raise GridSpecError(where, spec, form, f"{where}: no values: give {form}")
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise GridSpecError(where, spec, form, f"{where} {spec!r}: a range is START:STOP:STEP "
                                                   f"(e.g. 20:200:10), not {len(parts)} parts")
        start, stop, step = (_float(p, where, spec) for p in parts)
        _check_values(column, np.array([start, stop]), where, spec)
        if not step > 0.0:
            raise GridSpecError(where, spec, "STEP > 0", f"{where} {spec!r}: STEP must be above 0")
        if stop < start:
            raise GridSpecError(where, spec, "STOP >= START", f"{where} {spec!r}: STOP is below START")
        n_steps = (stop - start) / step
        if not n_steps < MAX_AXIS_VALUES:
            raise GridSpecError(where, spec, f"at most {MAX_AXIS_VALUES} values",
                                f"{where} {spec!r}: more than {MAX_AXIS_VALUES:,} values; take a larger STEP")
        count = int(math.floor(n_steps + 1e-9)) + 1
        raw = start + np.arange(count) * step
        values = np.array([float(f"{v:.12g}") for v in raw])
        values = np.unique(np.clip(values, start, stop))
    else:
        pieces = spec.split(",")
        if len(pieces) > MAX_AXIS_VALUES:
            raise GridSpecError(where, spec, f"at most {MAX_AXIS_VALUES} values",
                                f"{where}: more than {MAX_AXIS_VALUES:,} values")
        values = np.array([_float(p, where, spec) for p in pieces])
    _check_values(column, values, where, spec)
    return values


def parse_grid_spec(text: str, label: str = "--grid") -> tuple[str, np.ndarray]:
    """``NAME=VALUES`` (``tmax=20:200:10``, ``tu=0.1,0.12``, ``te=0.05``) -> (column, values).

    >>> name, values = parse_grid_spec("tu=0.1:0.12:0.01")
    >>> name, values.tolist()
    ('tu_s', [0.1, 0.11, 0.12])
    """
    name, eq, values = str(text).partition("=")
    if not eq:
        raise GridSpecError(label, text, "NAME=VALUES",
                            f"{label} {str(text)!r}: give NAME=VALUES, e.g. tmax=20:200:10 or tu=0.1,0.12")
    column = axis_name(name, label)
    return column, parse_values(values, column, label=label)


def parse_range_spec(text: str, label: str = "--range") -> tuple[str, tuple[float, float]]:
    """``NAME=LOW:HIGH`` (``tmax=20:200``) -> (column, (low, high)) with low < high."""
    name, eq, rng = str(text).partition("=")
    if not eq:
        raise GridSpecError(label, text, "NAME=LOW:HIGH", f"{label} {str(text)!r}: give NAME=LOW:HIGH, e.g. tmax=20:200")
    column = axis_name(name, label)
    return column, _range(rng, column, label)


def _range(value, column: str, label: str) -> tuple[float, float]:
    short = _SHORT_OF[column]
    where = f"{label} {short}"
    if isinstance(value, str):
        spec = value.strip()
        parts = spec.split(":")
        if len(parts) != 2:
            raise GridSpecError(where, spec, "LOW:HIGH", f"{where} {spec!r}: a range is LOW:HIGH (e.g. 20:200)")
        lo, hi = (_float(p, where, spec) for p in parts)
    else:
        try:
            lo, hi = (float(v) for v in value)
        except (TypeError, ValueError):
            raise GridSpecError(where, value, "(low, high)", f"{where} {value!r}: give (low, high)") from None
        spec = f"{lo!r}:{hi!r}"
        for v in (lo, hi):
            if not math.isfinite(v):
                raise GridSpecError(where, value, "finite numbers", f"{where} {value!r}: not finite")
    _check_values(column, np.array([lo, hi]), where, spec)
    if not lo < hi:
        raise GridSpecError(where, spec, "LOW < HIGH", f"{where} {spec!r}: LOW must be below HIGH")
    return lo, hi


def _axis_values(column: str, value, label: str, where: str | None = None) -> np.ndarray:
    """A grid axis given as a spec string, a number or numbers (checked the same way)."""
    where = where or f"{label} {_SHORT_OF[column]}"
    if isinstance(value, str):
        return parse_values(value, column, label=label, where=where)
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise GridSpecError(where, value, "numbers", f"{where}: {value!r} are not numbers") from None
    if arr.ndim != 1 or arr.size == 0:
        raise GridSpecError(where, value, "a list of numbers", f"{where}: give one or more numbers")
    if not np.all(np.isfinite(arr)):
        raise GridSpecError(where, value, "finite numbers", f"{where}: not every value is finite")
    _check_values(column, arr, where, ",".join(f"{v:g}" for v in arr[:6]))
    return arr


def _fixed_values(fixed: Mapping[str, Any] | None, skip: Sequence[str]) -> dict[str, float]:
    """The torque parameters not swept: given, or TrapezoidTorque's defaults (Te 0.05 s)."""
    out = {}
    for column in AXES:
        if column in skip:
            continue
        value = (fixed or {}).get(column)
        value = DEFAULT_TORQUE[column] if value is None else value
        if isinstance(value, str):
            arr = parse_values(value, column, where=column)
        else:
            arr = _axis_values(column, [value], "", where=column)
        if arr.size != 1:
            raise GridSpecError(column, value, "one value", f"{column} {value!r}: give one value")
        out[column] = float(arr[0])
    return out


def _check_pairs(points: Mapping[str, np.ndarray]) -> None:
    """Every swing's Tu at least its Te (the trapezoid's plateau fits in it)."""
    tu, te = points["tu_s"], points["te_s"]
    bad = np.flatnonzero(~(tu >= te))
    if bad.size:
        k = int(bad[0])
        raise GridSpecError("tu_s", float(tu[k]), "at least te_s",
                            f"swing {k}: Tu {tu[k]:g} s is shorter than the plateau Te {te[k]:g} s: every Tu must "
                            f"be at least Te (set te, or sweep tu from {te.max():g} s)")


def _per_column(entries: Mapping[str, Any], label: str, parse) -> dict[str, Any]:
    """{column: parse(column, value)} for each (name, value) of ``entries``; each column once."""
    out = {}
    for name, value in entries.items():
        column = axis_name(name, label)
        if column in out:
            raise GridSpecError(label, name, "each name once", f"{label}: {_SHORT_OF[column]} is given twice")
        out[column] = parse(column, value)
    return out


def grid_axes(axes: Mapping[str, Any], label: str = "grid") -> dict[str, np.ndarray]:
    """The values of each axis of a grid, keyed by column (names: tmax/tu/te or the columns)."""
    if not isinstance(axes, Mapping):
        raise GridSpecError(label, axes, "a mapping", f"{label}: give a mapping of names to values, e.g. "
                                                      "{'tmax': '20:200:10', 'tu': [0.1, 0.2]}")
    values = _per_column(axes, label, lambda column, value: _axis_values(column, value, label))
    if not values:
        raise GridSpecError(label, axes, "at least one axis", f"{label}: give at least one of tmax, tu, te")
    return values


def grid_points(axes: Mapping[str, Any], fixed: Mapping[str, Any] | None = None,
                label: str = "grid") -> dict[str, np.ndarray]:
    """Every combination of the axes' values (tmax-major, te fastest), the other parameters ``fixed``.

    ``axes`` maps names (tmax/tu/te or the columns) to spec strings or numbers.

    >>> pts = grid_points({"tmax": "80:100:20", "tu": [0.2, 0.3]})
    >>> pts["tmax_nm"].tolist(), pts["tu_s"].tolist(), pts["te_s"].tolist()
    ([80.0, 80.0, 100.0, 100.0], [0.2, 0.3, 0.2, 0.3], [0.05, 0.05, 0.05, 0.05])
    """
    values = grid_axes(axes, label)
    consts = _fixed_values(fixed, skip=tuple(values))
    for column in AXES:
        if column in values and fixed is not None and fixed.get(column) is not None:
            raise GridSpecError(label, column, "a grid or a fixed value",
                                f"{label}: {_SHORT_OF[column]} is both swept and given a fixed value")
    n = math.prod(len(v) for v in values.values())
    if n > MAX_SWINGS:
        raise GridSpecError(label, n, f"at most {MAX_SWINGS} swings",
                            f"{label}: {n:,} combinations, more than {MAX_SWINGS:,}: split the sweep or take larger steps")
    axes_in_order = [values.get(c, np.array([consts.get(c, math.nan)])) for c in AXES]
    mesh = np.meshgrid(*axes_in_order, indexing="ij")
    points = {c: np.ascontiguousarray(m.ravel()) for c, m in zip(AXES, mesh)}
    _check_pairs(points)
    return points


def _lhs_unit(n: int, d: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    try:
        engine = qmc.LatinHypercube(d, seed=seed)
    except TypeError:   # a SciPy that took ``seed`` away: ``rng`` is the same generator
        engine = qmc.LatinHypercube(d, rng=np.random.default_rng(seed))
    return engine.random(n)


def _int(value, name: str, low: int, high: int) -> int:
    if isinstance(value, bool):
        raise SpecError(name, value, f"an integer in [{low}, {high}]")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise SpecError(name, value, f"an integer in [{low}, {high}]") from None
    if not (math.isfinite(x) and x == int(x) and low <= x <= high):
        raise SpecError(name, value, f"an integer in [{low}, {high}]")
    return int(x)


def lhs_points(n: int, ranges: Mapping[str, Any], seed: int = 0, fixed: Mapping[str, Any] | None = None,
               label: str = "range") -> dict[str, np.ndarray]:
    """A Latin hypercube design of ``n`` swings over ``ranges`` (name -> (low, high) or "LOW:HIGH"),
    drawn by ``scipy.stats.qmc.LatinHypercube(d, seed=seed)``; dimensions in the order tmax, tu, te.
    """
    n = _int(n, "lhs", 1, MAX_SWINGS)
    seed = _int(seed, "seed", 0, 2**63 - 1)
    bounds = _per_column(ranges, label, lambda column, value: _range(value, column, label))
    if not bounds:
        raise GridSpecError(label, ranges, "at least one range", f"{label}: give at least one range (tmax, tu or te)")
    consts = _fixed_values(fixed, skip=tuple(bounds))
    columns = [c for c in AXES if c in bounds]
    unit = _lhs_unit(n, len(columns), seed)
    points = {}
    for c in AXES:
        if c in bounds:
            lo, hi = bounds[c]
            points[c] = np.ascontiguousarray(lo + unit[:, columns.index(c)] * (hi - lo))
        else:
            points[c] = np.full(n, consts[c])
    if "tu_s" in bounds and "te_s" in bounds and bounds["tu_s"][0] < bounds["te_s"][1]:
        raise GridSpecError(label, bounds["tu_s"], "Tu's range above Te's",
                            f"{label}: the lowest Tu {bounds['tu_s'][0]:g} s is below the highest Te "
                            f"{bounds['te_s'][1]:g} s: every Tu must be at least its Te")
    _check_pairs(points)
    return points


def _points_from(points) -> dict[str, np.ndarray]:
    """Swings given one by one: a mapping or DataFrame with tmax_nm, tu_s and te_s (or some, others default)."""
    cols = {axis_name(k, "points"): v for k, v in dict(points).items()}
    arrays = {c: np.atleast_1d(np.asarray(v, dtype=float)) for c, v in cols.items()}
    lengths = {len(a) for a in arrays.values()}
    if len(lengths) != 1 or not arrays:
        raise GridSpecError("points", sorted(arrays), "columns of one length", "points: give columns of one length")
    n = lengths.pop()
    if n > MAX_SWINGS:
        raise GridSpecError("points", n, f"at most {MAX_SWINGS}", f"points: more than {MAX_SWINGS:,} swings")
    out = {}
    for c in AXES:
        a = arrays.get(c, np.full(n, DEFAULT_TORQUE[c]))
        if not np.all(np.isfinite(a)):
            raise GridSpecError(f"points {c}", a, "finite numbers", f"points {c}: not every value is finite")
        _check_values(c, a, f"points {_SHORT_OF[c]}", "values")
        out[c] = np.ascontiguousarray(a)
    _check_pairs(out)
    return out


# --- the catalog of clubs ------------------------------------------------------------------------
_CATALOG_EXTRA = ("club", "club_file")


def _catalog_keys() -> tuple[str, ...]:
    from flexswing.clubs.entries import FITTING_KEYS, READING_KEYS, SI_KEYS

    return ("name",) + _CATALOG_EXTRA + SI_KEYS + FITTING_KEYS + READING_KEYS + ("source", "description")


_TEXT_KEYS = ("name", "club", "club_file", "shaft_profile", "swingweight", "source", "description")
# A SpecError's field -> the catalog column (entries' own keys map to themselves).
_FIELD_KEY = {"Club.shaft_ei_nm2": "ei", "Club.shaft_mass_kg": "shaft_mass", "Club.head_mass_kg": "head_mass",
              "Club.moment_of_inertia_kgm2": "ic", "Club.head_inertia_kgm2": "head_inertia",
              "Club.shaft_length_m": "shaft_length", "Club.head_radius_m": "head_radius", "frequency_cpm": "cpm",
              "clamp_m": "clamp_in", "tip_weight_kg": "tip_weight_g"}


@dataclass(frozen=True)
class CatalogClub:
    """One club of a catalog: its row (1-based), its name, the entries as read and the club as the robot holds it."""

    row: int
    name: str
    club: Club
    entries: tuple[tuple[str, Any], ...] = ()
    warnings: tuple[str, ...] = ()


def _column_key(cell: str) -> str:
    return str(cell).strip().lstrip("-").strip().lower().replace("-", "_").replace(" ", "_")


def _catalog_rows(catalog) -> tuple[str, Path | None, int | None, list[str], list[tuple[int | None, list]]]:
    """(label, folder for relative paths, header line, header, [(line, cells)]) of a CSV path or a DataFrame."""
    if hasattr(catalog, "columns") and hasattr(catalog, "itertuples"):   # a pandas DataFrame
        header = [str(c) for c in catalog.columns]
        rows = [(None, list(r)) for r in catalog.itertuples(index=False, name=None)]
        if not rows:
            raise LocatedFileError("catalog", "the catalog has no club")
        return "catalog", None, None, header, rows
    import csv

    path = Path(catalog)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            lines = [(n, r) for n, r in enumerate(csv.reader(fh), 1)
                     if any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise LocatedFileError(path, f"cannot read the catalog ({getattr(exc, 'strerror', None) or exc})") from None
    if not lines:
        raise LocatedFileError(path, "the catalog is empty: give a header (name, ei, head_mass, ... or name, club, "
                                     "cpm, head_g, ...) and one club per row", line=1)
    (header_line, header), body = lines[0], lines[1:]
    if not body:
        raise LocatedFileError(path, "the catalog has a header but no club", line=header_line)
    return str(path), path.parent, header_line, list(header), [(n, r) for n, r in body]


def read_catalog(catalog, robot: Robot | None = None) -> list[CatalogClub]:
    """The clubs of a catalog: a CSV file (or a DataFrame), one club per row.

    The columns are the club flags' long names, dashes or underscores alike (``name``,
    ``ei``, ``shaft-mass``, ``head_mass``, ``ic``, ..., ``club`` (a preset), ``club-file``,
    ``shaft-profile`` (CSV paths relative to the catalog), ``length-in``, ``head-g``,
    ``cpm``, ``swingweight``, ...). An empty cell is an entry not given; a row with a preset
    takes the preset's entries with the row's on top, as the command line does. Lines
    starting with ``#`` are comments. Raises :class:`~flexswing.common.files.LocatedFileError`
    naming the file, the line, the row and the column of a bad cell or club.
    """
    from flexswing.clubs import files as clubfiles
    from flexswing.clubs.entries import EntryError, club_from_entries, merge_entries
    from flexswing.clubs.fitting import FittingError

    robot = robot if robot is not None else Robot()
    label, folder, header_line, header, rows = _catalog_rows(catalog)
    keys = _catalog_keys()
    columns: list[str] = []
    for cell in header:
        key = _column_key(cell)
        if key not in keys:
            raise LocatedFileError(label, f"unknown column {str(cell).strip()!r}: the columns are the club flags' "
                                          f"long names: " + ", ".join(keys), line=header_line,
                                   column=str(cell).strip())
        if key in columns:
            raise LocatedFileError(label, f"the column {key!r} is given twice", line=header_line,
                                   column=str(cell).strip())
        columns.append(key)
    shown = dict(zip(columns, (str(c).strip() for c in header)))
    clubs = []
    for r, (line, cells) in enumerate(rows, 1):
        def fail(message: str, key: str | None = None):
            return LocatedFileError(label, f"row {r}: {message}", line=line,
                                    column=shown.get(key) if key is not None else None)

        if len(cells) > len(columns) and any(str(c).strip() for c in cells[len(columns):]):
            raise fail(f"{len(cells)} cells, but the header has {len(columns)} columns")
        entries: dict[str, Any] = {}
        for key, cell in zip(columns, cells):
            if cell is None or (isinstance(cell, float) and math.isnan(cell)):
                continue
            if isinstance(cell, str):
                cell = cell.strip()
                if not cell:
                    continue
            if key in _TEXT_KEYS:
                entries[key] = str(cell)
                continue
            if isinstance(cell, bool):
                raise fail(f"{key} = {cell!r} is not a number", key)
            try:
                value = float(cell)
            except (TypeError, ValueError):
                raise fail(f"{key} = {cell!r} is not a number", key) from None
            if not math.isfinite(value):
                raise fail(f"{key} = {cell!r} is not a finite number", key)
            entries[key] = value
        if not entries:
            raise fail("no entry: every cell is empty")
        base: dict[str, Any] = {}
        if "club" in entries and "club_file" in entries:
            raise fail("both club and club_file give the club: give one", "club_file")
        try:
            if "club" in entries:
                base = clubfiles.read_preset(entries["club"])
            elif "club_file" in entries:
                base = clubfiles.read_club_file(_relative(folder, entries["club_file"]))
        except (OSError, ValueError) as exc:
            raise fail(str(exc), "club" if "club" in entries else "club_file") from None
        given = {k: v for k, v in entries.items() if k not in _CATALOG_EXTRA}
        if "shaft_profile" in given:
            try:
                profile, warnings = clubfiles.read_profile_csv(_relative(folder, given["shaft_profile"]))
            except (OSError, ValueError) as exc:
                raise fail(str(exc), "shaft_profile") from None
            given["shaft_profile"] = profile
            base.pop("profile_warnings", None)
            given["profile_warnings"] = warnings or None
        merged = merge_entries(base, given)
        try:
            choice = club_from_entries(merged, robot)
        except SpecError as exc:
            key = _FIELD_KEY.get(exc.field_name, exc.field_name)
            raise fail(f"{key} = {exc.value!r} is out of range: allowed {exc.allowed}",
                       key if key in shown else None) from None
        except (EntryError, FittingError) as exc:
            flags = [_column_key(f) for f in re.findall(r"--[a-z][a-z0-9-]*", str(exc))]
            raise fail(str(exc), next((k for k in flags if k in shown), None)) from None
        name = str(entries.get("name") or choice.name or f"row {r}")
        shown_entries = tuple((k, v) for k, v in entries.items())
        clubs.append(CatalogClub(row=r, name=name, club=choice.club, entries=shown_entries,
                                 warnings=tuple(choice.warnings)))
    return clubs


def _relative(folder: Path | None, text: str) -> Path:
    p = Path(text).expanduser()
    return p if p.is_absolute() or folder is None else folder / p


# --- chunks: the tasks -----------------------------------------------------------------------------
@dataclass(frozen=True)
class TorqueChunk:
    """Swings ``first`` .. ``first + len - 1`` of a torque sweep: one run_batch call on one PreparedSwing."""

    index: int
    first: int
    club: Club
    robot: Robot
    release: ReleaseRule
    options: SimulationOptions
    method: str
    tmax_nm: np.ndarray
    tu_s: np.ndarray
    te_s: np.ndarray

    @property
    def rows(self) -> int:
        return len(self.tmax_nm)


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


def _normalize(df, columns: Sequence[str]):
    """The frame with the columns in order and fixed dtypes (strings, int64, float64), as read back from parquet."""
    df = df.loc[:, list(columns)].copy()
    for c in columns:
        if c in _STRING_COLUMNS:
            df[c] = df[c].astype(str)
        elif c in _INT_COLUMNS:
            df[c] = df[c].astype("int64")
        else:
            df[c] = df[c].astype("float64")
    return df.reset_index(drop=True)


def _run_batch_kwargs(threads: int | None) -> dict:
    """``threads=`` for run_batch where it takes it (the batched loop's threads)."""
    import inspect

    from flexswing.simulator.batch import run_batch

    if threads is None or "threads" not in inspect.signature(run_batch).parameters:
        return {}
    return {"threads": threads}


def _torque_rows(chunk: TorqueChunk, threads: int | None = None):
    import pandas as pd

    from flexswing.simulator.batch import run_batch
    from flexswing.simulator.swing import PreparedSwing

    prepared = PreparedSwing(chunk.club, chunk.robot, chunk.release, chunk.options, chunk.method)
    cols = run_batch(prepared, chunk.tmax_nm, chunk.tu_s, chunk.te_s, **_run_batch_kwargs(threads))
    data = {name: cols[name] for name in GRID_COLUMNS if name != "swing"}
    data["status"] = [str(s) for s in cols["status"]]
    data["swing"] = np.arange(chunk.first, chunk.first + chunk.rows, dtype=np.int64)
    return _normalize(pd.DataFrame(data), GRID_COLUMNS), chunk.rows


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
        for speed in chunk.speeds_mps:
            row = {"name": entry.name, "head_speed_cmd_mps": speed, "te_s": chunk.te_s,
                   "calibration_simulations": cal.simulations, "catalog_row": entry.row}
            try:
                p = plan(entry.club, speed, chunk.robot, chunk.method, te_s=chunk.te_s, bounds=chunk.bounds,
                         options=chunk.options)
            except PlanningError as exc:
                row.update(tmax_nm=nan, tu_s=nan, head_speed_mps=nan, theta_im_rad=nan, e_hv_percent=nan,
                           status=_failure_status(str(exc)), theta_im_error_rad=nan, release_time_s=nan,
                           impact_time_s=nan, simulations=0, message=str(exc))
            else:
                row.update(tmax_nm=p.tmax_nm, tu_s=p.tu_s, te_s=p.te_s, head_speed_mps=p.head_speed_mps,
                           theta_im_rad=p.theta_im_rad, e_hv_percent=p.e_hv_percent, status=p.status,
                           theta_im_error_rad=p.theta_im_error_rad, release_time_s=p.swing.release_time_s,
                           impact_time_s=p.swing.impact_time_s, simulations=p.simulations + 1, message=p.message)
                swings += p.simulations + 1
            rows.append(row)
    return _normalize(pd.DataFrame(rows, columns=list(CATALOG_COLUMNS)), CATALOG_COLUMNS), swings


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
    else:
        raise TypeError(f"not a sweep chunk: {chunk!r}")
    return frame, {"index": chunk.index, "rows": len(frame), "swings": int(swings),
                   "seconds": time.perf_counter() - t0}


# --- inputs, digest, manifest ------------------------------------------------------------------------
def _canon(x) -> Any:
    """A JSON-ready description of specs and values (floats exact), for the manifest and the digest."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {"type": type(x).__name__, **{f.name: _canon(getattr(x, f.name)) for f in dataclasses.fields(x)}}
    if isinstance(x, enum.Enum):
        return x.value
    if x is None or isinstance(x, (bool, str)):
        return x
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        f = float(x)
        return f if math.isfinite(f) else repr(f)
    if isinstance(x, Mapping):
        return {str(k): _canon(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_canon(v) for v in x]
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    return repr(x)


def _digest(inputs: Mapping[str, Any]) -> str:
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _array_digest(points: Mapping[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for c in AXES:
        h.update(c.encode())
        h.update(np.ascontiguousarray(points[c], dtype="<f8").tobytes())
    return h.hexdigest()


def _version() -> str:
    from flexswing.common.version import __version__

    return __version__


@dataclass
class SweepWork:
    """A sweep made ready: its kind, its inputs (what the digest covers), its chunks and their columns."""

    kind: str                       # "torques" or "catalog"
    inputs: dict
    digest: str
    chunks: list
    columns: tuple[str, ...]
    rows: int
    unit: str                       # what a row is: "swings" or "plans"
    about: dict = dataclasses.field(default_factory=dict)   # shown in the manifest, not digested

    def describe_chunk(self, stats: Mapping[str, Any]) -> str:
        if self.kind == "catalog":
            clubs = len(self.chunks[stats["index"]].clubs)
            return f"{clubs} club{'s' if clubs != 1 else ''}, {stats['rows']} plans ({stats['swings']} swings)"
        return f"{stats['rows']} swings"


def _chunk_size(value, default: int, what: str) -> int:
    if value is None:
        return default
    return _int(value, "chunk_size", 1, 10_000_000 if what == "swings" else 100_000)


def prepare_sweep(grid: Mapping[str, Any] | None = None, *, lhs: int | None = None,
                  ranges: Mapping[str, Any] | None = None, seed: int = 0, points=None, catalog=None,
                  head_speeds_mps=None, club: Club | None = None, robot: Robot | None = None,
                  release: ReleaseRule | None = None, options: SimulationOptions | None = None,
                  tmax_nm: float | None = None, tu_s: float | None = None, te_s: float | None = None,
                  method: str | None = None, bounds=None, chunk_size: int | None = None) -> SweepWork:
    """The work of a sweep, checked, described and cut into chunks (see :func:`sweep` for the arguments)."""
    kinds = [k for k, v in (("grid", grid), ("lhs", lhs), ("points", points), ("catalog", catalog)) if v is not None]
    if len(kinds) != 1:
        raise SweepError("give one kind of work: grid=, lhs= (with ranges=), points= or catalog="
                         + (f" (not {' and '.join(kinds)})" if kinds else ""))
    robot = robot if robot is not None else Robot()
    options = options if options is not None else SimulationOptions()
    for name, value, kind in (("robot", robot, Robot), ("options", options, SimulationOptions)):
        if not isinstance(value, kind):
            raise SpecError(name, value, f"a {kind.__name__}")
    version = _version()
    if kinds[0] == "catalog":
        return _prepare_catalog(catalog, head_speeds_mps, club=club, robot=robot, release=release, options=options,
                                tmax_nm=tmax_nm, tu_s=tu_s, te_s=te_s, method=method, bounds=bounds,
                                chunk_size=chunk_size, version=version, ranges=ranges)
    if head_speeds_mps is not None:
        raise SweepError("head_speeds_mps is for a catalog: a torque sweep sets tmax, tu and te")
    if ranges is not None and lhs is None:
        raise SweepError("ranges= go with lhs=N (a Latin hypercube design of N swings)")
    club = club if club is not None else Club()
    release = release if release is not None else ReleaseAtZeroCrossing()
    method = "rk4" if method is None else method
    if method not in ("rk4", "adaptive"):
        raise SpecError("method", method, "'rk4' or 'adaptive' for a torque sweep ('exact' or 'paper' plan a catalog)")
    if options.shaft_model is ShaftModel.EXACT:
        raise SpecError("SimulationOptions.shaft_model", "exact",
                        "'linear' or 'stiffened' for a torque sweep (the exact engine swings one at a time: "
                        "flexswing simulate --shaft-model exact)")
    from flexswing.simulator.swing import PreparedSwing

    PreparedSwing(club, robot, release, options, method)    # the club, options and step checked here, once
    fixed = {"tmax_nm": tmax_nm, "tu_s": tu_s, "te_s": te_s}
    if grid is not None:
        pts = grid_points(grid, fixed)
        axes = grid_axes(grid)
        design = {"grid": {c: _canon(axes[c]) for c in AXES if c in axes},
                  "fixed": {c: float(pts[c][0]) for c in AXES if c not in axes}}
    elif lhs is not None:
        pts = lhs_points(lhs, ranges or {}, seed, fixed)
        import scipy

        bounds_of = {axis_name(k, "range"): _range(v, axis_name(k, "range"), "range") for k, v in (ranges or {}).items()}
        design = {"lhs": {"n": int(lhs), "seed": int(seed), "ranges": {c: list(bounds_of[c]) for c in AXES
                                                                          if c in bounds_of},
                          "sampler": "scipy.stats.qmc.LatinHypercube", "scipy_version": scipy.__version__},
                  "fixed": {c: float(pts[c][0]) for c in AXES if c not in bounds_of}}
    else:
        pts = _points_from(points)
        design = {"points": {"n": len(pts["tmax_nm"])}}
    from flexswing.simulator.batch import trapezoid_arrays

    trapezoid_arrays(pts["tmax_nm"], pts["tu_s"], pts["te_s"])     # the trapezoids' own checks, all at once
    n = len(pts["tmax_nm"])
    size = _chunk_size(chunk_size, GRID_CHUNK_SWINGS, "swings")
    inputs = {"kind": "torques", "flexswing_version": version, "design": design,
              "points_sha256": _array_digest(pts), "swings": n,
              "club": _canon(club), "robot": _canon(robot), "release": _canon(release), "options": _canon(options),
              "method": method, "chunk_size": size}
    chunks = [TorqueChunk(index=k, first=lo, club=club, robot=robot, release=release, options=options, method=method,
                          tmax_nm=pts["tmax_nm"][lo:lo + size].copy(), tu_s=pts["tu_s"][lo:lo + size].copy(),
                          te_s=pts["te_s"][lo:lo + size].copy())
              for k, lo in enumerate(range(0, n, size))]
    return SweepWork("torques", inputs, _digest(inputs), chunks, GRID_COLUMNS, n, "swings")


def _prepare_catalog(catalog, head_speeds_mps, *, club, robot, release, options, tmax_nm, tu_s, te_s, method,
                     bounds, chunk_size, version, ranges) -> SweepWork:
    from flexswing.planning.planner import PlanBounds

    if club is not None:
        raise SweepError("a catalog gives its clubs: club= is for a torque sweep")
    if ranges is not None:
        raise SweepError("ranges= go with lhs=N, not with a catalog")
    if release is not None and release != ReleaseAtZeroCrossing():
        raise SweepError("the planner releases at the shaft's zero crossing: release= is for a torque sweep")
    if tmax_nm is not None or tu_s is not None:
        raise SweepError("a catalog's plans find Tmax and Tu: give te_s only")
    if head_speeds_mps is None:
        raise SweepError("a catalog needs head_speeds_mps: the commanded head speeds to plan each club for")
    method = "exact" if method is None else method
    if method not in ("exact", "paper"):
        raise SpecError("method", method, "'exact' or 'paper' for a catalog ('rk4' or 'adaptive' sweep torques)")
    if options.n_modes == 0:
        raise SpecError("SimulationOptions.n_modes", 0, "1 to 6 for a catalog: the planner needs a flexible shaft "
                                                        "(its release is the shaft's zero crossing)")
    bounds = bounds if bounds is not None else PlanBounds()
    if not isinstance(bounds, PlanBounds):
        raise SpecError("bounds", bounds, "a PlanBounds")
    te = DEFAULT_TORQUE["te_s"] if te_s is None else te_s
    te = float(_axis_values("te_s", [te] if not isinstance(te, str) else te, "", where="te_s")[0])
    if not te < bounds.tu_max_s:
        raise SpecError("te_s", te, f"[0, {bounds.tu_max_s:g}) s (below the largest Tu)")
    if isinstance(head_speeds_mps, str):
        speeds = parse_values(head_speeds_mps, "head_speed_mps", label="head_speeds_mps")
    else:
        try:
            speeds = np.atleast_1d(np.asarray(head_speeds_mps, dtype=float))
        except (TypeError, ValueError):
            raise SpecError("head_speed_mps", head_speeds_mps, "numbers in (0, 150] m/s") from None
        if speeds.ndim != 1 or speeds.size == 0 or not np.all(np.isfinite(speeds)):
            raise SpecError("head_speed_mps", head_speeds_mps, "one or more finite numbers in (0, 150] m/s")
        _check_values("head_speed_mps", speeds, "head_speeds_mps", ",".join(f"{v:g}" for v in speeds[:6]))
    speeds = tuple(float(v) for v in speeds)
    clubs = read_catalog(catalog, robot)
    size = _chunk_size(chunk_size, CATALOG_CHUNK_CLUBS, "clubs")
    inputs = {"kind": "catalog", "flexswing_version": version,
              "clubs": [{"row": c.row, "name": c.name, "entries": {k: _canon(v) for k, v in c.entries},
                         "club": _canon(c.club)} for c in clubs],
              "head_speeds_mps": list(speeds), "te_s": te, "method": method, "bounds": _canon(bounds),
              "robot": _canon(robot), "options": _canon(options), "chunk_size": size}
    chunks = [CatalogChunk(index=k, clubs=tuple(clubs[lo:lo + size]), speeds_mps=speeds, robot=robot,
                           options=options, te_s=te, method=method, bounds=bounds)
              for k, lo in enumerate(range(0, len(clubs), size))]
    about = {"catalog": str(catalog) if not hasattr(catalog, "columns") else "a DataFrame"}
    return SweepWork("catalog", inputs, _digest(inputs), chunks, CATALOG_COLUMNS, len(clubs) * len(speeds), "plans",
                     about=about)


# --- the chunk store ------------------------------------------------------------------------------------
def chunk_path(out: str | os.PathLike, index: int) -> Path:
    """``DIR/chunks/chunk-000123.parquet``."""
    return Path(out) / "chunks" / f"chunk-{index:06d}.parquet"


def _parquet_bytes(frame, meta: Mapping[str, Any] | None = None) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(frame, preserve_index=False)
    if meta is not None:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                               _META_KEY: json.dumps(dict(meta)).encode()})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def _write_chunk(out: Path, work: SweepWork, frame, stats: Mapping[str, Any]) -> None:
    meta = {"digest": work.digest, **{k: stats[k] for k in ("index", "rows", "swings", "seconds")}}
    atomic_write(chunk_path(out, stats["index"]), _parquet_bytes(frame, meta))


def _read_chunk(out: Path, work: SweepWork, index: int):
    """(frame, stats) of a stored chunk of this sweep, or None when it is missing, damaged or another sweep's."""
    import pyarrow.parquet as pq

    path = chunk_path(out, index)
    if not path.is_file():
        return None
    try:
        table = pq.read_table(path)
        meta = json.loads((table.schema.metadata or {})[_META_KEY])
        if (meta.get("digest") != work.digest or meta.get("index") != index
                or meta.get("rows") != work.chunks[index].rows or table.num_rows != work.chunks[index].rows
                or table.column_names != list(work.columns)):
            return None
        frame = _normalize(table.to_pandas(), work.columns)
    except Exception:   # noqa: BLE001 - any file pandas/pyarrow cannot read is recomputed
        return None
    return frame, meta


def _clear(out: Path) -> None:
    """Remove what a sweep wrote in DIR (chunks, temporaries, results, manifest); nothing else."""
    chunks = out / "chunks"
    if chunks.is_dir():
        for p in chunks.iterdir():
            if re.fullmatch(r"chunk-\d{6}\.parquet|\.chunk-\d{6}\.parquet\..*\.partial", p.name) and p.is_file():
                p.unlink()
    for name in ("results.parquet", "results.csv", MANIFEST):
        for p in [out / name, *out.glob(f".{name}.*.partial")]:
            if p.is_file():
                p.unlink()


def _differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    return sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))


def _open_store(out: Path, work: SweepWork, force: bool) -> None:
    """Make DIR ready for this sweep: refuse another sweep's DIR unless ``force`` (which clears it)."""
    if out.exists() and not out.is_dir():
        raise SweepError(f"{out}: exists and is not a directory")
    manifest = out / MANIFEST
    if force:
        _clear(out)
    elif manifest.exists():
        try:
            old = json.loads(manifest.read_text(encoding="utf-8"))
            old_digest, old_inputs = old["digest"], old["inputs"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise SweepError(f"{manifest}: cannot read the sweep's manifest ({exc}); give --force (force=True) to "
                             f"start the sweep afresh in {out}") from None
        if old_digest != work.digest:
            diff = _differences(old_inputs, work.inputs) if isinstance(old_inputs, dict) else []
            what = f" (they differ in: {', '.join(diff)})" if diff else ""
            raise SweepError(f"{out} holds another sweep: its inputs are not these{what}; rerun with the same "
                             f"inputs to resume it, choose another --out, or give --force (force=True) to discard it")
    elif (out / "chunks").is_dir() and any((out / "chunks").glob("chunk-*.parquet")):
        raise SweepError(f"{out}/chunks holds chunk files but {out} has no {MANIFEST}: give --force (force=True) "
                         f"to discard them, or choose another --out")
    (out / "chunks").mkdir(parents=True, exist_ok=True)
    leftovers = list((out / "chunks").glob(".chunk-*.partial")) + [
        p for name in ("results.parquet", "results.csv", MANIFEST) for p in out.glob(f".{name}.*.partial")]
    for p in leftovers:   # left by a run killed while writing
        if p.is_file():
            p.unlink()


def _manifest(work: SweepWork, **extra) -> dict:
    return {"format": FORMAT, "flexswing_version": work.inputs["flexswing_version"], "digest": work.digest,
            "kind": work.kind, "rows": work.rows, "unit": work.unit, "chunks": len(work.chunks),
            "columns": list(work.columns), **work.about, **extra, "inputs": work.inputs}


def _write_manifest(out: Path, data: Mapping[str, Any]) -> None:
    atomic_write(out / MANIFEST, json.dumps(data, indent=2, allow_nan=False) + "\n")


# --- progress ---------------------------------------------------------------------------------------
class _Progress:
    """A tqdm bar over chunks ("bar"), a line per finished chunk on stderr ("lines"), or nothing ("none")."""

    def __init__(self, mode: str, work: SweepWork, done: int, label: str):
        self.mode, self.work, self.done, self.total = mode, work, done, len(work.chunks)
        self.bar = None
        if mode == "bar":
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, initial=done, unit="chunk", desc=label, file=sys.stderr)
        elif mode == "lines":
            reused = f"; {done} already done" if done else ""
            print(f"{label}: {self.total} chunk{'s' if self.total != 1 else ''}, {work.rows} {work.unit}{reused}",
                  file=sys.stderr, flush=True)

    def chunk_done(self, stats: Mapping[str, Any]) -> None:
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        elif self.mode == "lines":
            print(f"chunk {self.done}/{self.total} done: {self.work.describe_chunk(stats)} in {stats['seconds']:.1f} s",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _progress_mode(progress) -> str:
    if progress in (None, False, "none"):
        return "none"
    if progress == "auto":
        return "bar" if sys.stderr.isatty() else "none"
    if progress is True:
        return "bar" if sys.stderr.isatty() else "lines"
    if progress in ("bar", "lines"):
        return progress
    raise SpecError("progress", progress, "'auto', 'bar', 'lines', 'none', True or False")


# --- executors --------------------------------------------------------------------------------------
def _require_dask() -> None:
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise SweepError("Dask is not installed: pip install flexswing[dask] "
                         "(or pip install \"dask[distributed]\")") from None


class _DaskExecutor:
    """Chunks as tasks on a Dask cluster: a LocalCluster of N worker processes, or a scheduler's address or Client."""

    def __init__(self, dask_local: int | None, scheduler):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise SweepError("Dask is not installed: pip install flexswing[dask] "
                             "(or pip install \"dask[distributed]\")") from None
        self.cluster, self.own_client = None, True
        if dask_local is not None:
            n = _int(dask_local, "dask_local", 1, 1024)
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
            self.client = Client(self.cluster)
            self.name = f"a local Dask cluster of {n} worker{'s' if n != 1 else ''}"
        elif isinstance(scheduler, Client):
            self.client, self.own_client = scheduler, False
            self.name = f"the Dask scheduler at {getattr(scheduler.scheduler, 'address', scheduler)}"
        else:
            try:
                self.client = Client(str(scheduler))
            except (OSError, TimeoutError, ValueError) as exc:
                raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
            self.name = f"the Dask scheduler at {scheduler}"

    def run(self, work: SweepWork, chunks: list, done: Callable) -> None:
        from dask.distributed import as_completed

        futures = [self.client.submit(compute_chunk, c, 1, key=f"flexswing-sweep-{work.digest[:16]}-{c.index:06d}",
                                      pure=False) for c in chunks]
        try:
            for future in as_completed(futures):
                frame, stats = future.result()
                done(frame, stats)
        except BaseException:
            for f in futures:
                f.cancel()
            raise

    def close(self) -> None:
        if self.own_client:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class _SerialExecutor:
    name = "this process"

    def run(self, work: SweepWork, chunks: list, done: Callable) -> None:
        for c in chunks:
            frame, stats = compute_chunk(c)
            done(frame, stats)

    def close(self) -> None:
        pass


def run_sweep(work: SweepWork, out: str | os.PathLike | None = None, *, force: bool = False,
              dask_local: int | None = None, scheduler=None, progress="auto"):
    """Run a prepared sweep (see :func:`sweep`); returns the DataFrame of every row in chunk order."""
    import pandas as pd

    if dask_local is not None and scheduler is not None:
        raise SweepError("give dask_local=N (a local cluster) or scheduler=ADDRESS, not both")
    mode = _progress_mode(progress)
    if dask_local is not None or scheduler is not None:
        _require_dask()
    started = time.perf_counter()
    out_dir = Path(out) if out is not None else None
    frames: list = [None] * len(work.chunks)
    stats: list = [None] * len(work.chunks)
    if out_dir is not None:
        _open_store(out_dir, work, force)
        for k in range(len(work.chunks)):
            found = _read_chunk(out_dir, work, k)
            if found is not None:
                frames[k], stats[k] = found
    todo = [c for c in work.chunks if frames[c.index] is None]
    reused = len(work.chunks) - len(todo)
    use_dask = (dask_local is not None or scheduler is not None) and bool(todo)   # no cluster for nothing to do
    executor = _DaskExecutor(dask_local, scheduler) if use_dask else _SerialExecutor()
    try:
        if out_dir is not None:
            run_info = {"executor": executor.name, "chunks_computed": 0, "chunks_reused": reused}
            _write_manifest(out_dir, _manifest(work, status="running", run=run_info))
        bar = _Progress(mode, work, reused, f"sweep {out_dir}" if out_dir is not None else "sweep")

        def done(frame, st):
            if out_dir is not None:
                _write_chunk(out_dir, work, frame, st)
            frames[st["index"]], stats[st["index"]] = frame, st
            bar.chunk_done(st)

        try:
            executor.run(work, todo, done)
        finally:
            bar.close()
    finally:
        executor.close()
    table = (pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(work.columns)))
    table = _normalize(table, work.columns)
    cost = {"swings": int(sum(s["swings"] for s in stats)), "compute_seconds": float(sum(s["seconds"] for s in stats))}
    if work.kind == "catalog":
        n_plans = work.rows
        plan_swings = int(table["simulations"].sum())
        cal = int(table.drop_duplicates("catalog_row")["calibration_simulations"].sum())
        cost.update(clubs=len(work.inputs["clubs"]), speeds=len(work.inputs["head_speeds_mps"]), plans=n_plans,
                    plan_swings=plan_swings, calibration_swings=cal,
                    swings_per_plan=plan_swings / n_plans if n_plans else math.nan,
                    calibration_swings_per_club=cal / len(work.inputs["clubs"]) if work.inputs["clubs"] else math.nan,
                    statuses={str(k): int(v) for k, v in table["status"].value_counts().sort_index().items()})
    else:
        cost["statuses"] = {str(k): int(v) for k, v in table["status"].value_counts().sort_index().items()}
    run_info = {"executor": executor.name, "chunks_computed": len(todo), "chunks_reused": reused,
                "wall_seconds": time.perf_counter() - started}
    summary = _manifest(work, status="complete", run=run_info, cost=cost)
    if out_dir is not None:
        atomic_write(out_dir / "results.parquet", _parquet_bytes(table))
        atomic_write(out_dir / "results.csv", table.to_csv(index=False, lineterminator="\n"))
        summary["results"] = ["results.parquet", "results.csv"]
        _write_manifest(out_dir, _clean_json(summary))
    table.attrs["sweep"] = {k: v for k, v in summary.items() if k != "inputs"}
    return table


def _clean_json(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Mapping):
        return {k: _clean_json(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean_json(v) for v in x]
    return x


def sweep(grid: Mapping[str, Any] | None = None, *, lhs: int | None = None, ranges: Mapping[str, Any] | None = None,
          seed: int = 0, points=None, catalog=None, head_speeds_mps=None, club: Club | None = None,
          robot: Robot | None = None, release: ReleaseRule | None = None, options: SimulationOptions | None = None,
          tmax_nm: float | None = None, tu_s: float | None = None, te_s: float | None = None,
          method: str | None = None, bounds=None, out: str | os.PathLike | None = None,
          chunk_size: int | None = None, force: bool = False, dask_local: int | None = None, scheduler=None,
          progress="auto"):
    """Many swings of a club, or a catalog of clubs planned at many speeds, as a pandas DataFrame.

    One kind of work:

    ``grid``
        name -> values (``"20:200:10"``, ``"0.1,0.12"``, a number or numbers) for tmax
        (N m), tu and te (s); every combination is swung (tmax-major, te fastest). One row
        per swing: ``tmax_nm, tu_s, te_s, head_speed_mps, theta_im_rad, release_time_s,
        impact_time_s, status, theta_im_time_s, energy_error, swing`` (its index).
    ``lhs=N`` with ``ranges`` (name -> (low, high) or ``"LOW:HIGH"``) and ``seed``
        a Latin hypercube design of N swings (``scipy.stats.qmc.LatinHypercube``).
    ``points``
        the swings one by one: a mapping or DataFrame with columns tmax_nm, tu_s, te_s.
    ``catalog`` with ``head_speeds_mps``
        a CSV path (or DataFrame), one club per row (:func:`read_catalog`), each planned at
        every speed (numbers, or ``"35:45:1"``). One row per plan: ``name,
        head_speed_cmd_mps, tmax_nm, tu_s, te_s, head_speed_mps, theta_im_rad,
        e_hv_percent, status`` (``ok``, ``posture_not_met``, ``out_of_reach``,
        ``not_converged``), then ``theta_im_error_rad, release_time_s, impact_time_s,
        simulations`` (swings of the plan), ``calibration_simulations`` (of the club, once),
        ``catalog_row, message``.

    A torque sweep swings ``club`` on ``robot`` with ``release`` and ``options``; the
    parameters not swept are ``tmax_nm``, ``tu_s``, ``te_s`` (default 100 N m, 0.116 s,
    0.05 s); ``method`` "rk4" (default) or "adaptive". A catalog plans with ``method``
    "exact" (default) or "paper", plateau ``te_s`` (0.05 s) and ``bounds`` (a PlanBounds).

    ``out=DIR`` keeps the work in DIR (resumable: see the module docstring and
    docs/sweeps.md); ``out=None`` keeps everything in memory. ``chunk_size``: swings per
    chunk of a torque sweep (default 5,000), clubs per chunk of a catalog (default 4).
    ``force``: discard what DIR holds. ``dask_local=N`` runs the chunks on a local Dask
    cluster of N worker processes, ``scheduler`` on an existing one (an address such as
    ``tcp://host:8786``, or a ``dask.distributed.Client``). ``progress``: "auto" (a bar on
    a terminal), "bar", "lines" (a line per chunk on stderr), "none".

    The frame's ``attrs["sweep"]`` holds the digest, the chunk counts of this run and the cost.
    """
    work = prepare_sweep(grid, lhs=lhs, ranges=ranges, seed=seed, points=points, catalog=catalog,
                         head_speeds_mps=head_speeds_mps, club=club, robot=robot, release=release, options=options,
                         tmax_nm=tmax_nm, tu_s=tu_s, te_s=te_s, method=method, bounds=bounds, chunk_size=chunk_size)
    return run_sweep(work, out, force=force, dask_local=dask_local, scheduler=scheduler, progress=progress)


__all__ = ["sweep", "prepare_sweep", "run_sweep", "compute_chunk", "SweepWork", "TorqueChunk", "CatalogChunk",
           "CatalogClub", "read_catalog", "parse_values", "parse_grid_spec", "parse_range_spec", "axis_name",
           "grid_points", "lhs_points", "chunk_path", "GridSpecError", "SweepError", "GRID_COLUMNS",
           "CATALOG_COLUMNS", "AXES", "MANIFEST"]
