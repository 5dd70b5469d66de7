"""One swing: specs -> modes -> modal system -> protocol -> integrator -> SwingResult.

:func:`simulate` is the package's entry point for one swing; :class:`PreparedSwing` builds
the modes, the modal system, the protocol and the start state of a club once, for many
torques. The phases and events themselves are the protocol's (:mod:`flexswing.simulator.protocol`),
run by the integrator's compiled loop.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from types import MappingProxyType

import numpy as np

from flexswing.core import kernels as K
from .compiled import call
from .dynamics import largest_stable_step_s, modal_system, state_size, static_deflection, swing_system, with_torque
from .integrators import DOP853, RK4, ExactEngine, Integrator, RawSwing, integrate
from flexswing.core.modes import shaft_modes
from .protocol import IMPACT, RELEASE, THETA_IM, swing_protocol
from .result import DenseOutput, Keep, SwingEvent, SwingResult, SwingStatus
from .histories import history_table
from flexswing.common.numerics import readonly
from .status import ENERGY_TOLERANCE, classify, release_after_impact, run_divergence  # noqa: F401 (re-exported)
from flexswing.common.errors import check_instance
from flexswing.core.specs import (DEFAULT_RELEASE, Club, InitialShaft, NeverRelease, ReleaseRule, Robot, ShaftModel,
                                  SimulationOptions, SpecError, shaft_model_from)
from flexswing.core.torque import TorqueProfile, TrapezoidTorque
from flexswing.core.validity import VALID_RANGES, validity_warnings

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


# Measured on this project's 2-core machine: an RK4 step costs about (n + 2) * 0.25 us, an
# adaptive DOP853 step about 15 us and takes about twice RK4's stability limit's count of steps.
RK4_STEP_S_PER_DOF = 0.25e-6
INTERPRETED_SWING_MAX_S = 5e-3   # a swing of at most this compiled cost may run interpreted (some 2 s) during a first compile
DOP853_STEP_S = 15e-6


def estimated_cost(robot: Robot, club: Club, options: SimulationOptions, method: str = "rk4",
                   dt_s: float | None = None) -> tuple[int, float]:
    """(steps, seconds) a modal swing will take at most, known before it runs (for a warning).

    ``dt_s``: RK4's step when an integrator object sets it (default ``options.dt_s``).
    """
    n = options.n_modes
    if method == "rk4":
        steps = options.end_time_s / (options.dt_s if dt_s is None else dt_s)
        return int(steps), steps * (n + 2) * RK4_STEP_S_PER_DOF
    h = largest_stable_step(robot, club, n, options.shaft_model) if n else options.end_time_s / 100.0
    steps = 2.0 * options.end_time_s / h
    return int(steps), steps * DOP853_STEP_S


def stable_options(robot: Robot, club: Club, options: SimulationOptions) -> tuple[SimulationOptions, str]:
    """The options with an RK4 step that is stable for this club, and a note when it had to be chosen.

    A step at the default (1 ms) that is too large for a stiff club or many modes is
    replaced by 90 % of the stability limit, rounded down to two digits; any other step is
    the user's and is kept (the swing's own check then names it).
    """
    if options.shaft_model is ShaftModel.EXACT or options.dt_s != SimulationOptions.dt_s:
        return options, ""
    limit = largest_stable_step(robot, club, options.n_modes, options.shaft_model)
    if options.dt_s <= limit:
        return options, ""
    digits = 10.0 ** (math.floor(math.log10(0.9 * limit)) - 1)
    dt = math.floor(0.9 * limit / digits) * digits
    note = (f"the default step {options.dt_s:g} s is above RK4's stability limit {limit:.3g} s for this club "
            f"with {options.n_modes} modes, so dt = {dt:.2g} s was used")
    return dataclasses.replace(options, dt_s=dt), note


def initial_state(system, options: SimulationOptions) -> np.ndarray:
    """At rest in the start posture; shaft straight or statically bent by gravity."""
    n = system.first_moment.shape[0]
    y0 = np.zeros(state_size(n))
    y0[0], y0[1] = options.start_theta1_rad, options.start_theta2_rad
    if options.initial_shaft is InitialShaft.STATIC:
        y0[2:2 + n] = static_deflection(system, options.start_theta2_rad)
    return y0


def swing_status(raw: RawSwing, release: ReleaseRule, end_time_s: float) -> tuple[SwingStatus, str]:
    """The status of a run and its one-line message, without the energy check
    (:func:`flexswing.status.classify` on this one run; kept for callers of this name)."""
    verdict = classify(diverged=bool(run_divergence(raw)), release_time_s=raw.event_time(RELEASE),
                       impact_time_s=raw.event_time(IMPACT), theta_im_time_s=raw.event_time(THETA_IM),
                       energy_error=math.nan, releases=not isinstance(release, NeverRelease), end_time_s=end_time_s,
                       last_time_s=raw.time_s[-1], divergence=run_divergence(raw))
    return verdict.status(), verdict.message()


def energy_error(system, y0: np.ndarray, y: np.ndarray) -> float:
    """(E(y) - E(y0) - W) / max(|W|, kinetic energy at y, 1 mJ); W is the state's last entry."""
    # (writable copies: a read-only array is another type to numba, another compiled signature)
    e0 = sum(call("energies", np.array(y0, dtype=float), system, single_swing=True))
    kinetic, gravity, strain = call("energies", np.array(y, dtype=float), system, single_swing=True)
    return float(K.uncompiled(K.energy_drift)(e0, kinetic, gravity, strain, float(y[-1])))


