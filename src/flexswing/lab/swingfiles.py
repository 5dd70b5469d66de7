"""Measured swings as CSV files: read a robot's log into a MeasuredSwing, write one back.

I/O only, no physics. A **measured-swing CSV** has the units in the header's brackets,
one row per sample, and the release time (when the robot logged it) as a comment line::

    # release_time [s] = 0.2188
    t [s], theta1 [rad], theta2 [rad], torque [N m], tip_deflection [mm]
    0.000, 1.5708, 0.0000, 0.00, -1.21
    ...

Columns (in any order; names without regard to case): ``t`` (or ``time``) in [s] or
[ms]; ``theta1`` and ``theta2`` in [rad] or [deg]; ``torque`` (the shoulder torque as
logged) in [N m]; optionally ``tip_deflection`` in [m] or [mm]. The release comment
takes [s] or [ms]; other comment lines (``#`` first) and blank lines are skipped. Units
are converted to SI here, once. A logger's pre-trigger samples (t < 0) are dropped: the
record starts at the trigger, t = 0 (a sample there, linear between its neighbours, where
none was logged). A record sampled below :data:`MIN_SAMPLE_HZ` is read,
with a :class:`LowSampleRateWarning`: the shaft's first mode (about 5 to 10 Hz in the
robot) and the release then fall between samples. Other columns (``simulate --csv``'s
``omega1 [rad/s]``, ``head_speed [m/s]``, ...) are ignored, with an
:class:`IgnoredColumnsWarning` naming them: ``simulate``'s own CSV is a measured swing.

**Plausibility.** A file whose numbers cannot be a robot's swing in the header's units
is refused, the error naming the file, the line, the column and the likely cause
(``90 looks like degrees: 1.571 rad?``): the record lasts from :data:`MIN_RECORD_S` to
:data:`MAX_RECORD_S` (a swing lasts a fraction of a second); it starts within
:data:`START_TOLERANCE_RAD` of the robot's start posture (the options', theta1 = pi/2,
theta2 = 0); neither angle exceeds :data:`MAX_ANGLE_RAD` (two turns); the torque stays
within the drive's range, the most the planner ever commands (``PlanBounds.tmax_max_nm``,
500 N m); the times increase strictly.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence

import numpy as np

from flexswing.common.files import LocatedFileError, atomic_write, csv_rows, header_cell, printable, shown
from flexswing.core.specs import SimulationOptions, SpecError
from flexswing.clubs.units import factor, split_header_cell
from flexswing.lab.measured import MeasuredSwing

MIN_SAMPLE_HZ = 500.0
MAX_SAMPLES = 200_000    # a record's rows at most: 20 s at 10 kHz, ten times a swing at a fast logger's rate
# Plausibility on reading (a swing's numbers in another unit than the header's are refused):
MIN_RECORD_S, MAX_RECORD_S = 0.005, 5.0   # the record from the trigger: a swing lasts a fraction of a second
START_TOLERANCE_RAD = 0.2                 # the first sample's angles from the robot's start posture, at most
MAX_ANGLE_RAD = 4.0 * math.pi             # two turns: no joint of the robot turns further in a swing

TIME_UNITS = {"s": 1.0, "ms": 1.0e-3}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
TORQUE_UNITS = {"N m": 1.0, "Nm": 1.0}
DEFLECTION_UNITS = {"m": 1.0, "mm": 1.0e-3}

# column kind -> (MeasuredSwing field, units, quantity, required)
_COLUMNS = {
    "t": ("time_s", TIME_UNITS, "time", True),
    "theta1": ("theta1_rad", ANGLE_UNITS, "the arm angle theta1", True),
    "theta2": ("theta2_rad", ANGLE_UNITS, "the club angle theta2", True),
    "torque": ("torque_nm", TORQUE_UNITS, "the shoulder torque", True),
    "tip_deflection": ("tip_deflection_m", DEFLECTION_UNITS, "the tip deflection", False),
}
_ALIASES = {"time": "t"}
_RELEASE = re.compile(r"^#\s*release_time\s*(?:\[\s*(.*?)\s*\])?\s*=\s*(.*?)\s*$", re.IGNORECASE)


class SwingFileError(LocatedFileError):
    """A measured-swing CSV that cannot be read: the message names the file, the line and the column."""


class LowSampleRateWarning(UserWarning):
    """A measured swing sampled below MIN_SAMPLE_HZ."""


class IgnoredColumnsWarning(UserWarning):
    """A measured-swing CSV with columns a measured swing does not use (simulate's omega1, head_speed, ...)."""


def _accepted() -> str:
    units = lambda table: ", ".join(table)  # noqa: E731
    return (f"the columns are t [{units(TIME_UNITS)}], theta1 [{units(ANGLE_UNITS)}], theta2 [same], "
            f"torque [{units(TORQUE_UNITS)}] and optionally tip_deflection [{units(DEFLECTION_UNITS)}]")


def _parse_header(path, row: list[str], line: int) -> tuple[dict[str, tuple[int, str, float]], list[str]]:
    """(column kind -> (index, header text, SI factor), the other columns' names); SwingFileError naming the column."""
    found: dict[str, tuple[int, str, float]] = {}
    ignored: list[str] = []
    for k, cell in enumerate(row):
        text = cell.strip()
        if not text:
            continue
        kind, unit = split_header_cell(text)
        kind = _ALIASES.get(kind, kind)
        if kind not in _COLUMNS:
            ignored.append(header_cell(text, k, set(_COLUMNS) | set(_ALIASES)))
            continue
        if unit is None:
            raise SwingFileError(path, f"the column needs its unit in brackets, e.g. '{kind} [...]': {_accepted()}",
                                 line, text)
        if kind in found:
            raise SwingFileError(path, f"a second {kind} column", line, text)
        _, units, quantity, _ = _COLUMNS[kind]
        try:
            f = factor(unit, units, quantity)
        except ValueError as exc:
            raise SwingFileError(path, str(exc), line, text) from None
        found[kind] = (k, text, f)
    missing = [kind for kind, (_, _, _, required) in _COLUMNS.items() if required and kind not in found]
    if missing:
        others = f" (the others, {_names(ignored)}, are not read)" if ignored else ""
        raise SwingFileError(path, f"no {missing[0]} column: {_accepted()}{others}", line)
    return found, ignored


def _names(columns: list[str], shown_at_most: int = 4) -> str:
    """"'a', 'b' and 3 more": a list of column names, cut short."""
    text = ", ".join(shown(c) for c in columns[:shown_at_most])
    return text + (f" and {len(columns) - shown_at_most} more" if len(columns) > shown_at_most else "")


def ignored_columns_note(path, ignored: list[str]) -> str:
    """The one line that says which columns of a file were not read."""
    return (f"{path}: ignored {len(ignored)} column(s) a measured swing does not use: {_names(ignored)} "
            "(read: t, theta1, theta2, torque, tip_deflection)")


def _number(path, cell: str, line: int, column: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise SwingFileError(path, f"{shown(cell.strip())} is not a finite number", line, column)
    return value


def _release(path, text: str, line: int) -> float:
    m = _RELEASE.match(text.strip())
    unit = m.group(1) if m.group(1) is not None else ""
    if not unit:
        raise SwingFileError(path, "the release time needs its unit: '# release_time [s] = 0.2188'", line)
    try:
        f = factor(unit, TIME_UNITS, "the release time")
    except ValueError as exc:
        raise SwingFileError(path, str(exc), line) from None
    try:
        value = float(m.group(2))
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value < 0.0:
        raise SwingFileError(path, f"release_time {m.group(2)!r} is not a time at or after 0", line)
    return value * f


def sampling_warnings(measured: MeasuredSwing, path=None) -> list[str]:
    """One line when the record is sampled below MIN_SAMPLE_HZ (the shaft's motion falls between samples)."""
    hz = measured.sample_hz
    if hz >= MIN_SAMPLE_HZ:
        return []
    where = f"{path}: " if path is not None else ""
    return [f"{where}sampled at {hz:.4g} Hz, below {MIN_SAMPLE_HZ:g} Hz: the shaft's vibration and the release "
            "fall between samples, and EI is poorly determined"]


def read_measured_csv(path, *, start_posture_rad: tuple[float, float] | None = None) -> MeasuredSwing:
    """A MeasuredSwing (SI) from a CSV with units in its header; warns (LowSampleRateWarning) below 500 Hz,
    and (IgnoredColumnsWarning) for columns it does not read.

    Raises SwingFileError naming the file, the line (1-based, as in the file) and the column,
    also for a file that is not UTF-8 text, a field over 131,072 characters, more than
    MAX_SAMPLES rows, or numbers that cannot be a swing (the module docstring's plausibility,
    the start posture ``start_posture_rad``, (theta1, theta2), that of ``SimulationOptions()``
    unless given).
    """
    if start_posture_rad is None:
        defaults = SimulationOptions()
        start_posture_rad = (defaults.start_theta1_rad, defaults.start_theta2_rad)
    header, rows, release, release_line = None, [], None, None
    for line, row in csv_rows(path, SwingFileError):
        if not any(c.strip() for c in row):
            continue
        first = row[0].strip()
        if first.startswith("#"):
            text = ",".join(row)
            if _RELEASE.match(text.strip()):
                if release is not None:
                    raise SwingFileError(path, f"a second release_time (the first is on line {release_line})",
                                         line)
                release, release_line = _release(path, text, line), line
            continue
        if header is None:
            header, ignored = _parse_header(path, row, line)
            width = max(k for k, c in enumerate(row) if c.strip()) + 1
            continue
        if len(row) < width or any(c.strip() for c in row[width:]):
            raise SwingFileError(path, f"{len(row)} values where the header has {width} columns", line)
        if len(rows) == MAX_SAMPLES:
            raise SwingFileError(path, f"more than {MAX_SAMPLES:,} samples: a record has at most {MAX_SAMPLES:,}",
                                 line)
        rows.append((line, {kind: _number(path, row[k], line, text) * f for kind, (k, text, f) in header.items()}))
    if header is None:
        raise SwingFileError(path, "no header row: " + _accepted())
    if len(rows) < 10:
        raise SwingFileError(path, f"{len(rows)} data row(s): a measured swing needs at least 10 samples")
    t_col = header["t"][1]
    for (_, a), (line, b) in zip(rows, rows[1:]):
        if b["t"] <= a["t"]:
            raise SwingFileError(path, f"t {b['t']:.12g} s after {a['t']:.12g} s: times must increase strictly",
                                 line, t_col)
    rows = _from_the_trigger(path, rows)
    _check_plausible(path, rows, header, start_posture_rad)
    t_end = rows[-1][1]["t"]
    if release is not None and release > t_end:
        raise SwingFileError(path, f"release_time {release:g} s is after the record's end at {t_end:g} s",
                             release_line)
    columns = {kind: np.array([r[kind] for _, r in rows]) for kind in header}
    try:
        measured = MeasuredSwing(columns["t"], columns["theta1"], columns["theta2"], columns["torque"],
                                 columns.get("tip_deflection"), release)
    except SpecError as exc:   # the reader's own checks come first; this is the spec's last word
        raise SwingFileError(path, str(exc)) from None
    if ignored:
        warnings.warn(ignored_columns_note(path, ignored), IgnoredColumnsWarning, stacklevel=2)
    for text in sampling_warnings(measured, path):
        warnings.warn(text, LowSampleRateWarning, stacklevel=2)
    return measured


_UNIT_WORDS = {"s": "seconds", "ms": "milliseconds", "rad": "radians", "deg": "degrees"}


def _unit_hint(raw: float, own_factor: float, units: dict[str, float], si: str, plausible) -> str:
    """'; 90 looks like degrees: 1.571 rad?' where the file's number, read in another of the
    column's units, is plausible (the header's unit is then most likely wrong), else ''."""
    for unit, f in units.items():
        if f != own_factor and plausible(raw * f):
            return f"; {raw:g} looks like {_UNIT_WORDS.get(unit, unit)}: {raw * f:.4g} {si}?"
    return ""


def _check_plausible(path, rows: list, header: dict, start_posture_rad) -> None:
    """SwingFileError naming the file, the line, the column and the likely cause where the
    record (SI, from the trigger) cannot be the robot's swing: see the module docstring."""
    # the record's length: milliseconds under [s], seconds under [ms]
    line, t_end = rows[-1][0], rows[-1][1]["t"]
    _, text, f = header["t"]
    if not MIN_RECORD_S <= t_end <= MAX_RECORD_S:
        within = lambda v: MIN_RECORD_S <= v <= MAX_RECORD_S  # noqa: E731
        raise SwingFileError(path, f"the record lasts {t_end:g} s from the trigger, where a swing lasts a fraction "
                             f"of a second ({MIN_RECORD_S:g} to {MAX_RECORD_S:g} s)"
                             + _unit_hint(t_end / f, f, TIME_UNITS, "s", within), line, text)
    # the angles: the robot's start posture, and at most two turns (degrees under [rad], radians under [deg])
    for kind, start in zip(("theta1", "theta2"), start_posture_rad):
        _, text, f = header[kind]
        line, first = rows[0][0], rows[0][1][kind]
        if abs(first - start) > START_TOLERANCE_RAD:
            near = lambda v: abs(v - start) <= START_TOLERANCE_RAD  # noqa: E731
            unit = split_header_cell(text)[1]
            read = f"{first / f:g} {unit}" + (f" = {first:.4g} rad" if f != 1.0 else "")
            raise SwingFileError(path, f"the swing starts at {kind} = {read}, where the robot starts at "
                                 f"{start:.4g} rad (within {START_TOLERANCE_RAD:g} rad)"
                                 + _unit_hint(first / f, f, ANGLE_UNITS, "rad", near), line, text)
        line, worst = max(((ln, r[kind]) for ln, r in rows), key=lambda lr: abs(lr[1]))
        if abs(worst) > MAX_ANGLE_RAD:
            turns = lambda v: abs(v) <= MAX_ANGLE_RAD  # noqa: E731
            raise SwingFileError(path, f"{kind} reaches {worst:.4g} rad, more than two turns ({MAX_ANGLE_RAD:.4g} "
                                 "rad) in a swing" + _unit_hint(worst / f, f, ANGLE_UNITS, "rad", turns), line, text)
    # the torque: within the drive's range
    from flexswing.planning.planner import PlanBounds

    drive = PlanBounds().tmax_max_nm
    line, worst = max(((ln, r["torque"]) for ln, r in rows), key=lambda lr: abs(lr[1]))
    if abs(worst) > drive:
        hint = f"; {worst:g} looks like N cm: {worst / 100:g} N m?" if abs(worst) / 100 <= drive else ""
        raise SwingFileError(path, f"the torque reaches {worst:g} N m, beyond the drive's range (the most the "
                             f"planner commands, {drive:g} N m){hint}", line, header["torque"][1])


def _from_the_trigger(path, rows: list) -> list:
    """The samples from the trigger on: a logger's pre-trigger samples (t < 0) are dropped.

    When the trigger falls between two samples, the record starts with one at t = 0,
    linear between them (the swing starts at the trigger, as the model's does).
    """
    pre = sum(1 for _, r in rows if r["t"] < 0.0)
    if not pre:
        return rows
    post = rows[pre:]
    if len(post) < 10:
        raise SwingFileError(path, f"{len(post)} sample(s) from the trigger (t >= 0; {pre} before it, dropped): a "
                             "measured swing needs at least 10")
    if post[0][1]["t"] > 0.0:
        (_, a), (line, b) = rows[pre - 1], post[0]
        w = -a["t"] / (b["t"] - a["t"])
        start = {k: a[k] + w * (b[k] - a[k]) for k in a}
        start["t"] = 0.0
        post = [(line, start)] + post
    return post


def write_measured_csv(path, measured: MeasuredSwing, *, notes: Sequence[str] = ()) -> None:
    """Write a MeasuredSwing to ``path`` in SI (``t [s]``, ``theta1 [rad]``, ...), every digit, the release
    and each of ``notes`` as a comment line.

    The path comes first, as in ``result.to_csv(path)``'s reading "write to path"; the older
    order, ``write_measured_csv(measured, path)``, is read the same (the arguments' types tell
    them apart). :func:`read_measured_csv` gives the same swing back, exactly.
    """
    if isinstance(path, MeasuredSwing) and not isinstance(measured, MeasuredSwing):
        path, measured = measured, path
    if not isinstance(measured, MeasuredSwing):
        raise SpecError("measured", measured, "a MeasuredSwing")
    lines = ["# flexswing measured swing: SI units, one row per sample (flexswing.lab.swingfiles)"]
    lines += [f"# {printable(note)}" for note in notes]
    if measured.release_time_s is not None:
        lines.append(f"# release_time [s] = {measured.release_time_s!r}")
    names = ["t [s]", "theta1 [rad]", "theta2 [rad]", "torque [N m]"]
    cols = [measured.time_s, measured.theta1_rad, measured.theta2_rad, measured.torque_nm]
    if measured.tip_deflection_m is not None:
        names.append("tip_deflection [m]")
        cols.append(measured.tip_deflection_m)
    lines.append(",".join(names))
    lines += [",".join(repr(float(v)) for v in row) for row in zip(*cols)]
    atomic_write(path, "\n".join(lines) + "\n")


__all__ = ["read_measured_csv", "write_measured_csv", "sampling_warnings", "ignored_columns_note", "SwingFileError",
           "LowSampleRateWarning", "IgnoredColumnsWarning", "MIN_SAMPLE_HZ", "MIN_RECORD_S", "MAX_RECORD_S",
           "START_TOLERANCE_RAD", "MAX_ANGLE_RAD", "MAX_SAMPLES", "TIME_UNITS", "ANGLE_UNITS", "TORQUE_UNITS",
           "DEFLECTION_UNITS"]
