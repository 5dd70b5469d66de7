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
import json
import math
import re
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

from . import __version__
from .numerics import finite_or_none as _finite_or_none
from .specs import (Club, ReleaseAtZeroCrossing, ReleaseRule, Robot, ShaftModel, SimulationOptions,
                    SpecError, TrapezoidTorque, release_from_text)

PROG = "flexswing"

# SpecError.field_name -> (flag, argparse dest). Subcommands may add their own entries.
FLAG_FOR_FIELD: dict[str, tuple[str, str]] = {
    "Club.shaft_ei_nm2": ("--ei", "ei"),
    "Club.shaft_mass_kg": ("--shaft-mass", "shaft_mass"),
    "Club.head_mass_kg": ("--head-mass", "head_mass"),
    "Club.moment_of_inertia_kgm2": ("--ic", "ic"),
    "TrapezoidTorque.tmax_nm": ("--tmax", "tmax"),
    "TrapezoidTorque.tu_s": ("--tu", "tu"),
    "TrapezoidTorque.te_s": ("--te", "te"),
    "release": ("--release", "release"),
    "ReleaseAtTime.time_s": ("--release", "release"),
    "ReleaseAtZeroCrossing.signal": ("--release", "release"),
    "SimulationOptions.n_modes": ("--modes", "modes"),
    "SimulationOptions.dt_s": ("--dt", "dt"),
    "SimulationOptions.end_time_s": ("--end-time", "end_time"),
    "SimulationOptions.initial_shaft": ("--initial-shaft", "initial_shaft"),
    "SimulationOptions.shaft_model": ("--shaft-model", "shaft_model"),
    "SimulationOptions.damping_ratio": ("--damping-ratio", "damping_ratio"),
    "Club.head_inertia_kgm2": ("--head-inertia", "head_inertia"),
    "method": ("--method", "method"),
    "Club.shaft_length_m": ("--shaft-length", "shaft_length"),
    "Club.head_radius_m": ("--head-radius", "head_radius"),
    "Robot.arm_length_m": ("--arm-length", "arm_length"),
    "Robot.arm_mass_kg": ("--arm-mass", "arm_mass"),
    "Robot.arm_inertia_kgm2": ("--arm-inertia", "arm_inertia"),
    "Robot.grip_length_m": ("--grip-part-length", "grip_part_length"),
    "Robot.grip_mass_kg": ("--grip-part-mass", "grip_part_mass"),
    "Robot.grip_inertia_kgm2": ("--grip-part-inertia", "grip_part_inertia"),
    **{key: ("--" + key.replace("_", "-"), key) for key in (
        "length_in", "shaft_length_in", "head_g", "shaft_g", "grip_g", "grip_length_in", "cpm", "clamp_in",
        "tip_weight_g", "swingweight", "moi_kgcm2", "ei", "shaft_mass", "head_mass", "head_inertia", "head_radius",
        "shaft_length")},
    "frequency_cpm": ("--cpm", "cpm"),
    "clamp_m": ("--clamp-in", "clamp_in"),
    "tip_weight_kg": ("--tip-weight-g", "tip_weight_g"),
}


class CliError(Exception):
    """A usage error found after parsing (conflicting flags, an unwritable path): exit status 2."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr (no usage block), exit status 2."""

    def error(self, message: str):  # noqa: D102 (argparse API)
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _number(text: str) -> float | str:
    """argparse type: a float, or the text unchanged so that the spec reports it with its range."""
    try:
        return float(text)
    except ValueError:
        return text


def _default(cls, name: str) -> Any:
    """A spec field's default, for help texts (the specs are the one source of defaults)."""
    return getattr(cls, name)


