"""Identify a club from one measured swing: EI, the head mass (or Ic) and the torque gain.

A lab knows its club roughly and its motor's torque constant to a few percent. One
measured swing (:class:`~flexswing.lab.virtual_robot.MeasuredSwing`: theta1, theta2, the
logged shoulder torque and, where a strain gauge or a camera gives it, the tip
deflection) fixes what the model needs: :func:`identify` simulates the swing with the
logged torque times a gain (a piecewise-linear profile) and the measured release time,
and fits the chosen parameters by :func:`scipy.optimize.least_squares` on their logarithms
(relative to the guess), each signal weighted by its own noise level. The noise is not
known in advance: a first fit of the angles at nominal levels gives each signal's residual
RMS, and the next fits weight each signal by it. Standard uncertainties come from the
Jacobian at the solution and the residual variance, plus a model-error term where the
residual is correlated from sample to sample (the model, not the sensor, misses the
swing; :data:`MODEL_ERROR_FACTOR`). A parameter whose relative uncertainty exceeds
:data:`RELATIVE_UNCERTAINTY_LIMIT`, or that runs to the edge of the search, is reported as
not determined, its value None. The method and its figures: docs/identification.md.

Pure numeric, SI; no file formats (:mod:`flexswing.lab.swingfiles`), no printing.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from flexswing.common.errors import check_instance, is_sequence
from flexswing.common.numerics import readonly
from flexswing.core.specs import (Club, ReleaseAtTime, ReleaseAtZeroCrossing, Robot, ShaftModel, SimulationOptions,
                                  SpecError)
from flexswing.lab.measured import MeasuredSwing

if TYPE_CHECKING:   # the simulator is imported where a swing runs: the command line parses without it
    from flexswing.simulator.result import SwingResult

# name -> (summary key, unit, what it is)
PARAMETERS: Mapping[str, tuple[str, str, str]] = MappingProxyType({
    "ei": ("ei_nm2", "N m^2", "the shaft's EI (a profiled shaft's EI scaled as a whole; its tip-equivalent EI)"),
    "head_mass": ("head_mass_kg", "kg", "the head mass (its own inertia scaled with it)"),
    "ic": ("ic_kgm2", "kg m^2", "the club's Ic about the clamp, through the head mass"),
    "torque_gain": ("torque_gain", "-", "the true applied torque over the logged one"),
})
DEFAULT_FIT = ("ei", "head_mass", "torque_gain")
SIGNALS: Mapping[str, str] = MappingProxyType({"theta1_rad": "rad", "theta2_rad": "rad", "tip_deflection_m": "m"})

# The first fit's weights: nominal noise of an encoder angle and of a tip-deflection sensor.
NOMINAL_NOISE = MappingProxyType({"theta1_rad": 1.0e-3, "theta2_rad": 1.0e-3, "tip_deflection_m": 1.0e-3})
# Below these a residual RMS is rounding, not noise (noise-free data): the weights stay finite.
NOISE_FLOOR = MappingProxyType({"theta1_rad": 1.0e-9, "theta2_rad": 1.0e-9, "tip_deflection_m": 1.0e-9})

# A parameter is "not determined" above this relative standard uncertainty: there the
# +/- 2 sigma interval spans exp(+/-0.5) = 0.61 to 1.65 times the estimate, a factor 2.7,
# wider than the whole range from a ladies' to an extra-stiff driver shaft (217 to 272 cpm,
# a factor 1.57 in EI), and the first-order uncertainty no longer describes the interval.
RELATIVE_UNCERTAINTY_LIMIT = 0.25
# Each parameter is searched within this factor of its guess (a bound reached: not determined).
SEARCH_FACTOR = 4.0
# The model error's part along the parameters' sensitivities, over its part across them (the
# residual's correlated part): measured on 14 identifications of the exact engine's swings with
# the stiffened model (Tmax 40 to 120 N m, EI 70 to 100, docs/identification.md), the estimates'
# errors were 2.2 to 5.3 (median 3.2) times the residual-sized term: the second-order effects
# the stiffened model lacks look like small changes of EI, head mass and gain.
MODEL_ERROR_FACTOR = 3.0
# Relative step of the finite-difference Jacobian in the log parameters.
DIFF_STEP = 1.0e-4
MAX_EVALUATIONS_PER_PASS = 100


class Status:
    """A fitted parameter's status (plain strings, as the JSON carries them)."""

    OK = "ok"
    NOT_DETERMINED = "not_determined"
    FIXED = "fixed"


