"""Fig. 4b: shaft tip and head-centre deflection against time of the zero-crossing swings of Fig. 4."""

from __future__ import annotations

from typing import Any, Mapping

from ... import plot
from ..base import Figure, FigureData, Piece, floats, rows
from ..grid import Grid
from ..pieces import release_specs


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    rel = p["release"]
    h = rows(rel.tables["history"], **{"release [-]": "zero_crossing"})
    keep = ("case [-]", "time [s]", "tip_deflection [m]", "head_deflection [m]", "wrist_locked [-]")
    meta = {"cases": {c: {"release_time_s": m["swings"]["zero_crossing"]["release_time_s"],
                          "impact_time_s": m["swings"]["zero_crossing"]["impact_time_s"],
                          "tu_s": m["torque"]["tu_s"], "tmax_nm": m["torque"]["tmax_nm"],
                          "max_abs_tip_deflection_m": m["energy"]["max_abs_tip_deflection_m"],
                          "shaft_length_m": m["club"]["shaft_length_m"], "shaft_ei_nm2": m["club"]["shaft_ei_nm2"],
                          "natural_frequencies_hz": m["natural_frequencies_hz"]}
                      for c, m in rel.meta["cases"].items()}}
    return FigureData("fig04b", "Shaft tip deflection against time",
                      "Tip deflection y(L3, t) of the zero-crossing swings of Fig. 4; the release (first "
                      "negative-to-positive zero crossing) and Tu, the end of the torque (dashed black), are marked.",
                      {"fig04b": {k: h[k] for k in keep}}, meta)


def draw(data: FigureData) -> Any:
    fig = plot.new_figure(11.0, 4.2)
    axes = fig.subplots(1, 2)
    tab, meta = data.tables["fig04b"], data.meta
    for ax, case in zip(axes, ("base", "posture")):
        h = rows(tab, **{"case [-]": case})
        t = floats(h["time [s]"]) * 1e3
        ax.plot(t, floats(h["tip_deflection [m]"]) * 1e3, color=plot.COLOURS[0], label="tip y(L3)")
        ax.plot(t, floats(h["head_deflection [m]"]) * 1e3, "--", color=plot.COLOURS[3], lw=1, label="head centre y_p")
        m = meta["cases"][case]
        tr = m["release_time_s"] * 1e3
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.axvline(tr, color=plot.COLOURS[1], ls=":")
        ax.plot([tr], [0.0], "o", color=plot.COLOURS[1], label=f"release (zero crossing) {tr:.1f} ms")
        tu = m["tu_s"] * 1e3
        plot.labelled_vline(ax, tu, f"Tu {tu:.4g} ms", side="left" if tu < tr else "right").set_label(
            f"Tu {tu:.4g} ms: the torque ends")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("shaft deflection [mm] (+ lead)")
        ax.set_title((f"base case, Tu {tu:g} ms" if case == "base" else f"posture met, Tu {tu:.1f} ms"), fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    base = meta["cases"]["base"]
    fig.suptitle(f"Fig. 4b: shaft deflection (Tmax {base['tmax_nm']:g} N m, EI {base['shaft_ei_nm2']:g} N m$^2$); "
                 "dashed black line: the end of the torque", fontsize=11)
    return fig


def notes(data: FigureData) -> list[str]:
    out = []
    for case, c in data.meta["cases"].items():
        out.append(f"{case}: release {c['release_time_s'] * 1e3:.1f} ms, impact {c['impact_time_s'] * 1e3:.1f} ms; "
                   f"largest tip deflection {c['max_abs_tip_deflection_m'] * 1e3:.0f} mm "
                   f"({100 * c['max_abs_tip_deflection_m'] / c['shaft_length_m']:.0f} % of the shaft length, beyond "
                   f"the small deflections the linear beam model assumes); natural frequencies "
                   + ", ".join(f"{f:.2f}" for f in c["natural_frequencies_hz"]) + " Hz.")
    return out


FIGURE = Figure("fig04b", release_specs, assemble, draw, notes)
