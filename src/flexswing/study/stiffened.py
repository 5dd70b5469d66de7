"""The paper's claims under the stiffened shaft model: which verdicts change, with numbers.

The figures and claims of the reproduction run the paper's linear shaft model. This
module holds what the runner needs to score the same claims, with the same criteria, on
the second-order stiffened model (``SimulationOptions(shaft_model="stiffened")``):

``stiffened_grid(grid)``    the same grids with ``shaft_model="stiffened"`` (a separate cache key)
``figures_read(figs)``      the figures the claims read, so that only their pieces are recomputed
``evaluate_available``      the claims on the figures that could be assembled; a claim whose
                            figure is missing (a piece failed) or whose check fails is
                            ``not evaluated``, with the reason, instead of stopping the run
``compare``                 one :class:`VerdictChange` per claim: both verdicts and their numbers
``changes_table``, ``changes_sentence``  the CSV table and the report's one-line summary
``diverged_swings``, ``diverged_sentence``  the swings of the pieces whose state blew up, by model

Pure: no files, no plotting, no clocks.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Iterator, Mapping, Sequence

from flexswing.simulator.result import SwingStatus
from .base import FigureData, Piece, Table
from .claims import CLAIMS, Claim, Figures, evaluate_claims
from .grid import Grid

STIFFENED = "stiffened"
NOT_EVALUATED = "not evaluated"


def stiffened_grid(grid: Grid) -> Grid:
    """``grid`` with the stiffened shaft model: the same grids, every swing on the second-order model."""
    return dataclasses.replace(grid, shaft_model=STIFFENED)


class MissingFigure(KeyError):
    """A claim asked for a figure that could not be assembled."""


class _Figures(Mapping):
    """The figures by name; records every name asked for and raises MissingFigure for an absent one."""

    def __init__(self, figs: Mapping[str, FigureData]):
        self._figs = figs
        self.read: set[str] = set()

    def __getitem__(self, name: str) -> FigureData:
        self.read.add(name)
        try:
            return self._figs[name]
        except KeyError:
            raise MissingFigure(name) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._figs)

    def __len__(self) -> int:
        return len(self._figs)


def figures_read(figs: Figures) -> tuple[list[Claim], set[str]]:
    """The claims evaluated on ``figs`` and the names of the figures they read."""
    rec = _Figures(figs)
    claims = evaluate_claims(rec)
    return claims, set(rec.read)


def evaluate_available(figs: Figures, missing: Mapping[str, str] | None = None) -> list[Claim]:
    """Every claim on the figures at hand, in order; one that cannot be scored is ``not evaluated``.

    ``missing`` maps a figure that could not be assembled to why (a piece that failed); a
    claim reading it, or whose check raises, gets the verdict :data:`NOT_EVALUATED` and
    the reason.
    """
    missing = dict(missing or {})
    out = []
    for c in CLAIMS:
        try:
            out.append(c.evaluate(_Figures(figs)))
        except MissingFigure as exc:
            name = exc.args[0]
            out.append(Claim(c.id, c.paper, "", NOT_EVALUATED, "", f"{name}: {missing.get(name, 'not computed')}",
                             c.figure))
        except Exception as exc:  # a check that cannot handle these numbers: report it, do not stop the run
            out.append(Claim(c.id, c.paper, "", NOT_EVALUATED, "", f"{type(exc).__name__}: {exc}", c.figure))
    return out


@dataclass(frozen=True)
class VerdictChange:
    """One claim under both shaft models: the verdicts and what each model gives (its numbers)."""

    id: str
    paper: str
    linear_verdict: str
    linear_model: str
    stiffened_verdict: str
    stiffened_model: str

    @property
    def changed(self) -> bool | None:
        """Whether the verdict differs; None where the stiffened claim could not be evaluated."""
        if self.stiffened_verdict == NOT_EVALUATED:
            return None
        return self.stiffened_verdict != self.linear_verdict

    @property
    def changed_text(self) -> str:
        return {True: "yes", False: "no", None: "n/a"}[self.changed]


def compare(linear: Sequence[Claim], stiffened: Sequence[Claim]) -> list[VerdictChange]:
    """Pair the claims of both models by id, in the order of ``linear``."""
    by_id = {c.id: c for c in stiffened}
    if set(by_id) != {c.id for c in linear}:
        raise ValueError("the linear and the stiffened claims differ")
    out = []
    for c in linear:
        s = by_id[c.id]
        # a claim the stiffened run could not score shows why instead of its numbers
        out.append(VerdictChange(c.id, c.paper, c.verdict, c.model, s.verdict,
                                 s.reason if s.verdict == NOT_EVALUATED else s.model))
    return out


def changes_table(changes: Sequence[VerdictChange]) -> Table:
    """The comparison as a CSV table (one row per claim)."""
    cols = {"id [-]": "id", "paper [-]": "paper", "linear_verdict [-]": "linear_verdict",
            "linear_model [-]": "linear_model", "stiffened_verdict [-]": "stiffened_verdict",
            "stiffened_model [-]": "stiffened_model"}
    tab: Table = {col: [getattr(c, attr) for c in changes] for col, attr in cols.items()}
    tab["changed [-]"] = [c.changed_text for c in changes]
    return tab


def changes_sentence(changes: Sequence[VerdictChange]) -> str:
    """One sentence: how many verdicts change, and which, from what to what."""
    n = len(changes)
    moved = [c for c in changes if c.changed]
    na = [c for c in changes if c.changed is None]
    if moved:
        which = "; ".join(f"{c.id} ({c.linear_verdict} -> {c.stiffened_verdict})" for c in moved)
        s = (f"{len(moved)} of the {n} verdicts change{'s' if len(moved) == 1 else ''} under the stiffened shaft "
             f"model: {which}")
    else:
        s = f"None of the {n} verdicts changes under the stiffened shaft model"
    if na:
        s += f"; {len(na)} could not be evaluated ({', '.join(c.id for c in na)})"
    return s + "."


def diverged_swings(pieces: Mapping[str, Piece]) -> list[tuple[str, int, int]]:
    """("piece/table", diverged, swings) for each piece table with a column of swing statuses (SwingStatus)."""
    statuses = {s.value for s in SwingStatus}
    out = []
    for name, piece in pieces.items():
        for tname, tab in piece.tables.items():
            for col, values in tab.items():
                if col.startswith("status ") and values and all(v in statuses for v in values):
                    out.append((f"{name}/{tname}", sum(v == "diverged" for v in values), len(values)))
    return out


def diverged_sentence(linear: Sequence[tuple[str, int, int]], stiffened: Sequence[tuple[str, int, int]]) -> str:
    """How many swings of the pieces (those with a recorded status) blew up, on each model."""
    def text(rows: Sequence[tuple[str, int, int]]) -> str:
        n, total = sum(r[1] for r in rows), sum(r[2] for r in rows)
        where = ", ".join(f"{r[0]} {r[1]} of {r[2]}" for r in rows if r[1])
        return f"{n} of {total}" + (f" ({where})" if where else "")
    return (f"Swings whose state blew up (status diverged), among those the pieces record with a status: stiffened "
            f"model {text(stiffened)}; linear model {text(linear)}. A figure that rests on such a swing reads nan.")


__all__ = ["diverged_swings", "diverged_sentence", "STIFFENED", "NOT_EVALUATED", "MissingFigure", "VerdictChange", "stiffened_grid", "figures_read",
           "evaluate_available", "compare", "changes_table", "changes_sentence"]
