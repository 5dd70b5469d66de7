"""The paper's claims, one function each, scored against the model's figures.

Each claim is a function of the assembled figures (:class:`~flexswing.study.base.FigureData`
by name) registered with :func:`claim`, which records its id, the figure it rests on and what
the paper says; the function returns a :class:`Finding`: what the model gives (numbers), the
verdict, the criterion and, where it does not hold, the reason. Every verdict is computed
from the data with the thresholds in :data:`CRITERIA`. Adding a claim is one function here;
the claims table lists them in the order they are defined.

A claim rests only on swings a claim may be scored on (``scored`` in the pieces' validity
facts, :func:`flexswing.study.base.scored`: on a model other than the paper's linear one,
those within its validated range): it leaves out the cases whose swings are beyond the model
or diverged, naming them (:func:`scored_cases`), or raises :class:`NotScored` with the reason
when nothing is left, or when its figure is a bound of the search (a posture curve still
rising at the planner's largest Tmax) rather than a finding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from .base import FigureData, num_text
from .paper import (PAPER_BASE_RELEASE_S, PAPER_BASE_TU_S, PAPER_E_HV_BAND_PERCENT, PAPER_RELEASE_OFFSET_S,
                    PAPER_RIGID_TMAX_NM, PAPER_SPEED_RANGE_MPS, PAPER_THETA_TOLERANCE_RAD, PAPER_TMAX_NM,
                    POSTURE_ANGLE_RAD)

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
C = CRITERIA

Figures = Mapping[str, FigureData]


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
    evidence: str = ""   # one line: the numbers that decide the verdict (``model`` has them all)


@dataclass(frozen=True)
class Finding:
    """What a claim's function finds: the model's numbers, the verdict, its criterion and reason,
    and ``evidence``, one line with the numbers that decide the verdict."""

    model: str
    verdict: str
    criterion: str
    reason: str = ""
    evidence: str = ""


@dataclass(frozen=True)
class ClaimCheck:
    """A registered claim: its id, the figure it rests on, what the paper says, and its function."""

    id: str
    figure: str
    paper: str
    check: Callable[[Figures], Finding]

    def evaluate(self, figs: Figures) -> Claim:
        f = self.check(figs)
        return Claim(self.id, self.paper, f.model, f.verdict, f.criterion, f.reason if f.verdict != HOLDS else "",
                     self.figure, f.evidence)


CLAIMS: list[ClaimCheck] = []


def claim(id: str, figure: str, paper: str) -> Callable[[Callable[[Figures], Finding]], Callable[[Figures], Finding]]:
    """Register the decorated function as the check of claim ``id`` (what the ``paper`` says, shown in ``figure``)."""
    def register(check: Callable[[Figures], Finding]) -> Callable[[Figures], Finding]:
        if any(c.id == id for c in CLAIMS):
            raise ValueError(f"claim {id!r} is registered twice")
        CLAIMS.append(ClaimCheck(id, figure, paper, check))
        return check
    return register


# --- verdicts and formats -------------------------------------------------------------------
def combine(verdicts: Sequence[str]) -> str:
    """All hold: holds; none holds and none partly: does not hold; otherwise partly."""
    if verdicts and all(v == HOLDS for v in verdicts):
        return HOLDS
    if not verdicts or all(v == NOT for v in verdicts):
        return NOT
    return PARTLY


def count_verdict(flags: Sequence[bool]) -> str:
    """All true: holds; none: does not hold; some: partly."""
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


def _ms_g(t: float) -> str:
    """A round time as written in the paper: 0.116 -> "116 ms"."""
    return f"{t * 1e3:g} ms"


_SPEEDS = f"{PAPER_SPEED_RANGE_MPS[0]:g}-{PAPER_SPEED_RANGE_MPS[1]:g} m/s"
_BAND = f"{PAPER_E_HV_BAND_PERCENT:g} %"
_TOL = f"{PAPER_THETA_TOLERANCE_RAD:g} rad"
_OFFSET = _ms_g(PAPER_RELEASE_OFFSET_S)


@dataclass(frozen=True)
class CriterionText:
    """What a criterion of :data:`CRITERIA` means, for the report: a name, the unit its value is
    shown in (``scale`` times the value in CRITERIA: fractions are shown in %), and one line."""

    name: str
    unit: str
    scale: float
    meaning: str

    def value_text(self, value: float) -> str:
        return f"{value * self.scale:g}" + (" (dimensionless)" if self.unit == "-" else f" {self.unit}")


_PCT = ("%", 100.0)
# every key of CRITERIA, in its order: the report's criteria table (a test checks that none is missing)
CRITERIA_TEXT: Mapping[str, CriterionText] = {
    "release_time_holds_rel": CriterionText(
        "release time, holds within", *_PCT,
        f"the first zero crossing within this of the paper's {_ms_g(PAPER_BASE_RELEASE_S)}: base_release_time holds"),
    "release_time_partly_rel": CriterionText(
        "release time, partly within", *_PCT, "within this (but not the above): base_release_time holds partly"),
    "posture_tol_rad": CriterionText(
        "posture tolerance", "rad", 1.0,
        "|theta_im - 3 pi/2| at most this: the impact posture is met (the paper's tolerance)"),
    "clearly_lower_rel": CriterionText(
        "\"clearly lower\" head speed", *_PCT,
        f"a release {_OFFSET} earlier or later lowers Hv by at least this (release_timing)"),
    "much_lower_rel": CriterionText(
        "\"much lower\" rigid head speed", *_PCT,
        "the rigid shaft's Hv at least this far below the flexible shaft's (rigid_lower_hv)"),
    "rigid_torque_rel": CriterionText(
        "rigid matching torque, within", *_PCT,
        f"the rigid Tmax that matches the flexible Hv within this of the paper's {PAPER_RIGID_TMAX_NM:g} N m"),
    "linear_r2": CriterionText(
        "\"linear\": smallest R^2", "-", 1.0, "a least-squares line fits the points with R^2 at least this"),
    "ic_spread_holds_rel": CriterionText(
        "effect of Ic on Tmax, holds within", *_PCT,
        "(max - min) / mean of the Tmax the three Ic need at a common Hv at most this: ic_little_effect holds"),
    "ic_spread_partly_rel": CriterionText(
        "effect of Ic on Tmax, partly within", *_PCT, "at most this (but not the above): holds partly"),
    "theta_sensitive_holds_rel": CriterionText(
        "theta_im sensitivity, holds within", "% of Tu", 100.0,
        f"the Tu change that moves theta_im by {_TOL} at most this share of Tu: theta_im_sensitive holds"),
    "theta_sensitive_partly_rel": CriterionText(
        "theta_im sensitivity, partly within", "% of Tu", 100.0, "at most this (but not the above): holds partly"),
    "small_slope_elasticity": CriterionText(
        "\"very small slope\": largest elasticity", "-", 1.0,
        "(Tu / Hv) dHv/dTu at most this: 1 % more Tu gives at most 0.1 % more Hv (hv_linear_tu)"),
    "small_tu_change_rel": CriterionText(
        "\"little change\" of Tu along the posture curve", *_PCT,
        f"Tu changes by at most this over {_SPEEDS} (reported with hv_linear_tu, not scored)"),
    "e_hv_band_percent": CriterionText(
        "planner's head-speed band", "%", 1.0,
        "|e_hv| = 100 |Hv - Hvs| / Hvs at most this (planner_3pct, planned_35_posture)"),
}
if list(CRITERIA_TEXT) != list(CRITERIA):
    raise ValueError("CRITERIA_TEXT must describe every criterion of CRITERIA, in its order")


class NotScored(Exception):
    """A claim with no swing within the model's validated range to rest on, or whose only figure is the planner's
    search bound: it is not scored (the stiffened section shows it as not evaluated, this message its reason)."""


_SWING_WORDS = {"zero_crossing": "zero-crossing release", "early": f"release {_OFFSET} earlier",
                "late": f"release {_OFFSET} later", "flexible": "flexible shaft's"}


def swing_word(facts: Mapping) -> str:
    """A swing's validity in words, its largest tip deflection with it: "beyond the model (tip deflection 24 % of the
    shaft)", "diverged"."""
    d = facts.get("max_tip_deflection_fraction")
    tip = f" (tip deflection {100 * d:.0f} % of the shaft)" if isinstance(d, (int, float)) and math.isfinite(d) else ""
    return f"{facts.get('validity', 'not scored')}{tip}"


