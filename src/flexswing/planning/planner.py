"""Plan the shoulder torque for a club and a commanded head speed.

Two methods, both returning a :class:`SwingPlan`:

``"paper"``  Suzuki & Inooka, section 4.2.3: from the club's calibration (swings that meet
             the posture condition theta_im = 3 pi / 2), fitted lines Tmax(Hv) and Tu(Hv)
             give Tmax and a provisional Tu; five swings at 1 ms steps of Tu around it;
             the Tu whose theta_im error is within 0.04 rad is taken.
``"exact"``  solves Hv = commanded and theta_im = 3 pi / 2 together for (Tmax, Tu) by a
             damped Newton iteration from the calibration curve, to |e_hv| <= 0.05 % and
             |theta_im - 3 pi / 2| <= 1e-4 rad.

With ``options.shaft_model = "exact"`` either method plans on the stiffened model first;
the plan is then corrected with a few swings of the geometrically exact engine
(``simulate(shaft_model="exact")``, Exudyn, imported only then) by quasi-Newton steps whose Jacobian is the
stiffened model's (finite differences, updated by Broyden from the exact swings), until
|e_hv| <= 0.1 % and |theta_im - 3 pi / 2| <= 1e-3 rad on the exact engine.

The calibration of a club (its *posture curve*: for each Tmax on a grid, the Tu that meets
the posture condition and the Hv it gives) is cached per club, robot and settings.

The torque is a family's (:class:`~flexswing.torque.TorqueFamily`): by default the
trapezoids of plateau ``te_s`` within the bounds (:meth:`PlanBounds.family`), which both
methods calibrate. ``plan(..., family=, start=)`` plans any family with two free
parameters (the others fixed by equal bounds) by the exact method's iteration from a start
torque instead (no calibration: only the trapezoid has a posture curve). A plan names its
family and its torque's parameters (``SwingPlan.torque_family``, ``.parameters``, and
``family`` in its summary).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import Iterable, Iterator

import numpy as np

from flexswing.common.numerics import (FittedLine, broyden_update, finite_float, first_rising_stretch,
                                       forward_jacobian, scan_roots)
from flexswing.simulator.result import SwingResult
from flexswing.common.errors import check_instance, check_number as _check, is_sequence
from flexswing.common.progress import report
from flexswing.core.impact import DEFAULT_COR, ball_speed_mps
from flexswing.core.specs import DEFAULT_RELEASE, Club, ReleaseRule, Robot, ShaftModel, SimulationOptions, SpecError
from flexswing.core.torque import (DEFAULT_TE_S, MAX_TORQUE_NM, PLAN_TMAX_BOUNDS_NM, PLAN_TU_BOUNDS_S,
                                   TrapezoidTorque)
from flexswing.simulator.swing import PreparedSwing, simulate_exact_result, stable_options
from flexswing.core.torque import TorqueFamily, TrapezoidFamily

POSTURE_ANGLE_RAD = 1.5 * math.pi
PAPER_THETA_TOLERANCE_RAD = 0.04
PAPER_TU_STEP_S = 1.0e-3
PAPER_TRIALS = 5
EXACT_SPEED_TOLERANCE = 5.0e-4      # |e_hv| <= 0.05 %
EXACT_THETA_TOLERANCE_RAD = 1.0e-4
EXACT_MAX_SIMULATIONS = 40
# Planning on the geometrically exact engine (shaft_model "exact"): the stiffened plan,
# corrected by exact swings to these tolerances, with at most this many exact swings.
ENGINE_SPEED_TOLERANCE = 1.0e-3     # |e_hv| <= 0.1 %
ENGINE_THETA_TOLERANCE_RAD = 1.0e-3
ENGINE_MAX_SWINGS = 8
METHODS = ("paper", "exact")


class PlanningError(ValueError):
    """A plan cannot be made: the speed is out of reach, or the posture cannot be met."""


@dataclass(frozen=True)
class PlanBounds:
    """Search limits for the torque: Tmax in [tmax_min_nm, tmax_max_nm], Tu in [tu_min_s, tu_max_s]."""

    tmax_max_nm: float = PLAN_TMAX_BOUNDS_NM[1]
    tu_min_s: float = PLAN_TU_BOUNDS_S[0]
    tu_max_s: float = PLAN_TU_BOUNDS_S[1]
    tmax_min_nm: float = PLAN_TMAX_BOUNDS_NM[0]
    tmax_step_nm: float = 10.0   # calibration grid spacing
    tu_scan_points: int = 28     # Tu samples per Tmax when looking for every posture root

    def __post_init__(self):
        object.__setattr__(self, "tmax_min_nm", _check("PlanBounds.tmax_min_nm", self.tmax_min_nm, 0.0, MAX_TORQUE_NM,
                                                       low_open=True, unit="N m"))
        # Checked against the smallest Tmax searched, so that the error names the bound a user sets.
        object.__setattr__(self, "tmax_max_nm", _check("PlanBounds.tmax_max_nm", self.tmax_max_nm, self.tmax_min_nm,
                                                       MAX_TORQUE_NM,
                                                       unit=f"N m (at least the smallest Tmax searched, "
                                                            f"{self.tmax_min_nm:g} N m)"))
        object.__setattr__(self, "tu_max_s", _check("PlanBounds.tu_max_s", self.tu_max_s, 0.0, 5.0, low_open=True, unit="s"))
        object.__setattr__(self, "tu_min_s", _check("PlanBounds.tu_min_s", self.tu_min_s, 0.0, self.tu_max_s,
                                                    high_open=True, unit="s (below tu_max_s)"))
        object.__setattr__(self, "tmax_step_nm", _check("PlanBounds.tmax_step_nm", self.tmax_step_nm, 0.1, 500.0, unit="N m"))
        if isinstance(self.tu_scan_points, bool) or not isinstance(self.tu_scan_points, int) or not 4 <= self.tu_scan_points <= 1000:
            raise SpecError("PlanBounds.tu_scan_points", self.tu_scan_points, "an integer in [4, 1000]")

    def family(self, te_s: float) -> TrapezoidFamily:
        """The torque family searched: trapezoids with plateau ``te_s``, Tmax and Tu within these bounds."""
        return TrapezoidFamily(te_s, (self.tmax_min_nm, self.tmax_max_nm), (self.tu_min_s, self.tu_max_s))

    @classmethod
    def up_to(cls, peak_nm: float, **changes) -> "PlanBounds":
        """The bounds of a driver whose torque tops out at ``peak_nm`` (a swinger's peak torque): Tmax up to it.

        Where the default grid (from 20 N m in 10 N m steps) would leave fewer than five Tmax values
        up to the peak, the grid starts at half the peak at the lowest (below 40 N m) and steps a
        quarter of the span (at least 0.1 N m), so that the calibration keeps a curve to plan on.
        ``changes``: the other bounds (tu_min_s, tu_max_s, ...).
        """
        peak = _check("PlanBounds.tmax_max_nm", peak_nm, 0.0, MAX_TORQUE_NM, low_open=True, unit="N m")
        default = cls()
        low = min(default.tmax_min_nm, 0.5 * peak)
        step = max(0.1, min(default.tmax_step_nm, (peak - low) / 4.0))
        return cls(**{"tmax_min_nm": low, "tmax_step_nm": step, **changes, "tmax_max_nm": peak})

    def tmax_grid(self) -> np.ndarray:
        """The calibration's Tmax values: from tmax_min_nm in steps of tmax_step_nm, and tmax_max_nm last.

        The bound itself ends the grid where it is not on the step (a swinger's peak torque, 112 N m
        on the 10 N m grid from 20), so that the reachable range is the bounds' own; on the default
        bounds (500 N m is on the grid) the grid is the plain range.
        """
        grid = np.arange(self.tmax_min_nm, self.tmax_max_nm + 1e-9, self.tmax_step_nm)
        if self.tmax_max_nm - grid[-1] > 1e-6 * self.tmax_step_nm:
            grid = np.append(grid, self.tmax_max_nm)
        return grid


@dataclass(frozen=True)
class PosturePoint:
    """A swing that meets the posture condition: (Tmax, Tu) and the Hv it gives."""

    tmax_nm: float
    tu_s: float
    head_speed_mps: float
    theta_im_rad: float
    rising: bool  # theta_im increases with Tu through the root (the regular branch of Fig. 9)


@dataclass(frozen=True)
class Calibration:
    """A club's posture curve and the paper's two fitted lines over ``fit_speed_range_mps``.

    ``curve`` holds, for each Tmax on the grid, the posture solution the planner uses (the
    smallest Tu on the rising branch); ``all_roots`` every posture root that was found.
    ``tmax_line`` is Tmax [N m] against Hv [m/s]; ``tu_line`` is Tu [s] against Hv [m/s].
    """

    club: Club
    robot: Robot
    te_s: float
    bounds: PlanBounds
    fit_speed_range_mps: tuple[float, float]
    curve: tuple[PosturePoint, ...]
    all_roots: tuple[PosturePoint, ...]
    tmax_line: FittedLine | None
    tu_line: FittedLine | None
    fit_points: tuple[PosturePoint, ...]
    simulations: int

    @property
    def reachable_speed_mps(self) -> tuple[float, float]:
        """Lowest and highest Hv met with the posture condition on the calibration grid."""
        speeds = [p.head_speed_mps for p in self.curve]
        return (min(speeds), max(speeds))

    def summary(self) -> dict:
        """The fitted lines with their quality, the reachable speeds and the cost, JSON-ready."""
        def line(fit: FittedLine | None, unit: str) -> dict | None:
            if fit is None:
                return None
            return {"slope": fit.slope, "intercept": fit.intercept, "r_squared": fit.r_squared,
                    "residuals": list(fit.residuals), "n_points": fit.n_points, "unit": unit}
        return {
            "tmax_line": line(self.tmax_line, "Tmax [N m] = slope * Hv [m/s] + intercept"),
            "tu_line": line(self.tu_line, "Tu [s] = slope * Hv [m/s] + intercept"),
            "fit_speed_range_mps": list(self.fit_speed_range_mps),
            "reachable_speed_mps": list(self.reachable_speed_mps) if self.curve else None,
            "posture_points": len(self.curve),
            "simulations": self.simulations,
        }


@dataclass(frozen=True)
class SwingPlan:
    """A planned torque for a commanded head speed, with what the model predicts for it."""

    method: str
    status: str                 # "ok", or "posture_not_met" (paper's method, no trial within 0.04 rad)
    message: str
    commanded_speed_mps: float
    torque: TrapezoidTorque
    head_speed_mps: float
    theta_im_rad: float
    simulations: int            # swings simulated for this plan (calibration not included)
    calibration_simulations: int
    swing: SwingResult = field(repr=False)
    calibration: Calibration | None = field(repr=False)   # None: a family planned from a start torque
    trials: tuple[tuple[float, float, float], ...] = ()  # paper's method: (Tu, Hv, theta_im) per trial
    # Planned on the exact engine only (shaft_model "exact"): the modal (stiffened) plan it
    # started from (its torque is ``start_torque``) and the exact swings it took, each as
    # (Tmax, Tu, Hv, theta_im). ``swing`` is then the final exact swing (a SwingResult of
    # the exact engine), whose figures Hv and theta_im are.
    exact_swings: int = 0
    start_torque: TrapezoidTorque | None = None
    start_plan: "SwingPlan | None" = field(default=None, repr=False)
    corrections: tuple[tuple[float, ...], ...] = ()   # each (*the family's values, Hv, theta_im)
    family: TorqueFamily | None = None   # the torque's family; None: the calibration's trapezoids
    # A plan whose family has more parameters than the conditions fix (flexswing.planning.optimise):
    # its objective, the objective's value, the shape chosen, the start and the trapezoid plan.
    optimisation: dict | None = field(default=None, compare=False)

    @property
    def torque_family(self) -> TorqueFamily:
        """The family the torque was planned in (the calibration's trapezoids unless given)."""
        return self.family if self.family is not None else self.calibration.bounds.family(self.calibration.te_s)

    @property
    def parameters(self) -> dict[str, float]:
        """The torque's parameter values by name (``tmax_nm``, ``tu_s`` for a trapezoid)."""
        fam = self.torque_family
        return fam.named(fam.values_of(self.torque))

    @property
    def shaft_model(self) -> str:
        """The shaft model of the plan's swing: 'linear', 'stiffened' or 'exact'."""
        return self.swing.shaft_model

    @property
    def tmax_nm(self) -> float:
        return self.torque.tmax_nm

    @property
    def tu_s(self) -> float:
        return self.torque.tu_s

    @property
    def te_s(self) -> float:
        return self.torque.te_s

    @property
    def e_hv_percent(self) -> float:
        """e_hv = 100 (Hv - Hvs) / Hvs, the paper's eq. (8) (the second one)."""
        return 100.0 * (self.head_speed_mps - self.commanded_speed_mps) / self.commanded_speed_mps

    @property
    def theta_im_error_rad(self) -> float:
        return self.theta_im_rad - POSTURE_ANGLE_RAD

    @property
    def ball_speed_mps(self) -> float:
        """The ball's speed [m/s] from a collinear impact at the plan's Hv: the club's head mass, e the
        swing options' ``cor`` (:func:`flexswing.core.impact.ball_speed_mps`; NaN without Hv)."""
        return ball_speed_mps(self.head_speed_mps, self.swing.club.head_mass_kg, self.swing.options.cor)

    def summary(self) -> dict:
        """JSON-ready figures of the plan.

        The swing's delivery at impact (``lead_deflection_mm`` ... ``release_to_impact_s``) is
        its :attr:`~flexswing.simulator.result.SwingResult.delivery`. On the exact engine the
        swing's figures (release, impact, deflection, delivery, warnings) are the final exact
        swing's, and ``exact`` holds the number of exact swings, the stiffened plan it started
        from and each correction. ``family`` names the torque's family, its settings and
        bounds, and the torque's ``parameters`` by name.
        """
        num = finite_float
        out = {
            "status": self.status, "message": self.message, "method": self.method,
            "commanded_speed_mps": self.commanded_speed_mps,
            "tmax_nm": getattr(self.torque, "tmax_nm", None), "tu_s": getattr(self.torque, "tu_s", None),
            "te_s": getattr(self.torque, "te_s", None),
            **({} if isinstance(self.torque, TrapezoidTorque) else self.parameters),
            "head_speed_mps": num(self.head_speed_mps), "ball_speed_mps": num(self.ball_speed_mps),
            "efficiency": num(self.swing.efficiency),
            "theta_im_rad": num(self.theta_im_rad),
            "theta_im_error_rad": num(self.theta_im_error_rad), "e_hv_percent": num(self.e_hv_percent),
            "simulations": self.simulations, "calibration_simulations": self.calibration_simulations,
            "release_time_s": num(self.swing.release_time_s), "impact_time_s": num(self.swing.impact_time_s),
            "club_moment_of_inertia_kgm2": self.swing.club.moment_of_inertia_kgm2,
            "shaft_model": self.swing.shaft_model, "dt_s": self.swing.options.dt_s,
            "max_tip_deflection_m": num(self.swing.max_tip_deflection_m),
            "max_tip_slope_rad": num(self.swing.max_tip_slope_rad),
            **self.swing.delivery.summary(),
            "warnings": list(self.swing.warnings),
            "calibration": self.calibration.summary() if self.calibration is not None else None,
            "family": {**self.torque_family.to_dict(), "parameters": self.parameters},
        }
        if self.optimisation is not None:
            out["objective"] = self.optimisation["objective"]
            out["objective_value"] = num(self.optimisation["value"])
            out["optimisation"] = self.optimisation
        if self.start_plan is not None:
            start = self.start_plan
            out["exact"] = {
                "exact_swings": self.exact_swings,
                "start_plan": {"shaft_model": start.shaft_model, "status": start.status,
                               "tmax_nm": getattr(start.torque, "tmax_nm", None),
                               "tu_s": getattr(start.torque, "tu_s", None), "parameters": start.parameters,
                               "head_speed_mps": num(start.head_speed_mps), "theta_im_rad": num(start.theta_im_rad)},
                "corrections": [{**self.torque_family.named(c[:-2]), "head_speed_mps": num(c[-2]),
                                 "theta_im_rad": num(c[-1])} for c in self.corrections],
            }
        return out


class CountingSwing:
    """Hv and theta_im of swings of one club with torques of one family, counting the simulations.

    ``swing(*values)`` builds the family's torque from its parameter values (in the order
    of ``family.parameters``) and swings it on the prepared club; ``count`` is the number
    of swings so far (the planners' and the corrections' cost).
    """

    def __init__(self, prepared: PreparedSwing, family: TorqueFamily):
        self.prepared = prepared
        self.family = family
        self.count = 0

    @property
    def te_s(self) -> float:
        """The plateau of the trapezoid family (the calibration's scan)."""
        return self.family.te_s

    def __call__(self, *values: float) -> tuple[float, float]:
        self.count += 1
        return self.prepared.head_speed_and_theta_im(self.family.build(*values))

    def theta_error(self, *values: float) -> float:
        return self(*values)[1] - POSTURE_ANGLE_RAD


_CountingSwing = CountingSwing   # the old, private name (tests and older callers); use CountingSwing


def posture_roots(swing: CountingSwing, tmax_nm: float, bounds: PlanBounds,
                  scan_errors: np.ndarray | None = None) -> list[PosturePoint]:
    """Every Tu in the bounds where theta_im = 3 pi / 2 for this Tmax.

    theta_im is not monotonic in Tu and jumps where the release or the catch-up event
    appears or vanishes: the Tu range is scanned, each sign change refined by Brent's
    method, and a sign change that does not converge to a zero (a jump) is dropped.
    ``scan_errors``: theta_im - 3 pi / 2 on the scan (:func:`scan_tu`), computed beforehand.
    """
    return list(roots_in_tu(swing, lambda tu: (tmax_nm, tu), scan_tu(swing, bounds), tmax_nm, scan_errors))


def roots_in_tu(swing: CountingSwing, values, tus, tmax_nm: float,
                scan_errors: np.ndarray | None = None, rising_first: bool = False) -> Iterator[PosturePoint]:
    """The posture roots along a scan ``tus`` of a torque's duration, in scan order, each refined as
    it is taken: ``values(tu)`` gives the family's parameter values at a duration (``(tmax, tu)`` for a
    trapezoid of one Tmax, ``(tu,)`` for a swinger at capacity), ``tmax_nm`` the points' peak torque.
    A sign change that does not converge to a zero (a jump in theta_im) is dropped. ``rising_first``: the
    rising branch's roots first (then the others), so that :func:`choose_root` refines no falling root
    before the rising one it takes (the same root, fewer swings)."""
    for r in scan_roots(lambda tu: swing.theta_error(*values(tu)), tus, xtol=1e-10, rtol=1e-12, hold_nonfinite=True,
                        values=scan_errors, rising_first=rising_first):
        hv, theta = swing(*values(r.x))
        if math.isfinite(theta) and abs(theta - POSTURE_ANGLE_RAD) < 1e-6 and math.isfinite(hv):
            yield PosturePoint(tmax_nm, float(r.x), hv, theta, rising=r.rising)


def scan_tu(swing: CountingSwing, bounds: PlanBounds) -> np.ndarray:
    """The Tu values at which the posture condition is scanned for every Tmax."""
    return np.linspace(max(bounds.tu_min_s, swing.te_s), bounds.tu_max_s, bounds.tu_scan_points)


def scan_errors_batched(swing: CountingSwing, grid_nm: np.ndarray, bounds: PlanBounds) -> np.ndarray | None:
    """theta_im - 3 pi / 2 on the whole (Tmax, Tu) scan in one batched run (None: the club's
    swings are not batchable). The same values as one swing at a time (tests/test_batch.py);
    the roots are then refined one swing at a time, as before."""
    from flexswing.simulator.batch import batchable, run_batch

    if not batchable(swing.prepared):
        return None
    tus = scan_tu(swing, bounds)
    tmax, tu = np.meshgrid(grid_nm, tus, indexing="ij")
    out = run_batch(swing.prepared, tmax.ravel(), tu.ravel(), swing.te_s, engine="batched")
    swing.count += tmax.size
    return posture_errors(out).reshape(tmax.shape)


def posture_errors(columns: dict) -> np.ndarray:
    """theta_im - 3 pi / 2 of batched swings' columns, NaN where a swing diverged (as
    :meth:`~flexswing.simulator.swing.PreparedSwing.head_speed_and_theta_im` gives it)."""
    return np.where(columns["diverged"], np.nan, columns["theta_im_rad"]) - POSTURE_ANGLE_RAD


def choose_root(roots: Iterable[PosturePoint]) -> PosturePoint | None:
    """The posture solution the planner uses: the smallest Tu on the rising branch.

    On the rising branch theta_im grows with Tu, as in the paper's Fig. 9; the smallest
    such Tu is the shortest acceleration, so the least work for the shoulder. A falling
    root is used only when no rising one exists. ``roots`` in ascending Tu, a list or an
    iterator (:func:`roots_in_tu`: taken only as far as the first rising root); with its rising roots first
    (``rising_first``), the same choice.
    """
    first = None
    for r in roots:   # in ascending Tu (a scan's order): the first rising one, else the first
        if r.rising:
            return r
        first = r if first is None else first
    return first


def _monotone_fit_points(curve: tuple[PosturePoint, ...], lo: float, hi: float) -> list[PosturePoint]:
    """Curve points with Hv in [lo, hi] on the first stretch where Hv grows with Tmax.

    The paper's lines assume Hv rises with Tmax; where the curve turns over, a second
    stretch would give a second Tmax for the same speed, so only one stretch is fitted.
    """
    hv = [p.head_speed_mps for p in curve]
    return [curve[i] for i in first_rising_stretch(hv, keep=[lo <= v <= hi for v in hv])]


def _calibration_arguments(te_s, bounds: PlanBounds, fit_speed_range_mps) -> tuple[float, tuple[float, float]]:
    """(te_s, (low, high)) checked: the plateau below the largest Tu, and 0 < low < high m/s."""
    te = _check("te_s", te_s, 0.0, bounds.tu_max_s, high_open=True, unit="s (below the largest Tu)")
    allowed = "(low, high) with 0 < low < high m/s"
    if not is_sequence(fit_speed_range_mps) or len(pair := tuple(fit_speed_range_mps)) != 2:
        raise SpecError("fit_speed_range_mps", fit_speed_range_mps, allowed)
    lo, hi = (_check("fit_speed_range_mps", v, 0.0, low_open=True, unit="m/s") for v in pair)
    if not lo < hi:
        raise SpecError("fit_speed_range_mps", fit_speed_range_mps, allowed)
    return te, (lo, hi)


# The stage :func:`calibrate` reports (flexswing.common.progress.report): one step per Tmax of its grid.
CALIBRATION_STAGE = "calibration"


@functools.lru_cache(maxsize=64)
def calibrate(club: Club | None = None, robot: Robot | None = None, *, te_s: float = DEFAULT_TE_S,
              bounds: PlanBounds | None = None, fit_speed_range_mps: tuple[float, float] = (32.0, 43.0),
              release: ReleaseRule | None = None, options: SimulationOptions | None = None) -> Calibration:
    """The club's posture curve on a Tmax grid and the paper's fitted lines (cached).

    For each Tmax from ``bounds.tmax_min_nm`` to ``bounds.tmax_max_nm`` (:meth:`PlanBounds.tmax_grid`)
    every posture root in Tu is found; :func:`choose_root` picks one. The lines Tmax(Hv) and Tu(Hv) are fitted to
    the curve's points with Hv in ``fit_speed_range_mps`` on its first rising stretch.
    """
    club = club or Club()
    robot = robot or Robot()
    bounds = bounds or PlanBounds()
    te, (lo, hi) = _calibration_arguments(te_s, bounds, fit_speed_range_mps)
    swing = CountingSwing(PreparedSwing(club, robot, release or DEFAULT_RELEASE,
                                         options or SimulationOptions()), bounds.family(te))
    grid = bounds.tmax_grid()
    curve, every = [], []
    report(CALIBRATION_STAGE, 0, len(grid))   # the total known before the first swing (a bar's total)
    scan = scan_errors_batched(swing, grid, bounds)
    for k, tmax in enumerate(grid):
        roots = posture_roots(swing, float(tmax), bounds, None if scan is None else scan[k])
        report(CALIBRATION_STAGE, k + 1, len(grid))
        every.extend(roots)
        chosen = choose_root(roots)
        if chosen is not None:
            curve.append(chosen)
    fit = _monotone_fit_points(tuple(curve), lo, hi)
    tmax_line = tu_line = None
    if len(fit) >= 3:
        hv = np.array([p.head_speed_mps for p in fit])
        tmax_line = FittedLine.fit(hv, np.array([p.tmax_nm for p in fit]))
        tu_line = FittedLine.fit(hv, np.array([p.tu_s for p in fit]))
    return Calibration(club, robot, te, bounds, (lo, hi), tuple(curve), tuple(every), tmax_line, tu_line,
                       tuple(fit), swing.count)


def _initial_guess(cal: Calibration, speed: float) -> tuple[float, float]:
    """(Tmax, Tu) interpolated on the posture curve where it first reaches the speed."""
    curve = cal.curve
    for a, b in zip(curve[:-1], curve[1:]):
        lo, hi = sorted((a.head_speed_mps, b.head_speed_mps))
        if lo <= speed <= hi and b.tmax_nm - a.tmax_nm <= 1.5 * cal.bounds.tmax_step_nm:
            w = 0.0 if hi == lo else (speed - a.head_speed_mps) / (b.head_speed_mps - a.head_speed_mps)
            return a.tmax_nm + w * (b.tmax_nm - a.tmax_nm), a.tu_s + w * (b.tu_s - a.tu_s)
    nearest = min(curve, key=lambda p: abs(p.head_speed_mps - speed))
    return nearest.tmax_nm, nearest.tu_s


def _tu_low(cal: Calibration) -> float:
    """The shortest Tu searched: the bound, or the plateau Te where that is longer."""
    return cal.bounds.family(cal.te_s).parameters[1].low


def _check_reachable(cal: Calibration, speed: float) -> None:
    if not cal.curve:
        raise PlanningError(
            f"the posture condition theta_im = 3 pi/2 cannot be met for this club (EI {cal.club.shaft_ei_nm2:g} N m^2, "
            f"Ic {cal.club.moment_of_inertia_kgm2:.4g} kg m^2) with Tmax {cal.bounds.tmax_min_nm:g}-"
            f"{cal.bounds.tmax_max_nm:g} N m and Tu {_tu_low(cal) * 1e3:g}-{cal.bounds.tu_max_s * 1e3:g} ms")
    lo, hi = cal.reachable_speed_mps
    if not lo <= speed <= hi:
        raise PlanningError(
            f"head speed {speed:g} m/s is out of reach for this club: with the posture condition met, "
            f"Tmax {cal.bounds.tmax_min_nm:g}-{cal.bounds.tmax_max_nm:g} N m and Tu {_tu_low(cal) * 1e3:g}-"
            f"{cal.bounds.tu_max_s * 1e3:g} ms it reaches Hv {lo:.2f}-{hi:.2f} m/s")


def _plan_paper(cal: Calibration, swing: CountingSwing, speed: float) -> tuple[TrapezoidTorque, str, str, tuple]:
    if cal.tmax_line is None or cal.tu_line is None:
        raise PlanningError(
            f"the paper's method needs at least 3 posture points with Hv in {cal.fit_speed_range_mps} m/s "
            f"to fit its lines; this club's calibration has {len(cal.fit_points)}")
    tmax = cal.tmax_line(speed)
    tu0 = cal.tu_line(speed)
    if not (cal.bounds.tmax_min_nm <= tmax <= cal.bounds.tmax_max_nm):
        raise PlanningError(f"the paper's line gives Tmax {tmax:.1f} N m for {speed:g} m/s, outside the bounds")
    half = PAPER_TRIALS // 2
    trials = []
    for k in range(-half, half + 1):
        tu = tu0 + k * PAPER_TU_STEP_S
        if tu < _tu_low(cal) or tu > cal.bounds.tu_max_s:
            continue
        hv, theta = swing(tmax, tu)
        trials.append((tu, hv, theta))
    valid = [t for t in trials if math.isfinite(t[2]) and math.isfinite(t[1])]
    if not valid:
        raise PlanningError(f"none of the paper's {len(trials)} trial swings around Tu {tu0 * 1e3:.1f} ms "
                            f"reached theta1 = theta2 with an impact")
    best = min(valid, key=lambda t: abs(t[2] - POSTURE_ANGLE_RAD))
    err = best[2] - POSTURE_ANGLE_RAD
    if abs(err) <= PAPER_THETA_TOLERANCE_RAD:
        status, msg = "ok", f"trial Tu {best[0] * 1e3:.1f} ms meets the posture condition (error {err:+.2e} rad)"
    else:
        status = "posture_not_met"
        msg = (f"no trial within +/-{PAPER_THETA_TOLERANCE_RAD} rad of 3 pi/2: the best, Tu {best[0] * 1e3:.1f} ms, "
               f"is off by {err:+.2e} rad")
    return swing.family.build(tmax, best[0]), status, msg, tuple(trials)


def _plan_exact(cal: Calibration, swing: CountingSwing, speed: float) -> tuple[TrapezoidTorque, str, str, tuple]:
    """The exact method from the calibration curve's (Tmax, Tu) for the speed (:func:`_newton`)."""
    return _newton(swing, speed, np.array(_initial_guess(cal, speed)), "the calibration's starting point")


def _newton(swing: CountingSwing, speed: float, x: np.ndarray, start_text: str) -> tuple:
    """Damped Newton on F = (Hv/Hvs - 1, theta_im - 3 pi/2) over the family's two free parameters
    x (SI, from ``x``), with Broyden updates; the steps and the Jacobian in working units (N m, ms)."""
    family = swing.family
    free = family.free
    lo_x = np.array([p.low for p in free])
    hi_x = np.array([p.high for p in free])
    scale = np.array([1.0 / p.scale for p in free])  # work in (N m, ms) so both unknowns are O(1)-O(100)
    steps = tuple(p.step / p.scale for p in free)

    def residual(x):
        hv, theta = swing(*family.with_free(x))
        return np.array([hv / speed - 1.0, theta - POSTURE_ANGLE_RAD])

    def norm(F):
        return math.hypot(F[0] / EXACT_SPEED_TOLERANCE, F[1] / EXACT_THETA_TOLERANCE_RAD)

    def converged(F):
        return abs(F[0]) <= 0.4 * EXACT_SPEED_TOLERANCE and abs(F[1]) <= 0.4 * EXACT_THETA_TOLERANCE_RAD

    def jacobian(x, F):
        Jm = forward_jacobian(residual, x, F, steps, hi_x)
        return None if Jm is None else Jm * scale

    F = residual(x)
    if not np.all(np.isfinite(F)):
        raise PlanningError(f"{start_text} for {speed:g} m/s gave no impact or no catch-up")
    Jm = jacobian(x, F)
    while not converged(F):
        if swing.count >= EXACT_MAX_SIMULATIONS or Jm is None:
            break
        step = -np.linalg.solve(Jm, F) * scale
        accepted = False
        for _ in range(5):
            x_new = np.clip(x + step, lo_x, hi_x)
            F_new = residual(x_new)
            if np.all(np.isfinite(F_new)) and norm(F_new) < norm(F):
                accepted = True
                break
            step *= 0.5
            if swing.count >= EXACT_MAX_SIMULATIONS:
                break
        if not accepted:
            Jm = jacobian(x, F)  # the model went stale: refresh it by finite differences
            continue
        Jm = broyden_update(Jm, (x_new - x) / scale, F_new - F)
        x, F = x_new, F_new
    if not converged(F):
        raise PlanningError(f"the exact planner did not converge for {speed:g} m/s within {swing.count} swings "
                            f"(e_hv {100 * F[0]:+.3f} %, theta_im error {F[1]:+.2e} rad)")
    msg = (f"Hv within {100 * abs(F[0]):.4f} % of the command and theta_im within {abs(F[1]):.1e} rad of 3 pi/2")
    return family.build(*family.with_free(x)), "ok", msg, ()


MAX_HEAD_SPEED_MPS = 150.0   # the largest commanded head speed a plan takes [m/s]


def check_head_speed(head_speed_mps) -> float:
    """A commanded head speed in (0, 150] m/s as a float, else SpecError on ``head_speed_mps``: the
    planner's own check, for a caller that checks before it starts (compare, animate, view)."""
    return _check("head_speed_mps", head_speed_mps, 0.0, MAX_HEAD_SPEED_MPS, low_open=True, unit="m/s")


def plan(club: Club | None = None, head_speed_mps: float = 35.0, robot: Robot | None = None,
         method: str = "exact", *, te_s: float = DEFAULT_TE_S, bounds: PlanBounds | None = None,
         fit_speed_range_mps: tuple[float, float] = (32.0, 43.0), release: ReleaseRule | None = None,
         options: SimulationOptions | None = None, family: TorqueFamily | None = None, start=None) -> SwingPlan:
    """Plan the trapezoid torque that swings ``club`` at ``head_speed_mps`` with theta_im = 3 pi / 2.

    Raises :class:`PlanningError` when the speed is out of reach (the message names the
    reachable range) or the posture condition cannot be met, and ``SpecError`` for a bad value.

    With a ``family`` (a :class:`~flexswing.torque.TorqueFamily` with two free parameters,
    the others fixed by equal bounds) the torque is the family's: the exact method's
    Newton iteration runs from ``start`` (a torque of the family, or its parameter values)
    instead of a calibration curve, which only the trapezoid has (the plan's
    ``calibration`` is then None, and ``te_s``, ``bounds`` and ``fit_speed_range_mps`` do
    not apply).

    Examples
    --------
    >>> import flexswing
    >>> p = flexswing.plan(flexswing.Club(shaft_ei_nm2=100.0), 38.0)
    >>> abs(p.e_hv_percent) <= 0.05
    True
    """
    if method not in METHODS:
        raise SpecError("method", method, "'paper' or 'exact'")
    speed = check_head_speed(head_speed_mps)
    club = check_instance("club", Club() if club is None else club, Club)
    robot = check_instance("robot", Robot() if robot is None else robot, Robot)
    bounds = check_instance("bounds", PlanBounds() if bounds is None else bounds, PlanBounds)
    release = check_instance("release", DEFAULT_RELEASE if release is None else release, ReleaseRule)
    options = check_instance("options", SimulationOptions() if options is None else options, SimulationOptions)
    if family is not None:
        family, start = _family_start(family, start, method)
    elif start is not None:
        raise SpecError("start", start, "None without a family (the trapezoid starts from its calibration)")
    if options.shaft_model is ShaftModel.EXACT:
        modal = plan(club, speed, robot, method, te_s=te_s, bounds=bounds, fit_speed_range_mps=fit_speed_range_mps,
                     release=release, options=dataclasses.replace(options, shaft_model=ShaftModel.STIFFENED),
                     family=family, start=start)
        return correct_on_exact_engine(modal, options=options)
    options, step_note = stable_options(robot, club, options)
    if family is not None:
        return _plan_family(club, speed, robot, release, options, step_note, family, start)
    te_s, fit_speed_range_mps = _calibration_arguments(te_s, bounds, fit_speed_range_mps)   # hashable for the cache
    cal = calibrate(club, robot, te_s=te_s, bounds=bounds, fit_speed_range_mps=fit_speed_range_mps,
                    release=release, options=dataclasses.replace(options, cor=DEFAULT_COR))   # cor moves no swing:
    _check_reachable(cal, speed)                                                          # one calibration for all
    prepared = PreparedSwing(club, robot, release, options)
    swing = CountingSwing(prepared, cal.bounds.family(cal.te_s))
    if method == "paper":
        torque, status, msg, trials = _plan_paper(cal, swing, speed)
    else:
        torque, status, msg, trials = _plan_exact(cal, swing, speed)
    result = prepared.simulate(torque)
    msg = f"{msg}; {step_note}" if step_note else msg
    return SwingPlan(method=method, status=status, message=msg, commanded_speed_mps=speed, torque=torque,
                     head_speed_mps=result.head_speed_mps, theta_im_rad=result.theta_im_rad,
                     simulations=swing.count, calibration_simulations=cal.simulations, swing=result,
                     calibration=cal, trials=trials)


def _family_start(family, start, method: str):
    """The family and its start torque, checked: two free parameters, a torque of the family."""
    if not isinstance(family, TorqueFamily):
        raise SpecError("family", family, "a TorqueFamily")
    if method != "exact":
        raise SpecError("method", method, "'exact' for a torque family (the paper's method needs a trapezoid "
                                          "calibration)")
    if len(family.free) != 2:
        raise SpecError("family", family, "a torque family with two free parameters (fix the others with equal "
                                          "bounds): the planner solves for Hv and theta_im")
    if start is None:
        raise SpecError("start", None, f"a torque of the {family.name} family (or its parameter values) to start from")
    start = start if hasattr(start, "profile") else family.build(*start)
    family.values_of(start)   # a torque of this family, or SpecError
    return family, start


def _plan_family(club: Club, speed: float, robot: Robot, release: ReleaseRule, options: SimulationOptions,
                 step_note: str, family: TorqueFamily, start) -> SwingPlan:
    """The exact method on any family with two free parameters, from a start torque (no calibration)."""
    prepared = PreparedSwing(club, robot, release, options)
    swing = CountingSwing(prepared, family)
    x0 = np.array([v for p, v in zip(family.parameters, family.values_of(start)) if not p.fixed])
    torque, status, msg, trials = _newton(swing, speed, x0, f"the start torque ({family.describe(family.values_of(start))})")
    result = prepared.simulate(torque)
    msg = f"{msg}; {step_note}" if step_note else msg
    return SwingPlan(method="exact", status=status, message=msg, commanded_speed_mps=speed, torque=torque,
                     head_speed_mps=result.head_speed_mps, theta_im_rad=result.theta_im_rad,
                     simulations=swing.count, calibration_simulations=0, swing=result, calibration=None,
                     trials=trials, family=family)


def correct_on_exact_engine(start: SwingPlan, *, options: SimulationOptions | None = None,
                            speed_tolerance: float = ENGINE_SPEED_TOLERANCE,
                            theta_tolerance_rad: float = ENGINE_THETA_TOLERANCE_RAD,
                            max_swings: int = ENGINE_MAX_SWINGS) -> SwingPlan:
    """Correct a modal plan with exact swings until |e_hv| <= speed_tolerance and |theta_im - 3 pi/2| <= theta_tolerance_rad.

    ``start`` is a plan made on a modal model (``plan`` with shaft_model "exact" passes the
    stiffened plan); the robot, release rule and club are its own, ``options`` the exact
    engine's (default: the start's with shaft_model "exact"). Quasi-Newton on
    F = (Hv/Hvs - 1, theta_im - 3 pi/2) over x = (Tmax [N m], Tu [ms]): the Jacobian is the
    start model's at the start (forward differences, two cheap modal swings), updated by
    Broyden's good update after every exact swing; a step that does not reduce the
    residual (or loses the impact or the catch-up) is halved. The first exact swing is the
    start torque's; at most ``max_swings`` exact swings, else PlanningError. Needs Exudyn.
    """
    if not isinstance(start, SwingPlan) or start.shaft_model == ShaftModel.EXACT.value:
        raise SpecError("start", start, "a SwingPlan made on a modal shaft model")
    speed_tolerance = _check("speed_tolerance", speed_tolerance, 0.0, 0.5, low_open=True, unit="(fraction of Hv)")
    theta_tolerance_rad = _check("theta_tolerance_rad", theta_tolerance_rad, 0.0, 1.0, low_open=True, unit="rad")
    if isinstance(max_swings, bool) or not isinstance(max_swings, int) or not 1 <= max_swings <= 100:
        raise SpecError("max_swings", max_swings, "an integer in [1, 100]")
    robot, release = start.swing.robot, start.swing.release
    options = options or dataclasses.replace(start.swing.options, shaft_model=ShaftModel.EXACT)
    cal = start.calibration
    club, speed = start.swing.club, start.commanded_speed_mps
    family = start.torque_family
    prepared = PreparedSwing(club, robot, release, start.swing.options)  # the start's modal model
    modal = CountingSwing(prepared, family)
    lo_x, hi_x = family.working_bounds()

    def torque_of(x):
        return family.build(*family.values_at(x))

    def modal_residual(x):
        hv, theta = modal(*family.values_at(x))
        return np.array([hv / speed - 1.0, theta - POSTURE_ANGLE_RAD])

    corrections: list[tuple[float, ...]] = []

    def exact_swing(x):
        r = simulate_exact_result(club, torque_of(x), robot, release, options)  # imports Exudyn (optional)
        corrections.append((*family.values_at(x), r.head_speed_mps, r.theta_im_rad))
        F = np.array([r.head_speed_mps / speed - 1.0, r.theta_im_rad - POSTURE_ANGLE_RAD])
        return r, F

    def norm(F):
        return math.hypot(F[0] / speed_tolerance, F[1] / theta_tolerance_rad)

    def converged(F):
        return abs(F[0]) <= speed_tolerance and abs(F[1]) <= theta_tolerance_rad

    x = family.working(family.values_of(start.torque))
    F0 = modal_residual(x)
    Jm = forward_jacobian(modal_residual, x, F0, family.working_steps(), hi_x)   # 0.25 N m, 0.25 ms
    if Jm is None or not np.all(np.isfinite(Jm)):
        raise PlanningError(f"the {start.shaft_model} model's Jacobian at the start plan for {speed:g} m/s is not finite")
    best, F = exact_swing(x)
    if not np.all(np.isfinite(F)):
        raise PlanningError(f"the {start.shaft_model} plan for {speed:g} m/s ({family.describe(family.values_at(x))}) gave no "
                            f"impact or no catch-up on the exact engine: {best.message}")
    step = None
    while not converged(F) and len(corrections) < max_swings:
        if step is None:
            step = -np.linalg.solve(Jm, F)
        x_new = np.clip(x + step, lo_x, hi_x)
        r, F_new = exact_swing(x_new)
        if np.all(np.isfinite(F_new)):
            Jm = broyden_update(Jm, x_new - x, F_new - F)
        if np.all(np.isfinite(F_new)) and norm(F_new) < norm(F):
            x, F, best, step = x_new, F_new, r, None
        else:
            step = 0.5 * step   # the step did not help: halve it from the same point
    if not converged(F):
        raise PlanningError(
            f"the exact-engine correction did not converge for {speed:g} m/s within {len(corrections)} exact "
            f"swing{'s' if len(corrections) != 1 else ''} "
            f"(best: {family.describe(family.values_at(x))}, e_hv {100 * F[0]:+.3f} %, theta_im error {F[1]:+.2e} rad; "
            f"tolerances {100 * speed_tolerance:g} % and {theta_tolerance_rad:g} rad; "
            f"the {start.shaft_model} plan was {family.describe(family.values_of(start.torque))})")
    torque = torque_of(x)
    msg = (f"on the exact engine after {len(corrections)} exact swing{'s' if len(corrections) != 1 else ''}: "
           f"Hv within {100 * abs(F[0]):.4f} % of the command and theta_im within {abs(F[1]):.1e} rad of 3 pi/2 "
           f"({start.shaft_model} plan: {family.describe(family.values_of(start.torque))})")
    return SwingPlan(method=start.method, status="ok", message=msg, commanded_speed_mps=speed, torque=torque,
                     head_speed_mps=best.head_speed_mps, theta_im_rad=best.theta_im_rad,
                     simulations=start.simulations + modal.count, calibration_simulations=start.calibration_simulations,
                     swing=best, calibration=cal, trials=start.trials, exact_swings=len(corrections),
                     start_torque=start.torque, start_plan=start, corrections=tuple(corrections), family=start.family)


__all__ = ["plan", "check_head_speed", "MAX_HEAD_SPEED_MPS", "calibrate", "SwingPlan", "Calibration", "PlanBounds", "PosturePoint", "FittedLine",
           "PlanningError", "CountingSwing", "posture_roots", "choose_root", "correct_on_exact_engine", "POSTURE_ANGLE_RAD", "ENGINE_SPEED_TOLERANCE",
           "ENGINE_THETA_TOLERANCE_RAD", "ENGINE_MAX_SWINGS"]
