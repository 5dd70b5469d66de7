"""Frozen, validated specifications of a swing: robot, club, torque, release rule, options.

Every value is in SI units. Each spec checks its fields when built and raises
:class:`SpecError` naming the field, the value and the allowed range. Defaults are the
paper's (Suzuki & Inooka, Table 1 and section 4.2); see ``docs/model.md``.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from flexswing.common.errors import SpecError, check_number, spec_from_mapping
from flexswing.core.impact import DEFAULT_COR


_check = check_number          # (the specs' own short names)
_from_mapping = spec_from_mapping


@dataclass(frozen=True)
class Robot:
    """The two-link robot: an arm driven at the shoulder and a grip part on a braked wrist.

    ``arm_inertia_kgm2`` is about the shoulder, ``grip_inertia_kgm2`` about the wrist (the
    paper's coefficients C1 and C3 imply this). The arm's centre of mass is at mid-length,
    the grip part's at mid-length. ``plane_tilt_rad`` is the swing plane's angle from the
    horizontal, so gravity acts in the plane as ``gravity_mps2 * sin(plane_tilt_rad)``.
    """

    arm_length_m: float = 0.4
    arm_mass_kg: float = 5.0
    arm_inertia_kgm2: float = 0.27
    grip_length_m: float = 0.1
    grip_mass_kg: float = 1.0
    grip_inertia_kgm2: float = 3.3e-3
    plane_tilt_rad: float = math.pi / 3
    gravity_mps2: float = 9.81

    def __post_init__(self):
        for name, lo, hi, unit in (("arm_length_m", 0.0, 5.0, "m"), ("arm_mass_kg", 0.0, 500.0, "kg"),
                                   ("arm_inertia_kgm2", 0.0, 500.0, "kg m^2"), ("grip_length_m", 0.0, 2.0, "m"),
                                   ("grip_mass_kg", 0.0, 100.0, "kg"), ("grip_inertia_kgm2", 0.0, 100.0, "kg m^2")):
            object.__setattr__(self, name, _check(f"Robot.{name}", getattr(self, name), lo, hi,
                                                  low_open=unit == "m", unit=unit))
        object.__setattr__(self, "plane_tilt_rad",
                           _check("Robot.plane_tilt_rad", self.plane_tilt_rad, 0.0, math.pi / 2, unit="rad"))
        object.__setattr__(self, "gravity_mps2",
                           _check("Robot.gravity_mps2", self.gravity_mps2, 0.0, 100.0, unit="m/s^2"))

    @property
    def in_plane_gravity_mps2(self) -> float:
        """Gravity's component in the swing plane, along -Y0."""
        return self.gravity_mps2 * math.sin(self.plane_tilt_rad)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Robot":
        return _from_mapping(cls, data)


PLAUSIBLE_EI_NM2 = (1.0, 1000.0)   # a golf shaft's EI lies well inside this range anywhere along it
GRIP_EDGE_M = 5.0e-4   # a grip's ends as 0.5 mm ramps in mass per length (a step, kept piecewise linear)
MAX_PROFILE_STATIONS = 2000   # a profile file's stations at most: 8 per mode-solver element, beyond any shop's table


@dataclass(frozen=True)
class ShaftProfile:
    """A shaft given by a station table: EI(x) [N m^2] and mass per length m(x) [kg/m] at
    stations x [m] from the shaft's clamped end (x = 0) to its tip, piecewise linear between.

    In a :class:`Club` the table starts at the robot's clamp (the flexible part); a whole
    shaft (fitting units, :mod:`flexswing.clubs.fitting`) starts at its butt. Raises SpecError
    naming the station for a table that is not increasing from 0 or has a non-positive or
    non-finite value; :meth:`implausible_stations` lists EI values outside 1 to 1,000 N m^2.
    """

    x_m: tuple[float, ...]
    ei_nm2: tuple[float, ...]
    mass_per_length_kg_m: tuple[float, ...]

    def __post_init__(self):
        x, ei, mass = (np.asarray(v, dtype=float) for v in (self.x_m, self.ei_nm2, self.mass_per_length_kg_m))
        if not (x.ndim == 1 and x.size >= 2 and ei.shape == x.shape and mass.shape == x.shape):
            raise SpecError("ShaftProfile", f"{x.size} x, {ei.size} EI, {mass.size} mass values",
                            "at least two stations, each with x, EI and mass per length")
        for name, values in (("x_m", x), ("ei_nm2", ei), ("mass_per_length_kg_m", mass)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise SpecError(f"ShaftProfile.{name}[{bad[0]}]", float(values[bad[0]]), "a finite number")
        if x[0] != 0.0:
            raise SpecError("ShaftProfile.x_m[0]", float(x[0]), "0: the stations start at the clamped end")
        step = np.flatnonzero(np.diff(x) <= 0.0)
        if step.size:
            k = int(step[0]) + 1
            raise SpecError(f"ShaftProfile.x_m[{k}]", float(x[k]), f"more than x_m[{k - 1}] = {float(x[k - 1])!r} "
                            "(stations increase along the shaft)")
        if x[-1] > 3.0:
            raise SpecError("ShaftProfile.x_m[-1]", float(x[-1]), "a shaft length in (0, 3] m")
        for name, values, unit in (("ei_nm2", ei, "N m^2"), ("mass_per_length_kg_m", mass, "kg/m")):
            bad = np.flatnonzero(values <= 0.0)
            if bad.size:
                raise SpecError(f"ShaftProfile.{name}[{bad[0]}]", float(values[bad[0]]), f"(0, inf) {unit}")
        for name, values in (("x_m", x), ("ei_nm2", ei), ("mass_per_length_kg_m", mass)):
            object.__setattr__(self, name, tuple(float(v) for v in values))

    @classmethod
    def uniform(cls, length_m: float, mass_kg: float, ei_nm2: float) -> "ShaftProfile":
        """The two-station table of a uniform shaft."""
        rho = mass_kg / length_m
        return cls((0.0, length_m), (ei_nm2, ei_nm2), (rho, rho))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ShaftProfile":
        return _from_mapping(cls, data)

    @property
    def length_m(self) -> float:
        return self.x_m[-1]

    @property
    def is_uniform(self) -> bool:
        return len(set(self.ei_nm2)) == 1 and len(set(self.mass_per_length_kg_m)) == 1

    def ei_at(self, x) -> np.ndarray:
        return np.interp(x, self.x_m, self.ei_nm2)

    def mass_at(self, x) -> np.ndarray:
        return np.interp(x, self.x_m, self.mass_per_length_kg_m)

    def mass_moments(self) -> tuple[float, float, float]:
        """int m x^k dx over the shaft for k = 0, 1, 2 [kg, kg m, kg m^2] (exact, piecewise linear m)."""
        xs, ms = np.asarray(self.x_m), np.asarray(self.mass_per_length_kg_m)
        gx, gw = np.polynomial.legendre.leggauss(3)
        x0, h = xs[:-1, None], np.diff(xs)[:, None]
        x = x0 + 0.5 * h * (gx + 1.0)
        w = 0.5 * h * gw * self.mass_at(x)
        return float(w.sum()), float((w * x).sum()), float((w * x * x).sum())

    @property
    def mass_kg(self) -> float:
        return self.mass_moments()[0]

    @property
    def tip_equivalent_ei_nm2(self) -> float:
        """The uniform EI with the same static tip compliance: 3/L^3 int (L - x)^2 / EI(x) dx = 1/EI_eq.

        A deflection board's stiffness; exact for a uniform table.
        """
        xs = np.asarray(self.x_m)
        gx, gw = np.polynomial.legendre.leggauss(8)
        x0, h = xs[:-1, None], np.diff(xs)[:, None]
        x = x0 + 0.5 * h * (gx + 1.0)
        L = self.length_m
        compliance = float((0.5 * h * gw * (L - x) ** 2 / self.ei_at(x)).sum())
        return L**3 / (3.0 * compliance)

    def outboard(self, x) -> tuple[np.ndarray, np.ndarray]:
        """int_x^L m and int_x^L m sigma dsigma at x, exactly for the piecewise-linear m."""
        xs, ms = np.asarray(self.x_m), np.asarray(self.mass_per_length_kg_m)
        # Per segment: int m = h (m0 + m1)/2; int m sigma = h (m0 (2 x0 + x1) + m1 (x0 + 2 x1)) / 6.
        h = np.diff(xs)
        seg_mass = 0.5 * h * (ms[:-1] + ms[1:])
        seg_moment = h * (ms[:-1] * (2 * xs[:-1] + xs[1:]) + ms[1:] * (xs[:-1] + 2 * xs[1:])) / 6.0
        tail_mass = np.concatenate([np.cumsum(seg_mass[::-1])[::-1], [0.0]])
        tail_moment = np.concatenate([np.cumsum(seg_moment[::-1])[::-1], [0.0]])
        x = np.atleast_1d(np.asarray(x, dtype=float))
        k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, len(h) - 1)
        x1, mx, m1 = xs[k + 1], self.mass_at(x), ms[k + 1]
        part_mass = 0.5 * (x1 - x) * (mx + m1)
        part_moment = (x1 - x) * (mx * (2 * x + x1) + m1 * (x + 2 * x1)) / 6.0
        return tail_mass[k + 1] + part_mass, tail_moment[k + 1] + part_moment

    def stations_between(self, x0: float, x1: float) -> np.ndarray:
        """The stations strictly inside (x0, x1) with both ends: the breakpoints of a piece."""
        xs = np.asarray(self.x_m)
        return np.concatenate([[x0], xs[(xs > x0) & (xs < x1)], [x1]])

    def piece(self, x0: float, x1: float | None = None) -> "ShaftProfile":
        """The part of the shaft from x0 to x1 (default: the tip), its x measured from x0."""
        x1 = self.length_m if x1 is None else x1
        xs = self.stations_between(x0, x1)
        return ShaftProfile(tuple(xs - x0), tuple(self.ei_at(xs)), tuple(self.mass_at(xs)))

    def scaled(self, ei_factor: float = 1.0, mass_factor: float = 1.0) -> "ShaftProfile":
        """The same shape with EI and mass per length scaled."""
        return ShaftProfile(self.x_m, tuple(ei_factor * e for e in self.ei_nm2),
                            tuple(mass_factor * m for m in self.mass_per_length_kg_m))

    def with_mass_added(self, x0: float, x1: float, mass_kg: float) -> "ShaftProfile":
        """The shaft with ``mass_kg`` spread evenly over [x0, x1] (a grip on the butt end).

        An end inside the shaft is a ramp GRIP_EDGE_M wide centred on it (the table stays
        piecewise linear), so the added mass and its centre are exact.
        """
        if mass_kg == 0.0 or x1 <= x0:
            return self
        c, half, L = mass_kg / (x1 - x0), 0.5 * GRIP_EDGE_M, self.length_m
        ends = []   # (x, added density)
        ends += [(0.0, c)] if x0 <= 0.0 else [(x0 - half, 0.0), (x0 + half, c)]
        ends += [(L, c)] if x1 >= L else [(x1 - half, c), (x1 + half, 0.0)]
        xs = np.unique(np.concatenate([self.x_m, [x for x, _ in ends]]))
        added = np.interp(xs, [x for x, _ in ends], [a for _, a in ends], left=0.0, right=0.0)
        return ShaftProfile(tuple(xs), tuple(self.ei_at(xs)), tuple(self.mass_at(xs) + added))

    def implausible_stations(self) -> list[str]:
        """One line per station whose EI is outside 1 to 1,000 N m^2 (not an error: a warning)."""
        lo, hi = PLAUSIBLE_EI_NM2
        return [f"station {k} (x = {x:.4g} m): EI {e:.4g} N m^2 is outside the plausible {lo:g} to {hi:g} N m^2"
                for k, (x, e) in enumerate(zip(self.x_m, self.ei_nm2)) if not lo <= e <= hi]


MIN_SHAFT_LENGTH_M = 0.1
MIN_SHAFT_MASS_KG = 1.0e-3
MIN_SHAFT_EI_NM2 = 1.0


def sphere_inertia_kgm2(mass_kg: float, radius_m: float) -> float:
    """Own moment of inertia of a solid sphere about its centre: 2/5 m r^2."""
    return 0.4 * mass_kg * radius_m**2


@dataclass(frozen=True)
class Club:
    """A club: uniform shaft clamped in the grip part, a spherical head on its tip.

    The head's centre lies ``head_radius_m`` beyond the shaft tip along the tip tangent.
    ``head_inertia_kgm2`` is the head's own inertia about its centre; ``None`` means a
    solid sphere, 2/5 Mp Rp^2 (the paper does not say; see docs/choices.md).
    Defaults are the paper's lightest club with EI = 80 N m^2.

    ``shaft_profile``, when given, is the flexible shaft as a station table from the clamp
    (:class:`ShaftProfile`); ``shaft_length_m``, ``shaft_mass_kg`` and ``shaft_ei_nm2`` are
    then derived from it (EI: the uniform shaft with the same static tip compliance).
    ``clamped_*`` describe the part of the club inside the robot's grip part, rigid with
    it (a club entered in fitting units, :mod:`flexswing.clubs.fitting`): its mass, and its first
    and second moments about the clamp O' along the shaft axis (negative: inboard). They
    are zero in the paper's convention, where the flexible shaft starts at the clamp.
    """

    shaft_length_m: float = 1.0
    shaft_mass_kg: float = 0.075
    shaft_ei_nm2: float = 80.0
    head_mass_kg: float = 0.20
    head_radius_m: float = 0.025
    head_inertia_kgm2: float | None = None
    shaft_profile: ShaftProfile | None = None
    clamped_mass_kg: float = 0.0
    clamped_first_moment_kgm: float = 0.0
    clamped_second_moment_kgm2: float = 0.0

    def __post_init__(self):
        if self.shaft_profile is not None:
            profile = self.shaft_profile
            if isinstance(profile, Mapping):
                profile = ShaftProfile.from_dict(profile)
            if not isinstance(profile, ShaftProfile):
                raise SpecError("Club.shaft_profile", profile, "a ShaftProfile or None")
            object.__setattr__(self, "shaft_profile", profile)
            object.__setattr__(self, "shaft_length_m", profile.length_m)
            object.__setattr__(self, "shaft_mass_kg", profile.mass_kg)
            object.__setattr__(self, "shaft_ei_nm2", profile.tip_equivalent_ei_nm2)
        object.__setattr__(self, "clamped_mass_kg",
                           _check("Club.clamped_mass_kg", self.clamped_mass_kg, 0.0, 5.0, unit="kg"))
        object.__setattr__(self, "clamped_first_moment_kgm",
                           _check("Club.clamped_first_moment_kgm", self.clamped_first_moment_kgm, -5.0, 5.0,
                                  unit="kg m"))
        object.__setattr__(self, "clamped_second_moment_kgm2",
                           _check("Club.clamped_second_moment_kgm2", self.clamped_second_moment_kgm2, 0.0, 5.0,
                                  unit="kg m^2"))
        # Physically meaningful ranges, so that nothing degenerate reaches the mode solver: a
        # shaft of at least 0.1 m, 1 g and EI 1 N m^2 (a rope below that).
        object.__setattr__(self, "shaft_length_m",
                           _check("Club.shaft_length_m", self.shaft_length_m, MIN_SHAFT_LENGTH_M, 3.0, unit="m"))
        object.__setattr__(self, "shaft_mass_kg",
                           _check("Club.shaft_mass_kg", self.shaft_mass_kg, MIN_SHAFT_MASS_KG, 5.0, unit="kg"))
        object.__setattr__(self, "shaft_ei_nm2",
                           _check("Club.shaft_ei_nm2", self.shaft_ei_nm2, MIN_SHAFT_EI_NM2, 1.0e5, unit="N m^2"))
        object.__setattr__(self, "head_mass_kg",
                           _check("Club.head_mass_kg", self.head_mass_kg, 0.0, 5.0, unit="kg"))
        object.__setattr__(self, "head_radius_m",
                           _check("Club.head_radius_m", self.head_radius_m, 0.0, 0.5, unit="m"))
        if self.head_inertia_kgm2 is None:
            object.__setattr__(self, "head_inertia_kgm2",
                               sphere_inertia_kgm2(self.head_mass_kg, self.head_radius_m))
        else:
            object.__setattr__(self, "head_inertia_kgm2",
                               _check("Club.head_inertia_kgm2", self.head_inertia_kgm2, 0.0, 1.0, unit="kg m^2"))

    @property
    def head_centre_distance_m(self) -> float:
        """Distance from the shaft's root O' to the head centre on the straight shaft."""
        return self.shaft_length_m + self.head_radius_m

    @property
    def moment_of_inertia_kgm2(self) -> float:
        """Ic: the club's (shaft + head) moment of inertia about the grip end of the shaft, O'.

        Ic = M3 L3^2 / 3 + Mp (L3 + Rp)^2 + Ip, on the straight shaft. The grip part (hand
        plus grip, L2) belongs to the robot. See docs/choices.md for why this definition.
        """
        shaft = (self.shaft_mass_kg * self.shaft_length_m**2 / 3.0 if self.shaft_profile is None
                 else self.shaft_profile.mass_moments()[2])
        return shaft + self.head_mass_kg * self.head_centre_distance_m**2 + self.head_inertia_kgm2

    @classmethod
    def from_moment_of_inertia(cls, moment_of_inertia_kgm2: float, *, shaft_mass_kg: float = 0.075,
                               shaft_ei_nm2: float = 80.0, shaft_length_m: float = 1.0,
                               head_radius_m: float = 0.025) -> "Club":
        """A club given by Ic and shaft mass: the (solid-sphere) head mass is solved for.

        Raises SpecError when Ic is below what the bare shaft already has, or needs a head
        heavier than 5 kg.
        """
        ic = _check("Club.moment_of_inertia_kgm2", moment_of_inertia_kgm2, 0.0, 10.0,
                    low_open=True, unit="kg m^2")
        shaft_mass_kg = _check("Club.shaft_mass_kg", shaft_mass_kg, MIN_SHAFT_MASS_KG, 5.0, unit="kg")
        shaft_ei_nm2 = _check("Club.shaft_ei_nm2", shaft_ei_nm2, MIN_SHAFT_EI_NM2, 1.0e5, unit="N m^2")
        shaft_length_m = _check("Club.shaft_length_m", shaft_length_m, MIN_SHAFT_LENGTH_M, 3.0, unit="m")
        head_radius_m = _check("Club.head_radius_m", head_radius_m, 0.0, 0.5, unit="m")
        shaft_part = shaft_mass_kg * shaft_length_m**2 / 3.0
        per_head_kg = (shaft_length_m + head_radius_m) ** 2 + 0.4 * head_radius_m**2
        head_mass = (ic - shaft_part) / per_head_kg
        high = shaft_part + 5.0 * per_head_kg
        if head_mass < 0.0 or head_mass > 5.0:
            raise SpecError("Club.moment_of_inertia_kgm2", moment_of_inertia_kgm2,
                            f"[{shaft_part:.4g}, {high:.4g}] kg m^2 for a {shaft_mass_kg:g} kg, "
                            f"{shaft_length_m:g} m shaft (head mass 0 to 5 kg)")
        return cls(shaft_length_m=shaft_length_m, shaft_mass_kg=shaft_mass_kg, shaft_ei_nm2=shaft_ei_nm2,
                   head_mass_kg=head_mass, head_radius_m=head_radius_m)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Club":
        data = dict(data)
        if isinstance(data.get("shaft_profile"), Mapping):
            data["shaft_profile"] = ShaftProfile.from_dict(data["shaft_profile"])
        return _from_mapping(cls, data)


class DeflectionSignal(str, enum.Enum):
    """Which shaft deflection the zero-crossing release watches."""

    TIP = "tip"    # y(L3): the shaft tip
    HEAD = "head"  # y_p = y(L3) + Rp y'(L3): the head centre


@dataclass(frozen=True)
class ReleaseWatch:
    """What a release rule watches: the protocol turns it into the release row of its event table.

    ``watch`` is one of :data:`RELEASE_WATCHES`: ``"modal"`` (the value ``weights . q`` of
    the modal coordinates q) or ``"time"`` (the clock reaching ``time_s``). ``direction``
    +1 counts a crossing from below to zero or above, -1 one from above. The release's
    action (free the wrist) and phase (while it is locked) are the protocol's, the same
    for every rule.
    """

    watch: str
    direction: int = +1
    time_s: float = 0.0
    weights: Any = None   # for "modal": a 1-D array, one weight per mode
    signal: Any = None    # for "modal": the DeflectionSignal the weights measure (an engine without modes reads it)


RELEASE_WATCHES = ("modal", "time")
RELEASE_RULES: dict[str, type] = {}   # rule name (its class name, the JSON "rule") -> class, in definition order


class ReleaseRule:
    """A release rule: when the wrist is freed. Each rule is one frozen dataclass deriving from this.

    A rule owns what it watches (:meth:`release_watch`, which
    :func:`flexswing.protocol.release_event` makes its event row), the text the command
    line prints (:meth:`describe`), its JSON form (:meth:`to_dict`, and
    :meth:`ReleaseRule.from_dict` which finds the rule by its name) and its ``--release``
    text (:meth:`from_text`, listed in the command line's error as ``text_forms``); a
    subclass registers itself under its class name. A new rule is one class.
    """

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        RELEASE_RULES[cls.__name__] = cls

    def release_watch(self, modes) -> ReleaseWatch | None:
        """What frees the wrist for a shaft with these ``modes`` (a ShaftModes); None: nothing does."""
        raise NotImplementedError

    def describe(self) -> str:
        """The rule in words, as the command line prints it."""
        raise NotImplementedError

    # The --release text: the forms a rule lists in the command line's error, and its parser.
    text_forms = ""

    @classmethod
    def from_text(cls, text: str) -> "ReleaseRule | None":
        """The rule a --release text (stripped, lower case) names, or None: not one of this rule's forms."""
        return None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``{"rule": <class name>, <field>: <value>, ...}``, enums by value."""
        return {"rule": type(self).__name__,
                **{f.name: (v.value if isinstance(v, enum.Enum) else v)
                   for f in dataclasses.fields(self) for v in (getattr(self, f.name),)}}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ReleaseRule":
        """Inverse of :meth:`to_dict`: the rule named by ``data["rule"]``, its fields from the rest."""
        name = data.get("rule")
        if name not in RELEASE_RULES:
            raise SpecError("release.rule", name, ", ".join(RELEASE_RULES))
        return RELEASE_RULES[name](**{k: v for k, v in data.items() if k != "rule"})


@dataclass(frozen=True)
class ReleaseAtZeroCrossing(ReleaseRule):
    """Free the wrist at the first negative-to-positive zero crossing of the shaft deflection."""

    signal: DeflectionSignal = DeflectionSignal.TIP

    def __post_init__(self):
        try:
            object.__setattr__(self, "signal", DeflectionSignal(self.signal))
        except ValueError:
            raise SpecError("ReleaseAtZeroCrossing.signal", self.signal, "'tip' or 'head'") from None

    def release_watch(self, modes) -> ReleaseWatch:
        """The tip's (or the head centre's) modal deflection, rising through zero; a rigid shaft has none."""
        if modes.n_modes == 0:
            raise SpecError("release", "zero crossing",
                            "a fixed release time or never for a rigid shaft (n_modes = 0): it has no deflection")
        weights = modes.tip_deflection if self.signal is DeflectionSignal.TIP else modes.head_deflection
        return ReleaseWatch("modal", +1, weights=np.ascontiguousarray(weights, dtype=float), signal=self.signal)

    def describe(self) -> str:
        return f"first zero crossing of the {self.signal.value} deflection"

    text_forms = "'zero', 'zero-head'"

    @classmethod
    def from_text(cls, text: str) -> "ReleaseAtZeroCrossing | None":
        signal = {"zero": DeflectionSignal.TIP, "zero-tip": DeflectionSignal.TIP, "zero-head": DeflectionSignal.HEAD}
        return cls(signal[text]) if text in signal else None


# The paper's rule, the default release everywhere (simulate, plans, sweeps, the command line).
DEFAULT_RELEASE = ReleaseAtZeroCrossing()


@dataclass(frozen=True)
class NeverRelease(ReleaseRule):
    """Keep the wrist locked for the whole swing."""

    def release_watch(self, modes) -> None:
        """Nothing: the protocol has no release row."""
        return None

    def describe(self) -> str:
        return "never (wrist locked throughout)"

    text_forms = "'never'"

    @classmethod
    def from_text(cls, text: str) -> "NeverRelease | None":
        return cls() if text == "never" else None


@dataclass(frozen=True)
class ReleaseAtTime(ReleaseRule):
    """Free the wrist at a fixed time after the start."""

    time_s: float

    def __post_init__(self):
        object.__setattr__(self, "time_s", _check("ReleaseAtTime.time_s", self.time_s, 0.0, 10.0, unit="s"))

    def release_watch(self, modes) -> ReleaseWatch:
        """The clock reaching ``time_s``."""
        return ReleaseWatch("time", +1, time_s=self.time_s)

    def describe(self) -> str:
        return f"at {self.time_s * 1e3:g} ms"

    text_forms = "a time in [0, 10] s"

    @classmethod
    def from_text(cls, text: str) -> "ReleaseAtTime | None":
        try:
            value = float(text)
        except ValueError:
            return None
        return cls(value)


class InitialShaft(str, enum.Enum):
    """The shaft's state at t = 0 (the paper does not say)."""

    STRAIGHT = "straight"  # undeflected and at rest
    STATIC = "static"      # at rest, bent by gravity in the start posture (the default)