# --- shared flag groups --------------------------------------------------------------------
def add_club_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the club flags, the same on every command: a preset or club file, fitting units, SI.

    Any fitting-unit flag makes a club entered in fitting units (solved by
    :func:`flexswing.fitting.solve_club`, held by the robot where its grip part ends); SI
    flags alone keep the paper's convention (docs/clubs.md). A flag given with --club or
    --club-file replaces the file's entries for the same quantity.
    """
    g = parser.add_argument_group("club: a preset or file, SI units (defaults: the paper's lightest club, EI 80 N m^2)")
    g.add_argument("--club", metavar="NAME", help="a preset club (see 'flexswing club --list'), e.g. driver-R")
    g.add_argument("--club-file", metavar="PATH", help="a TOML club file (docs/clubs.md)")
    g.add_argument("--shaft-profile", metavar="PATH",
                   help="the shaft's EI and mass per length as a CSV station table, units in the header "
                        "(x [in], EI [N m^2], mass [g/in], ...; docs/clubs.md)")
    g.add_argument("--ei", type=_number, metavar="NM2",
                   help=f"shaft bending stiffness EI [N m^2] (default {_default(Club, 'shaft_ei_nm2'):g})")
    g.add_argument("--shaft-mass", type=_number, metavar="KG",
                   help=f"shaft mass M3 [kg] (default {_default(Club, 'shaft_mass_kg'):g})")
    g.add_argument("--shaft-length", type=_number, metavar="M",
                   help=f"flexible shaft length L3 [m] (default {_default(Club, 'shaft_length_m'):g})")
    heads = g.add_mutually_exclusive_group()
    heads.add_argument("--head-mass", type=_number, metavar="KG",
                       help=f"head mass Mp [kg] (default {_default(Club, 'head_mass_kg'):g})")
    heads.add_argument("--ic", type=_number, metavar="KGM2",
                       help="club moment of inertia Ic about the shaft's grip end [kg m^2]; "
                            "the (solid-sphere) head mass is solved for. Instead of --head-mass")
    g.add_argument("--head-inertia", type=_number, metavar="KGM2",
                   help="the head's own moment of inertia about its centre [kg m^2] (default: a solid sphere, "
                        "2/5 Mp Rp^2)")
    g.add_argument("--head-radius", type=_number, metavar="M",
                   help=f"head radius Rp [m]: the head's centre lies Rp beyond the shaft tip (default "
                        f"{_default(Club, 'head_radius_m'):g})")
    f = parser.add_argument_group("club in fitting units (unset ones: a generic 45 in driver, 200 g head, 65 g "
                                  "shaft, 50 g grip, 245 cpm)")
    f.add_argument("--length-in", type=_number, metavar="IN", help="club length, butt to the head's centre [in]")
    f.add_argument("--shaft-length-in", type=_number, metavar="IN", help="shaft length, butt to tip [in]")
    f.add_argument("--head-g", type=_number, metavar="G", help="head mass [g]")
    f.add_argument("--shaft-g", type=_number, metavar="G", help="shaft mass [g]")
    f.add_argument("--grip-g", type=_number, metavar="G", help="grip mass [g], spread over the grip's length")
    f.add_argument("--grip-length-in", type=_number, metavar="IN", help="grip length from the butt [in] (default 10.5)")
    f.add_argument("--cpm", type=_number, metavar="CPM",
                   help="frequency [cycles/min] in a frequency analyzer: sets the shaft's EI through the exact "
                        "eigenproblem")
    f.add_argument("--clamp-in", type=_number, metavar="IN", help="the analyzer's clamp length from the butt [in] "
                                                                  "(default 5)")
    f.add_argument("--tip-weight-g", type=_number, metavar="G",
                   help="the cpm is the raw shaft's with this tip weight [g] (default: the whole club, head on)")
    f.add_argument("--swingweight", metavar="SW", help="swingweight on the Lorythmic scale (14 in fulcrum), e.g. D2")
    f.add_argument("--moi-kgcm2", type=_number, metavar="KGCM2", help="moment of inertia about the butt [kg cm^2]")
    add_robot_arguments(parser)


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the robot geometry flags (SI): arm length, mass and inertia, grip part length, mass and inertia."""
    r = parser.add_argument_group("robot (defaults: the paper's robot)")
    r.add_argument("--arm-length", type=_number, metavar="M",
                   help=f"arm length L1 [m] (default {_default(Robot, 'arm_length_m'):g})")
    r.add_argument("--arm-mass", type=_number, metavar="KG",
                   help=f"arm mass M1 [kg] (default {_default(Robot, 'arm_mass_kg'):g})")
    r.add_argument("--arm-inertia", type=_number, metavar="KGM2",
                   help=f"arm inertia about the shoulder [kg m^2] (default {_default(Robot, 'arm_inertia_kgm2'):g})")
    r.add_argument("--grip-part-length", type=_number, metavar="M",
                   help=f"the robot's grip part L2, wrist to clamp [m] (default {_default(Robot, 'grip_length_m'):g})")
    r.add_argument("--grip-part-mass", type=_number, metavar="KG",
                   help=f"grip part mass M2 [kg] (default {_default(Robot, 'grip_mass_kg'):g})")
    r.add_argument("--grip-part-inertia", type=_number, metavar="KGM2",
                   help=f"grip part inertia about the wrist [kg m^2] (default {_default(Robot, 'grip_inertia_kgm2'):g})")


ROBOT_FLAGS = (("arm_length_m", "arm_length"), ("arm_mass_kg", "arm_mass"), ("arm_inertia_kgm2", "arm_inertia"),
               ("grip_length_m", "grip_part_length"), ("grip_mass_kg", "grip_part_mass"),
               ("grip_inertia_kgm2", "grip_part_inertia"))
ENTRY_FLAGS = ("ei", "shaft_mass", "shaft_length", "head_mass", "ic", "head_inertia", "head_radius", "length_in",
               "shaft_length_in", "head_g", "shaft_g", "grip_g", "grip_length_in", "cpm", "clamp_in", "tip_weight_g",
               "swingweight", "moi_kgcm2")