def scored_cases(cases: Mapping[str, Mapping], keys: Sequence[str]) -> tuple[list[tuple[str, Mapping]], list[str]]:
    """The cases (name, case) whose swings ``keys`` may all be scored (``scored`` in their facts), and one line per
    case left out saying which of its swings left the model's validated range or diverged. None left: NotScored."""
    kept, left_out = [], []
    for name, c in cases.items():
        bad = [k for k in keys if not c["swings"][k].get("scored", True)]
        if bad:
            left_out.append(f"{name} left out: the " + ", the ".join(
                f"{_SWING_WORDS.get(k, k)} swing {swing_word(c['swings'][k])}" for k in bad))
        else:
            kept.append((name, c))
    if not kept:
        raise NotScored("every swing it rests on left the model's validated range or diverged: " + "; ".join(left_out))
    return kept, left_out


def require_scored(cases: Mapping[str, Mapping], keys: Sequence[str]) -> None:
    """NotScored unless every swing ``keys`` of every case may be scored (a claim resting on each of them)."""
    kept, left_out = scored_cases(cases, keys)
    if left_out:
        raise NotScored("a swing it rests on left the model's validated range or diverged: " + "; ".join(left_out))


def _with_left_out(text: str, left_out: Sequence[str]) -> str:
    return "; ".join([text, *left_out]) if left_out else text


def _release_cases(figs: Figures) -> tuple[dict, dict]:
    """The base case and the posture-meeting swing of Fig. 4."""
    cases = figs["fig04"].meta["cases"]
    return cases["base"], cases["posture"]


def _locked_strain_shares(figs: Figures) -> tuple[float, float]:
    """The most strain energy stored while the wrist is locked, in % of the kinetic energy at impact (base, posture)."""
    return tuple(100 * c["energy"]["max_strain_energy_locked_j"] / c["energy"]["kinetic_energy_at_impact_j"]
                 for c in _release_cases(figs))


def _fit_window(figs: Figures) -> str:
    return f"+-{_ms_g(figs['fig10'].meta['half_window_s'])}"


