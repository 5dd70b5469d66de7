"""Clubs as a club builder describes them, the fitting-shop quantities, and the club in the robot.

A :class:`ClubBuild` is a whole club with x measured from the butt: the shaft as a
station table (:class:`~flexswing.core.specs.ShaftProfile`), a grip of some mass spread
evenly over its length from the butt, and the head (a sphere of radius Rp whose centre
lies Rp beyond the shaft tip). The club's length is measured from the butt to the head's
centre. Everything here is SI; :mod:`flexswing.clubs.units` converts at the edges.

Fitting-shop quantities, each computed from the club's own mass and stiffness
distribution (docs/clubs.md):

- frequency: the first natural frequency of the club clamped rigidly at ``clamp_m`` from
  the butt (default 5 in), as a frequency analyzer reads it: the whole club with its head
  on, or the raw shaft with a tip weight (a point mass at the tip). The exact
  eigenproblem: the closed form for a uniform piece, finite elements otherwise;
- swingweight: the moment about a fulcrum 14 in from the butt (Lorythmic scale);
- MOI about the butt, balance point (distance of the centre of mass from the butt), total mass.

In the robot (:func:`robot_club`) the club is held rigidly up to a clamp point and is
flexible beyond it. For a club entered in fitting units the clamp is where the robot's
grip part ends on the club: the butt sits at the wrist joint, so the clamp is
``robot.grip_length_m`` from the butt and the club's first 0.1 m rides rigidly with the
grip part. A shaft given on its own (:func:`build_from_club`) keeps the paper's
convention: the clamp at x = 0.

:func:`solve_club` is the inverse: a club from whatever a builder measured (length,
masses, frequency, swingweight, MOI), by least squares when the measurements over-determine
it, with an error naming the measurements that disagree.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from flexswing.core.modes import Head, UniformShaft, shaft_shapes
from flexswing.common.errors import check_instance, check_number as _check
from flexswing.core.specs import Club, Robot, ShaftProfile, SpecError, sphere_inertia_kgm2
from flexswing.clubs.units import (GRAM_KG, INCH_M, SWINGWEIGHT_FULCRUM_M, gin_from_kgm, kgm_from_gin,
                                   swingweight_label)

DEFAULT_CLAMP_M = 5.0 * INCH_M           # a frequency analyzer's clamp, from the butt
DEFAULT_GRIP_LENGTH_M = 10.5 * INCH_M    # a standard grip's length
ROBOT_CLAMP = None                       # ClubBuild.clamp_in_robot_m: at the robot's grip length


class FittingError(ValueError):
    """A club's measurements cannot be met: they disagree, or no club has them.

    ``defaults``: the quantities not entered that took the generic driver's value (``"grip
    mass"``, ``"shaft mass"``, ... as :attr:`FittedClub.fixed_by` names them) where the
    disagreement rests on them too: the message names them, and a layer that knows its
    flags can name those.
    """

    def __init__(self, message: str, defaults: tuple[str, ...] = ()):
        super().__init__(message)
        self.defaults = tuple(defaults)

    def __reduce__(self):   # picklable whole, as SpecError
        return type(self), (str(self), self.defaults)


def _inconsistent(message: str, fixed: dict[str, str]) -> FittingError:
    """A FittingError for measurements that disagree, naming the inputs that were defaults (not entered)."""
    defaults = tuple(k for k, v in fixed.items() if v.startswith("default"))
    if defaults:
        message += ("; not entered, so the generic driver's: "
                    + ", ".join(f"{k} {fixed[k].removeprefix('default').strip(' ()')}" for k in defaults))
    return FittingError(message, defaults)


@dataclass(frozen=True)
class ClubBuild:
    """A whole club, x from the butt (SI): shaft table, grip, head, and where the robot holds it.

    ``clamp_in_robot_m`` is the robot's clamp point on the club from the butt: ``None``
    (fitting units) puts it at the robot's grip length (the butt at the wrist); 0 is the
    paper's convention (the flexible shaft starts at the clamp).
    """

    shaft: ShaftProfile
    head_mass_kg: float = 0.200
    head_radius_m: float = 0.025
    head_inertia_kgm2: float | None = None
    grip_mass_kg: float = 0.050
    grip_length_m: float = DEFAULT_GRIP_LENGTH_M
    clamp_in_robot_m: float | None = ROBOT_CLAMP
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.shaft, ShaftProfile):
            raise SpecError("ClubBuild.shaft", self.shaft, "a ShaftProfile from the butt")
        object.__setattr__(self, "head_mass_kg", _check("ClubBuild.head_mass_kg", self.head_mass_kg, 0.0, 5.0,
                                                        unit="kg"))
        object.__setattr__(self, "head_radius_m", _check("ClubBuild.head_radius_m", self.head_radius_m, 0.0, 0.5,
                                                         unit="m"))
        if self.head_inertia_kgm2 is None:
            object.__setattr__(self, "head_inertia_kgm2", sphere_inertia_kgm2(self.head_mass_kg, self.head_radius_m))
        object.__setattr__(self, "head_inertia_kgm2", _check("ClubBuild.head_inertia_kgm2", self.head_inertia_kgm2,
                                                             0.0, 1.0, unit="kg m^2"))
        object.__setattr__(self, "grip_mass_kg", _check("ClubBuild.grip_mass_kg", self.grip_mass_kg, 0.0, 1.0,
                                                        unit="kg"))
        object.__setattr__(self, "grip_length_m", _check("ClubBuild.grip_length_m", self.grip_length_m, 0.0,
                                                         self.shaft.length_m, low_open=True, unit="m"))
        if self.clamp_in_robot_m is not None:
            object.__setattr__(self, "clamp_in_robot_m", _check("ClubBuild.clamp_in_robot_m", self.clamp_in_robot_m,
                                                                0.0, 0.5 * self.shaft.length_m, unit="m"))

    @property
    def shaft_length_m(self) -> float:
        return self.shaft.length_m

    @property
    def length_m(self) -> float:
        """The club's length: butt to the head's centre."""
        return self.shaft.length_m + self.head_radius_m

    @property
    def shaft_mass_kg(self) -> float:
        return self.shaft.mass_kg

    @property
    def shaft_ei_nm2(self) -> float:
        """The shaft's EI if uniform, else its uniform equivalent (same static tip compliance)."""
        return self.shaft.ei_nm2[0] if self.shaft.is_uniform else self.shaft.tip_equivalent_ei_nm2

    def distributed(self) -> ShaftProfile:
        """Shaft and grip together: the club's distributed mass and stiffness, from the butt."""
        return self.shaft.with_mass_added(0.0, self.grip_length_m, self.grip_mass_kg)

    def head(self) -> Head:
        return Head(self.head_mass_kg, self.head_radius_m, self.head_inertia_kgm2)

    def replace(self, **changes) -> "ClubBuild":
        return dataclasses.replace(self, **changes)


