"""Integrators as objects that carry their settings and their own check, and the driver that runs one.

:class:`RK4` is the paper's fixed-step classical Runge-Kutta (compiled, with a stability
check against the system's highest frequency); :class:`DOP853` is the adaptive
Dormand-Prince 8(5,3) pair with Hairer's coefficients as scipy ships them, with its
7th-order dense output, for cross-checks and for swings where a fixed step is not good
enough. Both run in the same compiled protocol loop (:func:`flexswing.core.kernels.run_protocol`),
so events, phases and stop rules mean the same for both. :func:`integrate` returns a
:class:`RawSwing`; :mod:`flexswing.simulator.swing` wires specs, protocol and integrator.
A new integrator is a class here plus its step in kernels.py.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from flexswing.core import kernels as K
from flexswing.simulator.compiled import call
from flexswing.core.kernels import ModalSystem
from flexswing.simulator.protocol import Protocol
from flexswing.common.errors import check_number as _check
from flexswing.core.specs import MAX_STEPS, SpecError


@dataclass(eq=False)
class RawSwing:
    """What an integrator produced: samples, phases, each step's interpolant, events, outcome.

    Read-only by convention, not frozen: a frozen dataclass's __init__ costs some 6 us of a
    60 us planner swing (each field through object.__setattr__).
    """

    time_s: np.ndarray
    states: np.ndarray             # (k, dim)
    rates: np.ndarray              # (k, dim): dy/dt at each sample, in the phase that follows it
    wrist_locked: np.ndarray       # (k,) bool
    dense_kind: int                # kernels.INTEGRATOR_*: the form of the interpolants
    stored_dense: np.ndarray       # DOP853: (k - 1, 8, dim); RK4: (1, 4, dim), the release step's
    release_step: int              # RK4: the step cut at the release (its own interpolant), or -1
    dense_step_s: np.ndarray       # (k - 1,) step j's full length h (t = t_j + s h)
    event_names: tuple[str, ...]
    event_times_s: np.ndarray      # NaN where not found
    event_states: np.ndarray       # (rows, dim)
    event_found: np.ndarray        # (rows,) bool
    steps: int
    diverged: bool
    ran_out_of_storage: bool = False
    step_too_small: bool = False
    max_tip_deflection_m: float = math.nan   # largest |phi(L) . q| up to the impact (the end without one)
    max_tip_slope_rad: float = math.nan      # largest |phi'(L) . q| over the same stretch
    # the most negative phi(L) . q at the samples up to the first release or impact (the end without
    # either: kernels.lag_window_end), and its time: the delivery's largest lag (result.delivery_of)
    least_tip_deflection_m: float = math.nan
    least_tip_deflection_time_s: float = math.nan

    @functools.cached_property
    def dense(self) -> np.ndarray:
        """(k - 1, rows, dim): step j's interpolant (RK4's built here from samples and rates)."""
        n = self.dense_step_s.shape[0]
        if self.dense_kind != K.INTEGRATOR_RK4:
            return self.stored_dense[:n]
        ys, fs = self.states, self.rates
        dense = np.empty((n, 4, ys.shape[1]))
        dense[:, 0], dense[:, 1], dense[:, 2], dense[:, 3] = ys[:n], fs[:n], ys[1:n + 1], fs[1:n + 1]
        if 0 <= self.release_step < n:
            dense[self.release_step] = self.stored_dense[0]
        return dense

    def found(self, name: str) -> bool:
        return name in self.event_names and bool(self.event_found[self.event_names.index(name)])

    def event_state(self, name: str) -> np.ndarray:
        return self.event_states[self.event_names.index(name)]

    def event_time(self, name: str) -> float:
        return float(self.event_times_s[self.event_names.index(name)]) if self.found(name) else math.nan


@functools.lru_cache(maxsize=1)
def _dop853_coefficients() -> dict[str, np.ndarray]:
    """Hairer's DOP853 coefficients, as scipy ships them."""
    from scipy.integrate._ivp import dop853_coefficients as c

    def arr(x):
        return np.ascontiguousarray(x, dtype=float)
    return {"a": arr(c.A), "b": arr(c.B), "c": arr(c.C), "e3": arr(c.E3), "e5": arr(c.E5), "d": arr(c.D)}


