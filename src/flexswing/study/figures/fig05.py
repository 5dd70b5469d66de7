"""Fig. 5: a rigid shaft against the flexible one, with the same torque and with the torque matching Hv.

Piece ``rigid`` (this figure's own): for the base case and the posture-meeting swing, the
flexible swing, the rigid one (``n_modes = 0``) released at the flexible swing's release
time, and the rigid one with the Tmax that matches the flexible Hv.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ... import plot
from flexswing.common.numerics import scan_roots
from flexswing.core.specs import ReleaseAtTime, SimulationOptions
from flexswing.core.torque import TrapezoidTorque
from flexswing.simulator.swing import PreparedSwing
from ..base import Figure, FigureData, Piece, PieceSpec, floats, num_text, rows
from ..grid import Grid
from ..pieces import cases, swing_facts, up_to_impact


def matching_tmax(prep: PreparedSwing, torque: TrapezoidTorque, target_mps: float, grid: Grid) -> dict:
    """Tmax (same Tu, Te, release time) at which the swing's Hv equals the target, by scan and brentq."""
    def f(tmax):
        hv, _ = prep.head_speed_and_theta_im(TrapezoidTorque(tmax, torque.tu_s, torque.te_s))
        return hv - target_mps
    grid_t = np.arange(grid.rigid_tmax_scan_step_nm, grid.rigid_tmax_scan_max_nm + 1e-9, grid.rigid_tmax_scan_step_nm)
    roots = [float(r.x) for r in scan_roots(f, grid_t, xtol=1e-9, rtol=1e-12)]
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
    rigid_opts = grid.options(n_modes=0)
    for case, club, torque in cases(grid):
        flex = PreparedSwing(club, options=grid.options()).simulate(torque)
        tr = flex.release_time_s
        prep = PreparedSwing(club, release=ReleaseAtTime(tr), options=rigid_opts)
        rigid = prep.simulate(torque)
        match = matching_tmax(prep, torque, flex.head_speed_mps, grid)
        swings = {"flexible": flex, "rigid": rigid}
        if math.isfinite(match["tmax_nm"]):
            swings["rigid_matched"] = prep.simulate(TrapezoidTorque(match["tmax_nm"], torque.tu_s, torque.te_s))
        facts = {}
        for label, r in swings.items():
            h = up_to_impact(r)   # ends on a row at the impact instant
            n = h["time_s"].size
            hist["case [-]"] += [case] * n
            hist["shaft [-]"] += [label] * n
            hist["tmax [N m]"] += [r.torque.tmax_nm] * n
            hist["time [s]"] += [float(v) for v in h["time_s"]]
            hist["head_speed [m/s]"] += [float(v) for v in h["head_speed_mps"]]
            hist["theta1 [rad]"] += [float(v) for v in h["theta1_rad"]]
            hist["theta2 [rad]"] += [float(v) for v in h["theta2_rad"]]
            hist["theta1_minus_theta2 [rad]"] += [float(a - b) for a, b in zip(h["theta1_rad"], h["theta2_rad"])]
            f = swing_facts(r)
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


def pieces(grid: Grid) -> list[PieceSpec]:
    return [PieceSpec("rigid", rigid_piece, {}, 0.6)]


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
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


SHAFT_STYLE = {"flexible": ("flexible shaft", plot.COLOURS[0], "-"), "rigid": ("rigid, same torque", plot.COLOURS[1], "--"),
               "rigid_matched": ("rigid, matched Hv", plot.COLOURS[2], "-.")}


def draw(data: FigureData) -> Any:
    fig = plot.new_figure(11.0, 7.5)
    axes = fig.subplots(2, 2)
    hist, meta = data.tables["fig05"], data.meta
    for j, case in enumerate(("base", "posture")):
        cm = meta["cases"][case]
        for shaft, (label, colour, ls) in SHAFT_STYLE.items():
            if shaft not in cm["swings"]:
                continue
            s = cm["swings"][shaft]
            h = rows(hist, **{"case [-]": case, "shaft [-]": shaft})
            t = floats(h["time [s]"]) * 1e3
            lab = f"{label}, Tmax {s['tmax_nm']:.1f} N m: Hv {s['head_speed_mps']:.2f} m/s"
            axes[0, j].plot(t, floats(h["head_speed [m/s]"]), ls, color=colour, label=lab)
            axes[1, j].plot(t, floats(h["theta1_minus_theta2 [rad]"]), ls, color=colour,
                            label=f"{label}: {s['theta1_impact_rad'] - s['theta2_impact_rad']:+.3f} rad at impact")
            axes[1, j].plot([s["impact_time_s"] * 1e3], [s["theta1_impact_rad"] - s["theta2_impact_rad"]], "o",
                            color=colour)
        tr = cm["swings"]["flexible"]["release_time_s"] * 1e3
        for ax in axes[:, j]:
            ax.axvline(tr, color="0.5", ls=":", lw=1)
            ax.grid(alpha=0.3)
            ax.set_xlabel("time [ms]")
        axes[0, j].set_ylabel("head speed [m/s]")
        tu = cm["torque"]["tu_s"] * 1e3
        axes[0, j].set_title((f"base case, Tu {tu:g} ms" if case == "base" else f"posture met, Tu {tu:.1f} ms")
                             + f"; release {tr:.1f} ms", fontsize=10)
        axes[0, j].legend(fontsize=7.5, loc="lower right")   # the curves peak top left and top right
        axes[1, j].axhline(0.0, color="0.3", lw=0.8)
        axes[1, j].set_ylabel("theta1 - theta2 [rad] (> 0: arm leads)")
        axes[1, j].legend(fontsize=7.5)
    fig.suptitle("Fig. 5: rigid shaft (no shaft modes, released at the flexible swing's release time) vs flexible",
                 fontsize=11)
    return fig


def notes(data: FigureData) -> list[str]:
    return [f"{case}: rigid/flexible Hv {c['rigid_over_flexible']:.3f}; matching rigid Tmax "
            f"{num_text(c['matching']['tmax_nm'], '.1f')} N m ({c['matching']['direction']}); arm leads at impact "
            f"(rigid swings): {c['rigid_arm_leads']}; flexible: {c['flexible_arm_leads']}."
            for case, c in data.meta["cases"].items()]


FIGURE = Figure("fig05", pieces, assemble, draw, notes)