# --- fitting-shop quantities --------------------------------------------------------------
def mass_moments(build: ClubBuild) -> tuple[float, float, float]:
    """Total mass [kg], first moment [kg m] and MOI [kg m^2] about the butt, head's own inertia included."""
    m, s, i = build.distributed().mass_moments()
    xh, mh = build.length_m, build.head_mass_kg
    return m + mh, s + mh * xh, i + mh * xh**2 + build.head_inertia_kgm2


def total_mass_kg(build: ClubBuild) -> float:
    return mass_moments(build)[0]


def balance_point_m(build: ClubBuild) -> float:
    """The centre of mass's distance from the butt."""
    m, s, _ = mass_moments(build)
    return s / m


def moi_butt_kgm2(build: ClubBuild) -> float:
    """The moment of inertia about an axis through the butt (perpendicular to the shaft)."""
    return mass_moments(build)[2]


def swingweight_moment_kgm(build: ClubBuild) -> float:
    """The moment about the swingweight fulcrum, 14 in from the butt [kg m]."""
    m, s, _ = mass_moments(build)
    return s - SWINGWEIGHT_FULCRUM_M * m


def clamped_frequency_hz(build: ClubBuild, clamp_m: float = DEFAULT_CLAMP_M,
                         tip_weight_kg: float | None = None) -> float:
    """The first natural frequency in a frequency analyzer's clamp at ``clamp_m`` from the butt.

    With ``tip_weight_kg`` None: the whole club, grip and head on. Otherwise the raw shaft
    alone with a point mass at its tip. The exact eigenproblem (closed form for a uniform
    piece, converged finite elements otherwise), not a Rayleigh estimate.
    """
    if not 0.0 <= clamp_m < build.shaft_length_m:
        raise SpecError("clamp_m", clamp_m, f"[0, {build.shaft_length_m:g}) m (within the shaft)")
    if tip_weight_kg is None:
        piece, head = build.distributed().piece(clamp_m), build.head()
    else:
        piece, head = build.shaft.piece(clamp_m), Head(float(tip_weight_kg), 0.0, 0.0)
    return float(_modes_of(piece, head, 1).omega_rad_s[0]) / (2.0 * math.pi)


