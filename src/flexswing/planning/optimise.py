"""Plan a torque with more parameters than the two conditions fix, and choose the rest by an objective.

A two-step torque (:class:`~flexswing.core.torque.TwoStepFamily`: t1 until the switch, t2 until
tu, each change over a ramp) has four free parameters with its ramp fixed; the commanded
speed and the posture condition fix two. :func:`plan_optimised` splits them:

* the *shape* (t2/t1 and the switch as a fraction of tu) is chosen by a bounded Nelder-Mead
  search (scipy) over log2(t2/t1) and switch/tu;
* for each shape an *inner plan* solves the two conditions for (t1, tu): the exact method's
  Newton iteration on the family :class:`~flexswing.core.torque.TwoStepShape`
  (:func:`flexswing.planning.planner.plan` with ``family=``).

The objective is the plan's swing's efficiency index (``"efficiency"``, maximised:
:attr:`~flexswing.simulator.result.SwingResult.efficiency`, the head's kinetic energy at impact
over the shoulder's work up to impact) or its peak torque (``"min-peak-torque"``: max(|t1|, |t2|),
minimised). The search starts from t1 = t2 (t2/t1 = 1), which the plan of the trapezoid for the
same speed gives (:func:`trapezoid_start`): the trapezoid's calibration names the reachable
range, and the optimum is never worse than that first shape (it is one of the points searched).
On the exact engine the shape is optimised on the stiffened model and the best plan then
corrected by exact swings (:func:`~flexswing.planning.planner.correct_on_exact_engine`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from flexswing.core.specs import ShaftModel, SimulationOptions, SpecError
from flexswing.core.torque import DEFAULT_TE_S, TrapezoidTorque, TwoStepFamily, TwoStepShape
from flexswing.core.torque import bounds_within
from flexswing.planning.objectives import OBJECTIVES, objective_value, peak_torque_nm  # noqa: F401 (re-exported)
from flexswing.planning.planner import PlanningError, SwingPlan, correct_on_exact_engine, plan

T2_PER_T1_BOUNDS = (0.25, 4.0)          # the second step a quarter to four times the first
SWITCH_FRACTION_BOUNDS = (0.1, 0.9)     # the switch between a tenth and nine tenths of tu
MAX_EVALUATIONS = 100                   # inner plans (each some 4 to 10 swings)
SEARCH_STEPS = (0.5, 0.15)              # the first simplex's size in log2(t2/t1) and switch/tu
SEARCH_TOLERANCES = (0.01, 1.0e-4)      # Nelder-Mead's xatol (log2 ratio, fraction) and fatol (objective)


def trapezoid_start(trapezoid: TrapezoidTorque, shape: TwoStepShape) -> tuple[float, float]:
    """(t1, tu) of a two-step of ``shape`` with the trapezoid's impulse and its mid-ramp duration.

    A trapezoid (Tmax, Tu, Te) is a two-step with t1 = t2 = Tmax, ramps (Tu - Te)/2 and
    tu = (Tu + Te)/2; a shape of other steps keeps that tu and the impulse t1 tu (f + r (1 - f)),
    r = t2/t1, f = switch/tu (ramps aside).
    """
    tmax, _, _, tu, _ = trapezoid_as_two_step(trapezoid)
    return tmax / _impulse_per_t1_tu(shape), tu


def trapezoid_as_two_step(trapezoid: TrapezoidTorque) -> tuple[float, float, float, float, float]:
    """The two-step parameters (t1, t2, switch, tu, ramp) of the same torque as a trapezoid: t1 = t2 = Tmax,
    ramp (Tu - Te)/2, tu = (Tu + Te)/2 (the second step ends where the trapezoid starts to fall), the
    switch anywhere on the plateau (its middle). Needs a ramp within the two-step's (1 us to 0.1 s)."""
    ramp = trapezoid.ramp_s
    tu = 0.5 * (trapezoid.tu_s + trapezoid.te_s)
    return trapezoid.tmax_nm, trapezoid.tmax_nm, 0.5 * (ramp + tu), tu, ramp


def _impulse_per_t1_tu(shape: TwoStepShape) -> float:
    f, r = shape.switch_fraction, shape.t2_per_t1
    return f + r * (1.0 - f)