class ShaftModel(str, enum.Enum):
    """How the shaft's deflection enters the equations of motion (docs/validation.md)."""

    LINEAR = "linear"        # the paper's: first order in the deflection, centrifugal softening only
    STIFFENED = "stiffened"  # second order: foreshortening, tension stiffening (docs/stiffened-model.md)
    EXACT = "exact"          # geometrically exact finite elements on Exudyn (the ``exact`` extra)


# RK4's stability limit on the imaginary axis is 2*sqrt(2); the issue asks for 2.8.
RK4_STABILITY_LIMIT = 2.8
MAX_MODES = 6
MAX_STEPS = 2_000_000


@dataclass(frozen=True)
class SimulationOptions:
    """How to integrate: step, number of shaft modes (0 = rigid shaft), end time, start state.

    ``start_theta1_rad`` and ``start_theta2_rad`` are the paper's start posture (arm up,
    club lagging by 90 degrees). ``post_impact_s`` bounds how long the run goes on past
    impact to find theta_im when the club has not yet caught up with the arm.
    ``shaft_model`` is ``"stiffened"`` by default (second order in the deflection; the
    paper's ``"linear"`` model reproduces the paper; ``"exact"`` runs the Exudyn engine).
    ``damping_ratio`` is the shaft's modal damping ratio (0, as in the paper).
    ``cor`` is the coefficient of restitution of the head-ball impact that gives the ball's
    speed (:mod:`flexswing.core.impact`; default 0.83, the equipment rules' limit): it is not
    part of the dynamics and changes no swing, only the ball speed reported.
    """

    dt_s: float = 1.0e-3
    n_modes: int = 2
    end_time_s: float = 1.5
    initial_shaft: InitialShaft = InitialShaft.STATIC
    start_theta1_rad: float = math.pi / 2
    start_theta2_rad: float = 0.0
    post_impact_s: float = 0.3
    shaft_model: ShaftModel = ShaftModel.STIFFENED
    damping_ratio: float = 0.0
    cor: float = DEFAULT_COR

    def __post_init__(self):
        object.__setattr__(self, "dt_s", _check("SimulationOptions.dt_s", self.dt_s, 1.0e-7, 0.01, unit="s"))
        is_integral = isinstance(self.n_modes, int) or (
            isinstance(self.n_modes, float) and self.n_modes.is_integer())
        if isinstance(self.n_modes, bool) or not is_integral or not 0 <= self.n_modes <= MAX_MODES:
            shown = int(self.n_modes) if is_integral and not isinstance(self.n_modes, bool) else self.n_modes
            raise SpecError("SimulationOptions.n_modes", shown, f"an integer in [0, {MAX_MODES}]")
        object.__setattr__(self, "n_modes", int(self.n_modes))
        object.__setattr__(self, "end_time_s",
                           _check("SimulationOptions.end_time_s", self.end_time_s, 0.0, 20.0, low_open=True, unit="s"))
        if self.end_time_s / self.dt_s > MAX_STEPS * (1.0 + 1e-12):   # (the bound itself is allowed)
            # The history is kept in memory: bound it (2e6 steps of 17 floats is 270 MB).
            raise SpecError("SimulationOptions.dt_s", self.dt_s,
                            f"[{self.end_time_s / MAX_STEPS:.3g}, 0.01] s for end_time_s = {self.end_time_s:g} s "
                            f"(at most {MAX_STEPS:.0e} steps)")
        try:
            object.__setattr__(self, "initial_shaft", InitialShaft(self.initial_shaft))
        except ValueError:
            raise SpecError("SimulationOptions.initial_shaft", self.initial_shaft, "'straight' or 'static'") from None
        for name in ("start_theta1_rad", "start_theta2_rad"):
            object.__setattr__(self, name, _check(f"SimulationOptions.{name}", getattr(self, name),
                                                  -2 * math.pi, 2 * math.pi, unit="rad"))
        object.__setattr__(self, "post_impact_s",
                           _check("SimulationOptions.post_impact_s", self.post_impact_s, 0.0, 5.0, unit="s"))
        object.__setattr__(self, "shaft_model", shaft_model_from(self.shaft_model, "SimulationOptions.shaft_model"))
        object.__setattr__(self, "damping_ratio",
                           _check("SimulationOptions.damping_ratio", self.damping_ratio, 0.0, 1.0))
        object.__setattr__(self, "cor", _check("SimulationOptions.cor", self.cor, 0.0, 1.0))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SimulationOptions":
        return _from_mapping(cls, data)


