"""What a sweep swings: the torque parameters, value lists (START:STOP:STEP), grids, Latin hypercubes and point lists; the sweep's columns and errors.

A torque sweep grids a torque family's :attr:`~flexswing.core.torque.TorqueFamily.sweep_parameters`
(``family=``, by default :class:`~flexswing.core.torque.TrapezoidFamily`: tmax_nm, tu_s, te_s):
the names are the parameters' (or short, without the unit suffix: tmax -> tmax_nm), a value
not swept is the parameter's ``sweep_default``, and each value is checked against the
parameter's bounds (the trapezoid's against TrapezoidTorque's ranges, ``_RULES``).
"""

from __future__ import annotations

import math
import re
from typing import Any, Mapping, Sequence

import numpy as np

from flexswing.clubs.fitting import SHOP_KEYS
from flexswing.core.specs import SpecError
from flexswing.core.torque import MAX_TORQUE_NM, Parameter, TorqueFamily, TrapezoidFamily
from flexswing.simulator.delivery import DELIVERY_COLUMNS


# --- the torque parameters -------------------------------------------------------------------
_UNIT_SUFFIXES = ("nm", "s", "mps", "rad", "m")


def short_name(column: str) -> str:
    """A parameter's name without its unit suffix (tmax_nm -> tmax, switch_s -> switch)."""
    head, _, unit = column.rpartition("_")
    return head if head and unit in _UNIT_SUFFIXES else column


def sweep_family(family: TorqueFamily | None = None) -> TorqueFamily:
    """The family a torque sweep grids: ``family``, or the default :class:`TrapezoidFamily`."""
    if family is None:
        return TrapezoidFamily()
    if not isinstance(family, TorqueFamily):
        raise SpecError("family", family, "a TorqueFamily (TrapezoidFamily(), TwoStepFamily(...))")
    return family


def trapezoid_sweep(family: TorqueFamily | None) -> bool:
    """Whether a sweep grids trapezoids: the default family, whose columns are TrapezoidTorque's. Its
    values are checked by ``_RULES`` and the trapezoids' array checks, its swings run as arrays
    (``run_batch``: no torque objects), and its inputs (so its digest) name no family, as before
    sweeps took one."""
    return isinstance(sweep_family(family), TrapezoidFamily)


def sweep_parameters(family: TorqueFamily | None = None) -> dict[str, Parameter]:
    """The family's sweep parameters by name, in the grid's order."""
    return {p.name: p for p in sweep_family(family).sweep_parameters}


_TRAPEZOID = TrapezoidFamily()
AXES = tuple(sweep_parameters(_TRAPEZOID))          # the default grid's order (te varies fastest)
SHORT_NAMES = {short_name(c): c for c in AXES}      # tmax -> tmax_nm, tu -> tu_s, te -> te_s
DEFAULT_TORQUE = {p.name: p.sweep_default for p in _TRAPEZOID.sweep_parameters}
# column -> (low, high, low_open, unit, what): the trapezoid's columns (TrapezoidTorque's ranges) and the head speed
_RULES = {
    "tmax_nm": (0.0, MAX_TORQUE_NM, False, "N m", "Tmax"),
    "tu_s": (0.0, 5.0, True, "s", "Tu"),
    "te_s": (0.0, 5.0, False, "s", "Te"),
    "head_speed_mps": (0.0, 150.0, True, "m/s", "the head speed"),
}
MAX_AXIS_VALUES = 100_000
MAX_SWINGS = 20_000_000
GRID_CHUNK_SWINGS = 5000      # swings per chunk of a torque sweep (default)
CATALOG_CHUNK_CLUBS = 4       # clubs per chunk of a catalog sweep (default)

# Output columns: the contract first, then the extras.
# ``warnings``: a swing's validity warnings as simulate gives them, joined by "; " (empty: none).
# The delivery at impact (DELIVERY_COLUMNS: lead_deflection_mm, ..., release_to_impact_s) under simulate --json's
# keys and units, after the validity read-outs.
# A torque sweep's columns: the family's sweep parameters, then RESULT_COLUMNS (grid_columns).
RESULT_COLUMNS = ("head_speed_mps", "theta_im_rad", "release_time_s", "impact_time_s", "status", "theta_im_time_s",
                  "energy_error", "max_tip_deflection_m", "max_tip_slope_rad") + DELIVERY_COLUMNS + ("warnings", "swing")


