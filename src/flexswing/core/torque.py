"""The shoulder torque: a piecewise-linear profile, its constructors, and torque families.

The compiled core only ever sees a :class:`TorqueProfile` (knot times and values); every
shape is a constructor of one: the paper's trapezoid (:class:`TrapezoidTorque`, a spec of
its own because the planner and the command line speak in Tmax, Tu, Te), a two-step
modulated torque, or a measured table. The formula is :func:`flexswing.core.kernels.torque_at`,
shared by the compiled loop and Python. A :class:`TorqueFamily` names the parameters a
planner varies (with their bounds) and builds a torque from them: :class:`TrapezoidFamily`
(the planner's default) and :class:`TwoStepFamily`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from flexswing.common.errors import check_number as _check, spec_from_mapping as _from_mapping
from flexswing.common.errors import SpecError

MAX_KNOTS = 100_000
MAX_TORQUE_NM = 5000.0   # the largest shoulder torque any torque takes [N m] (either sign for a profile)
TWO_STEP_RAMP_S = 1.0e-3   # a two-step torque's default ramp: a motor cannot jump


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
        values = tuple(_check(f"TorqueProfile.values_nm[{k}]", v, -MAX_TORQUE_NM, MAX_TORQUE_NM, unit="N m")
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
                 ramp_s: float = TWO_STEP_RAMP_S) -> "TorqueProfile":
        """A two-step modulated torque: ``first_nm`` until ``switch_s``, then ``second_nm`` until ``end_s``.

        Each change takes ``ramp_s`` (a motor cannot jump; and a jump costs the fixed-step
        integrator its order in the step that ends on it, see :func:`flexswing.core.kernels.torque_at`).
        """
        first_nm = _check("TorqueProfile.first_nm", first_nm, -MAX_TORQUE_NM, MAX_TORQUE_NM, unit="N m")
        second_nm = _check("TorqueProfile.second_nm", second_nm, -MAX_TORQUE_NM, MAX_TORQUE_NM, unit="N m")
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
        from flexswing.core import kernels as K   # numba: imported on first use, not by the command line

        return K.uncompiled(K.torque_at)(float(t_s), np.asarray(self.times_s), np.asarray(self.values_nm))

    def to_dict(self) -> dict[str, Any]:
        return {"shape": "profile", "times_s": list(self.times_s), "values_nm": list(self.values_nm)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TorqueProfile":
        data = {k: v for k, v in data.items() if k != "shape"}
        return cls.from_table(data.get("times_s", ()), data.get("values_nm", ()))


@contextlib.contextmanager
def milliseconds_hint():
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


def trapezoid_arrays(tmax_nm, tu_s, te_s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three torque parameters broadcast to one length, each checked as TrapezoidTorque checks it (numpy
    only: a sweep checks its trapezoids with it before loading the batched loop)."""
    try:
        tmax, tu, te = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in (tmax_nm, tu_s, te_s)))
    except (TypeError, ValueError) as err:
        raise SpecError("tmax_nm, tu_s, te_s", "arrays", f"numbers or arrays of one length ({err})") from None
    if tmax.ndim != 1:
        raise SpecError("tmax_nm", f"an array of shape {tmax.shape}", "one-dimensional arrays")
    bad_t = ~((tmax >= 0.0) & (tmax <= MAX_TORQUE_NM))
    bad_e = ~((te >= 0.0) & (te <= 5.0))
    bad_u = ~((tu >= te) & (tu <= 5.0) & ((tu > 0.0) | (te > 0.0) | (tu > te)))
    for name, bad, allowed, values in (("tmax_nm", bad_t, f"0 to {MAX_TORQUE_NM:g} N m", tmax), ("te_s", bad_e, "0 to 5 s", te),
                                       ("tu_s", bad_u, "te_s to 5 s (and above 0)", tu)):
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise SpecError(name, float(values[k]), f"{allowed} (swing {k} of {len(tmax)})")
    return (np.ascontiguousarray(tmax), np.ascontiguousarray(tu), np.ascontiguousarray(te))


