"""The reproduction of the paper's analyses (``flexswing reproduce``).

``analyses``  pure computation: the sweeps behind each figure, returned as tables, and the
              claims table with verdicts computed from them (no plotting, no files).
``runner``    orchestration: parallel pieces, a cache keyed by the inputs, atomic files.
``report``    report.md, report.html (figures embedded) and summary.json.
``cli_reproduce``  the ``reproduce`` subcommand.

Example
-------
>>> from flexswing.study import run_reproduction          # doctest: +SKIP
>>> run = run_reproduction("out", quick=True, workers=2)   # doctest: +SKIP
>>> [c.verdict for c in run.claims]                        # doctest: +SKIP
"""

from __future__ import annotations

from .analyses import CLAIM_IDS, Claim, FigureData, Grid, Piece

__all__ = ["CLAIM_IDS", "Claim", "FigureData", "Grid", "Piece", "run_reproduction"]


def run_reproduction(*args, **kwargs):
    """Run the reproduction; see :func:`flexswing.study.runner.run_reproduction`."""
    from .runner import run_reproduction as _run
    return _run(*args, **kwargs)
