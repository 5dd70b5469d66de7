"""The pieces several figures share, and the swing facts the pieces record.

``release``      the base case and its posture-meeting counterpart released at the zero
                 crossing and 20 ms either side, and Hv against a fixed release time (Figs. 4, 4b)
``calibration``  one club's posture curve from :func:`flexswing.calibrate` (Figs. 7, 8, 10)
``tu_sweep``     theta_im and Hv against Tu at the grid's Tmax for one club (Figs. 9, 10)

A piece used by one figure only lives in that figure's module. Pure computation on the
public API: no plotting, no files, no clocks.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flexswing.common.numerics import first_rising_stretch
from flexswing.planning.planner import PlanBounds, calibrate
from flexswing.simulator.result import SwingResult, SwingStatus
from flexswing.core.specs import Club, DeflectionSignal, ReleaseAtTime, ReleaseAtZeroCrossing
from flexswing.core.torque import TrapezoidTorque
from flexswing.simulator.swing import PreparedSwing
from .base import Piece, PieceSpec, scored, swing_validity, tag
from .clubs import club_by_ic, club_by_masses, club_info, make_club
from .grid import Grid


def line_dict(fl) -> dict | None:
    """A fitted line as its JSON-able numbers (None stays None)."""
    return None if fl is None else fl.as_dict()


def posture_point(club: Club, tmax_nm: float, grid: Grid):
    """The calibration's posture point (smallest rising-branch Tu meeting theta_im = 3 pi/2) at one Tmax.

    Uses :func:`flexswing.calibrate` on a one-point Tmax grid, so the root is the one the
    full calibration curve holds at this Tmax.
    """
    b = grid.bounds()
    one = PlanBounds(tmax_max_nm=tmax_nm, tmax_min_nm=tmax_nm, tmax_step_nm=b.tmax_step_nm,
                     tu_min_s=b.tu_min_s, tu_max_s=b.tu_max_s, tu_scan_points=b.tu_scan_points)
    cal = calibrate(club, te_s=grid.te_s, bounds=one, options=grid.options())
    if not cal.curve:
        raise RuntimeError(f"no Tu in [{b.tu_min_s}, {b.tu_max_s}] s meets the posture condition at Tmax {tmax_nm} N m")
    return cal.curve[0]


def base_case(grid: Grid) -> tuple[Club, TrapezoidTorque]:
    """The paper's base case: the default club at Tmax, the base Tu and Te of the grid."""
    return Club(), TrapezoidTorque(grid.tmax_nm, grid.base_tu_s, grid.te_s)


def cases(grid: Grid) -> list[tuple[str, Club, TrapezoidTorque]]:
    """The paper's base case and the posture-meeting swing at the same Tmax (default club)."""
    club, base = base_case(grid)
    p = posture_point(club, grid.tmax_nm, grid)
    return [("base", club, base), ("posture", club, TrapezoidTorque(grid.tmax_nm, p.tu_s, grid.te_s))]


def impact_angles(r: SwingResult) -> tuple[float, float]:
    """(theta1, theta2) at impact [rad]; NaN without an impact."""
    ev = r.events.get("impact")
    if ev is None:
        return math.nan, math.nan
    return float(ev.state[0]), float(ev.state[1])


def up_to_impact(r: SwingResult) -> dict[str, np.ndarray]:
    """The histories from the start to the impact instant, ending on a row at the impact itself
    (:meth:`flexswing.SwingResult.histories_with_impact`); the whole record without an impact."""
    h = r.histories_with_impact()
    ti = r.impact_time_s
    if not math.isfinite(ti):
        return h
    keep = h["time_s"] <= ti + 1.0e-12 * max(1.0, abs(ti))
    return {k: v[keep] for k, v in h.items()}


