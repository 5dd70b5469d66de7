"""The ``flexswing`` command line: parse flags, call the public API, print.

A thin layer over :func:`flexswing.simulate`, :func:`flexswing.plan` and the specs; nothing here that Python
cannot do. Flags are in SI units (s, N m, kg, N m^2), as the specs are; the readable
table converts times to ms and angles to degrees, at this edge only.

Each subcommand is a pair: ``add_<name>_parser(subparsers)`` registers its flags and sets
``func`` to ``cmd_<name>(args) -> int``. :data:`SUBCOMMANDS` lists the registration
functions; a new subcommand appends its own. The flag helpers (:func:`add_club_arguments`
with :func:`club_from_args`, and the same for torque and options) are shared by
subcommands, and :data:`FLAG_FOR_FIELD` maps a :class:`~flexswing.SpecError` field back to
the flag that set it, so a bad value is reported as ``--ei = -5.0 is out of range: ...``.

Exit status: 0 when the swing was simulated (whatever its status: the status is in the
output) or every speed planned, 2 for a bad flag or value, 1 when an output file cannot be
written or a speed cannot be planned (out of reach: the message names the reachable range).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Callable, Sequence

# Nothing here imports numpy at the top: ``flexswing --version`` answers before any of it loads, and the
# sub-commands' modules import numba, scipy and the simulator only where a command runs.
PROG = "flexswing"


def add_simulate_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.simulate import add_simulate_parser as add
    return add(subparsers)


def add_plan_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.plan import add_plan_parser as add
    return add(subparsers)


def add_reproduce_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.study.cli_reproduce import add_reproduce_parser as add
    return add(subparsers)


def add_club_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.clubs import add_club_parser as add
    return add(subparsers)


def add_compare_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.clubs import add_compare_parser as add
    return add(subparsers)


def add_identify_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.identify import add_identify_parser as add
    return add(subparsers)


def add_sweep_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.sweep import add_sweep_parser as add
    return add(subparsers)


def add_fit_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.fit import add_fit_parser as add
    return add(subparsers)


def add_animate_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.animate import add_animate_parser as add
    return add(subparsers)


def add_view_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.cli.view import add_view_parser as add
    return add(subparsers)


# Registration functions, in the order the subcommands are listed by --help.
SUBCOMMANDS: list[Callable] = [add_simulate_parser, add_plan_parser, add_club_parser, add_compare_parser,
                               add_identify_parser, add_sweep_parser, add_fit_parser, add_animate_parser, add_view_parser,
                               add_reproduce_parser]


class _VersionAction(argparse.Action):
    """``--version``: the package's version, read (importlib.metadata) only when asked for."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from flexswing.common.version import __version__
        print(f"{PROG} {__version__}")
        if parser is not None:
            parser.exit()


def build_parser() -> argparse.ArgumentParser:
    from flexswing.cli.common import OneLineErrorParser

    parser = OneLineErrorParser(prog=PROG, allow_abbrev=False,
                     description="Simulate a golf swing robot with a flexible shaft (Suzuki & Inooka).")
    parser.add_argument("--version", action=_VersionAction, help="show program's version number and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineErrorParser)
    sub.required = True
    for register in SUBCOMMANDS:
        p = register(sub)
        p.set_defaults(prog=p.prog)
    return parser


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--tu -1e-3`` as ``--tu=-1e-3``: argparse takes '-1e-3' and '-inf' for flags, so the
    range check would never see them."""
    out: list[str] = []
    for tok in argv:
        prev = out[-1] if out else ""
        if (tok.startswith("-") and prev.startswith("--") and "=" not in prev and len(tok) > 1
                and not tok.startswith("--")):
            try:
                float(tok)
            except ValueError:
                pass
            else:
                out[-1] = f"{prev}={tok}"
                continue
        out.append(tok)
    return out


def _notices_in_one_line(show):
    """``warnings.showwarning`` for a command: a :class:`~flexswing.simulator.compiled.CompileNotice`
    (a kernel compiling in this process) as its one line on stderr, every other warning to ``show``."""
    def showwarning(message, category, filename, lineno, file=None, line=None):
        if category.__name__ == "CompileNotice":   # by name: the simulator is not imported to parse
            print(message, file=sys.stderr)
        else:
            show(message, category, filename, lineno, file, line)
    return showwarning


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 output failure, 2 bad usage)."""
    argv = _join_negative_values(sys.argv[1:] if argv is None else list(argv))
    if argv[:1] == ["--version"]:   # what argparse does with it, without building every sub-command's parser
        _VersionAction(["--version"])(None, None, None)
        return 0
    from flexswing.cli.common import CliError, spec_error_text
    from flexswing.common.errors import SpecError
    from flexswing.common.files import printable
    from flexswing.core.modes import ModeSolverError

    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and argparse errors
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    args.argv = list(sys.argv[1:] if argv is None else argv)   # the flags in the order given (fit's grid axes)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _notices_in_one_line(warnings.showwarning)
            return int(args.func(args))
    except SpecError as exc:
        print(f"{args.prog}: error: {printable(spec_error_text(exc, args))}", file=sys.stderr)
        return 2
    except CliError as exc:   # user text in it (a name, a path) escaped: one line, no terminal escapes
        print(f"{args.prog}: error: {printable(exc)}", file=sys.stderr)
        return 2
    except ModeSolverError as exc:   # a shaft table whose modes fail their own checks: no traceback
        print(f"{args.prog}: error: {printable(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{args.prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``| head``): stop quietly, as Unix tools do
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
