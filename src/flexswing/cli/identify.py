"""The ``flexswing identify`` subcommand: a club's EI, head mass and torque gain from a measured swing.

A thin layer over :func:`flexswing.lab.swingfiles.read_measured_csv`, :func:`flexswing.lab.identify.identify`
and :func:`flexswing.plot.plot_identification`; the club flags (the starting guess) are
:func:`flexswing.cli.main.add_club_arguments`'. SI in the JSON; the table shows mrad and mm.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from typing import Any

from flexswing.cli.common import (FLAG_FOR_FIELD, CliError, check_output_path, add_club_arguments,
                                add_model_arguments, club_choice_from_args, describes_more, input_file_error,
                                options_from_args,
                                robot_from_args)
from flexswing.common.numerics import finite_or_none

FLAG_FOR_FIELD.update({"fit": ("--fit", "fit"), "measured": ("--measured", "measured"),
                       "example_file": ("--example-file", "example_file")})

# summary key -> (label, display factor, display unit)
_SHOWN = {"ei_nm2": ("EI", 1.0, "N m^2"), "head_mass_kg": ("head mass", 1e3, "g"),
          "ic_kgm2": ("Ic", 1.0, "kg m^2"), "torque_gain": ("torque gain", 1.0, "")}
_SIGNAL_TEXT = {"theta1_rad": ("theta1", 1e3, "mrad"), "theta2_rad": ("theta2", 1e3, "mrad"),
                "tip_deflection_m": ("tip deflection", 1e3, "mm")}


def add_identify_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing.lab.identify import DEFAULT_FIT, PARAMETERS

    p = subparsers.add_parser(
        "identify", help="identify a club (EI, head mass, torque gain) from a measured swing",
        description="Fit the club's EI, head mass (or Ic) and the motor's torque gain so that the model swings as "
                    "the measured swing did: the logged torque times the gain, the logged release time, the angles "
                    "(and the tip deflection, when the file has it) compared sample by sample. The club flags give "
                    "the starting guess; parameters not fitted stay at it. No measured swing yet? --example-file PATH "
                    "writes one from the virtual robot, with stated hidden errors, to try it on. Exit status 1 "
                    "when the swing determines none of the fitted parameters. See docs/identification.md.",
        allow_abbrev=False)
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--measured", metavar="CSV",
                        help="the measured swing: a CSV with t [s], theta1 [rad], theta2 [rad], torque [N m] and "
                             "optionally tip_deflection [m] (units in the header; '# release_time [s] = ...' as a "
                             "comment; other columns, such as simulate --csv's, are ignored with a note)")
    source.add_argument("--example-file", metavar="PATH",
                        help="write a sample measured swing to PATH and stop: the virtual robot swinging the club "
                             "flags' club with hidden errors (EI +8 %%, head mass +5 %%, torque gain 1.06; the file's "
                             "comments say so) for 'identify --measured PATH' with the same club flags to find")
    p.add_argument("--fit", default=",".join(DEFAULT_FIT), metavar="NAMES",
                   help="the parameters to fit, comma-separated, from " + ", ".join(PARAMETERS)
                        + f" (default {','.join(DEFAULT_FIT)}; head_mass or ic, not both)")
    add_club_arguments(p)
    add_model_arguments(p.add_argument_group("shaft model and integration"), rigid=False)
    out = p.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="print one JSON object (the identification's summary)")
    out.add_argument("--plot", metavar="PATH", help="plot the measured against the fitted histories to PATH (PNG)")
    p.set_defaults(func=cmd_identify)
    return p


def parse_fit(text: str) -> tuple[str, ...]:
    """'ei, head_mass' -> ('ei', 'head_mass'); CliError naming the valid names."""
    from flexswing.lab.identify import PARAMETERS

    names = tuple(n.strip().lower().replace("-", "_") for n in str(text).split(",") if n.strip())
    bad = [n for n in names if n not in PARAMETERS]
    if not names or bad:
        what = f"unknown parameter {bad[0]!r}" if bad else "no parameter"
        raise CliError(f"--fit {text}: {what}; give names from " + ", ".join(PARAMETERS) + " (comma-separated)")
    if len(set(names)) != len(names):
        raise CliError(f"--fit {text}: a parameter is named twice")
    if "head_mass" in names and "ic" in names:
        raise CliError(f"--fit {text}: head_mass or ic, not both (Ic is fitted through the head mass)")
    return names


def _value_text(key: str, value, sigma) -> str:
    label, f, unit = _SHOWN[key]
    if value is None:
        return "not determined"
    digits = 5 if key != "ic_kgm2" else 4
    text = f"{value * f:.{digits}g}"
    if sigma is not None:
        text += f" +/- {sigma * f:.2g}"
    return text + (f" {unit}" if unit else "")


def format_identification(rep: dict[str, Any], guess: dict[str, float]) -> str:
    """A short readable table: each parameter (guess, estimate +/- sigma, status), residuals, message."""
    rows = [("parameter", "guess", "estimate", "relative", "status")]
    for key, (label, f, unit) in _SHOWN.items():
        if key == "ic_kgm2" and rep["status"][key] == "fixed" and rep["status"]["head_mass_kg"] == "fixed":
            continue
        rel = rep["relative_uncertainty"][key]
        g = guess[key]
        rows.append((label, f"{g * f:.5g}" + (f" {unit}" if unit else ""),
                     _value_text(key, rep[key], rep["uncertainty"][key]) if rep["status"][key] != "fixed"
                     else "(not fitted)",
                     "" if rel is None else f"{100 * rel:.2g} %", rep["status"][key]))
    widths = [max(len(r[k]) for r in rows) for k in range(5)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    fitted = rep["fitted"]
    if len(fitted) > 1:
        pairs = [f"{_SHOWN[a][0]}/{_SHOWN[b][0]} {rep['correlation'][a][b]:+.2f}"
                 for i, a in enumerate(fitted) for b in fitted[i + 1:] if rep["correlation"][a][b] is not None]
        lines.append("correlation   " + ", ".join(pairs))
    for s, rms in rep["residual_rms"].items():
        label, f, unit = _SIGNAL_TEXT[s]
        lines.append(f"residual      {label}: RMS {rms * f:.3g} {unit} (noise {rep['noise'][s] * f:.3g}, "
                     f"model error {rep['model_error_rms'][s] * f:.3g})")
    lines.append(f"record        {rep['samples']} samples at {rep['sample_hz']:.0f} Hz; release "
                 + ("at the logged time" if rep["release_time_s"] is not None else "by the zero-crossing rule")
                 + f"; {rep['swings']} swings simulated")
    lines.append(f"message       {rep['message']}")
    return "\n".join(lines)


def cmd_identify(args: argparse.Namespace) -> int:
    from flexswing.lab.identify import Status, identify
    from flexswing.lab.swingfiles import read_measured_csv

    check_output_path("--plot", args.plot)
    check_output_path("--example-file", args.example_file)
    names = parse_fit(args.fit)
    robot = robot_from_args(args)
    choice = club_choice_from_args(args, robot)
    if args.example_file is not None:
        for flag, given in (("--plot", args.plot is not None), ("--json", args.json)):
            if given:
                raise CliError(f"{flag}: --example-file writes a sample swing and identifies nothing; give {flag} "
                               "with --measured")
        return _write_example(args, choice, robot)
    options = options_from_args(args)
    if options.shaft_model.value == "exact":
        raise CliError("--shaft-model exact: identification runs on the modal models ('stiffened' or 'linear'); "
                       "it samples their dense output")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            measured = read_measured_csv(args.measured,
                                         start_posture_rad=(options.start_theta1_rad, options.start_theta2_rad))
        except (OSError, ValueError) as exc:
            raise input_file_error("--measured", args.measured, exc) from None
    notes = [str(w.message) for w in caught] + list(choice.warnings)
    ident = identify(measured, choice.club, names, robot=robot, options=options)
    rep = finite_or_none(ident.summary())
    written = []
    if args.plot is not None:
        from flexswing.plot import plot_identification

        try:
            plot_identification(ident, args.plot)
        except OSError as exc:
            print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
            return 1
        written.append(f"figure written to {args.plot}")
    if args.json:
        rep["warnings"] = notes
        print(json.dumps(rep, indent=2, allow_nan=False))
    else:
        club = choice.club
        guess = {"ei_nm2": club.shaft_ei_nm2, "head_mass_kg": club.head_mass_kg,
                 "ic_kgm2": club.moment_of_inertia_kgm2, "torque_gain": 1.0}
        print(format_identification(rep, guess))
        for line in notes:
            print(f"warning: {line}")
        for line in written:
            print(line)
    fitted = [name for name in names if ident.status[name] == Status.OK]
    if not fitted:   # a success only where the swing determines something
        print(f"{args.prog}: error: {args.measured}: the swing determines none of " + ", ".join(names)
              + " (see the message)", file=sys.stderr)
        return 1
    return 0


def _write_example(args: argparse.Namespace, choice, robot) -> int:
    """--example-file PATH: the virtual robot's sample swing of the guess, its hidden errors as comments."""
    import shlex

    from flexswing.core.specs import Club
    from flexswing.lab.swingfiles import write_measured_csv
    from flexswing.lab.virtual_robot import example_swing

    measured, notes = example_swing(choice.club, robot)
    try:
        write_measured_csv(args.example_file, measured, notes=notes)
    except OSError as exc:
        print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
        return 1
    print(f"sample measured swing written to {args.example_file}")
    for line in notes[1:]:
        print(line)
    same = " [the same club flags]" if describes_more(choice) or choice.club != Club() else ""
    print(f"identify it: {args.prog} --measured {shlex.quote(args.example_file)}{same}")
    return 0


__all__ = ["add_identify_parser", "cmd_identify", "parse_fit", "format_identification"]
