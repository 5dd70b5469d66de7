"""One swing: specs -> modes -> modal system -> protocol -> integrator -> SwingResult.

:func:`simulate` is the package's entry point for one swing; :class:`PreparedSwing` builds
the modes, the modal system, the protocol and the start state of a club once, for many
torques. The phases and events themselves are the protocol's (:mod:`flexswing.protocol`),
run by the integrator's compiled loop.
"""

from __future__ import annotations

import functools
import math
from types import MappingProxyType

import numpy as np

from . import kernels as K
from .dynamics import largest_stable_step_s, modal_system, state_size, static_deflection, with_torque
from .integrators import DOP853, RK4, Integrator, RawSwing, integrate
from .modes import shaft_modes
from .protocol import IMPACT, RELEASE, THETA_IM, swing_protocol
from .result import DenseOutput, Keep, SwingEvent, SwingResult, SwingStatus, _readonly
from .specs import (Club, InitialShaft, NeverRelease, ReleaseAtZeroCrossing, ReleaseRule, Robot, ShaftModel,
                    SimulationOptions, SpecError, shaft_model_from)
from .torque import TorqueProfile, TrapezoidTorque

METHODS = ("rk4", "adaptive")


def keep_from(value) -> Keep:
    """``keep`` as a Keep, or SpecError naming the allowed values."""
    try:
        return Keep(value)
    except ValueError:
        raise SpecError("keep", value, "'steps' (histories and dense output) or 'events'") from None


def integrator_for(method: str, options: SimulationOptions) -> Integrator:
    """The integrator a method name stands for: 'rk4' at the options' step, 'adaptive' DOP853 at 1e-11."""
    if method == "rk4":
        return RK4(options.dt_s)
    if method == "adaptive":
        return DOP853()
    raise SpecError("method", method, "'rk4' or 'adaptive'")


@functools.lru_cache(maxsize=512)
def _largest_stable_step(robot: Robot, club: Club, n_modes: int, shaft_model: ShaftModel = ShaftModel.LINEAR) -> float:
    return largest_stable_step_s(modal_system(robot, club, shaft_modes(club, n_modes), shaft_model=shaft_model))


def largest_stable_step(robot: Robot | None = None, club: Club | None = None, n_modes: int = 2,
                        shaft_model: ShaftModel | str = ShaftModel.STIFFENED) -> float:
    """The largest RK4 step [s] that is stable for the highest retained mode of this robot and club."""
    model = shaft_model_from(shaft_model)
    model = ShaftModel.STIFFENED if model is ShaftModel.EXACT else model
    return _largest_stable_step(robot or Robot(), club or Club(), n_modes, model)


def initial_state(system, options: SimulationOptions) -> np.ndarray:
    """At rest in the start posture; shaft straight or statically bent by gravity."""
    n = system.first_moment.shape[0]
    y0 = np.zeros(state_size(n))
    y0[0], y0[1] = options.start_theta1_rad, options.start_theta2_rad
    if options.initial_shaft is InitialShaft.STATIC:
        y0[2:2 + n] = static_deflection(system, options.start_theta2_rad)
    return y0


def swing_status(raw: RawSwing, release: ReleaseRule, end_time_s: float) -> tuple[SwingStatus, str]:
    """The status of a run and its one-line message."""
    released, impact = raw.found(RELEASE), raw.found(IMPACT)
    t_end = raw.time_s[-1]
    if raw.diverged:
        return SwingStatus.DIVERGED, f"the state blew up at t = {t_end:.4f} s"
    if raw.ran_out_of_storage:
        return SwingStatus.DIVERGED, "the run used more steps than its end time allows"
    if raw.step_too_small:
        return SwingStatus.DIVERGED, f"the adaptive step fell below 1e-14 s at t = {t_end:.4f} s"
    if not released and not isinstance(release, NeverRelease):
        where = "before impact" if impact else f"before the end time {end_time_s:g} s"
        return SwingStatus.NEVER_RELEASED, f"the wrist was never released {where}"
    if not impact:
        return SwingStatus.NO_IMPACT, f"the head did not reach the Y0 axis before the end time {end_time_s:g} s"
    msg = f"impact at t = {raw.event_time(IMPACT):.4f} s"
    if not raw.found(THETA_IM):
        msg += "; theta1 = theta2 was not reached (the arm leads the club)"
    return SwingStatus.IMPACT, msg


