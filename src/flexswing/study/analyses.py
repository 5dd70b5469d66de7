"""The computations behind ``flexswing reproduce``: sweeps, tables and the claims table.

Pure computation on the public API (:func:`flexswing.simulate`, :class:`flexswing.PreparedSwing`,
:func:`flexswing.calibrate`, :func:`flexswing.plan`): no plotting, no files, no clocks.

The work is cut into *pieces* (:func:`piece_specs`): independent computations with
JSON-able parameters (one calibration, one Tu sweep, ...) that the runner executes in
parallel and caches. A *figure* (:data:`FIGURES`) is assembled from one or more pieces by a
cheap, pure function that returns its CSV tables and derived figures (fits, roots, ratios).
:func:`evaluate_claims` turns the assembled figures into the claims table; every verdict
is computed from the data with the criteria named in :data:`CRITERIA`.

Tables are ``dict[column, list]`` with the unit in each column name, ``"tu [s]"``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import brentq

from ..planner import FittedLine, PlanBounds, PlanningError, calibrate, plan
from ..result import SwingResult, SwingStatus
from ..specs import (Club, DeflectionSignal, ReleaseAtTime, ReleaseAtZeroCrossing, SimulationOptions,
                     TrapezoidTorque)
from ..swing import PreparedSwing

POSTURE_ANGLE_RAD = 1.5 * math.pi
PAPER_BASE_TU_S = 0.116
PAPER_BASE_RELEASE_S = 0.140
PAPER_RIGID_TMAX_NM = 150.0
PAPER_SPEED_RANGE_MPS = (33.0, 42.0)
PAPER_THETA_TOLERANCE_RAD = 0.04      # the paper's acceptance band for theta_im (section 4.2.3)
PAPER_E_HV_BAND_PERCENT = 3.0         # Fig. 11

HOLDS, PARTLY, NOT = "holds", "partly", "does not hold"

# The explicit criteria behind each verdict (also printed in the report).
CRITERIA: Mapping[str, float] = {
    "release_time_holds_rel": 0.05,     # |t_model - 140 ms| <= 5 % holds, <= 15 % partly
    "release_time_partly_rel": 0.15,
    "posture_tol_rad": PAPER_THETA_TOLERANCE_RAD,  # theta_im within 0.04 rad of 3 pi/2
    "clearly_lower_rel": 0.01,          # a +-20 ms release lowers Hv "clearly": by >= 1 %
    "much_lower_rel": 0.05,             # rigid Hv "much lower": >= 5 % below the flexible one
    "rigid_torque_rel": 0.15,           # matching Tmax within 15 % of 150 N m
    "linear_r2": 0.98,                  # "linear": R^2 >= 0.98 of a least-squares line
    "ic_spread_holds_rel": 0.10,        # Tmax spread over the three Ic at a common Hv <= 10 % holds
    "ic_spread_partly_rel": 0.20,       # <= 20 % partly
    "theta_sensitive_holds_rel": 0.02,  # Tu change moving theta_im by 0.04 rad <= 2 % of Tu holds
    "theta_sensitive_partly_rel": 0.05,  # <= 5 % partly
    "small_slope_elasticity": 0.10,     # "very small slope": (Tu/Hv) dHv/dTu <= 0.1
    "small_tu_change_rel": 0.10,        # posture-curve reading: Tu changes <= 10 % over 33-42 m/s
    "e_hv_band_percent": PAPER_E_HV_BAND_PERCENT,
}


# --- grid -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Grid:
    """Every grid and setting of the reproduction; part of each cache key.

    ``full()`` is the reproduction proper, ``quick()`` a coarse version for CI. Tu sweeps
    start at 50 ms, not 40 ms: with the paper's plateau Te = 50 ms a trapezoid cannot be
    shorter than its plateau.
    """

    quick: bool = False
    te_s: float = 0.050
    tmax_nm: float = 100.0              # Figs. 4, 5, 9, 10
    base_tu_s: float = PAPER_BASE_TU_S
    tu_min_s: float = 0.050
    tu_max_s: float = 0.600
    tu_step_s: float = 0.002
    tu_fit_half_window_s: float = 0.030  # Fig. 10: Hv(Tu) line fitted within +-30 ms of the posture root
    calibration_tmax_step_nm: float = 10.0
    release_offset_s: float = 0.020
    release_sweep_step_s: float = 0.005
    rigid_tmax_scan_step_nm: float = 5.0
    rigid_tmax_scan_max_nm: float = 500.0
    ei_values_nm2: tuple[float, ...] = (70.0, 90.0, 110.0)
    ic_values_kgm2: tuple[float, ...] = (0.227, 0.2525, 0.278)
    ic_shaft_ei_nm2: float = 70.0
    ic_shaft_mass_kg: float = 0.075
    planner_ei_nm2: float = 100.0
    speeds_mps: tuple[float, ...] = tuple(float(v) for v in range(33, 43))
    stick_speed_mps: float = 35.0
    stick_frame_s: float = 0.010
    shaft_points: int = 31

    @classmethod
    def full(cls) -> "Grid":
        return cls()

    @classmethod
    def quick_grid(cls) -> "Grid":
        return cls(quick=True, tu_step_s=0.010, calibration_tmax_step_nm=20.0, release_sweep_step_s=0.010,
                   rigid_tmax_scan_step_nm=10.0, speeds_mps=(33.0, 37.0, 42.0), shaft_points=21)

    def bounds(self) -> PlanBounds:
        """The planner's search bounds, with this grid's calibration step."""
        return PlanBounds(tmax_step_nm=self.calibration_tmax_step_nm)

    def tu_values_s(self) -> np.ndarray:
        n = int(math.floor((self.tu_max_s - self.tu_min_s) / self.tu_step_s + 1e-9)) + 1
        return np.round(self.tu_min_s + self.tu_step_s * np.arange(n), 9)

    def as_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


# --- clubs ------------------------------------------------------------------------------
def club_by_masses(ei_nm2: float) -> dict:
    """The paper's lightest club (0.075 kg shaft, 0.20 kg head) with this EI."""
    return {"kind": "masses", "shaft_ei_nm2": float(ei_nm2)}


def club_by_ic(ic_kgm2: float, ei_nm2: float, shaft_mass_kg: float = 0.075) -> dict:
    """A club given by Ic about the shaft root (solid-sphere head solved for)."""
    return {"kind": "ic", "ic_kgm2": float(ic_kgm2), "shaft_ei_nm2": float(ei_nm2), "shaft_mass_kg": float(shaft_mass_kg)}


def make_club(spec: Mapping[str, Any]) -> Club:
    if spec["kind"] == "masses":
        return Club(shaft_ei_nm2=spec["shaft_ei_nm2"])
    if spec["kind"] == "ic":
        return Club.from_moment_of_inertia(spec["ic_kgm2"], shaft_mass_kg=spec["shaft_mass_kg"],
                                           shaft_ei_nm2=spec["shaft_ei_nm2"])
    raise ValueError(f"unknown club spec kind {spec['kind']!r}")


def club_info(club: Club) -> dict[str, float]:
    return {"shaft_ei_nm2": club.shaft_ei_nm2, "shaft_mass_kg": club.shaft_mass_kg,
            "head_mass_kg": club.head_mass_kg, "head_radius_m": club.head_radius_m,
            "shaft_length_m": club.shaft_length_m, "ic_kgm2": club.moment_of_inertia_kgm2}


# --- containers -------------------------------------------------------------------------
Table = dict  # column name with unit -> list of values


@dataclass
class Piece:
    """The result of one independent computation: raw tables and facts (JSON-able)."""

    name: str
    tables: dict[str, Table]
    meta: dict[str, Any]


@dataclass(frozen=True)
class PieceSpec:
    """One independent computation: ``FUNCTIONS[function](grid, **params)``."""

    name: str
    function: str
    params: dict = field(default_factory=dict)
    cost: float = 1.0   # rough relative cost, to start the longest first


@dataclass
class FigureData:
    """A figure's CSV tables (stem -> table) and derived numbers."""

    name: str
    title: str
    caption: str
    tables: dict[str, Table]
    meta: dict[str, Any]


@dataclass(frozen=True)
class Claim:
    """One row of the claims table."""

    id: str
    paper: str
    model: str
    verdict: str
    criterion: str
    reason: str
    figure: str


def _line(fl: FittedLine | None) -> dict | None:
    if fl is None:
        return None
    return {"slope": float(fl.slope), "intercept": float(fl.intercept), "r_squared": float(fl.r_squared),
            "n_points": int(fl.n_points)}