# The paper's trapezoid: Tmax 100 N m, Tu 116 ms, Te 50 ms. Every default Te in the package is DEFAULT_TE_S.
# The planner's search box, by default (PlanBounds, the trapezoid family, a swinger at capacity): Tmax [N m], Tu [s].
PLAN_TMAX_BOUNDS_NM = (20.0, 500.0)
PLAN_TU_BOUNDS_S = (0.040, 0.600)
DEFAULT_TMAX_NM = 100.0
DEFAULT_TU_S = 0.116
DEFAULT_TE_S = 0.050


@dataclass(frozen=True)
class TrapezoidTorque:
    """Shoulder torque: a symmetric trapezoid of height ``tmax_nm``, base ``tu_s``, plateau ``te_s``.

    The torque rises linearly over (Tu - Te)/2, holds Tmax for Te, falls linearly over
    (Tu - Te)/2 and is zero after Tu. Tu = Te is a rectangular pulse. The core integrates
    its :meth:`profile`.
    """

    tmax_nm: float = DEFAULT_TMAX_NM
    tu_s: float = DEFAULT_TU_S
    te_s: float = DEFAULT_TE_S

    def __post_init__(self):
        object.__setattr__(self, "tmax_nm", _check("TrapezoidTorque.tmax_nm", self.tmax_nm, 0.0, MAX_TORQUE_NM, unit="N m"))
        with milliseconds_hint():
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
    """A named, bounded parameter of a torque family (SI value in [low, high]; low == high: fixed).

    The planners and the corrections work in ``value * scale`` (seconds as milliseconds)
    so that every unknown is O(1)-O(100), and take finite differences of ``step`` in those
    working units (0.25 N m, 0.25 ms). ``default`` is the value a sweep that does not
    sweep the parameter takes (:attr:`sweep_default`).
    """

    name: str
    unit: str
    low: float
    high: float
    scale: float = 1.0
    step: float = 0.25
    default: float | None = None

    @property
    def fixed(self) -> bool:
        """The bounds leave one value: the parameter is not varied."""
        return self.low == self.high

    @property
    def sweep_default(self) -> float:
        """The value when not swept: the bound of a fixed parameter, else ``default`` clipped to the
        bounds (the middle of the bounds when there is none)."""
        if self.fixed:
            return self.low
        if self.default is None:
            return 0.5 * (self.low + self.high)
        return min(max(float(self.default), self.low), self.high)


MS = 1.0e3   # seconds -> the working unit of a time parameter, milliseconds
TORQUE_FAMILIES: dict[str, type] = {}   # family name -> class, in definition order