def grid_columns(family: TorqueFamily | None = None) -> tuple[str, ...]:
    """A torque sweep's columns: the family's parameter names, then :data:`RESULT_COLUMNS`."""
    return tuple(sweep_parameters(family)) + RESULT_COLUMNS


GRID_COLUMNS = grid_columns(_TRAPEZOID)
# A catalog's: the plan's final swing's validity (max_tip_..., warnings) as a torque sweep's, from its SwingResult;
# last, the club's fitting-shop figures under club --json's keys (EI, cpm, swingweight, MOI: SHOP_KEYS).
CATALOG_COLUMNS = ("name", "head_speed_cmd_mps", "tmax_nm", "tu_s", "te_s", "head_speed_mps", "theta_im_rad",
                   "e_hv_percent", "status", "theta_im_error_rad", "release_time_s", "impact_time_s",
                   "max_tip_deflection_m", "max_tip_slope_rad") + DELIVERY_COLUMNS + ("warnings",
                   "simulations", "calibration_simulations", "catalog_row", "message") + SHOP_KEYS
# Appended to every sweep's rows when they are read, after the chunks' columns (SweepWork.with_read_columns):
# the ball's speed from the row's head speed (flexswing.core.impact), so that no chunk depends on --cor.
READ_COLUMNS = ("ball_speed_mps",)
STRING_COLUMNS = ("status", "name", "message", "warnings", "swingweight", "swinger", "family")
INT_COLUMNS = ("swing", "simulations", "calibration_simulations", "catalog_row", "point")

MANIFEST = "sweep.json"
FORMAT = "flexswing-sweep/1"
META_KEY = b"flexswing.sweep"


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
def _or(words: Sequence[str]) -> str:
    return " or ".join([", ".join(words[:-1]), words[-1]]) if len(words) > 1 else "".join(words)


def axis_name(text: str, label: str = "grid", family: TorqueFamily | None = None) -> str:
    """The column a grid name stands for: a sweep parameter of the family, by its name or its
    short name (the trapezoid's tmax -> tmax_nm, tu -> tu_s, te -> te_s); an unknown name's
    error lists the family's names."""
    params = sweep_parameters(family)
    key = str(text).strip().lower().replace("-", "_")
    for column in params:
        if key in (column, short_name(column)):
            return column
    shorts = [short_name(c) for c in params]
    raise GridSpecError(label, text, _or(shorts),
                        f"{label}: unknown name {str(text).strip()!r}: use "
                        + _or([f"{short_name(c)} ({p.unit})" for c, p in params.items()]))


def _rule(column: str, family: TorqueFamily | None, label: str = "grid") -> tuple:
    """(low, high, low_open, unit, what) of a column: the trapezoid's and the head speed's from
    ``_RULES``, another family's parameter from its bounds."""
    fam = sweep_family(family)
    params = sweep_parameters(fam)
    if column in _RULES and (column not in params or trapezoid_sweep(fam)):
        return _RULES[column]
    if column not in params:
        raise GridSpecError(label, column, ", ".join(list(params) + ["head_speed_mps"]),
                            f"{label}: unknown column {column!r}")
    p = params[column]
    return (p.low, p.high, False, p.unit, short_name(column))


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


def check_values(column: str, values: np.ndarray, where: str, spec: str, family: TorqueFamily | None = None,
                 rule: tuple | None = None) -> None:
    """Every value within the column's range; a time beyond it that is in range as milliseconds is taken for them.
    ``rule``: (low, high, low_open, unit, what) of a column that is not a torque's nor the head speed (a fit's
    club entries)."""
    lo, hi, lo_open, unit, what = _rule(column, family) if rule is None else rule
    short = short_name(column) if column in sweep_parameters(family) else column
    for v in np.atleast_1d(values):
        v = float(v)
        if (lo_open and v <= lo) or v < lo:
            above = "above" if lo_open else "at least"
            raise GridSpecError(where, spec, f"{above} {lo:g} {unit}",
                                f"{where} {spec!r}: {what} {v:g} {unit} is out of range: it must be {above} "
                                f"{lo:g} {unit} and at most {hi:g} {unit}")
        if v > hi:
            if unit == "s" and lo <= v / 1000.0 <= hi:   # (the trapezoid: up to 5,000 "s")
                raise GridSpecError(where, spec, f"at most {hi:g} s",
                                    f"{where} {spec!r}: {short} is in seconds, and {v:g} s is beyond {hi:g} s; "
                                    f"for milliseconds give {_ms_hint(spec, short)}")
            raise GridSpecError(where, spec, f"at most {hi:g} {unit}",
                                f"{where} {spec!r}: {what} {v:g} {unit} is out of range: at most {hi:g} {unit}")