def robot_from_args(args: argparse.Namespace) -> Robot:
    """The Robot the robot flags describe. Raises SpecError."""
    return Robot(**{name: getattr(args, dest) for name, dest in ROBOT_FLAGS if getattr(args, dest, None) is not None})


def _file_entries(args: argparse.Namespace) -> dict[str, Any]:
    """The entries of --club or --club-file (not both)."""
    if getattr(args, "club", None) is not None and getattr(args, "club_file", None) is not None:
        raise CliError("--club and --club-file both give the club: give one")
    if getattr(args, "club", None) is None and getattr(args, "club_file", None) is None:
        return {}
    from . import clubfiles

    try:
        if getattr(args, "club", None) is not None:
            return clubfiles.read_preset(args.club)
        if getattr(args, "club_file", None) is not None:
            return clubfiles.read_club_file(args.club_file)
    except (OSError, ValueError) as exc:
        raise CliError(str(exc)) from None
    return {}


def club_choice_from_args(args: argparse.Namespace, robot: Robot | None = None):
    """The ClubChoice (club in the robot, its build, how it was solved) the club flags describe."""
    from .club_entries import EntryError, club_from_entries, merge_entries
    from .fitting import FittingError

    entries = _file_entries(args)
    flags = {k: getattr(args, k, None) for k in ENTRY_FLAGS}
    if getattr(args, "shaft_profile", None) is not None:
        from . import clubfiles

        try:
            profile, warnings = clubfiles.read_profile_csv(args.shaft_profile)
        except (OSError, ValueError) as exc:
            raise CliError(str(exc)) from None
        flags["shaft_profile"] = profile
        entries.pop("profile_warnings", None)
        flags["profile_warnings"] = warnings or None
    merged = merge_entries(entries, flags)
    try:
        return club_from_entries(merged, robot if robot is not None else robot_from_args(args))
    except (EntryError, FittingError) as exc:
        raise CliError(str(exc)) from None


def club_from_args(args: argparse.Namespace) -> Club:
    """The Club (as the robot holds it) the club flags describe. Raises SpecError or CliError."""
    return club_choice_from_args(args).club


def add_torque_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the shoulder-torque flags --tmax, --tu, --te."""
    g = parser.add_argument_group("shoulder torque, a symmetric trapezoid (defaults: the paper's base case)")
    g.add_argument("--tmax", type=_number, metavar="NM",
                   help=f"torque height Tmax [N m] (default {_default(TrapezoidTorque, 'tmax_nm'):g})")
    g.add_argument("--tu", type=_number, metavar="S",
                   help=f"total duration Tu [s] (default {_default(TrapezoidTorque, 'tu_s'):g})")
    g.add_argument("--te", type=_number, metavar="S",
                   help=f"plateau duration Te [s] (default {_default(TrapezoidTorque, 'te_s'):g})")


def torque_from_args(args: argparse.Namespace) -> TrapezoidTorque:
    """The TrapezoidTorque the torque flags describe. Raises SpecError."""
    kw = {name: getattr(args, dest) for name, dest in (("tmax_nm", "tmax"), ("tu_s", "tu"), ("te_s", "te"))
          if getattr(args, dest, None) is not None}
    return TrapezoidTorque(**kw)


SHAFT_MODELS = tuple(m.value for m in ShaftModel)


def add_model_arguments(g, *, rigid: bool) -> None:
    """Add the shaft-model flags both commands share: --shaft-model, --modes (and --rigid), --dt,
    --initial-shaft, --damping-ratio, to the argument group ``g``."""
    g.add_argument("--shaft-model", choices=SHAFT_MODELS, default=None,
                   help="how the shaft bends: 'stiffened' (second order in the deflection: the default), "
                        "'linear' (the paper's model) or 'exact' (geometrically exact finite elements on "
                        "Exudyn: pip install -e \".[exact]\"); see docs/validation.md")
    if rigid:
        modes = g.add_mutually_exclusive_group()
        modes.add_argument("--modes", type=_number, metavar="N",
                           help=f"number of shaft bending modes, 0 to 6 (default {_default(SimulationOptions, 'n_modes')})")
        modes.add_argument("--rigid", action="store_true",
                           help="rigid shaft (same as --modes 0); needs --release SECONDS or --release never")
    else:
        g.add_argument("--modes", type=_number, metavar="N",
                       help=f"number of shaft bending modes, 1 to 6 (default {_default(SimulationOptions, 'n_modes')})")
    g.add_argument("--dt", type=_number, metavar="S",
                   help=f"RK4 step [s] (default {_default(SimulationOptions, 'dt_s'):g}); ignored by --method adaptive "
                        "and the exact engine")
    g.add_argument("--initial-shaft", choices=("straight", "static"),
                   help="shaft at t = 0: straight, or statically bent by gravity (default "
                        f"{_default(SimulationOptions, 'initial_shaft').value})")
    g.add_argument("--damping-ratio", type=_number, metavar="ZETA",
                   help="modal damping ratio of the shaft, 0 to 1 (default 0, as in the paper)")


def add_options_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the release and integration flags: --release, --shaft-model, --modes/--rigid, --dt, --end-time, ..."""
    g = parser.add_argument_group("release, shaft model and integration")
    g.add_argument("--release", metavar="RULE",
                   help="when the wrist brake frees: 'zero' (first negative-to-positive zero crossing of the "
                        "shaft tip deflection, the default), 'zero-head' (of the head-centre deflection), "
                        "'never', or a time in seconds")
    add_model_arguments(g, rigid=True)
    g.add_argument("--end-time", type=_number, metavar="S",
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
                       ("shaft_model", "shaft_model"), ("damping_ratio", "damping_ratio")):
        if getattr(args, dest, None) is not None:
            kw[name] = getattr(args, dest)
    return SimulationOptions(**kw)


