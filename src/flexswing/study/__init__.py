"""The reproduction of the paper's analyses (``flexswing reproduce``).

``paper``     the paper's numbers the reproduction starts from or compares with.
``grid``      :class:`Grid`: every grid and setting (part of each cache key).
``base``      the containers (pieces, figure data, figures) and the helpers on tables.
``clubs``     the clubs as JSON-able specs.
``pieces``    the computations several figures share (release study, calibrations, Tu sweeps).
``figures``   one module per figure: its pieces, tables, caption, drawing and notes.
``claims``    one function per claim of the paper, with its prose and criterion.
``stiffened`` the same claims on the stiffened shaft model: which verdicts change, with numbers.
``runner``    orchestration: parallel pieces, a cache keyed by the inputs, atomic files.
``report``    report.md, report.html (figures embedded) and summary.json's headline.
``cli_reproduce``  the ``reproduce`` subcommand.

Example
-------
>>> from flexswing.study import run_reproduction          # doctest: +SKIP
>>> run = run_reproduction("out", quick=True, workers=2)   # doctest: +SKIP
>>> [c.verdict for c in run.claims]                        # doctest: +SKIP
"""

from __future__ import annotations

import importlib as _importlib

# name -> the module that defines it, imported on first use: ``flexswing reproduce --help``
# (which imports cli_reproduce, so this package) parses without the simulator.
_LAZY = {"FigureData": "base", "Piece": "base", "CLAIM_IDS": "claims", "Claim": "claims", "Grid": "grid"}


def __getattr__(name):
    if name in _LAZY:
        value = getattr(_importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["CLAIM_IDS", "Claim", "FigureData", "Grid", "Piece", "run_reproduction"]


def run_reproduction(*args, **kwargs):
    """Run the reproduction; see :func:`flexswing.study.runner.run_reproduction`."""
    from .runner import run_reproduction as _run
    return _run(*args, **kwargs)