def energy(r: SwingResult) -> dict[str, float]:
    """Energy figures of one swing (J): shoulder work by Tu, gravity, kinetic, strain."""
    h = r.histories
    t = h["time_s"]
    tu = r.torque.tu_s
    hi = up_to_impact(r)   # up to the impact instant, its row included
    tr = r.release_time_s
    locked = hi["wrist_locked"] > 0.5
    return {
        "shoulder_work_by_tu_j": float(np.interp(tu, t, h["work_j"])),
        "arm_turn_by_tu_rad": float(np.interp(tu, t, h["theta1_rad"]) - h["theta1_rad"][0]),
        "shoulder_work_total_j": float(hi["work_j"][-1]),
        "gravity_energy_released_j": float(h["gravity_energy_j"][0] - hi["gravity_energy_j"][-1]),
        "kinetic_energy_at_impact_j": float(hi["kinetic_energy_j"][-1]),
        "head_translational_energy_at_impact_j": 0.5 * r.club.head_mass_kg * r.head_speed_mps ** 2,
        "max_strain_energy_j": float(np.max(hi["strain_energy_j"])),
        "max_strain_energy_locked_j": float(np.max(hi["strain_energy_j"][locked])) if locked.any() else math.nan,
        "max_abs_tip_deflection_m": float(np.max(np.abs(hi["tip_deflection_m"]))),
        "strain_energy_at_release_j": float(np.interp(tr, t, h["strain_energy_j"])) if math.isfinite(tr) else math.nan,
        "head_energy_at_35_mps_j": 0.5 * r.club.head_mass_kg * 35.0 ** 2,
    }


def validity_facts(r: SwingResult) -> dict[str, Any]:
    """Where a swing stands against its model's validated range: ``validity`` (:func:`~flexswing.study.base.swing_validity`),
    whether a claim may rest on it (``scored``) and its largest tip deflection."""
    v = swing_validity(r.status.value, r.warnings)
    return {"validity": v, "scored": scored(v, r.shaft_model), "shaft_model": r.shaft_model,
            "max_tip_deflection_m": r.max_tip_deflection_m,
            "max_tip_deflection_fraction": r.max_tip_deflection_m / r.club.shaft_length_m}


def swing_facts(r: SwingResult) -> dict[str, Any]:
    """The headline figures of one swing and its validity (:func:`validity_facts`), JSON-able."""
    th1, th2 = impact_angles(r)
    return {**validity_facts(r), "status": r.status.value, "head_speed_mps": r.head_speed_mps,
            "theta_im_rad": r.theta_im_rad,
            "release_time_s": r.release_time_s, "impact_time_s": r.impact_time_s,
            "theta1_impact_rad": th1, "theta2_impact_rad": th2,
            "arm_leads_at_impact": bool(th1 > th2) if math.isfinite(th1) else None,
            "tmax_nm": r.torque.tmax_nm, "tu_s": r.torque.tu_s, "te_s": r.torque.te_s}


