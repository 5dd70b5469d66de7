"""The file formats of real clubs: shaft profile CSVs, club files in TOML, and the named presets.

I/O only, no physics. Units are converted once, here, with the factors of
:mod:`flexswing.clubs.units`; values are checked for form (a number, a unit, a monotone
station column), and the physics layers check their ranges.

A **profile CSV** is a station table with the units in the header's brackets::

    # a comment line
    x [in], EI [lbf in^2], mass [g/in]
    0, 30000, 1.65
    ...

The station column is ``x [length]`` (from the butt) or ``from_tip [length]`` (from the
tip; x = L - d with L the butt's distance); ``EI`` takes any unit of
:data:`~flexswing.clubs.units.EI_UNITS` and ``mass`` (per length) any of
:data:`~flexswing.clubs.units.MASS_PER_LENGTH_UNITS`.

A **club file** is TOML with the keys of :data:`CLUB_KEYS` (all optional): fitting units,
SI, metadata and ``shaft_profile``, a profile CSV's path relative to the club file.
"""

from __future__ import annotations

import json
import math
import os
import re
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import tomllib

from flexswing.clubs.entries import ENTRIES, entries_of
from flexswing.common.files import (LocatedFileError, atomic_write, csv_rows, header_cell, open_input, shown,
                                    utf8_text)
from flexswing.core.specs import MAX_PROFILE_STATIONS, PLAUSIBLE_EI_NM2, ShaftProfile, SpecError
from flexswing.clubs.units import (EI_UNITS, INCH_M, LENGTH_UNITS, MASS_PER_LENGTH_UNITS, factor,
                                   gin_from_swingweight, split_header_cell)


class ProfileFileError(LocatedFileError):
    """A profile CSV that cannot be read: the message names the file, the line and the column."""


class ClubFileError(ValueError):
    """A club file that cannot be read or written: the message names the file and the key."""

    def __init__(self, path, message: str, key: str | None = None):
        self.path, self.key = str(path), key
        super().__init__(f"{self.path}" + (f", key '{key}'" if key is not None else "") + f": {message}")


# --- profile CSV ----------------------------------------------------------------------------
_COLUMNS = {"x": LENGTH_UNITS, "from_tip": LENGTH_UNITS, "ei": EI_UNITS, "mass": MASS_PER_LENGTH_UNITS}
_QUANTITY = {"x": "a station from the butt", "from_tip": "a station from the tip", "ei": "EI",
             "mass": "mass per length"}


_HEADER_NAMES = {"x", "from_tip", "ei", "mass"}


def _accepted_columns() -> str:
    units = lambda table: ", ".join(table)  # noqa: E731
    return (f"the columns are x [{units(LENGTH_UNITS)}] (from the butt) or from_tip [same units] (from the tip), "
            f"EI [{units(EI_UNITS)}] and mass [{units(MASS_PER_LENGTH_UNITS)}] (per length)")


def _parse_header(path, row: list[str], line: int) -> dict[str, tuple[int, str, float]]:
    """Column kind -> (index, header text, SI factor), or ProfileFileError naming the column."""
    found: dict[str, tuple[int, str, float]] = {}
    for k, cell in enumerate(row):
        text = cell.strip()
        if not text:
            continue
        kind, unit = split_header_cell(text)
        if kind not in _COLUMNS:
            raise ProfileFileError(path, f"unknown column: {_accepted_columns()}", line,
                                   header_cell(text, k, _HEADER_NAMES))
        if unit is None:
            raise ProfileFileError(path, f"the column needs its unit in brackets, e.g. '{kind} [...]': "
                                   + _accepted_columns(), line, text)
        if kind in found or (kind in ("x", "from_tip") and ({"x", "from_tip"} & set(found))):
            raise ProfileFileError(path, "a second column of the same kind (one station column, one EI, "
                                   "one mass)", line, text)
        try:
            f = factor(unit, _COLUMNS[kind], _QUANTITY[kind])
        except ValueError as exc:
            raise ProfileFileError(path, str(exc), line, text) from None
        found[kind] = (k, text, f)
    if "x" not in found and "from_tip" not in found:
        raise ProfileFileError(path, "no station column: " + _accepted_columns(), line)
    if "ei" not in found:
        raise ProfileFileError(path, "no EI column: " + _accepted_columns(), line)
    if "mass" not in found:
        raise ProfileFileError(path, "no mass column: the mass per length is needed (e.g. 'mass [g/in]'); "
                               + _accepted_columns(), line)
    return found