@dataclass(frozen=True, eq=False)
class Identification:
    """What :func:`identify` found: estimates with standard uncertainties, fit quality and the fitted swing.

    ``estimates`` and ``uncertainties`` map a parameter name (``ei``, ``head_mass``, ``ic``,
    ``torque_gain``) to SI values, None for a parameter the swing does not determine;
    ``best_fit`` holds the values at the minimum whatever their status (the fitted
    histories are those of ``best_fit``). ``club`` is the club to plan with: the guess with
    each determined parameter at its estimate. ``relative_uncertainty`` is sigma/value
    (sigma of the log parameter; noise and model error), ``noise_relative_uncertainty``
    the noise's part alone, ``correlation`` the parameters' correlation matrix in
    ``parameters`` order. Per signal, ``residual_rms`` is its residual RMS (SI), split into
    ``noise`` (white) and ``model_error_rms`` (correlated from sample to sample).
    ``reasons`` says why a parameter is not determined. ``fitted`` holds the model's
    theta1, theta2 and tip deflection at the sample times, ``swing`` its whole swing.
    """

    measured: MeasuredSwing = field(repr=False)
    club_guess: Club = field(repr=False)
    club: Club = field(repr=False)
    parameters: tuple[str, ...]
    estimates: Mapping[str, float | None]
    uncertainties: Mapping[str, float | None]
    best_fit: Mapping[str, float]
    relative_uncertainty: Mapping[str, float]
    noise_relative_uncertainty: Mapping[str, float]
    correlation: np.ndarray = field(repr=False)
    status: Mapping[str, str]
    reasons: Mapping[str, str]
    residual_rms: Mapping[str, float]
    noise: Mapping[str, float]
    model_error_rms: Mapping[str, float]
    signals: tuple[str, ...]
    swings: int
    converged: bool
    message: str
    fitted: Mapping[str, np.ndarray] = field(repr=False)
    swing: SwingResult = field(repr=False)

    def summary(self) -> dict[str, Any]:
        """The identification as JSON-ready values (SI; None for what is not determined or not fitted).

        Keys: ``ei_nm2``, ``head_mass_kg``, ``ic_kgm2``, ``torque_gain`` (the estimate; a
        parameter not fitted shows the guess, status "fixed"); ``uncertainty``,
        ``relative_uncertainty`` and ``noise_relative_uncertainty`` (the noise's part alone),
        same keys; ``correlation`` (key -> key -> r); ``status`` (key -> "ok",
        "not_determined" or "fixed"); ``reasons`` (why not determined); per signal
        ``residual_rms``, ``noise`` and ``model_error_rms``; ``fitted``, ``signals``,
        ``samples``, ``sample_hz``, ``release_time_s``, ``swings``, ``converged``, ``message``.
        """
        keys = {name: PARAMETERS[name][0] for name in PARAMETERS}
        guess = {"ei": self.club_guess.shaft_ei_nm2, "head_mass": self.club_guess.head_mass_kg,
                 "ic": self.club_guess.moment_of_inertia_kgm2, "torque_gain": 1.0}
        head = "ic" if "ic" in self.parameters else "head_mass"
        out: dict[str, Any] = {}
        unc: dict[str, Any] = {}
        rel: dict[str, Any] = {}
        rel_noise: dict[str, Any] = {}
        status: dict[str, str] = {}
        for name in ("ei", "head_mass", "ic", "torque_gain"):
            source = head if name in ("head_mass", "ic") else name
            key = keys[name]
            if source in self.parameters:
                out[key] = _finite(self.estimates[name])
                unc[key] = _finite(self.uncertainties[name])
                rel[key] = _finite(self.relative_uncertainty[source])
                rel_noise[key] = _finite(self.noise_relative_uncertainty[source])
                status[key] = self.status[source]
            else:
                out[key], unc[key], rel[key], rel_noise[key] = float(guess[name]), None, None, None
                status[key] = Status.FIXED
        names = [keys[p] for p in self.parameters]
        corr = {a: {b: _finite(float(self.correlation[i, j])) for j, b in enumerate(names)}
                for i, a in enumerate(names)}
        return {
            **out, "uncertainty": unc, "relative_uncertainty": rel, "noise_relative_uncertainty": rel_noise,
            "correlation": corr, "status": status, "reasons": {keys[n]: r for n, r in self.reasons.items()},
            "fitted": names,
            "residual_rms": {s: float(v) for s, v in self.residual_rms.items()},
            "noise": {s: float(v) for s, v in self.noise.items()},
            "model_error_rms": {s: float(v) for s, v in self.model_error_rms.items()},
            "signals": list(self.signals), "samples": int(self.measured.time_s.size),
            "sample_hz": float(self.measured.sample_hz),
            "release_time_s": self.measured.release_time_s, "swings": self.swings, "converged": self.converged,
            "message": self.message,
        }


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


