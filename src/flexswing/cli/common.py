"""What the sub-commands share: the club, robot, torque and option flags and their specs,
the flag that set each spec field (so a bad value reads ``--ei = -5.0 is out of range: ...``),
the one-line-error parser, output-path checks and the result's summary table.

Flags are in SI units (s, N m, kg, N m^2), as the specs are; the readable table converts
times to ms and angles to degrees, at this edge only.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path
from typing import Any

from flexswing.clubs import fitting
from flexswing.clubs.entries import entries_of
from flexswing.clubs.units import GRAM_KG, INCH_M
from flexswing.common.files import printable
from flexswing.common.numerics import finite_or_none as _finite_or_none
from flexswing.core.specs import (DEFAULT_RELEASE, Club, ReleaseAtZeroCrossing, Robot, ShaftModel,
                                  SimulationOptions, SpecError, release_from_text)
from flexswing.core.impact import BALL_MASS_KG
from flexswing.core.torque import TORQUE_FAMILIES, TorqueProfile, TrapezoidTorque, TwoStepFamily, milliseconds_hint

# The club flags, from the one table of club entries (flexswing.clubs.entries.ENTRIES): the SI
# group (the profile, then the shaft's entries before the head's) and the fitting-unit group.
SI_FLAG_ENTRIES = entries_of("profile") + tuple(sorted(entries_of("si"), key=lambda e: e.part != "shaft"))
FITTING_FLAG_ENTRIES = entries_of("fitting", "reading")
ENTRY_FLAG_ENTRIES = tuple(e for e in SI_FLAG_ENTRIES + FITTING_FLAG_ENTRIES if e.kind != "profile")

# SpecError.field_name -> (flag, argparse dest). Subcommands may add their own entries.
FLAG_FOR_FIELD: dict[str, tuple[str, str]] = {
    "TrapezoidTorque.tmax_nm": ("--tmax", "tmax"),
    "TrapezoidTorque.tu_s": ("--tu", "tu"),
    "TrapezoidTorque.te_s": ("--te", "te"),
    "TorqueProfile.first_nm": ("--t1", "t1"),
    "TorqueProfile.second_nm": ("--t2", "t2"),
    "TorqueProfile.switch_s": ("--switch", "switch"),
    "TorqueProfile.end_s": ("--tu", "tu"),
    "TorqueProfile.ramp_s": ("--ramp", "ramp"),
    "release": ("--release", "release"),
    "ReleaseAtTime.time_s": ("--release", "release"),
    "ReleaseAtZeroCrossing.signal": ("--release", "release"),
    "SimulationOptions.n_modes": ("--modes", "modes"),
    "SimulationOptions.dt_s": ("--dt", "dt"),
    "SimulationOptions.end_time_s": ("--end-time", "end_time"),
    "SimulationOptions.initial_shaft": ("--initial-shaft", "initial_shaft"),
    "SimulationOptions.shaft_model": ("--shaft-model", "shaft_model"),
    "SimulationOptions.damping_ratio": ("--damping-ratio", "damping_ratio"),
    "SimulationOptions.cor": ("--cor", "cor"),
    "method": ("--method", "method"),
    "Robot.arm_length_m": ("--arm-length", "arm_length"),
    "Robot.arm_mass_kg": ("--arm-mass", "arm_mass"),
    "Robot.arm_inertia_kgm2": ("--arm-inertia", "arm_inertia"),
    "Robot.grip_length_m": ("--grip-part-length", "grip_part_length"),
    "Robot.grip_mass_kg": ("--grip-part-mass", "grip_part_mass"),
    "Robot.grip_inertia_kgm2": ("--grip-part-inertia", "grip_part_inertia"),
    **{key: (e.flag, e.key) for e in ENTRY_FLAG_ENTRIES for key in (e.key,) + e.spec_fields},
}


# Flags whose values are words, not numbers: a bad one "is not valid" (not "is not a number").
TEXT_FLAGS = frozenset({"--release", "--initial-shaft", "--method", "--shaft-model"}
                       | {e.flag for e in entries_of("fitting", "reading", "si", "profile") if e.text})


class CliError(Exception):
    """A usage error found after parsing (conflicting flags, an unwritable path): exit status 2."""


_GIVEN = "_flexswing_flags_given"   # the namespace's record of the flags given, removed after the parse


class _StoreOnce(argparse._StoreAction):
    """argparse's store, refusing a flag given twice (argparse would keep the last, silently)."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = namespace.__dict__.setdefault(_GIVEN, {})
        shown = f"{option_string} {values:g}" if isinstance(values, float) else f"{option_string} {values}"
        if self.dest in given:
            parser.error(f"{option_string} is given twice ({given[self.dest]}, then {shown}): give it once")
        given[self.dest] = shown
        super().__call__(parser, namespace, values, option_string)


class OneLineErrorParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr (no usage block), exit status 2; a
    flag that takes one value may be given once (a second ``--length-in`` is an error)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.register("action", None, _StoreOnce)
        self.register("action", "store", _StoreOnce)

    def parse_known_args(self, args=None, namespace=None):  # noqa: D102 (argparse API)
        namespace, extras = super().parse_known_args(args, namespace)
        namespace.__dict__.pop(_GIVEN, None)
        return namespace, extras

    def error(self, message: str):  # noqa: D102 (argparse API)
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def number_or_text(text: str) -> float | str:
    """argparse type: a float, or the text unchanged so that the spec reports it with its range."""
    try:
        return float(text)
    except ValueError:
        return text


