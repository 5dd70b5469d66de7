"""Figures of the reproduction and the stick picture of a swing (matplotlib, Agg).

matplotlib is imported lazily, inside the functions, and only through
:class:`matplotlib.figure.Figure` on an Agg canvas: no pyplot, no global backend switch,
so importing :mod:`flexswing.plot` costs nothing and plotting works without a display.

Each ``figNN(data)`` takes a :class:`flexswing.study.analyses.FigureData` and returns a
matplotlib Figure; :func:`render` draws one by name and returns its PNG and SVG bytes
(the caller writes them). :func:`stick_picture` draws any :class:`~flexswing.SwingResult`.
Units are converted here, at the edge: times to ms, deflections to mm.
"""

from __future__ import annotations

import io
import math
from typing import Any, Callable, Mapping

import numpy as np

_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
POSTURE_ANGLE_RAD = 1.5 * math.pi


def new_figure(width_in: float = 7.0, height_in: float = 4.5):
    """A matplotlib Figure on an Agg canvas (no pyplot state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def figure_bytes(fig) -> dict[str, bytes]:
    """PNG and SVG of a figure, without timestamps so that equal figures give equal bytes."""
    import matplotlib

    out = {}
    with matplotlib.rc_context({"svg.hashsalt": "flexswing", "svg.fonttype": "path"}):
        for fmt, meta in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, metadata=meta)
            out[fmt] = buf.getvalue()
    return out


def _arr(tab: Mapping[str, list], col: str) -> np.ndarray:
    return np.asarray(tab[col])


def _select(tab: Mapping[str, list], **where) -> dict[str, np.ndarray]:
    n = len(next(iter(tab.values())))
    mask = np.ones(n, bool)
    for col, val in where.items():
        mask &= np.asarray(tab[col], dtype=object) == val
    return {k: np.asarray(v, dtype=object)[mask] for k, v in tab.items()}


def _f(a) -> np.ndarray:
    return np.asarray(a, dtype=float)


_CASE_TITLE = {"base": "base case: Tmax 100 N m, Tu 116 ms", "posture": "posture met: Tmax 100 N m, Tu {tu:.1f} ms"}
_RELEASE_STYLE = {"zero_crossing": ("zero crossing", _COLOURS[0], "-"), "early": ("20 ms earlier", _COLOURS[1], "--"),
                  "late": ("20 ms later", _COLOURS[2], "-.")}


def _case_title(case: str, meta: Mapping[str, Any]) -> str:
    return _CASE_TITLE[case].format(tu=meta["cases"][case]["torque"]["tu_s"] * 1e3)


def fig04(data) -> Any:
    """Hv(t) for the three releases, both cases; below, Hv against a fixed release time."""
    fig = new_figure(11.0, 7.5)
    axes = fig.subplots(2, 2)
    hist, sweep, meta = data.tables["fig04"], data.tables["fig04_release_sweep"], data.meta
    for j, case in enumerate(("base", "posture")):
        ax = axes[0, j]
        cm = meta["cases"][case]
        for rel, (label, colour, ls) in _RELEASE_STYLE.items():
            h = _select(hist, **{"case [-]": case, "release [-]": rel})
            s = cm["swings"][rel]
            ax.plot(_f(h["time [s]"]) * 1e3, _f(h["head_speed [m/s]"]), ls, color=colour,
                    label=f"release {label} ({s['release_time_s'] * 1e3:.1f} ms): Hv {s['head_speed_mps']:.2f} m/s")
            ax.axvline(s["release_time_s"] * 1e3, color=colour, ls=":", lw=1)
            ax.plot([s["impact_time_s"] * 1e3], [s["head_speed_mps"]], "o", color=colour, ms=5)
        ax.axvline(cm["torque"]["tu_s"] * 1e3, color="0.5", lw=0.8)
        ax.text(cm["torque"]["tu_s"] * 1e3, ax.get_ylim()[1] * 0.02, " Tu", color="0.4", fontsize=8)
        ax.set_title(_case_title(case, meta), fontsize=10)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("head speed [m/s]")
        ax.legend(fontsize=7.5, loc="lower right" if case == "base" else "upper left")
        ax.grid(alpha=0.3)
        ax = axes[1, j]
        sw = _select(sweep, **{"case [-]": case})
        ax.plot(_f(sw["release_time [s]"]) * 1e3, _f(sw["head_speed [m/s]"]), ".-", color="0.3", lw=1,
                label="fixed release time")
        for rel, (label, colour, _) in _RELEASE_STYLE.items():
            s = cm["swings"][rel]
            ax.plot([s["release_time_s"] * 1e3], [s["head_speed_mps"]], "*" if rel == "zero_crossing" else "s",
                    color=colour, ms=11 if rel == "zero_crossing" else 7, label=f"release {label}")
        ax.set_xlabel("release time [ms]")
        ax.set_ylabel("Hv at impact [m/s]")
        ax.set_title("Hv against the release time (" + case + ")", fontsize=10)
        ax.legend(fontsize=7.5)
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 4: release at the zero crossing vs 20 ms earlier / later", fontsize=11)
    return fig


def fig04b(data) -> Any:
    fig = new_figure(11.0, 4.2)
    axes = fig.subplots(1, 2)
    tab, meta = data.tables["fig04b"], data.meta
    for ax, case in zip(axes, ("base", "posture")):
        h = _select(tab, **{"case [-]": case})
        t = _f(h["time [s]"]) * 1e3
        ax.plot(t, _f(h["tip_deflection [m]"]) * 1e3, color=_COLOURS[0], label="tip y(L3)")
        ax.plot(t, _f(h["head_deflection [m]"]) * 1e3, "--", color=_COLOURS[3], lw=1, label="head centre y_p")
        m = meta["cases"][case]
        tr = m["release_time_s"] * 1e3
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.axvline(tr, color=_COLOURS[1], ls=":")
        ax.plot([tr], [0.0], "o", color=_COLOURS[1], label=f"release (zero crossing) {tr:.1f} ms")
        ax.axvline(m["tu_s"] * 1e3, color="0.6", lw=0.8)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("shaft deflection [mm]")
        tu = m["tu_s"] * 1e3
        ax.set_title(("base case, Tu 116 ms" if case == "base" else f"posture met, Tu {tu:.1f} ms"), fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 4b: shaft deflection (Tmax 100 N m, EI 80 N m^2); grey line: end of the torque", fontsize=11)
    return fig


_SHAFT_STYLE = {"flexible": ("flexible shaft", _COLOURS[0], "-"), "rigid": ("rigid, same torque", _COLOURS[1], "--"),
                "rigid_matched": ("rigid, matched Hv", _COLOURS[2], "-.")}


def fig05(data) -> Any:
    fig = new_figure(11.0, 7.5)
    axes = fig.subplots(2, 2)
    hist, meta = data.tables["fig05"], data.meta
    for j, case in enumerate(("base", "posture")):
        cm = meta["cases"][case]
        for shaft, (label, colour, ls) in _SHAFT_STYLE.items():
            if shaft not in cm["swings"]:
                continue
            s = cm["swings"][shaft]
            h = _select(hist, **{"case [-]": case, "shaft [-]": shaft})
            t = _f(h["time [s]"]) * 1e3
            lab = f"{label}, Tmax {s['tmax_nm']:.1f} N m: Hv {s['head_speed_mps']:.2f} m/s"
            axes[0, j].plot(t, _f(h["head_speed [m/s]"]), ls, color=colour, label=lab)
            axes[1, j].plot(t, _f(h["theta1_minus_theta2 [rad]"]), ls, color=colour,
                            label=f"{label}: {s['theta1_impact_rad'] - s['theta2_impact_rad']:+.3f} rad at impact")
            axes[1, j].plot([s["impact_time_s"] * 1e3], [s["theta1_impact_rad"] - s["theta2_impact_rad"]], "o",
                            color=colour)
        tr = cm["swings"]["flexible"]["release_time_s"] * 1e3
        for ax in axes[:, j]:
            ax.axvline(tr, color="0.5", ls=":", lw=1)
            ax.grid(alpha=0.3)
            ax.set_xlabel("time [ms]")
        axes[0, j].set_ylabel("head speed [m/s]")
        axes[0, j].set_title(("base case, Tu 116 ms" if case == "base" else
                              f"posture met, Tu {cm['torque']['tu_s'] * 1e3:.1f} ms") + f"; release {tr:.1f} ms",
                             fontsize=10)
        axes[0, j].legend(fontsize=7.5, loc="upper left")
        axes[1, j].axhline(0.0, color="0.3", lw=0.8)
        axes[1, j].set_ylabel("theta1 - theta2 [rad] (> 0: arm leads)")
        axes[1, j].legend(fontsize=7.5)
    fig.suptitle("Fig. 5: rigid shaft (n_modes = 0, released at the flexible swing's release time) vs flexible",
                 fontsize=11)
    return fig


def _calibration_plot(data, table: str, label_col: str, per_key: str, label: Callable[[str, dict], str], title: str):
    fig = new_figure(7.5, 5.0)
    ax = fig.subplots()
    tab = data.tables[table]
    for k, (key, d) in enumerate(data.meta[per_key].items()):
        colour = _COLOURS[k]
        rows = _select(tab, **{label_col: float(key)})
        tm, hv = _f(rows["tmax [N m]"]), _f(rows["head_speed [m/s]"])
        infit = np.asarray(rows["in_fit [-]"], bool)
        ax.plot(tm, hv, "-", color=colour, lw=0.6, alpha=0.5)
        ax.plot(tm[~infit], hv[~infit], "o", mfc="none", color=colour, ms=4)
        fit = d["hv_vs_tmax_fit"]
        lab = label(key, d)
        if fit:
            lab += f": Hv = {fit['slope']:.3f} Tmax + {fit['intercept']:.2f}, R$^2$ = {fit['r_squared']:.4f}"
            x = np.array([tm[infit].min() - 10, tm[infit].max() + 10])
            ax.plot(x, fit["slope"] * x + fit["intercept"], "--", color=colour, lw=1.5)
        ax.plot(tm[infit], hv[infit], "o", color=colour, ms=5, label=lab)
    ax.axhspan(33, 42, color="0.9", zorder=0, label="33-42 m/s (the paper's range)")
    ax.set_xlabel("Tmax [N m]")
    ax.set_ylabel("head speed Hv [m/s] (posture condition met)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7.5, loc="lower right")
    ax.grid(alpha=0.3)
    return fig


def fig07(data) -> Any:
    return _calibration_plot(data, "fig07", "ei [N m^2]", "per_ei",
                             lambda k, d: f"EI {float(k):g} N m$^2$",
                             "Fig. 7: Hv against Tmax, theta_im = 3 pi/2 (light club: Ic "
                             f"{next(iter(data.meta['per_ei'].values()))['club']['ic_kgm2']:.4f} kg m$^2$)")


def fig08(data) -> Any:
    return _calibration_plot(data, "fig08", "ic [kg m^2]", "per_ic",
                             lambda k, d: f"Ic {float(k):g} kg m$^2$ (head {d['club']['head_mass_kg'] * 1e3:.0f} g)",
                             "Fig. 8: Hv against Tmax for three Ic, EI 70 N m$^2$, theta_im = 3 pi/2")


def fig09(data) -> Any:
    fig = new_figure(7.5, 5.0)
    ax = fig.subplots()
    tab = data.tables["fig09"]
    for k, (key, d) in enumerate(data.meta["per_ei"].items()):
        rows = _select(tab, **{"ei [N m^2]": float(key)})
        lab = f"EI {float(key):g} N m$^2$"
        if "posture_tu_s" in d:
            lab += f": 3 pi/2 at Tu {d['posture_tu_s'] * 1e3:.1f} ms, {d['slope_rad_per_s'] * 1e-3:.4f} rad/ms"
        ax.plot(_f(rows["tu [s]"]) * 1e3, _f(rows["theta_im [rad]"]), "-", color=_COLOURS[k], label=lab)
        if "posture_tu_s" in d:
            ax.plot([d["posture_tu_s"] * 1e3], [POSTURE_ANGLE_RAD], "o", color=_COLOURS[k])
    ax.axhline(POSTURE_ANGLE_RAD, color="0.2", ls="--", lw=1, label="3 pi/2 (Y0 axis downward)")
    ax.axvline(116.0, color="0.5", ls=":", lw=1, label="the paper's Tu 116 ms")
    ax.set_xlabel("Tu [ms]")
    ax.set_ylabel("theta_im [rad]")
    ax.set_title("Fig. 9: theta_im against Tu, Tmax 100 N m, Te 50 ms", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def fig10(data) -> Any:
    fig = new_figure(11.5, 4.8)
    ax, bx = fig.subplots(1, 2)
    tab, post = data.tables["fig10"], data.tables["fig10_posture"]
    for k, (key, d) in enumerate(data.meta["per_ic"].items()):
        colour = _COLOURS[k]
        rows = _select(tab, **{"ic [kg m^2]": float(key)})
        tu, hv = _f(rows["tu [s]"]) * 1e3, _f(rows["head_speed [m/s]"])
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
        prow = _select(post, **{"ic [kg m^2]": float(key)})
        phv, ptu = _f(prow["head_speed [m/s]"]), _f(prow["tu [s]"]) * 1e3
        infit = np.asarray(prow["in_fit [-]"], bool)
        bx.plot(phv[~infit], ptu[~infit], "o", mfc="none", color=colour, ms=4)
        tl = d.get("posture_curve_tu_line")
        lab2 = f"Ic {float(key):g}"
        if tl:
            x = np.array([phv[infit].min() - 1, phv[infit].max() + 1])
            bx.plot(x, (tl["slope"] * x + tl["intercept"]) * 1e3, "--", color=colour)
            lab2 += f": Tu = {tl['slope'] * 1e3:.1f} ms/(m/s) Hv + {tl['intercept'] * 1e3:.0f} ms, R$^2$ = {tl['r_squared']:.3f}"
        bx.plot(phv[infit], ptu[infit], "o", color=colour, ms=5, label=lab2)
    ax.set_xlabel("Tu [ms]")
    ax.set_ylabel("head speed Hv [m/s]")
    ax.set_title("(a) Hv against Tu at Tmax 100 N m (dot: posture met; thick: fit +-30 ms)", fontsize=9.5)
    ax.legend(fontsize=7.5, loc="lower right")
    ax.grid(alpha=0.3)
    bx.set_xlabel("head speed Hv [m/s] (posture condition met)")
    bx.set_ylabel("Tu [ms]")
    bx.set_title("(b) Tu against Hv along the posture curve (Tmax varies)", fontsize=9.5)
    bx.legend(fontsize=7.5)
    bx.grid(alpha=0.3)
    fig.suptitle("Fig. 10: Hv and Tu, EI 70 N m$^2$, three Ic", fontsize=11)
    return fig


def fig11(data) -> Any:
    fig = new_figure(7.5, 4.8)
    ax = fig.subplots()
    tab = data.tables["fig11"]
    ax.axhspan(-3, 3, color="0.92", zorder=0, label="+-3 % (the paper's band)")
    for k, (method, marker) in enumerate((("paper", "o"), ("exact", "s"))):
        r = _select(tab, **{"method [-]": method})
        v, e = _f(r["commanded_speed [m/s]"]), _f(r["e_hv [%]"])
        st = np.asarray(r["status [-]"], dtype=object)
        m = data.meta["methods"][method]
        ax.plot(v, e, marker + "-", color=_COLOURS[k], ms=6, lw=1,
                label=f"{method}'s method: max |e_hv| {m['max_abs_e_hv_percent']:.2f} %".replace("exact's", "exact"))
        bad = st == "posture_not_met"
        if bad.any():
            ax.plot(v[bad], e[bad], "x", color="k", ms=10, mew=2, label=f"{method}: posture not met")
        failed = st == "planning_error"
        for x in v[failed]:
            ax.axvline(x, color=_COLOURS[k], ls=":", lw=1)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel("commanded head speed Hvs [m/s]")
    ax.set_ylabel("e_hv = 100 (Hv - Hvs)/Hvs [%]")
    ax.set_title(f"Fig. 11: planner error, EI {data.meta['club']['shaft_ei_nm2']:g} N m$^2$, light club", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def _draw_frames(ax, frames: list[dict], head_radius_m: float) -> None:
    from matplotlib.patches import Circle

    n_swing = sum(f["kind"] == "swing" for f in frames)
    k = 0
    for f in frames:
        if f["kind"] == "swing":
            shade = 0.75 - 0.55 * (k / max(1, n_swing - 1))
            colour, lw, z = (shade, shade, shade), 0.8, 2
            k += 1
        elif f["kind"] == "impact":
            colour, lw, z = (0.85, 0.1, 0.1), 2.2, 4
        elif f["kind"] == "release":
            colour, lw, z = (0.1, 0.3, 0.9), 1.6, 3
        else:
            continue
        arm = np.array([f["shoulder"], f["wrist"]])
        grip = np.array([f["wrist"], f["shaft_root"]])
        ax.plot(arm[:, 0], arm[:, 1], "-", color=colour, lw=lw * 1.8, zorder=z)
        ax.plot(grip[:, 0], grip[:, 1], "-", color=colour, lw=lw * 1.4, zorder=z)
        ax.plot(f["shaft"][:, 0], f["shaft"][:, 1], "-", color=colour, lw=lw, zorder=z)
        ax.add_patch(Circle(tuple(f["head_centre"]), head_radius_m, fill=f["kind"] != "swing", fc=colour,
                            ec=colour, lw=lw * 0.7, zorder=z))


def _frames_from_table(tab: Mapping[str, list]) -> list[dict]:
    frame = np.asarray(tab["frame [-]"], int)
    kind, point = np.asarray(tab["kind [-]"], dtype=object), np.asarray(tab["point [-]"], dtype=object)
    t, x, y = _f(tab["time [s]"]), _f(tab["x [m]"]), _f(tab["y [m]"])
    out = []
    for k in np.unique(frame):
        m = frame == k
        pts = {p: np.column_stack([x[m][point[m] == p], y[m][point[m] == p]]) for p in
               ("shoulder", "wrist", "shaft_root", "shaft", "head_centre")}
        out.append({"kind": kind[m][0], "time_s": float(t[m][0]), "shoulder": pts["shoulder"][0],
                    "wrist": pts["wrist"][0], "shaft_root": pts["shaft_root"][0], "shaft": pts["shaft"],
                    "head_centre": pts["head_centre"][0]})
    return out


def _stick_axes(ax, title: str) -> None:
    ax.plot([0], [0], "ko", ms=4)
    ax.axvline(0.0, color="0.6", ls="--", lw=0.8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X0 [m]")
    ax.set_ylabel("Y0 [m] (in the swing plane)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.25)


def fig12(data) -> Any:
    fig = new_figure(7.0, 7.0)
    ax = fig.subplots()
    frames = _frames_from_table(data.tables["fig12"])
    _draw_frames(ax, frames, data.meta["head_radius_m"])
    pl = data.meta["plan"]
    ax.plot([], [], "-", color=(0.85, 0.1, 0.1), lw=2.2, label=f"impact {pl['impact_time_s'] * 1e3:.1f} ms, "
            f"Hv {pl['head_speed_mps']:.2f} m/s")
    ax.plot([], [], "-", color=(0.1, 0.3, 0.9), lw=1.6, label=f"release {pl['release_time_s'] * 1e3:.1f} ms")
    ax.plot([], [], "-", color="0.5", lw=0.8, label="every 10 ms (light: early)")
    _stick_axes(ax, f"Fig. 12: exact plan for {pl['commanded_speed_mps']:g} m/s: Tmax {pl['tmax_nm']:.1f} N m, "
                    f"Tu {pl['tu_s'] * 1e3:.1f} ms, theta_im error {pl['theta_im_error_rad']:+.1e} rad")
    ax.legend(fontsize=8, loc="upper right")
    return fig


FIGURE_FUNCTIONS: Mapping[str, Callable[[Any], Any]] = {
    "fig04": fig04, "fig04b": fig04b, "fig05": fig05, "fig07": fig07, "fig08": fig08, "fig09": fig09,
    "fig10": fig10, "fig11": fig11, "fig12": fig12,
}


def render(data) -> dict[str, bytes]:
    """Draw the figure named ``data.name`` and return {"png": bytes, "svg": bytes}."""
    fig = FIGURE_FUNCTIONS[data.name](data)
    return figure_bytes(fig)


def stick_picture(result, every_s: float = 0.010, n_points: int = 31, ax=None):
    """Stick picture of any swing: arm, grip part, deflected shaft and head every ``every_s``.

    Returns the Figure (a new one unless ``ax`` is given). The impact posture is red.
    """
    from .study.analyses import stick_geometry

    club, robot, modes = result.club, result.robot, result.modes
    x = np.linspace(0.0, club.shaft_length_m, n_points)
    t = result.time_s
    t_end = result.impact_time_s if math.isfinite(result.impact_time_s) else float(t[-1])
    states = [("swing", result.states[int(np.argmin(np.abs(t - tf)))]) for tf in np.arange(0.0, t_end, every_s)]
    for name in ("release", "impact"):
        ev = result.events.get(name)
        if ev is not None:
            states.append((name, ev.state))
    frames = []
    for kind, s in states:
        g = stick_geometry(club, modes, np.asarray(s), robot.arm_length_m, robot.grip_length_m, x)
        frames.append({"kind": kind, **g})
    fig = None
    if ax is None:
        fig = new_figure(7.0, 7.0)
        ax = fig.subplots()
    _draw_frames(ax, frames, club.head_radius_m)
    _stick_axes(ax, f"swing: Hv {result.head_speed_mps:.2f} m/s")
    return fig if fig is not None else ax.figure
