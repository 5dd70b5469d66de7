"""Fig. 9: theta_im against Tu for three EI at the base case's Tmax (light club)."""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ... import plot
from flexswing.common.numerics import crossing
from ..base import Figure, FigureData, Piece, concat, floats, rows, scored_flags
from ..grid import Grid
from ..paper import PAPER_BASE_TU_S, PAPER_THETA_TOLERANCE_RAD, POSTURE_ANGLE_RAD
from ..pieces import ei_tu_sweep_specs


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    tabs, extra, per = [], [], {}
    for ei, spec in zip(grid.ei_values_nm2, ei_tu_sweep_specs(grid)):
        piece = p[spec.name]
        s = piece.tables["sweep"]
        tabs.append(s)
        extra.append({"ei [N m^2]": ei, "head_mass [kg]": piece.meta["club"]["head_mass_kg"],
                      "tmax [N m]": piece.meta["tmax_nm"]})
        cr = crossing(s["tu [s]"], s["theta_im [rad]"], POSTURE_ANGLE_RAD)
        th = np.asarray(s["theta_im [rad]"], float)
        info = {"club": piece.meta["club"], "reached_fraction": float(np.isfinite(th).mean()),
                "theta_im_at_paper_tu_rad": float(np.interp(grid.base_tu_s, s["tu [s]"], th))}
        ok = scored_flags(piece.meta.get("sweep_validity"), th.size)
        if cr is not None:
            # the two swings either side of the root: within the model's validated range (base.scored)?
            near = np.argsort(np.abs(np.asarray(s["tu [s]"], float) - cr["x"]))[:2]
            info["posture_root_scored"] = bool(ok[near].all())
            slope_per_s = cr["slope"]
            dtu = PAPER_THETA_TOLERANCE_RAD / abs(slope_per_s) if slope_per_s else math.inf
            info.update({"posture_tu_s": cr["x"], "slope_rad_per_s": slope_per_s,
                         "tu_change_for_tolerance_s": dtu, "tu_change_for_tolerance_rel": dtu / cr["x"]})
        per[f"{ei:g}"] = info
    return FigureData("fig09", f"theta_im against Tu for three EI at Tmax {grid.tmax_nm:g} N m",
                      f"theta_im (arm angle when theta1 = theta2) against Tu at Tmax {grid.tmax_nm:g} N m, "
                      f"Te {grid.te_s * 1e3:g} ms, light club; "
                      "gaps where theta1 = theta2 was not reached. Dashed: the posture angle 3 pi/2; dotted: the "
                      f"paper's Tu = {PAPER_BASE_TU_S * 1e3:g} ms.", {"fig09": concat(tabs, extra)},
                      {"per_ei": per, "tmax_nm": grid.tmax_nm, "te_s": grid.te_s, "paper_tu_s": PAPER_BASE_TU_S,
                       "posture_angle_rad": POSTURE_ANGLE_RAD})


def draw(data: FigureData) -> Any:
    fig = plot.new_figure(7.5, 5.0)
    ax = fig.subplots()
    tab = data.tables["fig09"]
    posture = data.meta["posture_angle_rad"]
    for k, (key, d) in enumerate(data.meta["per_ei"].items()):
        sel = rows(tab, **{"ei [N m^2]": float(key)})
        lab = f"EI {float(key):g} N m$^2$"
        if "posture_tu_s" in d:
            lab += f": 3 pi/2 at Tu {d['posture_tu_s'] * 1e3:.1f} ms, {d['slope_rad_per_s'] * 1e-3:.4f} rad/ms"
        ax.plot(floats(sel["tu [s]"]) * 1e3, floats(sel["theta_im [rad]"]), "-", color=plot.COLOURS[k], label=lab)
        if "posture_tu_s" in d:
            ax.plot([d["posture_tu_s"] * 1e3], [posture], "o", color=plot.COLOURS[k])
    ax.axhline(posture, color="0.2", ls="--", lw=1, label="3 pi/2 (Y0 axis downward)")
    tu_ms = data.meta["paper_tu_s"] * 1e3
    ax.axvline(tu_ms, color="0.5", ls=":", lw=1, label=f"the paper's Tu {tu_ms:g} ms")
    ax.set_xlabel("Tu [ms]")
    ax.set_ylabel("theta_im [rad]")
    ax.set_title(f"Fig. 9: theta_im against Tu, Tmax {data.meta['tmax_nm']:g} N m, Te {data.meta['te_s'] * 1e3:g} ms",
                 fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def notes(data: FigureData) -> list[str]:
    out = []
    for k, d in data.meta["per_ei"].items():
        if "posture_tu_s" in d:
            out.append(f"EI {k} N m^2: theta_im = 3 pi/2 at Tu {d['posture_tu_s'] * 1e3:.1f} ms, slope "
                       f"{d['slope_rad_per_s'] * 1e-3:.4f} rad/ms; theta_im at {data.meta['paper_tu_s'] * 1e3:g} ms: "
                       f"{d['theta_im_at_paper_tu_rad']:.3f} rad; theta1 = theta2 reached in "
                       f"{100 * d['reached_fraction']:.0f} % of the sweep.")
    return out


FIGURE = Figure("fig09", ei_tu_sweep_specs, assemble, draw, notes)