def _default(cls, name: str) -> Any:
    """A spec field's default, for help texts (the specs are the one source of defaults)."""
    return getattr(cls, name)


# --- shared flag groups --------------------------------------------------------------------
def _add_entry_flag(group, entry, exclusive: dict[str, Any]) -> None:
    """Add a club entry's flag to ``group`` (within its mutually exclusive group, if it has one)."""
    if entry.one_of:
        if entry.one_of not in exclusive:
            exclusive[entry.one_of] = group.add_mutually_exclusive_group()
        group = exclusive[entry.one_of]
    text = entry.help if entry.default is None else entry.help.format(default=entry.default)
    group.add_argument(entry.flag, type=None if entry.text else number_or_text, metavar=entry.metavar, help=text)


CLUBS_DEST = "clubs_given"   # with several clubs: the namespace's (dest, value) of each --club / --club-file, in order


class _AppendClub(argparse.Action):
    """``--club`` and ``--club-file`` of a command taking several clubs: each appends ``(dest, value)`` to one
    list (:data:`CLUBS_DEST`), so that the clubs keep the order they were given in."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, CLUBS_DEST, [*(getattr(namespace, CLUBS_DEST, None) or []), (self.dest, values)])


def add_club_arguments(parser: argparse.ArgumentParser, *, several: bool = False) -> None:
    """Add the club flags, the same on every command: a preset or club file, fitting units, SI; ``several``:
    ``--club`` and ``--club-file`` may be repeated, each naming one more club (:data:`CLUBS_DEST`).

    Any fitting-unit flag makes a club entered in fitting units (solved by
    :func:`flexswing.clubs.fitting.solve_club`, held by the robot where its grip part ends); SI
    flags alone keep the paper's convention (docs/clubs.md). A flag given with --club or
    --club-file replaces the file's entries for the same quantity.
    """
    g = parser.add_argument_group("club: a preset or file, SI units (defaults: the paper's lightest club, EI "
                                  f"{_default(Club, 'shaft_ei_nm2'):g} N m^2)")
    more = {"action": _AppendClub} if several else {}
    again = " (repeat for each club: several are drawn together)" if several else ""
    g.add_argument("--club", metavar="NAME", help="a preset club (see 'flexswing club --list'), e.g. driver-R" + again,
                   **more)
    g.add_argument("--club-file", metavar="PATH", help="a TOML club file (docs/clubs.md)" + again, **more)
    if several:
        parser.set_defaults(**{CLUBS_DEST: []})
    exclusive: dict[str, Any] = {}
    for entry in SI_FLAG_ENTRIES:
        _add_entry_flag(g, entry, exclusive)
    f = parser.add_argument_group(
        f"club in fitting units (unset ones: a generic {fitting.DEFAULT_LENGTH_M / INCH_M:g} in driver, "
        f"{fitting.DEFAULT_HEAD_KG / GRAM_KG:g} g head, {fitting.DEFAULT_SHAFT_KG / GRAM_KG:g} g shaft, "
        f"{fitting.DEFAULT_GRIP_KG / GRAM_KG:g} g grip, {fitting.DEFAULT_FREQUENCY_CPM:g} cpm)")
    for entry in FITTING_FLAG_ENTRIES:
        _add_entry_flag(f, entry, exclusive)
    add_robot_arguments(parser)


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the robot geometry flags (SI): arm length, mass and inertia, grip part length, mass and inertia."""
    r = parser.add_argument_group("robot (defaults: the paper's robot)")
    r.add_argument("--arm-length", type=number_or_text, metavar="M",
                   help=f"arm length L1 [m] (default {_default(Robot, 'arm_length_m'):g})")
    r.add_argument("--arm-mass", type=number_or_text, metavar="KG",
                   help=f"arm mass M1 [kg] (default {_default(Robot, 'arm_mass_kg'):g})")
    r.add_argument("--arm-inertia", type=number_or_text, metavar="KGM2",
                   help=f"arm inertia about the shoulder [kg m^2] (default {_default(Robot, 'arm_inertia_kgm2'):g})")
    r.add_argument("--grip-part-length", type=number_or_text, metavar="M",
                   help=f"the robot's grip part L2, wrist to clamp [m] (default {_default(Robot, 'grip_length_m'):g})")
    r.add_argument("--grip-part-mass", type=number_or_text, metavar="KG",
                   help=f"grip part mass M2 [kg] (default {_default(Robot, 'grip_mass_kg'):g})")
    r.add_argument("--grip-part-inertia", type=number_or_text, metavar="KGM2",
                   help=f"grip part inertia about the wrist [kg m^2] (default {_default(Robot, 'grip_inertia_kgm2'):g})")


ROBOT_FLAGS = (("arm_length_m", "arm_length"), ("arm_mass_kg", "arm_mass"), ("arm_inertia_kgm2", "arm_inertia"),
               ("grip_length_m", "grip_part_length"), ("grip_mass_kg", "grip_part_mass"),
               ("grip_inertia_kgm2", "grip_part_inertia"))
