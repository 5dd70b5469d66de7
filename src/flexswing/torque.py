"""The shoulder torque: a piecewise-linear profile, its constructors, and torque families.

The compiled core only ever sees a :class:`TorqueProfile` (knot times and values); every
shape is a constructor of one: the paper's trapezoid (:class:`TrapezoidTorque`, a spec of
its own because the planner and the command line speak in Tmax, Tu, Te), a two-step
modulated torque, or a measured table. The formula is :func:`flexswing.kernels.torque_at`,
shared by the compiled loop and Python. A :class:`TorqueFamily` names the parameters a
planner varies (with their bounds) and builds a torque from them.
"""

from __future__ import annotations

import contextlib

import functools
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from . import kernels as K
from .specs import SpecError, _check, _from_mapping

MAX_KNOTS = 100_000


@dataclass(frozen=True)
class TorqueProfile:
    """Shoulder torque Q1(t) [N m], linear between knots ``(times_s[k], values_nm[k])``.

    Zero before the first knot and from the last knot on; at a repeated knot time (a
    jump) the later value holds. Times must not decrease; the integrator steps onto
    every knot exactly.
    """

    times_s: tuple[float, ...]
    values_nm: tuple[float, ...]

    def __post_init__(self):
        times = tuple(_check(f"TorqueProfile.times_s[{k}]", t, 0.0, 20.0, unit="s") for k, t in enumerate(self.times_s))
        values = tuple(_check(f"TorqueProfile.values_nm[{k}]", v, -5000.0, 5000.0, unit="N m")
                       for k, v in enumerate(self.values_nm))
        if len(times) != len(values) or not 2 <= len(times) <= MAX_KNOTS:
            raise SpecError("TorqueProfile.times_s", f"{len(times)} times and {len(values)} values",
                            f"equal numbers of times and values, 2 to {MAX_KNOTS}")
        for k in range(1, len(times)):
            if times[k] < times[k - 1]:
                raise SpecError(f"TorqueProfile.times_s[{k}]", times[k],
                                f"[{times[k - 1]:g}, 20] s (times must not decrease)")
        object.__setattr__(self, "times_s", times)
        object.__setattr__(self, "values_nm", values)

    @classmethod
    def trapezoid(cls, tmax_nm: float, tu_s: float, te_s: float) -> "TorqueProfile":
        """The paper's symmetric trapezoid: rise over (Tu - Te)/2, hold Tmax for Te, fall to zero at Tu."""
        return TrapezoidTorque(tmax_nm, tu_s, te_s).profile()

    @classmethod
    def two_step(cls, first_nm: float, second_nm: float, switch_s: float, end_s: float,
                 ramp_s: float = 1.0e-3) -> "TorqueProfile":
        """A two-step modulated torque: ``first_nm`` until ``switch_s``, then ``second_nm`` until ``end_s``.

        Each change takes ``ramp_s`` (a motor cannot jump; and a jump costs the fixed-step
        integrator its order in the step that ends on it, see :func:`flexswing.kernels.torque_at`).
        """
        ramp = _check("TorqueProfile.ramp_s", ramp_s, 1.0e-6, 0.1, unit="s")
        switch = _check("TorqueProfile.switch_s", switch_s, ramp, 20.0, unit="s (after the first ramp)")
        end = _check("TorqueProfile.end_s", end_s, switch + ramp, 20.0, unit="s (after switch_s and its ramp)")
        return cls((0.0, ramp, switch, switch + ramp, end, end + ramp),
                   (0.0, first_nm, first_nm, second_nm, second_nm, 0.0))

    @classmethod
    def from_table(cls, times_s: Sequence[float], values_nm: Sequence[float]) -> "TorqueProfile":
        """A measured torque table (for example a robot's logged shoulder torque)."""
        return cls(tuple(float(t) for t in times_s), tuple(float(v) for v in values_nm))

    def profile(self) -> "TorqueProfile":
        return self

    @property
    def corner_times_s(self) -> tuple[float, ...]:
        """Knot times after the start: the integrator steps onto each exactly."""
        return tuple(sorted(set(self.times_s) - {0.0}))

    def __call__(self, t_s: float) -> float:
        """Torque at time t_s [s], in N m (the compiled core's formula)."""
        return K.torque_at.py_func(float(t_s), np.asarray(self.times_s), np.asarray(self.values_nm))

    def to_dict(self) -> dict[str, Any]:
        return {"shape": "profile", "times_s": list(self.times_s), "values_nm": list(self.values_nm)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TorqueProfile":
        data = {k: v for k, v in data.items() if k != "shape"}
        return cls.from_table(data.get("times_s", ()), data.get("values_nm", ()))


@contextlib.contextmanager
def _milliseconds_hint():
    """A time of 5 to 5,000 "seconds" is most likely milliseconds: say so in the SpecError."""
    try:
        yield
    except SpecError as exc:
        v = exc.value
        if isinstance(v, (int, float)) and not isinstance(v, bool) and 5.0 < v <= 5000.0:
            raise SpecError(exc.field_name, v, f"{exc.allowed}; {v:g} looks like milliseconds: "
                                                f"{v / 1000:g} s?") from None
        raise


def trapezoid_knots(tmax_nm, tu_s, te_s) -> tuple[tuple, tuple]:
    """The trapezoid's knots (times, values): (0, 0), (r, Tmax), (r + Te, Tmax), (Tu, 0) with the
    ramp r = (Tu - Te) / 2; elementwise on arrays (the batched loop's trapezoids)."""
    r = 0.5 * (tu_s - te_s)
    return (0.0, r, r + te_s, tu_s), (0.0, tmax_nm, tmax_nm, 0.0)


@dataclass(frozen=True)
class TrapezoidTorque:
    """Shoulder torque: a symmetric trapezoid of height ``tmax_nm``, base ``tu_s``, plateau ``te_s``.

    The torque rises linearly over (Tu - Te)/2, holds Tmax for Te, falls linearly over
    (Tu - Te)/2 and is zero after Tu. Tu = Te is a rectangular pulse. The core integrates
    its :meth:`profile`.
    """

    tmax_nm: float = 100.0
    tu_s: float = 0.116
    te_s: float = 0.050

    def __post_init__(self):
        object.__setattr__(self, "tmax_nm", _check("TrapezoidTorque.tmax_nm", self.tmax_nm, 0.0, 5000.0, unit="N m"))
        with _milliseconds_hint():
            object.__setattr__(self, "te_s", _check("TrapezoidTorque.te_s", self.te_s, 0.0, 5.0, unit="s"))
            object.__setattr__(self, "tu_s", _check("TrapezoidTorque.tu_s", self.tu_s, self.te_s, 5.0,
                                                    low_open=self.te_s == 0.0, unit="s (at least te_s)"))

    @property
    def ramp_s(self) -> float:
        return trapezoid_knots(self.tmax_nm, self.tu_s, self.te_s)[0][1]

    def profile(self) -> TorqueProfile:
        """The trapezoid as knots (0, 0), (r, Tmax), (r + Te, Tmax), (Tu, 0), r the ramp time (built once)."""
        return self._profile

    @functools.cached_property
    def _profile(self) -> TorqueProfile:
        return TorqueProfile(*trapezoid_knots(self.tmax_nm, self.tu_s, self.te_s))

    @property
    def corner_times_s(self) -> tuple[float, ...]:
        """Times where the torque's slope changes; the integrator steps onto each exactly."""
        return self.profile().corner_times_s

    def __call__(self, t_s: float) -> float:
        """Torque at time t_s [s], in N m."""
        return self.profile()(t_s)

    def to_dict(self) -> dict[str, Any]:
        return {"tmax_nm": self.tmax_nm, "tu_s": self.tu_s, "te_s": self.te_s}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TrapezoidTorque":
        return _from_mapping(cls, {k: v for k, v in data.items() if k != "shape"})


Torque = TrapezoidTorque | TorqueProfile


def torque_to_dict(torque: Torque) -> dict[str, Any]:
    """A torque as JSON-ready data, with its shape named."""
    d = torque.to_dict()
    return d if "shape" in d else {"shape": "trapezoid", **d}


def torque_from_dict(data: Mapping[str, Any]) -> Torque:
    """Inverse of :func:`torque_to_dict` (a dict without ``shape`` is a trapezoid)."""
    shape = data.get("shape", "trapezoid")
    if shape == "trapezoid":
        return TrapezoidTorque.from_dict(data)
    if shape == "profile":
        return TorqueProfile.from_dict(data)
    raise SpecError("torque.shape", shape, "'trapezoid' or 'profile'")


@dataclass(frozen=True)
class Parameter:
    """A named, bounded parameter of a torque family."""

    name: str
    unit: str
    low: float
    high: float


@dataclass(frozen=True)
class TrapezoidFamily:
    """The planner's torque family: trapezoids with a fixed plateau, varied in (tmax_nm, tu_s).

    ``parameters`` names them with their bounds; :meth:`build` makes the torque. Another
    family (a two-step torque, say) is another class with the same three members.
    """

    te_s: float = 0.050
    tmax_bounds_nm: tuple[float, float] = (20.0, 500.0)
    tu_bounds_s: tuple[float, float] = (0.040, 0.600)

    @property
    def parameters(self) -> tuple[Parameter, Parameter]:
        return (Parameter("tmax_nm", "N m", *self.tmax_bounds_nm),
                Parameter("tu_s", "s", max(self.tu_bounds_s[0], self.te_s), self.tu_bounds_s[1]))

    def build(self, tmax_nm: float, tu_s: float) -> TrapezoidTorque:
        return TrapezoidTorque(tmax_nm, tu_s, self.te_s)


__all__ = ["TorqueProfile", "TrapezoidTorque", "Torque", "TrapezoidFamily", "Parameter", "trapezoid_knots",
           "torque_to_dict", "torque_from_dict"]
