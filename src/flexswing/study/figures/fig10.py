"""Fig. 10: head speed against Tu for three Ic at EI 70 N m^2, and Tu against Hv along the posture curve."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ... import plot
from flexswing.common.numerics import crossing, fit_line
from ..base import Figure, FigureData, Piece, PieceSpec, Table, concat, floats, num_text, rows, scored_flags
from ..grid import Grid
from ..paper import PAPER_SPEED_RANGE_MPS, POSTURE_ANGLE_RAD
from ..pieces import ic_calibration_specs, ic_tu_sweep_specs, line_dict


def pieces(grid: Grid) -> list[PieceSpec]:
    return ic_tu_sweep_specs(grid) + ic_calibration_specs(grid)


def second_branch(curve: Table) -> dict:
    """The posture points past the first rising stretch of one club's posture curve (Fig. 10 b).

    Along the posture curve Hv first rises with Tmax (the first rising stretch, which the
    planner reads). Past its top Hv turns over and, a step or two further, the smallest Tu
    that meets the posture condition jumps down to a second, shorter root of
    theta_im(Tu) = 3 pi/2: the second branch, on which Tu falls steeply with Tmax while Hv
    levels off. Those points meet the posture condition too; they are drawn as crosses and
    not fitted. The jump is the largest fall of Tu between neighbouring points from the top
    of the stretch on.
    """
    tm, tu = floats(curve["tmax [N m]"]), floats(curve["tu [s]"])
    hv = floats(curve["head_speed [m/s]"])
    stretch = np.asarray(curve["in_first_rising_stretch [-]"], bool)
    if not stretch.any():
        return {}
    top = int(np.flatnonzero(stretch)[-1])
    if top + 1 >= tm.size:
        return {}
    fall = tu[top:-1] - tu[top + 1:]               # the fall of Tu into each point past the top
    jump = top + 1 + int(np.nanargmax(fall))
    branch = slice(jump, None)
    return {"second_branch": {"tmax_range_nm": [float(tm[top + 1]), float(tm[-1])],
                              "n_points": int(tm.size - top - 1), "stretch_end_tu_s": float(tu[top]),
                              "stretch_end_tmax_nm": float(tm[top]),
                              "jump_tmax_nm": float(tm[jump]), "jump_from_tu_s": float(tu[jump - 1]),
                              "jump_to_tu_s": float(tu[jump]),
                              "tu_range_s": [float(np.nanmin(tu[branch])), float(np.nanmax(tu[branch]))],
                              "hv_range_mps": [float(np.nanmin(hv[branch])), float(np.nanmax(hv[branch]))]}}


def second_branch_sentence(per: Mapping[str, dict]) -> str:
    """The caption's account of the crosses of (b), with the numbers of each club."""
    parts = [f"Ic {ic}: the stretch ends at Tmax {b['stretch_end_tmax_nm']:g} N m, Tu jumps from "
             f"{b['jump_from_tu_s'] * 1e3:.0f} to {b['jump_to_tu_s'] * 1e3:.0f} ms at {b['jump_tmax_nm']:g} N m, "
             f"then falls to {b['tu_range_s'][0] * 1e3:.0f} ms with Hv {b['hv_range_mps'][0]:.1f}-"
             f"{b['hv_range_mps'][1]:.1f} m/s"
             for ic, d in per.items() if (b := d.get("second_branch"))]
    if not parts:
        return "Every posture point lies on the first rising stretch."
    return ("Crosses: the posture points past the top of the first rising stretch, where Hv turns over and then "
            "the smallest Tu that meets the posture condition jumps to a second, shorter root of theta_im(Tu) = "
            "3 pi/2: the second branch of the posture curve, on which Tu falls steeply with Tmax while Hv levels "
            "off (" + "; ".join(parts) + "). These swings meet the posture condition too; they are drawn, not "
            "fitted: the planner reads the first rising stretch only.")


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    tabs, extra, per = [], [], {}
    post_tabs, post_extra = [], []
    half = grid.tu_fit_half_window_s
    for ic, sweep_spec, cal_spec in zip(grid.ic_values_kgm2, ic_tu_sweep_specs(grid), ic_calibration_specs(grid)):
        piece = p[sweep_spec.name]
        s = piece.tables["sweep"]
        tu = np.asarray(s["tu [s]"], float)
        hv = np.asarray(s["head_speed [m/s]"], float)
        cr = crossing(tu, s["theta_im [rad]"], POSTURE_ANGLE_RAD)
        info: dict[str, Any] = {"club": piece.meta["club"], "full_range_fit": line_dict(fit_line(tu, hv))}
        window = np.zeros(tu.shape, bool)
        if cr is not None:
            t0 = cr["x"]
            window = np.abs(tu - t0) <= half + 1e-12
            # swings of the window beyond the model's validated range (base.scored): the fit rests on them
            info["window_points_beyond_model"] = int((window & ~scored_flags(piece.meta.get("sweep_validity"),
                                                                              tu.size)).sum())
            fit = line_dict(fit_line(tu[window], hv[window]))
            hv0 = float(np.interp(t0, tu, hv))
            info.update({"posture_tu_s": t0, "posture_hv_mps": hv0, "window_fit": fit,
                         "window_s": [t0 - half, t0 + half]})
            if fit:
                info["elasticity"] = fit["slope"] * t0 / hv0
        tabs.append({**s, "in_fit_window [-]": window.tolist()})
        extra.append({"ic [kg m^2]": ic, "ei [N m^2]": piece.meta["club"]["shaft_ei_nm2"],
                      "head_mass [kg]": piece.meta["club"]["head_mass_kg"], "tmax [N m]": piece.meta["tmax_nm"]})
        # the posture-curve reading: Tu against Hv of the posture points (the planner's Tu(Hv) line)
        cal = p[cal_spec.name]
        c = cal.tables["curve"]
        post_tabs.append({k: c[k] for k in ("tmax [N m]", "tu [s]", "head_speed [m/s]", "in_fit [-]",
                                            "in_first_rising_stretch [-]")})
        post_extra.append({"ic [kg m^2]": ic})
        info["fit_speed_range_mps"] = cal.meta["fit_speed_range_mps"]
        info.update(second_branch(c))
        tl = cal.meta["tu_line"]
        info["posture_curve_fit_points_beyond_model"] = int((np.asarray(c["in_fit [-]"], bool) & ~scored_flags(
            cal.meta.get("curve_validity"), len(c["in_fit [-]"]))).sum())
        if tl:
            lo, hi = PAPER_SPEED_RANGE_MPS
            tu_lo, tu_hi = tl["slope"] * lo + tl["intercept"], tl["slope"] * hi + tl["intercept"]
            info["posture_curve_tu_line"] = tl
            info["posture_curve_tu_change_rel"] = abs(tu_hi - tu_lo) / (0.5 * (tu_hi + tu_lo))
            info["posture_curve_tu_range_s"] = [tu_lo, tu_hi]
        per[f"{ic:g}"] = info
    return FigureData("fig10", f"Head speed against Tu for three Ic at EI {grid.ic_shaft_ei_nm2:g} N m^2",
                      f"(a) Hv against Tu at Tmax {grid.tmax_nm:g} N m (every swing, posture met or not); lines "
                      f"fitted within +-{half * 1e3:g} ms of the Tu that meets the posture condition (marked). (b) Tu "
                      "against Hv along the posture curve (posture met, Tmax varying) with the planner's line Tu(Hv) "
                      "fitted to its fit points (filled; open circles: the rest of the first rising stretch). "
                      + second_branch_sentence(per),
                      {"fig10": concat(tabs, extra), "fig10_posture": concat(post_tabs, post_extra)},
                      {"per_ic": per, "tmax_nm": grid.tmax_nm, "half_window_s": half,
                       "shaft_ei_nm2": grid.ic_shaft_ei_nm2})


