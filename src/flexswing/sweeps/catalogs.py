"""A catalog of clubs: a CSV (or DataFrame), one club per row, the club flags' long names as columns, read into :class:`CatalogClub` entries."""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any


from flexswing.common.files import LocatedFileError, open_input
from flexswing.core.specs import (Club, Robot, SpecError)


# --- the catalog of clubs ------------------------------------------------------------------------
_CATALOG_EXTRA = ("club", "club_file")


def _catalog_keys() -> tuple[str, ...]:
    from flexswing.clubs.entries import FITTING_KEYS, READING_KEYS, SI_KEYS

    return ("name",) + _CATALOG_EXTRA + SI_KEYS + FITTING_KEYS + READING_KEYS + ("source", "description")


def _text_keys() -> frozenset[str]:
    """The columns read as text: the preset, the club file and the club entries that are strings."""
    from flexswing.clubs.entries import ENTRIES

    return frozenset(_CATALOG_EXTRA + tuple(e.key for e in ENTRIES if e.text))


def _field_key() -> dict[str, str]:
    """A SpecError's field -> the catalog column (entries' own keys map to themselves)."""
    from flexswing.clubs.entries import ENTRIES

    return {field: e.key for e in ENTRIES for field in e.spec_fields}


@dataclass(frozen=True)
class CatalogClub:
    """One club of a catalog: its row (1-based), its name, the entries as read and the club as the robot holds it.

    ``build`` (the club as built, a :class:`~flexswing.clubs.fitting.ClubBuild`) and ``reading`` (how
    its cpm is read, a FrequencyMeasurement) give the rows' fitting-shop figures; a club without a
    build is taken as given in SI (``build_from_club``), its cpm read in the 5 in clamp, head on.
    """

    row: int
    name: str
    club: Club
    entries: tuple[tuple[str, Any], ...] = ()
    warnings: tuple[str, ...] = ()
    build: Any = None
    reading: Any = None

    def shop_quantities(self) -> dict[str, Any]:
        """EI, cpm, swingweight and MOI under ``club --json``'s keys (:func:`flexswing.clubs.fitting.shop_quantities`)."""
        from flexswing.clubs.fitting import build_from_club, shop_quantities

        build = self.build if self.build is not None else build_from_club(self.club)
        return shop_quantities(build, self.reading)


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
        with open_input(path, text=True) as fh:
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
    frame = hasattr(catalog, "columns") and hasattr(catalog, "itertuples")
    if not (frame or isinstance(catalog, (str, os.PathLike))):
        raise SpecError("catalog", catalog, "a CSV file's path (a str or os.PathLike) or a pandas DataFrame")
    label, folder, header_line, header, rows = _catalog_rows(catalog)
    keys, text_keys, field_key = _catalog_keys(), _text_keys(), _field_key()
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
            if key in text_keys:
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
            key = field_key.get(exc.field_name, exc.field_name)
            raise fail(f"{key} = {exc.value!r} is out of range: allowed {exc.allowed}",
                       key if key in shown else None) from None
        except (EntryError, FittingError) as exc:
            flags = [_column_key(f) for f in re.findall(r"--[a-z][a-z0-9-]*", str(exc))]
            raise fail(str(exc), next((k for k in flags if k in shown), None)) from None
        name = str(entries.get("name") or choice.name or f"row {r}")
        shown_entries = tuple((k, v) for k, v in entries.items())
        clubs.append(CatalogClub(row=r, name=name, club=choice.club, entries=shown_entries,
                                 warnings=tuple(choice.warnings), build=choice.build, reading=choice.reading))
    return clubs


def _relative(folder: Path | None, text: str) -> Path:
    p = Path(text).expanduser()
    return p if p.is_absolute() or folder is None else folder / p