def _modes_of(piece: ShaftProfile, head: Head, n_modes: int):
    if piece.is_uniform:  # the closed form, exact
        shaft = UniformShaft(piece.length_m, piece.mass_kg, piece.ei_nm2[0])
        return shaft_shapes(shaft, head, n_modes)
    return shaft_shapes(piece, head, n_modes)


# --- the club in the robot ----------------------------------------------------------------
def robot_clamp_m(build: ClubBuild, robot: Robot) -> float:
    """Where the robot holds the club, from the butt."""
    return robot.grip_length_m if build.clamp_in_robot_m is None else build.clamp_in_robot_m


def robot_club(build: ClubBuild, robot: Robot | None = None) -> Club:
    """The :class:`Club` the robot swings: the flexible part beyond the clamp, the part inside rigid.

    A flexible part that is uniform (no grip beyond the clamp, a uniform shaft) becomes a
    uniform Club, which uses the closed-form modes.
    """
    robot = Robot() if robot is None else robot
    xc = robot_clamp_m(build, robot)
    whole = build.distributed()
    if xc >= build.shaft_length_m:
        raise SpecError("ClubBuild.clamp_in_robot_m", xc, f"less than the shaft's length {build.shaft_length_m:g} m")
    flexible = whole.piece(xc)
    head = dict(head_mass_kg=build.head_mass_kg, head_radius_m=build.head_radius_m,
                head_inertia_kgm2=build.head_inertia_kgm2)
    clamped = {}
    if xc > 0.0:
        m, s, i = whole.piece(0.0, xc).mass_moments()   # about the butt; O' is at xc
        clamped = dict(clamped_mass_kg=m, clamped_first_moment_kgm=s - m * xc,
                       clamped_second_moment_kgm2=i - 2.0 * xc * s + m * xc**2)
    if flexible.is_uniform:
        return Club(shaft_length_m=flexible.length_m,
                    shaft_mass_kg=flexible.mass_per_length_kg_m[0] * flexible.length_m,
                    shaft_ei_nm2=flexible.ei_nm2[0], **head, **clamped)
    return Club(shaft_profile=flexible, **head, **clamped)


def build_from_club(club: Club) -> ClubBuild:
    """A Club given in SI (the paper's convention): its shaft is the whole club, clamped at x = 0, no grip."""
    shaft = club.shaft_profile or ShaftProfile.uniform(club.shaft_length_m, club.shaft_mass_kg, club.shaft_ei_nm2)
    return ClubBuild(shaft=shaft, head_mass_kg=club.head_mass_kg, head_radius_m=club.head_radius_m,
                     head_inertia_kgm2=club.head_inertia_kgm2, grip_mass_kg=0.0, grip_length_m=shaft.length_m,
                     clamp_in_robot_m=0.0)


