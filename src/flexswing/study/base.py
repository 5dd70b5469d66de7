"""What pieces, figures and claims are made of: the containers and the helpers on tables.

Tables are ``dict[column, list]`` with the unit in each column name, ``"tu [s]"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

Table = dict  # column name with unit -> list of values


@dataclass
class Piece:
    """The result of one independent computation: raw tables and facts (JSON-able)."""

    name: str
    tables: dict[str, Table]
    meta: dict[str, Any]


@dataclass(frozen=True)
class PieceSpec:
    """One independent computation, ``function(grid, **params)``: the unit of parallel work and of caching."""

    name: str
    function: Callable[..., Piece]
    params: dict = field(default_factory=dict)
    cost: float = 1.0   # rough relative cost, to start the longest first

    @property
    def function_name(self) -> str:
        """The function's dotted name (it is part of the cache key)."""
        return f"{self.function.__module__}.{self.function.__qualname__}"

    def compute(self, grid) -> Piece:
        """Run the computation; the piece is named after the spec."""
        piece = self.function(grid, **self.params)
        piece.name = self.name
        return piece


@dataclass
class FigureData:
    """A figure's CSV tables (stem -> table) and derived numbers."""

    name: str
    title: str
    caption: str
    tables: dict[str, Table]
    meta: dict[str, Any]


def _no_notes(data: FigureData) -> list[str]:
    return []


@dataclass(frozen=True)
class Figure:
    """One figure of the reproduction, declared in its own module of :mod:`flexswing.study.figures`.

    ``pieces(grid)`` the computations it needs; ``assemble(pieces, grid)`` its tables, derived
    numbers, title and caption (cheap and pure); ``draw(data)`` a matplotlib Figure;
    ``notes(data)`` the lines the report lists under it.
    """

    name: str
    pieces: Callable[[Any], list[PieceSpec]]
    assemble: Callable[[Mapping[str, Piece], Any], FigureData]
    draw: Callable[[FigureData], Any]
    notes: Callable[[FigureData], list[str]] = _no_notes

    def piece_names(self, grid) -> list[str]:
        return [s.name for s in self.pieces(grid)]


# --- helpers on tables ---------------------------------------------------------------------
def rows(tab: Table, **where) -> Table:
    """The rows where each named column equals the value."""
    n = len(next(iter(tab.values()))) if tab else 0
    mask = np.ones(n, bool)
    for col, val in where.items():
        mask &= np.asarray(tab[col], dtype=object) == val
    return {k: [v for v, m in zip(vals, mask) if m] for k, vals in tab.items()}


def concat(tables: Sequence[Table], extra: Sequence[Mapping[str, Any]]) -> Table:
    """Stack tables, prefixing constant columns from ``extra`` (one mapping per table)."""
    out: Table = {}
    for tab, ex in zip(tables, extra):
        n = len(next(iter(tab.values())))
        for k, v in ex.items():
            out.setdefault(k, []).extend([v] * n)
        for k, vals in tab.items():
            out.setdefault(k, []).extend(vals)
    return out


def floats(values) -> np.ndarray:
    """A column as a float array (None and NaN as NaN)."""
    return np.asarray(values, dtype=float)


def num_text(x: Any, fmt: str = ".3g") -> str:
    """A number for the report, "n/a" for None, NaN and infinities."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return format(x, fmt)


# --- the model's validity -------------------------------------------------------------------
WITHIN_MODEL = "within the model"
BEYOND_MODEL = "beyond the model"
# The shaft model whose every swing is scored, as the paper scored them: the paper's own linear model (the
# reproduction proper; its validated range, flexswing.core.validity, is about how far it departs from the exact
# engine, which the paper's claims about its model do not rest on). Any other model is scored only within its range.
SCORED_ON_EVERY_SWING = "linear"


def swing_validity(status: str, warnings: Sequence[str]) -> str:
    """Where a swing stands: ``diverged`` or ``inaccurate`` (its status: its numbers are not to be read),
    :data:`BEYOND_MODEL` (validity warnings: it left the range the model was validated in,
    :func:`flexswing.core.validity.validity_warnings`) or :data:`WITHIN_MODEL`."""
    if status in ("diverged", "inaccurate"):
        return status
    return BEYOND_MODEL if warnings else WITHIN_MODEL


def scored(validity: str, shaft_model: str) -> bool:
    """Whether a claim may rest on a swing of this validity on this shaft model (see :data:`SCORED_ON_EVERY_SWING`)."""
    return shaft_model == SCORED_ON_EVERY_SWING or validity == WITHIN_MODEL


def scored_flags(validity: Sequence[Mapping[str, Any]] | None, n: int) -> np.ndarray:
    """Per row, whether a claim may rest on it, from a piece's per-row validity facts (all rows where none are given)."""
    if not validity or len(validity) != n:
        return np.ones(n, bool)
    return np.array([bool(v and v["scored"]) for v in validity], bool)


def tag(x: float) -> str:
    """A number as a piece-name suffix: 0.2525 -> "0p2525"."""
    return f"{x:g}".replace(".", "p")


__all__ = ["WITHIN_MODEL", "BEYOND_MODEL", "SCORED_ON_EVERY_SWING", "swing_validity", "scored", "scored_flags", "Table", "Piece", "PieceSpec", "FigureData", "Figure", "rows", "concat", "floats", "num_text", "tag"]
