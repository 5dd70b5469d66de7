"""Fig. 4: head speed against time, released at the zero crossing and 20 ms either side.

The base case (``flexswing.simulate()`` defaults, on the paper's linear model) and the posture-meeting swing at the same
Tmax; below, Hv against a fixed release time. Pieces: the shared release study.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ... import plot
from ..base import Figure, FigureData, Piece, floats, num_text, rows, scored_flags
from ..grid import Grid
from ..pieces import release_specs


def release_style(grid_offset_s: float) -> dict[str, tuple[str, str, str]]:
    """Label, colour and line style of each release of the study (``grid_offset_s`` either side)."""
    off = f"{grid_offset_s * 1e3:g} ms"
    return {"zero_crossing": ("zero crossing", plot.COLOURS[0], "-"), "early": (f"{off} earlier", plot.COLOURS[1], "--"),
            "late": (f"{off} later", plot.COLOURS[2], "-.")}


def case_title(case: str, torque: Mapping[str, float]) -> str:
    """The panel title of a case, from its torque (Tmax, Tu)."""
    if case == "base":
        return f"base case: Tmax {torque['tmax_nm']:g} N m, Tu {torque['tu_s'] * 1e3:g} ms"
    return f"posture met: Tmax {torque['tmax_nm']:g} N m, Tu {torque['tu_s'] * 1e3:.1f} ms"


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    rel = p["release"]
    meta: dict[str, Any] = {"cases": {}, "release_offset_s": grid.release_offset_s}
    for case, m in rel.meta["cases"].items():
        sw = m["swings"]
        hv0 = sw["zero_crossing"]["head_speed_mps"]
        sweep = rows(rel.tables["sweep"], **{"case [-]": case})
        hv = np.asarray(sweep["head_speed [m/s]"], float)
        # a fixed release whose swing left the model's validated range is no candidate (base.scored)
        hv = np.where(scored_flags(m.get("sweep_validity"), hv.size), hv, np.nan)
        best = int(np.nanargmax(hv)) if np.isfinite(hv).any() else None
        meta["cases"][case] = {
            **m,
            "hv_change_early_rel": sw["early"]["head_speed_mps"] / hv0 - 1.0,
            "hv_change_late_rel": sw["late"]["head_speed_mps"] / hv0 - 1.0,
            "best_fixed_release_s": sweep["release_time [s]"][best] if best is not None else math.nan,
            "best_fixed_release_hv_mps": float(hv[best]) if best is not None else math.nan,
        }
    off = f"{grid.release_offset_s * 1e3:g} ms"
    ei = rel.meta["cases"]["base"]["club"]["shaft_ei_nm2"]
    return FigureData("fig04", f"Head speed against time: release at the zero crossing and {off} either side",
                      f"Hv(t) for the base case (Tmax {grid.tmax_nm:g} N m, Tu {grid.base_tu_s * 1e3:g} ms, "
                      f"Te {grid.te_s * 1e3:g} ms, EI {ei:g} N m^2, default club) and for "
                      f"the posture-meeting swing at Tmax {grid.tmax_nm:g} N m, each released at the first zero "
                      "crossing of the tip "
                      f"deflection and at fixed times {off} earlier and later (dotted lines: the release times; dots: "
                      "the impacts; dashed black line: Tu, the end of the torque); below, Hv against a fixed release "
                      "time.",
                      {"fig04": rel.tables["history"], "fig04_summary": rel.tables["summary"],
                       "fig04_release_sweep": rel.tables["sweep"]}, meta)


def draw(data: FigureData) -> Any:
    """Hv(t) for the three releases, both cases; below, Hv against a fixed release time."""
    fig = plot.new_figure(11.0, 7.5)
    axes = fig.subplots(2, 2)
    hist, sweep, meta = data.tables["fig04"], data.tables["fig04_release_sweep"], data.meta
    style = release_style(meta["release_offset_s"])
    for j, case in enumerate(("base", "posture")):
        ax = axes[0, j]
        cm = meta["cases"][case]
        for rel, (label, colour, ls) in style.items():
            h = rows(hist, **{"case [-]": case, "release [-]": rel})
            s = cm["swings"][rel]
            ax.plot(floats(h["time [s]"]) * 1e3, floats(h["head_speed [m/s]"]), ls, color=colour,
                    label=f"release {label} ({s['release_time_s'] * 1e3:.1f} ms): Hv {s['head_speed_mps']:.2f} m/s")
            ax.axvline(s["release_time_s"] * 1e3, color=colour, ls=":", lw=1)
            ax.plot([s["impact_time_s"] * 1e3], [s["head_speed_mps"]], "o", color=colour, ms=5)
        # the end of the torque: dashed black, above the dotted release lines (one may lie within 2 ms of it)
        tu_ms = cm["torque"]["tu_s"] * 1e3
        early_ms = cm["swings"]["early"]["release_time_s"] * 1e3
        plot.labelled_vline(ax, tu_ms, f"Tu {tu_ms:.4g} ms", side="right" if early_ms < tu_ms else "left").set_label(
            f"Tu {tu_ms:.4g} ms: the torque ends")
        ax.plot([], [], ":", color="0.4", lw=1, label="dotted: release times")
        ax.plot([], [], "o", color="0.4", ms=5, label="dot: impact")
        ax.set_title(case_title(case, cm["torque"]), fontsize=10)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("head speed [m/s]")
        ax.legend(fontsize=7.5, loc="lower right" if case == "base" else "upper left")
        ax.grid(alpha=0.3)
        ax = axes[1, j]
        sw = rows(sweep, **{"case [-]": case})
        ax.plot(floats(sw["release_time [s]"]) * 1e3, floats(sw["head_speed [m/s]"]), ".-", color="0.3", lw=1,
                label="fixed release time")
        for rel, (label, colour, _) in style.items():
            s = cm["swings"][rel]
            ax.plot([s["release_time_s"] * 1e3], [s["head_speed_mps"]], "*" if rel == "zero_crossing" else "s",
                    color=colour, ms=11 if rel == "zero_crossing" else 7, label=f"release {label}")
        ax.set_xlabel("release time [ms]")
        ax.set_ylabel("Hv at impact [m/s]")
        ax.set_title("Hv against the release time (" + case + ")", fontsize=10)
        ax.legend(fontsize=7.5)
        ax.grid(alpha=0.3)
    off = f"{meta['release_offset_s'] * 1e3:g} ms"
    fig.suptitle(f"Fig. 4: release at the zero crossing vs {off} earlier / later", fontsize=11)
    return fig


def notes(data: FigureData) -> list[str]:
    off = f"{data.meta['release_offset_s'] * 1e3:g} ms"
    out = []
    for case, c in data.meta["cases"].items():
        sw = c["swings"]
        out.append(f"{case}: Tu {c['torque']['tu_s'] * 1e3:.1f} ms; release at the zero crossing "
                   f"{sw['zero_crossing']['release_time_s'] * 1e3:.1f} ms gives Hv {sw['zero_crossing']['head_speed_mps']:.2f} m/s "
                   f"(theta_im {num_text(sw['zero_crossing']['theta_im_rad'], '.3f')} rad); {off} earlier "
                   f"{sw['early']['head_speed_mps']:.2f} m/s, {off} later {sw['late']['head_speed_mps']:.2f} m/s; "
                   f"best fixed release {c['best_fixed_release_s'] * 1e3:.0f} ms, {c['best_fixed_release_hv_mps']:.2f} m/s.")
    return out


FIGURE = Figure("fig04", release_specs, assemble, draw, notes)