# --- what a builder measured, and the club that has it --------------------------------------
@dataclass(frozen=True)
class FrequencyMeasurement:
    """A frequency analyzer's reading: cpm at a clamp, the club with its head or the raw shaft with a tip weight."""

    frequency_cpm: float
    clamp_m: float = DEFAULT_CLAMP_M
    tip_weight_kg: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "frequency_cpm", _check("frequency_cpm", self.frequency_cpm, 30.0, 3000.0,
                                                         unit="cpm"))
        object.__setattr__(self, "clamp_m", _check("clamp_m", self.clamp_m, 0.0, 1.0, unit="m"))
        if self.tip_weight_kg is not None:
            object.__setattr__(self, "tip_weight_kg", _check("tip_weight_kg", self.tip_weight_kg, 0.0, 2.0,
                                                             unit="kg"))

    def describe(self) -> str:
        how = ("club with its head" if self.tip_weight_kg is None
               else f"raw shaft, {self.tip_weight_kg / GRAM_KG:g} g tip weight")
        return f"{self.frequency_cpm:g} cpm ({how}, {self.clamp_m / INCH_M:g} in clamp)"

    def of(self, build: ClubBuild) -> float:
        """The reading this club gives [cpm]."""
        return 60.0 * clamped_frequency_hz(build, self.clamp_m, self.tip_weight_kg)


@dataclass(frozen=True)
class ClubMeasurements:
    """Whatever a builder measured, in SI; None = not measured.

    The length comes from ``length_m`` (butt to head centre), ``shaft_length_m`` or the
    profile's; EI's level from ``frequency`` or ``shaft_ei_nm2`` (scaling the profile's
    shape, or a uniform shaft); the head mass from ``head_mass_kg``, ``swingweight_moment_kgm``
    and ``moi_butt_kgm2``. ``shaft_profile`` (from the butt) gives the shaft's shape; with
    ``shaft_mass_kg`` too its mass per length is scaled to that mass.
    """

    length_m: float | None = None
    shaft_length_m: float | None = None
    head_mass_kg: float | None = None
    shaft_mass_kg: float | None = None
    grip_mass_kg: float | None = None
    frequency: FrequencyMeasurement | None = None
    swingweight_moment_kgm: float | None = None
    moi_butt_kgm2: float | None = None
    shaft_ei_nm2: float | None = None
    shaft_profile: ShaftProfile | None = None
    head_radius_m: float | None = None
    head_inertia_kgm2: float | None = None
    grip_length_m: float | None = None
    clamp_in_robot_m: float | None = ROBOT_CLAMP
    name: str = ""

    def __post_init__(self):
        # Each number given is checked for what it measures (finite, and a length or mass above
        # zero, ...); whether it fits the rest is solve_club's question.
        for name, (low, low_open, unit) in _MEASURED.items():
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _check(f"ClubMeasurements.{name}", value, low, low_open=low_open,
                                                      unit=unit))
        for name, kind in (("frequency", FrequencyMeasurement), ("shaft_profile", ShaftProfile)):
            value = getattr(self, name)
            if value is not None:
                check_instance(f"ClubMeasurements.{name}", value, kind, f"a {kind.__name__} or None")
        check_instance("ClubMeasurements.name", self.name, str, "a string")

    def given(self) -> list[str]:
        return [f.name for f in dataclasses.fields(self) if f.name not in ("name", "clamp_in_robot_m")
                and getattr(self, f.name) is not None]


# What each number of ClubMeasurements may be, whatever the rest: field -> (low, low excluded, unit)
# (None: any finite number; the swingweight's moment about its fulcrum may be negative).
_MEASURED = {"length_m": (0.0, True, "m"), "shaft_length_m": (0.0, True, "m"), "head_mass_kg": (0.0, False, "kg"),
             "shaft_mass_kg": (0.0, True, "kg"), "grip_mass_kg": (0.0, False, "kg"),
             "swingweight_moment_kgm": (None, False, "kg m"), "moi_butt_kgm2": (0.0, True, "kg m^2"),
             "shaft_ei_nm2": (0.0, True, "N m^2"), "head_radius_m": (0.0, False, "m"),
             "head_inertia_kgm2": (0.0, False, "kg m^2"), "grip_length_m": (0.0, True, "m"),
             "clamp_in_robot_m": (0.0, False, "m")}

