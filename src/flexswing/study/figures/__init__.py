"""The figures of the reproduction: one module per figure, listed once in :data:`MODULES`.

Each module ``figNN`` holds everything about its figure: the pieces it needs (its own
piece functions, or shared ones from :mod:`flexswing.study.pieces`), the assembler of its
CSV tables, title and caption, its drawing and the notes the report lists under it, bound
together as ``FIGURE`` (a :class:`flexswing.study.base.Figure`). Adding a figure is a new
module and its name in :data:`MODULES`; the order of :data:`MODULES` is the report's.
Modules whose name starts with ``_`` hold what several figures share.
"""

from __future__ import annotations

import importlib

from ..base import Figure, PieceSpec
from ..grid import Grid

MODULES = ("fig04", "fig04b", "fig05", "fig07", "fig08", "fig09", "fig10", "fig11", "fig12")

FIGURES: tuple[Figure, ...] = tuple(importlib.import_module(f"{__name__}.{m}").FIGURE for m in MODULES)
FIGURE_NAMES = tuple(f.name for f in FIGURES)
BY_NAME = {f.name: f for f in FIGURES}
if len(BY_NAME) != len(FIGURES):
    raise ValueError(f"two figures share a name: {FIGURE_NAMES}")


def piece_specs(grid: Grid) -> list[PieceSpec]:
    """Every independent computation the figures need, each once, in the figures' order."""
    specs: dict[str, PieceSpec] = {}
    for f in FIGURES:
        for s in f.pieces(grid):
            if specs.setdefault(s.name, s) != s:
                raise ValueError(f"two different pieces are named {s.name!r}")
    return list(specs.values())


def render(data) -> dict[str, bytes]:
    """Draw the figure named ``data.name``: {"png": bytes, "svg": bytes}."""
    from ... import plot
    return plot.figure_bytes(BY_NAME[data.name].draw(data))


__all__ = ["MODULES", "FIGURES", "FIGURE_NAMES", "BY_NAME", "piece_specs", "render"]