# --- pieces -------------------------------------------------------------------------------
def release_piece(grid: Grid) -> Piece:
    """Figs. 4 and 4b: zero-crossing release vs fixed releases 20 ms earlier and later, both cases."""
    hist = {k: [] for k in ("case [-]", "release [-]", "time [s]", "head_speed [m/s]", "tip_deflection [m]",
                            "head_deflection [m]", "wrist_locked [-]", "theta1 [rad]", "theta2 [rad]")}
    summ = {k: [] for k in ("case [-]", "release [-]", "tmax [N m]", "tu [s]", "release_time [s]",
                            "head_speed [m/s]", "theta_im [rad]", "impact_time [s]", "status [-]")}
    sweep = {k: [] for k in ("case [-]", "release_time [s]", "head_speed [m/s]", "theta_im [rad]", "status [-]")}
    meta: dict[str, Any] = {"cases": {}}
    for case, club, torque in cases(grid):
        r0 = PreparedSwing(club, options=grid.options()).simulate(torque)
        tr = r0.release_time_s
        swings = {"zero_crossing": r0}
        for label, dt in (("early", -grid.release_offset_s), ("late", grid.release_offset_s)):
            swings[label] = PreparedSwing(club, release=ReleaseAtTime(max(0.0, tr + dt)),
                                           options=grid.options()).simulate(torque)
        facts = {}
        for label, r in swings.items():
            h = up_to_impact(r)
            n = h["time_s"].size
            hist["case [-]"] += [case] * n
            hist["release [-]"] += [label] * n
            for col, key in (("time [s]", "time_s"), ("head_speed [m/s]", "head_speed_mps"),
                             ("tip_deflection [m]", "tip_deflection_m"), ("head_deflection [m]", "head_deflection_m"),
                             ("wrist_locked [-]", "wrist_locked"), ("theta1 [rad]", "theta1_rad"),
                             ("theta2 [rad]", "theta2_rad")):
                hist[col] += [float(v) for v in h[key]]
            f = swing_facts(r)
            facts[label] = f
            for col, v in (("case [-]", case), ("release [-]", label), ("tmax [N m]", torque.tmax_nm),
                           ("tu [s]", torque.tu_s), ("release_time [s]", f["release_time_s"]),
                           ("head_speed [m/s]", f["head_speed_mps"]), ("theta_im [rad]", f["theta_im_rad"]),
                           ("impact_time [s]", f["impact_time_s"]), ("status [-]", f["status"])):
                summ[col].append(v)
        # Hv against a fixed release time, from one step up to the zero-crossing swing's impact.
        t_end = r0.impact_time_s
        times = np.round(np.arange(grid.release_sweep_step_s, t_end, grid.release_sweep_step_s), 9)
        sweep_validity = []
        for t in times:
            r = PreparedSwing(club, release=ReleaseAtTime(float(t)), options=grid.options()).simulate(torque)
            ok = r.status is SwingStatus.IMPACT
            sweep["case [-]"].append(case)
            sweep["release_time [s]"].append(float(t))
            sweep["head_speed [m/s]"].append(r.head_speed_mps if ok else math.nan)
            sweep["theta_im [rad]"].append(r.theta_im_rad if ok else math.nan)
            sweep["status [-]"].append(r.status.value)
            sweep_validity.append(validity_facts(r))
        head = PreparedSwing(club, release=ReleaseAtZeroCrossing(DeflectionSignal.HEAD),
                             options=grid.options()).simulate(torque)
        meta["cases"][case] = {
            "torque": {"tmax_nm": torque.tmax_nm, "tu_s": torque.tu_s, "te_s": torque.te_s},
            "club": club_info(club), "swings": facts, "energy": energy(r0),
            "head_signal_release_time_s": head.release_time_s,
            "head_signal_head_speed_mps": head.head_speed_mps,
            "natural_frequencies_hz": list(r0.natural_frequencies_hz),
            "sweep_validity": sweep_validity,   # per row of the case's fixed-release sweep
        }
    return Piece("release", {"history": hist, "summary": summ, "sweep": sweep}, meta)


def calibration_piece(grid: Grid, club: dict) -> Piece:
    """One club's posture curve (Figs. 7, 8, 10b) from :func:`flexswing.calibrate`."""
    c = make_club(club)
    cal = calibrate(c, te_s=grid.te_s, bounds=grid.bounds(), options=grid.options())
    fit_tmax = {p.tmax_nm for p in cal.fit_points}
    stretch = set(first_rising_stretch([p.head_speed_mps for p in cal.curve]))
    curve = {k: [] for k in ("tmax [N m]", "tu [s]", "head_speed [m/s]", "theta_im [rad]", "rising [-]",
                             "in_fit [-]", "in_first_rising_stretch [-]")}
    for i, p in enumerate(cal.curve):
        for col, v in (("tmax [N m]", p.tmax_nm), ("tu [s]", p.tu_s), ("head_speed [m/s]", p.head_speed_mps),
                       ("theta_im [rad]", p.theta_im_rad), ("rising [-]", bool(p.rising)),
                       ("in_fit [-]", p.tmax_nm in fit_tmax), ("in_first_rising_stretch [-]", i in stretch)):
            curve[col].append(v)
    roots = {k: [] for k in ("tmax [N m]", "tu [s]", "head_speed [m/s]", "theta_im [rad]", "rising [-]")}
    for p in cal.all_roots:
        for col, v in (("tmax [N m]", p.tmax_nm), ("tu [s]", p.tu_s), ("head_speed [m/s]", p.head_speed_mps),
                       ("theta_im [rad]", p.theta_im_rad), ("rising [-]", bool(p.rising))):
            roots[col].append(v)
    # each posture point's swing, for its validity (the calibration keeps only Hv and theta_im)
    prep = PreparedSwing(c, options=grid.options())
    validity = [validity_facts(prep.simulate(TrapezoidTorque(p.tmax_nm, p.tu_s, grid.te_s), keep="events"))
                for p in cal.curve]
    b = grid.bounds()
    meta = {"club": club_info(c), "club_spec": dict(club), "tmax_line": line_dict(cal.tmax_line),
            "curve_validity": validity, "tmax_search_bounds_nm": [b.tmax_min_nm, b.tmax_max_nm],
            "tu_line": line_dict(cal.tu_line), "fit_speed_range_mps": list(cal.fit_speed_range_mps),
            "reachable_speed_mps": list(cal.reachable_speed_mps) if cal.curve else [math.nan, math.nan],
            "simulations": cal.simulations}
    return Piece("calibration", {"curve": curve, "roots": roots}, meta)