def parse_values(text: str, column: str, *, label: str = "grid", where: str | None = None,
                 family: TorqueFamily | None = None, rule: tuple | None = None) -> np.ndarray:
    """The values a text gives: ``START:STOP:STEP`` (STOP included when it lands on the grid,
    to 1e-9 of a step), one value (``0.05``) or a comma list (``0.1,0.12``), in the column's
    unit (tmax_nm: N m; tu_s, te_s: s; head_speed_mps: m/s; another ``family``'s parameter: its unit).

    A range gives sorted values within [START, STOP], rounded to 12 significant digits (so
    ``0.1:0.3:0.1`` is 0.1, 0.2, 0.3); a list keeps its order. ``rule``: another column's range, as
    :func:`check_values` takes it. Raises :class:`GridSpecError`
    (a SpecError, so a ValueError) whose message begins with ``where`` (default: the label
    and the name) and says what is wrong.

    >>> parse_values("20:60:20", "tmax_nm").tolist()
    [20.0, 40.0, 60.0]
    >>> parse_values("0.1,0.12", "tu_s").tolist()
    [0.1, 0.12]
    """
    if rule is None:
        _rule(column, family, label)
    spec = str(text).strip()
    if where is None:
        where = f"{label} {short_name(column)}" if column in sweep_parameters(family) else label
    form = "START:STOP:STEP, one value or a comma list"
    if not spec:
        raise GridSpecError(where, spec, form, f"{where}: no values: give {form}")
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise GridSpecError(where, spec, form, f"{where} {spec!r}: a range is START:STOP:STEP "
                                                   f"(e.g. 20:200:10), not {len(parts)} parts")
        start, stop, step = (_float(p, where, spec) for p in parts)
        check_values(column, np.array([start, stop]), where, spec, family, rule)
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
    check_values(column, values, where, spec, family, rule)
    return values


def parse_grid_spec(text: str, label: str = "--grid", family: TorqueFamily | None = None) -> tuple[str, np.ndarray]:
    """``NAME=VALUES`` (``tmax=20:200:10``, ``tu=0.1,0.12``, ``te=0.05``) -> (column, values).

    >>> name, values = parse_grid_spec("tu=0.1:0.12:0.01")
    >>> name, values.tolist()
    ('tu_s', [0.1, 0.11, 0.12])
    """
    name, eq, values = str(text).partition("=")
    if not eq:
        raise GridSpecError(label, text, "NAME=VALUES",
                            f"{label} {str(text)!r}: give NAME=VALUES, e.g. tmax=20:200:10 or tu=0.1,0.12")
    column = axis_name(name, label, family)
    return column, parse_values(values, column, label=label, family=family)


def parse_range_spec(text: str, label: str = "--range",
                     family: TorqueFamily | None = None) -> tuple[str, tuple[float, float]]:
    """``NAME=LOW:HIGH`` (``tmax=20:200``) -> (column, (low, high)) with low < high."""
    name, eq, rng = str(text).partition("=")
    if not eq:
        raise GridSpecError(label, text, "NAME=LOW:HIGH", f"{label} {str(text)!r}: give NAME=LOW:HIGH, e.g. tmax=20:200")
    column = axis_name(name, label, family)
    return column, range_pair(rng, column, label, family)


def range_pair(value, column: str, label: str, family: TorqueFamily | None = None) -> tuple[float, float]:
    short = short_name(column)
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
    check_values(column, np.array([lo, hi]), where, spec, family)
    if not lo < hi:
        raise GridSpecError(where, spec, "LOW < HIGH", f"{where} {spec!r}: LOW must be below HIGH")
    return lo, hi


