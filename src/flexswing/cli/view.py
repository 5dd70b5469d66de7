"""``flexswing view``: a swing viewer in the browser, one self-contained HTML file (no network).

The clubs and the swing are the flags of :mod:`flexswing.cli.swings` (simulate's, ``--club``
repeatable, or ``--head-speed`` for a plan); the page is :func:`flexswing.study.viewer.viewer_html`'s.
A swing that never reaches its impact is shown up to where it ended, its status said on the page.
"""

from __future__ import annotations

import argparse
import sys

from flexswing.cli.common import CliError, check_output_path
from flexswing.cli.swings import add_swing_arguments, refuse_the_exact_engine, swings_from_args

VIEWER_SUFFIX = ".html"


def add_view_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "view", help="write a swing viewer: one HTML page with the swing drawn, a time slider and the curves",
        description="Swing one or more clubs (simulate's flags; --club and --club-file repeatable, or --head-speed "
                    "to plan each club) and write one self-contained HTML page: the stick figure and the bent "
                    "shaft on a canvas with a time slider and play/pause, the tip deflection and head speed against "
                    "time with a cursor, and each club's delivery at impact. The page fetches nothing; open it in "
                    "any browser.", allow_abbrev=False)
    add_swing_arguments(p)
    p.add_argument("--out", required=True, metavar="PATH", help="the page to write (must end in .html)")
    p.set_defaults(func=cmd_view)
    return p


def check_viewer_path(path: str) -> None:
    """--out: a writable place whose name ends in .html (CliError otherwise), checked before any swing."""
    check_output_path("--out", path)
    if not path.lower().endswith(VIEWER_SUFFIX):
        raise CliError(f"--out {path}: must end in {VIEWER_SUFFIX} (the viewer is an HTML page)")


def cmd_view(args: argparse.Namespace) -> int:
    from flexswing.common.files import atomic_write, printable
    from flexswing.simulator.describe import describe_inputs
    from flexswing.study.viewer import ViewedSwing, viewer_html

    check_viewer_path(args.out)
    refuse_the_exact_engine(args, "view")
    shown = swings_from_args(args)
    viewed = []
    for s in shown:
        inputs = list(describe_inputs(s.result))
        if s.plan is not None:
            inputs.insert(0, f"planned for Hv {s.plan.commanded_speed_mps:g} m/s (the exact planner)")
        viewed.append(ViewedSwing(s.label, s.result, inputs))
    page = viewer_html(viewed)
    try:
        atomic_write(args.out, page)
    except OSError as exc:
        print(f"{args.prog}: error: cannot write {printable(args.out)}: {printable(exc)}", file=sys.stderr)
        return 1
    print(f"viewer written to {args.out} ({len(page.encode('utf-8')) / 1e3:.0f} kB, {len(viewed)} "
          f"club{'s' if len(viewed) != 1 else ''})")
    for v in viewed:
        if v.status:
            print(f"{printable(v.label)}: {printable(v.status)}")
    return 0