# --- the claims -----------------------------------------------------------------------------
@claim("base_release_time", "fig04b",
       f"Base case (Tmax {PAPER_TMAX_NM:g} N m, Tu {_ms_g(PAPER_BASE_TU_S)}, EI 80): the release reference time is "
       f"{_ms_g(PAPER_BASE_RELEASE_S)}.")
def base_release_time(figs: Figures) -> Finding:
    """The first zero crossing of the tip deflection against the paper's release time."""
    base, _ = _release_cases(figs)
    require_scored({"base": base}, ("zero_crossing",))
    tr = base["swings"]["zero_crossing"]["release_time_s"]
    paper = _ms_g(PAPER_BASE_RELEASE_S)
    rel = abs(tr - PAPER_BASE_RELEASE_S) / PAPER_BASE_RELEASE_S
    v = HOLDS if rel <= C["release_time_holds_rel"] else PARTLY if rel <= C["release_time_partly_rel"] else NOT
    return Finding(
        f"first zero crossing of the tip deflection at {_ms(tr)} ({_pct((tr - PAPER_BASE_RELEASE_S) / PAPER_BASE_RELEASE_S)} "
        f"from {paper}); of the head-centre deflection at {_ms(base['head_signal_release_time_s'])}",
        v, f"|t - {paper}| <= {C['release_time_holds_rel']:.0%} of {paper} holds, <= {C['release_time_partly_rel']:.0%} partly",
        "the first zero crossing depends on the shaft's frequencies "
        f"({', '.join(f'{f:.2f}' for f in base['natural_frequencies_hz'])} Hz) and the start state, which the paper "
        "does not fully state",
        f"release at {_ms(tr)}, {_pct((tr - PAPER_BASE_RELEASE_S) / PAPER_BASE_RELEASE_S)} from the paper's {paper}")


@claim("base_posture", "fig04",
       f"The posture condition theta_im = 3 pi/2 holds in the base case (release at {_ms_g(PAPER_BASE_RELEASE_S)}).")
def base_posture(figs: Figures) -> Finding:
    """theta_im of the base case against 3 pi/2, with the energy budget as the reason."""
    base, post = _release_cases(figs)
    require_scored({"base": base, "posture": post}, ("zero_crossing",))   # the verdict's swing and the numbers quoted
    eb, ep = base["energy"], post["energy"]
    th = base["swings"]["zero_crossing"]["theta_im_rad"]
    err = th - POSTURE_ANGLE_RAD
    v = HOLDS if abs(err) <= C["posture_tol_rad"] else NOT
    return Finding(
        f"theta_im = {th:.3f} rad ({math.degrees(th):.1f} deg), {err:+.3f} rad from 3 pi/2; Hv "
        f"{base['swings']['zero_crossing']['head_speed_mps']:.2f} m/s. At Tmax {post['torque']['tmax_nm']:g} N m the "
        f"posture needs Tu = {_ms(post['torque']['tu_s'])} (Hv {post['swings']['zero_crossing']['head_speed_mps']:.2f} m/s)",
        v, f"|theta_im - 3 pi/2| <= {C['posture_tol_rad']} rad (the paper's tolerance)",
        f"energy budget: by Tu = {_ms_g(base['torque']['tu_s'])} the shoulder has done {eb['shoulder_work_by_tu_j']:.1f} J "
        f"(the arm turned {eb['arm_turn_by_tu_rad']:.2f} rad) and gravity gives {eb['gravity_energy_released_j']:.1f} J "
        f"up to impact, {eb['kinetic_energy_at_impact_j']:.1f} J of kinetic energy at impact: the short pulse leaves "
        f"the arm slow and the released club catches up with it at theta1 = {th:.2f} rad, long before the arm points "
        f"down. A {base['club']['head_mass_kg']:g} kg head at 35 m/s alone holds {eb['head_energy_at_35_mps_j']:.0f} J; "
        f"the posture-meeting swing at Tmax {post['torque']['tmax_nm']:g} N m needs Tu {_ms(post['torque']['tu_s'])} "
        f"and {ep['shoulder_work_total_j']:.0f} J of shoulder work",
        f"theta_im {th:.3f} rad, {err:+.3f} rad from 3 pi/2 (tolerance +-{C['posture_tol_rad']:g} rad)")


@claim("release_timing", "fig04",
       f"Releasing at the zero crossing maximises Hv; releasing {_OFFSET} earlier or later lowers Hv clearly.")