ENTRY_FLAGS = tuple(e.key for e in ENTRY_FLAG_ENTRIES)   # the club flags read as entries (not --shaft-profile: a CSV)


def robot_from_args(args: argparse.Namespace) -> Robot:
    """The Robot the robot flags describe: the paper's, or the --swinger's links, with each robot flag
    given on top. Raises SpecError or CliError."""
    swinger = swinger_from_args(args)
    return with_robot_flags(args, swinger.robot if swinger is not None else Robot())


def with_robot_flags(args: argparse.Namespace, robot: Robot) -> Robot:
    """``robot`` with each robot flag given on top (a swinger's links, or the paper's robot). Raises SpecError."""
    import dataclasses

    given = {name: getattr(args, dest) for name, dest in ROBOT_FLAGS if getattr(args, dest, None) is not None}
    return dataclasses.replace(robot, **given) if given else robot


SWINGER_DEST = "swinger"


def add_swinger_arguments(parser: argparse.ArgumentParser, *, several: bool = False) -> None:
    """Add --swinger NAME|FILE (``several``: repeatable, each one more swinger side by side)."""
    more = {"action": "append"} if several else {}
    parser.add_argument("--swinger", metavar="NAME|FILE", **more,
                        help="who swings: a preset (robot, slow, average, fast: docs/swingers.md) or a swinger file "
                             "(.toml): its arm and grip part, its peak torque and its torque"
                             + (" (repeat for each swinger)" if several else "")
                             + "; robot flags given replace its links. Its peak torque bounds the torque swung "
                               "and the planner's Tmax")


def _read_swinger(text: str):
    from flexswing.clubs.swingerfiles import read_swinger

    try:
        return read_swinger(text)
    except (OSError, ValueError) as exc:
        if isinstance(exc, OSError) or "no such file" in str(exc).lower():
            raise input_file_error("--swinger", text, exc) from None
        raise CliError(str(exc)) from None


def swingers_from_args(args: argparse.Namespace) -> list:
    """Every --swinger given, read (presets by name, files by path), in order; [] when none."""
    given = getattr(args, SWINGER_DEST, None)
    if given is None:
        return []
    texts = given if isinstance(given, list) else [given]
    return [_read_swinger(t) for t in texts]


def swinger_from_args(args: argparse.Namespace):
    """The --swinger of a command taking one (None when not given), read once per namespace."""
    given = getattr(args, SWINGER_DEST, None)
    if given is None or isinstance(given, list):
        return None
    cache = getattr(args, "_swinger_read", None)
    if cache is None or cache[0] != given:
        cache = (given, _read_swinger(given))
        setattr(args, "_swinger_read", cache)
    return cache[1]


def above_peak_error(what: str, swinger, hint: str = "") -> CliError:
    """The one line for a torque (``what``: the flag that set it, its value) above a swinger's peak torque."""
    return CliError(f"{what} is above swinger {printable(swinger.name)}'s peak torque, "
                    f"{swinger.peak_torque_nm:g} N m{hint}")


def check_torque_within_peak(args: argparse.Namespace, torque) -> None:
    """With --swinger, a CliError naming the torque flag whose value (given or the default) is above the
    swinger's peak torque (:func:`flexswing.core.swingers.check_within_peak`); nothing without one."""
    swinger = swinger_from_args(args)
    if swinger is None:
        return
    from flexswing.core.swingers import check_within_peak

    try:
        check_within_peak(swinger, torque)
    except SpecError:
        if isinstance(torque, TrapezoidTorque):
            family, levels = "trapezoid", {"tmax_nm": torque.tmax_nm}
        else:   # the two-step the torque flags build (torque_from_args)
            t1, t2 = TwoStepFamily().values_of(torque)[:2]
            family, levels = "two_step", {"t1_nm": t1, "t2_nm": t2}
        name = max(levels, key=lambda k: abs(levels[k]))
        flag, dest = FAMILY_FLAGS[family][name]
        value = levels[name]
        given = getattr(args, dest, None) is not None
        any_given = any(getattr(args, d, None) is not None for f in FAMILY_FLAGS.values() for _, d in f.values())
        raise above_peak_error(f"{flag} = {value:g} N m{'' if given else ' (the default)'}", swinger,
                               "" if any_given else ": --tmax (--t1, --t2 with --torque two-step) choose the torque"
                               ) from None


def plan_bounds_from_args(args: argparse.Namespace):
    """The planner's PlanBounds the flags give (--tmax-max, --tu-min, --tu-max); with --swinger, Tmax up to its
    peak torque (:meth:`~flexswing.planning.planner.PlanBounds.up_to`; a --tmax-max above it is a CliError).
    Raises SpecError for a bad bound."""
    from flexswing.planning.planner import PlanBounds

    given = {name: getattr(args, dest) for name, dest in
             (("tmax_max_nm", "tmax_max"), ("tu_min_s", "tu_min"), ("tu_max_s", "tu_max"))
             if getattr(args, dest, None) is not None}
    bounds = PlanBounds(**given)   # each bound checked as without a swinger
    swinger = swinger_from_args(args)
    if swinger is None:
        return bounds
    top = given.pop("tmax_max_nm", swinger.peak_torque_nm)
    if top > swinger.peak_torque_nm:
        raise above_peak_error(f"--tmax-max {top:g}", swinger, ": the planner searches Tmax up to it")
    return PlanBounds.up_to(top, **given)


