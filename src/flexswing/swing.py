"""The swing protocol: start posture, locked phase, release, free phase, impact.

:func:`simulate` is the package's entry point for one swing. It wires specs -> modes ->
system arrays -> integrator -> :class:`~flexswing.result.SwingResult`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from types import MappingProxyType

import numpy as np

from . import kernels as K
from .dynamics import largest_stable_step_s, state_size, static_deflection, system_arrays
from .integrate import EVENT_NAMES, RawSwing, ReleaseSetting, integrate_adaptive, integrate_fixed_step
from .modes import uniform_shaft_modes
from .result import SwingEvent, SwingResult, SwingStatus
from .specs import (Club, DeflectionSignal, InitialShaft, NeverRelease, ReleaseAtTime,
                    ReleaseAtZeroCrossing, ReleaseRule, Robot, SimulationOptions, SpecError,
                    TrapezoidTorque)

METHODS = ("rk4", "adaptive")


@functools.lru_cache(maxsize=512)
def _largest_stable_step(robot: Robot, club: Club, n_modes: int) -> float:
    modes = uniform_shaft_modes(club, n_modes)
    return largest_stable_step_s(system_arrays(robot, club, modes, TrapezoidTorque()))


def largest_stable_step(robot: Robot | None = None, club: Club | None = None, n_modes: int = 2) -> float:
    """The largest RK4 step [s] that is stable for the highest retained mode of this robot and club."""
    return _largest_stable_step(robot or Robot(), club or Club(), n_modes)


def _release_setting(release: ReleaseRule, modes) -> ReleaseSetting:
    n = modes.n_modes
    if isinstance(release, ReleaseAtZeroCrossing):
        if n == 0:
            raise SpecError("release", "zero crossing",
                            "a fixed release time or never for a rigid shaft (n_modes = 0): it has no deflection")
        weights = modes.tip_deflection if release.signal is DeflectionSignal.TIP else modes.head_deflection
        return ReleaseSetting(K.RELEASE_ZERO_CROSSING, 0.0, np.ascontiguousarray(weights, dtype=float))
    if isinstance(release, ReleaseAtTime):
        return ReleaseSetting(K.RELEASE_AT_TIME, release.time_s, np.zeros(n))
    if isinstance(release, NeverRelease):
        return ReleaseSetting(K.RELEASE_NEVER, 0.0, np.zeros(n))
    raise SpecError("release", release, "ReleaseAtZeroCrossing, ReleaseAtTime or NeverRelease")


def initial_state(arrays, options: SimulationOptions) -> np.ndarray:
    """At rest in the start posture; shaft straight or statically bent by gravity."""
    n = arrays.n_modes
    y0 = np.zeros(state_size(n))
    y0[0], y0[1] = options.start_theta1_rad, options.start_theta2_rad
    if options.initial_shaft is InitialShaft.STATIC:
        y0[2:2 + n] = static_deflection(arrays, options.start_theta2_rad)
    return y0


def _status(raw: RawSwing, release: ReleaseRule, end_time_s: float) -> tuple[SwingStatus, str]:
    released, impact = raw.event_found[0], raw.event_found[2]
    t_end = raw.time_s[-1]
    if raw.diverged:
        return SwingStatus.DIVERGED, f"the state blew up at t = {t_end:.4f} s"
    if raw.ran_out_of_storage:
        return SwingStatus.DIVERGED, "the run used more steps than its end time allows"
    if not released and not isinstance(release, NeverRelease):
        where = "before impact" if impact else f"before the end time {end_time_s:g} s"
        return SwingStatus.NEVER_RELEASED, f"the wrist was never released {where}"
    if not impact:
        return SwingStatus.NO_IMPACT, f"the head did not reach the Y0 axis before the end time {end_time_s:g} s"
    msg = f"impact at t = {raw.event_times_s[2]:.4f} s"
    if not raw.event_found[1]:
        msg += "; theta1 = theta2 was not reached (the arm leads the club)"
    return SwingStatus.IMPACT, msg


class PreparedSwing:
    """A robot, club, release rule and options made ready to swing with any torque.

    Modes, system arrays, the start state and the step check are built once, so that a
    planner or a sweep pays only for the integration of each swing.
    """

    def __init__(self, club: Club | None = None, robot: Robot | None = None,
                 release: ReleaseRule | None = None, options: SimulationOptions | None = None,
                 method: str = "rk4"):
        self.club = club if club is not None else Club()
        self.robot = robot if robot is not None else Robot()
        self.release = release if release is not None else ReleaseAtZeroCrossing()
        self.options = options if options is not None else SimulationOptions()
        if method not in METHODS:
            raise SpecError("method", method, "'rk4' or 'adaptive'")
        self.method = method
        for name, value, kind in (("club", self.club, Club), ("robot", self.robot, Robot),
                                  ("options", self.options, SimulationOptions)):
            if not isinstance(value, kind):
                raise SpecError(name, value, f"a {kind.__name__}")
        n = self.options.n_modes
        self.modes = uniform_shaft_modes(self.club, n)
        self._setting = _release_setting(self.release, self.modes)
        if method == "rk4":
            dt_max = _largest_stable_step(self.robot, self.club, n)
            if self.options.dt_s > dt_max:
                raise SpecError("SimulationOptions.dt_s", self.options.dt_s,
                                f"(0, {dt_max:.3g}] s: RK4 is unstable above omega dt = 2.8 for the highest of "
                                f"{n} modes; the largest stable step is {dt_max:.3g} s")
        self._arrays = system_arrays(self.robot, self.club, self.modes, TrapezoidTorque())
        self._y0 = initial_state(self._arrays, self.options)

    def _arrays_for(self, torque: TrapezoidTorque):
        c = self._arrays.constants.copy()
        c[[K.I_TMAX, K.I_TU, K.I_TE]] = torque.tmax_nm, torque.tu_s, torque.te_s
        return dataclasses.replace(self._arrays, constants=c)

    def integrate(self, torque: TrapezoidTorque):
        """Integrate one swing; returns the raw record and the arrays it used."""
        if not isinstance(torque, TrapezoidTorque):
            raise SpecError("torque", torque, "a TrapezoidTorque")
        arrays = self._arrays_for(torque)
        opt = self.options
        breaks = set(torque.corner_times_s)
        if isinstance(self.release, ReleaseAtTime) and self.release.time_s > 0.0:
            breaks.add(self.release.time_s)
        breaks = np.array(sorted(b for b in breaks if b < opt.end_time_s), dtype=float)
        if self.method == "rk4":
            raw = integrate_fixed_step(arrays, self._y0, opt.dt_s, opt.end_time_s, breaks, self._setting,
                                       opt.post_impact_s)
        else:
            raw = integrate_adaptive(arrays, self._y0, opt.end_time_s, breaks, self._setting, opt.post_impact_s)
        return raw, arrays

    def head_speed_and_theta_im(self, torque: TrapezoidTorque) -> tuple[float, float]:
        """Hv [m/s] and theta_im [rad] of a swing (NaN where not reached), without a full result."""
        raw, arrays = self.integrate(torque)
        if raw.diverged:
            return math.nan, math.nan
        hv = math.nan
        if raw.event_found[2]:
            _, _, vx, vy = K.head_kinematics(raw.event_states[2], arrays.constants, arrays.head_deflection)
            hv = math.hypot(vx, vy)
        theta_im = float(raw.event_states[1][0]) if raw.event_found[1] else math.nan
        return hv, theta_im

    def simulate(self, torque: TrapezoidTorque | None = None) -> SwingResult:
        """One swing as a full :class:`SwingResult`."""
        torque = torque if torque is not None else TrapezoidTorque()
        raw, arrays = self.integrate(torque)
        status, message = _status(raw, self.release, self.options.end_time_s)
        events = {}
        for i, name in enumerate(EVENT_NAMES):
            if raw.event_found[i]:
                state = np.array(raw.event_states[i], copy=True)
                state.flags.writeable = False
                events[name] = SwingEvent(name, float(raw.event_times_s[i]), state)
        times = np.array(raw.time_s, copy=True)
        states = np.array(raw.states, copy=True)
        locked = np.array(raw.wrist_locked, copy=True)
        for a in (times, states, locked):
            a.flags.writeable = False
        return SwingResult(
            robot=self.robot, club=self.club, torque=torque, release=self.release, options=self.options,
            method=self.method, status=status, message=message, events=MappingProxyType(events),
            natural_frequencies_hz=tuple(float(f) for f in self.modes.frequencies_hz),
            time_s=times, states=states, wrist_locked=locked, _arrays=arrays, modes=self.modes)


def simulate(club: Club | None = None, torque: TrapezoidTorque | None = None, robot: Robot | None = None,
             release: ReleaseRule | None = None, options: SimulationOptions | None = None, *,
             method: str = "rk4") -> SwingResult:
    """Simulate one swing; every argument defaults to the paper's base case.

    Parameters
    ----------
    club, torque, robot : the club (default: 0.075 kg shaft, 0.20 kg head, EI 80 N m^2), the
        shoulder torque (Tmax 100 N m, Tu 116 ms, Te 50 ms) and the robot (Table 1).
    release : when the wrist brake frees (default: first negative-to-positive zero crossing
        of the shaft tip deflection).
    options : step, modes, end time, initial shaft (default: 1 ms, 2 modes, 1.5 s, static).
    method : "rk4" (fixed step, compiled) or "adaptive" (scipy DOP853, tolerance 1e-11).

    Examples
    --------
    >>> import flexswing
    >>> r = flexswing.simulate()
    >>> r.status.value
    'impact'
    """
    return PreparedSwing(club, robot, release, options, method).simulate(torque)