@dataclass(frozen=True)
class RK4:
    """Classical fixed-step RK4 at ``dt_s``, onto every torque knot and clock event exactly.

    ``check`` refuses a step above the stability limit omega dt = 2.8 of the highest mode.
    """

    dt_s: float = 1.0e-3

    def __post_init__(self):
        object.__setattr__(self, "dt_s", _check("RK4.dt_s", self.dt_s, 1.0e-7, 0.01, unit="s"))

    name = "rk4"
    code = K.INTEGRATOR_RK4

    def settings(self) -> K.IntegratorSettings:
        """The settings as the compiled loop takes them."""
        return K.IntegratorSettings(K.INTEGRATOR_RK4, float(self.dt_s), 0.0, 0.0, math.inf)

    def coefficients(self) -> None:
        """None: RK4's tableau is written into its step."""
        return None

    @property
    def first_step_s(self) -> float:
        return self.dt_s

    def capacity(self, t_end_s: float, n_breaks: int) -> int:
        return int(np.ceil(t_end_s / self.dt_s)) + n_breaks + 8

    def check(self, largest_stable_step_s: float, n_modes: int, field: str = "SimulationOptions.dt_s") -> None:
        """Raise SpecError when the step is above the largest stable step of the system."""
        if self.dt_s > largest_stable_step_s:
            raise SpecError(field, self.dt_s,
                            f"(0, {largest_stable_step_s:.3g}] s: RK4 is unstable above omega dt = 2.8 for the "
                            f"highest of {n_modes} modes; the largest stable step is {largest_stable_step_s:.3g} s")

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "dt_s": self.dt_s}


@dataclass(frozen=True)
class DOP853:
    """Adaptive Dormand-Prince 8(5,3) with error control ``rtol``, ``atol`` and a step cap.

    Needs no stability check: the error control keeps every step accurate.
    """

    rtol: float = 1.0e-11
    atol: float = 1.0e-11
    max_step_s: float = 0.01

    def __post_init__(self):
        object.__setattr__(self, "rtol", _check("DOP853.rtol", self.rtol, 1.0e-14, 1.0e-2, unit=""))
        object.__setattr__(self, "atol", _check("DOP853.atol", self.atol, 1.0e-16, 1.0e-2, unit=""))
        object.__setattr__(self, "max_step_s", _check("DOP853.max_step_s", self.max_step_s, 1.0e-6, 1.0, unit="s"))

    name = "dop853"
    code = K.INTEGRATOR_DOP853

    def settings(self) -> K.IntegratorSettings:
        """The settings as the compiled loop takes them."""
        return K.IntegratorSettings(K.INTEGRATOR_DOP853, 0.0, float(self.rtol), float(self.atol),
                                    float(self.max_step_s))

    def coefficients(self) -> K.DOP853Coefficients:
        """Hairer's coefficients, as the compiled step takes them."""
        return K.DOP853Coefficients(**_dop853_coefficients())

    @property
    def first_step_s(self) -> float:
        return min(1.0e-4, self.max_step_s)

    def capacity(self, t_end_s: float, n_breaks: int) -> int:
        return 20_000 + n_breaks

    def check(self, largest_stable_step_s: float, n_modes: int, field: str = "") -> None:
        """Nothing to check: the step follows the error estimate."""

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "rtol": self.rtol, "atol": self.atol, "max_step_s": self.max_step_s}


@dataclass(frozen=True)
class ExactEngine:
    """The geometrically exact engine's settings (:mod:`flexswing.simulator.exact`, Exudyn): ANCF
    cable elements, the implicit trapezoidal rule's fixed step and the axial stiffness EA
    (None: the engine's default). Not a step of the compiled loop: the record of how an
    exact swing was integrated."""

    n_elements: int = 16
    dt_s: float = 5.0e-5
    axial_stiffness_n: float | None = None
    name: str = field(default="exact", init=False)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "n_elements": self.n_elements, "dt_s": self.dt_s,
                "axial_stiffness_n": self.axial_stiffness_n}