def plan_te_from_args(args: argparse.Namespace) -> float:
    """The trapezoid plan's plateau: --te, else the --swinger's te_s, else the default (DEFAULT_TE_S)."""
    from flexswing.core.torque import DEFAULT_TE_S

    if getattr(args, "te", None) is not None:
        return args.te
    swinger = swinger_from_args(args)
    return swinger.te_s if swinger is not None else DEFAULT_TE_S


def two_step_bounds_from_args(args: argparse.Namespace) -> dict[str, tuple[float, float]]:
    """TwoStepFamily's torque bounds with --swinger: t1 and t2 from 0 to its peak torque ({} without one)."""
    swinger = swinger_from_args(args)
    if swinger is None:
        return {}
    return {"t1_bounds_nm": (0.0, swinger.peak_torque_nm), "t2_bounds_nm": (0.0, swinger.peak_torque_nm)}


def swinger_line(args: argparse.Namespace, robot: Robot, planned: str | None = None) -> str | None:
    """The text outputs' line on the --swinger (None without one): its name, peak torque, its torque and the
    links swung (``robot``); ``planned`` ("trapezoid", "two_step"): the plan's family, said where the
    swinger's own torque is of another."""
    swinger = swinger_from_args(args)
    if swinger is None:
        return None
    from flexswing.simulator.describe import describe_swinger

    line = f"swinger: {describe_swinger(swinger, robot)}"
    if planned is not None and planned != swinger.family:
        line += (f"; planned here as a {planned.replace('_', '-')} (--torque "
                 f"{swinger.family.replace('_', '-')} plans its family)")
    return line


def input_file_error(flag: str, path, exc: Exception) -> CliError:
    """The one-line error for an input file a flag names that could not be read: ``--club-file F: no
    such file``; an OSError's own words, never a bare ``[Errno 2]``; a ValueError (a file at
    fault, naming itself) as it is."""
    if isinstance(exc, FileNotFoundError):
        return CliError(f"{flag} {path}: no such file")
    if isinstance(exc, OSError) and exc.strerror:
        return CliError(f"{flag} {path}: cannot read it ({exc.strerror.lower()})")
    return CliError(str(exc))


def _file_entries(args: argparse.Namespace) -> dict[str, Any]:
    """The entries of --club or --club-file (not both)."""
    if getattr(args, "club", None) is not None and getattr(args, "club_file", None) is not None:
        raise CliError("--club and --club-file both give the club: give one")
    if getattr(args, "club", None) is None and getattr(args, "club_file", None) is None:
        return {}
    from flexswing.clubs import files as clubfiles

    if getattr(args, "club", None) is not None:
        try:
            return clubfiles.read_preset(args.club)
        except (OSError, ValueError) as exc:
            raise CliError(str(exc)) from None
    try:
        return clubfiles.read_club_file(args.club_file)
    except (OSError, ValueError) as exc:
        raise input_file_error("--club-file", args.club_file, exc) from None


def club_entries_from_args(args: argparse.Namespace, skip: tuple[str, ...] = ()) -> tuple[dict, dict]:
    """The club flags' entries (a preset's or file's with the flags on top, a --shaft-profile read) and, by
    key, where each came from (``names`` for :func:`~flexswing.clubs.entries.club_from_entries`); ``skip``:
    the flags' keys left out (a fit's gridded entries)."""
    from flexswing.clubs.entries import merge_entries

    entries = _file_entries(args)
    flags = {k: getattr(args, k, None) for k in ENTRY_FLAGS if k not in skip}
    source = f"--club {args.club}" if getattr(args, "club", None) is not None else getattr(args, "club_file", None)
    names = {k: f"{source}, key '{k}'" for k in entries if flags.get(k) is None}   # errors name the file and key
    if getattr(args, "shaft_profile", None) is not None:
        from flexswing.clubs import files as clubfiles

        try:
            profile, warnings = clubfiles.read_profile_csv(args.shaft_profile)
        except (OSError, ValueError) as exc:
            raise input_file_error("--shaft-profile", args.shaft_profile, exc) from None
        flags["shaft_profile"] = profile
        names["shaft_profile"] = f"--shaft-profile {args.shaft_profile}"
        entries.pop("profile_warnings", None)
        flags["profile_warnings"] = warnings or None
    return merge_entries(entries, flags), names


def club_choice_from_args(args: argparse.Namespace, robot: Robot | None = None):
    """The ClubChoice (club in the robot, its build, how it was solved) the club flags describe."""
    from flexswing.clubs.entries import EntryError, club_from_entries
    from flexswing.clubs.fitting import FittingError

    merged, names = club_entries_from_args(args)
    try:
        return club_from_entries(merged, robot if robot is not None else robot_from_args(args), names=names)
    except (EntryError, FittingError) as exc:
        raise CliError(str(exc)) from None


def club_from_args(args: argparse.Namespace) -> Club:
    """The Club (as the robot holds it) the club flags describe. Raises SpecError or CliError."""
    return club_choice_from_args(args).club


TORQUES = tuple(name.replace("_", "-") for name in TORQUE_FAMILIES)   # --torque: the torque families, by name