def fit_line(x: Sequence[float], y: Sequence[float]) -> dict | None:
    """Least-squares line y = slope x + intercept with R^2 (None below 3 points)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3:
        return None
    return _line(FittedLine.fit(x[ok], y[ok]))


# --- shared swings ------------------------------------------------------------------------
def posture_point(club: Club, tmax_nm: float, grid: Grid):
    """The calibration's posture point (smallest rising-branch Tu meeting theta_im = 3 pi/2) at one Tmax.

    Uses :func:`flexswing.calibrate` on a one-point Tmax grid, so the root is the one the
    full calibration curve holds at this Tmax.
    """
    b = grid.bounds()
    one = PlanBounds(tmax_max_nm=tmax_nm, tmax_min_nm=tmax_nm, tmax_step_nm=b.tmax_step_nm,
                     tu_min_s=b.tu_min_s, tu_max_s=b.tu_max_s, tu_scan_points=b.tu_scan_points)
    cal = calibrate(club, te_s=grid.te_s, bounds=one)
    if not cal.curve:
        raise RuntimeError(f"no Tu in [{b.tu_min_s}, {b.tu_max_s}] s meets the posture condition at Tmax {tmax_nm} N m")
    return cal.curve[0]


def _cases(grid: Grid) -> list[tuple[str, Club, TrapezoidTorque]]:
    """The paper's base case and the posture-meeting swing at the same Tmax (default club)."""
    club = Club()
    p = posture_point(club, grid.tmax_nm, grid)
    return [("base", club, TrapezoidTorque(grid.tmax_nm, grid.base_tu_s, grid.te_s)),
            ("posture", club, TrapezoidTorque(grid.tmax_nm, p.tu_s, grid.te_s))]


def _impact_angles(r: SwingResult) -> tuple[float, float]:
    ev = r.events.get("impact")
    if ev is None:
        return math.nan, math.nan
    return float(ev.state[0]), float(ev.state[1])


def _until_impact(r: SwingResult) -> np.ndarray:
    t = r.histories["time_s"]
    ti = r.impact_time_s
    if not math.isfinite(ti):
        return np.ones(t.shape, bool)
    keep = t <= ti
    idx = np.searchsorted(t, ti)  # the first step past impact, so the curve reaches it
    if idx < t.size:
        keep[idx] = True
    return keep


def _energy(r: SwingResult) -> dict[str, float]:
    """Energy figures of one swing (J): shoulder work by Tu, gravity, kinetic, strain."""
    h = r.histories
    t = h["time_s"]
    tu = r.torque.tu_s
    keep = _until_impact(r)
    tr = r.release_time_s
    locked = keep & (h["wrist_locked"] > 0.5)
    return {
        "shoulder_work_by_tu_j": float(np.interp(tu, t, h["work_j"])),
        "arm_turn_by_tu_rad": float(np.interp(tu, t, h["theta1_rad"]) - h["theta1_rad"][0]),
        "shoulder_work_total_j": float(h["work_j"][keep][-1]),
        "gravity_energy_released_j": float(h["gravity_energy_j"][0] - h["gravity_energy_j"][keep][-1]),
        "kinetic_energy_at_impact_j": float(h["kinetic_energy_j"][keep][-1]),
        "head_translational_energy_at_impact_j": 0.5 * r.club.head_mass_kg * r.head_speed_mps ** 2,
        "max_strain_energy_j": float(np.max(h["strain_energy_j"][keep])),
        "max_strain_energy_locked_j": float(np.max(h["strain_energy_j"][locked])) if locked.any() else math.nan,
        "max_abs_tip_deflection_m": float(np.max(np.abs(h["tip_deflection_m"][keep]))),
        "strain_energy_at_release_j": float(np.interp(tr, t, h["strain_energy_j"])) if math.isfinite(tr) else math.nan,
        "head_energy_at_35_mps_j": 0.5 * r.club.head_mass_kg * 35.0 ** 2,
    }