Integrator = RK4 | DOP853


def integrator_from_dict(data: Mapping[str, Any]) -> Integrator | ExactEngine:
    kind = {"rk4": RK4, "dop853": DOP853, "exact": ExactEngine}.get(str(data.get("name")))
    if kind is None:
        raise SpecError("integrator.name", data.get("name"), "'rk4', 'dop853' or 'exact'")
    return kind(**{k: v for k, v in data.items() if k != "name"})


def integrate(system: ModalSystem, protocol: Protocol, integrator: Integrator, y0: np.ndarray, t_end_s: float,
              breaks: np.ndarray, post_impact_s: float, keep_steps: bool = True,
              packed: K.PackedSystem | None = None, single_swing: bool = False) -> RawSwing:
    """Run one swing: the protocol's events in the integrator's steps, up to ``t_end_s``.

    ``keep_steps`` False keeps the events and the final state only (for planners and sweeps).
    ``packed`` is ``K.pack_system(system)`` made once for many swings of one club (the
    torque is taken from ``system``); None packs it here. ``single_swing`` True may run the
    loop interpreted while the kernels first compile (:func:`flexswing.simulator.compiled.kernels`).
    """
    if packed is None:
        packed = K.pack_system(system)
    dim = y0.shape[0]
    rows = K.DENSE_ROWS[integrator.code]
    capacity = integrator.capacity(t_end_s, breaks.shape[0]) if keep_steps else 1
    capacity = min(capacity, MAX_STEPS + breaks.shape[0] + 8) if keep_steps else 2
    while True:
        out_t = np.empty(capacity)
        out_y = np.empty((capacity, dim))
        out_locked = np.empty(capacity, dtype=np.bool_)
        out_rate = np.empty((capacity, dim))
        out_dense = np.empty((max(capacity - 1, 1) if keep_steps and integrator.code != K.INTEGRATOR_RK4 else 1,
                              rows, dim))
        out_h = np.empty(max(capacity - 1, 1))
        n_ev = protocol.table.shape[0]
        ev_t = np.empty(n_ev)
        ev_y = np.full((n_ev, dim), np.nan)
        ev_found = np.zeros(n_ev, dtype=np.bool_)
        extremes = np.zeros(K.N_EXTREMES)
        k, outcome, steps, release_step = call(
            "run_protocol",
            integrator.settings(), integrator.coefficients(), integrator.code, float(integrator.first_step_s),
            np.ascontiguousarray(y0, dtype=float), True, float(t_end_s), np.ascontiguousarray(breaks, dtype=float),
            packed.buffer, packed.layout, packed.floats, packed.stiffened, system.torque_times_s,
            system.torque_values_nm, protocol.table, protocol.params, protocol.weights, float(post_impact_s),
            bool(keep_steps), out_t, out_y, out_rate, out_locked, out_dense, out_h, ev_t, ev_y, ev_found, extremes,
            single_swing=single_swing)
        if outcome == K.OUTCOME_FULL and integrator.code == K.INTEGRATOR_DOP853 and capacity < MAX_STEPS:
            capacity = min(4 * capacity, MAX_STEPS)  # an adaptive run needed more steps than guessed
            continue
        break
    n_dense = max(k - 1, 0) if keep_steps else 0
    return RawSwing(out_t[:k], out_y[:k], out_rate[:k], out_locked[:k], integrator.code, out_dense, int(release_step),
                    out_h[:n_dense],
                    protocol.names, ev_t, ev_y, ev_found, steps, diverged=outcome == K.OUTCOME_DIVERGED,
                    ran_out_of_storage=outcome == K.OUTCOME_FULL,
                    step_too_small=outcome == K.OUTCOME_STEP_TOO_SMALL,
                    max_tip_deflection_m=float(extremes[0]), max_tip_slope_rad=float(extremes[1]),
                    least_tip_deflection_m=float(extremes[2]), least_tip_deflection_time_s=float(extremes[3]))


__all__ = ["RK4", "DOP853", "ExactEngine", "Integrator", "RawSwing", "integrate", "integrator_from_dict"]