# --- the club and the swing at a parameter vector ----------------------------------------
def _check_fit(fit: Sequence[str], club_guess: Club, measured: MeasuredSwing,
               options: SimulationOptions) -> tuple[str, ...]:
    if not is_sequence(fit):
        raise SpecError("fit", fit, "a sequence of names from " + ", ".join(PARAMETERS))
    names = tuple(fit)
    if not all(isinstance(n, str) for n in names):
        raise SpecError("fit", fit, "a sequence of names from " + ", ".join(PARAMETERS))
    unknown = [n for n in names if n not in PARAMETERS]
    if unknown:
        raise SpecError("fit", unknown[0], "one of " + ", ".join(PARAMETERS))
    if not names or len(set(names)) != len(names):
        raise SpecError("fit", ",".join(names), "one or more distinct names from " + ", ".join(PARAMETERS))
    if "head_mass" in names and "ic" in names:
        raise SpecError("fit", ",".join(names), "head_mass or ic, not both (Ic is fitted through the head mass)")
    if ("head_mass" in names or "ic" in names) and club_guess.head_mass_kg <= 0.0:
        raise SpecError("Club.head_mass_kg", club_guess.head_mass_kg, "(0, 5] kg to fit the head mass")
    if "ei" in names and options.n_modes == 0:
        raise SpecError("SimulationOptions.n_modes", 0, "1 to 6 modes to fit EI (a rigid shaft has none)")
    if options.n_modes == 0 and measured.release_time_s is None:
        raise SpecError("MeasuredSwing.release_time_s", None,
                        "a release time: a rigid shaft has no deflection to cross zero")
    return names


def _head_factor(club: Club) -> float:
    """dIc/dMp [m^2] with the head's own inertia scaled with its mass."""
    return club.head_centre_distance_m**2 + club.head_inertia_kgm2 / club.head_mass_kg


def club_with(guess: Club, ei_factor: float = 1.0, head_mass_kg: float | None = None) -> Club:
    """The guess with its EI scaled (a profile as a whole) and its head mass replaced (inertia scaled with it)."""
    club = guess
    if ei_factor != 1.0:
        if guess.shaft_profile is not None:
            club = dataclasses.replace(club, shaft_profile=guess.shaft_profile.scaled(ei_factor=ei_factor))
        else:
            club = dataclasses.replace(club, shaft_ei_nm2=guess.shaft_ei_nm2 * ei_factor)
    if head_mass_kg is not None and head_mass_kg != guess.head_mass_kg:
        club = dataclasses.replace(club, head_mass_kg=head_mass_kg,
                                   head_inertia_kgm2=guess.head_inertia_kgm2 * head_mass_kg / guess.head_mass_kg)
    return club