def _swing_facts(r: SwingResult) -> dict[str, Any]:
    th1, th2 = _impact_angles(r)
    return {"status": r.status.value, "head_speed_mps": r.head_speed_mps, "theta_im_rad": r.theta_im_rad,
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
    for case, club, torque in _cases(grid):
        r0 = PreparedSwing(club).simulate(torque)
        tr = r0.release_time_s
        swings = {"zero_crossing": r0}
        for label, dt in (("early", -grid.release_offset_s), ("late", grid.release_offset_s)):
            swings[label] = PreparedSwing(club, release=ReleaseAtTime(max(0.0, tr + dt))).simulate(torque)
        facts = {}
        for label, r in swings.items():
            h, keep = r.histories, _until_impact(r)
            n = int(keep.sum())
            hist["case [-]"] += [case] * n
            hist["release [-]"] += [label] * n
            for col, key in (("time [s]", "time_s"), ("head_speed [m/s]", "head_speed_mps"),
                             ("tip_deflection [m]", "tip_deflection_m"), ("head_deflection [m]", "head_deflection_m"),
                             ("wrist_locked [-]", "wrist_locked"), ("theta1 [rad]", "theta1_rad"),
                             ("theta2 [rad]", "theta2_rad")):
                hist[col] += [float(v) for v in h[key][keep]]
            f = _swing_facts(r)
            facts[label] = f
            for col, v in (("case [-]", case), ("release [-]", label), ("tmax [N m]", torque.tmax_nm),
                           ("tu [s]", torque.tu_s), ("release_time [s]", f["release_time_s"]),
                           ("head_speed [m/s]", f["head_speed_mps"]), ("theta_im [rad]", f["theta_im_rad"]),
                           ("impact_time [s]", f["impact_time_s"]), ("status [-]", f["status"])):
                summ[col].append(v)
        # Hv against a fixed release time, from one step up to the zero-crossing swing's impact.
        t_end = r0.impact_time_s
        times = np.round(np.arange(grid.release_sweep_step_s, t_end, grid.release_sweep_step_s), 9)
        for t in times:
            r = PreparedSwing(club, release=ReleaseAtTime(float(t))).simulate(torque)
            ok = r.status is SwingStatus.IMPACT
            sweep["case [-]"].append(case)
            sweep["release_time [s]"].append(float(t))
            sweep["head_speed [m/s]"].append(r.head_speed_mps if ok else math.nan)
            sweep["theta_im [rad]"].append(r.theta_im_rad if ok else math.nan)
            sweep["status [-]"].append(r.status.value)
        head = PreparedSwing(club, release=ReleaseAtZeroCrossing(DeflectionSignal.HEAD)).simulate(torque)
        meta["cases"][case] = {
            "torque": {"tmax_nm": torque.tmax_nm, "tu_s": torque.tu_s, "te_s": torque.te_s},
            "club": club_info(club), "swings": facts, "energy": _energy(r0),
            "head_signal_release_time_s": head.release_time_s,
            "head_signal_head_speed_mps": head.head_speed_mps,
            "natural_frequencies_hz": list(r0.natural_frequencies_hz),
        }
    return Piece("release", {"history": hist, "summary": summ, "sweep": sweep}, meta)


def _matching_tmax(prep: PreparedSwing, torque: TrapezoidTorque, target_mps: float, grid: Grid) -> dict:
    """Tmax (same Tu, Te, release time) at which the swing's Hv equals the target, by scan and brentq."""
    def f(tmax):
        hv, _ = prep.head_speed_and_theta_im(TrapezoidTorque(tmax, torque.tu_s, torque.te_s))
        return hv - target_mps
    grid_t = np.arange(grid.rigid_tmax_scan_step_nm, grid.rigid_tmax_scan_max_nm + 1e-9, grid.rigid_tmax_scan_step_nm)
    vals = np.array([f(t) for t in grid_t])
    roots = []
    for a, b, fa, fb in zip(grid_t[:-1], grid_t[1:], vals[:-1], vals[1:]):
        if np.isfinite(fa) and np.isfinite(fb) and fa * fb <= 0.0:
            roots.append(float(a) if fa == 0.0 else float(brentq(f, a, b, xtol=1e-9, rtol=1e-12)))
    at_same = f(torque.tmax_nm)
    if at_same < 0.0:       # slower at the same torque: raise Tmax to the first crossing above
        side = [r for r in roots if r > torque.tmax_nm]
        chosen = min(side) if side else None
    else:                   # already faster: the nearest crossing below
        side = [r for r in roots if r < torque.tmax_nm]
        chosen = max(side) if side else None
    if chosen is None and roots:
        chosen = min(roots, key=lambda r: abs(r - torque.tmax_nm))
    return {"roots_nm": roots, "tmax_nm": math.nan if chosen is None else chosen,
            "direction": "raised" if at_same < 0.0 else "lowered"}


def rigid_piece(grid: Grid) -> Piece:
    """Fig. 5: flexible vs rigid shaft (same torque, release at the flexible swing's release time)."""
    hist = {k: [] for k in ("case [-]", "shaft [-]", "tmax [N m]", "time [s]", "head_speed [m/s]",
                            "theta1 [rad]", "theta2 [rad]", "theta1_minus_theta2 [rad]")}
    summ = {k: [] for k in ("case [-]", "shaft [-]", "tmax [N m]", "tu [s]", "release_time [s]", "head_speed [m/s]",
                            "theta1_impact [rad]", "theta2_impact [rad]", "arm_leads_at_impact [-]",
                            "theta_im [rad]", "impact_time [s]")}
    meta: dict[str, Any] = {"cases": {}}
    rigid_opts = SimulationOptions(n_modes=0)
    for case, club, torque in _cases(grid):
        flex = PreparedSwing(club).simulate(torque)
        tr = flex.release_time_s
        prep = PreparedSwing(club, release=ReleaseAtTime(tr), options=rigid_opts)
        rigid = prep.simulate(torque)
        match = _matching_tmax(prep, torque, flex.head_speed_mps, grid)
        swings = {"flexible": flex, "rigid": rigid}
        if math.isfinite(match["tmax_nm"]):
            swings["rigid_matched"] = prep.simulate(TrapezoidTorque(match["tmax_nm"], torque.tu_s, torque.te_s))
        facts = {}
        for label, r in swings.items():
            h, keep = r.histories, _until_impact(r)
            n = int(keep.sum())
            hist["case [-]"] += [case] * n
            hist["shaft [-]"] += [label] * n
            hist["tmax [N m]"] += [r.torque.tmax_nm] * n
            hist["time [s]"] += [float(v) for v in h["time_s"][keep]]
            hist["head_speed [m/s]"] += [float(v) for v in h["head_speed_mps"][keep]]
            hist["theta1 [rad]"] += [float(v) for v in h["theta1_rad"][keep]]
            hist["theta2 [rad]"] += [float(v) for v in h["theta2_rad"][keep]]
            hist["theta1_minus_theta2 [rad]"] += [float(a - b) for a, b in zip(h["theta1_rad"][keep], h["theta2_rad"][keep])]
            f = _swing_facts(r)
            facts[label] = f
            for col, v in (("case [-]", case), ("shaft [-]", label), ("tmax [N m]", r.torque.tmax_nm),
                           ("tu [s]", r.torque.tu_s), ("release_time [s]", f["release_time_s"]),
                           ("head_speed [m/s]", f["head_speed_mps"]), ("theta1_impact [rad]", f["theta1_impact_rad"]),
                           ("theta2_impact [rad]", f["theta2_impact_rad"]),
                           ("arm_leads_at_impact [-]", f["arm_leads_at_impact"]), ("theta_im [rad]", f["theta_im_rad"]),
                           ("impact_time [s]", f["impact_time_s"])):
                summ[col].append(v)
        meta["cases"][case] = {"swings": facts, "matching": match,
                               "torque": {"tmax_nm": torque.tmax_nm, "tu_s": torque.tu_s, "te_s": torque.te_s}}
    return Piece("rigid", {"history": hist, "summary": summ}, meta)


def first_rising_stretch(points: Sequence[Mapping[str, float]], key_x: str = "tmax", key_y: str = "hv") -> list[int]:
    """Indices of the first run (at least 3 points) where y grows with x; the longest run otherwise."""
    runs: list[list[int]] = []
    for i, p in enumerate(points):
        if runs and p[key_y] > points[runs[-1][-1]][key_y]:
            runs[-1].append(i)
        else:
            runs.append([i])
    for run in runs:
        if len(run) >= 3:
            return run
    return max(runs, key=len, default=[])


def calibration_piece(grid: Grid, club: dict) -> Piece:
    """One club's posture curve (Figs. 7, 8, 10b) from :func:`flexswing.calibrate`."""
    c = make_club(club)
    cal = calibrate(c, te_s=grid.te_s, bounds=grid.bounds())
    fit_tmax = {p.tmax_nm for p in cal.fit_points}
    pts = [{"tmax": p.tmax_nm, "hv": p.head_speed_mps} for p in cal.curve]
    stretch = set(first_rising_stretch(pts))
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
    meta = {"club": club_info(c), "club_spec": dict(club), "tmax_line": _line(cal.tmax_line),
            "tu_line": _line(cal.tu_line), "fit_speed_range_mps": list(cal.fit_speed_range_mps),
            "reachable_speed_mps": list(cal.reachable_speed_mps) if cal.curve else [math.nan, math.nan],
            "simulations": cal.simulations}
    return Piece("calibration", {"curve": curve, "roots": roots}, meta)


def tu_sweep_piece(grid: Grid, club: dict) -> Piece:
    """theta_im and Hv against Tu at Tmax = grid.tmax_nm for one club (Figs. 9, 10)."""
    c = make_club(club)
    prep = PreparedSwing(c)
    tab = {"tu [s]": [], "head_speed [m/s]": [], "theta_im [rad]": []}
    for tu in grid.tu_values_s():
        hv, th = prep.head_speed_and_theta_im(TrapezoidTorque(grid.tmax_nm, float(tu), grid.te_s))
        tab["tu [s]"].append(float(tu))
        tab["head_speed [m/s]"].append(hv)
        tab["theta_im [rad]"].append(th)
    return Piece("tu_sweep", {"sweep": tab}, {"club": club_info(c), "club_spec": dict(club), "tmax_nm": grid.tmax_nm})


def planner_piece(grid: Grid, club: dict) -> Piece:
    """Fig. 11: e_hv of the paper's and the exact planner over the commanded speeds."""
    c = make_club(club)
    bounds = grid.bounds()
    cal = calibrate(c, te_s=grid.te_s, bounds=bounds)
    cols = ("commanded_speed [m/s]", "method [-]", "status [-]", "head_speed [m/s]", "e_hv [%]", "tmax [N m]",
            "tu [s]", "theta_im [rad]", "theta_im_error [rad]", "simulations [-]")
    tab = {k: [] for k in cols}
    messages = []
    for v in grid.speeds_mps:
        for method in ("paper", "exact"):
            try:
                p = plan(c, v, method=method, te_s=grid.te_s, bounds=bounds)
                row = (v, method, p.status, p.head_speed_mps, p.e_hv_percent, p.tmax_nm, p.tu_s, p.theta_im_rad,
                       p.theta_im_error_rad, p.simulations)
                messages.append(p.message)
            except PlanningError as exc:
                row = (v, method, "planning_error", math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, 0)
                messages.append(str(exc))
            for col, x in zip(cols, row):
                tab[col].append(x)
    meta = {"club": club_info(c), "tmax_line": _line(cal.tmax_line), "tu_line": _line(cal.tu_line),
            "reachable_speed_mps": list(cal.reachable_speed_mps) if cal.curve else [math.nan, math.nan],
            "messages": messages}
    return Piece("planner", {"plans": tab}, meta)


def stick_geometry(club: Club, modes, state: np.ndarray, robot_arm_m: float, robot_grip_m: float,
                   x_points: np.ndarray) -> dict[str, np.ndarray]:
    """Shoulder, wrist, shaft root, deflected shaft polyline and head centre for one state."""
    n = modes.n_modes
    th1, th2 = float(state[0]), float(state[1])
    q = np.asarray(state[2:2 + n], float)
    e1 = np.array([math.cos(th1), math.sin(th1)])
    e2 = np.array([math.cos(th2), math.sin(th2)])
    n2 = np.array([-math.sin(th2), math.cos(th2)])
    wrist = robot_arm_m * e1
    root = wrist + robot_grip_m * e2
    y = q @ modes.shape(x_points) if n else np.zeros_like(x_points)
    shaft = root[None, :] + x_points[:, None] * e2[None, :] + y[:, None] * n2[None, :]
    yp = float(q @ modes.head_deflection) if n else 0.0
    head = root + (club.shaft_length_m + club.head_radius_m) * e2 + yp * n2
    return {"shoulder": np.zeros(2), "wrist": wrist, "shaft_root": root, "shaft": shaft, "head_centre": head}


def stick_piece(grid: Grid, club: dict, speed_mps: float) -> Piece:
    """Fig. 12: the exact-planned swing at ``speed_mps``, one stick frame every grid.stick_frame_s."""
    c = make_club(club)
    p = plan(c, speed_mps, method="exact", te_s=grid.te_s, bounds=grid.bounds())
    r = p.swing
    robot = r.robot
    x_points = np.linspace(0.0, c.shaft_length_m, grid.shaft_points)
    t = r.time_s
    t_end = r.impact_time_s
    frames: list[tuple[str, float, np.ndarray]] = []
    for tf in np.arange(0.0, t_end, grid.stick_frame_s):
        i = int(np.argmin(np.abs(t - tf)))
        frames.append(("swing", float(t[i]), np.asarray(r.states[i])))
    for name in ("release", "theta_im", "impact"):
        ev = r.events.get(name)
        if ev is not None and ev.time_s <= t_end + 1e-12:
            frames.append((name, ev.time_s, np.asarray(ev.state)))
    tab = {k: [] for k in ("frame [-]", "kind [-]", "time [s]", "point [-]", "x [m]", "y [m]")}
    for k, (kind, tf, state) in enumerate(frames):
        g = stick_geometry(c, r.modes, state, robot.arm_length_m, robot.grip_length_m, x_points)
        rows = [("shoulder", g["shoulder"]), ("wrist", g["wrist"]), ("shaft_root", g["shaft_root"])]
        rows += [("shaft", xy) for xy in g["shaft"]]
        rows += [("head_centre", g["head_centre"])]
        for point, xy in rows:
            for col, v in (("frame [-]", k), ("kind [-]", kind), ("time [s]", tf), ("point [-]", point),
                           ("x [m]", float(xy[0])), ("y [m]", float(xy[1]))):
                tab[col].append(v)
    meta = {"club": club_info(c), "plan": {k: v for k, v in p.summary().items() if k != "message"},
            "plan_message": p.message, "head_radius_m": c.head_radius_m,
            "head_position_at_impact_m": list(r.head_position_m)}
    return Piece("stick", {"frames": tab}, meta)


FUNCTIONS: Mapping[str, Callable[..., Piece]] = {
    "release_piece": release_piece, "rigid_piece": rigid_piece, "calibration_piece": calibration_piece,
    "tu_sweep_piece": tu_sweep_piece, "planner_piece": planner_piece, "stick_piece": stick_piece,
}


def _tag(x: float) -> str:
    return f"{x:g}".replace(".", "p")


def piece_specs(grid: Grid) -> list[PieceSpec]:
    """Every independent computation of the reproduction, with its parameters."""
    specs = [PieceSpec("release", "release_piece", {}, 0.6), PieceSpec("rigid", "rigid_piece", {}, 0.6)]
    for ei in grid.ei_values_nm2:
        specs.append(PieceSpec(f"calibration_ei{_tag(ei)}", "calibration_piece", {"club": club_by_masses(ei)}, 1.0))
        specs.append(PieceSpec(f"tu_sweep_ei{_tag(ei)}", "tu_sweep_piece", {"club": club_by_masses(ei)}, 0.2))
    for ic in grid.ic_values_kgm2:
        club = club_by_ic(ic, grid.ic_shaft_ei_nm2, grid.ic_shaft_mass_kg)
        specs.append(PieceSpec(f"calibration_ic{_tag(ic)}", "calibration_piece", {"club": club}, 1.0))
        specs.append(PieceSpec(f"tu_sweep_ic{_tag(ic)}", "tu_sweep_piece", {"club": club}, 0.2))
    specs.append(PieceSpec("planner", "planner_piece", {"club": club_by_masses(grid.planner_ei_nm2)}, 2.5))
    specs.append(PieceSpec("stick", "stick_piece", {"club": club_by_masses(grid.planner_ei_nm2),
                                                    "speed_mps": grid.stick_speed_mps}, 1.2))
    return specs


def compute_piece(spec: PieceSpec, grid: Grid) -> Piece:
    """Run one piece (the unit of parallel work and of caching)."""
    piece = FUNCTIONS[spec.function](grid, **spec.params)
    piece.name = spec.name
    return piece


# --- helpers on tables ---------------------------------------------------------------------
def _rows(tab: Table, **where) -> Table:
    """The rows where each named column equals the value."""
    n = len(next(iter(tab.values()))) if tab else 0
    mask = np.ones(n, bool)
    for col, val in where.items():
        mask &= np.asarray(tab[col], dtype=object) == val
    return {k: [v for v, m in zip(vals, mask) if m] for k, vals in tab.items()}


def _concat(tables: Sequence[Table], extra: Sequence[Mapping[str, Any]]) -> Table:
    """Stack tables, prefixing constant columns from ``extra`` (one mapping per table)."""
    out: Table = {}
    for tab, ex in zip(tables, extra):
        n = len(next(iter(tab.values())))
        for k, v in ex.items():
            out.setdefault(k, []).extend([v] * n)
        for k, vals in tab.items():
            out.setdefault(k, []).extend(vals)
    return out


def crossing(x: Sequence[float], y: Sequence[float], level: float) -> dict | None:
    """The first upward crossing of ``level`` (else the first of any), linearly interpolated.

    Returns x at the crossing, the local slope dy/dx of the bracketing segment and its index.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    found = []
    for i in range(len(x) - 1):
        a, b = y[i] - level, y[i + 1] - level
        if not (np.isfinite(a) and np.isfinite(b)) or a * b > 0.0 or (a == 0.0 and b == 0.0):
            continue
        w = 0.0 if a == b else a / (a - b)
        found.append({"x": float(x[i] + w * (x[i + 1] - x[i])), "slope": float((y[i + 1] - y[i]) / (x[i + 1] - x[i])),
                      "index": i, "upward": bool(b > a)})
    up = [f for f in found if f["upward"]]
    return (up or found or [None])[0]


# --- figures --------------------------------------------------------------------------------
def assemble_fig04(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    rel = p["release"]
    meta: dict[str, Any] = {"cases": {}}
    for case, m in rel.meta["cases"].items():
        sw = m["swings"]
        hv0 = sw["zero_crossing"]["head_speed_mps"]
        sweep = _rows(rel.tables["sweep"], **{"case [-]": case})
        hv = np.asarray(sweep["head_speed [m/s]"], float)
        best = int(np.nanargmax(hv)) if np.isfinite(hv).any() else None
        meta["cases"][case] = {
            **m,
            "hv_change_early_rel": sw["early"]["head_speed_mps"] / hv0 - 1.0,
            "hv_change_late_rel": sw["late"]["head_speed_mps"] / hv0 - 1.0,
            "best_fixed_release_s": sweep["release_time [s]"][best] if best is not None else math.nan,
            "best_fixed_release_hv_mps": float(hv[best]) if best is not None else math.nan,
        }
    return FigureData("fig04", "Head speed against time: release at the zero crossing and 20 ms either side",
                      "Hv(t) for the base case (Tmax 100 N m, Tu 116 ms, Te 50 ms, EI 80 N m^2, default club) and for "
                      "the posture-meeting swing at Tmax 100 N m, each released at the first zero crossing of the tip "
                      "deflection and at fixed times 20 ms earlier and later; below, Hv against a fixed release time.",
                      {"fig04": rel.tables["history"], "fig04_summary": rel.tables["summary"],
                       "fig04_release_sweep": rel.tables["sweep"]}, meta)


def assemble_fig04b(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    rel = p["release"]
    h = _rows(rel.tables["history"], **{"release [-]": "zero_crossing"})
    keep = ("case [-]", "time [s]", "tip_deflection [m]", "head_deflection [m]", "wrist_locked [-]")
    meta = {"cases": {c: {"release_time_s": m["swings"]["zero_crossing"]["release_time_s"],
                          "impact_time_s": m["swings"]["zero_crossing"]["impact_time_s"],
                          "tu_s": m["torque"]["tu_s"], "max_abs_tip_deflection_m": m["energy"]["max_abs_tip_deflection_m"],
                          "shaft_length_m": m["club"]["shaft_length_m"],
                          "natural_frequencies_hz": m["natural_frequencies_hz"]}
                      for c, m in rel.meta["cases"].items()}}
    return FigureData("fig04b", "Shaft tip deflection against time",
                      "Tip deflection y(L3, t) of the zero-crossing swings of Fig. 4; the release (first "
                      "negative-to-positive zero crossing) is marked.", {"fig04b": {k: h[k] for k in keep}}, meta)


def assemble_fig05(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    rg = p["rigid"]
    meta: dict[str, Any] = {"cases": {}}
    for case, m in rg.meta["cases"].items():
        sw = m["swings"]
        flex, rigid = sw["flexible"], sw["rigid"]
        rigid_swings = [v for k, v in sw.items() if k.startswith("rigid")]
        meta["cases"][case] = {**m, "rigid_over_flexible": rigid["head_speed_mps"] / flex["head_speed_mps"],
                               "rigid_arm_leads": [bool(v["arm_leads_at_impact"]) for v in rigid_swings],
                               "flexible_arm_leads": bool(flex["arm_leads_at_impact"])}
    return FigureData("fig05", "Rigid shaft against flexible shaft",
                      "Hv(t) and theta1 - theta2 (positive: the arm leads) for the flexible shaft, the rigid shaft "
                      "(n_modes = 0) with the same torque and release time, and the rigid shaft with the Tmax that "
                      "matches the flexible Hv (same Tu, Te and release time); base case and posture-meeting swing.",
                      {"fig05": rg.tables["history"], "fig05_summary": rg.tables["summary"]}, meta)


def _calibration_figure(pieces: Sequence[Piece], label_col: str, values: Sequence[float]) -> tuple[Table, dict]:
    tabs, extra, per = [], [], {}
    for piece, v in zip(pieces, values):
        c = piece.tables["curve"]
        tabs.append(c)
        extra.append({label_col: v, "ic [kg m^2]": piece.meta["club"]["ic_kgm2"],
                      "head_mass [kg]": piece.meta["club"]["head_mass_kg"]} if label_col != "ic [kg m^2]"
                     else {label_col: v, "ei [N m^2]": piece.meta["club"]["shaft_ei_nm2"],
                           "head_mass [kg]": piece.meta["club"]["head_mass_kg"]})
        tm, hv = np.asarray(c["tmax [N m]"], float), np.asarray(c["head_speed [m/s]"], float)
        infit = np.asarray(c["in_fit [-]"], bool)
        stretch = np.asarray(c["in_first_rising_stretch [-]"], bool)
        peak = int(np.argmax(np.where(stretch, hv, -np.inf))) if stretch.any() else None
        per[f"{v:g}"] = {
            "club": piece.meta["club"],
            "hv_vs_tmax_fit": fit_line(tm[infit], hv[infit]),       # Hv [m/s] = slope * Tmax [N m] + intercept
            "hv_vs_tmax_stretch_fit": fit_line(tm[stretch], hv[stretch]),
            "tmax_line": piece.meta["tmax_line"], "tu_line": piece.meta["tu_line"],
            "fit_speed_range_mps": piece.meta["fit_speed_range_mps"],
            "fit_points": int(infit.sum()),
            "reachable_speed_mps": piece.meta["reachable_speed_mps"],
            "stretch_peak_hv_mps": float(hv[peak]) if peak is not None else math.nan,
            "stretch_peak_tmax_nm": float(tm[peak]) if peak is not None else math.nan,
            "stretch_tmax_range_nm": [float(tm[stretch].min()), float(tm[stretch].max())] if stretch.any() else None,
            "fit_hv_range_mps": [float(hv[infit].min()), float(hv[infit].max())] if infit.any() else None,
        }
    return _concat(tabs, extra), per


def assemble_fig07(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    pieces = [p[f"calibration_ei{_tag(ei)}"] for ei in grid.ei_values_nm2]
    tab, per = _calibration_figure(pieces, "ei [N m^2]", grid.ei_values_nm2)
    return FigureData("fig07", "Head speed against Tmax for three EI, posture condition met",
                      "Every point meets theta_im = 3 pi/2 (the calibration curve of flexswing.calibrate: for each Tmax "
                      "the smallest rising-branch Tu). Filled points: the planner's fit points (first rising stretch, "
                      "Hv in 32-43 m/s); lines: Hv = a Tmax + b fitted to them. Light club masses (0.075 kg shaft, "
                      "0.20 kg head).", {"fig07": tab}, {"per_ei": per})


def assemble_fig08(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    pieces = [p[f"calibration_ic{_tag(ic)}"] for ic in grid.ic_values_kgm2]
    tab, per = _calibration_figure(pieces, "ic [kg m^2]", grid.ic_values_kgm2)
    # Tmax each club needs at common speeds, from its planner line Tmax(Hv).
    ranges = [v["fit_hv_range_mps"] for v in per.values() if v["fit_hv_range_mps"]]
    spread = None
    if len(ranges) == len(per) and all(v["tmax_line"] for v in per.values()):
        lo, hi = max(r[0] for r in ranges), min(r[1] for r in ranges)
        if hi > lo:
            speeds = np.linspace(lo, hi, 5)
            tm = np.array([[v["tmax_line"]["slope"] * s + v["tmax_line"]["intercept"] for s in speeds]
                           for v in per.values()])
            rel = (tm.max(axis=0) - tm.min(axis=0)) / tm.mean(axis=0)
            spread = {"speeds_mps": speeds.tolist(), "tmax_nm": tm.tolist(), "relative_spread": rel.tolist(),
                      "max_relative_spread": float(rel.max()), "common_range_mps": [lo, hi]}
    return FigureData("fig08", "Head speed against Tmax for three Ic at EI 70 N m^2",
                      "As Fig. 7 for clubs given by Ic about the shaft root (Club.from_moment_of_inertia, 0.075 kg "
                      "shaft, solid-sphere head) at EI 70 N m^2.", {"fig08": tab},
                      {"per_ic": per, "tmax_spread": spread})


def assemble_fig09(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    tabs, extra, per = [], [], {}
    for ei in grid.ei_values_nm2:
        piece = p[f"tu_sweep_ei{_tag(ei)}"]
        s = piece.tables["sweep"]
        tabs.append(s)
        extra.append({"ei [N m^2]": ei, "head_mass [kg]": piece.meta["club"]["head_mass_kg"],
                      "tmax [N m]": piece.meta["tmax_nm"]})
        cr = crossing(s["tu [s]"], s["theta_im [rad]"], POSTURE_ANGLE_RAD)
        th = np.asarray(s["theta_im [rad]"], float)
        info = {"club": piece.meta["club"], "reached_fraction": float(np.isfinite(th).mean()),
                "theta_im_at_paper_tu_rad": float(np.interp(grid.base_tu_s, s["tu [s]"], th))}
        if cr is not None:
            slope_per_s = cr["slope"]
            dtu = PAPER_THETA_TOLERANCE_RAD / abs(slope_per_s) if slope_per_s else math.inf
            info.update({"posture_tu_s": cr["x"], "slope_rad_per_s": slope_per_s,
                         "tu_change_for_tolerance_s": dtu, "tu_change_for_tolerance_rel": dtu / cr["x"]})
        per[f"{ei:g}"] = info
    return FigureData("fig09", "theta_im against Tu for three EI at Tmax 100 N m",
                      "theta_im (arm angle when theta1 = theta2) against Tu at Tmax 100 N m, Te 50 ms, light club; "
                      "gaps where theta1 = theta2 was not reached. Dashed: the posture angle 3 pi/2; dotted: the "
                      "paper's Tu = 116 ms.", {"fig09": _concat(tabs, extra)}, {"per_ei": per})


def assemble_fig10(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    tabs, extra, per = [], [], {}
    post_tabs, post_extra = [], []
    for ic in grid.ic_values_kgm2:
        piece = p[f"tu_sweep_ic{_tag(ic)}"]
        s = piece.tables["sweep"]
        tu = np.asarray(s["tu [s]"], float)
        hv = np.asarray(s["head_speed [m/s]"], float)
        cr = crossing(tu, s["theta_im [rad]"], POSTURE_ANGLE_RAD)
        info: dict[str, Any] = {"club": piece.meta["club"], "full_range_fit": fit_line(tu, hv)}
        window = np.zeros(tu.shape, bool)
        if cr is not None:
            t0 = cr["x"]
            window = np.abs(tu - t0) <= grid.tu_fit_half_window_s + 1e-12
            fit = fit_line(tu[window], hv[window])
            hv0 = float(np.interp(t0, tu, hv))
            info.update({"posture_tu_s": t0, "posture_hv_mps": hv0, "window_fit": fit,
                         "window_s": [t0 - grid.tu_fit_half_window_s, t0 + grid.tu_fit_half_window_s]})
            if fit:
                info["elasticity"] = fit["slope"] * t0 / hv0
        tabs.append({**s, "in_fit_window [-]": window.tolist()})
        extra.append({"ic [kg m^2]": ic, "ei [N m^2]": piece.meta["club"]["shaft_ei_nm2"],
                      "head_mass [kg]": piece.meta["club"]["head_mass_kg"], "tmax [N m]": piece.meta["tmax_nm"]})
        # the posture-curve reading: Tu against Hv of the posture points (the planner's Tu(Hv) line)
        cal = p[f"calibration_ic{_tag(ic)}"]
        c = cal.tables["curve"]
        post_tabs.append({k: c[k] for k in ("tmax [N m]", "tu [s]", "head_speed [m/s]", "in_fit [-]")})
        post_extra.append({"ic [kg m^2]": ic})
        tl = cal.meta["tu_line"]
        if tl:
            lo, hi = PAPER_SPEED_RANGE_MPS
            tu_lo, tu_hi = tl["slope"] * lo + tl["intercept"], tl["slope"] * hi + tl["intercept"]
            info["posture_curve_tu_line"] = tl
            info["posture_curve_tu_change_rel"] = abs(tu_hi - tu_lo) / (0.5 * (tu_hi + tu_lo))
            info["posture_curve_tu_range_s"] = [tu_lo, tu_hi]
        per[f"{ic:g}"] = info
    return FigureData("fig10", "Head speed against Tu for three Ic at EI 70 N m^2",
                      "(a) Hv against Tu at Tmax 100 N m (every swing, posture met or not); lines fitted within "
                      "+-30 ms of the Tu that meets the posture condition (marked). (b) Tu against Hv along the "
                      "posture curve (posture met, Tmax varying) with the planner's line Tu(Hv).",
                      {"fig10": _concat(tabs, extra), "fig10_posture": _concat(post_tabs, post_extra)},
                      {"per_ic": per})


def assemble_fig11(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    pl = p["planner"]
    tab = pl.tables["plans"]
    per = {}
    for method in ("paper", "exact"):
        r = _rows(tab, **{"method [-]": method})
        e = np.asarray(r["e_hv [%]"], float)
        st = r["status [-]"]
        per[method] = {"max_abs_e_hv_percent": float(np.nanmax(np.abs(e))) if np.isfinite(e).any() else math.nan,
                       "n": len(st), "n_ok": sum(s == "ok" for s in st),
                       "n_posture_not_met": sum(s == "posture_not_met" for s in st),
                       "n_planning_error": sum(s == "planning_error" for s in st),
                       "n_within_band": int(np.sum(np.abs(e) <= PAPER_E_HV_BAND_PERCENT)),
                       "tu_range_s": [float(np.nanmin(r["tu [s]"])), float(np.nanmax(r["tu [s]"]))]
                       if np.isfinite(np.asarray(r["tu [s]"], float)).any() else None,
                       "tmax_range_nm": [float(np.nanmin(r["tmax [N m]"])), float(np.nanmax(r["tmax [N m]"]))]
                       if np.isfinite(np.asarray(r["tmax [N m]"], float)).any() else None}
    return FigureData("fig11", "Planner error e_hv against the commanded speed (EI 100 N m^2)",
                      "e_hv = 100 (Hv - Hvs)/Hvs for the paper's method (fitted lines and five 1 ms Tu trials, "
                      "accepted within 0.04 rad) and the exact method (Newton on Hv and theta_im); crosses: the "
                      "paper's method found no trial within 0.04 rad (posture_not_met). Light club, EI 100 N m^2.",
                      {"fig11": tab}, {"club": pl.meta["club"], "methods": per, "tmax_line": pl.meta["tmax_line"],
                                       "tu_line": pl.meta["tu_line"], "reachable_speed_mps": pl.meta["reachable_speed_mps"]})


def assemble_fig12(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    st = p["stick"]
    return FigureData("fig12", f"Stick picture of the exact-planned {grid.stick_speed_mps:g} m/s swing",
                      f"Arm, grip part, deflected shaft (two modes, drawn to scale) and head every "
                      f"{grid.stick_frame_s * 1e3:g} ms from the start to impact; the impact posture in red, the "
                      f"release in blue. Light club (0.075 kg shaft, 0.20 kg head), EI {grid.planner_ei_nm2:g} N m^2.",
                      {"fig12": st.tables["frames"]}, dict(st.meta))


@dataclass(frozen=True)
class FigureSpec:
    name: str
    pieces: Callable[[Grid], list[str]]
    assemble: Callable[[Mapping[str, Piece], Grid], FigureData]


FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec("fig04", lambda g: ["release"], assemble_fig04),
    FigureSpec("fig04b", lambda g: ["release"], assemble_fig04b),
    FigureSpec("fig05", lambda g: ["rigid"], assemble_fig05),
    FigureSpec("fig07", lambda g: [f"calibration_ei{_tag(v)}" for v in g.ei_values_nm2], assemble_fig07),
    FigureSpec("fig08", lambda g: [f"calibration_ic{_tag(v)}" for v in g.ic_values_kgm2], assemble_fig08),
    FigureSpec("fig09", lambda g: [f"tu_sweep_ei{_tag(v)}" for v in g.ei_values_nm2], assemble_fig09),
    FigureSpec("fig10", lambda g: [f"tu_sweep_ic{_tag(v)}" for v in g.ic_values_kgm2]
               + [f"calibration_ic{_tag(v)}" for v in g.ic_values_kgm2], assemble_fig10),
    FigureSpec("fig11", lambda g: ["planner"], assemble_fig11),
    FigureSpec("fig12", lambda g: ["stick"], assemble_fig12),
)
FIGURE_NAMES = tuple(f.name for f in FIGURES)


# --- claims ---------------------------------------------------------------------------------
CLAIM_IDS = ("base_release_time", "base_posture", "release_timing", "rigid_lower_hv", "rigid_torque_150",
             "rigid_arm_leads", "hv_linear_tmax", "stiffer_shifts_up", "ic_little_effect", "theta_im_sensitive",
             "hv_linear_tu", "planner_3pct", "planned_35_posture")


def combine(verdicts: Sequence[str]) -> str:
    """All hold: holds; none holds and none partly: does not hold; otherwise partly."""
    if verdicts and all(v == HOLDS for v in verdicts):
        return HOLDS
    if not verdicts or all(v == NOT for v in verdicts):
        return NOT
    return PARTLY


def _count_verdict(flags: Sequence[bool]) -> str:
    flags = list(flags)
    if flags and all(flags):
        return HOLDS
    if not any(flags):
        return NOT
    return PARTLY


def _pct(x: float) -> str:
    return f"{100 * x:+.1f} %"


def _ms(t: float) -> str:
    return f"{t * 1e3:.1f} ms"


def evaluate_claims(figs: Mapping[str, FigureData], grid: Grid) -> list[Claim]:
    """The paper's claims (docs/model.md, 'What the paper reports') against the model's numbers."""
    C = CRITERIA
    f4, f5, f7, f8, f9, f10, f11, f12 = (figs[n].meta for n in
                                         ("fig04", "fig05", "fig07", "fig08", "fig09", "fig10", "fig11", "fig12"))
    base, post = f4["cases"]["base"], f4["cases"]["posture"]
    eb, ep = base["energy"], post["energy"]
    share_b = 100 * eb["max_strain_energy_locked_j"] / eb["kinetic_energy_at_impact_j"]
    share_p = 100 * ep["max_strain_energy_locked_j"] / ep["kinetic_energy_at_impact_j"]
    claims: list[Claim] = []

    # 1. base-case release time
    tr = base["swings"]["zero_crossing"]["release_time_s"]
    rel = abs(tr - PAPER_BASE_RELEASE_S) / PAPER_BASE_RELEASE_S
    v = HOLDS if rel <= C["release_time_holds_rel"] else PARTLY if rel <= C["release_time_partly_rel"] else NOT
    claims.append(Claim(
        "base_release_time", "Base case (Tmax 100 N m, Tu 116 ms, EI 80): the release reference time is 140 ms.",
        f"first zero crossing of the tip deflection at {_ms(tr)} ({_pct((tr - PAPER_BASE_RELEASE_S) / PAPER_BASE_RELEASE_S)} "
        f"from 140 ms); of the head-centre deflection at {_ms(base['head_signal_release_time_s'])}",
        v, f"|t - 140 ms| <= {C['release_time_holds_rel']:.0%} of 140 ms holds, <= {C['release_time_partly_rel']:.0%} partly",
        "" if v == HOLDS else "the first zero crossing depends on the shaft's frequencies "
        f"({', '.join(f'{f:.2f}' for f in base['natural_frequencies_hz'])} Hz) and the start state, which the paper "
        "does not fully state", "fig04b"))

    # 2. base-case posture
    th = base["swings"]["zero_crossing"]["theta_im_rad"]
    err = th - POSTURE_ANGLE_RAD
    v = HOLDS if abs(err) <= C["posture_tol_rad"] else NOT
    claims.append(Claim(
        "base_posture", "The posture condition theta_im = 3 pi/2 holds in the base case (release at 140 ms).",
        f"theta_im = {th:.3f} rad ({math.degrees(th):.1f} deg), {err:+.3f} rad from 3 pi/2; Hv "
        f"{base['swings']['zero_crossing']['head_speed_mps']:.2f} m/s. At Tmax 100 N m the posture needs Tu = "
        f"{_ms(post['torque']['tu_s'])} (Hv {post['swings']['zero_crossing']['head_speed_mps']:.2f} m/s)",
        v, f"|theta_im - 3 pi/2| <= {C['posture_tol_rad']} rad (the paper's tolerance)",
        "" if v == HOLDS else
        f"energy budget: by Tu = 116 ms the shoulder has done {eb['shoulder_work_by_tu_j']:.1f} J (the arm turned "
        f"{eb['arm_turn_by_tu_rad']:.2f} rad) and gravity gives {eb['gravity_energy_released_j']:.1f} J up to impact, "
        f"{eb['kinetic_energy_at_impact_j']:.1f} J of kinetic energy at impact: the short pulse leaves the arm slow "
        f"and the released club catches up with it at theta1 = {th:.2f} rad, long before the arm points down. A "
        f"{base['club']['head_mass_kg']:g} kg head at 35 m/s alone holds {eb['head_energy_at_35_mps_j']:.0f} J; the "
        f"posture-meeting swing at Tmax 100 N m needs Tu {_ms(post['torque']['tu_s'])} and "
        f"{ep['shoulder_work_total_j']:.0f} J of shoulder work",
        "fig04"))

    # 3. release timing
    per_case, texts = [], []
    for name, c in (("base", base), ("posture", post)):
        lower = [c[k] <= -C["clearly_lower_rel"] for k in ("hv_change_early_rel", "hv_change_late_rel")]
        per_case.append(_count_verdict(lower))
        texts.append(f"{name}: -20 ms {_pct(c['hv_change_early_rel'])}, +20 ms {_pct(c['hv_change_late_rel'])}; best "
                     f"fixed release {_ms(c['best_fixed_release_s'])} ({c['best_fixed_release_hv_mps']:.2f} m/s vs "
                     f"{c['swings']['zero_crossing']['head_speed_mps']:.2f} m/s at the zero crossing "
                     f"{_ms(c['swings']['zero_crossing']['release_time_s'])})")
    v = combine(per_case)
    claims.append(Claim(
        "release_timing", "Releasing at the zero crossing maximises Hv; releasing 20 ms earlier or later lowers Hv clearly.",
        "; ".join(texts), v,
        f"both +-20 ms releases lower Hv by >= {C['clearly_lower_rel']:.0%}, in the base case and in the posture-meeting "
        "swing (both: holds; one side or one case: partly)",
        "" if v == HOLDS else
        f"Hv depends strongly on the release time (Fig. 4, lower panels) but the first zero crossing is not near its "
        f"maximum. At the zero crossing the shaft is straight, so it holds almost no strain energy "
        f"({eb['strain_energy_at_release_j']:.1e} J base, {ep['strain_energy_at_release_j']:.1e} J posture swing); the "
        f"most it stores while the wrist is locked is {eb['max_strain_energy_locked_j']:.1f} J and "
        f"{ep['max_strain_energy_locked_j']:.1f} J, {share_b:.0f} % and {share_p:.0f} % of the kinetic energy at "
        "impact: the elastic energy the release can exploit is small beside the swing's, and the zero-crossing "
        "release does not sit at the Hv maximum in this model", "fig04"))

    # 4-6. rigid shaft
    rb, rp = f5["cases"]["base"], f5["cases"]["posture"]
    flags = [c["rigid_over_flexible"] <= 1.0 - C["much_lower_rel"] for c in (rb, rp)]
    v = _count_verdict(flags)
    claims.append(Claim(
        "rigid_lower_hv", "A rigid shaft with the same torque and release time gives a much lower Hv.",
        "; ".join(f"{n}: flexible {c['swings']['flexible']['head_speed_mps']:.2f} m/s, rigid "
                  f"{c['swings']['rigid']['head_speed_mps']:.2f} m/s (ratio {c['rigid_over_flexible']:.3f})"
                  for n, c in (("base", rb), ("posture", rp))), v,
        f"rigid Hv <= {1 - C['much_lower_rel']:.2f} x flexible Hv in both cases (one case: partly)",
        "" if v == HOLDS else
        f"the paper's result needs the shaft's elasticity to supply a large share of the energy (a rigid club needing "
        f"1.5 x the torque); in the model the shaft stores at most {eb['max_strain_energy_locked_j']:.1f} J (base) and "
        f"{ep['max_strain_energy_locked_j']:.1f} J (posture swing) while the wrist is locked, "
        f"{share_b:.0f} % and {share_p:.0f} % of the kinetic energy at "
        "impact, and is straight again at the release, so elasticity has little to give; the rigid club, released at "
        "the same time, is faster", "fig05"))
    tms = [c["matching"]["tmax_nm"] for c in (rb, rp)]
    flags = [abs(t - PAPER_RIGID_TMAX_NM) <= C["rigid_torque_rel"] * PAPER_RIGID_TMAX_NM for t in tms]
    v = _count_verdict(flags)
    claims.append(Claim(
        "rigid_torque_150", "Matching the flexible shaft's Hv with a rigid shaft takes about 150 N m instead of 100 N m.",
        "; ".join(f"{n}: rigid Tmax {c['matching']['tmax_nm']:.1f} N m matches "
                  f"{c['swings']['flexible']['head_speed_mps']:.2f} m/s ({c['matching']['direction']} from 100 N m)"
                  for n, c in (("base", rb), ("posture", rp))), v,
        f"matching Tmax within {C['rigid_torque_rel']:.0%} of 150 N m in both cases (one: partly)",
        "" if v == HOLDS else "the rigid shaft is already as fast or faster at 100 N m (claim rigid_lower_hv), so "
        "matching needs less torque, not more", "fig05"))
    leads = rb["rigid_arm_leads"] + rp["rigid_arm_leads"]
    v = _count_verdict(leads)
    claims.append(Claim(
        "rigid_arm_leads", "With a rigid shaft the arm always leads the club at impact (theta1 > theta2).",
        "; ".join(f"{n} {k}: theta1 - theta2 = {s['theta1_impact_rad'] - s['theta2_impact_rad']:+.3f} rad"
                  for n, c in (("base", rb), ("posture", rp)) for k, s in c["swings"].items() if k.startswith("rigid")),
        v, "theta1 > theta2 at impact in every rigid swing (same torque and matched torque, both cases); some: partly",
        "" if v == HOLDS else
        f"in the base case the 100 N m pulse ends at {_ms(rb['torque']['tu_s'])} and impact comes only at "
        f"{_ms(rb['swings']['rigid']['impact_time_s'])}: the released rigid club overtakes the coasting arm before "
        "impact; with the matched (lower) torque, and in the posture-meeting swing whose pulse lasts until impact, "
        "the arm leads", "fig05"))

    # 7. linear Hv(Tmax)
    r2 = {ei: d["hv_vs_tmax_fit"]["r_squared"] if d["hv_vs_tmax_fit"] else math.nan for ei, d in f7["per_ei"].items()}
    v = _count_verdict([x >= C["linear_r2"] for x in r2.values()])
    claims.append(Claim(
        "hv_linear_tmax", "Hv is linear in Tmax for each EI (70, 90, 110), the posture condition met.",
        "; ".join(f"EI {ei}: R^2 {x:.4f} ({f7['per_ei'][ei]['fit_points']} points, slope "
                  f"{f7['per_ei'][ei]['hv_vs_tmax_fit']['slope']:.3f} m/s per N m)" for ei, x in r2.items()), v,
        f"R^2 >= {C['linear_r2']} of Hv = a Tmax + b on the planner's fit points (first rising stretch, Hv in 32-43 m/s), "
        "for every EI (some: partly)",
        "" if v == HOLDS else
        "R^2 below 0.98 for EI " + ", ".join(ei for ei, x in r2.items() if not x >= C["linear_r2"])
        + ": the posture curve is bent over 32-43 m/s, its slope falling towards the top of its first rising stretch "
        "(Fig. 7), after which it turns over and jumps to another Tu branch", "fig07"))

    # 8. stiffer shaft shifts up
    eis = sorted(f7["per_ei"], key=float)
    peaks = [f7["per_ei"][e]["stretch_peak_hv_mps"] for e in eis]
    ptm = [f7["per_ei"][e]["stretch_peak_tmax_nm"] for e in eis]
    flags = [all(b > a for a, b in zip(peaks, peaks[1:])), all(b > a for a, b in zip(ptm, ptm[1:]))]
    v = _count_verdict(flags)
    claims.append(Claim(
        "stiffer_shifts_up", "A stiffer shaft shifts the reachable Hv and Tmax ranges up (fast swingers suit stiff shafts).",
        "; ".join(f"EI {e}: Hv up to {h:.2f} m/s at Tmax {t:.0f} N m" for e, h, t in zip(eis, peaks, ptm)), v,
        "the top of the first rising stretch of the posture curve (its Hv and its Tmax) rises strictly with EI "
        "(one of the two: partly)", "" if v == HOLDS else "see the figure: the range ends do not rise together", "fig07"))

    # 9. Ic little effect on Tmax
    sp = f8["tmax_spread"]
    ic_reason = "the three fitted lines have no common speed range"
    if sp is None:
        v, model = NOT, "the three Ic have no common speed range on their fitted lines"
    else:
        s = sp["max_relative_spread"]
        v = HOLDS if s <= C["ic_spread_holds_rel"] else PARTLY if s <= C["ic_spread_partly_rel"] else NOT
        mid = len(sp["speeds_mps"]) // 2
        model = (f"Tmax for {sp['speeds_mps'][mid]:.1f} m/s: " + ", ".join(
            f"Ic {ic} -> {tm[mid]:.1f} N m" for ic, tm in zip(f8["per_ic"], sp["tmax_nm"]))
            + f"; largest spread {100 * s:.1f} % over {sp['common_range_mps'][0]:.1f}-{sp['common_range_mps'][1]:.1f} m/s")
        ics = [float(k) for k in f8["per_ic"]]
        growth = sp["tmax_nm"][-1][mid] / sp["tmax_nm"][0][mid]
        ic_reason = (f"the Tmax needed grows with Ic: from Ic {min(ics):g} to {max(ics):g} kg m^2 "
                     f"(x {max(ics) / min(ics):.2f}) the Tmax for {sp['speeds_mps'][mid]:.1f} m/s grows x {growth:.2f}: "
                     "a heavier club needs more shoulder work for the same head speed")
    claims.append(Claim(
        "ic_little_effect", "The club's moment of inertia Ic has little effect on Tmax (EI 70).", model, v,
        f"(max - min)/mean of the Tmax the three Ic need at a common Hv <= {C['ic_spread_holds_rel']:.0%} holds, "
        f"<= {C['ic_spread_partly_rel']:.0%} partly",
        "" if v == HOLDS else ic_reason, "fig08"))

    # 10. theta_im sensitive to Tu
    per = f9["per_ei"]
    vs, texts = [], []
    for ei, d in per.items():
        if "tu_change_for_tolerance_rel" not in d:
            vs.append(NOT)
            texts.append(f"EI {ei}: no posture root in the sweep")
            continue
        r = d["tu_change_for_tolerance_rel"]
        vs.append(HOLDS if r <= C["theta_sensitive_holds_rel"] else PARTLY if r <= C["theta_sensitive_partly_rel"] else NOT)
        texts.append(f"EI {ei}: d theta_im/d Tu = {d['slope_rad_per_s'] * 1e-3:.4f} rad/ms at Tu {_ms(d['posture_tu_s'])}; "
                     f"0.04 rad per {_ms(d['tu_change_for_tolerance_s'])} ({100 * r:.1f} % of Tu)")
    v = combine(vs)
    claims.append(Claim(
        "theta_im_sensitive", "theta_im changes strongly with small changes of Tu (Tmax 100 N m).",
        "; ".join(texts) + "; at the paper's Tu 116 ms theta_im is "
        + ", ".join(f"{d['theta_im_at_paper_tu_rad']:.2f}" for d in per.values()) + " rad", v,
        f"the Tu change that moves theta_im by the paper's tolerance 0.04 rad is <= {C['theta_sensitive_holds_rel']:.0%} "
        f"of Tu (holds) or <= {C['theta_sensitive_partly_rel']:.0%} (partly), at the posture root of each EI",
        "" if v == HOLDS else
        "theta_im changes smoothly with Tu, by " + ", ".join(f"{abs(d['slope_rad_per_s']) * 1e-3:.4f}" for d in per.values()
                                                               if "slope_rad_per_s" in d)
        + " rad per ms: sensitive (a few ms of Tu move it by the paper's 0.04 rad tolerance) but, for some EI, not "
        "within 2 % of Tu", "fig09"))

    # 11. Hv linear in Tu with a very small slope
    per = f10["per_ic"]
    vs, texts = [], []
    for ic, d in per.items():
        fit = d.get("window_fit")
        if not fit:
            vs.append(NOT)
            texts.append(f"Ic {ic}: no posture root in the sweep")
            continue
        lin = fit["r_squared"] >= C["linear_r2"]
        small = abs(d["elasticity"]) <= C["small_slope_elasticity"]
        vs.append(HOLDS if lin and small else PARTLY if lin or small else NOT)
        t = (f"Ic {ic}: slope {fit['slope'] * 1e-3:.4f} m/s per ms, R^2 {fit['r_squared']:.4f} within +-30 ms of Tu "
             f"{_ms(d['posture_tu_s'])}, elasticity {d['elasticity']:.2f}")
        if "posture_curve_tu_change_rel" in d:
            t += (f"; along the posture curve Tu = {d['posture_curve_tu_line']['slope'] * 1e3:.1f} ms per m/s "
                  f"(R^2 {d['posture_curve_tu_line']['r_squared']:.3f}), Tu changes "
                  f"{100 * d['posture_curve_tu_change_rel']:.0f} % over 33-42 m/s")
        texts.append(t)
    v = combine(vs)
    els = [d["elasticity"] for d in per.values() if "elasticity" in d]
    mean_el = float(np.mean(els)) if els else math.nan
    claims.append(Claim(
        "hv_linear_tu", "Hv is linear in Tu with a very small slope (EI 70, Tmax 100 N m, three Ic).",
        "; ".join(texts), v,
        f"at Tmax 100 N m, within +-30 ms of the posture root: R^2 >= {C['linear_r2']} (linear) and elasticity "
        f"(Tu/Hv) dHv/dTu <= {C['small_slope_elasticity']} (very small); both: holds, one: partly. The posture-curve "
        f"reading (Tu changing <= {C['small_tu_change_rel']:.0%} over 33-42 m/s) is reported, not scored",
        "" if v == HOLDS else
        "Hv is close to linear in Tu near the posture root, but the slope is not small: elasticity "
        + ", ".join(f"{d['elasticity']:.2f}" for d in per.values() if "elasticity" in d)
        + f" (1 % more Tu, about {mean_el:.2f} % more Hv), because a longer pulse lets the shoulder do more work "
        "(energy budget: "
        f"{eb['shoulder_work_total_j']:.0f} J with Tu 116 ms, {ep['shoulder_work_total_j']:.0f} J with Tu "
        f"{_ms(post['torque']['tu_s'])}, both at 100 N m). Along the posture curve (the planner's Tu(Hv) line) Tu "
        "changes by " + ", ".join(f"{100 * d['posture_curve_tu_change_rel']:.0f} %" for d in per.values()
                                  if "posture_curve_tu_change_rel" in d) + " over 33-42 m/s, not little either", "fig10"))

    # 12. planner within +-3 %
    m = f11["methods"]["paper"]
    n_planned = m["n"] - m["n_planning_error"]
    if m["n_planning_error"] == 0 and m["n_within_band"] == m["n"] and m["n_ok"] == m["n"]:
        v = HOLDS
    elif n_planned > 0 and m["n_within_band"] == n_planned:
        v = PARTLY
    else:
        v = NOT
    ex = f11["methods"]["exact"]
    claims.append(Claim(
        "planner_3pct", "The paper's planner keeps e_hv within +-3 % over 33-42 m/s at EI 100 N m^2.",
        f"paper's method: max |e_hv| {m['max_abs_e_hv_percent']:.2f} %, {m['n_within_band']}/{m['n']} within +-3 %, "
        f"{m['n_posture_not_met']} posture_not_met, {m['n_planning_error']} planning errors; Tmax "
        f"{m['tmax_range_nm'][0]:.0f}-{m['tmax_range_nm'][1]:.0f} N m, Tu {_ms(m['tu_range_s'][0])}-{_ms(m['tu_range_s'][1])}"
        f"; exact method: max |e_hv| {ex['max_abs_e_hv_percent']:.3f} %" if m["tu_range_s"] else
        f"paper's method: {m['n_planning_error']} planning errors", v,
        "every commanded speed planned with |e_hv| <= 3 % and the posture met (status ok): holds; all planned "
        "within 3 % but some posture_not_met or some not planned: partly; any planned speed outside 3 %: does not hold",
        "" if v == HOLDS else "see Fig. 11", "fig11"))

    # 13. planned 35 m/s swing meets the posture
    pl = f12["plan"]
    err = pl["theta_im_error_rad"] if pl["theta_im_error_rad"] is not None else math.nan
    ok = abs(err) <= C["posture_tol_rad"] and abs(pl["e_hv_percent"]) <= PAPER_E_HV_BAND_PERCENT
    v = HOLDS if ok else NOT
    claims.append(Claim(
        "planned_35_posture", "The planned 35 m/s swing meets the impact posture (Fig. 12).",
        f"exact plan: Tmax {pl['tmax_nm']:.1f} N m, Tu {_ms(pl['tu_s'])}, Hv {pl['head_speed_mps']:.3f} m/s "
        f"(e_hv {pl['e_hv_percent']:+.3f} %), theta_im error {err:+.1e} rad, release {_ms(pl['release_time_s'])}, "
        f"impact {_ms(pl['impact_time_s'])}", v,
        f"|theta_im - 3 pi/2| <= {C['posture_tol_rad']} rad and |e_hv| <= 3 %",
        "" if v == HOLDS else "the planner did not meet the posture", "fig12"))
    assert tuple(c.id for c in claims) == CLAIM_IDS
    return claims


def headline(figs: Mapping[str, FigureData], claims: Sequence[Claim]) -> dict[str, Any]:
    """The headline numbers for summary.json."""
    f4, f5 = figs["fig04"].meta["cases"], figs["fig05"].meta["cases"]
    out: dict[str, Any] = {
        "base_case": {**f4["base"]["swings"]["zero_crossing"], "energy": f4["base"]["energy"],
                      "hv_early_mps": f4["base"]["swings"]["early"]["head_speed_mps"],
                      "hv_late_mps": f4["base"]["swings"]["late"]["head_speed_mps"],
                      "best_fixed_release_s": f4["base"]["best_fixed_release_s"]},
        "posture_swing_tmax100": {**f4["posture"]["swings"]["zero_crossing"], "energy": f4["posture"]["energy"],
                                  "hv_early_mps": f4["posture"]["swings"]["early"]["head_speed_mps"],
                                  "hv_late_mps": f4["posture"]["swings"]["late"]["head_speed_mps"],
                                  "best_fixed_release_s": f4["posture"]["best_fixed_release_s"]},
        "rigid": {c: {"rigid_hv_mps": m["swings"]["rigid"]["head_speed_mps"],
                      "flexible_hv_mps": m["swings"]["flexible"]["head_speed_mps"],
                      "matching_tmax_nm": m["matching"]["tmax_nm"], "rigid_arm_leads": m["rigid_arm_leads"]}
                  for c, m in f5.items()},
        "fig07_fits": {ei: d["hv_vs_tmax_fit"] for ei, d in figs["fig07"].meta["per_ei"].items()},
        "fig07_peaks": {ei: [d["stretch_peak_hv_mps"], d["stretch_peak_tmax_nm"]]
                        for ei, d in figs["fig07"].meta["per_ei"].items()},
        "fig08_fits": {ic: d["hv_vs_tmax_fit"] for ic, d in figs["fig08"].meta["per_ic"].items()},
        "fig08_tmax_spread": figs["fig08"].meta["tmax_spread"],
        "fig09": figs["fig09"].meta["per_ei"],
        "fig10": {ic: {k: d.get(k) for k in ("posture_tu_s", "posture_hv_mps", "window_fit", "elasticity",
                                             "posture_curve_tu_line", "posture_curve_tu_change_rel")}
                  for ic, d in figs["fig10"].meta["per_ic"].items()},
        "fig11": figs["fig11"].meta["methods"],
        "fig12_plan": figs["fig12"].meta["plan"],
        "claims": {c.id: c.verdict for c in claims},
    }
    return out