# Each torque family's flags: its parameter's name -> (flag, argparse dest). --tu is both families' tu_s.
FAMILY_FLAGS: dict[str, dict[str, tuple[str, str]]] = {
    "trapezoid": {"tmax_nm": ("--tmax", "tmax"), "tu_s": ("--tu", "tu"), "te_s": ("--te", "te")},
    "two_step": {"t1_nm": ("--t1", "t1"), "t2_nm": ("--t2", "t2"), "switch_s": ("--switch", "switch"),
                 "tu_s": ("--tu", "tu"), "ramp_s": ("--ramp", "ramp")},
}


def family_from_args(args: argparse.Namespace, **settings):
    """The torque family --torque names (trapezoid, two-step, ...), with its default bounds unless ``settings``."""
    return TORQUE_FAMILIES[getattr(args, "torque", "trapezoid").replace("-", "_")](**settings)


def check_family_flags(args: argparse.Namespace, allowed: tuple[str, ...] | None = None) -> dict[str, Any]:
    """The given flags of the --torque family's parameters by parameter name; a flag of another family
    (``--t1`` with the trapezoid, ``--tmax`` with the two-step) or one outside ``allowed`` (parameter
    names) is a CliError naming the family it belongs to."""
    name = getattr(args, "torque", "trapezoid").replace("-", "_")
    own = FAMILY_FLAGS[name]
    takes = ", ".join(flag for p, (flag, _) in own.items() if allowed is None or p in allowed) or "none of them"
    own_dests = {dest for _, dest in own.values()}
    for other, flags in FAMILY_FLAGS.items():
        for _, (flag, dest) in flags.items():
            if dest not in own_dests and getattr(args, dest, None) is not None:
                raise CliError(f"{flag} belongs to --torque {other.replace('_', '-')}: --torque "
                               f"{name.replace('_', '-')} takes {takes}")
    given = {p: getattr(args, dest) for p, (_, dest) in own.items() if getattr(args, dest, None) is not None}
    for p in given:
        if allowed is not None and p not in allowed:
            raise CliError(f"{own[p][0]} is chosen here, not given: --torque {name.replace('_', '-')} takes {takes}")
    return given


def add_torque_arguments(parser: argparse.ArgumentParser, *, families: bool = False) -> None:
    """Add the shoulder-torque flags --tmax, --tu, --te; ``families``: also --torque and the two-step's
    --t1, --t2, --switch, --ramp (its --tu is the trapezoid's flag)."""
    g = parser.add_argument_group("shoulder torque, " + ("a symmetric trapezoid by default" if families else
                                  "a symmetric trapezoid") + " (defaults: the paper's base case)")
    if families:
        g.add_argument("--torque", choices=TORQUES, default="trapezoid",
                       help="the torque's family: trapezoid (--tmax, --tu, --te: the default) or two-step "
                            "(--t1 until --switch, then --t2 until --tu, each change over --ramp)")
    g.add_argument("--tmax", type=number_or_text, metavar="NM",
                   help=f"torque height Tmax [N m] (default {_default(TrapezoidTorque, 'tmax_nm'):g})")
    g.add_argument("--tu", type=number_or_text, metavar="S",
                   help=f"total duration Tu [s] (default {_default(TrapezoidTorque, 'tu_s'):g}); "
                        "--torque two-step: the end of the second step" if families else
                        f"total duration Tu [s] (default {_default(TrapezoidTorque, 'tu_s'):g})")
    g.add_argument("--te", type=number_or_text, metavar="S",
                   help=f"plateau duration Te [s] (default {_default(TrapezoidTorque, 'te_s'):g})")
    if families:
        add_two_step_arguments(parser)


def add_two_step_arguments(parser: argparse.ArgumentParser, names: tuple[str, ...] = ("t1_nm", "t2_nm", "switch_s",
                                                                                         "ramp_s")) -> None:
    """Add the two-step torque's flags of the parameters ``names`` (defaults: the family's)."""
    g = parser.add_argument_group("shoulder torque, two steps (--torque two-step)")
    words = {"t1_nm": "the first step's torque [N m]", "t2_nm": "the second step's torque [N m]",
             "switch_s": "when the second step starts [s]", "tu_s": "when the second step ends [s]",
             "ramp_s": "each change's ramp [s]"}
    for p in TwoStepFamily().parameters:
        if p.name in names:
            flag, dest = FAMILY_FLAGS["two_step"][p.name]
            g.add_argument(flag, dest=dest, type=number_or_text, metavar="NM" if p.unit == "N m" else "S",
                           help=f"{words[p.name]} (default {p.sweep_default:g})")


def torque_from_args(args: argparse.Namespace) -> TrapezoidTorque | TorqueProfile:
    """The torque the torque flags describe: a TrapezoidTorque, or with --torque two-step the family's
    two-step profile (a parameter not given takes the family's default). Raises SpecError or CliError."""
    given = check_family_flags(args)
    if getattr(args, "torque", "trapezoid") == "trapezoid":
        return TrapezoidTorque(**given)
    family = family_from_args(args)
    with milliseconds_hint():
        return family.build(*(given.get(p.name, p.sweep_default) for p in family.parameters))



SHAFT_MODELS = tuple(m.value for m in ShaftModel)


