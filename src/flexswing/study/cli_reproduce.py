"""The ``reproduce`` subcommand: ``flexswing reproduce [--out DIR] [--quick] [--workers N] [--no-stiffened]``.

:func:`add_reproduce_parser` registers it on an argparse subparsers object and sets the
handler :func:`run_reproduce` (as ``func``, the convention of :mod:`flexswing.cli.main`).
Exit status: 0 done, 2 bad input (``--workers 0``, an ``--out`` that is a file), 1 when a
file cannot be written, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Sequence

DEFAULT_OUT = "flexswing-output/reproduction"


def add_reproduce_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``reproduce`` subcommand to ``subparsers``; returns its parser."""
    p = subparsers.add_parser(
        "reproduce", help="regenerate the paper's analyses: figures, CSV data, report (claims table)",
        description="Regenerate from the model the counterpart of each analysis of Suzuki & Inooka (Figs. 4-12): "
                    "PNG and SVG figures, CSV data with units in the header, report.md, a self-contained "
                    "report.html and summary.json with a claims table whose verdicts are computed from the data. "
                    "Sweeps run in parallel; finished pieces are cached in DIR/cache and reused when the inputs "
                    "are unchanged, so an interrupted run resumes. The figures and claims run the paper's linear "
                    "shaft model; the report's section 'Under the stiffened shaft model' scores the same claims on "
                    "the stiffened model and shows which verdicts change.", allow_abbrev=False)
    p.add_argument("--out", metavar="DIR", default=DEFAULT_OUT,
                   help=f"output folder (default {DEFAULT_OUT}); created if missing")
    p.add_argument("--quick", action="store_true",
                   help="coarse grids (10 ms Tu steps, 20 N m calibration steps, speeds 33, 37, 42 m/s) for CI")
    p.add_argument("--workers", metavar="N", default=None,
                   help=f"worker processes (default: the number of cores, {os.cpu_count()}); 1 runs in-process")
    p.add_argument("--no-stiffened", dest="stiffened", action="store_false",
                   help="skip the section that scores the claims on the stiffened shaft model (saves its pieces)")
    p.set_defaults(func=run_reproduce, handler=run_reproduce)
    return p


def _prog(args: argparse.Namespace) -> str:
    prog = getattr(args, "prog", None)
    return prog if isinstance(prog, str) and prog else "flexswing reproduce"


def _workers(text) -> int | None:
    if text is None:
        return None
    if isinstance(text, int) and not isinstance(text, bool):
        value = text
    else:
        try:
            value = int(str(text).strip())
        except ValueError:
            raise ValueError(f"--workers {text!r}: must be a whole number >= 1") from None
    if value < 1:
        raise ValueError(f"--workers {value}: must be a whole number >= 1")
    return value


def run_reproduce(args: argparse.Namespace) -> int:
    """Handler of ``flexswing reproduce``; returns the exit status."""
    from .runner import ReproduceError, check_inputs, run_reproduction

    prog = _prog(args)
    try:
        workers = _workers(getattr(args, "workers", None))
        out, workers = check_inputs(args.out, workers)
    except (ValueError, ReproduceError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    try:
        run = run_reproduction(out, quick=bool(getattr(args, "quick", False)), workers=workers,
                               log=lambda s: print(s, file=sys.stderr),
                               stiffened=bool(getattr(args, "stiffened", True)))
    except ReproduceError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; finished pieces are kept, rerun to complete", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"{prog}: error: cannot write output: {exc}", file=sys.stderr)
        return 1
    width = max(len(c.id) for c in run.claims)
    for c in run.claims:
        print(f"{c.id:<{width}}  {c.verdict}")
    if run.stiffened:
        from .stiffened import changes_sentence
        print(changes_sentence(run.stiffened))
    print(f"report: {out / 'report.md'} and {out / 'report.html'}; {run.wall_s:.1f} s")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry point (``python -m flexswing.study.cli_reproduce``), for use before the wiring."""
    parser = argparse.ArgumentParser(prog="flexswing")
    sub = parser.add_subparsers(dest="command", required=True)
    add_reproduce_parser(sub)
    args = parser.parse_args(["reproduce", *(argv if argv is not None else sys.argv[1:])])
    return int(args.func(args))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