def release_timing(figs: Figures) -> Finding:
    """Both fixed releases either side of the zero crossing must lower Hv, in both cases (those within the model)."""
    base, post = _release_cases(figs)
    shares = dict(zip(("base", "posture"), _locked_strain_shares(figs)))
    kept, left_out = scored_cases({"base": base, "posture": post}, ("zero_crossing", "early", "late"))
    labels = {"base": "base", "posture": "posture swing"}
    per_case, texts = [], []
    for name, c in kept:
        lower = [c[k] <= -C["clearly_lower_rel"] for k in ("hv_change_early_rel", "hv_change_late_rel")]
        per_case.append(count_verdict(lower))
        texts.append(f"{name}: -{_OFFSET} {_pct(c['hv_change_early_rel'])}, +{_OFFSET} {_pct(c['hv_change_late_rel'])}; "
                     f"best fixed release {_ms(c['best_fixed_release_s'])} ({c['best_fixed_release_hv_mps']:.2f} m/s vs "
                     f"{c['swings']['zero_crossing']['head_speed_mps']:.2f} m/s at the zero crossing "
                     f"{_ms(c['swings']['zero_crossing']['release_time_s'])})")
    return Finding(
        _with_left_out("; ".join(texts), left_out), combine(per_case),
        f"both +-{_OFFSET} releases lower Hv by >= {C['clearly_lower_rel']:.0%}, in the base case and in the "
        "posture-meeting swing (both: holds; one side or one case: partly)",
        f"Hv depends strongly on the release time (Fig. 4, lower panels) but the first zero crossing is not near its "
        f"maximum. At the zero crossing the shaft is straight, so it holds almost no strain energy ("
        + ", ".join(f"{c['energy']['strain_energy_at_release_j']:.1e} J {labels[n]}" for n, c in kept) + "); the "
        "most it stores while the wrist is locked is "
        + " and ".join(f"{c['energy']['max_strain_energy_locked_j']:.1f} J" for _, c in kept) + ", "
        + " and ".join(f"{shares[n]:.0f} %" for n, _ in kept) + " of the kinetic energy at "
        "impact: the elastic energy the release can exploit is small beside the swing's, and the zero-crossing "
        "release does not sit at the Hv maximum in this model",
        f"Hv change for a release {_OFFSET} earlier / later: " + "; ".join(
            [f"{n} {_pct(c['hv_change_early_rel'])} / {_pct(c['hv_change_late_rel'])}" for n, c in kept]
            + [f"{n} left out" for n in ("base", "posture") if n not in dict(kept)]))


def _rigid_cases(figs: Figures) -> tuple[dict, dict]:
    cases = figs["fig05"].meta["cases"]
    return cases["base"], cases["posture"]


@claim("rigid_lower_hv", "fig05", "A rigid shaft with the same torque and release time gives a much lower Hv.")
def rigid_lower_hv(figs: Figures) -> Finding:
    """The rigid swing's Hv against the flexible one's, same torque and release time, both cases."""
    rb, rp = _rigid_cases(figs)
    require_scored({"base": rb, "posture": rp}, ("flexible",))
    base, post = _release_cases(figs)
    eb, ep = base["energy"], post["energy"]
    share_b, share_p = _locked_strain_shares(figs)
    flags = [c["rigid_over_flexible"] <= 1.0 - C["much_lower_rel"] for c in (rb, rp)]
    return Finding(
        "; ".join(f"{n}: flexible {c['swings']['flexible']['head_speed_mps']:.2f} m/s, rigid "
                  f"{c['swings']['rigid']['head_speed_mps']:.2f} m/s (ratio {c['rigid_over_flexible']:.3f})"
                  for n, c in (("base", rb), ("posture", rp))), count_verdict(flags),
        f"rigid Hv <= {1 - C['much_lower_rel']:.2f} x flexible Hv in both cases (one case: partly)",
        f"the paper's result needs the shaft's elasticity to supply a large share of the energy (a rigid club needing "
        f"{PAPER_RIGID_TMAX_NM / PAPER_TMAX_NM:g} x the torque); in the model the shaft stores at most "
        f"{eb['max_strain_energy_locked_j']:.1f} J (base) and "
        f"{ep['max_strain_energy_locked_j']:.1f} J (posture swing) while the wrist is locked, "
        f"{share_b:.0f} % and {share_p:.0f} % of the kinetic energy at "
        "impact, and is straight again at the release, so elasticity has little to give; the rigid club, released at "
        "the same time, is faster",
        "rigid / flexible Hv: " + "; ".join(f"{n} {c['rigid_over_flexible']:.3f}" for n, c in (("base", rb), ("posture", rp)))
        + f" (much lower: <= {1 - C['much_lower_rel']:.2f})")


@claim("rigid_torque_150", "fig05",
       f"Matching the flexible shaft's Hv with a rigid shaft takes about {PAPER_RIGID_TMAX_NM:g} N m instead of "
       f"{PAPER_TMAX_NM:g} N m.")
def rigid_torque_150(figs: Figures) -> Finding:
    """The rigid Tmax that matches the flexible Hv against the paper's 150 N m."""
    rb, rp = _rigid_cases(figs)
    require_scored({"base": rb, "posture": rp}, ("flexible",))
    tms = [c["matching"]["tmax_nm"] for c in (rb, rp)]
    flags = [abs(t - PAPER_RIGID_TMAX_NM) <= C["rigid_torque_rel"] * PAPER_RIGID_TMAX_NM for t in tms]
    return Finding(
        "; ".join(f"{n}: rigid Tmax {c['matching']['tmax_nm']:.1f} N m matches "
                  f"{c['swings']['flexible']['head_speed_mps']:.2f} m/s ({c['matching']['direction']} from "
                  f"{c['torque']['tmax_nm']:g} N m)" for n, c in (("base", rb), ("posture", rp))), count_verdict(flags),
        f"matching Tmax within {C['rigid_torque_rel']:.0%} of {PAPER_RIGID_TMAX_NM:g} N m in both cases (one: partly)",
        f"the rigid shaft is already as fast or faster at {rb['torque']['tmax_nm']:g} N m (claim rigid_lower_hv), so "
        "matching needs less torque, not more",
        "matching rigid Tmax: " + "; ".join(f"{n} {t:.0f} N m" for n, t in zip(("base", "posture"), tms))
        + f" (the paper: about {PAPER_RIGID_TMAX_NM:g} N m)")