def add_model_arguments(g, *, rigid: bool, adaptive: bool = False, cor: bool = False) -> None:
    """Add the shaft-model flags the commands share: --shaft-model, --modes (and --rigid), --dt,
    --initial-shaft, --damping-ratio, to the argument group ``g``; ``adaptive``: the command has
    ``--method adaptive`` (which --dt's help then names); ``cor``: it reports the ball speed (--cor)."""
    g.add_argument("--shaft-model", choices=SHAFT_MODELS, default=None,
                   help="how the shaft bends: 'stiffened' (second order in the deflection: the default), "
                        "'linear' (the paper's model) or 'exact' (geometrically exact finite elements on "
                        "Exudyn: pip install -e \".[exact]\"); see docs/validation.md")
    if rigid:
        modes = g.add_mutually_exclusive_group()
        modes.add_argument("--modes", type=number_or_text, metavar="N",
                           help=f"number of shaft bending modes, 0 to 6 (default {_default(SimulationOptions, 'n_modes')})")
        modes.add_argument("--rigid", action="store_true",
                           help="rigid shaft (same as --modes 0); needs --release SECONDS or --release never")
    else:
        g.add_argument("--modes", type=number_or_text, metavar="N",
                       help=f"number of shaft bending modes, 1 to 6 (default {_default(SimulationOptions, 'n_modes')})")
    g.add_argument("--dt", type=number_or_text, metavar="S",
                   help=f"RK4 step [s] (default {_default(SimulationOptions, 'dt_s'):g}); ignored by "
                        + ("--method adaptive and " if adaptive else "") + "the exact engine")
    g.add_argument("--initial-shaft", choices=("straight", "static"),
                   help="shaft at t = 0: straight, or statically bent by gravity (default "
                        f"{_default(SimulationOptions, 'initial_shaft').value})")
    g.add_argument("--damping-ratio", type=number_or_text, metavar="ZETA",
                   help="modal damping ratio of the shaft, 0 to 1 (default 0, as in the paper)")
    if cor:
        g.add_argument("--cor", type=number_or_text, metavar="E",
                       help="coefficient of restitution of the head-ball impact that gives the ball speed, 0 to 1 "
                            f"(default {_default(SimulationOptions, 'cor'):g}, the equipment rules' limit); "
                            "changes no swing (docs/model.md)")