class _Model:
    """The swing at a parameter vector x (log of each parameter over its guess), sampled at the measured times."""

    def __init__(self, measured: MeasuredSwing, guess: Club, names: tuple[str, ...], robot: Robot,
                 options: SimulationOptions):
        from flexswing.simulator.swing import stable_options

        self.measured, self.guess, self.names, self.robot = measured, guess, names, robot
        self.release = (ReleaseAtTime(measured.release_time_s) if measured.release_time_s is not None
                        else ReleaseAtZeroCrossing())
        # One step for the whole search (a step that changed with EI would make the model jump):
        # the stiffest club the bounds allow, the softest head.
        stiff = club_with(guess, SEARCH_FACTOR if "ei" in names else 1.0,
                          guess.head_mass_kg / SEARCH_FACTOR if {"head_mass", "ic"} & set(names) else None)
        self.options, self.step_note = stable_options(robot, stiff, options)
        self.signals = ("theta1_rad", "theta2_rad") + (
            ("tip_deflection_m",) if measured.tip_deflection_m is not None else ())
        self.data = {s: getattr(measured, s) for s in self.signals}
        self.swings = 0

    def values(self, x: np.ndarray) -> dict[str, float]:
        """Parameter values (SI) at x; Ic and the head mass both, whichever was fitted."""
        v = {n: float(math.exp(xi)) for n, xi in zip(self.names, x)}
        out = {"ei": self.guess.shaft_ei_nm2 * v.get("ei", 1.0), "torque_gain": v.get("torque_gain", 1.0)}
        mass = self.guess.head_mass_kg * v.get("head_mass", v.get("ic", 1.0))
        out["head_mass"] = mass
        out["ic"] = self.guess.moment_of_inertia_kgm2 + (mass - self.guess.head_mass_kg) * _head_factor(self.guess)
        return out

    def club(self, x: np.ndarray) -> Club:
        v = {n: float(math.exp(xi)) for n, xi in zip(self.names, x)}
        head = v.get("head_mass", v.get("ic"))
        return club_with(self.guess, v.get("ei", 1.0), None if head is None else self.guess.head_mass_kg * head)

    def swing(self, x: np.ndarray) -> SwingResult:
        from flexswing.simulator.swing import PreparedSwing

        self.swings += 1
        gain = self.values(x)["torque_gain"]
        prepared = PreparedSwing(self.club(x), self.robot, self.release, self.options)
        return prepared.simulate(self.measured.torque_profile(gain))

    def sample(self, r: SwingResult) -> dict[str, np.ndarray] | None:
        """theta1, theta2 and the tip deflection at the sample times; past the run's end, extended along its rates."""
        from flexswing.simulator.result import SwingStatus

        if r.dense is None or r.status is SwingStatus.DIVERGED:
            return None
        t = self.measured.time_s
        t_end = float(r.dense.time_s[-1])
        inside = t <= t_end
        states = np.empty((t.size, r.dense.coefficients.shape[2]))
        states[inside] = r.at(t[inside])
        n = r.options.n_modes
        m = 2 + n
        if not inside.all():   # a first-order extension over the few samples after a fast trial's run ended
            last = r.at(t_end)
            dt = t[~inside] - t_end
            states[~inside] = last
            states[~inside, :m] = last[:m] + dt[:, None] * last[m:2 * m]
        from flexswing.core.modes import shaft_modes

        tip = states[:, 2:m] @ shaft_modes(r.club, n).tip_deflection if n else np.zeros(t.size)
        return {"theta1_rad": states[:, 0], "theta2_rad": states[:, 1], "tip_deflection_m": tip}


def residual_whiteness(residual: np.ndarray) -> float:
    """The share of a residual's variance that is correlated from one sample to the next (0: white noise).

    For white noise plus a smooth model error the lag-one autocorrelation is the model
    error's share of the variance; the part of it below white noise's 3-sigma level,
    3/sqrt(n), is taken as chance (soft threshold, rescaled so that 1 stays 1).
    """
    r = np.asarray(residual, dtype=float)
    total = float(r @ r)
    if r.size < 3 or total == 0.0:
        return 0.0
    rho = float(r[:-1] @ r[1:]) / total
    chance = 3.0 / math.sqrt(r.size)
    return min(max((rho - chance) / (1.0 - chance), 0.0), 1.0)