def release_from_args(args: argparse.Namespace, options: SimulationOptions):
    """The release rule from --release; a rigid shaft with a zero-crossing release is a CliError."""
    release = release_from_text(args.release) if args.release is not None else ReleaseAtZeroCrossing()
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
    if isinstance(value, str) and flag not in ("--release", "--initial-shaft", "--method", "--shaft-model"):
        return f"{flag} = {value!r} is not a number: allowed {allowed}"
    if isinstance(value, str):
        return f"{flag} = {value!r} is not valid: allowed {allowed}"
    return f"{flag} = {value!r}{note} is out of range: allowed {allowed}"


# --- output --------------------------------------------------------------------------------
def summary_json(result) -> str:
    """The result's summary() as one strict JSON object (NaN becomes null)."""
    return json.dumps(_finite_or_none(result.summary()), indent=2, allow_nan=False)


def describe_release(rule) -> str:
    """The release rule in words (its own :meth:`~flexswing.specs.ReleaseRule.describe`)."""
    return rule.describe() if isinstance(rule, ReleaseRule) else repr(rule)


def _ms(t_s: float) -> str:
    return "not reached" if not math.isfinite(t_s) else f"{t_s * 1e3:.2f} ms"


def _clean(x: float) -> float:
    """Round away the -0.000 a position of order 1e-16 would print as."""
    return 0.0 if abs(x) < 5e-7 else x


def format_summary(result) -> str:
    """A short readable table of one swing: inputs line, events, Hv, theta_im, frequencies, Ic."""
    club, torque, opts = result.club, result.torque, result.options
    step = {"rk4": f"dt {opts.dt_s * 1e3:g} ms", "adaptive": "adaptive DOP853"}.get(result.method)
    if step is None:
        step = f"{result.integrator.n_elements} ANCF elements, dt {result.integrator.dt_s * 1e3:g} ms"
    shaft = "rigid shaft" if opts.n_modes == 0 else f"{opts.n_modes} shaft modes"
    if result.method == "exact":
        shaft = "exact shaft"
    damping = f", damping ratio {opts.damping_ratio:g}" if opts.damping_ratio else ""
    rows = [
        ("inputs", f"EI {club.shaft_ei_nm2:g} N m^2, shaft {club.shaft_mass_kg:g} kg, "
                   f"head {club.head_mass_kg:.4g} kg; Tmax {torque.tmax_nm:g} N m, Tu {torque.tu_s * 1e3:g} ms, "
                   f"Te {torque.te_s * 1e3:g} ms"),
        ("", f"release {describe_release(result.release)}; {opts.shaft_model.value} shaft model, {shaft}, {step}, "
             f"{opts.initial_shaft.value} initial shaft{damping}"),
        ("status", result.status.value),
        ("message", result.message),
        ("release time", _ms(result.release_time_s)),
        ("impact time", _ms(result.impact_time_s)),
    ]
    hv = result.head_speed_mps
    rows.append(("head speed Hv", "not reached" if not math.isfinite(hv) else f"{hv:.3f} m/s"))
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


def _check_output_path(flag: str, path: str | None) -> None:
    if path is None:
        return
    if path == "":
        raise CliError(f"{flag} '': give a file name")
    parent = Path(path).expanduser().resolve().parent
    if not parent.is_dir():
        raise CliError(f"{flag} {path}: the directory {str(parent)!r} does not exist")
    if Path(path).is_dir():
        raise CliError(f"{flag} {path}: is a directory, not a file")


def _describes_more(choice) -> bool:
    """Whether a club needs more than the SI line to say what it is (a name, fitting units, a profile)."""
    return bool(choice.name) or choice.fitting_units or choice.club.shaft_profile is not None


def describe_choice(choice) -> str:
    """One line: the club as entered (name, fitting quantities) and how the robot holds it."""
    from .fitting import club_report

    rep = club_report(choice.build, n_modes=1, frequency=choice.reading)
    name = f"{choice.name}: " if choice.name else ""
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


