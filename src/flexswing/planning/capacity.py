"""A club swung at a swinger's capacity: its torque at the peak, lasting what the posture condition asks.

:func:`plan_at_capacity` is the plan of the virtual performance test (``flexswing fit``): the
swinger gives its torque at the peak (:meth:`~flexswing.core.swingers.Swinger.capacity_family`,
one free parameter, the duration tu) and the planner's posture condition theta_im = 3 pi / 2
fixes tu, as the calibration fixes Tu for each Tmax (:func:`flexswing.planning.planner.roots_in_tu`
on a scan of tu, the scan's swings side by side on the batched loop; the root the planner would
take, :func:`~flexswing.planning.planner.choose_root`). The head speed it gives is the fastest the
swinger reaches with the club with the posture kept: along the posture curve the head speed rises
with the peak torque (the paper's Fig. 7; ``docs/swingers.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexswing.common.errors import SpecError, check_instance
from flexswing.common.numerics import finite_float
from flexswing.core.impact import ball_speed_mps
from flexswing.core.specs import DEFAULT_RELEASE, Club, ReleaseRule, ShaftModel, SimulationOptions
from flexswing.core.swingers import Swinger
from flexswing.planning.planner import (POSTURE_ANGLE_RAD, CountingSwing, choose_root, posture_errors,
                                        roots_in_tu)
from flexswing.simulator.result import SwingResult
from flexswing.simulator.swing import PreparedSwing, stable_options

CAPACITY_SCAN_POINTS = 28   # the tu samples scanned for posture roots (the calibration's, PlanBounds.tu_scan_points)


@dataclass(frozen=True)
class CapacityPlan:
    """A club planned at a swinger's capacity: the torque (None where no duration meets the posture
    condition), its swing, and the swings it cost (the scan's and the root's refinement)."""

    swinger: Swinger
    status: str                 # "ok", or "posture_not_met": no duration meets theta_im = 3 pi / 2
    message: str
    torque: Any
    swing: SwingResult | None = field(repr=False)
    simulations: int

    @property
    def tu_s(self) -> float:
        return math.nan if self.torque is None else self.swinger.capacity_family().values_of(self.torque)[0]

    @property
    def head_speed_mps(self) -> float:
        return math.nan if self.swing is None else self.swing.head_speed_mps

    @property
    def theta_im_rad(self) -> float:
        return math.nan if self.swing is None else self.swing.theta_im_rad

    @property
    def ball_speed_mps(self) -> float:
        if self.swing is None:
            return math.nan
        return ball_speed_mps(self.head_speed_mps, self.swing.club.head_mass_kg, self.swing.options.cor)

    def summary(self) -> dict:
        """JSON-ready figures: the swinger, the torque's parameters, Hv, ball speed, efficiency, posture, the
        delivery at impact (``lead_deflection_mm`` ...: :class:`~flexswing.simulator.result.Delivery`), warnings."""
        s, num = self.swing, finite_float
        out = {"status": self.status, "message": self.message, "swinger": self.swinger.name,
               "peak_torque_nm": self.swinger.peak_torque_nm, "family": self.swinger.family,
               "tu_s": num(self.tu_s), "head_speed_mps": num(self.head_speed_mps),
               "ball_speed_mps": num(self.ball_speed_mps), "theta_im_rad": num(self.theta_im_rad),
               "theta_im_error_rad": num(self.theta_im_rad - POSTURE_ANGLE_RAD), "simulations": self.simulations}
        if s is not None:
            out.update(efficiency=num(s.efficiency), release_time_s=num(s.release_time_s),
                       impact_time_s=num(s.impact_time_s), max_tip_deflection_m=num(s.max_tip_deflection_m),
                       max_tip_slope_rad=num(s.max_tip_slope_rad), **s.delivery.summary(), warnings=list(s.warnings))
        return out


def capacity_scan(swinger: Swinger, points: int = CAPACITY_SCAN_POINTS) -> np.ndarray:
    """The durations scanned for the posture condition: ``points`` evenly over the family's bounds."""
    low, high = swinger.capacity_family().tu_bounds_s
    return np.linspace(low, high, points)


def plan_at_capacity(club: Club | None = None, swinger: Swinger | None = None, *, release: ReleaseRule | None = None,
                     options: SimulationOptions | None = None, scan_points: int = CAPACITY_SCAN_POINTS) -> CapacityPlan:
    """The club swung by ``swinger`` at its peak torque with the posture condition met.

    The scan's swings run side by side on the batched loop (one at a time where the club's swing is
    not batchable); each sign change of theta_im - 3 pi / 2 is refined by Brent's method, in
    ascending tu, until the planner's root (the first on the rising branch). On the linear and the
    stiffened model (the exact engine swings one at a time: plan it with ``plan(..., shaft_model
    exact)`` at the head speed found). Returns a plan with status ``posture_not_met`` (no torque)
    where no duration in the bounds meets the posture condition.

    Examples
    --------
    >>> from flexswing.core.swingers import Swinger
    >>> p = plan_at_capacity(swinger=Swinger(peak_torque_nm=100.0))
    >>> p.status, round(p.head_speed_mps, 1) > 30
    ('ok', True)
    """
    from flexswing.simulator.batch import batchable, run_torques

    club = check_instance("club", Club() if club is None else club, Club)
    swinger = check_instance("swinger", Swinger() if swinger is None else swinger, Swinger)
    release = check_instance("release", DEFAULT_RELEASE if release is None else release, ReleaseRule)
    options = check_instance("options", SimulationOptions() if options is None else options, SimulationOptions)
    if options.shaft_model is ShaftModel.EXACT:
        raise SpecError("SimulationOptions.shaft_model", "exact", "'linear' or 'stiffened' at capacity (the exact "
                                                                  "engine swings one at a time)")
    if isinstance(scan_points, bool) or not isinstance(scan_points, int) or not 4 <= scan_points <= 1000:
        raise SpecError("scan_points", scan_points, "an integer in [4, 1000]")
    options, step_note = stable_options(swinger.robot, club, options)
    family = swinger.capacity_family()
    prepared = PreparedSwing(club, swinger.robot, release, options)
    swing = CountingSwing(prepared, family)
    tus = capacity_scan(swinger, scan_points)
    errors = None
    if batchable(prepared):
        errors = posture_errors(run_torques(prepared, [family.build(t) for t in tus], engine="batched"))
        swing.count += len(tus)
    chosen = choose_root(roots_in_tu(swing, lambda tu: (tu,), tus, swinger.peak_torque_nm, errors, rising_first=True))
    low, high = family.tu_bounds_s
    if chosen is None:
        return CapacityPlan(swinger, "posture_not_met",
                            f"no duration in {low * 1e3:g}-{high * 1e3:g} ms meets the posture condition theta_im = "
                            f"3 pi/2 at swinger {swinger.name}'s peak torque ({swinger.describe_torque()})",
                            None, None, swing.count)
    torque = family.build(chosen.tu_s)
    result = prepared.simulate(torque)
    msg = (f"at the peak torque {swinger.peak_torque_nm:g} N m, tu {chosen.tu_s * 1e3:.2f} ms meets the posture "
           f"condition (error {chosen.theta_im_rad - POSTURE_ANGLE_RAD:+.1e} rad)")
    return CapacityPlan(swinger, "ok", f"{msg}; {step_note}" if step_note else msg, torque, result, swing.count + 1)


__all__ = ["CapacityPlan", "plan_at_capacity", "capacity_scan", "CAPACITY_SCAN_POINTS"]