def events_of_the_swing(events: dict, status: SwingStatus, message: str) -> tuple[dict, SwingStatus, str]:
    """Drop a release that came after the impact: that swing was never released
    (:func:`flexswing.status.classify` decides it; this applies it to an event dict)."""
    release, impact = events.get(RELEASE), events.get(IMPACT)
    verdict = classify(diverged=False, release_time_s=math.nan if release is None else release.time_s,
                       impact_time_s=math.nan if impact is None else impact.time_s, energy_error=math.nan,
                       releases=True, end_time_s=math.nan)
    if not verdict.late_release:
        return events, status, message
    return {k: v for k, v in events.items() if k != RELEASE}, verdict.status(), verdict.message()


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
        self.release = release if release is not None else DEFAULT_RELEASE
        self.options = options if options is not None else SimulationOptions()
        for name, value, kind in (("club", self.club, Club), ("robot", self.robot, Robot),
                                  ("options", self.options, SimulationOptions)):
            check_instance(name, value, kind)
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
        self.modes, self.system = swing_system(self.robot, self.club, self.options)
        self.protocol = swing_protocol(self.release, self.modes)
        self.integrator.check(_largest_stable_step(self.robot, self.club, n, model), n, field)
        self._y0 = initial_state(self.system, self.options)
        self._packed = K.pack_system(self.system)   # the modal terms as one buffer, for every swing of the club
        self._interpretable = self._compiled_cost_s() <= INTERPRETED_SWING_MAX_S

    def _compiled_cost_s(self) -> float:
        """The longest a swing of this club takes compiled, estimated before it runs."""
        dt = self.integrator.dt_s if isinstance(self.integrator, RK4) else None
        return estimated_cost(self.robot, self.club, self.options, self.method, dt_s=dt)[1]

    def integrate(self, torque, keep: Keep | str = Keep.STEPS, single_swing: bool = False):
        """Integrate one swing; returns the raw record and the modal system it used.

        ``single_swing`` True (simulate) lets it run interpreted while the kernels first compile
        (:mod:`flexswing.simulator.compiled`); planners and sweeps leave it False.
        """
        if not isinstance(torque, (TrapezoidTorque, TorqueProfile)):
            raise SpecError("torque", torque, "a TrapezoidTorque or a TorqueProfile")
        system = with_torque(self.system, torque)
        opt = self.options
        breaks = set(torque.profile().corner_times_s) | set(self.protocol.break_times_s)
        breaks = np.array(sorted(b for b in breaks if b < opt.end_time_s), dtype=float)
        raw = integrate(system, self.protocol, self.integrator, self._y0, opt.end_time_s, breaks,
                        opt.post_impact_s, keep_steps=keep_from(keep) is Keep.STEPS, packed=self._packed,
                        single_swing=single_swing)
        return raw, system

    def head_speed_and_theta_im(self, torque) -> tuple[float, float]:
        """Hv [m/s] and theta_im [rad] of a swing (NaN where not reached), without a full result."""
        raw, system = self.integrate(torque, Keep.EVENTS)
        if raw.diverged or raw.step_too_small:
            return math.nan, math.nan
        hv = math.nan
        if raw.found(IMPACT):
            _, _, vx, vy = call("head_kinematics_call", np.array(raw.event_state(IMPACT), dtype=float), system)
            hv = math.hypot(vx, vy)
        theta_im = float(raw.event_state(THETA_IM)[0]) if raw.found(THETA_IM) else math.nan
        return hv, theta_im

    def simulate(self, torque=None, keep: Keep | str = Keep.STEPS) -> SwingResult:
        """One swing as a full :class:`SwingResult` (``keep="events"``: no histories)."""
        torque = torque if torque is not None else TrapezoidTorque()
        keep = keep_from(keep)
        # (interpreted during a first compile only when short: an interpreted step costs some 400 compiled ones)
        raw, system = self.integrate(torque, keep, single_swing=self._interpretable)
        model = self.options.shaft_model
        divergence = run_divergence(raw)
        if divergence and model is ShaftModel.STIFFENED:
            limit = VALID_RANGES[model].max_tip_deflection_fraction * self.club.shaft_length_m
            divergence += (f" (the tip had deflected {raw.max_tip_deflection_m:.3f} m; the stiffened model is second "
                           f"order in the deflection, its mass matrix loses positive definiteness at large "
                           f"deflections, and it was validated to {limit:.3f} m: try --shaft-model exact)")
        warnings = validity_warnings(model, raw.max_tip_deflection_m, raw.max_tip_slope_rad, self.club.shaft_length_m)
        events = {}
        for i, name in enumerate(raw.event_names):
            if raw.event_found[i]:
                events[name] = SwingEvent(name, float(raw.event_times_s[i]), readonly(raw.event_states[i]))
        drift = math.nan
        if not self.options.damping_ratio:   # damping dissipates (a diverged swing's is not checked)
            drift = energy_error(system, self._y0, events[IMPACT].state if IMPACT in events else raw.states[-1])
        verdict = classify(diverged=bool(divergence), release_time_s=raw.event_time(RELEASE),
                           impact_time_s=raw.event_time(IMPACT), theta_im_time_s=raw.event_time(THETA_IM),
                           energy_error=drift, releases=self.protocol.releases,
                           end_time_s=self.options.end_time_s, last_time_s=raw.time_s[-1], divergence=divergence)
        status, message, drift = verdict.status(), verdict.message(), float(verdict.energy_error)
        if verdict.late_release:
            del events[RELEASE]
        hv, position = math.nan, (math.nan, math.nan)
        if IMPACT in events:
            x, y, vx, vy = call("head_kinematics_call", np.array(events[IMPACT].state, dtype=float), system,
                                single_swing=True)
            hv, position = math.hypot(vx, vy), (x, y)
        histories, source, dense, states = {}, None, None, readonly(raw.states[-1:])
        if keep is Keep.STEPS:
            histories, source = None, functools.partial(history_table, raw, system)
            states = readonly(raw.states)
            if raw.dense.shape[0]:
                dense = DenseOutput(raw.dense_kind, readonly(raw.time_s), readonly(raw.dense),
                                    readonly(raw.dense_step_s))
        return SwingResult(
            robot=self.robot, club=self.club, torque=torque, release=self.release, options=self.options,
            integrator=self.integrator, status=status, message=message, events=MappingProxyType(events),
            head_speed_mps=hv, head_position_m=position,
            natural_frequencies_hz=tuple(float(f) for f in self.modes.frequencies_hz),
            stored_histories=None if histories is None else MappingProxyType(histories), states=states, dense=dense,
            steps=raw.steps, history_source=source, max_tip_deflection_m=raw.max_tip_deflection_m,
            max_tip_slope_rad=raw.max_tip_slope_rad, warnings=warnings, energy_error=drift,
            least_tip_deflection_m=raw.least_tip_deflection_m,
            least_tip_deflection_time_s=raw.least_tip_deflection_time_s)