def axis_values(column: str, value, label: str, where: str | None = None,
                family: TorqueFamily | None = None) -> np.ndarray:
    """A grid axis given as a spec string, a number or numbers (checked the same way)."""
    where = where or f"{label} {short_name(column)}"
    if isinstance(value, str):
        return parse_values(value, column, label=label, where=where, family=family)
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise GridSpecError(where, value, "numbers", f"{where}: {value!r} are not numbers") from None
    if arr.ndim != 1 or arr.size == 0:
        raise GridSpecError(where, value, "a list of numbers", f"{where}: give one or more numbers")
    if not np.all(np.isfinite(arr)):
        raise GridSpecError(where, value, "finite numbers", f"{where}: not every value is finite")
    check_values(column, arr, where, ",".join(f"{v:g}" for v in arr[:6]), family)
    return arr


def _fixed_values(fixed: Mapping[str, Any] | None, skip: Sequence[str],
                  family: TorqueFamily | None = None) -> dict[str, float]:
    """The torque parameters not swept: given, or the family's defaults (the trapezoid's Te 0.05 s)."""
    out = {}
    for column, p in sweep_parameters(family).items():
        if column in skip:
            continue
        value = (fixed or {}).get(column)
        value = p.sweep_default if value is None else value
        if isinstance(value, str):
            arr = parse_values(value, column, where=column, family=family)
        else:
            arr = axis_values(column, [value], "", where=column, family=family)
        if arr.size != 1:
            raise GridSpecError(column, value, "one value", f"{column} {value!r}: give one value")
        out[column] = float(arr[0])
    return out


def _check_pairs(points: Mapping[str, np.ndarray]) -> None:
    """Every swing's Tu at least its Te (the trapezoid's plateau fits in it); other families' torques are
    checked as they are built (work.prepare_sweep)."""
    if "te_s" not in points or "tu_s" not in points:
        return
    tu, te = points["tu_s"], points["te_s"]
    bad = np.flatnonzero(~(tu >= te))
    if bad.size:
        k = int(bad[0])
        raise GridSpecError("tu_s", float(tu[k]), "at least te_s",
                            f"swing {k}: Tu {tu[k]:g} s is shorter than the plateau Te {te[k]:g} s: every Tu must "
                            f"be at least Te (set te, or sweep tu from {te.max():g} s)")


def _per_column(entries: Mapping[str, Any], label: str, parse, family: TorqueFamily | None = None,
                example: str = "{'tmax': '20:200:10', 'tu': [0.1, 0.2]}") -> dict[str, Any]:
    """{column: parse(column, value)} for each (name, value) of ``entries``; each column once."""
    if not isinstance(entries, Mapping):
        raise GridSpecError(label, entries, "a mapping", f"{label}: give a mapping of names to values, e.g. {example}")
    out = {}
    for name, value in entries.items():
        column = axis_name(name, label, family)
        if column in out:
            raise GridSpecError(label, name, "each name once", f"{label}: {short_name(column)} is given twice")
        out[column] = parse(column, value)
    return out


def grid_axes(axes: Mapping[str, Any], label: str = "grid",
              family: TorqueFamily | None = None) -> dict[str, np.ndarray]:
    """The values of each axis of a grid, keyed by column (names: tmax/tu/te or the columns, or ``family``'s)."""
    values = _per_column(axes, label, lambda column, value: axis_values(column, value, label, family=family), family)
    if not values:
        raise GridSpecError(label, axes, "at least one axis",
                            f"{label}: give at least one of {', '.join(map(short_name, sweep_parameters(family)))}")
    return values


