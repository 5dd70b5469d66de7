"""The ``flexswing club`` and ``flexswing compare`` subcommands: a club's fitting quantities, and clubs side by side.

Thin layers over :mod:`flexswing.clubs.fitting` (the quantities), :func:`flexswing.plan` and
:mod:`flexswing.plot`; the club flags are :func:`flexswing.cli.main.add_club_arguments`'.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
from pathlib import Path
from typing import Any

from flexswing.core.torque import DEFAULT_TE_S
from flexswing.cli.common import (CliError, check_output_path, number_or_text, add_club_arguments, add_model_arguments,
                                add_robot_arguments, add_swinger_arguments, club_choice_from_args, options_from_args,
                                plan_bounds_from_args, plan_te_from_args, robot_from_args, swinger_line)
from flexswing.common.files import printable
from flexswing.common.numerics import finite_or_none


# --- flexswing club ----------------------------------------------------------------------
def add_club_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "club", help="a club's fitting-shop quantities: cpm, swingweight, MOI, frequencies in the robot",
        description="Print a club's derived quantities: frequency in a frequency analyzer's clamp (cpm), "
                    "swingweight, MOI about the butt, balance point, total mass, the shaft's EI, and the first "
                    "natural frequencies in the robot. The club comes from a preset (--club), a TOML file "
                    "(--club-file), fitting units (--length-in, --head-g, --cpm, --swingweight, ...) or SI flags; "
                    "what each entry fixes is printed. See docs/clubs.md.", allow_abbrev=False)
    add_club_arguments(p)
    p.add_argument("--modes", type=number_or_text, metavar="N", default=3,
                   help="natural frequencies in the robot to list, 1 to 6 (default 3)")
    out = p.add_argument_group("output")
    out.add_argument("--list", action="store_true", help="list the presets and exit")
    out.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    out.add_argument("--plot", metavar="PATH", help="plot the EI and mass profiles and the mode shapes to PATH (PNG)")
    out.add_argument("--save", metavar="PATH", help="write the club as a TOML club file that loads as the same club in the robot (in "
                          "fitting units, or in SI for a club given in SI)")
    p.set_defaults(func=cmd_club)
    return p


def _report(choice, robot, n_modes: int) -> dict[str, Any]:
    from flexswing.clubs.fitting import club_report

    rep = club_report(choice.build, robot, n_modes, frequency=choice.reading)
    rep["name"] = choice.name
    rep["source"] = choice.source
    rep["fitting_units"] = choice.fitting_units
    rep["fixed_by"] = dict(choice.fitted.fixed_by) if choice.fitted else {"club": "SI entries (the paper's convention)"}
    rep["residuals"] = dict(choice.fitted.residuals) if choice.fitted else {}
    rep["over_determined"] = list(choice.fitted.over_determined) if choice.fitted else []
    rep["warnings"] = list(choice.warnings)
    return rep


RESIDUAL_TEXT = {"head_mass_kg": ("head", 1e3, "g"), "swingweight_moment_kgm": ("swingweight", 1 / 2.54e-5, "g in"),
                 "moi_butt_kgm2": ("MOI", 1e4, "kg cm^2"), "frequency": ("frequency", 1.0, "cpm"),
                 "shaft_ei_nm2": ("EI", 1.0, "N m^2")}


def format_report(rep: dict[str, Any]) -> str:
    freqs = rep["natural_frequencies_hz"]
    shaft = (f"{rep['shaft_ei_nm2']:.4g} N m^2, uniform" if rep["shaft_uniform"] else
             f"{rep['shaft_ei_butt_nm2']:.4g} N m^2 at the butt to {rep['shaft_ei_tip_nm2']:.4g} N m^2 at the tip; "
             f"uniform equivalent {rep['shaft_ei_nm2']:.4g} N m^2 (same tip stiffness)")
    how = ("head on" if rep["frequency_tip_weight_g"] is None
           else f"raw shaft, {rep['frequency_tip_weight_g']:g} g tip weight; head on: {rep['frequency_head_on_cpm']:.1f} cpm")
    held = ("flexible from the butt (the paper's convention: the shaft starts at the clamp)"
            if rep["robot_clamp_in"] == 0.0 else f"held rigidly to {rep['robot_clamp_in']:.2f} in from the butt "
                                                  "(the robot's grip part), flexible beyond")
    rows = []
    if rep["name"]:
        rows.append(("club", rep["name"]))
    if rep["source"]:
        rows.append(("source", rep["source"]))
    rows += [
        ("length", f"{rep['length_in']:.2f} in to the head's centre (shaft {rep['shaft_length_in']:.2f} in)"),
        ("masses", f"head {rep['head_g']:.1f} g, shaft {rep['shaft_g']:.1f} g, grip {rep['grip_g']:.1f} g; total "
                   f"{rep['total_mass_g']:.1f} g"),
        ("shaft EI", shaft),
        ("frequency", f"{rep['frequency_cpm']:.1f} cpm ({rep['frequency_clamp_in']:g} in clamp, {how})"),
        ("swingweight", f"{rep['swingweight']} ({rep['swingweight_gin']:.0f} g in about the 14 in fulcrum)"),
        ("MOI", f"{rep['moi_butt_kgcm2']:.0f} kg cm^2 about the butt"),
        ("balance point", f"{rep['balance_point_in']:.2f} in from the butt"),
        ("in the robot", held),
        ("natural freqs", ", ".join(f"{f:.4g}" for f in freqs) + " Hz = "
                          + ", ".join(f"{60 * f:.5g}" for f in freqs) + " cpm (clamped in the robot, with the head)"),
        ("club Ic", f"{rep['club_ic_kgm2']:.4f} kg m^2 (the paper's Ic: flexible shaft and head about the clamp)"),
    ]
    for what, how_fixed in rep["fixed_by"].items():
        rows.append(("fixed by", f"{what}: {how_fixed}"))
    shown = [name for name in rep["residuals"] if rep["over_determined"]
             and (name in ("frequency", "shaft_ei_nm2")) == ("EI" in rep["over_determined"])
             or (name not in ("frequency", "shaft_ei_nm2") and "head mass" in rep["over_determined"])]
    for name in shown:
        value = rep["residuals"][name]
        label, scale, unit = RESIDUAL_TEXT.get(name, (name, 1.0, ""))
        rows.append(("residual", f"{label}: {value * scale:+.3g} {unit} (club minus entered)"))
    for w in rep["warnings"]:
        rows.append(("warning", w))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {printable(v)}" for k, v in rows)   # a name's escapes escaped


def cmd_club(args: argparse.Namespace) -> int:
    if args.list:
        from flexswing.clubs import files as clubfiles

        for name in clubfiles.preset_names():
            entries = clubfiles.read_preset(name)
            print(f"{name:<18s} {printable(entries.get('description', ''))}")
        return 0
    check_output_path("--plot", args.plot)
    check_output_path("--save", args.save)
    n = args.modes
    if isinstance(n, str) or not float(n).is_integer() or not 1 <= n <= 6:
        raise CliError(f"--modes {n}: give an integer from 1 to 6")
    robot = robot_from_args(args)
    choice = club_choice_from_args(args, robot)
    rep = _report(choice, robot, int(n))
    written = []
    try:
        if args.plot is not None:
            from flexswing.plot import plot_club
            plot_club(choice.build, args.plot, robot=robot, n_modes=min(int(n), 3),
                      labels=[choice.name or "club"])
            written.append(f"figure written to {args.plot}")
        if args.save is not None:
            from flexswing.clubs import files as clubfiles
            from flexswing.clubs.entries import saved_entries
            clubfiles.write_club_file(saved_entries(choice), args.save)
            written.append(f"club file written to {args.save}")
    except OSError as exc:
        print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(finite_or_none(rep), indent=2))
    else:
        print(format_report(rep))
        for line in written:
            print(line)
    return 0


# --- flexswing compare ---------------------------------------------------------------------
def add_compare_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "compare", help="plan several clubs for the same head speed and compare them side by side",
        description="Plan every club for the same commanded head speed (the exact planner) and compare: Tmax, Tu, "
                    "release time, the shaft's lead (+) or lag (-) deflection at impact, Hv and theta_im, then each "
                    "club's delivery at impact (lead deflection, the loft the shaft adds, the kick, the largest "
                    "lag before the release and when, release to impact; docs/clubs.md). With --out, "
                    "write DIR/compare.png (Hv, tip deflection and torque against time) and DIR/compare.csv.",
        allow_abbrev=False)
    p.add_argument("--club", action="append", default=[], metavar="NAME",
                   help="a preset club (repeat for each club)")
    p.add_argument("--club-file", action="append", default=[], metavar="PATH",
                   help="a TOML club file (repeat for each club)")
    p.add_argument("--head-speed", required=True, type=number_or_text, metavar="MPS", help="commanded head speed [m/s]")
    p.add_argument("--te", type=number_or_text, metavar="S",
                   help=f"torque plateau Te [s] (default {DEFAULT_TE_S:g}, or the --swinger's)")
    add_model_arguments(p.add_argument_group("shaft model and integration"), rigid=False)
    add_swinger_arguments(p)
    add_robot_arguments(p)
    out = p.add_argument_group("output")
    out.add_argument("--out", metavar="DIR", help="write compare.png and compare.csv into DIR (created if needed)")
    out.add_argument("--json", action="store_true", help="print the table as JSON")
    out.add_argument("--no-progress", action="store_true",
                     help="no progress on stderr (a bar on a terminal, else a line per club built and planned)")
    p.set_defaults(func=cmd_compare)
    return p


COMPARE_COLUMNS = ("club", "status", "tmax [N m]", "tu [ms]", "te [ms]", "release [ms]", "impact [ms]",
                   "deflection at impact [mm]", "lead or lag", "hv [m/s]", "e_hv [%]", "theta_im [rad]",
                   "frequency [cpm]", "swingweight", "moi [kg cm^2]", "max tip deflection [mm]", "warnings")
# ... and after them the swing's delivery at impact, under the keys of simulate --json
# (flexswing.simulator.result.DELIVERY_KEYS, imported where compare runs)


def _club_args(kind: str, value: str) -> argparse.Namespace:
    """A namespace with only --club or --club-file set, for club_choice_from_args."""
    from flexswing.cli.common import ENTRY_FLAGS
    ns = argparse.Namespace(**{k: None for k in ENTRY_FLAGS}, shaft_profile=None, club=None, club_file=None)
    setattr(ns, kind, value)
    return ns


def cmd_compare(args: argparse.Namespace) -> int:
    clubs = [("club", c) for c in args.club] + [("club_file", c) for c in args.club_file]
    if len(clubs) < 1:
        raise CliError("give the clubs to compare: --club NAME (a preset) or --club-file PATH, once per club")
    if isinstance(args.head_speed, str):
        raise CliError(f"--head-speed {args.head_speed!r} is not a number: give one speed in m/s")
    from flexswing.planning.planner import check_head_speed
    check_head_speed(args.head_speed)   # before the progress line: a bad speed is the one line said
    out_dir = Path(args.out) if args.out is not None else None
    if out_dir is not None:   # created now, and nothing in it to be written through a link or into a FIFO
        from flexswing.common.files import NotARegularFileError, inside, output_folder

        output_folder(out_dir, lambda _, why: CliError(f"--out {args.out}: {why}"))
        try:
            for name in ("compare.csv", "compare.png"):
                inside(out_dir, name)
        except NotARegularFileError as exc:
            raise CliError(f"--out {args.out}: {exc}") from None
        from flexswing.common.files import FolderInUseError, folder_lock

        try:   # one writer a folder, as for a sweep: compare.csv and compare.png are one run's
            with folder_lock(out_dir, "compare"):
                return _compare(args, clubs, out_dir)
        except FolderInUseError as exc:
            raise CliError(f"--out {args.out}: {exc}") from None
    return _compare(args, clubs, out_dir)


def _compare(args: argparse.Namespace, clubs, out_dir: Path | None) -> int:
    """compare's clubs planned and its output written (``out_dir`` checked and locked by the caller)."""
    from flexswing.common.progress import Progress

    robot = robot_from_args(args)
    options = options_from_args(args)
    te = plan_te_from_args(args)
    bounds = plan_bounds_from_args(args)   # with --swinger: Tmax up to its peak torque, as plan's
    choices = [club_choice_from_args(_club_args(kind, value), robot) for kind, value in clubs]   # errors first
    labels = [c.name or Path(v).stem for c, (_, v) in zip(choices, clubs)]
    rows, plans, failures = [], [], []
    # Each club's plan is a calibration and a solve, seconds each: a step a club, the total known up front.
    with Progress("none" if args.no_progress else True, len(choices), desc="compare", unit="club",
                  intro=f"{args.prog}: planning {len(choices)} club{'s' if len(choices) != 1 else ''} for "
                        f"{float(args.head_speed):g} m/s") as progress:
        for label, choice in zip(labels, choices):
            _compare_one(args, label, choice, robot, te, bounds, options, rows, plans, failures)
            progress.step(lambda k, total: f"{args.prog}: planned {printable(label)} ({k} of {total})")
    return _compare_output(args, out_dir, te, options, labels, rows, plans, failures, robot)