def simulate(club: Club | None = None, torque=None, robot: Robot | None = None,
             release: ReleaseRule | None = None, options: SimulationOptions | None = None, *,
             method: str = "rk4", integrator: Integrator | None = None, keep: Keep | str = Keep.STEPS,
             shaft_model: ShaftModel | str | None = None) -> SwingResult:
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
    shaft_model : "linear", "stiffened" or "exact"; overrides ``options.shaft_model``
        (default "stiffened"). "exact" swings on the Exudyn engine (the ``exact`` extra):
        ``method``, ``integrator`` and ``keep`` do not apply to it.

    Examples
    --------
    >>> import flexswing
    >>> r = flexswing.simulate()
    >>> r.status.value
    'impact'
    """
    if options is not None:
        check_instance("options", options, SimulationOptions)
    if shaft_model is not None:
        options = dataclasses.replace(options if options is not None else SimulationOptions(),
                                      shaft_model=shaft_model_from(shaft_model))
    if options is not None and options.shaft_model is ShaftModel.EXACT:
        return simulate_exact_result(club, torque, robot, release, options)
    return PreparedSwing(club, robot, release, options, method, integrator=integrator).simulate(torque, keep)


def simulate_exact_result(club: Club | None = None, torque=None, robot: Robot | None = None,
                          release: ReleaseRule | None = None, options: SimulationOptions | None = None,
                          **engine) -> SwingResult:
    """A swing of the geometrically exact engine (:func:`flexswing.simulator.exact.simulate_exact`) as a SwingResult.

    The same inputs, events, headline figures, validity fields and JSON as a modal swing;
    histories are the engine's (no modal coordinates), events carry (theta1, theta2,
    omega1, omega2), and there is no dense output. ``engine`` passes ``n_elements``,
    ``dt_s`` and ``axial_stiffness_n`` on.
    """
    from flexswing.simulator.exact import simulate_exact  # Exudyn is optional: imported only here

    club = club if club is not None else Club()
    robot = robot if robot is not None else Robot()
    release = release if release is not None else DEFAULT_RELEASE
    options = dataclasses.replace(options if options is not None else SimulationOptions(),
                                  shaft_model=ShaftModel.EXACT)
    torque = torque if torque is not None else TrapezoidTorque()
    ex = simulate_exact(club, torque, robot, release, options, **engine)
    h = ex.histories
    columns = (h["theta1_rad"], h["theta2_rad"], h["omega1_rad_s"], h["omega2_rad_s"])
    events = {}
    for name, t_ev in (("release", ex.release_time_s), ("theta_im", ex.theta_im_time_s), ("impact", ex.impact_time_s)):
        if math.isfinite(t_ev):
            state = np.array([np.interp(t_ev, h["time_s"], c) for c in columns])
            if name == "theta_im":
                state[0] = ex.theta_im_rad
            events[name] = SwingEvent(name, float(t_ev), readonly(state))
    if release_after_impact(ex.release_time_s, ex.impact_time_s):   # the engine's status says never released
        del events["release"]
    status, message = SwingStatus(ex.status), ex.message
    warnings = validity_warnings(ShaftModel.EXACT, ex.max_tip_deflection_m, ex.max_tip_slope_rad, club.shaft_length_m)
    modes = shaft_modes(club, options.n_modes)
    return SwingResult(
        robot=robot, club=club, torque=torque, release=release, options=options,
        integrator=ExactEngine(ex.n_elements, ex.dt_s, ex.axial_stiffness_n), status=status, message=message,
        events=MappingProxyType(events), head_speed_mps=ex.head_speed_mps, head_position_m=ex.head_position_m,
        natural_frequencies_hz=tuple(float(f) for f in modes.frequencies_hz),
        stored_histories=MappingProxyType({k: readonly(v) for k, v in h.items()}),
        states=readonly(np.column_stack(columns)), dense=None, steps=len(h["time_s"]) - 1,
        max_tip_deflection_m=ex.max_tip_deflection_m, max_tip_slope_rad=ex.max_tip_slope_rad, warnings=warnings)