# Defaults for what a builder did not measure: a generic driver (docs/clubs.md).
DEFAULT_LENGTH_M = 45.0 * INCH_M
DEFAULT_HEAD_KG = 0.200
DEFAULT_SHAFT_KG = 0.065
DEFAULT_GRIP_KG = 0.050
DEFAULT_FREQUENCY_CPM = 245.0            # regular flex (Betzler et al. 2012)

# How far a measurement may sit from the least-squares club before the inputs are called
# inconsistent: about a fitting shop's measuring precision.
TOLERANCES = {"head_mass_kg": 2.0 * GRAM_KG, "swingweight_moment_kgm": kgm_from_gin(50.0),  # 1 point
              "moi_butt_kgm2_relative": 0.01, "frequency_relative": 0.01, "shaft_ei_relative": 0.02}


@dataclass(frozen=True)
class FittedClub:
    """The club :func:`solve_club` found: the build, what fixed each unknown, and the residuals."""

    build: ClubBuild
    fixed_by: dict[str, str] = field(default_factory=dict)
    residuals: dict[str, float] = field(default_factory=dict)   # measurement name -> (club - entered), its unit
    over_determined: tuple[str, ...] = ()   # the unknowns solved by least squares ("head mass", "EI")


def _text_mass(kg: float) -> str:
    return f"{kg / GRAM_KG:.4g} g"


def _describe(name: str, value: float, meas: ClubMeasurements) -> str:
    if name == "head_mass_kg":
        return f"head {_text_mass(value)}"
    if name == "swingweight_moment_kgm":
        gin = gin_from_kgm(value)
        return f"swingweight {swingweight_label(gin)} ({gin:.0f} g in)"
    if name == "moi_butt_kgm2":
        return f"MOI {value * 1e4:.0f} kg cm^2"
    if name == "frequency":
        return f"frequency {value:.1f} cpm"
    if name == "shaft_ei_nm2":
        return f"EI {value:.4g} N m^2"
    return f"{name} {value:g}"