def plan_optimised(club=None, head_speed_mps: float = 40.0, robot=None, *, family: TwoStepFamily | None = None,
                   objective: str = "efficiency", t2_per_t1_bounds=T2_PER_T1_BOUNDS,
                   switch_fraction_bounds=SWITCH_FRACTION_BOUNDS, max_evaluations: int = MAX_EVALUATIONS,
                   te_s: float = DEFAULT_TE_S, bounds=None, release=None,
                   options: SimulationOptions | None = None) -> SwingPlan:
    """Plan a two-step torque for ``head_speed_mps`` with theta_im = 3 pi/2, its shape chosen by ``objective``.

    ``family``: the two-step family (its bounds; its ramp must be fixed, by default 1 ms).
    ``t2_per_t1_bounds`` and ``switch_fraction_bounds`` bound the shape searched (equal bounds fix
    it: ``t2_per_t1_bounds=(1, 1)`` plans t1 = t2); ``te_s`` and ``bounds`` are the trapezoid
    plan's that starts the search (:func:`flexswing.planning.planner.plan`). At most
    ``max_evaluations`` inner plans. The plan's ``simulations`` counts every swing (the
    trapezoid's plan, each inner plan's Newton swings and its planned swing; the trapezoid's
    calibration is ``calibration_simulations``); ``optimisation`` holds the objective, its value,
    the shape, the start and the trapezoid plan. PlanningError when the speed is out of reach
    (the message names the trapezoid's reachable range) or no shape meets the conditions.
    """
    from scipy.optimize import minimize

    if objective not in OBJECTIVES:
        raise SpecError("objective", objective, " or ".join(repr(o) for o in OBJECTIVES))
    family = TwoStepFamily() if family is None else family
    if not isinstance(family, TwoStepFamily):
        raise SpecError("family", family, "a TwoStepFamily")
    ratio_bounds = bounds_within("t2_per_t1_bounds", t2_per_t1_bounds, 0.01, 100.0, "(t2/t1)")
    fraction_bounds = bounds_within("switch_fraction_bounds", switch_fraction_bounds, 0.01, 0.99, "(of tu)")
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, int) or not 1 <= max_evaluations <= 1000:
        raise SpecError("max_evaluations", max_evaluations, "an integer in [1, 1000]")
    options = options if options is not None else SimulationOptions()
    exact = options.shaft_model is ShaftModel.EXACT
    modal_options = dataclasses.replace(options, shaft_model=ShaftModel.STIFFENED) if exact else options
    TwoStepShape(family)   # the ramp fixed, or SpecError
    try:
        trapezoid = plan(club, head_speed_mps, robot, "exact", te_s=te_s, bounds=bounds, release=release,
                         options=modal_options)
    except PlanningError as exc:
        raise PlanningError(f"the two-step plan starts from the trapezoid plan, which failed: {exc}") from None
    speed = trapezoid.commanded_speed_mps
    sense = -1.0 if objective == "efficiency" else 1.0   # minimise sense * value
    evaluations: dict[tuple[float, float], tuple[float, SwingPlan | None]] = {}
    swings = [trapezoid.simulations]
    best: list = []   # [(score, plan, shape)] of the best inner plan so far

    def inner(log_ratio: float, fraction: float) -> float:
        key = (round(float(log_ratio), 12), round(float(fraction), 12))
        if key in evaluations:
            return evaluations[key][0]
        if len(evaluations) >= max_evaluations:
            return math.inf
        try:
            shape = TwoStepShape(family, 2.0 ** key[0], key[1])
            if best:   # from the best plan so far, with its impulse and its tu
                _, b_plan, b_shape = best[0]
                t1_b, tu_b = b_shape.values_of(b_plan.torque)
                start = (t1_b * _impulse_per_t1_tu(b_shape) / _impulse_per_t1_tu(shape), tu_b)
            else:
                start = trapezoid_start(trapezoid.torque, shape)
            lo, hi = (np.array(b) for b in zip(*((p.low, p.high) for p in shape.parameters)))
            result = plan(club, speed, robot, "exact", release=release, options=modal_options, family=shape,
                          start=tuple(np.clip(start, lo, hi)))
        except (PlanningError, SpecError):
            evaluations[key] = (math.inf, None)
            return math.inf
        swings.append(result.simulations + 1)   # its Newton swings and its planned swing
        value = objective_value(objective, result)
        score = sense * value if math.isfinite(value) else math.inf
        evaluations[key] = (score, result)
        if math.isfinite(score) and (not best or score < best[0][0]):
            best[:] = [(score, result, shape)]
        return score

    z0 = np.array([0.0, 0.5 * sum(fraction_bounds)])
    z0[0] = min(max(z0[0], math.log2(ratio_bounds[0])), math.log2(ratio_bounds[1]))
    lows = np.array([math.log2(ratio_bounds[0]), fraction_bounds[0]])
    highs = np.array([math.log2(ratio_bounds[1]), fraction_bounds[1]])
    free = lows < highs
    first = inner(*z0)
    if not math.isfinite(first):
        raise PlanningError(f"the two-step plan's first shape (t2/t1 {2.0 ** z0[0]:g}, switch at {z0[1]:g} tu) meets "
                            f"no plan for {speed:g} m/s from the trapezoid's (Tmax {trapezoid.tmax_nm:.2f} N m, "
                            f"Tu {trapezoid.tu_s * 1e3:.2f} ms)")
    start_plan = evaluations[(round(float(z0[0]), 12), round(float(z0[1]), 12))][1]
    if free.any() and max_evaluations > 1:
        def score(y):
            z = z0.copy()
            z[free] = y
            return inner(*z)

        y0 = z0[free]
        simplex = [y0]
        for k in range(int(free.sum())):
            vertex = y0.copy()
            step = np.array(SEARCH_STEPS)[free][k]
            vertex[k] = vertex[k] + step if vertex[k] + step <= highs[free][k] else vertex[k] - step
            simplex.append(np.clip(vertex, lows[free], highs[free]))
        search = minimize(score, y0, method="Nelder-Mead", bounds=list(zip(lows[free], highs[free])),
                 options={"initial_simplex": np.array(simplex), "xatol": SEARCH_TOLERANCES[0],
                          "fatol": SEARCH_TOLERANCES[1], "maxfev": max_evaluations})
        converged = bool(search.success) and len(evaluations) < max_evaluations
    else:
        converged = True
    _, chosen, shape = best[0]
    if exact:
        chosen = correct_on_exact_engine(chosen, options=options)
        swings.append(chosen.simulations - chosen.start_plan.simulations)
        chosen = dataclasses.replace(   # the corrections and the stiffened plan by the two-step's parameters
            chosen, start_plan=dataclasses.replace(chosen.start_plan, family=family),
            corrections=tuple((*family.values_of(shape.build(*c[:-2])), *c[-2:]) for c in chosen.corrections))
    value = objective_value(objective, chosen)
    trials = [e for e in evaluations.values() if e[1] is not None]
    words = {"efficiency": f"efficiency {value:.4f}", "min-peak-torque": f"peak torque {value:.2f} N m"}[objective]
    message = (f"{chosen.message}; {objective} over the shape: {words} at t2/t1 {shape.t2_per_t1:.3f}, switch at "
               f"{shape.switch_fraction:.3f} tu ({len(trials)} of {len(evaluations)} shapes planned"
               f"{'' if converged else ', the search stopped at its limit'})")
    start_value = objective_value(objective, start_plan)
    optimisation = {
        "objective": objective, "value": value,
        "method": "bounded Nelder-Mead (scipy) over log2(t2/t1) and switch/tu; each shape's (t1, tu) by the "
                  "exact method's Newton iteration",
        "t2_per_t1": shape.t2_per_t1, "switch_fraction": shape.switch_fraction,
        "bounds": {"t2_per_t1": list(ratio_bounds), "switch_fraction": list(fraction_bounds)},
        "evaluations": len(evaluations), "planned_shapes": len(trials), "converged": converged,
        "at_bounds": [name for name, v, (lo, hi) in (("t2_per_t1", shape.t2_per_t1, ratio_bounds),
                                                     ("switch_fraction", shape.switch_fraction, fraction_bounds))
                      if lo < hi and min(v - lo, hi - v) <= 0.01 * (hi - lo)],
        "start": {"t2_per_t1": float(2.0 ** z0[0]), "switch_fraction": float(z0[1]), "value": start_value,
                  "efficiency": start_plan.swing.efficiency, **family.named(family.values_of(start_plan.torque))},
        "trapezoid": {"tmax_nm": trapezoid.tmax_nm, "tu_s": trapezoid.tu_s, "te_s": trapezoid.te_s,
                      "efficiency": trapezoid.swing.efficiency, "peak_torque_nm": trapezoid.tmax_nm,
                      "simulations": trapezoid.simulations},
    }
    return dataclasses.replace(chosen, message=message, simulations=int(sum(swings)),
                               calibration_simulations=trapezoid.calibration_simulations, family=family,
                               optimisation=optimisation)


__all__ = ["plan_optimised", "OBJECTIVES", "objective_value", "peak_torque_nm", "trapezoid_start",
           "trapezoid_as_two_step", "T2_PER_T1_BOUNDS", "SWITCH_FRACTION_BOUNDS", "MAX_EVALUATIONS"]