def _warn_about_cost(robot, club, options, method: str) -> None:
    """Refuse an adaptive run that cannot fit its storage; warn on stderr of one that takes long."""
    from .specs import MAX_STEPS
    from .swing import estimated_cost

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
    itself (:mod:`flexswing.compiled`).
    """
    if not sys.stderr.isatty():
        return
    from . import compiled

    if compiled.cached(compiled.SINGLE_SWING_KERNELS + ("_run_batch",)):
        return
    print("flexswing: compiling the numerical kernels for this installation (once, some 30 to 90 s) ...",
          file=sys.stderr, flush=True)


# --- subcommands ---------------------------------------------------------------------------
def add_simulate_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "simulate", help="simulate one swing (defaults: the paper's base case)",
        description="Simulate one swing of the robot with a flexible shaft and print Hv, the release and impact "
                    "times, theta_im and the shaft's natural frequencies. Every flag defaults to the specs' "
                    "defaults, the paper's base case (Tmax 100 N m, Tu 116 ms, Te 50 ms, EI 80 N m^2, RK4 at "
                    "1 ms, two modes). Units are SI.", allow_abbrev=False)
    add_club_arguments(p)
    add_torque_arguments(p)
    add_options_arguments(p)
    out = p.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="print one JSON object (the result's summary) instead of the table")
    out.add_argument("--csv", metavar="PATH", help="write every time history to PATH as CSV, units in the header")
    out.add_argument("--out-json", metavar="PATH", help="write the summary to PATH as JSON")
    p.set_defaults(func=cmd_simulate)
    return p


def cmd_simulate(args: argparse.Namespace) -> int:
    from .swing import simulate

    _check_output_path("--csv", args.csv)
    _check_output_path("--out-json", args.out_json)
    robot = robot_from_args(args)
    choice = club_choice_from_args(args, robot)
    club = choice.club
    torque = torque_from_args(args)
    options = options_from_args(args)
    release = release_from_args(args, options)
    if options.shaft_model is ShaftModel.EXACT and args.method != "rk4":
        raise CliError("--method applies to the modal shaft models; the exact engine has its own integrator")
    if options.shaft_model is not ShaftModel.EXACT:
        _warn_about_cost(robot, club, options, args.method)
    try:
        result = simulate(club=club, torque=torque, robot=robot, release=release, options=options,
                          method=args.method)
    except ImportError as exc:
        print(f"{args.prog}: error: {exc}", file=sys.stderr)
        return 2
    written = []
    try:
        if args.csv is not None:
            result.to_csv(args.csv)
            written.append(f"histories written to {args.csv}")
        if args.out_json is not None:
            result.to_json(args.out_json)
            written.append(f"summary written to {args.out_json}")
    except OSError as exc:
        print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(summary_json(result))
    else:
        if _describes_more(choice):
            print(f"club: {describe_choice(choice)}")
        print(format_summary(result))
        for line in choice.warnings:
            print(f"warning: {line}")
        for line in written:
            print(line)
    return 0


FLAG_FOR_FIELD.update({
    "head_speed_mps": ("--head-speed", "head_speed"),
    "te_s": ("--te", "te"),
    "PlanBounds.tmax_max_nm": ("--tmax-max", "tmax_max"),
    "PlanBounds.tu_min_s": ("--tu-min", "tu_min"),
    "PlanBounds.tu_max_s": ("--tu-max", "tu_max"),
})


def parse_speeds(text: str) -> list[float]:
    """'35' -> [35.0]; 'START:STOP:STEP' -> START, START+STEP, ... up to STOP inclusive."""
    parts = str(text).split(":")
    if len(parts) == 1:
        return [_number(parts[0])]
    if len(parts) != 3:
        raise CliError(f"--head-speed {text}: give one speed (35) or START:STOP:STEP (33:42:1), in m/s")
    try:
        start, stop, step = (float(x) for x in parts)
    except ValueError:
        raise CliError(f"--head-speed {text}: START, STOP and STEP must be numbers in m/s") from None
    if not (step > 0.0 and stop >= start and (stop - start) / step <= 1000):
        raise CliError(f"--head-speed {text}: need STEP > 0, STOP >= START and at most 1000 speeds")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return [round(start + k * step, 10) for k in range(count)]


def add_plan_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "plan", help="plan the shoulder torque for a club and a commanded head speed",
        description="Find the trapezoid shoulder torque (Tmax, Tu) that swings the club at the commanded head "
                    "speed with the impact posture theta_im = 3 pi/2: by the paper's method (fitted lines and five "
                    "trial swings, +/-3 %) or exactly (|e_hv| <= 0.05 %). The club's calibration (~1 s) is done "
                    "once per run and reused for every speed of a series.", allow_abbrev=False)
    p.add_argument("--head-speed", required=True, metavar="MPS",
                   help="commanded head speed Hvs [m/s], or a series START:STOP:STEP (e.g. 33:42:1)")
    add_club_arguments(p)
    g = p.add_argument_group("planner")
    g.add_argument("--method", choices=("paper", "exact"), default="exact",
                   help="the paper's lines-and-five-trials method, or the exact solver (default)")
    g.add_argument("--te", type=_number, metavar="S", help="torque plateau Te [s] (default 0.05)")
    g.add_argument("--tmax-max", type=_number, metavar="NM", help="largest Tmax searched [N m] (default 500)")
    g.add_argument("--tu-min", type=_number, metavar="S", help="shortest Tu searched [s] (default 0.04)")
    g.add_argument("--tu-max", type=_number, metavar="S", help="longest Tu searched [s] (default 0.6)")
    g.add_argument("--trials", metavar="CSV",
                   help="correct the plan from trial swings on the robot: a CSV with the header "
                        "tmax_nm,tu_s,head_speed_mps,theta_im_rad, one row per trial in the order swung (just the "
                        "header: none yet); prints the next torque to try, or that the last trial met the command "
                        "(docs/plan-correction.md). One --head-speed only")
    add_model_arguments(p.add_argument_group("shaft model and integration"), rigid=False)
    out = p.add_argument_group("output")
    out.add_argument("--json", action="store_true",
                     help="print one JSON object (a list of objects for a series) instead of the table")
    out.add_argument("--no-progress", action="store_true", help="no progress bar, even on a terminal")
    out.add_argument("--csv", metavar="PATH", help="write the planned swing's time histories to PATH as CSV "
                                                     "(one speed only)")
    out.add_argument("--out-json", metavar="PATH", help="write the planned swing's summary and the plan to PATH "
                                                          "as JSON (one speed only)")
    p.set_defaults(func=cmd_plan)
    return p


def _plan_row(plan) -> str:
    return (f"{plan.commanded_speed_mps:8.2f} {plan.method:>6s} {plan.status:>16s} {plan.tmax_nm:9.2f} "
            f"{plan.tu_s * 1e3:8.2f} {plan.te_s * 1e3:6.1f} {plan.head_speed_mps:8.3f} {plan.e_hv_percent:+8.3f} "
            f"{plan.theta_im_rad:9.4f} {plan.simulations:6d}")


PLAN_HEADER = (f"{'Hvs':>8s} {'method':>6s} {'status':>16s} {'Tmax':>9s} {'Tu':>8s} {'Te':>6s} {'Hv':>8s} "
               f"{'e_hv':>8s} {'theta_im':>9s} {'swings':>6s}\n"
               f"{'[m/s]':>8s} {'':>6s} {'':>16s} {'[N m]':>9s} {'[ms]':>8s} {'[ms]':>6s} {'[m/s]':>8s} "
               f"{'[%]':>8s} {'[rad]':>9s} {'':>6s}")


def cmd_plan(args: argparse.Namespace) -> int:
    from .planner import PlanBounds, PlanningError, plan

    speeds = parse_speeds(args.head_speed)
    _check_output_path("--csv", args.csv)
    _check_output_path("--out-json", args.out_json)
    if (args.csv is not None or args.out_json is not None) and len(speeds) > 1:
        raise CliError("--csv and --out-json write one planned swing: give one --head-speed")
    robot = robot_from_args(args)
    choice = club_choice_from_args(args, robot)
    club = choice.club
    options = options_from_args(args)
    if options.n_modes == 0:
        raise CliError("--modes 0: the planner needs a flexible shaft (its release is the shaft's zero crossing)")
    bounds_kw = {name: getattr(args, dest) for name, dest in
                 (("tmax_max_nm", "tmax_max"), ("tu_min_s", "tu_min"), ("tu_max_s", "tu_max"))
                 if getattr(args, dest) is not None}
    bounds = PlanBounds(**bounds_kw)
    te = args.te if args.te is not None else 0.050
    announce_compilation()
    if args.trials is not None:   # correct the plan from trial swings on the robot (flexswing.adapt)
        from .adapt import Trial, next_trial

        def read_trials(path: str) -> list:
            """The trials of a CSV file; a bad file is a CliError naming the file and the line."""
            import csv
            header = ("tmax_nm", "tu_s", "head_speed_mps", "theta_im_rad")
            try:
                with open(path, newline="", encoding="utf-8-sig") as f:
                    rows = [(n, r) for n, r in enumerate(csv.reader(f), 1) if any(c.strip() for c in r)]
            except (OSError, UnicodeDecodeError, csv.Error) as exc:
                raise CliError(f"--trials {path}: cannot read the file ({getattr(exc, 'strerror', None) or exc})") from None
            if not rows or tuple(c.strip() for c in rows[0][1]) != header:
                found = f"not {','.join(rows[0][1])!r}" if rows else "the file is empty"
                raise CliError(f"--trials {path}, line {rows[0][0] if rows else 1}: the header must be "
                               f"{','.join(header)} ({found})")
            trials = []
            for line, row in rows[1:]:
                where = f"--trials {path}, line {line} (trial {len(trials) + 1})"
                if len(row) != len(header):
                    raise CliError(f"{where}: {len(row)} columns, expected {len(header)} ({','.join(header)})")
                values = []
                for name, cell in zip(header, row):
                    try:
                        values.append(float(cell))
                    except ValueError:
                        raise CliError(f"{where}: {name} = {cell.strip()!r} is not a number") from None
                    if not math.isfinite(values[-1]):
                        raise CliError(f"{where}: {name} = {cell.strip()!r} is not a finite number")
                try:
                    trials.append(Trial(*values))
                except SpecError as exc:
                    raise CliError(f"{where}: {exc}") from None
            return trials

        if len(speeds) != 1:
            raise CliError("--trials corrects one plan: give one --head-speed, not a series")
        if args.method != "exact":
            raise CliError("--trials corrects the exact plan: drop --method paper")
        trials = read_trials(args.trials)
        try:
            advice = next_trial(club, speeds[0], trials, robot=robot, options=options, te_s=te, bounds=bounds)
        except ImportError as exc:
            print(f"{args.prog}: error: {exc}", file=sys.stderr)
            return 2
        except PlanningError as exc:
            print(f"{args.prog}: cannot plan: {exc}", file=sys.stderr)
            return 1
        if args.json:
            print(json.dumps(_finite_or_none(advice.summary()), indent=2))
            return 0
        mp = advice.model_plan
        print(f"club: EI {club.shaft_ei_nm2:g} N m^2, shaft {club.shaft_mass_kg:g} kg, head {club.head_mass_kg:.4g} kg, "
              f"Ic {club.moment_of_inertia_kgm2:.4g} kg m^2; {options.shaft_model.value} shaft model")
        print(f"model plan for {mp.commanded_speed_mps:g} m/s: Tmax {mp.tmax_nm:.3f} N m, Tu {mp.tu_s * 1e3:.3f} ms, "
              f"Te {mp.te_s * 1e3:.1f} ms (the model: Hv {mp.head_speed_mps:.3f} m/s, theta_im {mp.theta_im_rad:.4f} rad)")
        print(f"trials ({len(advice.trials)}; tolerances: Hv {100 * advice.hv_tolerance:g} %, "
              f"theta_im {advice.theta_tolerance_rad:g} rad):")
        if advice.trials:
            print(f"{'#':>4s} {'Tmax':>9s} {'Tu':>9s} {'Hv':>8s} {'e_hv':>8s} {'theta_im':>9s} {'error':>9s} {'swings':>6s}\n"
                  f"{'':>4s} {'[N m]':>9s} {'[ms]':>9s} {'[m/s]':>8s} {'[%]':>8s} {'[rad]':>9s} {'[rad]':>9s}")
            for k, t in enumerate(advice.trials, 1):
                e_hv, e_th = t.errors(advice.commanded_speed_mps)
                print(f"{k:4d} {t.tmax_nm:9.3f} {t.tu_s * 1e3:9.3f} {t.head_speed_mps:8.3f} {100 * e_hv:+8.3f} "
                      f"{t.theta_im_rad:9.4f} {e_th:+9.4f} {t.swings:6d}")
        tq = advice.torque
        if advice.converged:
            print(f"converged: {advice.message}; keep Tmax {tq.tmax_nm:.3f} N m, Tu {tq.tu_s * 1e3:.3f} ms, "
                  f"Te {tq.te_s * 1e3:.1f} ms")
        else:
            print(f"next trial: Tmax {tq.tmax_nm:.3f} N m, Tu {tq.tu_s * 1e3:.3f} ms, Te {tq.te_s * 1e3:.1f} ms")
            print(f"  {advice.message}")
            print(f"  then add the row {tq.tmax_nm:.3f},{tq.tu_s:.6f},HV,THETA_IM to {args.trials}")
        return 0
    progress = None
    if len(speeds) > 1 and not args.no_progress and sys.stderr.isatty():
        from tqdm import tqdm
        progress = tqdm(total=len(speeds), unit="speed", desc="planning", file=sys.stderr)
    plans, failures = [], []
    for speed in speeds:
        try:
            plans.append(plan(club, speed, robot, method=args.method, te_s=te, bounds=bounds, options=options))
        except ImportError as exc:
            print(f"{args.prog}: error: {exc}", file=sys.stderr)
            return 2
        except PlanningError as exc:
            if len(speeds) == 1:
                print(f"{args.prog}: cannot plan: {exc}", file=sys.stderr)
                return 1
            failures.append((speed, str(exc)))
            plans.append(None)
        if progress is not None:
            progress.update(1)
    if progress is not None:
        progress.close()
    written = _write_planned_swing(args, plans[0] if len(plans) == 1 else None, robot)
    if written is None:
        return 1
    if args.json:
        objs = []
        for speed, pl in zip(speeds, plans):
            objs.append(pl.summary() if pl is not None else
                        {"status": "error", "commanded_speed_mps": speed, "method": args.method,
                         "message": dict(failures)[speed]})
        print(json.dumps(_finite_or_none(objs[0] if len(objs) == 1 else objs), indent=2))
    else:
        if _describes_more(choice):
            print(f"club: {describe_choice(choice)}")
        print(f"club: EI {club.shaft_ei_nm2:g} N m^2, shaft {club.shaft_mass_kg:g} kg, head {club.head_mass_kg:.4g} kg, "
              f"Ic {club.moment_of_inertia_kgm2:.4g} kg m^2; {options.shaft_model.value} shaft model, "
              f"{options.n_modes} modes")
        print(PLAN_HEADER)
        for speed, pl in zip(speeds, plans):
            print(_plan_row(pl) if pl is not None else f"{speed:8.2f} {args.method:>6s} {'error':>16s}  "
                  + dict(failures)[speed])
        if len(plans) == 1 and plans[0] is not None:
            print(plans[0].message)
        for speed, pl in zip(speeds, plans):
            for w in (pl.swing.warnings if pl is not None else ()):
                print(f"warning ({speed:g} m/s): {w}")
        for line in written:
            print(line)
        done = [pl for pl in plans if pl is not None]
        if args.method == "paper" and done:
            cal = done[0].calibration
            print(f"paper's lines over {cal.fit_speed_range_mps[0]:g}-{cal.fit_speed_range_mps[1]:g} m/s: "
                  f"Tmax = {cal.tmax_line.slope:.3f} Hv {cal.tmax_line.intercept:+.2f} N m (R^2 {cal.tmax_line.r_squared:.4f}), "
                  f"Tu = {cal.tu_line.slope * 1e3:.3f} Hv {cal.tu_line.intercept * 1e3:+.1f} ms "
                  f"(R^2 {cal.tu_line.r_squared:.4f}), {cal.tmax_line.n_points} points")
    return 1 if failures else 0


def _write_planned_swing(args: argparse.Namespace, plan, robot) -> list[str] | None:
    """--csv / --out-json of ``plan``: the planned swing with its histories. None when a write failed."""
    if getattr(args, "csv", None) is None and getattr(args, "out_json", None) is None:
        return []
    if plan is None:
        return []
    from .swing import simulate

    swing = plan.swing
    if swing.method != "exact" and swing.stored_histories is None and swing.history_source is None:
        swing = simulate(club=swing.club, torque=plan.torque, robot=robot, release=swing.release,
                         options=swing.options)   # the planner keeps events only: the same swing, with histories
    written = []
    try:
        if args.csv is not None:
            swing.to_csv(args.csv)
            written.append(f"histories of the planned swing written to {args.csv}")
        if args.out_json is not None:
            data = {"plan": plan.summary(), "swing": swing.summary()}
            from .files import atomic_write
            atomic_write(args.out_json, json.dumps(_finite_or_none(data), indent=2, allow_nan=False) + "\n")
            written.append(f"plan and swing written to {args.out_json}")
    except OSError as exc:
        print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
        return None
    return written


def add_reproduce_parser(subparsers) -> argparse.ArgumentParser:
    from .study.cli_reproduce import add_reproduce_parser as add
    return add(subparsers)


def add_club_parser(subparsers) -> argparse.ArgumentParser:
    from .cli_clubs import add_club_parser as add
    return add(subparsers)


def add_compare_parser(subparsers) -> argparse.ArgumentParser:
    from .cli_clubs import add_compare_parser as add
    return add(subparsers)


def add_identify_parser(subparsers) -> argparse.ArgumentParser:
    from .cli_identify import add_identify_parser as add
    return add(subparsers)


def add_sweep_parser(subparsers) -> argparse.ArgumentParser:
    from .cli_sweep import add_sweep_parser as add
    return add(subparsers)


# Registration functions, in the order the subcommands are listed by --help.
SUBCOMMANDS: list[Callable] = [add_simulate_parser, add_plan_parser, add_club_parser, add_compare_parser,
                               add_identify_parser, add_sweep_parser, add_reproduce_parser]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, allow_abbrev=False,
                     description="Simulate a golf swing robot with a flexible shaft (Suzuki & Inooka).")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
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


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 output failure, 2 bad usage)."""
    parser = build_parser()
    argv = _join_negative_values(sys.argv[1:] if argv is None else list(argv))
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and argparse errors
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    try:
        return int(args.func(args))
    except SpecError as exc:
        print(f"{args.prog}: error: {spec_error_text(exc, args)}", file=sys.stderr)
        return 2
    except CliError as exc:
        print(f"{args.prog}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{args.prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``| head``): stop quietly, as Unix tools do
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