@claim("rigid_arm_leads", "fig05", "With a rigid shaft the arm always leads the club at impact (theta1 > theta2).")
def rigid_arm_leads(figs: Figures) -> Finding:
    """theta1 > theta2 at impact in every rigid swing (same and matched torque, both cases)."""
    rb, rp = _rigid_cases(figs)
    return Finding(
        "; ".join(f"{n} {k}: theta1 - theta2 = {s['theta1_impact_rad'] - s['theta2_impact_rad']:+.3f} rad"
                  for n, c in (("base", rb), ("posture", rp)) for k, s in c["swings"].items() if k.startswith("rigid")),
        count_verdict(rb["rigid_arm_leads"] + rp["rigid_arm_leads"]),
        "theta1 > theta2 at impact in every rigid swing (same torque and matched torque, both cases); some: partly",
        f"in the base case the {rb['torque']['tmax_nm']:g} N m pulse ends at {_ms(rb['torque']['tu_s'])} and impact "
        f"comes only at {_ms(rb['swings']['rigid']['impact_time_s'])}: the released rigid club overtakes the coasting "
        "arm before impact; with the matched (lower) torque, and in the posture-meeting swing whose pulse lasts until "
        "impact, the arm leads",
        f"the arm leads at impact in {sum(rb['rigid_arm_leads'] + rp['rigid_arm_leads'])} of "
        f"{len(rb['rigid_arm_leads'] + rp['rigid_arm_leads'])} rigid swings")


@claim("hv_linear_tmax", "fig07", "Hv is linear in Tmax for each EI (70, 90, 110), the posture condition met.")
def hv_linear_tmax(figs: Figures) -> Finding:
    """R^2 of the Hv(Tmax) line on the planner's fit points, every EI."""
    per = figs["fig07"].meta["per_ei"]
    lines = {ei: d for ei, d in per.items() if d["hv_vs_tmax_fit"]}
    if not lines:
        raise NotScored("no EI has three fit points within the model's validated range to fit a line to ("
                        + ", ".join(f"EI {ei}: {d['fit_points']}" for ei, d in per.items()) + ")")
    left_out = [f"EI {ei} left out: {d['fit_points']} fit point(s) within the model, too few for a line"
                for ei, d in per.items() if ei not in lines]
    per = lines
    r2 = {ei: d["hv_vs_tmax_fit"]["r_squared"] for ei, d in per.items()}
    lo, hi = next(iter(per.values()))["fit_speed_range_mps"]
    fit_range = f"{lo:g}-{hi:g} m/s"
    return Finding(
        _with_left_out("; ".join(f"EI {ei}: R^2 {x:.4f} ({per[ei]['fit_points']} points, slope "
                                 f"{per[ei]['hv_vs_tmax_fit']['slope']:.3f} m/s per N m)" for ei, x in r2.items()),
                       left_out),
        count_verdict([x >= C["linear_r2"] for x in r2.values()]),
        f"R^2 >= {C['linear_r2']} of Hv = a Tmax + b on the planner's fit points (first rising stretch, Hv in "
        f"{fit_range}), for every EI (some: partly)",
        f"R^2 below {C['linear_r2']} for EI " + ", ".join(ei for ei, x in r2.items() if not x >= C["linear_r2"])
        + f": the posture curve is bent over {fit_range}, its slope falling towards the top of its first rising "
        "stretch (Fig. 7), after which it turns over and jumps to another Tu branch",
        "R^2 of Hv(Tmax): " + ", ".join(f"EI {ei} {x:.4f}" for ei, x in r2.items()) + f" (linear: >= {C['linear_r2']})")


def stretch_top_missing(name: str, d: Mapping) -> str:
    """Why a posture curve's first rising stretch has no top to quote ('' when it has one): Hv still rises at the
    planner's search bound (its largest Tmax, a limit of the search, not of the swing), or where the swings leave the
    model's validated range; either way the last point is a bound, not a finding."""
    if d.get("stretch_peak_at_search_bound"):
        return (f"{name}: Hv still rises at the search bound (Tmax {d['tmax_search_bound_nm']:g} N m, the planner's "
                "largest), so the stretch has no top within the search")
    if d.get("stretch_peak_at_model_edge"):
        first = d["first_beyond_model"]
        return (f"{name}: Hv still rises where the swings leave the model's validated range (the posture point at "
                f"Tmax {first['tmax_nm']:g} N m is {first['validity']}; {d['curve_points_beyond_model']} of "
                f"{d['curve_points']} posture points beyond it" + (
                    f"; beyond it the stretch rises on to the search bound, Tmax {d['tmax_search_bound_nm']:g} N m"
                    if d.get("whole_stretch_reaches_search_bound") else "")
                + "), so the stretch has no top within the model")
    if d.get("stretch_peak_hv_mps") is None or not math.isfinite(d["stretch_peak_hv_mps"]):
        return f"{name}: no first rising stretch within the model"
    return ""


@claim("stiffer_shifts_up", "fig07",
       "A stiffer shaft shifts the reachable Hv and Tmax ranges up (fast swingers suit stiff shafts).")
