"""What drives the club: a swinger is a robot's or a golfer's arm and grip part, a peak shoulder torque and a preferred torque.

A swinger (:class:`Swinger`) is the two-link driver of the model (its :class:`~flexswing.core.specs.Robot`:
a robot's links, or a golfer's arms shoulder to wrist and hands wrist to grip), its torque
capacity (the largest shoulder torque it gives, ``peak_torque_nm``) and the torque it swings with
(``family``: the paper's trapezoid with plateau ``te_s``, or a two-step torque of a fixed shape,
``t2_per_t1`` and ``switch_fraction``, whose larger step is the peak).

*At capacity* a swinger swings its torque at the peak and chooses only the torque's duration
``tu_s`` (:meth:`Swinger.capacity_family`, a family of one free parameter): the planner's posture
condition fixes it, and the head speed it gives is the fastest the swinger reaches with that club
(:mod:`flexswing.planning.capacity`). The presets and their sources are in ``docs/swingers.md``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from flexswing.common.errors import SpecError, check_number, spec_from_mapping
from flexswing.core.specs import Robot
from flexswing.core.torque import (DEFAULT_TE_S, MAX_TORQUE_NM, MS, PLAN_TU_BOUNDS_S, TWO_STEP_RAMP_S, Parameter,
                                   TorqueFamily, TorqueProfile, TrapezoidTorque)

KINDS = ("robot", "golfer")
FAMILIES = ("trapezoid", "two_step")
CAPACITY_TU_BOUNDS_S = PLAN_TU_BOUNDS_S   # the durations searched at capacity: the planner's Tu bounds


@dataclass(frozen=True)
class Swinger:
    """A robot or a golfer type: its links (``robot``), its peak shoulder torque and its preferred torque.

    ``family`` "trapezoid": the paper's trapezoid of plateau ``te_s``; "two_step": t1 until the
    switch at ``switch_fraction`` of tu, then t2 = ``t2_per_t1`` t1 until tu, each change over
    ``ramp_s``. At capacity the larger plateau is ``peak_torque_nm``.
    """

    name: str = "custom"
    kind: str = "robot"
    robot: Robot = field(default_factory=Robot)
    peak_torque_nm: float = 150.0
    family: str = "trapezoid"
    te_s: float = DEFAULT_TE_S
    t2_per_t1: float = 1.0
    switch_fraction: float = 0.5
    ramp_s: float = TWO_STEP_RAMP_S
    source: str = ""
    description: str = ""

    def __post_init__(self):
        for name in ("name", "source", "description"):
            if not isinstance(getattr(self, name), str):
                raise SpecError(f"Swinger.{name}", getattr(self, name), "a string")
        if self.kind not in KINDS:
            raise SpecError("Swinger.kind", self.kind, " or ".join(repr(k) for k in KINDS))
        family = self.family.replace("-", "_") if isinstance(self.family, str) else self.family
        if family not in FAMILIES:
            raise SpecError("Swinger.family", self.family, "'trapezoid' or 'two-step'")
        object.__setattr__(self, "family", family)
        if not isinstance(self.robot, Robot):
            raise SpecError("Swinger.robot", self.robot, "a Robot")
        object.__setattr__(self, "peak_torque_nm", check_number("Swinger.peak_torque_nm", self.peak_torque_nm, 0.0,
                                                                MAX_TORQUE_NM, low_open=True, unit="N m"))
        tu_low = CAPACITY_TU_BOUNDS_S[1]
        object.__setattr__(self, "te_s", check_number("Swinger.te_s", self.te_s, 0.0, tu_low, high_open=True,
                                                      unit=f"s (below the longest Tu, {tu_low:g} s)"))
        object.__setattr__(self, "t2_per_t1", check_number("Swinger.t2_per_t1", self.t2_per_t1, 0.0, 100.0,
                                                           low_open=True))
        object.__setattr__(self, "switch_fraction", check_number("Swinger.switch_fraction", self.switch_fraction,
                                                                 0.0, 1.0, low_open=True, high_open=True))
        object.__setattr__(self, "ramp_s", check_number("Swinger.ramp_s", self.ramp_s, 1.0e-6, 0.1, unit="s"))

    @property
    def plateaus_nm(self) -> tuple[float, float]:
        """(t1, t2) of the two-step at capacity: the larger of the two is the peak torque."""
        r = self.t2_per_t1
        return (self.peak_torque_nm / r, self.peak_torque_nm) if r >= 1.0 else (self.peak_torque_nm,
                                                                                 r * self.peak_torque_nm)

    def capacity_family(self) -> "CapacityFamily":
        """The swinger's torques at its peak, varied in their duration tu_s alone."""
        return CapacityFamily(self)

    def torque_at_capacity(self, tu_s: float):
        """The swinger's torque at its peak, lasting ``tu_s`` (a TrapezoidTorque or a two-step TorqueProfile)."""
        return self.capacity_family().build(tu_s)

    def describe_torque(self) -> str:
        """The preferred torque in words (for tables and the docs)."""
        if self.family == "trapezoid":
            return f"trapezoid, plateau {self.te_s * 1e3:g} ms, peak {self.peak_torque_nm:g} N m"
        t1, t2 = self.plateaus_nm
        return (f"two-step, {t1:.4g} N m then {t2:.4g} N m from {self.switch_fraction:g} of tu "
                f"(ramps {self.ramp_s * 1e3:g} ms)")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (the robot as its fields)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["robot"] = dataclasses.asdict(self.robot)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Swinger":
        data = dict(data)
        robot = data.pop("robot", None)
        if robot is not None and not isinstance(robot, Robot):
            if not isinstance(robot, Mapping):
                raise SpecError("Swinger.robot", robot, "a table of the robot's fields")
            robot = Robot.from_dict(robot)
        return spec_from_mapping(cls, {**data, **({"robot": robot} if robot is not None else {})})