class TorqueFamily:
    """A torque family: named, bounded parameters and :meth:`build` (their values -> a torque).

    A subclass sets ``name``, gives ``parameters`` (:class:`Parameter`, in the order
    ``build`` takes them) and :meth:`values_of` (a torque of the family -> its values), and
    registers itself under its name. The planners and the corrections vary the free
    parameters (those whose bounds differ) in working units (:meth:`working`,
    :meth:`values_at`); a fixed parameter stays at its bound.
    """

    name = ""

    def __init_subclass__(cls, register: bool = True, **kwargs):
        """Register the family under its name (``register=False``: a planner's inner family, not for users)."""
        super().__init_subclass__(**kwargs)
        if register:
            TORQUE_FAMILIES[cls.name] = cls

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        raise NotImplementedError

    def build(self, *values: float) -> "TorqueProfile | TrapezoidTorque":
        """The torque at these parameter values (SI, in the order of :attr:`parameters`)."""
        raise NotImplementedError

    def values_of(self, torque) -> tuple[float, ...]:
        """The parameter values of a torque of this family (SpecError for another torque)."""
        raise NotImplementedError

    @property
    def sweep_parameters(self) -> tuple[Parameter, ...]:
        """The parameters a sweep grids, in the grid's order (the last varies fastest): by default
        :attr:`parameters`; a sweep builds each swing's torque with :meth:`sweep_torque`."""
        return self.parameters

    def sweep_torque(self, *values: float) -> "TorqueProfile | TrapezoidTorque":
        """The torque at these values of :attr:`sweep_parameters` (SI, in their order)."""
        return self.build(*values)

    def named(self, values: Sequence[float]) -> dict[str, float]:
        """The values by parameter name."""
        return {p.name: float(v) for p, v in zip(self.parameters, values)}

    @property
    def free(self) -> tuple[Parameter, ...]:
        """The parameters a planner varies: those whose bounds differ."""
        return tuple(p for p in self.parameters if not p.fixed)

    def working(self, values: Sequence[float]) -> np.ndarray:
        """The free parameters' values in working units (value * scale)."""
        return np.array([v * p.scale for p, v in zip(self.parameters, values) if not p.fixed])

    def values_at(self, x: Sequence[float]) -> tuple[float, ...]:
        """All parameter values (SI) at the working vector x of the free ones; a fixed one at its bound."""
        it = iter(x)
        return tuple(p.low if p.fixed else float(next(it)) * (1.0 / p.scale) for p in self.parameters)

    def with_free(self, x: Sequence[float]) -> tuple[float, ...]:
        """All parameter values (SI) with the free ones from x (SI, in order); a fixed one at its bound."""
        it = iter(x)
        return tuple(p.low if p.fixed else float(next(it)) for p in self.parameters)

    def working_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The free parameters' bounds in working units."""
        return (np.array([p.low * p.scale for p in self.free]), np.array([p.high * p.scale for p in self.free]))

    def working_steps(self) -> tuple[float, ...]:
        """The free parameters' finite-difference steps in working units."""
        return tuple(p.step for p in self.free)

    def describe(self, values: Sequence[float], digits: int = 2) -> str:
        """The values in words, each in its working unit (times in ms), for messages."""
        return ", ".join(f"{p.name} {v * p.scale:.{digits}f} {'ms' if p.scale == MS else p.unit}"
                         for p, v in zip(self.parameters, values))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the family's name, its settings (its fields) and each parameter's unit and bounds."""
        settings = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return {"name": self.name, **{k: list(v) if isinstance(v, tuple) else v for k, v in settings.items()},
                "bounds": {p.name: {"unit": p.unit, "low": p.low, "high": p.high} for p in self.parameters}}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TorqueFamily":
        """Inverse of :meth:`to_dict` (the family by its name; ``bounds`` and ``parameters`` are derived, not read)."""
        name = data.get("name")
        if name not in TORQUE_FAMILIES:
            raise SpecError("family.name", name, ", ".join(TORQUE_FAMILIES))
        kind = TORQUE_FAMILIES[name]
        kw = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items() if k not in ("name", "bounds", "parameters")}
        return _from_mapping(kind, kw)


def bounds_within(name: str, bounds, low: float, high: float, unit: str) -> tuple[float, float]:
    """A (low, high) pair within [low, high], low <= high, as floats."""
    if isinstance(bounds, (str, bytes)) or not hasattr(bounds, "__len__") or len(bounds) != 2:
        raise SpecError(name, bounds, f"(low, high) within [{low:g}, {high:g}] {unit}")
    lo = _check(f"{name}[0]", bounds[0], low, high, unit=unit)
    hi = _check(f"{name}[1]", bounds[1], lo, high, unit=f"{unit} (at least the low bound)")
    return (lo, hi)


@dataclass(frozen=True)
class TrapezoidFamily(TorqueFamily):
    """The planner's torque family: trapezoids with a fixed plateau, varied in (tmax_nm, tu_s).

    ``parameters`` names them with their bounds; :meth:`build` makes the torque. The
    default family of :func:`flexswing.plan`, :func:`flexswing.correct_plan` and the sweeps.
    """

    name = "trapezoid"
    te_s: float = DEFAULT_TE_S
    tmax_bounds_nm: tuple[float, float] = PLAN_TMAX_BOUNDS_NM
    tu_bounds_s: tuple[float, float] = PLAN_TU_BOUNDS_S

    @property
    def parameters(self) -> tuple[Parameter, Parameter]:
        return (Parameter("tmax_nm", "N m", *self.tmax_bounds_nm),
                Parameter("tu_s", "s", max(self.tu_bounds_s[0], self.te_s), self.tu_bounds_s[1], scale=MS))

    def build(self, tmax_nm: float, tu_s: float) -> TrapezoidTorque:
        return TrapezoidTorque(tmax_nm, tu_s, self.te_s)

    @property
    def sweep_parameters(self) -> tuple[Parameter, Parameter, Parameter]:
        """A sweep grids the plateau too: (tmax_nm, tu_s, te_s) over TrapezoidTorque's ranges, by default
        the paper's Tmax and Tu and this family's plateau."""
        return (Parameter("tmax_nm", "N m", 0.0, MAX_TORQUE_NM, default=DEFAULT_TMAX_NM),
                Parameter("tu_s", "s", 0.0, 5.0, scale=MS, default=DEFAULT_TU_S),
                Parameter("te_s", "s", 0.0, 5.0, scale=MS, default=self.te_s))

    def sweep_torque(self, tmax_nm: float, tu_s: float, te_s: float) -> TrapezoidTorque:
        return TrapezoidTorque(tmax_nm, tu_s, te_s)

    def describe(self, values: Sequence[float], digits: int = 2) -> str:
        return f"Tmax {values[0]:.{digits}f} N m, Tu {values[1] * MS:.{digits}f} ms"

    def values_of(self, torque) -> tuple[float, float]:
        """(Tmax, Tu) of a trapezoid with this family's plateau."""
        if not isinstance(torque, TrapezoidTorque) or torque.te_s != self.te_s:
            raise SpecError("torque", torque, f"a TrapezoidTorque with te_s = {self.te_s:g} s")
        return (torque.tmax_nm, torque.tu_s)