def stiffer_shifts_up(figs: Figures) -> Finding:
    """The top of the first rising stretch (Hv and Tmax) rises strictly with EI."""
    per = figs["fig07"].meta["per_ei"]
    eis = sorted(per, key=float)
    no_top = [stretch_top_missing(f"EI {e}", per[e]) for e in eis]
    if any(no_top):
        raise NotScored("no top of the first rising stretch to compare: " + "; ".join(t for t in no_top if t))
    peaks = [per[e]["stretch_peak_hv_mps"] for e in eis]
    ptm = [per[e]["stretch_peak_tmax_nm"] for e in eis]
    flags = [all(b > a for a, b in zip(peaks, peaks[1:])), all(b > a for a, b in zip(ptm, ptm[1:]))]
    return Finding(
        "; ".join(f"EI {e}: Hv up to {h:.2f} m/s at Tmax {t:.0f} N m" for e, h, t in zip(eis, peaks, ptm)),
        count_verdict(flags),
        "the top of the first rising stretch of the posture curve (its Hv and its Tmax) rises strictly with EI "
        "(one of the two: partly)", "see the figure: the range ends do not rise together",
        "top of the first rising stretch: " + "; ".join(f"EI {e} {h:.1f} m/s at {t:.0f} N m"
                                                         for e, h, t in zip(eis, peaks, ptm)))


@claim("ic_little_effect", "fig08", "The club's moment of inertia Ic has little effect on Tmax (EI 70).")
def ic_little_effect(figs: Figures) -> Finding:
    """The spread of the Tmax the three Ic need at a common Hv."""
    f8 = figs["fig08"].meta
    beyond = {ic: d["fit_points_beyond_model"] for ic, d in f8["per_ic"].items() if d.get("fit_points_beyond_model")}
    if beyond:
        raise NotScored("the planner's Tmax(Hv) lines rest on posture points beyond the model's validated range ("
                        + ", ".join(f"Ic {ic}: {n} fit point(s)" for ic, n in beyond.items()) + ")")
    sp = f8["tmax_spread"]
    criterion = (f"(max - min)/mean of the Tmax the three Ic need at a common Hv <= {C['ic_spread_holds_rel']:.0%} "
                 f"holds, <= {C['ic_spread_partly_rel']:.0%} partly")
    if sp is None:
        def fit(ic: str, d: dict) -> str:
            rng = d["fit_hv_range_mps"]
            return (f"Ic {ic}: {d['fit_points']} fit point(s)" + (f", Hv {rng[0]:.1f}-{rng[1]:.1f} m/s" if rng else "")
                    + ("" if d["tmax_line"] else ", no Tmax(Hv) line"))
        return Finding("not all three Ic have a fitted Tmax(Hv) line over a common speed range (" + "; ".join(
            fit(ic, d) for ic, d in f8["per_ic"].items()) + ")", NOT, criterion,
            "without a fitted line for each Ic over a common speed range the spread cannot be measured",
            "no common speed range with a Tmax(Hv) line for all three Ic")
    s = sp["max_relative_spread"]
    v = HOLDS if s <= C["ic_spread_holds_rel"] else PARTLY if s <= C["ic_spread_partly_rel"] else NOT
    mid = len(sp["speeds_mps"]) // 2
    model = (f"Tmax for {sp['speeds_mps'][mid]:.1f} m/s: " + ", ".join(
        f"Ic {ic} -> {tm[mid]:.1f} N m" for ic, tm in zip(f8["per_ic"], sp["tmax_nm"]))
        + f"; largest spread {100 * s:.1f} % over {sp['common_range_mps'][0]:.1f}-{sp['common_range_mps'][1]:.1f} m/s")
    ics = [float(k) for k in f8["per_ic"]]
    growth = sp["tmax_nm"][-1][mid] / sp["tmax_nm"][0][mid]
    reason = (f"the Tmax needed grows with Ic: from Ic {min(ics):g} to {max(ics):g} kg m^2 "
              f"(x {max(ics) / min(ics):.2f}) the Tmax for {sp['speeds_mps'][mid]:.1f} m/s grows x {growth:.2f}: "
              "a heavier club needs more shoulder work for the same head speed")
    return Finding(model, v, criterion, reason,
                   f"Tmax spread over the three Ic at a common Hv: up to {100 * s:.1f} % (holds: <= "
                   f"{C['ic_spread_holds_rel']:.0%}, partly: <= {C['ic_spread_partly_rel']:.0%})")