def shaft_model_from(value, field: str = "shaft_model") -> ShaftModel:
    """A ShaftModel from itself or its name, or SpecError naming the choices."""
    try:
        return ShaftModel(value.strip().lower() if isinstance(value, str) else value)
    except ValueError:
        raise SpecError(field, value, "'linear', 'stiffened' or 'exact'") from None


def release_from_text(text: str) -> ReleaseRule:
    """Parse 'zero', 'zero-head', 'never' or a time in seconds into a release rule (each rule parses its own forms)."""
    t = str(text).strip().lower()
    for rule in RELEASE_RULES.values():
        found = rule.from_text(t)
        if found is not None:
            return found
    forms = [rule.text_forms for rule in RELEASE_RULES.values() if rule.text_forms]
    raise SpecError("release", text, ", ".join(forms[:-1]) + " or " + forms[-1] if len(forms) > 1 else "".join(forms))


__all__ = [
    "DEFAULT_RELEASE", "SpecError", "Robot", "Club", "ShaftProfile", "PLAUSIBLE_EI_NM2", "MAX_PROFILE_STATIONS", "DeflectionSignal", "ReleaseAtZeroCrossing",
    "ReleaseAtTime", "NeverRelease", "ReleaseRule", "ReleaseWatch", "RELEASE_RULES", "RELEASE_WATCHES", "InitialShaft", "ShaftModel", "SimulationOptions", "shaft_model_from",
    "sphere_inertia_kgm2", "release_from_text", "RK4_STABILITY_LIMIT", "MAX_MODES",
]