def _history_table(raw: RawSwing, system) -> dict[str, np.ndarray]:
    """Every time history of a run, by name (units in result.HISTORY_UNITS)."""
    n = system.first_moment.shape[0]
    m = 2 + n
    ys = np.ascontiguousarray(raw.states)
    derived = K.history_columns(np.ascontiguousarray(raw.time_s), ys, system)
    q, qd = ys[:, 2:m], ys[:, m + 2:2 * m]
    energy = derived[:, 5:8]
    out = {
        "time_s": raw.time_s,
        "theta1_rad": ys[:, 0], "theta2_rad": ys[:, 1],
        "omega1_rad_s": ys[:, m], "omega2_rad_s": ys[:, m + 1],
        "tip_deflection_m": q @ system.tip_deflection, "head_deflection_m": q @ system.head_deflection,
        "head_x_m": derived[:, 0], "head_y_m": derived[:, 1],
        "head_speed_mps": np.hypot(derived[:, 2], derived[:, 3]),
        "torque_nm": derived[:, 4],
        "kinetic_energy_j": energy[:, 0], "gravity_energy_j": energy[:, 1],
        "strain_energy_j": energy[:, 2], "total_energy_j": energy.sum(axis=1),
        "work_j": ys[:, 2 * m],
        "wrist_locked": raw.wrist_locked.astype(float),
    }
    for i in range(n):
        out[f"q{i + 1}_m"] = q[:, i]
        out[f"q{i + 1}dot_mps"] = qd[:, i]
    return {k: _readonly(v) for k, v in out.items()}