def add_options_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the release and integration flags: --release, --shaft-model, --modes/--rigid, --dt, --end-time, ..."""
    g = parser.add_argument_group("release, shaft model and integration")
    g.add_argument("--release", metavar="RULE",
                   help="when the wrist brake frees: 'zero' (first negative-to-positive zero crossing of the "
                        "shaft tip deflection, the default), 'zero-head' (of the head-centre deflection), "
                        "'never', or a time in seconds")
    add_model_arguments(g, rigid=True, adaptive=True, cor=True)
    g.add_argument("--end-time", type=number_or_text, metavar="S",
                   help=f"longest simulated time [s] (default {_default(SimulationOptions, 'end_time_s'):g})")
    g.add_argument("--method", choices=("rk4", "adaptive"), default="rk4",
                   help="fixed-step compiled RK4 (default) or the adaptive DOP853 (tolerance 1e-11) as a cross-check")


def options_from_args(args: argparse.Namespace) -> SimulationOptions:
    """The SimulationOptions the flags describe (--rigid is n_modes = 0). Raises SpecError."""
    kw: dict[str, Any] = {}
    if getattr(args, "rigid", False):
        kw["n_modes"] = 0
    elif args.modes is not None:
        kw["n_modes"] = args.modes
    for name, dest in (("dt_s", "dt"), ("end_time_s", "end_time"), ("initial_shaft", "initial_shaft"),
                       ("shaft_model", "shaft_model"), ("damping_ratio", "damping_ratio"), ("cor", "cor")):
        if getattr(args, dest, None) is not None:
            kw[name] = getattr(args, dest)
    return SimulationOptions(**kw)


def release_from_args(args: argparse.Namespace, options: SimulationOptions):
    """The release rule from --release; a rigid shaft with a zero-crossing release is a CliError."""
    release = release_from_text(args.release) if args.release is not None else DEFAULT_RELEASE
    if options.n_modes == 0 and isinstance(release, ReleaseAtZeroCrossing):
        how = "--rigid" if getattr(args, "rigid", False) else "--modes 0"
        given = f"--release {args.release}" if args.release is not None else "the default zero-crossing release"
        raise CliError(f"{how} cannot use {given}: a rigid shaft has no deflection to cross zero; "
                       "give --release SECONDS (e.g. --release 0.14) or --release never")
    return release


# --- error text ----------------------------------------------------------------------------
def spec_error_text(err: SpecError, args: argparse.Namespace | None = None) -> str:
    """One line naming the flag behind a SpecError, its value and the allowed range."""
    flag, dest = FLAG_FOR_FIELD.get(err.field_name, (err.field_name, None))
    allowed = err.allowed
    prefix = err.field_name.rpartition(".")[0]
    for field, (other_flag, _) in FLAG_FOR_FIELD.items():  # "at least te_s" -> "at least --te"
        cls, _, short = field.rpartition(".")
        if cls and cls == prefix:
            allowed = re.sub(rf"\b{re.escape(short)}\b", other_flag, allowed)
    value = err.value
    note = ""
    if args is not None and dest is not None and getattr(args, dest, None) is None:
        note = " (the default)"
    if isinstance(value, str) and flag not in TEXT_FLAGS:
        return f"{flag} = {value!r} is not a number: allowed {allowed}"
    if isinstance(value, str):
        return f"{flag} = {value!r} is not valid: allowed {allowed}"
    return f"{flag} = {value!r}{note} is out of range: allowed {allowed}"


# --- output --------------------------------------------------------------------------------
def summary_json(result, **more) -> str:
    """The result's summary() as one strict JSON object (NaN becomes null), with the blocks ``more`` not None
    (``swinger=``) after it."""
    data = {**result.summary(), **{k: v for k, v in more.items() if v is not None}}
    return json.dumps(_finite_or_none(data), indent=2, allow_nan=False)


def _ms(t_s: float) -> str:
    return "not reached" if not math.isfinite(t_s) else f"{t_s * 1e3:.2f} ms"


def _clean(x: float) -> float:
    """Round away the -0.000 a position of order 1e-16 would print as."""
    return 0.0 if abs(x) < 5e-7 else x


def format_summary(result, swinger: str | None = None) -> str:
    """A short readable table of one swing: inputs line, events, Hv, theta_im, frequencies, Ic; ``swinger``:
    the --swinger's line (:func:`swinger_line`), an input row of its own."""
    club, opts = result.club, result.options
    from flexswing.simulator.describe import describe_inputs

    club_line, model_line = describe_inputs(result)
    rows = [
        ("inputs", club_line),
        ("", model_line),
        *([("", swinger)] if swinger is not None else []),
        ("status", result.status.value),
        ("message", result.message),
        ("release time", _ms(result.release_time_s)),
        ("impact time", _ms(result.impact_time_s)),
    ]
    hv = result.head_speed_mps
    rows.append(("head speed Hv", "not reached" if not math.isfinite(hv) else f"{hv:.3f} m/s"))
    rows.append(("ball speed", "not reached" if not math.isfinite(hv) else
                 f"{result.ball_speed_mps:.3f} m/s (collinear impact, e {opts.cor:g}, ball {BALL_MASS_KG * 1e3:g} g)"))
    eff = result.efficiency
    if math.isfinite(eff):
        rows.append(("efficiency", f"{eff:.4f} (the head's kinetic energy at impact, "
                                   f"{0.5 * club.head_mass_kg * hv**2:.2f} J, over the shoulder's work up to impact, "
                                   f"{result.shoulder_work_at_impact_j:.2f} J)"))
    th = result.theta_im_rad
    if math.isfinite(th):
        late = (f"; found {1e3 * (result.theta_im_time_s - result.impact_time_s):.1f} ms after the impact"
                if result.theta_im_after_impact else "")
        rows.append(("theta_im", f"{th:.4f} rad = {math.degrees(th):.2f} deg "
                                 f"(posture target 3pi/2 = {1.5 * math.pi:.4f} rad = 270 deg{late})"))
    else:
        rows.append(("theta_im", "not reached (theta1 = theta2 did not occur)"))
    hx, hy = result.head_position_m
    rows.append(("head position", "not reached" if not math.isfinite(hx)
                 else f"X = {_clean(hx):.3f} m, Y = {_clean(hy):.3f} m (at impact)"))
    if math.isfinite(hx):   # the delivery at impact, in a fitter's words (DELIVERY_SHOWN: as compare and the viewer)
        from flexswing.simulator.result import DELIVERY_SHOWN, delivery_cell

        shown = [f"{words} {delivery_cell(key, value)} {unit}" for key, value in result.delivery.summary().items()
                 for words, _, unit, _, _ in [DELIVERY_SHOWN[key]]]
        rows.append(("delivery", ", ".join(shown[:3]) + " (at impact; + is lead)"))
        rows.append(("", ", ".join(shown[3:])))
    freqs = result.natural_frequencies_hz
    if freqs:
        rows.append(("natural frequencies", ", ".join(f"{f:.4g}" for f in freqs) + " Hz = "
                     + ", ".join(f"{60 * f:.5g}" for f in freqs) + " cpm"))
    else:
        rows.append(("natural frequencies", "none (rigid shaft)"))
    rows.append(("club Ic", f"{club.moment_of_inertia_kgm2:.4f} kg m^2 (shaft and head about the shaft's grip end)"))
    if math.isfinite(result.max_tip_deflection_m):
        rows.append(("largest deflection", f"tip {result.max_tip_deflection_m:.4f} m "
                                           f"({100 * result.max_tip_deflection_m / club.shaft_length_m:.1f} % of the "
                                           f"shaft), slope {result.max_tip_slope_rad:.4f} rad (up to impact)"))
    for w in result.warnings:
        rows.append(("warning", w))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def check_output_path(flag: str, path: str | None) -> None:
    if path is None:
        return
    if path == "":
        raise CliError(f"{flag} '': give a file name")
    parent = Path(path).expanduser().resolve().parent
    if not parent.is_dir():
        raise CliError(f"{flag} {path}: the directory {str(parent)!r} does not exist")
    if Path(path).is_dir():
        raise CliError(f"{flag} {path}: is a directory, not a file")


def describes_more(choice) -> bool:
    """Whether a club needs more than the SI line to say what it is (a name, fitting units, a profile)."""
    return bool(choice.name) or choice.fitting_units or choice.club.shaft_profile is not None


