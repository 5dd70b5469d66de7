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

from dataclasses import dataclass, field
from typing import Any, Mapping

from flexswing.clubs.fitting import (ClubBuild, ClubMeasurements, FittedClub, FrequencyMeasurement, DEFAULT_CLAMP_M,
                                     build_from_club, robot_club, solve_club)
from flexswing.common.errors import check_number as _check
from flexswing.core.specs import Club, Robot, ShaftProfile, SpecError
from flexswing.clubs.units import GRAM_KG, INCH_M, gin_from_swingweight, kgm_from_gin

FITTING_KEYS = ("length_in", "shaft_length_in", "head_g", "shaft_g", "grip_g", "grip_length_in", "cpm",
                "swingweight", "moi_kgcm2")
READING_KEYS = ("clamp_in", "tip_weight_g")    # how a frequency is read; with no cpm, how it is reported
SI_KEYS = ("ei", "shaft_mass", "head_mass", "ic", "head_inertia", "head_radius", "shaft_length", "shaft_profile")
META_KEYS = ("name", "source", "description", "profile_warnings")
CLUB_KEYS = FITTING_KEYS + READING_KEYS + SI_KEYS + META_KEYS

# Entries that fix the same unknown: an entry given on top of a preset or club file
# replaces the file's entries of its group (a preset's cpm gives way to --ei).
GROUPS = (
    ("length_in", "shaft_length_in", "shaft_length"),
    ("head_g", "head_mass", "swingweight", "moi_kgcm2", "ic"),
    ("shaft_g", "shaft_mass"),
    ("cpm", "ei"),
)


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


def _num(entries, key, low, high, unit, low_open=False) -> float | None:
    value = entries.get(key)
    if value is None:
        return None
    return _check(key, value, low, high, low_open=low_open, unit=unit)


def club_from_entries(entries: Mapping[str, Any], robot: Robot | None = None) -> ClubChoice:
    """The club of a set of entries (see the module docstring). Raises SpecError, EntryError or FittingError."""
    robot = Robot() if robot is None else robot
    unknown = sorted(set(entries) - set(CLUB_KEYS))
    if unknown:
        raise EntryError(f"unknown club entry {unknown[0]!r}: use one of " + ", ".join(CLUB_KEYS))
    e = {k: v for k, v in entries.items() if v is not None}
    for group in (("head_g", "head_mass"), ("shaft_g", "shaft_mass"), ("length_in", "shaft_length_in", "shaft_length")):
        _one(e, group)
    profile = e.get("shaft_profile")
    if profile is not None and not isinstance(profile, ShaftProfile):
        raise EntryError("shaft_profile must be a ShaftProfile (read the CSV with flexswing.clubs.files.read_profile_csv)")
    warnings = tuple(e.get("profile_warnings", ())) + (tuple(profile.implausible_stations()) if profile else ())
    clamp_in = _num(e, "clamp_in", 0.0, 20.0, "in")
    tip_g = _num(e, "tip_weight_g", 0.0, 2000.0, "g")
    reading = None
    if clamp_in is not None or tip_g is not None:
        reading_cpm = _num(e, "cpm", 30.0, 3000.0, "cpm") or 100.0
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
            raise SpecError("swingweight", sw, "a letter A to G and a digit 0 to 9 (D2, C9.5)") from exc
    else:
        sw_moment = None
    head_g = _num(e, "head_g", 0.0, 5000.0, "g")
    shaft_g = _num(e, "shaft_g", 0.0, 5000.0, "g", low_open=True)
    length_in = _num(e, "length_in", 0.0, 120.0, "in", low_open=True)
    shaft_length_in = _num(e, "shaft_length_in", 0.0, 118.0, "in", low_open=True)
    moi = _num(e, "moi_kgcm2", 100.0, 100000.0, "kg cm^2")   # a club about its butt: 2,000 to 4,000
    grip_length_in = _num(e, "grip_length_in", 0.0, 40.0, "in", low_open=True)
    meas = ClubMeasurements(
        length_m=None if length_in is None else length_in * INCH_M,
        shaft_length_m=(shaft_length_in * INCH_M if shaft_length_in is not None
                        else _num(e, "shaft_length", 0.0, 3.0, "m", low_open=True)),
        head_mass_kg=head_g * GRAM_KG if head_g is not None else _num(e, "head_mass", 0.0, 5.0, "kg"),
        shaft_mass_kg=shaft_g * GRAM_KG if shaft_g is not None else _num(e, "shaft_mass", 0.0, 5.0, "kg",
                                                                          low_open=True),
        grip_mass_kg=None if e.get("grip_g") is None else _num(e, "grip_g", 0.0, 1000.0, "g") * GRAM_KG,
        frequency=(None if e.get("cpm") is None else
                   FrequencyMeasurement(_num(e, "cpm", 30.0, 3000.0, "cpm"),
                                        DEFAULT_CLAMP_M if clamp_in is None else clamp_in * INCH_M,
                                        None if tip_g is None else tip_g * GRAM_KG)),
        swingweight_moment_kgm=sw_moment,
        moi_butt_kgm2=None if moi is None else moi * 1e-4,
        shaft_ei_nm2=_num(e, "ei", 0.0, 1.0e5, "N m^2", low_open=True),
        shaft_profile=profile,
        head_radius_m=_num(e, "head_radius", 0.0, 0.5, "m"),
        head_inertia_kgm2=_num(e, "head_inertia", 0.0, 1.0, "kg m^2"),
        grip_length_m=None if grip_length_in is None else grip_length_in * INCH_M,
        name=meta["name"],
    )
    fitted = solve_club(meas)
    return ClubChoice(club=robot_club(fitted.build, robot), build=fitted.build, fitted=fitted,
                      reading=reading or meas.frequency, warnings=warnings, **meta)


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


__all__ = ["ClubChoice", "EntryError", "club_from_entries", "merge_entries", "FITTING_KEYS", "SI_KEYS", "CLUB_KEYS",
           "READING_KEYS", "flag"]
