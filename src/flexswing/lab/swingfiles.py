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
robot) and the release then fall between samples.
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np

from flexswing.common.files import LocatedFileError, atomic_write, csv_rows, header_cell, shown
from flexswing.core.specs import SpecError
from flexswing.clubs.units import factor, split_header_cell
from flexswing.lab.measured import MeasuredSwing

MIN_SAMPLE_HZ = 500.0
MAX_SAMPLES = 200_000    # a record's rows at most: 20 s at 10 kHz, ten times a swing at a fast logger's rate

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


def _accepted() -> str:
    units = lambda table: ", ".join(table)  # noqa: E731
    return (f"the columns are t [{units(TIME_UNITS)}], theta1 [{units(ANGLE_UNITS)}], theta2 [same], "
            f"torque [{units(TORQUE_UNITS)}] and optionally tip_deflection [{units(DEFLECTION_UNITS)}]")


def _parse_header(path, row: list[str], line: int) -> dict[str, tuple[int, str, float]]:
    """Column kind -> (index, header text, SI factor), or SwingFileError naming the column."""
    found: dict[str, tuple[int, str, float]] = {}
    for k, cell in enumerate(row):
        text = cell.strip()
        if not text:
            continue
        kind, unit = split_header_cell(text)
        kind = _ALIASES.get(kind, kind)
        if kind not in _COLUMNS:
            raise SwingFileError(path, f"unknown column: {_accepted()}", line,
                                 header_cell(text, k, set(_COLUMNS) | set(_ALIASES)))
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
        raise SwingFileError(path, f"no {missing[0]} column: {_accepted()}", line)
    return found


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


def read_measured_csv(path) -> MeasuredSwing:
    """A MeasuredSwing (SI) from a CSV with units in its header; warns (LowSampleRateWarning) below 500 Hz.

    Raises SwingFileError naming the file, the line (1-based, as in the file) and the column,
    also for a file that is not UTF-8 text, a field over 131,072 characters or more than
    MAX_SAMPLES rows.
    """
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
            header = _parse_header(path, row, line)
            width = max(k for k, _, _ in header.values()) + 1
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
            raise SwingFileError(path, f"t {b['t']!r} s after {a['t']!r} s: times must increase strictly",
                                 line, t_col)
    rows = _from_the_trigger(path, rows)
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
    for text in sampling_warnings(measured, path):
        warnings.warn(text, LowSampleRateWarning, stacklevel=2)
    return measured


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


def write_measured_csv(measured: MeasuredSwing, path) -> None:
    """Write a MeasuredSwing in SI (``t [s]``, ``theta1 [rad]``, ...), every digit, the release as a comment.

    :func:`read_measured_csv` gives the same swing back, exactly.
    """
    if not isinstance(measured, MeasuredSwing):
        raise SpecError("measured", measured, "a MeasuredSwing")
    lines = ["# flexswing measured swing: SI units, one row per sample (flexswing.lab.swingfiles)"]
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


__all__ = ["read_measured_csv", "write_measured_csv", "sampling_warnings", "SwingFileError", "LowSampleRateWarning",
           "MIN_SAMPLE_HZ", "MAX_SAMPLES", "TIME_UNITS", "ANGLE_UNITS", "TORQUE_UNITS", "DEFLECTION_UNITS"]