def describe_choice(choice) -> str:
    """One line: the club as entered (name, fitting quantities) and how the robot holds it."""
    from flexswing.clubs.fitting import club_report

    rep = club_report(choice.build, n_modes=1, frequency=choice.reading)
    name = f"{printable(choice.name)}: " if choice.name else ""   # escapes in a club's name escaped
    shaft = "uniform shaft" if rep["shaft_uniform"] else (
        f"profiled shaft, EI {rep['shaft_ei_butt_nm2']:.4g} (butt) to {rep['shaft_ei_tip_nm2']:.4g} N m^2 (tip)")
    reading = (f"{rep['frequency_cpm']:.1f} cpm ({rep['frequency_clamp_in']:g} in clamp, "
               + ("head on)" if rep["frequency_tip_weight_g"] is None
                  else f"raw shaft, {rep['frequency_tip_weight_g']:g} g tip weight)"))
    held = ("flexible from the butt (the paper's convention)" if rep["robot_clamp_in"] == 0.0
            else f"held to {rep['robot_clamp_in']:.2f} in from the butt")
    return (f"{name}{rep['length_in']:.2f} in, head {rep['head_g']:.1f} g, shaft {rep['shaft_g']:.1f} g, grip "
            f"{rep['grip_g']:.1f} g, {shaft}, {reading}, swingweight {rep['swingweight']}, MOI "
            f"{rep['moi_butt_kgcm2']:.0f} kg cm^2; {held}")


def warn_about_cost(robot, club, options, method: str) -> None:
    """Refuse an adaptive run that cannot fit its storage; warn on stderr of one that takes long."""
    from flexswing.core.specs import MAX_STEPS
    from flexswing.simulator.swing import estimated_cost

    steps, seconds = estimated_cost(robot, club, options, method)
    if method == "adaptive" and steps > MAX_STEPS:
        raise CliError(f"--method adaptive would take about {steps:.1e} steps for --end-time {options.end_time_s:g} s "
                       f"with {options.n_modes} modes of this club (at most {MAX_STEPS:.0e} are kept): shorten "
                       "--end-time, use fewer --modes, or use RK4")
    if seconds > 20.0:
        print(f"flexswing: this swing takes about {steps:.2g} steps, some {seconds:.0f} s; Ctrl-C stops it",
              file=sys.stderr)


def announce_compilation() -> None:
    """Say once, on a terminal's stderr, that this command compiles kernels (a first use of the installation).

    For many swings (plan, sweep): a single swing runs interpreted meanwhile and says so
    itself (:mod:`flexswing.simulator.compiled`).
    """
    if not sys.stderr.isatty():
        return
    from flexswing.simulator import compiled

    if compiled.cached(compiled.SINGLE_SWING_KERNELS + ("_run_batch",)):
        return
    print("flexswing: compiling the numerical kernels for this installation (once, some 30 to 90 s) ...",
          file=sys.stderr, flush=True)


def add_run_arguments(parser: argparse.ArgumentParser, *, chunk_help: str, folder_help: str) -> None:
    """Add the flags of work run in resumable chunks into a folder (``sweep``, ``fit``): --out, --chunk-size,
    --force, --dask-local or --scheduler, --no-progress, --json."""
    r = parser.add_argument_group("output and execution")
    r.add_argument("--out", required=True, metavar="DIR", help=folder_help)
    r.add_argument("--chunk-size", metavar="N",
                   help=chunk_help + "; on Dask the default is split evenly among the workers where it would leave one "
                                     "idle, and a rerun without it resumes DIR's work as it was cut")
    r.add_argument("--force", action="store_true", help="discard the work DIR holds (its chunks and results) "
                                                        "and start afresh")
    ex = r.add_mutually_exclusive_group()
    ex.add_argument("--dask-local", metavar="N", help="run the chunks on a local Dask cluster of N worker processes "
                                                     "(pip install flexswing[dask])")
    ex.add_argument("--scheduler", metavar="ADDRESS",
                    help="run the chunks on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar or lines on stderr")
    r.add_argument("--json", action="store_true", help="print the summary as JSON")


def int_flag(text, flag: str, low: int, high: int) -> int | None:
    """An integer flag's value (None when not given), or CliError naming the flag and the range."""
    if text is None:
        return None
    try:
        x = float(text)
    except ValueError:
        raise CliError(f"{flag} {text!r} is not a number: give an integer from {low:,} to {high:,}") from None
    if not (math.isfinite(x) and x == int(x) and low <= x <= high):
        raise CliError(f"{flag} {text!r} is out of range: give an integer from {low:,} to {high:,}")
    return int(x)


def run_arguments(args: argparse.Namespace) -> dict[str, Any]:
    """The run flags (:func:`add_run_arguments`) checked: out, chunk_size, force, dask_local, scheduler, progress."""
    if args.out == "":
        raise CliError("--out '': give a folder")
    return dict(out=args.out, chunk_size=int_flag(args.chunk_size, "--chunk-size", 1, 10_000_000),
                force=args.force, dask_local=int_flag(args.dask_local, "--dask-local", 1, 1024),
                scheduler=args.scheduler,
                progress="none" if args.no_progress else ("bar" if sys.stderr.isatty() else "lines"))