def _number(path, cell: str, line: int, column: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ProfileFileError(path, f"{shown(cell.strip())} is not a finite number", line, column)
    return value


def read_profile_csv(path) -> tuple[ShaftProfile, list[str]]:
    """A shaft profile from a CSV with units in its header, sorted butt to tip, and its warnings.

    The warnings name each row whose EI lies outside the plausible 1 to 1,000 N m^2. Raises
    ProfileFileError naming the file, the line (1-based, as in the file) and the column,
    also for a file that is not UTF-8 text, a field over 131,072 characters or more than
    MAX_PROFILE_STATIONS (2,000) stations; no text of a file that is not a profile (no
    column header) is quoted.
    """
    header, rows = None, []   # rows: (line, station, EI, mass) in the file's units
    for line, row in csv_rows(path, ProfileFileError):
        if not any(c.strip() for c in row) or row[0].strip().startswith("#"):
            continue
        if header is None:
            header = _parse_header(path, row, line)
            kind = "x" if "x" in header else "from_tip"
            columns = (header[kind], header["ei"], header["mass"])   # station, EI, mass
            width = max(k for k, _, _ in header.values()) + 1
            continue
        if len(row) < width or any(c.strip() for c in row[width:]):
            raise ProfileFileError(path, f"{len(row)} values where the header has {width} columns", line)
        if len(rows) == MAX_PROFILE_STATIONS:
            raise ProfileFileError(path, f"more than {MAX_PROFILE_STATIONS:,} stations: a profile has at most "
                                   f"{MAX_PROFILE_STATIONS:,} (thin the table; the mode solver has 240 elements)",
                                   line)
        rows.append((line, *(_number(path, row[k], line, text) for k, text, _ in columns)))
    if header is None:
        raise ProfileFileError(path, "no header row: " + _accepted_columns())
    if len(rows) < 2:
        raise ProfileFileError(path, f"{len(rows)} data row(s): a profile needs at least 2 stations")
    (_, station_col, fx), (_, ei_col, fe), (_, mass_col, fm) = columns
    for line, _, ei, mass in rows:
        if ei <= 0.0:
            raise ProfileFileError(path, f"EI {ei!r} is not positive", line, ei_col)
        if mass <= 0.0:
            raise ProfileFileError(path, f"mass per length {mass!r} is not positive", line, mass_col)
    # Stations: strictly monotone in file order (increasing for x, either way for from_tip).
    direction = 0
    for (_, s0, _, _), (line, s1, _, _) in zip(rows, rows[1:]):
        if s1 == s0:
            raise ProfileFileError(path, f"duplicate station {s1!r}", line, station_col)
        step = 1 if s1 > s0 else -1
        if kind == "x" and step < 0:
            raise ProfileFileError(path, f"x {s1!r} after {s0!r}: x must increase strictly from the butt",
                                   line, station_col)
        if direction and step != direction:
            raise ProfileFileError(path, f"station {s1!r} after {s0!r} breaks the order of the stations "
                                   "(they must be monotone)", line, station_col)
        direction = step
    if kind == "x":
        first = rows[0]
        if first[1] != 0.0:
            raise ProfileFileError(path, f"the first station is x = {first[1]!r}: it must be the butt, x = 0",
                                   first[0], station_col)
        table = [(line, s * fx, ei, mass) for line, s, ei, mass in rows]
    else:
        tip = min(rows, key=lambda r: r[1])
        if tip[1] != 0.0:
            raise ProfileFileError(path, f"the nearest station to the tip is from_tip = {tip[1]!r}: the table must "
                                   "reach the tip, from_tip = 0", tip[0], station_col)
        butt = max(r[1] for r in rows)
        table = sorted(((line, (butt - d) * fx, ei, mass) for line, d, ei, mass in rows), key=lambda r: r[1])
    lines = [r[0] for r in table]
    try:
        profile = ShaftProfile(tuple(r[1] for r in table), tuple(r[2] * fe for r in table),
                               tuple(r[3] * fm for r in table))
    except SpecError as exc:   # the spec's last word, in the file's words: its line, column and unit
        m = re.fullmatch(r"ShaftProfile\.(\w+)\[(-?\d+)\]", exc.field_name)
        columns_of = {"x_m": (station_col, fx), "ei_nm2": (ei_col, fe), "mass_per_length_kg_m": (mass_col, fm)}
        if m is None or m.group(1) not in columns_of or not isinstance(exc.value, float):
            raise ProfileFileError(path, str(exc)) from None
        column, f = columns_of[m.group(1)]
        unit = split_header_cell(column)[1]
        si = {"x_m": "m", "ei_nm2": "N m^2", "mass_per_length_kg_m": "kg/m"}[m.group(1)]
        allowed = re.sub(r"x_m\[\d+\] = (\S+)", lambda g: f"the station before ({float(g.group(1)) / fx:g} {unit})",
                         exc.allowed)
        what = "a station" if m.group(1) == "x_m" else "a value"
        line = lines[int(m.group(2))]
        if exc.field_name == "ShaftProfile.x_m[-1]":   # the length: the last x, or the butt's from_tip
            what, line = "the shaft's length", lines[0 if kind == "from_tip" else -1]
        raise ProfileFileError(path, f"{what} of {exc.value / f:g} {unit} ({exc.value:.6g} {si}) is out of range: "
                               f"allowed {allowed}", line, column) from None
    lo, hi = PLAUSIBLE_EI_NM2
    warnings = [f"{path}, line {line}: EI {ei:.4g} N m^2 is outside the plausible {lo:g} to {hi:g} N m^2"
                for line, ei in zip(lines, profile.ei_nm2) if not lo <= ei <= hi]
    return profile, warnings


def write_profile_csv(profile: ShaftProfile, path, units: str = "in") -> None:
    """Write a profile as ``x [in],EI [N m^2],mass [g/in]`` (or ``x [m],EI [N m^2],mass [kg/m]``).

    Values are written with every digit (``repr``), so :func:`read_profile_csv` gives the
    profile back to rounding (1e-12 relative).
    """
    columns = {"in": ("x [in]", INCH_M, "mass [g/in]", MASS_PER_LENGTH_UNITS["g/in"]),
               "m": ("x [m]", 1.0, "mass [kg/m]", 1.0)}
    if units not in columns:
        raise ValueError(f"units {units!r}: use 'in' or 'm'")
    x_col, fx, mass_col, fm = columns[units]
    lines = ["# shaft profile: stations x from the butt (the clamped end), piecewise linear between",
             f"{x_col},EI [N m^2],{mass_col}"]
    lines += [f"{x / fx!r},{ei!r},{m / fm!r}"
              for x, ei, m in zip(profile.x_m, profile.ei_nm2, profile.mass_per_length_kg_m)]
    atomic_write(path, "\n".join(lines) + "\n")


# --- club files -------------------------------------------------------------------------------
def _described(*kinds: str) -> dict[str, str]:
    """The file keys of these kinds of :data:`~flexswing.clubs.entries.ENTRIES`, each with its description."""
    return {e.key: e.file_text for e in entries_of(*kinds) if e.file_text is not None}


FITTING_KEYS = _described("fitting", "reading", "profile")
SI_KEYS = _described("si")
METADATA_KEYS = _described("meta")
CLUB_KEYS = {**METADATA_KEYS, **FITTING_KEYS, **SI_KEYS}
_STRING_KEYS = {e.key for e in ENTRIES if e.text and e.key in CLUB_KEYS}


def _checked(entries: Mapping[str, Any], path, writing: bool = False) -> dict[str, Any]:
    """The entries with numbers as floats, or ClubFileError naming the unknown or mistyped key."""
    out = {}
    for key, value in entries.items():
        if key not in CLUB_KEYS:
            if writing and key == "profile_warnings":
                continue
            raise ClubFileError(path, "unknown key: the keys are " + ", ".join(CLUB_KEYS), key)
        if writing and key == "shaft_profile" and isinstance(value, (ShaftProfile, os.PathLike)):
            out[key] = value if isinstance(value, ShaftProfile) else os.fspath(value)
        elif key in _STRING_KEYS:
            if not isinstance(value, str):
                raise ClubFileError(path, f"{value!r} is not a string: {CLUB_KEYS[key]}", key)
            if key == "swingweight":
                try:
                    gin_from_swingweight(value)
                except ValueError as exc:
                    raise ClubFileError(path, str(exc), key) from None
            out[key] = value
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ClubFileError(path, f"{value!r} is not a number: {CLUB_KEYS[key]}", key)
            if not math.isfinite(value):
                raise ClubFileError(path, f"{value!r} is not a finite number: {CLUB_KEYS[key]}", key)
            out[key] = float(value)
    return out


CLUB_FILE_BYTES = 1 << 20   # a club file is a few dozen keys; a larger file is something else


def read_toml(path: Path, error, max_bytes: int, what: str) -> dict[str, Any]:
    """A small TOML file's table (UTF-8, with or without a BOM): ``error(path, message)`` for a file that
    cannot be read, is longer than ``max_bytes`` (not ``what``), is not UTF-8 text or not valid TOML."""
    with open_input(path, error) as fh:
        raw = fh.read(max_bytes + 1)
    if len(raw) > max_bytes:
        raise error(path, f"longer than {max_bytes:,} bytes: not {what}")
    text = utf8_text(path, raw, error)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(path, f"not valid TOML: {exc}") from None


def read_club_file(path) -> dict[str, Any]:
    """A club file's entries (numbers as floats); ``shaft_profile`` loaded as a ShaftProfile.

    The profile's warnings are under ``profile_warnings``. UTF-8 with or without a BOM (as
    the CSVs). Raises ClubFileError naming the file and the key (unknown keys list the
    accepted ones), also for a file that is not UTF-8 text or over CLUB_FILE_BYTES; a bad
    profile CSV (``shaft_profile``, relative to the club file's folder) raises
    ProfileFileError naming the CSV's line, and quotes none of a file that is not a profile.
    """
    path = Path(path)
    entries = _checked(read_toml(path, ClubFileError, CLUB_FILE_BYTES, "a club file"), path)
    if "shaft_profile" in entries:
        csv_path = path.parent / entries["shaft_profile"]
        if not csv_path.exists():   # a FIFO or folder there: read_profile_csv says what it is
            raise ClubFileError(path, f"no profile CSV at {csv_path}", "shaft_profile")
        entries["shaft_profile"], entries["profile_warnings"] = read_profile_csv(csv_path)
    return entries


def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")   # a TOML basic string
    return repr(float(value))


def write_club_file(entries: Mapping[str, Any], path) -> None:
    """Write entries as a club file that :func:`read_club_file` reads back.

    A ShaftProfile under ``shaft_profile`` goes to ``<stem>-profile.csv`` beside the file;
    ``profile_warnings`` is not written (reading finds it again).
    """
    path = Path(path)
    entries = _checked(entries, path, writing=True)
    profile = entries.get("shaft_profile")
    if isinstance(profile, ShaftProfile):
        csv_path = path.with_name(f"{path.stem}-profile.csv")
        write_profile_csv(profile, csv_path)
        entries["shaft_profile"] = csv_path.name
    lines = ["# flexswing club file: keys and units in flexswing.clubs.files.CLUB_KEYS"]
    lines += [f"{key} = {_toml_value(entries[key])}" for key in CLUB_KEYS if key in entries]
    atomic_write(path, "\n".join(lines) + "\n")


# --- presets -----------------------------------------------------------------------------------
def _presets_dir() -> Path:
    return Path(str(resources.files("flexswing.clubs").joinpath("presets")))


def preset_names() -> list[str]:
    """The names of the shipped club presets, in natural order (paper-ei60 before paper-ei100).

    >>> preset_names()[:3]
    ['driver-L', 'driver-R', 'driver-R-profile']
    """
    natural = lambda name: [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name)]  # noqa: E731
    return sorted((p.stem for p in _presets_dir().glob("*.toml")), key=natural)


def preset_path(name: str) -> Path:
    """The club file of a preset (names match without regard to case); ValueError listing the presets."""
    names = {n.lower(): n for n in preset_names()}
    if str(name).lower() not in names:
        raise ValueError(f"unknown club preset {name!r}: the presets are " + ", ".join(names.values()))
    return _presets_dir() / f"{names[str(name).lower()]}.toml"


def read_preset(name: str) -> dict[str, Any]:
    """A preset's entries, as :func:`read_club_file` gives them."""
    return read_club_file(preset_path(name))


__all__ = ["ProfileFileError", "ClubFileError", "read_profile_csv", "write_profile_csv", "read_club_file", "read_toml",
           "write_club_file", "preset_names", "preset_path", "read_preset", "CLUB_KEYS", "FITTING_KEYS",
           "SI_KEYS", "METADATA_KEYS"]