class PreparedSwing:
    """A robot, club, release rule, options and integrator made ready to swing with any torque.

    Modes, the modal system, the protocol, the start state and the integrator's check are
    built once, so that a planner or a sweep pays only for the integration of each swing.
    ``integrator`` overrides ``method``: ``RK4(dt_s)`` or ``DOP853(rtol, atol)``.
    """

    def __init__(self, club: Club | None = None, robot: Robot | None = None,
                 release: ReleaseRule | None = None, options: SimulationOptions | None = None,
                 method: str = "rk4", *, integrator: Integrator | None = None):
        self.club = club if club is not None else Club()
        self.robot = robot if robot is not None else Robot()
        self.release = release if release is not None else ReleaseAtZeroCrossing()
        self.options = options if options is not None else SimulationOptions()
        for name, value, kind in (("club", self.club, Club), ("robot", self.robot, Robot),
                                  ("options", self.options, SimulationOptions)):
            if not isinstance(value, kind):
                raise SpecError(name, value, f"a {kind.__name__}")
        field = "RK4.dt_s"
        if integrator is None:
            integrator, field = integrator_for(method, self.options), "SimulationOptions.dt_s"
        elif not isinstance(integrator, (RK4, DOP853)):
            raise SpecError("integrator", integrator, "RK4(dt_s) or DOP853(rtol, atol)")
        self.integrator = integrator
        self.method = "rk4" if isinstance(integrator, RK4) else "adaptive"
        n = self.options.n_modes
        model = self.options.shaft_model
        if model is ShaftModel.EXACT:
            raise SpecError("SimulationOptions.shaft_model", model.value,
                            "'linear' or 'stiffened' for a modal swing (flexswing.simulate runs 'exact' on Exudyn)")
        self.modes = shaft_modes(self.club, n)
        self.protocol = swing_protocol(self.release, self.modes)
        self.integrator.check(_largest_stable_step(self.robot, self.club, n, model), n, field)
        self.system = modal_system(self.robot, self.club, self.modes, damping_ratio=self.options.damping_ratio,
                                   shaft_model=model)
        self._y0 = initial_state(self.system, self.options)

    def integrate(self, torque, keep: Keep | str = Keep.STEPS):
        """Integrate one swing; returns the raw record and the modal system it used."""
        if not isinstance(torque, (TrapezoidTorque, TorqueProfile)):
            raise SpecError("torque", torque, "a TrapezoidTorque or a TorqueProfile")
        system = with_torque(self.system, torque)
        opt = self.options
        breaks = set(torque.profile().corner_times_s) | set(self.protocol.break_times_s)
        breaks = np.array(sorted(b for b in breaks if b < opt.end_time_s), dtype=float)
        raw = integrate(system, self.protocol, self.integrator, self._y0, opt.end_time_s, breaks,
                        opt.post_impact_s, keep_steps=keep_from(keep) is Keep.STEPS)
        return raw, system

    def head_speed_and_theta_im(self, torque) -> tuple[float, float]:
        """Hv [m/s] and theta_im [rad] of a swing (NaN where not reached), without a full result."""
        raw, system = self.integrate(torque, Keep.EVENTS)
        if raw.diverged or raw.step_too_small:
            return math.nan, math.nan
        hv = math.nan
        if raw.found(IMPACT):
            _, _, vx, vy = K.head_kinematics_call(raw.event_state(IMPACT), system)
            hv = math.hypot(vx, vy)
        theta_im = float(raw.event_state(THETA_IM)[0]) if raw.found(THETA_IM) else math.nan
        return hv, theta_im

    def simulate(self, torque=None, keep: Keep | str = Keep.STEPS) -> SwingResult:
        """One swing as a full :class:`SwingResult` (``keep="events"``: no histories)."""
        torque = torque if torque is not None else TrapezoidTorque()
        keep = keep_from(keep)
        raw, system = self.integrate(torque, keep)
        status, message = swing_status(raw, self.release, self.options.end_time_s)
        events = {}
        for i, name in enumerate(raw.event_names):
            if raw.event_found[i]:
                events[name] = SwingEvent(name, float(raw.event_times_s[i]), _readonly(raw.event_states[i]))
        hv, position = math.nan, (math.nan, math.nan)
        if IMPACT in events:
            x, y, vx, vy = K.head_kinematics_call(events[IMPACT].state, system)
            hv, position = math.hypot(vx, vy), (x, y)
        histories, source, dense, states = {}, None, None, _readonly(raw.states[-1:])
        if keep is Keep.STEPS:
            histories, source = None, functools.partial(_history_table, raw, system)
            states = _readonly(raw.states)
            if raw.dense.shape[0]:
                dense = DenseOutput(raw.dense_kind, _readonly(raw.time_s), _readonly(raw.dense),
                                    _readonly(raw.dense_step_s))
        return SwingResult(
            robot=self.robot, club=self.club, torque=torque, release=self.release, options=self.options,
            integrator=self.integrator, status=status, message=message, events=MappingProxyType(events),
            head_speed_mps=hv, head_position_m=position,
            natural_frequencies_hz=tuple(float(f) for f in self.modes.frequencies_hz),
            stored_histories=None if histories is None else MappingProxyType(histories), states=states, dense=dense,
            steps=raw.steps, history_source=source)


def simulate(club: Club | None = None, torque=None, robot: Robot | None = None,
             release: ReleaseRule | None = None, options: SimulationOptions | None = None, *,
             method: str = "rk4", integrator: Integrator | None = None, keep: Keep | str = Keep.STEPS) -> SwingResult:
    """Simulate one swing; every argument defaults to the paper's base case.

    Parameters
    ----------
    club, torque, robot : the club (default: 0.075 kg shaft, 0.20 kg head, EI 80 N m^2), the
        shoulder torque (a TrapezoidTorque, default Tmax 100 N m, Tu 116 ms, Te 50 ms, or any
        TorqueProfile) and the robot (Table 1).
    release : when the wrist brake frees (default: first negative-to-positive zero crossing
        of the shaft tip deflection).
    options : step, modes, end time, initial shaft (default: 1 ms, 2 modes, 1.5 s, static).
    method : "rk4" (fixed step, compiled) or "adaptive" (DOP853 at tolerance 1e-11).
    integrator : an integrator object, ``RK4(dt_s)`` or ``DOP853(rtol, atol)``; overrides method.
    keep : "steps" (every step: histories and dense output, the default) or "events".

    Examples
    --------
    >>> import flexswing
    >>> r = flexswing.simulate()
    >>> r.status.value
    'impact'
    """
    return PreparedSwing(club, robot, release, options, method, integrator=integrator).simulate(torque, keep)
