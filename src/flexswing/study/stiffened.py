"""The paper's claims under the stiffened shaft model: which verdicts change, with numbers.

The figures and claims of the reproduction run the paper's linear shaft model. This
module holds what the runner needs to score the same claims, with the same criteria, on
the second-order stiffened model (``SimulationOptions(shaft_model="stiffened")``):

``stiffened_grid(grid)``    the same grids with ``shaft_model="stiffened"`` (a separate cache key)
``figures_read(figs)``      the figures the claims read, so that only their pieces are recomputed
``figures_asked()``         the figures they ask for first, before any is assembled (the run's total up front)
``evaluate_available``      the claims on the figures that could be assembled; a claim whose
                            figure is missing (a piece failed) or whose check fails is
                            ``not evaluated``, with the reason, instead of stopping the run
``compare``                 one :class:`VerdictChange` per claim: both verdicts and their numbers
``changes_table``, ``changes_sentence``  the CSV table and the report's one-line summary
``validity_counts``, ``validity_table``, ``validity_sentence``  the swings of the pieces within the model's
                            validated range, beyond it, diverged, by model (pieces.validity_facts)

Pure: no files, no plotting, no clocks.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Iterator, Mapping, Sequence

from flexswing.core.specs import ShaftModel
from flexswing.core.validity import VALID_RANGES
from .base import BEYOND_MODEL, WITHIN_MODEL, FigureData, Piece, Table
from .claims import CLAIMS, Claim, Figures, NotScored, evaluate_claims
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


def figures_asked() -> set[str]:
    """The figures the claims ask for, known before any figure is assembled (so that a run can count
    the stiffened pieces up front): each claim run on no figures records the one it asks for first.
    :func:`figures_read` on the assembled figures gives the whole set (a claim may read a second
    figure after its first)."""
    rec = _Figures({})
    for c in CLAIMS:
        try:
            c.check(rec)
        except Exception:   # MissingFigure at its first figure: the name is recorded
            pass
    return set(rec.read)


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
        except NotScored as exc:   # nothing within the model's range to score it on: the reason says why
            out.append(Claim(c.id, c.paper, "", NOT_EVALUATED, "", str(exc), c.figure))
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


def _validity_facts(obj: Any) -> Iterator[Mapping]:
    """Every swing's validity facts (a mapping with ``validity`` and ``scored``, pieces.validity_facts) in a piece's meta."""
    if isinstance(obj, Mapping):
        if "validity" in obj and "scored" in obj:
            yield obj
            return
        obj = list(obj.values())
    if isinstance(obj, (list, tuple)):
        for v in obj:
            yield from _validity_facts(v)


def validity_counts(pieces: Mapping[str, Piece]) -> dict[str, dict[str, int]]:
    """Per piece, how many of the swings it records (pieces.validity_facts) are within the model, beyond it, diverged."""
    out: dict[str, dict[str, int]] = {}
    for name, piece in pieces.items():
        counts: dict[str, int] = {}
        for f in _validity_facts(piece.meta):
            counts[f["validity"]] = counts.get(f["validity"], 0) + 1
        if counts:
            out[name] = dict(sorted(counts.items()))
    return out


def validity_table(linear: Mapping[str, Mapping[str, int]], stiffened: Mapping[str, Mapping[str, int]]) -> Table:
    """The counts of both models as a CSV table: one row per model, piece and validity."""
    tab: Table = {"shaft_model [-]": [], "piece [-]": [], "validity [-]": [], "swings [-]": []}
    for model, counts in (("linear", linear), (STIFFENED, stiffened)):
        for piece, by in counts.items():
            for word, n in by.items():
                for col, v in zip(tab, (model, piece, word, n)):
                    tab[col].append(v)
    return tab


def _total(counts: Mapping[str, Mapping[str, int]], word: str | None = None) -> int:
    return sum(n for by in counts.values() for w, n in by.items() if word is None or w == word)


def validity_sentence(linear: Mapping[str, Mapping[str, int]], stiffened: Mapping[str, Mapping[str, int]]) -> str:
    """How many of the swings the claims' pieces record left the stiffened model's validated range or diverged, where,
    and what the scoring does with them; the linear model's count beside it."""
    rng = VALID_RANGES[ShaftModel.STIFFENED]
    total = _total(stiffened)
    beyond, div = _total(stiffened, BEYOND_MODEL), _total(stiffened, "diverged")
    inacc = _total(stiffened, "inaccurate")
    # where the failed swings are (those beyond the model are in nearly every piece: by piece in the CSV)
    where = "; ".join(f"{name} " + ", ".join(f"{n} {w}" for w, n in by.items() if w not in (WITHIN_MODEL, BEYOND_MODEL))
                      for name, by in stiffened.items() if any(w not in (WITHIN_MODEL, BEYOND_MODEL) for w in by))
    lin_beyond = _total(linear, BEYOND_MODEL)
    return (f"Of the {total} swings the claims' pieces record on the stiffened model, {beyond} went beyond the model "
            f"(their largest tip deflection above {100 * rng.max_tip_deflection_fraction:g} % of the shaft or tip slope "
            f"above {rng.max_tip_slope_rad:g} rad, the range it was validated in against the exact engine) and {div} "
            f"diverged" + (f", {inacc} inaccurate (the energy balance off)" if inacc else "")
            + (f" ({where})" if where else "")
            + ". A stiffened claim is scored only on the swings within the model: one whose swings left it says which "
            "and leaves them out, or is not evaluated, with the reason; a figure that is the planner's search bound "
            "(Tmax at its largest) is not taken as a finding. The linear model, the paper's own, is scored on every "
            f"swing, as in the paper ({lin_beyond} of its {_total(linear)} beyond its own validated range). The counts "
            "by piece are in [stiffened/validity.csv](stiffened/validity.csv).")


__all__ = ["validity_counts", "validity_table", "validity_sentence", "STIFFENED", "NOT_EVALUATED", "MissingFigure", "VerdictChange", "stiffened_grid", "figures_read",
           "evaluate_available", "compare", "changes_table", "changes_sentence"]