def _compare_one(args, label, choice, robot, te, bounds, options, rows, plans, failures) -> None:
    """Plan one club of ``compare`` and append its row (or its failure)."""
    from flexswing.clubs.fitting import club_report
    from flexswing.planning.planner import PlanningError, plan
    from flexswing.simulator.swing import simulate

    rep = club_report(choice.build, robot, 1, frequency=choice.reading)
    try:
        pl = plan(choice.club, float(args.head_speed), robot, te_s=te, bounds=bounds, options=options)
    except PlanningError as exc:
        failures.append(f"{label}: {exc}")
        rows.append({"club": label, "status": "error"})
        plans.append(None)
        return
    swing = pl.swing
    if swing.stored_histories is None and swing.history_source is None:
        swing = simulate(club=choice.club, torque=pl.torque, robot=robot, release=swing.release,
                         options=swing.options)
    delivery = swing.delivery.summary()
    defl = delivery["lead_deflection_mm"]
    defl = math.nan if defl is None else defl
    plans.append((pl, swing))
    rows.append({
        "club": label, "status": pl.status, "tmax [N m]": pl.tmax_nm, "tu [ms]": pl.tu_s * 1e3,
        "te [ms]": pl.te_s * 1e3, "release [ms]": swing.release_time_s * 1e3,
        "impact [ms]": swing.impact_time_s * 1e3, "deflection at impact [mm]": defl,
        "lead or lag": "lead" if defl > 0 else "lag", "hv [m/s]": pl.head_speed_mps,
        "e_hv [%]": pl.e_hv_percent, "theta_im [rad]": pl.theta_im_rad,
        "frequency [cpm]": rep["frequency_cpm"], "swingweight": rep["swingweight"],
        "moi [kg cm^2]": rep["moi_butt_kgcm2"], "max tip deflection [mm]": swing.max_tip_deflection_m * 1e3,
        "warnings": " | ".join(swing.warnings), **delivery})