def tu_sweep_piece(grid: Grid, club: dict) -> Piece:
    """theta_im and Hv against Tu at Tmax = grid.tmax_nm for one club (Figs. 9, 10)."""
    c = make_club(club)
    prep = PreparedSwing(c, options=grid.options())
    tab = {"tu [s]": [], "head_speed [m/s]": [], "theta_im [rad]": []}
    validity = []
    for tu in grid.tu_values_s():
        torque = TrapezoidTorque(grid.tmax_nm, float(tu), grid.te_s)
        hv, th = prep.head_speed_and_theta_im(torque)
        tab["tu [s]"].append(float(tu))
        tab["head_speed [m/s]"].append(hv)
        tab["theta_im [rad]"].append(th)
        validity.append(validity_facts(prep.simulate(torque, keep="events")))
    return Piece("tu_sweep", {"sweep": tab}, {"club": club_info(c), "club_spec": dict(club), "tmax_nm": grid.tmax_nm,
                                              "sweep_validity": validity})



# --- specs ---------------------------------------------------------------------------------
def release_specs(grid: Grid) -> list[PieceSpec]:
    """The release study of Figs. 4 and 4b."""
    return [PieceSpec("release", release_piece, {}, 0.6)]


def ei_calibration_specs(grid: Grid) -> list[PieceSpec]:
    """The posture curves of the light club at each EI of the grid."""
    return [PieceSpec(f"calibration_ei{tag(ei)}", calibration_piece, {"club": club_by_masses(ei)}, 1.0)
            for ei in grid.ei_values_nm2]


def ic_calibration_specs(grid: Grid) -> list[PieceSpec]:
    """The posture curves of the clubs given by Ic (at the grid's shaft EI and mass)."""
    return [PieceSpec(f"calibration_ic{tag(ic)}", calibration_piece,
                      {"club": club_by_ic(ic, grid.ic_shaft_ei_nm2, grid.ic_shaft_mass_kg)}, 1.0)
            for ic in grid.ic_values_kgm2]


def ei_tu_sweep_specs(grid: Grid) -> list[PieceSpec]:
    """Tu sweeps of the light club at each EI of the grid."""
    return [PieceSpec(f"tu_sweep_ei{tag(ei)}", tu_sweep_piece, {"club": club_by_masses(ei)}, 0.2)
            for ei in grid.ei_values_nm2]


def ic_tu_sweep_specs(grid: Grid) -> list[PieceSpec]:
    """Tu sweeps of the clubs given by Ic."""
    return [PieceSpec(f"tu_sweep_ic{tag(ic)}", tu_sweep_piece,
                      {"club": club_by_ic(ic, grid.ic_shaft_ei_nm2, grid.ic_shaft_mass_kg)}, 0.2)
            for ic in grid.ic_values_kgm2]


__all__ = ["posture_point", "base_case", "cases", "up_to_impact", "validity_facts", "swing_facts", "line_dict", "release_piece", "calibration_piece",
           "tu_sweep_piece", "release_specs", "ei_calibration_specs", "ic_calibration_specs", "ei_tu_sweep_specs",
           "ic_tu_sweep_specs"]