@dataclass(frozen=True)
class TwoStepFamily(TorqueFamily):
    """Two-step torques (:meth:`TorqueProfile.two_step`): ``t1_nm`` until ``switch_s``, then ``t2_nm`` until ``tu_s``.

    Each change takes ``ramp_s``. Every parameter has its bounds; equal bounds fix it (by
    default the ramp, at the two-step's own default). A correction varies exactly two
    free parameters (a plan of more would need an objective for the others).
    """

    name = "two_step"
    t1_bounds_nm: tuple[float, float] = (0.0, 500.0)
    t2_bounds_nm: tuple[float, float] = (0.0, 500.0)
    switch_bounds_s: tuple[float, float] = (0.005, 0.5)
    tu_bounds_s: tuple[float, float] = (0.010, 0.600)
    ramp_bounds_s: tuple[float, float] = (TWO_STEP_RAMP_S, TWO_STEP_RAMP_S)

    def __post_init__(self):
        for name, low, high, unit in (("t1_bounds_nm", -MAX_TORQUE_NM, MAX_TORQUE_NM, "N m"),
                                      ("t2_bounds_nm", -MAX_TORQUE_NM, MAX_TORQUE_NM, "N m"),
                                      ("switch_bounds_s", 0.0, 20.0, "s"), ("tu_bounds_s", 0.0, 20.0, "s"),
                                      ("ramp_bounds_s", 1.0e-6, 0.1, "s")):
            object.__setattr__(self, name, bounds_within(f"TwoStepFamily.{name}", getattr(self, name), low, high, unit))

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        return (Parameter("t1_nm", "N m", *self.t1_bounds_nm, default=DEFAULT_TMAX_NM),
                Parameter("t2_nm", "N m", *self.t2_bounds_nm, default=DEFAULT_TMAX_NM),
                Parameter("switch_s", "s", *self.switch_bounds_s, scale=MS, default=0.5 * DEFAULT_TU_S),
                Parameter("tu_s", "s", *self.tu_bounds_s, scale=MS, default=DEFAULT_TU_S),
                Parameter("ramp_s", "s", *self.ramp_bounds_s, scale=MS, default=TWO_STEP_RAMP_S))

    def build(self, t1_nm: float, t2_nm: float, switch_s: float, tu_s: float, ramp_s: float) -> TorqueProfile:
        return TorqueProfile.two_step(t1_nm, t2_nm, switch_s, tu_s, ramp_s)

    def values_of(self, torque) -> tuple[float, ...]:
        """(t1, t2, switch, Tu, ramp) read from a two-step profile's knots."""
        p = torque.profile() if hasattr(torque, "profile") else torque
        t, v = p.times_s, p.values_nm
        if len(t) == 6:
            values = (v[1], v[3], t[2], t[4], t[1])
            try:
                if self.build(*values) == p:
                    return values
            except SpecError:
                pass
        raise SpecError("torque", torque, "a two-step TorqueProfile (TorqueProfile.two_step)")