def grid_points(axes: Mapping[str, Any], fixed: Mapping[str, Any] | None = None,
                label: str = "grid", family: TorqueFamily | None = None) -> dict[str, np.ndarray]:
    """Every combination of the axes' values (tmax-major, te fastest), the other parameters ``fixed``.

    ``axes`` maps names (tmax/tu/te or the columns) to spec strings or numbers.

    >>> pts = grid_points({"tmax": "80:100:20", "tu": [0.2, 0.3]})
    >>> pts["tmax_nm"].tolist(), pts["tu_s"].tolist(), pts["te_s"].tolist()
    ([80.0, 80.0, 100.0, 100.0], [0.2, 0.3, 0.2, 0.3], [0.05, 0.05, 0.05, 0.05])
    """
    names = tuple(sweep_parameters(family))
    values = grid_axes(axes, label, family)
    consts = _fixed_values(fixed, skip=tuple(values), family=family)
    for column in names:
        if column in values and fixed is not None and fixed.get(column) is not None:
            raise GridSpecError(label, column, "a grid or a fixed value",
                                f"{label}: {short_name(column)} is both swept and given a fixed value")
    n = math.prod(len(v) for v in values.values())
    if n > MAX_SWINGS:
        raise GridSpecError(label, n, f"at most {MAX_SWINGS} swings",
                            f"{label}: {n:,} combinations, more than {MAX_SWINGS:,}: split the sweep or take larger steps")
    axes_in_order = [values.get(c, np.array([consts.get(c, math.nan)])) for c in names]
    mesh = np.meshgrid(*axes_in_order, indexing="ij")
    points = {c: np.ascontiguousarray(m.ravel()) for c, m in zip(names, mesh)}
    _check_pairs(points)
    return points


def _lhs_unit(n: int, d: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    try:
        engine = qmc.LatinHypercube(d, seed=seed)
    except TypeError:   # a SciPy that took ``seed`` away: ``rng`` is the same generator
        engine = qmc.LatinHypercube(d, rng=np.random.default_rng(seed))
    return engine.random(n)


def checked_int(value, name: str, low: int, high: int) -> int:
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
               label: str = "range", family: TorqueFamily | None = None) -> dict[str, np.ndarray]:
    """A Latin hypercube design of ``n`` swings over ``ranges`` (name -> (low, high) or "LOW:HIGH"),
    drawn by ``scipy.stats.qmc.LatinHypercube(d, seed=seed)``; dimensions in the family's order
    (the trapezoid's tmax, tu, te).
    """
    n = checked_int(n, "lhs", 1, MAX_SWINGS)
    seed = checked_int(seed, "seed", 0, 2**63 - 1)
    names = tuple(sweep_parameters(family))
    bounds = _per_column(ranges, label, lambda column, value: range_pair(value, column, label, family), family,
                         example="{'tmax': (20, 200), 'tu': '0.1:0.5'}")
    if not bounds:
        raise GridSpecError(label, ranges, "at least one range",
                            f"{label}: give at least one range ({_or([short_name(c) for c in names])})")
    consts = _fixed_values(fixed, skip=tuple(bounds), family=family)
    columns = [c for c in names if c in bounds]
    unit = _lhs_unit(n, len(columns), seed)
    points = {}
    for c in names:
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


def points_from(points, family: TorqueFamily | None = None) -> dict[str, np.ndarray]:
    """Swings given one by one: a mapping or DataFrame with tmax_nm, tu_s and te_s, or the family's
    parameters (or some, others default)."""
    params = sweep_parameters(family)
    if not (isinstance(points, Mapping) or hasattr(points, "columns")):
        raise GridSpecError("points", points, "a mapping or DataFrame", "points: give a mapping or DataFrame of "
                                                                        "columns, e.g. {'tmax': [80, 100], 'tu': [0.2, 0.3]}")
    cols = {axis_name(k, "points", family): v for k, v in dict(points).items()}
    arrays = {}
    for c, v in cols.items():
        try:
            arrays[c] = np.atleast_1d(np.asarray(v, dtype=float))
        except (TypeError, ValueError):
            raise GridSpecError(f"points {c}", v, "numbers", f"points {short_name(c)}: {v!r} are not numbers") from None
    lengths = {len(a) for a in arrays.values()}
    if len(lengths) != 1 or not arrays:
        raise GridSpecError("points", sorted(arrays), "columns of one length", "points: give columns of one length")
    n = lengths.pop()
    if n > MAX_SWINGS:
        raise GridSpecError("points", n, f"at most {MAX_SWINGS}", f"points: more than {MAX_SWINGS:,} swings")
    out = {}
    for c, p in params.items():
        a = arrays.get(c, np.full(n, p.sweep_default))
        if not np.all(np.isfinite(a)):
            raise GridSpecError(f"points {c}", a, "finite numbers", f"points {c}: not every value is finite")
        check_values(c, a, f"points {short_name(c)}", "values", family)
        out[c] = np.ascontiguousarray(a)
    _check_pairs(out)
    return out