def identify(measured: MeasuredSwing, club_guess: Club, fit: Sequence[str] = DEFAULT_FIT, *,
             robot: Robot | None = None, options: SimulationOptions | None = None) -> Identification:
    """Fit ``fit`` (names from :data:`PARAMETERS`) so that the model swings as ``measured`` did.

    The model swings ``club_guess`` with the parameters varied, the logged torque times the
    gain, the release at ``measured.release_time_s`` (the zero-crossing rule when it is
    None) and ``options`` (default: the stiffened model, two modes, RK4 at 1 ms or the
    stable step of the stiffest club searched). Parameters not fitted stay at the guess
    (the gain at 1). The fit runs in three passes: the angles up to twice the release time
    at nominal weights (the rigid-body motion first: a long record's shaft vibration has
    local minima), then every signal over the whole record, twice, each weighted by its
    residual RMS from the pass before. Raises SpecError for a bad ``fit`` or an
    exact-engine ``options``.

    Examples
    --------
    >>> from flexswing import Club, TrapezoidTorque
    >>> from flexswing.lab.virtual_robot import VirtualRobot
    >>> robot = VirtualRobot(club=Club(shaft_ei_nm2=86.0), torque_gain=1.04, angle_noise_rad=1e-4)
    >>> ident = identify(robot.measure(TrapezoidTorque(), deflection=False), Club(), ("ei", "torque_gain"))
    >>> round(ident.estimates["torque_gain"], 2)
    1.04
    """
    from scipy.optimize import least_squares

    check_instance("measured", measured, MeasuredSwing)
    check_instance("club_guess", club_guess, Club)
    robot = check_instance("robot", robot if robot is not None else Robot(), Robot)
    options = check_instance("options", options if options is not None else SimulationOptions(), SimulationOptions)
    if options.shaft_model is ShaftModel.EXACT:
        raise SpecError("SimulationOptions.shaft_model", "exact",
                        "'linear' or 'stiffened': identification samples the modal model's dense output")
    names = _check_fit(fit, club_guess, measured, options)
    model = _Model(measured, club_guess, names, robot, options)
    signals = model.signals
    angles = ("theta1_rad", "theta2_rad")
    n_of = {s: model.data[s].size for s in signals}

    t = measured.time_s
    t_window = min(float(t[-1]), 2.0 * measured.release_time_s if measured.release_time_s is not None
                   else 0.5 * float(t[-1]))
    window = t <= t_window
    whole = np.ones(t.size, dtype=bool)

    def residuals(x, noise, used, keep):
        sim = model.sample(model.swing(x))
        if sim is None:   # a diverged trial: a large, flat penalty the trust region backs away from
            return np.full(len(used) * int(keep.sum()), 1.0e3)
        return np.concatenate([((sim[s] - model.data[s]) / noise[s])[keep] for s in used])

    def split(r_weighted, noise, used):
        out, k = {}, 0
        for s in used:
            out[s] = r_weighted[k:k + n_of[s]] * noise[s]
            k += n_of[s]
        return out

    bound = math.log(SEARCH_FACTOR)
    p = len(names)
    kw = dict(bounds=(np.full(p, -bound), np.full(p, bound)), diff_step=DIFF_STEP, x_scale=1.0,
              xtol=1e-8, ftol=1e-10, gtol=1e-10, max_nfev=MAX_EVALUATIONS_PER_PASS)
    # The angles over the first part of the record (the rigid-body motion: a long record's
    # vibration has local minima), then every signal over the whole record, twice: each pass
    # weights a signal by its residual RMS in the pass before.
    passes = [(angles, window), (signals, whole), (signals, whole)]
    noise = dict(NOMINAL_NOISE)
    x = np.zeros(p)
    for used, keep in passes:
        sol = least_squares(residuals, x, args=(noise, used, keep), **kw)
        x = sol.x
        weights = {s: noise[s] for s in used}
        if keep is whole and used == signals:
            res = split(sol.fun, noise, used)
        else:   # the next pass weights every signal over the whole record
            sim = model.sample(model.swing(x))
            res = ({s: sim[s] - model.data[s] for s in signals} if sim is not None
                   else {s: np.full(t.size, NOMINAL_NOISE[s]) for s in signals})
        dof = math.sqrt(sol.fun.size / max(sol.fun.size - p, 1))
        noise = {**NOMINAL_NOISE, **{s: max(float(np.sqrt(np.mean(r ** 2))) * dof, NOISE_FLOOR[s])
                                     for s, r in res.items()}}
    converged = bool(sol.status > 0)
    jac, fun = np.asarray(sol.jac), sol.fun
    residual = split(fun, weights, signals)
    rms = {s: float(np.sqrt(np.mean(residual[s] ** 2))) for s in signals}

    # Covariance of the log parameters: C s^2 from the noise, C |delta|^2 from the model error
    # (the residual's correlated part, MODEL_ERROR_FACTOR times as large along the parameters).
    n_res = fun.size
    s2 = float(fun @ fun) / max(n_res - p, 1)
    share = {s: residual_whiteness(residual[s]) for s in signals}
    delta2 = MODEL_ERROR_FACTOR**2 * sum(n_of[s] * share[s] * rms[s] ** 2 / weights[s] ** 2 for s in signals)
    c_diag, corr = _covariance(jac)
    sigma_stat = np.sqrt(c_diag * s2)
    sigma_x = np.sqrt(c_diag * (s2 + delta2))
    final = model.swing(x)
    fitted = model.sample(final)
    values = model.values(x)
    tip_max = float(np.max(np.abs(fitted["tip_deflection_m"]))) if fitted is not None else math.nan

    status, reasons, rel = {}, {}, {}
    for i, name in enumerate(names):
        rel[name] = float(sigma_x[i])
        if abs(x[i]) >= bound * (1.0 - 1e-6):
            status[name] = Status.NOT_DETERMINED
            reasons[name] = (f"{name} ran to the edge of the search (a factor {SEARCH_FACTOR:g} from the guess): "
                             "the swing does not pin it down")
        elif not sigma_x[i] <= RELATIVE_UNCERTAINTY_LIMIT:
            status[name] = Status.NOT_DETERMINED
            why = (f"{name}'s relative standard uncertainty {sigma_x[i]:.3g} exceeds {RELATIVE_UNCERTAINTY_LIMIT:g}"
                   if math.isfinite(sigma_x[i]) else f"the signals do not depend on {name}")
            if name == "ei":
                why += ((f" (the shaft bends at most {1e3 * tip_max:.3g} mm in this record" if math.isfinite(tip_max)
                         else " (the fitted swing gives no finite tip deflection to tell how far the shaft bends")
                        + ("" if "tip_deflection_m" in signals else ", and the tip deflection was not measured")
                        + ")")
            reasons[name] = why
        else:
            status[name] = Status.OK

    estimates, uncertainties = {}, {}
    head = "ic" if "ic" in names else "head_mass"
    for name in ("ei", "head_mass", "ic", "torque_gain"):
        source = head if name in ("head_mass", "ic") else name
        if source not in names:
            continue
        i = names.index(source)
        if status[source] != Status.OK:
            estimates[name] = uncertainties[name] = None
            continue
        estimates[name] = values[name]
        if name == "ic":   # Ic is linear in the head mass: its sigma is dIc/dMp times the head's
            uncertainties[name] = _head_factor(club_guess) * values["head_mass"] * float(sigma_x[i])
        else:
            uncertainties[name] = values[name] * float(sigma_x[i])

    club = model.club(np.where([status[n] == Status.OK for n in names], x, 0.0))
    parts = [f"fitted {', '.join(names)} to {', '.join(signals)} ({measured.time_s.size} samples at "
             f"{measured.sample_hz:.0f} Hz) in {model.swings} swings"]
    if not converged:
        parts.append("the last pass stopped at its evaluation limit before converging")
    modelled = [s for s in signals if share[s] > 0.0]
    if modelled:
        parts.append("the residual of " + ", ".join(f"{s} ({100 * share[s]:.0f} %)" for s in modelled)
                     + " is model error (correlated from sample to sample): the uncertainties include it, "
                     f"{math.sqrt(1.0 + delta2 / s2):.3g} times the noise's alone")
    parts += [reasons[n] + f"; {n} is not determined" for n in names if status[n] != Status.OK]
    if model.step_note:
        parts.append(model.step_note)
    return Identification(
        measured=measured, club_guess=club_guess, club=club, parameters=names,
        estimates=MappingProxyType(estimates), uncertainties=MappingProxyType(uncertainties),
        best_fit=MappingProxyType({n: values[n] for n in values if n in estimates or n in names}),
        relative_uncertainty=MappingProxyType(rel),
        noise_relative_uncertainty=MappingProxyType({n: float(sigma_stat[i]) for i, n in enumerate(names)}),
        correlation=readonly(corr, float), status=MappingProxyType(status), reasons=MappingProxyType(reasons),
        residual_rms=MappingProxyType(rms),
        noise=MappingProxyType({s: rms[s] * math.sqrt(1.0 - share[s]) for s in signals}),
        model_error_rms=MappingProxyType({s: rms[s] * math.sqrt(share[s]) for s in signals}),
        signals=signals, swings=model.swings, converged=converged, message="; ".join(parts),
        fitted=MappingProxyType({k: readonly(v, float) for k, v in (fitted or {}).items()}), swing=final)


def _covariance(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The diagonal of (J^T J)^-1 and the parameters' correlation matrix, from the weighted Jacobian.

    A direction the Jacobian does not see (a singular value below 1e-10 of the largest)
    gives the parameters along it an infinite variance.
    """
    p = jac.shape[1]
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    small = sv <= 1e-10 * (sv[0] if sv.size and sv[0] > 0 else 1.0)
    inv = np.where(small, 0.0, 1.0 / np.where(small, 1.0, sv) ** 2)
    cov = (vt.T * inv) @ vt
    var = np.clip(np.diag(cov), 0.0, None)
    if small.any():
        var = np.where(np.abs(vt[small]).max(axis=0) > 1e-8, math.inf, var)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.sqrt(np.outer(var, var))
    corr = np.where(np.isfinite(corr), corr, np.nan)
    np.fill_diagonal(corr, 1.0)
    return var, corr.reshape(p, p)


__all__ = ["identify", "Identification", "Status", "PARAMETERS", "DEFAULT_FIT", "SIGNALS", "club_with",
           "residual_whiteness", "RELATIVE_UNCERTAINTY_LIMIT", "SEARCH_FACTOR"]