@dataclass(frozen=True)
class TwoStepShape(TorqueFamily, register=False):
    """Two-step torques of one shape, varied in (t1_nm, tu_s): t2 = ``t2_per_t1`` t1, the switch at
    ``switch_fraction`` tu, the ramp ``base``'s (fixed).

    The planner's inner family when it optimises a two-step torque (:mod:`flexswing.planning.optimise`):
    the two conditions (speed, posture) fix t1 and tu for each shape. The bounds of t1 and tu are
    those that keep t2 and the switch within ``base``'s bounds (and the steps at least a ramp long).
    """

    name = "two_step_shape"
    base: TwoStepFamily = TwoStepFamily()
    t2_per_t1: float = 1.0
    switch_fraction: float = 0.5

    def __post_init__(self):
        if not isinstance(self.base, TwoStepFamily):
            raise SpecError("TwoStepShape.base", self.base, "a TwoStepFamily")
        ramp = self.base.parameters[4]
        if not ramp.fixed:
            raise SpecError("TwoStepShape.base.ramp_bounds_s", self.base.ramp_bounds_s, "equal bounds (a fixed ramp)")
        object.__setattr__(self, "t2_per_t1", _check("TwoStepShape.t2_per_t1", self.t2_per_t1, 0.0, 100.0,
                                                     low_open=True))
        object.__setattr__(self, "switch_fraction", _check("TwoStepShape.switch_fraction", self.switch_fraction,
                                                           0.0, 1.0, low_open=True, high_open=True))

    @property
    def ramp_s(self) -> float:
        return self.base.ramp_bounds_s[0]

    @property
    def parameters(self) -> tuple[Parameter, Parameter]:
        t1, t2, switch, tu, _ = self.base.parameters
        r, f, ramp = self.t2_per_t1, self.switch_fraction, self.ramp_s
        t1_low, t1_high = max(t1.low, t2.low / r), min(t1.high, t2.high / r)
        tu_low = max(tu.low, switch.low / f, ramp / min(f, 1.0 - f))
        tu_high = min(tu.high, switch.high / f)
        if not (t1_low <= t1_high and tu_low <= tu_high):
            raise SpecError("TwoStepShape", f"t2/t1 {r:g}, switch fraction {f:g}",
                            "a shape whose t2 and switch can stay within the family's bounds")
        return (Parameter("t1_nm", "N m", t1_low, t1_high, default=t1.default),
                Parameter("tu_s", "s", tu_low, tu_high, scale=MS, default=tu.default))

    def build(self, t1_nm: float, tu_s: float) -> TorqueProfile:
        return self.base.build(t1_nm, self.t2_per_t1 * t1_nm, self.switch_fraction * tu_s, tu_s, self.ramp_s)

    def values_of(self, torque) -> tuple[float, float]:
        """(t1, tu) of a two-step torque of this shape."""
        t1, _, _, tu, _ = self.base.values_of(torque)
        if self.build(t1, tu) != torque.profile():
            raise SpecError("torque", torque, f"a two-step torque with t2/t1 {self.t2_per_t1:g}, the switch at "
                                              f"{self.switch_fraction:g} tu and {self.ramp_s * MS:g} ms ramps")
        return (t1, tu)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "base": self.base.to_dict(), "t2_per_t1": self.t2_per_t1,
                "switch_fraction": self.switch_fraction,
                "bounds": {p.name: {"unit": p.unit, "low": p.low, "high": p.high} for p in self.parameters}}


__all__ = ["TorqueProfile", "TrapezoidTorque", "milliseconds_hint", "Torque", "trapezoid_knots", "trapezoid_arrays", "TorqueFamily", "TrapezoidFamily", "TwoStepFamily", "TwoStepShape", "Parameter", "bounds_within",
           "TORQUE_FAMILIES", "DEFAULT_TMAX_NM", "DEFAULT_TU_S", "DEFAULT_TE_S", "MAX_TORQUE_NM",
           "torque_to_dict", "torque_from_dict"]