@claim("theta_im_sensitive", "fig09", f"theta_im changes strongly with small changes of Tu (Tmax {PAPER_TMAX_NM:g} N m).")
def theta_im_sensitive(figs: Figures) -> Finding:
    """The Tu change that moves theta_im by the paper's tolerance, relative to Tu, at each EI's posture root."""
    per = figs["fig09"].meta["per_ei"]
    left_out = [f"EI {ei} left out: the swings at its posture root are beyond the model's validated range or diverged"
                for ei, d in per.items() if not d.get("posture_root_scored", True)]
    per = {ei: d for ei, d in per.items() if d.get("posture_root_scored", True)}
    if not per:
        raise NotScored("; ".join(left_out))
    vs, texts = [], []
    for ei, d in per.items():
        if "tu_change_for_tolerance_rel" not in d:
            vs.append(NOT)
            texts.append(f"EI {ei}: no posture root in the sweep")
            continue
        r = d["tu_change_for_tolerance_rel"]
        vs.append(HOLDS if r <= C["theta_sensitive_holds_rel"] else PARTLY if r <= C["theta_sensitive_partly_rel"] else NOT)
        texts.append(f"EI {ei}: d theta_im/d Tu = {d['slope_rad_per_s'] * 1e-3:.4f} rad/ms at Tu {_ms(d['posture_tu_s'])}; "
                     f"{_TOL} per {_ms(d['tu_change_for_tolerance_s'])} ({100 * r:.1f} % of Tu)")
    return Finding(
        _with_left_out("; ".join(texts) + f"; at the paper's Tu {_ms_g(PAPER_BASE_TU_S)} theta_im is "
                       + ", ".join(f"{d['theta_im_at_paper_tu_rad']:.2f}" for d in per.values()) + " rad", left_out),
        combine(vs),
        f"the Tu change that moves theta_im by the paper's tolerance {_TOL} is <= {C['theta_sensitive_holds_rel']:.0%} "
        f"of Tu (holds) or <= {C['theta_sensitive_partly_rel']:.0%} (partly), at the posture root of each EI",
        "theta_im changes smoothly with Tu, by " + ", ".join(f"{abs(d['slope_rad_per_s']) * 1e-3:.4f}" for d in per.values()
                                                               if "slope_rad_per_s" in d)
        + f" rad per ms: sensitive (a few ms of Tu move it by the paper's {_TOL} tolerance) but, for some EI, not "
        f"within {100 * C['theta_sensitive_holds_rel']:g} % of Tu",
        f"Tu change that moves theta_im by {_TOL}: " + ", ".join(
            f"EI {ei} {100 * d['tu_change_for_tolerance_rel']:.1f} %" if "tu_change_for_tolerance_rel" in d
            else f"EI {ei} no root" for ei, d in per.items()) + " of Tu")


@claim("hv_linear_tu", "fig10",
       f"Hv is linear in Tu with a very small slope (EI 70, Tmax {PAPER_TMAX_NM:g} N m, three Ic).")
def hv_linear_tu(figs: Figures) -> Finding:
    """R^2 and elasticity of the Hv(Tu) line near the posture root; the posture-curve reading is reported."""
    f10 = figs["fig10"].meta
    left_out = [f"Ic {ic} left out: {d['window_points_beyond_model']} swing(s) of its fit window beyond the model's "
                "validated range" + (f" and {d['posture_curve_fit_points_beyond_model']} of its posture-curve fit "
                                     "points" if d.get("posture_curve_fit_points_beyond_model") else "")
                for ic, d in f10["per_ic"].items() if d.get("window_points_beyond_model")]
    left_out += [f"Ic {ic} left out: {d['posture_curve_fit_points_beyond_model']} of its posture-curve fit points "
                 "beyond the model's validated range" for ic, d in f10["per_ic"].items()
                 if d.get("posture_curve_fit_points_beyond_model") and not d.get("window_points_beyond_model")]
    per = {ic: d for ic, d in f10["per_ic"].items()
           if not d.get("window_points_beyond_model") and not d.get("posture_curve_fit_points_beyond_model")}
    if not per:
        raise NotScored("; ".join(left_out))
    base, post = _release_cases(figs)
    eb, ep = base["energy"], post["energy"]
    window = _fit_window(figs)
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
        t = (f"Ic {ic}: slope {fit['slope'] * 1e-3:.4f} m/s per ms, R^2 {fit['r_squared']:.4f} within {window} of Tu "
             f"{_ms(d['posture_tu_s'])}, elasticity {d['elasticity']:.2f}")
        if "posture_curve_tu_change_rel" in d:
            t += (f"; along the posture curve Tu = {d['posture_curve_tu_line']['slope'] * 1e3:.1f} ms per m/s "
                  f"(R^2 {d['posture_curve_tu_line']['r_squared']:.3f}), Tu changes "
                  f"{100 * d['posture_curve_tu_change_rel']:.0f} % over {_SPEEDS}")
        texts.append(t)
    els = [d["elasticity"] for d in per.values() if "elasticity" in d]
    mean_el = float(np.mean(els)) if els else math.nan
    return Finding(
        _with_left_out("; ".join(texts), left_out), combine(vs),
        f"at Tmax {f10['tmax_nm']:g} N m, within {window} of the posture root: R^2 >= {C['linear_r2']} (linear) and "
        f"elasticity (Tu/Hv) dHv/dTu <= {C['small_slope_elasticity']} (very small); both: holds, one: partly. The "
        f"posture-curve reading (Tu changing <= {C['small_tu_change_rel']:.0%} over {_SPEEDS}) is reported, not scored",
        "Hv is close to linear in Tu near the posture root, but the slope is not small: elasticity "
        + ", ".join(f"{d['elasticity']:.2f}" for d in per.values() if "elasticity" in d)
        + f" (1 % more Tu, about {mean_el:.2f} % more Hv), because a longer pulse lets the shoulder do more work "
        "(energy budget: "
        f"{eb['shoulder_work_total_j']:.0f} J with Tu {_ms_g(base['torque']['tu_s'])}, {ep['shoulder_work_total_j']:.0f} "
        f"J with Tu {_ms(post['torque']['tu_s'])}, both at {base['torque']['tmax_nm']:g} N m). Along the posture curve "
        "(the planner's Tu(Hv) line) Tu changes by "
        + ", ".join(f"{100 * d['posture_curve_tu_change_rel']:.0f} %" for d in per.values()
                    if "posture_curve_tu_change_rel" in d) + f" over {_SPEEDS}, not little either",
        "near the posture root: " + "; ".join(
            f"Ic {ic} R^2 {d['window_fit']['r_squared']:.3f}, elasticity {d['elasticity']:.2f}"
            if d.get("window_fit") and "elasticity" in d else f"Ic {ic} no root" for ic, d in per.items())
        + f" (very small: <= {C['small_slope_elasticity']:g})")


