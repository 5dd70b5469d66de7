"""What Figs. 7 and 8 share: Hv against Tmax along posture curves, its fits, and its drawing."""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

import numpy as np

from ... import plot
from flexswing.common.numerics import fit_line
from ..base import WITHIN_MODEL, FigureData, Piece, Table, concat, floats, rows
from ..paper import PAPER_SPEED_RANGE_MPS
from ..pieces import line_dict


def paper_meta() -> dict:
    """The paper's numbers the calibration figures draw (their FigureData.meta carries them to the drawing)."""
    return {"paper_speed_range_mps": list(PAPER_SPEED_RANGE_MPS)}


def calibration_table(pieces: Sequence[Piece], label_col: str, values: Sequence[float]) -> tuple[Table, dict]:
    """The posture curves stacked (labelled by ``label_col``), and per club its fits and the top of its rising stretch."""
    tabs, extra, per = [], [], {}
    for piece, v in zip(pieces, values):
        c = piece.tables["curve"]
        tabs.append(c)
        extra.append({label_col: v, "ic [kg m^2]": piece.meta["club"]["ic_kgm2"],
                      "head_mass [kg]": piece.meta["club"]["head_mass_kg"]} if label_col != "ic [kg m^2]"
                     else {label_col: v, "ei [N m^2]": piece.meta["club"]["shaft_ei_nm2"],
                           "head_mass [kg]": piece.meta["club"]["head_mass_kg"]})
        tm, hv = np.asarray(c["tmax [N m]"], float), np.asarray(c["head_speed [m/s]"], float)
        # the posture points a claim may rest on (base.scored): every point of the paper's linear model; on another
        # model those within its validated range (the piece records each point's swing)
        validity = piece.meta.get("curve_validity") or [{"scored": True, "validity": WITHIN_MODEL}] * tm.size
        ok = np.array([bool(x["scored"]) for x in validity], bool)
        whole_stretch = np.asarray(c["in_first_rising_stretch [-]"], bool)
        infit = np.asarray(c["in_fit [-]"], bool) & ok
        cut = [i for i in np.flatnonzero(whole_stretch) if not ok[i]]   # where the stretch leaves the model's range
        stretch = whole_stretch & (np.arange(tm.size) < cut[0]) if cut else whole_stretch
        peak = int(np.argmax(np.where(stretch, hv, -np.inf))) if stretch.any() else None
        search_top = piece.meta.get("tmax_search_bounds_nm", [math.nan, math.inf])[1]
        beyond = [i for i, x in enumerate(validity) if not x["scored"]]
        per[f"{v:g}"] = {
            # where the top of the stretch is no finding: Hv still rising at the planner's largest Tmax (the search
            # bound), or at the last point before the swings leave the model's validated range
            "stretch_peak_at_search_bound": bool(peak is not None and tm[peak] >= search_top),
            "whole_stretch_reaches_search_bound": bool(whole_stretch.any() and tm[whole_stretch].max() >= search_top),
            "stretch_peak_at_model_edge": bool(peak is not None and cut),
            "tmax_search_bound_nm": search_top,
            "curve_points": int(tm.size), "curve_points_beyond_model": len(beyond),
            # the planner's own lines (tmax_line, tu_line) are fitted to every fit point, these included
            "fit_points_beyond_model": int((np.asarray(c["in_fit [-]"], bool) & ~ok).sum()),
            "curve_validity_counts": {w: sum(x["validity"] == w for x in validity)
                                      for w in sorted({x["validity"] for x in validity})},
            "first_beyond_model": ({"tmax_nm": float(tm[beyond[0]]), "head_speed_mps": float(hv[beyond[0]]),
                                    "validity": validity[beyond[0]]["validity"]} if beyond else None),
            "club": piece.meta["club"],
            "hv_vs_tmax_fit": line_dict(fit_line(tm[infit], hv[infit])),  # Hv [m/s] = slope * Tmax [N m] + intercept
            "hv_vs_tmax_stretch_fit": line_dict(fit_line(tm[stretch], hv[stretch])),
            "tmax_line": piece.meta["tmax_line"], "tu_line": piece.meta["tu_line"],
            "fit_speed_range_mps": piece.meta["fit_speed_range_mps"],
            "fit_points": int(infit.sum()),
            "reachable_speed_mps": piece.meta["reachable_speed_mps"],
            "stretch_peak_hv_mps": float(hv[peak]) if peak is not None else math.nan,
            "stretch_peak_tmax_nm": float(tm[peak]) if peak is not None else math.nan,
            "stretch_tmax_range_nm": [float(tm[stretch].min()), float(tm[stretch].max())] if stretch.any() else None,
            "fit_hv_range_mps": [float(hv[infit].min()), float(hv[infit].max())] if infit.any() else None,
        }
    return concat(tabs, extra), per


def draw_calibration(data: FigureData, table: str, label_col: str, per_key: str,
                     label: Callable[[str, dict], str], title: str) -> Any:
    """Hv against Tmax per club: open points off the fit, filled points and dashed line the fit."""
    fig = plot.new_figure(7.5, 5.0)
    ax = fig.subplots()
    tab = data.tables[table]
    for k, (key, d) in enumerate(data.meta[per_key].items()):
        colour = plot.COLOURS[k]
        sel = rows(tab, **{label_col: float(key)})
        tm, hv = floats(sel["tmax [N m]"]), floats(sel["head_speed [m/s]"])
        infit = np.asarray(sel["in_fit [-]"], bool)
        ax.plot(tm, hv, "-", color=colour, lw=0.6, alpha=0.5)
        ax.plot(tm[~infit], hv[~infit], "o", mfc="none", color=colour, ms=4)
        fit = d["hv_vs_tmax_fit"]
        lab = label(key, d)
        if fit:
            lab += f": Hv = {fit['slope']:.3f} Tmax + {fit['intercept']:.2f}, R$^2$ = {fit['r_squared']:.4f}"
            x = np.array([tm[infit].min() - 10, tm[infit].max() + 10])
            ax.plot(x, fit["slope"] * x + fit["intercept"], "--", color=colour, lw=1.5)
        ax.plot(tm[infit], hv[infit], "o", color=colour, ms=5, label=lab)
    lo, hi = data.meta["paper_speed_range_mps"]
    ax.axhspan(lo, hi, color="0.9", zorder=0, label=f"{lo:g}-{hi:g} m/s (the paper's range)")
    ax.set_xlabel("Tmax [N m]")
    ax.set_ylabel("head speed Hv [m/s] (posture condition met)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7.5, loc="lower right")
    ax.grid(alpha=0.3)
    return fig


def calibration_notes(per: dict, what: Callable[[str], str]) -> list[str]:
    """One line per club: its fit, the top of its first rising stretch, its reachable speeds."""
    out = []
    for k, d in per.items():
        fit = d["hv_vs_tmax_fit"]
        out.append(f"{what(k)} (Ic {d['club']['ic_kgm2']:.4f} kg m^2, head {d['club']['head_mass_kg']:.4f} kg): "
                   + (f"Hv = {fit['slope']:.4f} Tmax + {fit['intercept']:.3f}, R^2 {fit['r_squared']:.4f} on "
                      f"{fit['n_points']} points; " if fit else "no fit; ")
                   + f"first rising stretch peaks at {d['stretch_peak_hv_mps']:.2f} m/s (Tmax "
                     f"{d['stretch_peak_tmax_nm']:.0f} N m); reachable {d['reachable_speed_mps'][0]:.2f}-"
                     f"{d['reachable_speed_mps'][1]:.2f} m/s.")
    return out
