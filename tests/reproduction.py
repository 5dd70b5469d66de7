"""Helpers shared by the tests of the reproduction (flexswing.study): reading its CSVs and report, copying a run.

The quick reproduction they read runs once per session (the ``quick`` fixture in conftest.py).
"""

from __future__ import annotations

from pathlib import Path
import argparse
import csv
import json
import re
import shutil

from flexswing.study import cli_reproduce
from flexswing.study import figures
from flexswing.study.base import Piece
from flexswing.study.grid import Grid
import flexswing as fs


PAPER = fs.SimulationOptions(shaft_model="linear")  # the reproduction runs the paper's model

UNIT_HEADER = re.compile(r"^\S.* \[[^\]]+\]$")

def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]

def _column(path: Path, name: str) -> list[str]:
    header, rows = _read_csv(path)
    j = header.index(name)
    return [r[j] for r in rows]

def _rows_as_dicts(path: Path) -> list[dict[str, str]]:
    header, rows = _read_csv(path)
    return [dict(zip(header, r)) for r in rows]

def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="flexswing")
    sub = p.add_subparsers(dest="command", required=True)
    cli_reproduce.add_reproduce_parser(sub)
    return p

def _copy(out: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "copy"
    shutil.copytree(out, dst)
    return dst

def _significant_digits(cell: str) -> int:
    mantissa = re.split(r"[eE]", cell.lstrip("+-"))[0].replace(".", "").lstrip("0")
    return len(mantissa.rstrip("0")) if "." in cell or "e" in cell.lower() else len(mantissa)

def _assembled(out: Path) -> dict:
    """The figures of the quick run, assembled again from its cached pieces."""
    grid = Grid.quick_grid()
    pieces = {}
    for spec in figures.piece_specs(grid):
        rec = json.loads((out / "cache" / f"{spec.name}.json").read_text())
        pieces[spec.name] = Piece(rec["piece"], rec["tables"], rec["meta"])
    return {f.name: f.assemble({p: pieces[p] for p in f.piece_names(grid)}, grid) for f in figures.FIGURES}

# --- cache, partial files, interruption -------------------------------------------------------
def _mtimes(out: Path) -> dict[str, int]:
    return {str(p.relative_to(out)): p.stat().st_mtime_ns
            for d in ("data", "cache", "figures", "stiffened") for p in sorted((out / d).rglob("*"))}

# --- the claims under the stiffened shaft model ----------------------------------------------------
STIFFENED = fs.SimulationOptions(shaft_model="stiffened")

def _section(md: str, title: str) -> str:
    return md.split(f"\n## {title}\n", 1)[1].split("\n## ", 1)[0]

def _section_rows(md: str) -> dict[str, list[str]]:
    """The rows of the stiffened section's table by claim id (cells split on unescaped pipes)."""
    lines = [line for line in _section(md, "Under the stiffened shaft model").splitlines()
             if line.startswith("| ") and not line.startswith("| id ")]
    cells = [[c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]] for line in lines]
    return {c[0]: c for c in cells}

DAMAGES = ("truncate", "empty", "garbage", "key_only", "list", "tables_emptied")

def _damage(path: Path, how: str) -> None:
    raw = path.read_bytes()
    if how == "truncate":
        path.write_bytes(raw[: len(raw) // 2])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "garbage":
        path.write_bytes(b"\x89PNG not really" if path.suffix == ".png" else b"garbage,1\n2,3\n")
    elif path.suffix == ".json":
        rec = json.loads(raw)
        if how == "key_only":
            path.write_text(json.dumps({"key": rec.get("key")}))
        elif how == "list":
            path.write_text("[1, 2]")
        else:
            if "tables" in rec:
                rec["tables"] = {k: {} for k in rec["tables"]}
            rec["files"] = []
            path.write_text(json.dumps(rec))
    else:
        path.write_bytes(raw[: len(raw) // 3])