def draw(data: FigureData) -> Any:
    fig = plot.new_figure(11.5, 6.0)
    ax, bx = fig.subplots(1, 2)
    tab, post, meta = data.tables["fig10"], data.tables["fig10_posture"], data.meta
    for k, (key, d) in enumerate(meta["per_ic"].items()):
        colour = plot.COLOURS[k]
        sel = rows(tab, **{"ic [kg m^2]": float(key)})
        tu, hv = floats(sel["tu [s]"]) * 1e3, floats(sel["head_speed [m/s]"])
        ax.plot(tu, hv, "-", color=colour, lw=0.8, alpha=0.7)
        fit = d.get("window_fit")
        lab = f"Ic {float(key):g} kg m$^2$"
        if fit:
            lo, hi = d["window_s"]
            x = np.array([lo, hi])
            ax.plot(x * 1e3, fit["slope"] * x + fit["intercept"], "-", color=colour, lw=3, alpha=0.6)
            ax.plot([d["posture_tu_s"] * 1e3], [d["posture_hv_mps"]], "o", color=colour)
            lab += f": {fit['slope'] * 1e-3:.4f} m/s per ms, R$^2$ = {fit['r_squared']:.4f}"
        ax.plot([], [], "-", color=colour, lw=3, label=lab)
        prow = rows(post, **{"ic [kg m^2]": float(key)})
        phv, ptu = floats(prow["head_speed [m/s]"]), floats(prow["tu [s]"]) * 1e3
        infit = np.asarray(prow["in_fit [-]"], bool)
        stretch = np.asarray(prow["in_first_rising_stretch [-]"], bool)
        after = np.arange(phv.size) > (np.flatnonzero(stretch)[-1] if stretch.any() else phv.size)
        rest = ~infit & ~after
        bx.plot(phv[rest], ptu[rest], "o", mfc="none", color=colour, ms=4)
        bx.plot(phv[after], ptu[after], "x", color=colour, ms=4, mew=1)
        tl = d.get("posture_curve_tu_line")
        lab2 = f"Ic {float(key):g}"
        if tl:
            x = np.array([phv[infit].min() - 1, phv[infit].max() + 1])
            bx.plot(x, (tl["slope"] * x + tl["intercept"]) * 1e3, "--", color=colour)
            lab2 += f": Tu = {tl['slope'] * 1e3:.1f} ms/(m/s) Hv + {tl['intercept'] * 1e3:.0f} ms, R$^2$ = {tl['r_squared']:.3f}"
        bx.plot(phv[infit], ptu[infit], "o", color=colour, ms=5, label=lab2)
    ax.set_xlabel("Tu [ms]")
    ax.set_ylabel("head speed Hv [m/s]")
    ax.set_title(f"(a) Hv against Tu at Tmax {meta['tmax_nm']:g} N m (dot: posture met; thick: fit "
                 f"+-{meta['half_window_s'] * 1e3:g} ms)", fontsize=9.5)
    ax.legend(fontsize=7.5, loc="lower right")
    ax.grid(alpha=0.3)
    lo, hi = next(iter(meta["per_ic"].values()))["fit_speed_range_mps"]
    bx.plot([], [], "o", color="0.4", ms=5, label=f"fit points: first rising stretch, Hv {lo:g}-{hi:g} m/s")
    bx.plot([], [], "o", mfc="none", color="0.4", ms=4, label="first rising stretch, outside that range")
    if any("second_branch" in d for d in meta["per_ic"].values()):
        tm0 = min(d["second_branch"]["tmax_range_nm"][0] for d in meta["per_ic"].values() if "second_branch" in d)
        bx.plot([], [], "x", color="0.4", ms=4, mew=1,
                label=f"past the stretch, Tmax >= {tm0:g} N m (the second branch): not fitted")
    bx.set_xlabel("head speed Hv [m/s] (posture condition met)")
    bx.set_ylabel("Tu [ms]")
    bx.set_title("(b) Tu against Hv along the posture curve (Tmax varies)", fontsize=9.5)
    # below the panel: the points of (b) spread over all of it (full grid: crosses reach its lower left corner)
    bx.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False)
    bx.grid(alpha=0.3)
    fig.suptitle(f"Fig. 10: Hv and Tu, EI {meta['shaft_ei_nm2']:g} N m$^2$, three Ic", fontsize=11)
    return fig


def notes(data: FigureData) -> list[str]:
    out = []
    half = f"+-{data.meta['half_window_s'] * 1e3:g} ms"
    for k, d in data.meta["per_ic"].items():
        f = d.get("window_fit")
        if f:
            out.append(f"Ic {k} kg m^2: posture at Tu {d['posture_tu_s'] * 1e3:.1f} ms (Hv {d['posture_hv_mps']:.2f} m/s); "
                       f"within {half} Hv = {f['slope'] * 1e-3:.4f} m/s per ms x Tu + ..., R^2 {f['r_squared']:.4f}, "
                       f"elasticity {d['elasticity']:.2f}; over the full sweep R^2 "
                       f"{num_text(d['full_range_fit']['r_squared'], '.3f')}.")
    return out


FIGURE = Figure("fig10", pieces, assemble, draw, notes)
