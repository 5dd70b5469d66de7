"""Correct a plan from trial swings on the robot: quasi-Newton on the measured miss.

In a lab the model is never exact (the torque constant a few % off, EI and head mass known
roughly), so the model's plan misses the command on the real robot. Each trial swings one
torque x = (Tmax [N m], Tu [ms]) and measures (Hv, theta_im); the next torque is a Newton
step on the measured residual F = (Hv / Hvs - 1, theta_im - 3 pi/2). The Jacobian starts as
the model's at its plan (forward differences, two model swings) and is updated by
Broyden's good update from the trials. The first trial is the model's exact plan.

The torque is a family's (:class:`~flexswing.torque.TorqueFamily`): the model plan's
trapezoids by default, or (``family=``, ``start=``) any family with two free parameters,
whose model plan :func:`flexswing.plan` makes from the start torque; x is then the two free
parameters in the family's working units (N m, ms), and ``measure`` takes all the family's
values in its order.

The same fold of the trials serves both entries: :func:`next_trial` replays recorded trials
(from a lab notebook or a CSV) and says what to swing next; :func:`correct_plan` asks a
``measure(tmax_nm, tu_s)`` callable for each trial and is a loop over :func:`next_trial`'s
logic, so the two agree by construction.

Noise, in tolerance units (each residual component divided by its tolerance): (1) a row
of the Jacobian (Hv's or theta_im's) takes Broyden's update only from a step predicted to
change that component by at least ``SECANT_TOLERANCES`` (8) tolerances; a shorter secant
fits mostly the noise and would spoil the Jacobian (a 1 % step's secant, with 0.2 % and
0.002 rad noise, sent the next step 25-60 ms off in Tu), and an update that flips the
Jacobian's orientation or makes it near singular is dropped. (2) Trials within
``NOISE_TOLERANCES`` (4) tolerances of the command are in the noise: the step starts from
their mean (their residuals averaged through the Jacobian), so the noise of one swing
does not set the next torque; none of them is rejected as worse. (3) A trial reached by a
long step (>= SECANT_TOLERANCES) cannot end the correction even when it measures within
the tolerances: its landing is uncertain by the Jacobian's error times the step, more
than the tolerance, and a lucky measurement would stop it off the command; the next,
short step confirms it. A trial worse than the one it stepped from, and beyond the noise,
is rejected: the next step starts again from the better trial, halved. A step changes
Tmax and Tu by at most ``MAX_STEP_FRACTION`` and is clipped to the planner's bounds.

Tolerances, on the measured (averaged) trial: |Hv / Hvs - 1| <= 0.25 % and
|theta_im - 3 pi/2| <= 0.005 rad. A trial that ends the correction was aimed at the
command by a short step, so its true miss is about the noise of the trials that set it
(0.2 % / sqrt(n)); with 0.2 % Hv noise, a measurement within 0.25 % then left the true
miss within 0.5 % in 899 of 900 simulated corrections (the other 0.57 %), where 0.3 % let
2 of 600 stop above 0.5 % and 0.2 % cost 10 % more corrections a fifth trial for no gain
(docs/plan-correction.md). 0.005 rad is 2.5 sigma of 0.002 rad encoder noise and half
the 0.01 rad target. With a noisier robot, average ``repeats`` swings per torque (about
(sigma / 0.2 %)^2) rather than loosen the tolerances. When ``max_trials`` runs out, the torque handed back
is the next step from the mean of the near trials, the best estimate there is.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from flexswing.common.numerics import broyden_update, finite_float, forward_jacobian
from .planner import POSTURE_ANGLE_RAD, CountingSwing, PlanBounds, PlanningError, SwingPlan, plan
from flexswing.common.errors import check_number as _check, is_sequence
from flexswing.core.specs import Club, Robot, SimulationOptions, SpecError
from flexswing.simulator.swing import PreparedSwing
from flexswing.core.torque import DEFAULT_TE_S, MAX_TORQUE_NM, TorqueFamily, TrapezoidFamily, TrapezoidTorque, milliseconds_hint

HV_TOLERANCE = 2.5e-3               # |Hv / Hvs - 1| of the measured trial
THETA_TOLERANCE_RAD = 5.0e-3        # |theta_im - 3 pi/2| of the measured trial
MAX_STEP_FRACTION = 0.1             # a step changes Tmax and Tu by at most 10 %
NOISE_TOLERANCES = 4.0              # misses and steps within 4 tolerances are in the noise (see above)
SECANT_TOLERANCES = 8.0             # a Jacobian row is updated only from a secant at least this long
# The model's finite-difference steps are the family's (Parameter.step: 0.25 N m, 0.25 ms).

Measure = Callable[..., tuple[float, float]]   # measure(*the family's values) -> (Hv, theta_im)


@dataclass(frozen=True)
class Trial:
    """One torque swung on the robot and what was measured (averaged over ``swings`` swings).

    Hv or theta_im may be NaN (no impact or no catch-up on the robot): such a trial counts
    as a failed step. A trial of a trapezoid is (tmax_nm, tu_s); one of another family
    holds the family's parameter ``values`` (in its order; tmax_nm and tu_s are then NaN):
    make it with :meth:`at`.
    """

    tmax_nm: float
    tu_s: float
    head_speed_mps: float
    theta_im_rad: float
    swings: int = 1
    values: tuple[float, ...] = ()

    def __post_init__(self):
        if self.values:
            object.__setattr__(self, "values", tuple(_check(f"Trial.values[{k}]", v) for k, v in enumerate(self.values)))
            object.__setattr__(self, "tmax_nm", math.nan)
            object.__setattr__(self, "tu_s", math.nan)
        else:
            object.__setattr__(self, "tmax_nm",
                               _check("Trial.tmax_nm", self.tmax_nm, 0.0, MAX_TORQUE_NM, low_open=True, unit="N m"))
            with milliseconds_hint():   # a trials file in ms: say so
                object.__setattr__(self, "tu_s", _check("Trial.tu_s", self.tu_s, 0.0, 5.0, low_open=True, unit="s"))
        for name in ("head_speed_mps", "theta_im_rad"):
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise SpecError(f"Trial.{name}", getattr(self, name), "a number (NaN where not measured)") from None
            object.__setattr__(self, name, value)
        if not (math.isnan(self.head_speed_mps) or 0.0 < self.head_speed_mps < 1000.0):
            raise SpecError("Trial.head_speed_mps", self.head_speed_mps, "(0, 1000) m/s, or NaN")
        if isinstance(self.swings, bool) or not isinstance(self.swings, int) or self.swings < 1:
            raise SpecError("Trial.swings", self.swings, "an integer >= 1")

    @classmethod
    def at(cls, family: TorqueFamily, values: Sequence[float], head_speed_mps: float, theta_im_rad: float,
           swings: int = 1) -> "Trial":
        """A trial of the family's torque at ``values`` (a trapezoid's as (tmax_nm, tu_s))."""
        if isinstance(family, TrapezoidFamily):
            return cls(*values, head_speed_mps, theta_im_rad, swings)
        return cls(math.nan, math.nan, head_speed_mps, theta_im_rad, swings, tuple(values))   # checked there

    @classmethod
    def of(cls, trial, family: TorqueFamily | None = None) -> "Trial":
        """A Trial from a Trial or a (*the family's values, head_speed_mps, theta_im_rad) sequence
        (the trapezoid's: (tmax_nm, tu_s, head_speed_mps, theta_im_rad))."""
        if isinstance(trial, Trial):
            return trial
        names = [p.name for p in family.parameters] if family is not None else ["tmax_nm", "tu_s"]
        allowed = f"a Trial or ({', '.join(names)}, head_speed_mps, theta_im_rad)"
        if not is_sequence(trial):
            raise SpecError("trial", trial, allowed)
        values = tuple(trial)
        if len(values) != len(names) + 2:
            raise SpecError("trial", trial, allowed)
        if family is None:
            return cls(*values)
        return cls.at(family, values[:-2], values[-2], values[-1])

    @property
    def parameter_values(self) -> tuple[float, ...]:
        """The torque's parameter values in its family's order ((tmax_nm, tu_s) for a trapezoid)."""
        return self.values or (self.tmax_nm, self.tu_s)

    def errors(self, commanded_speed_mps: float) -> tuple[float, float]:
        """(Hv / Hvs - 1, theta_im - 3 pi/2): the residual the correction drives to zero."""
        return self.head_speed_mps / commanded_speed_mps - 1.0, self.theta_im_rad - POSTURE_ANGLE_RAD

    def summary(self, commanded_speed_mps: float, family: TorqueFamily | None = None) -> dict:
        """JSON-ready; with a family other than the trapezoid, also its ``parameters`` by name."""
        e_hv, e_th = self.errors(commanded_speed_mps)
        out = {"tmax_nm": finite_float(self.tmax_nm) if self.values else self.tmax_nm,
               "tu_s": finite_float(self.tu_s) if self.values else self.tu_s,
               "head_speed_mps": finite_float(self.head_speed_mps),
               "theta_im_rad": finite_float(self.theta_im_rad), "swings": self.swings,
               "e_hv_percent": finite_float(100.0 * e_hv), "theta_im_error_rad": finite_float(e_th)}
        if self.values and family is not None:
            out["parameters"] = family.named(self.values)
        return out


def _torque_figures(family: TorqueFamily, torque) -> dict:
    """The torque's family and its parameters by name (JSON-ready)."""
    return {"family": family.name, "parameters": family.named(family.values_of(torque))}


def _plan_figures(p: SwingPlan) -> dict:
    tq = p.torque
    return {"tmax_nm": getattr(tq, "tmax_nm", None), "tu_s": getattr(tq, "tu_s", None), "te_s": getattr(tq, "te_s", None),
            "head_speed_mps": finite_float(p.head_speed_mps), "theta_im_rad": finite_float(p.theta_im_rad),
            "shaft_model": p.shaft_model, **_torque_figures(p.torque_family, tq)}


@dataclass(frozen=True)
class NextTrial:
    """What to swing next: ``status`` "next" (``torque`` is the next trial) or "converged"
    (the last trial met the command; ``torque`` is its torque, to keep).

    ``trials`` are the trials as folded (consecutive swings of the same torque averaged);
    ``limited`` says the step was shortened (halved after a worse trial, capped at
    MAX_STEP_FRACTION, or clipped to the bounds).
    """

    status: str
    torque: TrapezoidTorque
    commanded_speed_mps: float
    trials: tuple[Trial, ...]
    message: str
    hv_tolerance: float
    theta_tolerance_rad: float
    limited: bool = False
    model_plan: SwingPlan = field(default=None, repr=False)
    family: TorqueFamily | None = None   # None: the model plan's trapezoids

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def torque_family(self) -> TorqueFamily:
        return self.family if self.family is not None else self.model_plan.torque_family

    def summary(self) -> dict:
        """JSON-ready: status, the next (or kept) torque (``next_parameters`` by name, its
        ``family``), each trial with its errors, the model plan (None without one)."""
        fam, tq = self.torque_family, self.torque
        figures = _torque_figures(fam, tq)
        return {"status": self.status, "message": self.message, "commanded_speed_mps": self.commanded_speed_mps,
                "next_tmax_nm": getattr(tq, "tmax_nm", None), "next_tu_s": getattr(tq, "tu_s", None),
                "te_s": getattr(tq, "te_s", None),
                "limited": self.limited, "hv_tolerance": self.hv_tolerance,
                "theta_tolerance_rad": self.theta_tolerance_rad,
                "trials": [t.summary(self.commanded_speed_mps, fam) for t in self.trials],
                "model_plan": _plan_figures(self.model_plan),
                "family": figures["family"], "next_parameters": figures["parameters"]}


@dataclass(frozen=True)
class PlanCorrection:
    """The outcome of :func:`correct_plan`: the trials, whether the last met the command, the torque.

    ``torque`` is the converged trial's torque, or (not converged) the next one to try.
    ``swings`` counts robot swings (trials times repeats).
    """

    commanded_speed_mps: float
    converged: bool
    torque: TrapezoidTorque
    trials: tuple[Trial, ...]
    message: str
    hv_tolerance: float
    theta_tolerance_rad: float
    model_plan: SwingPlan = field(repr=False)
    family: TorqueFamily | None = None   # None: the model plan's trapezoids

    @property
    def torque_family(self) -> TorqueFamily:
        return self.family if self.family is not None else self.model_plan.torque_family

    @property
    def swings(self) -> int:
        return sum(t.swings for t in self.trials)

    @property
    def tmax_nm(self) -> float:
        return self.torque.tmax_nm

    @property
    def tu_s(self) -> float:
        return self.torque.tu_s

    @property
    def te_s(self) -> float:
        return self.torque.te_s

    def summary(self) -> dict:
        """JSON-ready figures: converged, the final torque (``parameters`` by name, its ``family``),
        each trial with its errors, the model plan (None without one)."""
        fam, tq = self.torque_family, self.torque
        return {"converged": self.converged, "message": self.message, "commanded_speed_mps": self.commanded_speed_mps,
                "tmax_nm": getattr(tq, "tmax_nm", None), "tu_s": getattr(tq, "tu_s", None),
                "te_s": getattr(tq, "te_s", None), "swings": self.swings,
                "hv_tolerance": self.hv_tolerance, "theta_tolerance_rad": self.theta_tolerance_rad,
                "trials": [t.summary(self.commanded_speed_mps, fam) for t in self.trials],
                "model_plan": _plan_figures(self.model_plan), **_torque_figures(fam, tq)}


def _same_torque(a: Sequence[float], b: Sequence[float]) -> bool:
    """The same parameter values, to 1e-9 relative (a repeat, or a step clipped back onto the last trial)."""
    return len(a) == len(b) and all(math.isclose(u, v, rel_tol=1e-9) for u, v in zip(a, b))


def _merge_repeats(trials: Sequence[Trial]) -> tuple[Trial, ...]:
    """Consecutive trials of the same torque as one, Hv and theta_im averaged (weighted by swings)."""
    out: list[Trial] = []
    for t in trials:
        prev = out[-1] if out else None
        if prev is not None and _same_torque(prev.parameter_values, t.parameter_values):
            n = prev.swings + t.swings
            hv = (prev.head_speed_mps * prev.swings + t.head_speed_mps * t.swings) / n
            theta = (prev.theta_im_rad * prev.swings + t.theta_im_rad * t.swings) / n
            out[-1] = dataclasses.replace(prev, head_speed_mps=hv, theta_im_rad=theta, swings=n)
        else:
            out.append(t)
    return tuple(out)


class _Corrector:
    """The model side of a correction: its start, its Jacobian there, the bounds and tolerances.

    The torque is the family's, varied in its two free parameters (working units: N m,
    ms). :meth:`advise` folds a list of trials into the next torque; it is a pure function
    of the trials, so a replay gives what the live loop gave.
    """

    def __init__(self, model: CountingSwing, start_torque, speed: float, hv_tolerance: float,
                 theta_tolerance_rad: float, model_plan: SwingPlan | None = None):
        self.plan = model_plan
        self.family = family = model.family
        if len(family.free) != 2:
            raise SpecError("family", family, "a torque family with two free parameters (fix the others with "
                                              "equal bounds): the correction solves for Hv and theta_im")
        self.start_torque = start_torque
        self.speed = speed
        self.tol = np.array([hv_tolerance, theta_tolerance_rad])
        self.lo, self.hi = family.working_bounds()

        def residual(x):
            hv, theta = model(*family.values_at(x))
            return np.array([hv / self.speed - 1.0, theta - POSTURE_ANGLE_RAD])

        self.x0 = family.working(family.values_of(start_torque))
        jac = forward_jacobian(residual, self.x0, residual(self.x0), family.working_steps(), self.hi)
        if jac is None or not np.all(np.isfinite(jac)) or abs(np.linalg.det(jac)) < 1e-300:
            raise PlanningError(f"the model's Jacobian at its plan for {self.speed:g} m/s is not usable "
                                f"(a probe swing gave no impact or no catch-up)")
        self.jacobian = jac

    @classmethod
    def of_plan(cls, model_plan: SwingPlan, hv_tolerance: float, theta_tolerance_rad: float) -> "_Corrector":
        """A correction that starts from a model plan, on its model (on the exact engine: its stiffened start's)."""
        modal = model_plan.start_plan or model_plan
        model = CountingSwing(PreparedSwing(modal.swing.club, modal.swing.robot, modal.swing.release,
                                            modal.swing.options), model_plan.torque_family)
        return cls(model, model_plan.torque, model_plan.commanded_speed_mps, hv_tolerance, theta_tolerance_rad,
                   model_plan)

    def _norm(self, F: np.ndarray) -> float:
        return float(np.hypot(*(F / self.tol)))

    def _met(self, F: np.ndarray) -> bool:
        return bool(np.all(np.isfinite(F)) and np.all(np.abs(F) <= self.tol))

    def _torque(self, x: np.ndarray):
        return self.family.build(*self.family.values_at(x))

    def _update(self, jac: np.ndarray, dx: np.ndarray, dF: np.ndarray) -> np.ndarray:
        """Broyden's update, row by row: only the rows whose predicted change is beyond the noise.

        Each row of Broyden's update is its own (it fits one component's secant); a row whose
        change is under SECANT_TOLERANCES tolerances would fit mostly noise. An update that
        flips the Jacobian's orientation or brings it near singular is dropped.
        """
        rows = np.abs(jac @ dx) / self.tol >= SECANT_TOLERANCES
        if not np.any(rows):
            return jac
        new = jac.copy()
        new[rows] = broyden_update(jac, dx, dF)[rows]
        return new if np.linalg.det(new) / np.linalg.det(jac) > 0.2 else jac

    def _step(self, jac: np.ndarray, xb: np.ndarray, Fb: np.ndarray, halvings: int) -> tuple[np.ndarray, bool]:
        """The damped Newton step from (xb, Fb): halved per rejection, capped, clipped to the bounds."""
        try:
            step = -np.linalg.solve(jac, Fb)
        except np.linalg.LinAlgError:
            step = -np.linalg.solve(self.jacobian, Fb)   # a degenerate update: fall back to the model
        step = step * 0.5 ** halvings
        limited = halvings > 0
        cap = float(np.max(np.abs(step) / (MAX_STEP_FRACTION * np.abs(xb))))
        if cap > 1.0:
            step, limited = step / cap, True
        x = np.clip(xb + step, self.lo, self.hi)
        return x, limited or not np.allclose(x, xb + step, rtol=0.0, atol=1e-12)

    def advise(self, trials: Sequence) -> NextTrial:
        """The next torque after ``trials`` (in the order swung), or "converged"; see the module docstring."""
        fam = self.family
        if not is_sequence(trials):
            raise SpecError("trials", trials, "a sequence of trials, each a Trial or (*the torque's values, "
                                              "head_speed_mps, theta_im_rad)")
        trials = _merge_repeats([Trial.of(t, fam) for t in trials])
        common = dict(commanded_speed_mps=self.speed, trials=trials, hv_tolerance=float(self.tol[0]),
                      theta_tolerance_rad=float(self.tol[1]), model_plan=self.plan, family=fam)
        if not trials:
            return NextTrial("next", self.start_torque, message="no trials yet: swing the model plan", **common)
        points = [(fam.working(t.parameter_values), np.array(t.errors(self.speed)), t.swings) for t in trials]
        jac = self.jacobian.copy()
        base = None            # (x, F) of the trial the next step starts from
        halvings = 0           # worse trials since the base: the step from it is halved as often
        long_step = True       # the last trial was reached by a step beyond the noise
        for x, F, _ in points:
            if not np.all(np.isfinite(F)):
                halvings += base is not None
                continue
            if base is None:
                base = (x, F)
                continue
            dx = x - base[0]
            long_step = self._norm(jac @ dx) >= SECANT_TOLERANCES
            jac = self._update(jac, dx, F - base[1])
            if self._norm(F) <= max(self._norm(base[1]), NOISE_TOLERANCES):
                base, halvings = (x, F), 0
            else:
                halvings += 1
        F_last = points[-1][1]
        if self._met(F_last) and not (long_step and len(trials) > 1):
            last = trials[-1]
            return NextTrial("converged", fam.build(*last.parameter_values),
                             message=f"trial {len(trials)} met the command: e_hv {100 * F_last[0]:+.3f} %, "
                                     f"theta_im error {F_last[1]:+.4f} rad", **common)
        if base is None:
            raise PlanningError(f"none of the {len(trials)} trial(s) measured a finite Hv and theta_im: "
                                f"there is no swing to step from")
        xb, Fb = base
        what = "the trial at"
        near = [(x, F, n) for x, F, n in points if np.all(np.isfinite(F)) and self._norm(F) <= NOISE_TOLERANCES]
        if halvings == 0 and len(near) > 1 and self._norm(Fb) <= NOISE_TOLERANCES:
            w = np.array([n for _, _, n in near], dtype=float)
            xb = w @ np.array([x for x, _, _ in near]) / w.sum()
            Fb = w @ np.array([F for _, F, _ in near]) / w.sum()
            what = f"the mean of the {len(near)} trials near the command,"
        x, limited = self._step(jac, xb, Fb, halvings)
        msg = f"step from {what} {fam.describe(fam.values_at(xb), digits=3)} (e_hv {100 * Fb[0]:+.3f} %, " \
              f"theta_im error {Fb[1]:+.4f} rad)"
        if limited:
            msg += "; the step was shortened (halved after a worse trial, capped or clipped to the bounds)"
        return NextTrial("next", self._torque(x), message=msg, limited=limited, **common)


def _corrector(club, head_speed_mps, robot, options, te_s, bounds, hv_tolerance, theta_tolerance_rad,
               family=None, start=None) -> _Corrector:
    """From the model's exact plan: of a trapezoid (no family given), or of ``family`` from ``start``."""
    hv_tolerance = _check("hv_tolerance", hv_tolerance, 0.0, 0.5, low_open=True, unit="(fraction of Hv)")
    theta_tolerance_rad = _check("theta_tolerance_rad", theta_tolerance_rad, 0.0, 1.0, low_open=True, unit="rad")
    model_plan = plan(club, head_speed_mps, robot, "exact", te_s=te_s, bounds=bounds, options=options,
                      family=family, start=start)
    return _Corrector.of_plan(model_plan, hv_tolerance, theta_tolerance_rad)


def next_trial(club: Club | None, head_speed_mps: float, trials: Sequence = (), *, robot: Robot | None = None,
               options: SimulationOptions | None = None, te_s: float = DEFAULT_TE_S,
               hv_tolerance: float = HV_TOLERANCE, theta_tolerance_rad: float = THETA_TOLERANCE_RAD,
               bounds: PlanBounds | None = None, family: TorqueFamily | None = None, start=None) -> NextTrial:
    """The next torque to try after the recorded ``trials`` (each a :class:`Trial` or
    (tmax_nm, tu_s, head_speed_mps, theta_im_rad)), in the order they were swung.

    With a ``family`` (two free parameters) the model's plan is the family's, planned from
    ``start`` (a torque of the family, or its parameter values; :func:`flexswing.plan`),
    and a trial is (*the family's values, head_speed_mps, theta_im_rad).

    With no trials: the model's exact plan. Otherwise the model Jacobian is Broyden-updated
    through the trials and a damped Newton step taken; status "converged" when the last
    trial met the command. Consecutive trials of the same torque are averaged (repeats).
    Raises PlanningError when the model cannot plan the speed.

    Examples
    --------
    >>> import flexswing as fs
    >>> from flexswing.planning.adapt import next_trial
    >>> first = next_trial(fs.Club(shaft_ei_nm2=100.0), 38.0)
    >>> first.status, first.torque == fs.plan(fs.Club(shaft_ei_nm2=100.0), 38.0).torque
    ('next', True)
    """
    return _corrector(club, head_speed_mps, robot, options, te_s, bounds, hv_tolerance,
                      theta_tolerance_rad, family, start).advise(trials)


def _measured(measure: Measure, family: TorqueFamily, values: Sequence[float]) -> tuple[float, float]:
    """``measure(*values)`` as (Hv, theta_im), or a SpecError naming ``measure`` and what it returned.

    The contract: two numbers, each finite or NaN (not measured: no impact or no catch-up),
    Hv as a Trial takes it.
    """
    got = measure(*values)
    allowed = "(head_speed_mps, theta_im_rad) from measure(): two numbers, each finite or NaN where not measured"
    pair = tuple(got) if is_sequence(got) else ()
    if len(pair) != 2:
        raise SpecError("measure", got, allowed)
    out = []
    for v in pair:
        if isinstance(v, (bool, np.bool_, str, bytes)):
            raise SpecError("measure", got, allowed)
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise SpecError("measure", got, allowed) from None
        if math.isinf(x):
            raise SpecError("measure", got, allowed)
        out.append(x)
    try:
        Trial.at(family, values, out[0], out[1])   # Hv's range, as a trial takes it
    except SpecError as exc:
        raise SpecError("measure", got, f"{allowed} ({exc})") from None
    return out[0], out[1]


def correct_plan(club: Club | None, head_speed_mps: float, measure: Measure, max_trials: int = 6, *,
                 robot: Robot | None = None, options: SimulationOptions | None = None, te_s: float = DEFAULT_TE_S,
                 hv_tolerance: float = HV_TOLERANCE, theta_tolerance_rad: float = THETA_TOLERANCE_RAD,
                 repeats: int = 1, bounds: PlanBounds | None = None, family: TorqueFamily | None = None,
                 start=None) -> PlanCorrection:
    """Swing trials on the robot through ``measure(tmax_nm, tu_s) -> (Hv [m/s], theta_im [rad])``
    until one meets the command, starting from the model's plan of ``club`` (see the module docstring).

    With a ``family`` (two free parameters; the others fixed by equal bounds) the trials
    are the family's torques, ``measure(*values)`` takes its parameter values in its order,
    and the model's plan is the family's, planned from ``start`` (a torque of the family,
    or its values; :func:`flexswing.plan`).

    Each torque is measured ``repeats`` times and averaged. Stops when the measured trial is
    within ``hv_tolerance`` (fraction) and ``theta_tolerance_rad``, after ``max_trials``
    torques, or when the bounds leave no step to take. ``robot``, ``options``, ``te_s`` and
    ``bounds`` are the model's, as for :func:`flexswing.plan`.

    Examples
    --------
    >>> import flexswing as fs
    >>> from flexswing.lab.virtual_robot import VirtualRobot
    >>> lab = VirtualRobot(club=fs.Club(shaft_ei_nm2=108.0), torque_gain=1.06)
    >>> fix = fs.correct_plan(fs.Club(shaft_ei_nm2=100.0), 38.0, lab.swing)
    >>> fix.converged, len(fix.trials) <= 4
    (True, True)
    """
    if not callable(measure):
        raise SpecError("measure", measure, "a callable measure(tmax_nm, tu_s) -> (head_speed_mps, theta_im_rad)")
    for name, value in (("max_trials", max_trials), ("repeats", repeats)):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 100:
            raise SpecError(name, value, "an integer in [1, 100]")
    corrector = _corrector(club, head_speed_mps, robot, options, te_s, bounds, hv_tolerance, theta_tolerance_rad,
                           family, start)
    fam = corrector.family
    trials: list[Trial] = []
    advice = corrector.advise(trials)
    stuck = False
    while not advice.converged and len(trials) < max_trials:
        values = fam.values_of(advice.torque)
        if trials and _same_torque(values, trials[-1].parameter_values):
            stuck = True   # clipped back onto the last torque: the bounds leave no step
            break
        measured = np.array([_measured(measure, fam, values) for _ in range(repeats)])
        trials.append(Trial.at(fam, values, float(measured[:, 0].mean()), float(measured[:, 1].mean()), repeats))
        advice = corrector.advise(trials)
    n = len(trials)
    if advice.converged:
        msg = f"converged in {n} trial{'s' if n != 1 else ''} ({n * repeats} swings): {advice.message}"
    elif stuck:
        msg = f"not converged: the command needs a torque outside the bounds ({advice.message})"
    else:
        msg = f"not converged in {n} trials; next: {advice.message}"
    return PlanCorrection(commanded_speed_mps=corrector.speed, converged=advice.converged, torque=advice.torque,
                          trials=tuple(trials), message=msg, hv_tolerance=float(corrector.tol[0]),
                          theta_tolerance_rad=float(corrector.tol[1]), model_plan=corrector.plan, family=fam)


__all__ = ["correct_plan", "next_trial", "Trial", "NextTrial", "PlanCorrection", "HV_TOLERANCE",
           "THETA_TOLERANCE_RAD"]