@claim("planner_3pct", "fig11",
       f"The paper's planner keeps e_hv within +-{_BAND} over {_SPEEDS} at EI 100 N m^2.")
def planner_3pct(figs: Figures) -> Finding:
    """Every speed planned by the paper's method within the band and with the posture met."""
    f11 = figs["fig11"].meta
    m = f11["methods"]["paper"]
    beyond = m.get("n_beyond_model", 0)
    left_out = [f"{beyond} planned swing(s) beyond the model's validated range left out"] if beyond else []
    if beyond and m["n"] == 0:
        raise NotScored(left_out[0] + ": none left")
    n_planned = m["n"] - m["n_planning_error"]
    if m["n_planning_error"] == 0 and m["n_within_band"] == m["n"] and m["n_ok"] == m["n"]:
        v = HOLDS
    elif n_planned > 0 and m["n_within_band"] == n_planned:
        v = PARTLY
    else:
        v = NOT
    ex = f11["methods"]["exact"]
    model = (f"paper's method: max |e_hv| {m['max_abs_e_hv_percent']:.2f} %, {m['n_within_band']}/{m['n']} within "
             f"+-{_BAND}, {m['n_posture_not_met']} posture_not_met, {m['n_planning_error']} planning errors; Tmax "
             f"{m['tmax_range_nm'][0]:.0f}-{m['tmax_range_nm'][1]:.0f} N m, Tu {_ms(m['tu_range_s'][0])}-"
             f"{_ms(m['tu_range_s'][1])}; exact method: max |e_hv| {ex['max_abs_e_hv_percent']:.3f} %"
             if m["tu_range_s"] else f"paper's method: {m['n_planning_error']} planning errors")
    return Finding(
        _with_left_out(model, left_out), v,
        f"every commanded speed planned with |e_hv| <= {_BAND} and the posture met (status ok): holds; all planned "
        f"within {_BAND} but some posture_not_met or some not planned: partly; any planned speed outside {_BAND}: "
        "does not hold", "see Fig. 11",
        f"paper's method: max |e_hv| {num_text(m['max_abs_e_hv_percent'])} %, {m['n_within_band']} of {m['n']} within "
        f"+-{_BAND}, {m['n_posture_not_met']} posture_not_met, {m['n_planning_error']} not planned")


@claim("planned_35_posture", "fig12", "The planned 35 m/s swing meets the impact posture (Fig. 12).")
def planned_35_posture(figs: Figures) -> Finding:
    """The exact plan's theta_im error within the paper's tolerance and its e_hv within the band."""
    pl = figs["fig12"].meta["plan"]
    validity = figs["fig12"].meta.get("plan_validity") or {"scored": True}
    if not validity["scored"]:
        raise NotScored(f"the planned swing is {swing_word(validity)}")
    err = pl["theta_im_error_rad"] if pl["theta_im_error_rad"] is not None else math.nan
    ok = abs(err) <= C["posture_tol_rad"] and abs(pl["e_hv_percent"]) <= PAPER_E_HV_BAND_PERCENT
    return Finding(
        f"exact plan: Tmax {pl['tmax_nm']:.1f} N m, Tu {_ms(pl['tu_s'])}, Hv {pl['head_speed_mps']:.3f} m/s "
        f"(e_hv {pl['e_hv_percent']:+.3f} %), theta_im error {err:+.1e} rad, release {_ms(pl['release_time_s'])}, "
        f"impact {_ms(pl['impact_time_s'])}", HOLDS if ok else NOT,
        f"|theta_im - 3 pi/2| <= {C['posture_tol_rad']} rad and |e_hv| <= {_BAND}", "the planner did not meet the posture",
        f"theta_im error {err:+.1e} rad, e_hv {pl['e_hv_percent']:+.3f} %")


CLAIM_IDS = tuple(c.id for c in CLAIMS)


def evaluate_claims(figs: Figures) -> list[Claim]:
    """The paper's claims (docs/model.md, 'What the paper reports') against the model's numbers, in order."""
    return [c.evaluate(figs) for c in CLAIMS]


__all__ = ["HOLDS", "PARTLY", "NOT", "CRITERIA", "CRITERIA_TEXT", "CriterionText", "Claim", "Finding", "ClaimCheck", "CLAIMS", "CLAIM_IDS", "claim",
           "combine", "count_verdict", "evaluate_claims", "NotScored", "scored_cases", "require_scored", "swing_word",
           "stretch_top_missing"]
