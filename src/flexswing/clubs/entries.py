"""A club from what the user entered: flags, a club file or a preset, in fitting units or SI.

One mapping of *entries* (the keys are the command-line flags' names with underscores,
the same keys a TOML club file uses: docs/clubs.md) to the club the robot swings. Any
fitting-unit key (``length_in``, ``head_g``, ``cpm``, ``swingweight``, ...) makes it a
club entered in fitting units, solved by :func:`flexswing.clubs.fitting.solve_club` and held by
the robot where its grip part ends; SI keys alone (``ei``, ``shaft_mass``, ``head_mass``,
``ic``, a ``shaft_profile`` on its own) give today's :class:`~flexswing.core.specs.Club`, its
flexible shaft starting at the clamp (the paper's convention).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Mapping

from flexswing.clubs.fitting import (ClubBuild, ClubMeasurements, FittedClub, FittingError, FrequencyMeasurement,
                                     DEFAULT_CLAMP_M,
                                     DEFAULT_GRIP_LENGTH_M, build_from_club, clamped_frequency_hz, robot_club,
                                     solve_club)
from flexswing.common.errors import check_number as _check
from flexswing.core.specs import Club, Robot, ShaftProfile, SpecError
from flexswing.clubs.units import GRAM_KG, INCH_M, SWINGWEIGHT_SCALE, gin_from_swingweight, kgm_from_gin


@dataclass(frozen=True)
class ClubEntry:
    """One club entry, the one place it is written: its key, what it is, its file text and its flag.

    ``key`` is the TOML key, the catalog column and the flag's name with underscores.
    ``kind``: ``fitting`` (a fitting-unit quantity: any makes the club one solved in
    fitting units), ``reading`` (how a frequency is read), ``profile`` (the station table),
    ``si`` (the paper's SI club) or ``meta``. ``file_text`` describes the key in a club file
    (None: not a file key). ``help`` and ``metavar`` make its flag (no help: no flag of its
    own); ``{default:g}`` in ``help`` is ``default``, the value an unset entry takes (read
    from where it is defined).
    ``limits`` (low, high, unit; ``low_open``: the low end excluded) is the range an entry
    in fitting units is checked against (SI entries alone: the specs check them).
    ``spec_fields`` are the SpecError fields the entry sets, so an error names its flag and
    catalog column. Entries with the same ``fixes`` give the same unknown (one given on top
    of a club file replaces the file's others); flags with the same ``one_of`` exclude one
    another; ``part`` orders the SI flags (the shaft's before the head's).
    """

    key: str
    kind: str
    file_text: str | None
    help: str = ""
    metavar: str = ""
    text: bool = False
    default: float | None = None
    limits: tuple[float, float, str] | None = None
    low_open: bool = False
    spec_fields: tuple[str, ...] = ()
    fixes: str = ""
    one_of: str = ""
    part: str = ""
    looks_like: tuple[float, float, str, float] | None = None

    def unit_hint(self, value: Any) -> str:
        """'; 1.143 looks like metres: 45 in?' when a value lies where another unit's would, else ''."""
        if self.looks_like is None or isinstance(value, bool) or not isinstance(value, (int, float)):
            return ""
        low, high, other, to_own = self.looks_like
        if not low <= value <= high:
            return ""
        own = self.limits[2] if self.limits else ""
        return f"; {value:g} looks like {other}: {value * to_own:.4g} {own}?"

    @property
    def flag(self) -> str:
        return flag(self.key)


ENTRIES = (
    ClubEntry("length_in", "fitting", "club length, butt to head centre [in]",
              "club length, butt to the head's centre [in]", "IN", fixes="length",
              limits=(0.0, 120.0, "in"), low_open=True,
              looks_like=(0.3, 3.0, "metres", 1.0 / INCH_M)),
    ClubEntry("shaft_length_in", "fitting", "shaft length [in]", "shaft length, butt to tip [in]", "IN",
              fixes="length", limits=(0.0, 118.0, "in"), low_open=True,
              looks_like=(0.3, 3.0, "metres", 1.0 / INCH_M)),
    ClubEntry("head_g", "fitting", "head mass [g]", "head mass [g]", "G", fixes="head",
              limits=(0.0, 5000.0, "g"),
              looks_like=(0.05, 1.0, "kilograms", 1.0 / GRAM_KG)),
    ClubEntry("shaft_g", "fitting", "shaft mass [g]", "shaft mass [g]", "G", fixes="shaft mass",
              limits=(0.0, 5000.0, "g"), low_open=True,
              looks_like=(0.01, 1.0, "kilograms", 1.0 / GRAM_KG)),
    ClubEntry("grip_g", "fitting", "grip mass [g]", "grip mass [g], spread over the grip's length", "G",
              limits=(0.0, 1000.0, "g"),
              looks_like=(0.01, 0.2, "kilograms", 1.0 / GRAM_KG)),
    ClubEntry("grip_length_in", "fitting", "grip length [in]", "grip length from the butt [in] (default {default:g})",
              "IN", default=DEFAULT_GRIP_LENGTH_M / INCH_M, limits=(0.0, 40.0, "in"), low_open=True,
              looks_like=(0.1, 0.5, "metres", 1.0 / INCH_M)),
    ClubEntry("cpm", "fitting", "frequency [cycles per minute]",
              "frequency [cycles/min] in a frequency analyzer: sets the shaft's EI through the exact eigenproblem",
              "CPM", spec_fields=("frequency_cpm",), fixes="stiffness", limits=(30.0, 3000.0, "cpm"),
              looks_like=(2.0, 29.0, "Hz", 60.0)),
    ClubEntry("clamp_in", "reading", "frequency analyzer's clamp from the butt [in]",
              "the analyzer's clamp length from the butt [in] (default {default:g})", "IN",
              default=DEFAULT_CLAMP_M / INCH_M, spec_fields=("clamp_m",), limits=(0.0, 20.0, "in"),
              looks_like=(0.05, 0.5, "metres", 1.0 / INCH_M)),
    ClubEntry("tip_weight_g", "reading", "tip weight of a raw-shaft frequency [g] (absent: the club with its head)",
              "the cpm is the raw shaft's with this tip weight [g] (default: the whole club, head on)", "G",
              spec_fields=("tip_weight_kg",), limits=(0.0, 2000.0, "g")),
    ClubEntry("swingweight", "fitting", "swingweight, a string such as 'D2' or 'D2.5'",
              "swingweight on the Lorythmic scale (14 in fulcrum), e.g. D2", "SW", text=True, fixes="head"),
    ClubEntry("moi_kgcm2", "fitting", "MOI about the butt [kg cm^2]", "moment of inertia about the butt [kg cm^2]",
              "KGCM2", fixes="head",
              limits=(100.0, 100000.0, "kg cm^2")),   # a club about its butt: 2,000 to 4,000
    ClubEntry("shaft_profile", "profile", "a profile CSV, its path relative to the club file",
              "the shaft's EI and mass per length as a CSV station table, units in the header "
              "(x [in], EI [N m^2], mass [g/in], ...; docs/clubs.md)", "PATH", text=True, part="shaft"),
    ClubEntry("ei", "si", "shaft EI [N m^2]", "shaft bending stiffness EI [N m^2] (default {default:g})", "NM2",
              default=Club.shaft_ei_nm2, spec_fields=("Club.shaft_ei_nm2",), fixes="stiffness", part="shaft",
              limits=(0.0, 1.0e5, "N m^2"), low_open=True),
    ClubEntry("shaft_mass", "si", "shaft mass [kg]", "shaft mass M3 [kg] (default {default:g})", "KG",
              default=Club.shaft_mass_kg, spec_fields=("Club.shaft_mass_kg",), fixes="shaft mass", part="shaft",
              limits=(0.0, 5.0, "kg"), low_open=True,
              looks_like=(20.0, 1000.0, "grams", GRAM_KG)),
    ClubEntry("head_mass", "si", "head mass [kg]", "head mass Mp [kg] (default {default:g})", "KG",
              default=Club.head_mass_kg, spec_fields=("Club.head_mass_kg",), fixes="head", one_of="head", part="head",
              limits=(0.0, 5.0, "kg"),
              looks_like=(50.0, 1000.0, "grams", GRAM_KG)),
    ClubEntry("ic", "si", "club moment of inertia about the clamp [kg m^2]",
              "club moment of inertia Ic about the shaft's grip end [kg m^2]; the (solid-sphere) head mass is "
              "solved for. Instead of --head-mass", "KGM2", spec_fields=("Club.moment_of_inertia_kgm2",),
              fixes="head", one_of="head", part="head"),
    ClubEntry("head_inertia", "si", "head's own inertia [kg m^2]",
              "the head's own moment of inertia about its centre [kg m^2] (default: a solid sphere, 2/5 Mp Rp^2)",
              "KGM2", spec_fields=("Club.head_inertia_kgm2",), part="head", limits=(0.0, 1.0, "kg m^2")),
    ClubEntry("head_radius", "si", "head radius [m]",
              "head radius Rp [m]: the head's centre lies Rp beyond the shaft tip (default {default:g})", "M",
              default=Club.head_radius_m, spec_fields=("Club.head_radius_m",), part="head",
              limits=(0.0, 0.5, "m")),
    ClubEntry("shaft_length", "si", "shaft length [m]", "flexible shaft length L3 [m] (default {default:g})", "M",
              default=Club.shaft_length_m, spec_fields=("Club.shaft_length_m",), fixes="length", part="shaft",
              limits=(0.0, 3.0, "m"), low_open=True,
              looks_like=(10.0, 120.0, "inches", INCH_M)),
    ClubEntry("name", "meta", "the club's name", text=True),
    ClubEntry("source", "meta", "where its numbers come from", text=True),
    ClubEntry("description", "meta", "what the club is", text=True),
    ClubEntry("profile_warnings", "meta", None),   # a profile's warnings, found again when its CSV is read
)
"""Every club entry, in the order club files, catalogs and error messages list them."""


def entries_of(*kinds: str) -> tuple[ClubEntry, ...]:
    """The entries of the given kinds, in table order."""
    return tuple(e for e in ENTRIES if e.kind in kinds)


def _keys(*kinds: str) -> tuple[str, ...]:
    return tuple(e.key for e in entries_of(*kinds))


FITTING_KEYS = _keys("fitting")
READING_KEYS = _keys("reading")    # how a frequency is read; with no cpm, how it is reported
SI_KEYS = _keys("si") + _keys("profile")
META_KEYS = _keys("meta")
CLUB_KEYS = FITTING_KEYS + READING_KEYS + SI_KEYS + META_KEYS

# Entries that fix the same unknown: an entry given on top of a preset or club file
# replaces the file's entries of its group (a preset's cpm gives way to --ei).
GROUPS = tuple(tuple(e.key for e in ENTRIES if e.fixes == unknown)
               for unknown in dict.fromkeys(e.fixes for e in ENTRIES if e.fixes))


class EntryError(ValueError):
    """Club entries that contradict each other (two ways to give one quantity, a flag that does not apply)."""


def flag(key: str) -> str:
    return "--" + key.replace("_", "-")


def merge_entries(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """A club file's or preset's entries with the user's on top; an override drops the base's group."""
    merged = {k: v for k, v in base.items() if v is not None}
    given = {k: v for k, v in override.items() if v is not None}
    for group in GROUPS:
        if any(k in given for k in group):
            for k in group:
                merged.pop(k, None)
    if "cpm" in given:
        for k in READING_KEYS:
            merged.pop(k, None)
    if "shaft_profile" in given:
        for k in ("ei", "shaft_mass"):
            merged.pop(k, None)
    merged.update(given)
    return merged


@dataclass(frozen=True)
class ClubChoice:
    """The club the entries describe: in the robot (``club``), as built (``build``), and how it was found."""

    club: Club
    build: ClubBuild
    fitted: FittedClub | None = None          # None: given in SI (no solve)
    reading: FrequencyMeasurement | None = None   # how the cpm is read and reported
    name: str = ""
    source: str = ""
    warnings: tuple[str, ...] = field(default=())

    @property
    def fitting_units(self) -> bool:
        return self.fitted is not None


def _one(entries: Mapping[str, Any], keys: tuple[str, ...]) -> str | None:
    given = [k for k in keys if entries.get(k) is not None]
    if len(given) > 1:
        raise EntryError(f"{flag(given[0])} and {flag(given[1])} both give the same quantity: give one")
    return given[0] if given else None


def _num(entries: Mapping[str, Any], key: str) -> float | None:
    """The entry's value checked against its row's limits, or None when it is not given."""
    value = entries.get(key)
    if value is None:
        return None
    low, high, unit = _LIMITS[key].limits
    return _check(key, value, low, high, low_open=_LIMITS[key].low_open, unit=unit)


_BY_KEY = {e.key: e for e in ENTRIES}
# A SpecError's field -> the entry that gives it; and the unknown a derived value of that field comes from.
_FIELD_KEY = {field: e.key for e in ENTRIES for field in (e.key,) + e.spec_fields}
_DERIVED_FROM = {"clamp_m": "length", "ClubBuild.clamp_in_robot_m": "length", "ClubBuild.grip_length_m": "length"}


def _same(a: Any, b: Any) -> bool:
    """Whether a SpecError's value is the entry's own (not a value derived or converted from it)."""
    try:
        return a == b or float(b) == a or (math.isnan(a) and math.isnan(float(b)))
    except (TypeError, ValueError):
        return False


def _named(key: str, e: Mapping[str, Any], names: Mapping[str, str]) -> str:
    value = e[key]
    shown = value if isinstance(value, str) else (f"{value:g}" if isinstance(value, (int, float)) else "")
    where = names.get(key)
    if where:
        return f"{where} = {shown}" if shown else where
    return f"{flag(key)} {shown}".rstrip()


def _unit_hints(e: Mapping[str, Any]) -> str:
    return "".join(_BY_KEY[k].unit_hint(v) for k, v in e.items() if k in _BY_KEY)


def _blamed(exc: SpecError, e: Mapping[str, Any], names: Mapping[str, str]) -> Exception:
    """A SpecError of the club the entries built, blamed on what the user entered.

    An entry the user gave keeps its own error (named as ``names`` has it, with a unit hint);
    a value the club derived (an EI from a cpm, a shaft too short for the analyzer's clamp) is
    a FittingError naming the entries it came from, never the default of an entry not given.
    """
    key = _FIELD_KEY.get(exc.field_name)
    if key is not None and key in e and _same(exc.value, e[key]):
        return SpecError(names.get(key, exc.field_name), exc.value, exc.allowed + _BY_KEY[key].unit_hint(e[key]))
    entry = _BY_KEY.get(key) if key else None
    unknown = _DERIVED_FROM.get(exc.field_name, entry.fixes if entry else "")
    culprits = [k for k in e if k in _BY_KEY and (k == key or unknown and _BY_KEY[k].fixes == unknown)]
    if unknown == "stiffness":
        culprits += [k for k in READING_KEYS + ("shaft_profile",) if k in e]
    if not culprits:
        culprits = [k for k in e if k in _BY_KEY and _BY_KEY[k].kind != "meta"]
    what = re.sub(r"\s*\[.*?\]", "", entry.file_text or entry.key) if entry else exc.field_name
    if entry is not None and entry.default is not None and entry.kind != "si" and key not in e:
        what += f" ({flag(key)}, not given: {entry.default:g} {entry.limits[2] if entry.limits else ''})".replace(" )", ")")
    value = f"{exc.value:.6g}" if isinstance(exc.value, float) else repr(exc.value)
    given = ", ".join(_named(k, e, names) for k in culprits) or "the defaults"
    verb = "gives" if len(culprits) == 1 else "give"
    return FittingError(f"{given} {verb} a club whose {what} would be {value}, out of the allowed {exc.allowed}"
                        + _unit_hints(e))


_LIMITS = {e.key: e for e in ENTRIES if e.limits is not None}
# A quantity solve_club took from the generic driver (FittingError.defaults) -> the entry that gives it.
_DEFAULTED_KEY = {"shaft length": "length_in", "shaft mass": "shaft_g", "grip mass": "grip_g", "head mass": "head_g",
                  "EI": "cpm"}


def club_from_entries(entries: Mapping[str, Any], robot: Robot | None = None, *,
                      names: Mapping[str, str] | None = None) -> ClubChoice:
    """The club of a set of entries (see the module docstring). Raises SpecError, EntryError or FittingError.

    ``names`` says, by key, where an entry came from (``"F.toml, key 'cpm'"``); an entry not
    in it is the user's flag (a SpecError keeps the field, which the CLI maps to the flag).
    An error is blamed on what was entered: a bad entry is a SpecError under its name, with
    a unit hint where its value looks like another unit's (``--length-in 1.143``: metres); a
    value the club derived out of range (an EI from ``--cpm 30``) is a FittingError naming the
    entries it came from, never an entry that was not given.
    """
    robot = Robot() if robot is None else robot
    unknown = sorted(set(entries) - set(CLUB_KEYS))
    if unknown:
        raise EntryError(f"unknown club entry {unknown[0]!r}: use one of " + ", ".join(CLUB_KEYS))
    e = {k: v for k, v in entries.items() if v is not None}
    names = dict(names or {})
    try:
        return _club_of(e, robot)
    except SpecError as exc:
        raise _blamed(exc, e, names) from None
    except FittingError as exc:
        hints = _unit_hints(e)
        given = [flag(_DEFAULTED_KEY[d]) for d in exc.defaults if d in _DEFAULTED_KEY]
        entries_text = f" (enter the club's own: {', '.join(given)})" if given else ""
        if (hints and hints not in str(exc)) or entries_text:
            raise FittingError(f"{exc}{entries_text}{hints if hints not in str(exc) else ''}", exc.defaults) from None
        raise


def _club_of(e: Mapping[str, Any], robot: Robot) -> ClubChoice:
    for group in (("head_g", "head_mass"), ("shaft_g", "shaft_mass"), ("length_in", "shaft_length_in", "shaft_length")):
        _one(e, group)
    profile = e.get("shaft_profile")
    if profile is not None and not isinstance(profile, ShaftProfile):
        raise EntryError("shaft_profile must be a ShaftProfile (read the CSV with flexswing.clubs.files.read_profile_csv)")
    # a profile read from a CSV brings its warnings, each with its file and line; the same stations
    # found again on the table would say each one twice
    warnings = tuple(e.get("profile_warnings") or (profile.implausible_stations() if profile else ()))
    clamp_in = _num(e, "clamp_in")
    tip_g = _num(e, "tip_weight_g")
    reading = None
    if clamp_in is not None or tip_g is not None:
        reading_cpm = _num(e, "cpm") or 100.0
        reading = FrequencyMeasurement(reading_cpm, DEFAULT_CLAMP_M if clamp_in is None else clamp_in * INCH_M,
                                       None if tip_g is None else tip_g * GRAM_KG)
    meta = dict(name=str(e.get("name", "")), source=str(e.get("source", "")))
    if not any(k in e for k in FITTING_KEYS):
        club = _si_club(e, profile)
        if e.get("ic") is not None and not 0.1 <= club.head_mass_kg <= 0.35:
            warnings += (f"--ic {e['ic']:g} implies a {club.head_mass_kg * 1e3:.0f} g head (a solid sphere on "
                         f"this shaft); club heads weigh 180 to 320 g",)
        return ClubChoice(club=club, build=build_from_club(club).replace(name=meta["name"]), reading=reading,
                          warnings=warnings, **meta)
    if e.get("ic") is not None:
        raise EntryError("--ic is the paper's club inertia about the shaft's grip end (SI clubs); a club in fitting "
                         "units gives its MOI about the butt: --moi-kgcm2")
    sw = e.get("swingweight")
    if sw is not None:
        try:
            sw_moment = kgm_from_gin(gin_from_swingweight(sw))
        except ValueError as exc:
            raise SpecError("swingweight", sw, SWINGWEIGHT_SCALE) from exc
    else:
        sw_moment = None
    head_g = _num(e, "head_g")
    shaft_g = _num(e, "shaft_g")
    length_in = _num(e, "length_in")
    shaft_length_in = _num(e, "shaft_length_in")
    moi = _num(e, "moi_kgcm2")
    grip_length_in = _num(e, "grip_length_in")
    meas = ClubMeasurements(
        length_m=None if length_in is None else length_in * INCH_M,
        shaft_length_m=(shaft_length_in * INCH_M if shaft_length_in is not None
                        else _num(e, "shaft_length")),
        head_mass_kg=head_g * GRAM_KG if head_g is not None else _num(e, "head_mass"),
        shaft_mass_kg=shaft_g * GRAM_KG if shaft_g is not None else _num(e, "shaft_mass"),
        grip_mass_kg=None if e.get("grip_g") is None else _num(e, "grip_g") * GRAM_KG,
        frequency=(None if e.get("cpm") is None else
                   FrequencyMeasurement(_num(e, "cpm"),
                                        DEFAULT_CLAMP_M if clamp_in is None else clamp_in * INCH_M,
                                        None if tip_g is None else tip_g * GRAM_KG)),
        swingweight_moment_kgm=sw_moment,
        moi_butt_kgm2=None if moi is None else moi * 1e-4,
        shaft_ei_nm2=_num(e, "ei"),
        shaft_profile=profile,
        head_radius_m=_num(e, "head_radius"),
        head_inertia_kgm2=_num(e, "head_inertia"),
        grip_length_m=None if grip_length_in is None else grip_length_in * INCH_M,
        name=meta["name"],
    )
    fitted = solve_club(meas)
    return ClubChoice(club=robot_club(fitted.build, robot), build=fitted.build, fitted=fitted,
                      reading=reading or meas.frequency, warnings=warnings, **meta)


def saved_entries(choice: ClubChoice) -> dict[str, Any]:
    """The entries that give ``choice`` back: the same club in the robot (every frequency, Ic, plan).

    What ``flexswing club --save`` writes. A club entered in SI (the paper's convention: the
    shaft flexible from the clamp) is written in its SI keys (``ei``, ``shaft_mass``,
    ``shaft_length`` or its ``shaft_profile``, ``head_mass``, ...): in fitting units it would
    load as a club the robot holds at its grip part, a different club. A club entered in
    fitting units is written in fitting units (its cpm, or its shaft's profile). How its
    frequency is read (``clamp_in``, ``tip_weight_g``) is kept either way.
    """
    build, club, reading = choice.build, choice.club, choice.reading
    entries: dict[str, Any] = {"name": choice.name or "club", "source": choice.source or "written by flexswing club"}
    if not choice.fitting_units:
        if club.shaft_profile is not None:
            entries["shaft_profile"] = club.shaft_profile
        else:
            entries.update(ei=club.shaft_ei_nm2, shaft_mass=club.shaft_mass_kg, shaft_length=club.shaft_length_m)
        entries.update(head_mass=club.head_mass_kg, head_radius=club.head_radius_m,
                       head_inertia=club.head_inertia_kgm2)
        if reading is not None:
            entries["clamp_in"] = reading.clamp_m / INCH_M
            if reading.tip_weight_kg is not None:
                entries["tip_weight_g"] = reading.tip_weight_kg / GRAM_KG
        return entries
    entries.update(length_in=build.length_m / INCH_M, head_g=build.head_mass_kg / GRAM_KG,
                   grip_g=build.grip_mass_kg / GRAM_KG, grip_length_in=build.grip_length_m / INCH_M,
                   head_radius=build.head_radius_m, head_inertia=build.head_inertia_kgm2)
    if build.shaft.is_uniform:
        clamp = reading.clamp_m if reading is not None else DEFAULT_CLAMP_M
        tip = reading.tip_weight_kg if reading is not None else None
        entries.update(shaft_g=build.shaft_mass_kg / GRAM_KG, cpm=60.0 * clamped_frequency_hz(build, clamp, tip),
                       clamp_in=clamp / INCH_M)
        if tip is not None:
            entries["tip_weight_g"] = tip / GRAM_KG
    else:
        entries["shaft_profile"] = build.shaft
        if reading is not None:
            entries["clamp_in"] = reading.clamp_m / INCH_M
            if reading.tip_weight_kg is not None:
                entries["tip_weight_g"] = reading.tip_weight_kg / GRAM_KG
    return entries


def _si_club(e: Mapping[str, Any], profile: ShaftProfile | None) -> Club:
    """Today's SI club: --ei, --shaft-mass, --head-mass or --ic, or a shaft profile on its own."""
    kw: dict[str, Any] = {}
    if profile is not None:
        if e.get("ei") is not None or e.get("shaft_mass") is not None or e.get("shaft_length") is not None:
            raise EntryError("--shaft-profile gives the shaft's EI, mass and length: drop --ei, --shaft-mass and "
                             "--shaft-length, or give fitting units (--cpm, --shaft-g) to scale the profile")
        kw["shaft_profile"] = profile
    for key, name in (("ei", "shaft_ei_nm2"), ("shaft_mass", "shaft_mass_kg"), ("head_radius", "head_radius_m"),
                      ("shaft_length", "shaft_length_m")):
        if e.get(key) is not None:
            kw[name] = e[key]
    if e.get("head_inertia") is not None:
        if e.get("ic") is not None:
            raise EntryError("--ic solves the head mass for a solid-sphere head: give --head-mass with --head-inertia")
        kw["head_inertia_kgm2"] = e["head_inertia"]
    if e.get("ic") is not None:
        if e.get("head_mass") is not None:
            raise EntryError("--head-mass and --ic both give the head: give one")
        if profile is not None:
            raise EntryError("--ic with --shaft-profile: give the head mass (--head-mass)")
        shaft = Club(**kw)  # checks --ei and --shaft-mass first, so their errors name them
        return Club.from_moment_of_inertia(e["ic"], shaft_mass_kg=shaft.shaft_mass_kg,
                                           shaft_ei_nm2=shaft.shaft_ei_nm2, shaft_length_m=shaft.shaft_length_m,
                                           head_radius_m=shaft.head_radius_m)
    if e.get("head_mass") is not None:
        kw["head_mass_kg"] = e["head_mass"]
    return Club(**kw)


__all__ = ["ClubChoice", "ClubEntry", "ENTRIES", "EntryError", "club_from_entries", "entries_of", "merge_entries",
           "saved_entries",
           "FITTING_KEYS", "SI_KEYS", "CLUB_KEYS", "READING_KEYS", "flag"]