def _print_delivery(rows, width: int) -> None:
    """compare's second table: each planned club's delivery at impact (the row's DELIVERY_KEYS, shown as
    DELIVERY_SHOWN says)."""
    from flexswing.simulator.result import DELIVERY_SHOWN, delivery_cell

    done = [r for r in rows if r["status"] != "error"]
    if not done:
        return
    fmt = f"{{:<{width}s}}" + "".join(f" {{:>{max(6, len(short))}s}}" for _, short, _, _, _ in DELIVERY_SHOWN.values())
    print(fmt.format("delivery", *(short for _, short, _, _, _ in DELIVERY_SHOWN.values())))
    print(fmt.format("", *(f"[{unit}]" for _, _, unit, _, _ in DELIVERY_SHOWN.values())))
    for r in done:
        print(fmt.format(printable(r["club"]), *(delivery_cell(key, r[key]) for key in DELIVERY_SHOWN)))


def _compare_output(args, out_dir, te, options, labels, rows, plans, failures, robot) -> int:
    """Write compare's files and print its table (or JSON); the exit status."""
    written = []
    if out_dir is not None:
        try:
            from flexswing.common.files import write_inside

            text = io.StringIO(newline="")
            from flexswing.simulator.result import DELIVERY_KEYS

            w = csv.DictWriter(text, fieldnames=(*COMPARE_COLUMNS, *DELIVERY_KEYS))
            w.writeheader()
            for row in rows:
                w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
            write_inside(out_dir, "compare.csv", text.getvalue())
            written.append(f"table written to {out_dir / 'compare.csv'}")
            done = [(p[0], lab) for p, lab in zip(plans, labels) if p is not None]
            if done:
                from flexswing.plot import plot_compare
                plot_compare([p for p, _ in done], [lab for _, lab in done], "compare.png", folder=out_dir)
                written.append(f"figure written to {out_dir / 'compare.png'}")
        except OSError as exc:
            print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
            return 1
    if args.json:
        print(json.dumps(finite_or_none(rows), indent=2))
    else:
        print(f"clubs planned for Hv = {float(args.head_speed):g} m/s, Te {te * 1e3:g} ms; "
              f"{options.shaft_model.value} shaft model, {options.n_modes} modes; deflection + = lead")
        line = swinger_line(args, robot, planned="trapezoid")
        if line is not None:
            print(line)
        head = ("club", "Tmax", "Tu", "release", "impact", "defl", "Hv", "theta_im", "cpm", "SW", "MOI")
        units = ("", "[N m]", "[ms]", "[ms]", "[ms]", "[mm]", "[m/s]", "[rad]", "", "", "[kg cm2]")
        width = max(12, max(len(printable(r["club"])) for r in rows))
        fmt = f"{{:<{width}s}} {{:>8s}} {{:>7s}} {{:>8s}} {{:>7s}} {{:>7s}} {{:>7s}} {{:>8s}} {{:>6s}} {{:>5s}} {{:>8s}}"
        print(fmt.format(*head))
        print(fmt.format(*units))
        for r in rows:
            if r["status"] == "error":
                print(f"{printable(r['club']):<{width}s} error")
                continue
            print(fmt.format(printable(r["club"]), f"{r['tmax [N m]']:.2f}", f"{r['tu [ms]']:.2f}", f"{r['release [ms]']:.2f}",
                             f"{r['impact [ms]']:.2f}", f"{r['deflection at impact [mm]']:+.1f}",
                             f"{r['hv [m/s]']:.3f}", f"{r['theta_im [rad]']:.4f}", f"{r['frequency [cpm]']:.0f}",
                             r["swingweight"], f"{r['moi [kg cm^2]']:.0f}"))
        _print_delivery(rows, width)
        for label, p in zip(labels, plans):
            for w in (p[1].warnings if p is not None else ()):
                print(printable(f"warning ({label}): {w}"))
        for line in failures:
            print(printable(f"cannot plan {line}"))
        for line in written:
            print(line)
    return 1 if failures else 0


__all__ = ["add_club_parser", "add_compare_parser", "cmd_club", "cmd_compare", "format_report"]
