"""Fig. 11: the planner's error e_hv against the commanded speed, the paper's method and the exact one.

Piece ``planner`` (this figure's own): both methods over the grid's speeds for one club.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ... import plot
from flexswing.planning.planner import PlanningError, calibrate, plan
from ..base import Figure, FigureData, Piece, PieceSpec, floats, num_text, rows, scored_flags
from ..clubs import club_by_masses, club_info, make_club
from ..grid import Grid
from ..paper import PAPER_E_HV_BAND_PERCENT, PAPER_THETA_TOLERANCE_RAD
from ..pieces import line_dict, validity_facts

METHODS = ("paper", "exact")


def planner_piece(grid: Grid, club: dict) -> Piece:
    """Fig. 11: e_hv of the paper's and the exact planner over the commanded speeds."""
    c = make_club(club)
    bounds = grid.bounds()
    cal = calibrate(c, te_s=grid.te_s, bounds=bounds, options=grid.options())
    cols = ("commanded_speed [m/s]", "method [-]", "status [-]", "head_speed [m/s]", "e_hv [%]", "tmax [N m]",
            "tu [s]", "theta_im [rad]", "theta_im_error [rad]", "simulations [-]")
    tab = {k: [] for k in cols}
    messages, validity = [], []
    for v in grid.speeds_mps:
        for method in METHODS:
            try:
                p = plan(c, v, method=method, te_s=grid.te_s, bounds=bounds, options=grid.options())
                row = (v, method, p.status, p.head_speed_mps, p.e_hv_percent, p.tmax_nm, p.tu_s, p.theta_im_rad,
                       p.theta_im_error_rad, p.simulations)
                messages.append(p.message)
                validity.append(validity_facts(p.swing))
            except PlanningError as exc:
                row = (v, method, "planning_error", math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, 0)
                messages.append(str(exc))
                validity.append(None)
            for col, x in zip(cols, row):
                tab[col].append(x)
    meta = {"club": club_info(c), "tmax_line": line_dict(cal.tmax_line), "tu_line": line_dict(cal.tu_line),
            "reachable_speed_mps": list(cal.reachable_speed_mps) if cal.curve else [math.nan, math.nan],
            "messages": messages, "plan_validity": validity}
    return Piece("planner", {"plans": tab}, meta)


def pieces(grid: Grid) -> list[PieceSpec]:
    return [PieceSpec("planner", planner_piece, {"club": club_by_masses(grid.planner_ei_nm2)}, 2.5)]


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    pl = p["planner"]
    tab = pl.tables["plans"]
    per = {}
    # a planned swing beyond the model's validated range (base.scored) is left out of the figures the claims read
    validity = pl.meta.get("plan_validity")
    n_rows = len(tab["method [-]"])
    ok = scored_flags([v or {"scored": True} for v in validity] if validity else None, n_rows)
    for method in METHODS:
        mine = [m == method for m in tab["method [-]"]]
        r = {k: [x for x, a, b in zip(col, mine, ok) if a and b] for k, col in tab.items()}
        n_beyond = sum(a and not b for a, b in zip(mine, ok))
        e = np.asarray(r["e_hv [%]"], float)
        st = r["status [-]"]
        per[method] = {"max_abs_e_hv_percent": float(np.nanmax(np.abs(e))) if np.isfinite(e).any() else math.nan,
                       "n": len(st), "n_ok": sum(s == "ok" for s in st), "n_beyond_model": n_beyond,
                       "n_posture_not_met": sum(s == "posture_not_met" for s in st),
                       "n_planning_error": sum(s == "planning_error" for s in st),
                       "n_within_band": int(np.sum(np.abs(e) <= PAPER_E_HV_BAND_PERCENT)),
                       "tu_range_s": [float(np.nanmin(r["tu [s]"])), float(np.nanmax(r["tu [s]"]))]
                       if np.isfinite(np.asarray(r["tu [s]"], float)).any() else None,
                       "tmax_range_nm": [float(np.nanmin(r["tmax [N m]"])), float(np.nanmax(r["tmax [N m]"]))]
                       if np.isfinite(np.asarray(r["tmax [N m]"], float)).any() else None}
    ei = pl.meta["club"]["shaft_ei_nm2"]
    return FigureData("fig11", f"Planner error e_hv against the commanded speed (EI {ei:g} N m^2)",
                      "e_hv = 100 (Hv - Hvs)/Hvs for the paper's method (fitted lines and five 1 ms Tu trials, "
                      f"accepted within {PAPER_THETA_TOLERANCE_RAD:g} rad) and the exact method (Newton on Hv and "
                      "theta_im); crosses: the "
                      f"paper's method found no trial within {PAPER_THETA_TOLERANCE_RAD:g} rad (posture_not_met). "
                      f"Light club, EI {ei:g} N m^2.",
                      {"fig11": tab}, {"club": pl.meta["club"], "methods": per, "tmax_line": pl.meta["tmax_line"],
                                       "tu_line": pl.meta["tu_line"], "reachable_speed_mps": pl.meta["reachable_speed_mps"],
                                       "paper_e_hv_band_percent": PAPER_E_HV_BAND_PERCENT})


def draw(data: FigureData) -> Any:
    fig = plot.new_figure(7.5, 4.8)
    ax = fig.subplots()
    tab = data.tables["fig11"]
    band = data.meta["paper_e_hv_band_percent"]
    ax.axhspan(-band, band, color="0.92", zorder=0, label=f"+-{band:g} % (the paper's band)")
    for k, (method, marker) in enumerate((("paper", "o"), ("exact", "s"))):
        r = rows(tab, **{"method [-]": method})
        v, e = floats(r["commanded_speed [m/s]"]), floats(r["e_hv [%]"])
        st = np.asarray(r["status [-]"], dtype=object)
        m = data.meta["methods"][method]
        ax.plot(v, e, marker + "-", color=plot.COLOURS[k], ms=6, lw=1,
                label=f"{method}'s method: max |e_hv| {m['max_abs_e_hv_percent']:.2f} %".replace("exact's", "exact"))
        bad = st == "posture_not_met"
        if bad.any():
            ax.plot(v[bad], e[bad], "x", color="k", ms=10, mew=2, label=f"{method}: posture not met")
        failed = st == "planning_error"
        for x in v[failed]:
            ax.axvline(x, color=plot.COLOURS[k], ls=":", lw=1)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel("commanded head speed Hvs [m/s]")
    ax.set_ylabel("e_hv = 100 (Hv - Hvs)/Hvs [%]")
    ax.set_title(f"Fig. 11: planner error, EI {data.meta['club']['shaft_ei_nm2']:g} N m$^2$, light club", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def notes(data: FigureData) -> list[str]:
    return [f"{meth}: max |e_hv| {num_text(d['max_abs_e_hv_percent'], '.3f')} %, {d['n_ok']}/{d['n']} ok, "
            f"{d['n_posture_not_met']} posture_not_met, {d['n_planning_error']} planning errors."
            for meth, d in data.meta["methods"].items()]


FIGURE = Figure("fig11", pieces, assemble, draw, notes)