@dataclass(frozen=True)
class CapacityFamily(TorqueFamily, register=False):
    """A swinger's torques at its peak torque, with one free parameter: their duration ``tu_s``.

    The trapezoid's Tu (its plateau the swinger's ``te_s``), or the two-step's tu (the switch at the
    swinger's fraction of it). The bounds are the planner's (40 to 600 ms), narrowed to the
    durations the shape allows (a trapezoid's Tu at least its plateau; a two-step's steps at least
    a ramp long).
    """

    name = "capacity"
    swinger: Swinger = field(default_factory=Swinger)

    @property
    def tu_bounds_s(self) -> tuple[float, float]:
        low, high = CAPACITY_TU_BOUNDS_S
        s = self.swinger
        if s.family == "trapezoid":
            low = max(low, s.te_s)
        else:   # switch >= ramp, switch + ramp <= tu: tu >= ramp / f and tu >= ramp / (1 - f)
            f = s.switch_fraction
            low = max(low, 1.000001 * s.ramp_s / min(f, 1.0 - f))
        return (low, max(low, high))

    @property
    def parameters(self) -> tuple[Parameter]:
        return (Parameter("tu_s", "s", *self.tu_bounds_s, scale=MS, default=0.3),)

    def build(self, tu_s: float):
        s = self.swinger
        if s.family == "trapezoid":
            return TrapezoidTorque(s.peak_torque_nm, tu_s, s.te_s)
        t1, t2 = s.plateaus_nm
        return TorqueProfile.two_step(t1, t2, s.switch_fraction * tu_s, tu_s, s.ramp_s)

    def values_of(self, torque) -> tuple[float]:
        if isinstance(torque, TrapezoidTorque) and self.swinger.family == "trapezoid":
            candidate = (torque.tu_s,)
        else:
            p = torque.profile() if hasattr(torque, "profile") else torque
            candidate = (p.times_s[4],) if len(p.times_s) == 6 else (math.nan,)
        try:
            if math.isfinite(candidate[0]) and self.build(*candidate) == torque:
                return candidate
        except SpecError:
            pass
        raise SpecError("torque", torque, f"a torque of swinger {self.swinger.name}'s at its peak")

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "swinger": self.swinger.name,
                "bounds": {"tu_s": {"unit": "s", "low": self.tu_bounds_s[0], "high": self.tu_bounds_s[1]}}}


def check_within_peak(swinger: Swinger, torque) -> None:
    """SpecError when a torque asks more of the shoulder than the swinger's peak torque (either sign)."""
    p = torque.profile() if hasattr(torque, "profile") else torque
    peak = max(abs(v) for v in p.values_nm)
    if peak > swinger.peak_torque_nm * (1.0 + 1e-12):
        raise SpecError("torque", f"{peak:g} N m at its peak",
                        f"at most swinger {swinger.name}'s peak torque, {swinger.peak_torque_nm:g} N m")


__all__ = ["Swinger", "CapacityFamily", "KINDS", "FAMILIES", "CAPACITY_TU_BOUNDS_S",
           "check_within_peak"]