def solve_club(meas: ClubMeasurements) -> FittedClub:
    """The club a builder's measurements describe, by least squares where they over-determine it.

    Unknowns: the shaft's length, its mass and shape (fixed directly), the head mass (from
    the head's own mass, the swingweight and the MOI, all linear in it) and the level of EI
    (from the frequency and an EI, each exactly a power of the EI scale: the frequency goes
    as its square root). Unmeasured quantities take the generic-driver defaults. Raises
    FittingError when the least-squares club misses a measurement by more than
    :data:`TOLERANCES`, naming the measurements and by how much.
    """
    fixed: dict[str, str] = {}
    rp = meas.head_radius_m if meas.head_radius_m is not None else 0.025
    # 1. Length.
    lengths = []
    if meas.shaft_length_m is not None:
        lengths.append(("the shaft length", meas.shaft_length_m))
    if meas.length_m is not None:
        lengths.append(("the club length less the head radius", meas.length_m - rp))
    if meas.shaft_profile is not None:
        lengths.append(("the shaft profile", meas.shaft_profile.length_m))
    if lengths:
        (src, shaft_len), others = lengths[0], lengths[1:]
        for other, value in others:
            if abs(value - shaft_len) > 1e-3:
                raise FittingError(f"inconsistent lengths: {src} gives a {shaft_len / INCH_M:.3f} in shaft, "
                                   f"{other} {value / INCH_M:.3f} in ({abs(value - shaft_len) * 1e3:.1f} mm apart)")
        fixed["shaft length"] = " = ".join(s for s, _ in lengths)
    else:
        shaft_len = DEFAULT_LENGTH_M - rp
        fixed["shaft length"] = "default (45 in club)"
    if shaft_len <= 0.0:
        raise FittingError(f"the club length {meas.length_m!r} m leaves no shaft beyond the head radius {rp:g} m")
    # 2. Shaft shape and mass (EI level fixed below).
    if meas.shaft_profile is not None:
        shape = meas.shaft_profile
        if meas.shaft_mass_kg is not None:
            shape = shape.scaled(mass_factor=meas.shaft_mass_kg / shape.mass_kg)
            fixed["shaft mass"] = "the shaft mass (the profile's mass per length scaled to it)"
        else:
            fixed["shaft mass"] = "the shaft profile"
    else:
        mass = meas.shaft_mass_kg if meas.shaft_mass_kg is not None else DEFAULT_SHAFT_KG
        fixed["shaft mass"] = "the shaft mass" if meas.shaft_mass_kg is not None else "default (65 g)"
        shape = ShaftProfile.uniform(shaft_len, mass, meas.shaft_ei_nm2 or 100.0)
    grip = meas.grip_mass_kg if meas.grip_mass_kg is not None else DEFAULT_GRIP_KG
    fixed["grip mass"] = "the grip mass" if meas.grip_mass_kg is not None else "default (50 g)"
    base = ClubBuild(shaft=shape, head_mass_kg=0.0, head_radius_m=rp, head_inertia_kgm2=meas.head_inertia_kgm2,
                     grip_mass_kg=grip,
                     grip_length_m=min(DEFAULT_GRIP_LENGTH_M if meas.grip_length_m is None else meas.grip_length_m,
                                       shape.length_m),
                     clamp_in_robot_m=meas.clamp_in_robot_m, name=meas.name)
    # 3. Head mass: each measurement is a + b Mh; weighted least squares.
    own_inertia = (lambda mh: meas.head_inertia_kgm2) if meas.head_inertia_kgm2 is not None else (
        lambda mh: sphere_inertia_kgm2(mh, rp))

    def with_head(mh: float) -> ClubBuild:
        return base.replace(head_mass_kg=mh, head_inertia_kgm2=own_inertia(mh))

    rows = []   # (name, entered, a, b, sigma)
    if meas.head_mass_kg is not None:
        rows.append(("head_mass_kg", meas.head_mass_kg, 0.0, 1.0, TOLERANCES["head_mass_kg"]))
    for name, entered, fn, sigma in (
            ("swingweight_moment_kgm", meas.swingweight_moment_kgm, swingweight_moment_kgm,
             TOLERANCES["swingweight_moment_kgm"]),
            ("moi_butt_kgm2", meas.moi_butt_kgm2, moi_butt_kgm2,
             TOLERANCES["moi_butt_kgm2_relative"] * (meas.moi_butt_kgm2 or 0.0))):
        if entered is not None:
            a = fn(with_head(0.0))
            b = fn(with_head(1.0)) - a     # exactly linear in Mh (the sphere's inertia too)
            rows.append((name, entered, a, b, sigma))
    if rows:
        A = np.array([[b / s] for _, _, _, b, s in rows])
        y = np.array([(e - a) / s for _, e, a, _, s in rows])
        mh = float(np.linalg.lstsq(A, y, rcond=None)[0][0])
        names = {"head_mass_kg": "the head mass", "swingweight_moment_kgm": "the swingweight",
                 "moi_butt_kgm2": "the MOI"}
        fixed["head mass"] = " and ".join(names[r[0]] for r in rows) + (" (least squares)" if len(rows) > 1 else "")
    else:
        mh = DEFAULT_HEAD_KG
        fixed["head mass"] = "default (200 g)"
    if not 0.0 <= mh <= 5.0:
        raise FittingError(f"no head mass meets {', '.join(_describe(r[0], r[1], meas) for r in rows)}: "
                           f"it would be {_text_mass(mh)}")
    residuals = {name: a + b * mh - e for name, e, a, b, _ in rows}
    if any(abs(a + b * mh - e) > s for _, e, a, b, s in rows):
        lines = [f"{_describe(n, e, meas)} entered, {_describe(n, a + b * mh, meas)} on the best club "
                 f"(off by {abs(a + b * mh - e) / s:.1f} x its tolerance)" for n, e, a, b, s in rows]
        raise _inconsistent(f"inconsistent measurements: {fixed['head mass'].replace(' (least squares)', '')} "
                            f"disagree (least-squares head {_text_mass(mh)}): " + "; ".join(lines), fixed)
    build = with_head(mh)
    # 4. EI level: log-linear in the scale k (frequency ~ k^1/2, EI ~ k).
    erows = []   # (name, entered, value at k = 1, power, relative sigma)
    if meas.frequency is not None:
        erows.append(("frequency", meas.frequency.frequency_cpm, meas.frequency.of(build), 0.5,
                      TOLERANCES["frequency_relative"]))
    if meas.shaft_ei_nm2 is not None:
        ei1 = build.shaft_ei_nm2
        erows.append(("shaft_ei_nm2", meas.shaft_ei_nm2, ei1, 1.0, TOLERANCES["shaft_ei_relative"]))
    if not erows and meas.shaft_profile is None:
        erows.append(("frequency", DEFAULT_FREQUENCY_CPM, FrequencyMeasurement(DEFAULT_FREQUENCY_CPM).of(build),
                      0.5, 1.0))
        fixed["EI"] = f"default ({DEFAULT_FREQUENCY_CPM:g} cpm, regular flex, 5 in clamp, head on)"
    elif meas.shaft_profile is not None and not erows:
        fixed["EI"] = "the shaft profile"
    else:
        fixed["EI"] = " and ".join(meas.frequency.describe() if n == "frequency" else "the EI"
                                   for n, *_ in erows) + (" (least squares)" if len(erows) > 1 else "")
    if erows:
        A = np.array([[p / s] for _, _, _, p, s in erows])
        y = np.array([math.log(e / v1) / s for _, e, v1, _, s in erows])
        log_k = float(np.linalg.lstsq(A, y, rcond=None)[0][0])
        k = math.exp(log_k)
        build = build.replace(shaft=build.shaft.scaled(ei_factor=k))
        if "default" not in fixed["EI"]:
            for name, e, v1, p, s in erows:
                value = v1 * k**p
                residuals[name] = value - e
                if abs(math.log(value / e)) > s:
                    raise _inconsistent(
                        "inconsistent stiffness: " + " and ".join(_describe(n, ee, meas) for n, ee, *_ in erows)
                        + f" entered; the least-squares shaft gives " + " and ".join(
                            _describe(n, vv * k**pp, meas) for n, _, vv, pp, _ in erows)
                        + f" ({100 * abs(value / e - 1):.1f} % off the {_describe(name, e, meas)}, tolerance "
                          f"{100 * s:g} %)", fixed)
    over = tuple(what for what, n in (("head mass", len(rows)), ("EI", len(erows))) if n > 1)
    return FittedClub(build=build, fixed_by=fixed, residuals=residuals, over_determined=over)


def measurements_of(build: ClubBuild, frequency: FrequencyMeasurement | None = None) -> ClubMeasurements:
    """What a builder would measure on this club: the inverse of :func:`solve_club` (for round trips)."""
    clamp = frequency.clamp_m if frequency is not None else DEFAULT_CLAMP_M
    tip = frequency.tip_weight_kg if frequency is not None else None
    reading = FrequencyMeasurement(60.0 * clamped_frequency_hz(build, clamp, tip), clamp, tip)
    return ClubMeasurements(length_m=build.length_m, head_mass_kg=build.head_mass_kg,
                            shaft_mass_kg=build.shaft_mass_kg, grip_mass_kg=build.grip_mass_kg, frequency=reading,
                            swingweight_moment_kgm=swingweight_moment_kgm(build), moi_butt_kgm2=moi_butt_kgm2(build),
                            head_radius_m=build.head_radius_m, head_inertia_kgm2=build.head_inertia_kgm2,
                            shaft_profile=None if build.shaft.is_uniform else build.shaft,
                            grip_length_m=build.grip_length_m,
                            clamp_in_robot_m=build.clamp_in_robot_m, name=build.name)


SHOP_KEYS = ("shaft_ei_nm2", "frequency_cpm", "swingweight", "swingweight_gin", "moi_butt_kgcm2")


def shop_quantities(build: ClubBuild, frequency: FrequencyMeasurement | None = None) -> dict[str, Any]:
    """The figures a fitter sorts clubs by, under ``club --json``'s keys (:data:`SHOP_KEYS`): the shaft's
    EI (a profile's uniform equivalent) [N m^2], the frequency [cpm] read as ``frequency`` says (default:
    5 in clamp, head on), the swingweight (its label, e.g. "D2", and its moment [g in] about the 14 in
    fulcrum) and the MOI about the butt [kg cm^2]. No mode of the club in the robot: one eigenproblem,
    the analyzer's."""
    clamp = frequency.clamp_m if frequency is not None else DEFAULT_CLAMP_M
    tip = frequency.tip_weight_kg if frequency is not None else None
    sw = gin_from_kgm(swingweight_moment_kgm(build))
    return {"shaft_ei_nm2": build.shaft_ei_nm2, "frequency_cpm": 60.0 * clamped_frequency_hz(build, clamp, tip),
            "swingweight": swingweight_label(sw), "swingweight_gin": sw, "moi_butt_kgcm2": moi_butt_kgm2(build) * 1e4}


def club_report(build: ClubBuild, robot: Robot | None = None, n_modes: int = 2,
                frequency: FrequencyMeasurement | None = None) -> dict[str, Any]:
    """Every fitting-shop quantity of a club and its natural frequencies in the robot (SI and shop units).

    ``frequency`` says how the cpm is read (clamp, tip weight); default: 5 in clamp, head on.
    """
    robot = Robot() if robot is None else robot
    from flexswing.core.modes import shaft_modes

    clamp = frequency.clamp_m if frequency is not None else DEFAULT_CLAMP_M
    tip = frequency.tip_weight_kg if frequency is not None else None
    shop = shop_quantities(build, frequency)
    cpm = shop["frequency_cpm"]
    head_on_cpm = cpm if tip is None else 60.0 * clamped_frequency_hz(build, clamp, None)
    total, first, _ = mass_moments(build)
    club = robot_club(build, robot)
    modes = shaft_modes(club, n_modes)
    return {
        "name": build.name,
        "length_in": build.length_m / INCH_M,
        "shaft_length_in": build.shaft_length_m / INCH_M,
        "head_g": build.head_mass_kg / GRAM_KG,
        "shaft_g": build.shaft_mass_kg / GRAM_KG,
        "grip_g": build.grip_mass_kg / GRAM_KG,
        "total_mass_g": total / GRAM_KG,
        "shaft_ei_nm2": shop["shaft_ei_nm2"],
        "shaft_uniform": build.shaft.is_uniform,
        "shaft_ei_butt_nm2": build.shaft.ei_nm2[0],
        "shaft_ei_tip_nm2": build.shaft.ei_nm2[-1],
        "frequency_cpm": cpm,
        "frequency_clamp_in": clamp / INCH_M,
        "frequency_tip_weight_g": None if tip is None else tip / GRAM_KG,
        "frequency_head_on_cpm": head_on_cpm,
        "swingweight": shop["swingweight"],
        "swingweight_gin": shop["swingweight_gin"],
        "moi_butt_kgcm2": shop["moi_butt_kgcm2"],
        "balance_point_in": first / total / INCH_M,
        "robot_clamp_in": robot_clamp_m(build, robot) / INCH_M,
        "natural_frequencies_hz": [float(f) for f in modes.frequencies_hz],
        "natural_frequencies_cpm": [float(f) for f in modes.frequencies_cpm],
        "club_ic_kgm2": club.moment_of_inertia_kgm2,
    }


__all__ = ["ClubBuild", "ClubMeasurements", "FrequencyMeasurement", "FittedClub", "FittingError", "solve_club", "robot_clamp_m",
           "measurements_of", "club_report", "shop_quantities", "SHOP_KEYS", "robot_club", "build_from_club", "clamped_frequency_hz",
           "mass_moments", "total_mass_kg", "balance_point_m", "moi_butt_kgm2", "swingweight_moment_kgm",
           "DEFAULT_CLAMP_M", "DEFAULT_GRIP_LENGTH_M", "TOLERANCES"]
