"""Generic drawing helpers and the stick picture of a swing (matplotlib, Agg).

matplotlib is imported lazily, inside the functions, and only through
:class:`matplotlib.figure.Figure` on an Agg canvas: no pyplot, no global backend switch,
so importing :mod:`flexswing.plot` costs nothing and plotting works without a display.

:func:`new_figure` and :func:`figure_bytes` make and serialise a figure;
:func:`draw_stick_frames` draws the frames of :func:`flexswing.core.kinematics.stick_frames`
and :func:`stick_picture` draws any :class:`~flexswing.SwingResult`; :func:`plot_club`
draws clubs along their length (EI, mass per length, mode shapes in the robot) and
:func:`plot_compare` the planned swings of several clubs side by side. The reproduction's
figures (:mod:`flexswing.study.figures`) draw with these. This module reads the core only
(:mod:`flexswing.core.kinematics`; :mod:`flexswing.clubs.fitting`, :mod:`flexswing.core.modes` and
:mod:`flexswing.simulator.swing` lazily, for the club and comparison figures), never the study.
Units are converted here, at the edge.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Sequence

import numpy as np

from flexswing.core.kinematics import stick_frames
from flexswing.clubs.units import GRAM_KG, INCH_M

COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
IMPACT_COLOUR = (0.85, 0.1, 0.1)
RELEASE_COLOUR = (0.1, 0.3, 0.9)


def new_figure(width_in: float = 7.0, height_in: float = 4.5, dpi: float = 110):
    """A matplotlib Figure on an Agg canvas (no pyplot state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=dpi, layout="constrained")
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


def draw_stick_frames(ax, frames: Sequence[dict], head_radius_m: float) -> None:
    """Draw stick frames (kind "swing" grey, light to dark; "release" blue; "impact" red; others skipped)."""
    from matplotlib.patches import Circle

    n_swing = sum(f["kind"] == "swing" for f in frames)
    k = 0
    for f in frames:
        if f["kind"] == "swing":
            shade = 0.75 - 0.55 * (k / max(1, n_swing - 1))
            colour, lw, z = (shade, shade, shade), 0.8, 2
            k += 1
        elif f["kind"] == "impact":
            colour, lw, z = IMPACT_COLOUR, 2.2, 4
        elif f["kind"] == "release":
            colour, lw, z = RELEASE_COLOUR, 1.6, 3
        else:
            continue
        arm = np.array([f["shoulder"], f["wrist"]])
        grip = np.array([f["wrist"], f["shaft_root"]])
        ax.plot(arm[:, 0], arm[:, 1], "-", color=colour, lw=lw * 1.8, zorder=z)
        ax.plot(grip[:, 0], grip[:, 1], "-", color=colour, lw=lw * 1.4, zorder=z)
        ax.plot(f["shaft"][:, 0], f["shaft"][:, 1], "-", color=colour, lw=lw, zorder=z)
        ax.add_patch(Circle(tuple(f["head_centre"]), head_radius_m, fill=f["kind"] != "swing", fc=colour,
                            ec=colour, lw=lw * 0.7, zorder=z))


def stick_axes(ax, title: str) -> None:
    """The shoulder, the Y0 axis, equal (to scale) axes and their labels."""
    ax.plot([0], [0], "ko", ms=4)
    ax.axvline(0.0, color="0.6", ls="--", lw=0.8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X0 [m]")
    ax.set_ylabel("Y0 [m] (in the swing plane)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.25)


def stick_picture(result, every_s: float = 0.010, n_points: int = 31, ax=None):
    """Stick picture of any swing: arm, grip part, deflected shaft and head every ``every_s``.

    Returns the Figure (a new one unless ``ax`` is given). The impact posture is red.
    """
    frames = stick_frames(result, every_s, n_points, events=("release", "impact"))
    fig = None
    if ax is None:
        fig = new_figure(7.0, 7.0)
        ax = fig.subplots()
    draw_stick_frames(ax, frames, result.club.head_radius_m)
    stick_axes(ax, f"swing: Hv {result.head_speed_mps:.2f} m/s")
    return fig if fig is not None else ax.figure


def labelled_vline(ax, x: float, text: str, *, color="k", ls=(0, (5, 2)), lw: float = 1.3, side: str = "left",
                   zorder: float = 5, fontsize: float = 8):
    """A vertical line at ``x`` drawn above the curves, its label written along it at the top of
    the axes on ``side`` ("left" or "right") on a white ground, so that it stays legible beside
    another line a few units away; a label without its own width and a margin between the line
    and the axes' edge (in points, on the axes' width before the layout, which only widens
    them) goes to the other side. Returns the line (give it a legend label with ``set_label``)."""
    lo, hi = ax.get_xlim()
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72.0
    label_pt = 2.0 + 1.5 * fontsize + 6.0   # the offset, the rotated text on its ground, a margin to the edge
    room = label_pt / width_pt * (hi - lo)
    if side == "right" and x > hi - room:
        side = "left"
    elif side == "left" and x < lo + room:
        side = "right"
    line = ax.axvline(x, color=color, ls=ls, lw=lw, zorder=zorder)
    dx = -2 if side == "left" else 2
    ax.annotate(text, xy=(x, 1.0), xycoords=("data", "axes fraction"), xytext=(dx, -4), textcoords="offset points",
                ha="right" if side == "left" else "left", va="top", rotation=90, fontsize=fontsize, color=color,
                zorder=zorder + 1, bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85})
    return line


# --- saving ---------------------------------------------------------------------------------
_METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None}}


def save_figure(fig, path, folder=None) -> Path:
    """Write a figure to ``path`` atomically, the format from its suffix (.png, .svg, .pdf), no timestamps.

    With ``folder``, ``path`` is a name inside that output folder, written in place, never
    through a link out of it (:func:`flexswing.common.files.write_inside`).
    """
    import matplotlib

    from flexswing.common.files import atomic_write, write_inside

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "flexswing", "svg.fonttype": "path"}):
        fig.savefig(buf, format=fmt, metadata=_METADATA.get(fmt))
    if folder is not None:
        return write_inside(folder, path, buf.getvalue())
    atomic_write(path, buf.getvalue())
    return path


def _legend_outside(ax, **kw):
    """A legend to the right of the axes (never over the data)."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8,
                     frameon=False, **kw)


# --- clubs along their length ---------------------------------------------------------------
MODE_STYLES = ("-", "--", ":", "-.")
MODE_SCALES = ("peak", "tip")


def club_figure(builds, robot=None, n_modes: int = 3, labels: Sequence[str] | None = None,
                mode_scale: str = "peak"):
    """The Figure of :func:`plot_club` (not saved): three panels sharing x from the butt [in].

    Panel 1 (top): EI(x) [N m^2] of the shaft. Panel 2: mass per length [g/in] of shaft
    and grip (:meth:`~flexswing.clubs.fitting.ClubBuild.distributed`). Panel 3: the first
    ``n_modes`` mode shapes of the club in the robot (:func:`~flexswing.clubs.fitting.robot_club`),
    drawn from the robot's clamp out to the shaft's tip, the legend giving each mode's
    frequency in Hz and cpm. ``mode_scale`` "peak" scales each mode to a largest
    |phi| of 1 with the tip deflection positive; "tip" to a unit tip deflection (higher modes
    then reach tens, since a heavy head nearly pins the tip). Thin vertical lines mark the
    5 in analyzer clamp and the robot clamp. Colour per build, line style per mode; with
    several builds the earlier ones are drawn wider, so curves that coincide stay visible.
    Two figure legends, outside the panels: the builds and clamp marks above, the modes
    (a column per build) below.

    Lines per axes (``ax.lines``), for ``b`` builds with ``c`` distinct robot clamps:
    panels 1 and 2 hold ``b + 1 + c`` (a curve per build, the clamp lines), panel 3
    ``b * n_modes + 2 + c`` (a zero line too).
    """
    from matplotlib.lines import Line2D

    from flexswing.clubs.fitting import DEFAULT_CLAMP_M, ClubBuild, robot_clamp_m, robot_club
    from flexswing.core.modes import shaft_modes
    from flexswing.core.specs import Robot, SpecError

    builds = [builds] if isinstance(builds, ClubBuild) else list(builds)
    if not builds:
        raise SpecError("builds", builds, "one ClubBuild or more")
    if mode_scale not in MODE_SCALES:
        raise SpecError("mode_scale", mode_scale, " or ".join(repr(m) for m in MODE_SCALES))
    if labels is None:
        labels = [b.name or f"club {k + 1}" for k, b in enumerate(builds)]
    if len(labels) != len(builds):
        raise SpecError("labels", f"{len(labels)} labels", f"one per build ({len(builds)})")
    robot = Robot() if robot is None else robot
    several = len(builds) > 1

    fig = new_figure(7.5, 8.5)
    ax_ei, ax_m, ax_phi = fig.subplots(3, 1, sharex=True)
    clamps, mode_handles = [], []
    for k, (build, label) in enumerate(zip(builds, labels)):
        colour = COLOURS[k % len(COLOURS)]
        # earlier builds drawn wider, so curves that coincide (same mass, normalised modes) stay visible
        lw = 1.2 + 1.6 * (len(builds) - 1 - k) / max(1, len(builds) - 1) if several else 1.6
        shaft, whole = build.shaft, build.distributed()
        # the tables are piecewise linear: their stations draw them exactly (the grip's steps too)
        ax_ei.plot(np.asarray(shaft.x_m) / INCH_M, shaft.ei_nm2, "-", color=colour, lw=lw, label=label)
        ax_m.plot(np.asarray(whole.x_m) / INCH_M, np.asarray(whole.mass_per_length_kg_m) * INCH_M / GRAM_KG, "-",
                  color=colour, lw=lw, label=label)

        xc = robot_clamp_m(build, robot)
        clamps.append(xc)
        club = robot_club(build, robot)
        modes = shaft_modes(club, n_modes)
        length = club.shaft_profile.length_m if club.shaft_profile is not None else club.shaft_length_m
        x = np.linspace(0.0, length, 241)
        phi = modes.shape(x)
        if several:   # a column of the legend per build, headed by its label
            mode_handles.append(Line2D([], [], lw=0.0, label=label))
        for i in range(n_modes):
            tip = phi[i, -1]
            scale = tip if mode_scale == "tip" else math.copysign(np.max(np.abs(phi[i])), tip)
            f_hz = float(modes.frequencies_hz[i])
            text = f"mode {i + 1}: {f_hz:.2f} Hz ({60.0 * f_hz:.0f} cpm)"
            line, = ax_phi.plot((xc + x) / INCH_M, phi[i] / scale, MODE_STYLES[i % len(MODE_STYLES)], color=colour,
                                lw=lw, label=text)
            mode_handles.append(line)

    marks = [(DEFAULT_CLAMP_M, f"analyzer clamp ({DEFAULT_CLAMP_M / INCH_M:g} in)", "--")]
    marks += [(xc, f"robot clamp ({xc / INCH_M:.2f} in)", ":") for xc in sorted(set(clamps))]
    for ax in (ax_ei, ax_m, ax_phi):
        for xm, text, style in marks:
            ax.axvline(xm / INCH_M, color="0.45", lw=0.8, ls=style, label=text if ax is ax_ei else None)
        ax.grid(alpha=0.25)
    ax_phi.axhline(0.0, color="0.6", lw=0.6)

    ax_ei.set_ylim(bottom=0.0)
    ax_m.set_ylabel("mass per length [g/in]\n(shaft + grip)")
    ax_m.set_ylim(bottom=0.0)
    ax_phi.set_ylabel(r"mode shape $\phi_i / \phi_i(\mathrm{tip})$" if mode_scale == "tip"
                      else r"mode shape $\phi_i / \max|\phi_i|$")
    ax_phi.set_xlabel("distance from the butt [in]")
    ax_phi.set_xlim(left=0.0)
    ax_ei.set_ylabel("shaft EI [N m$^2$]")
    ax_phi.set_title("in the robot: rigid up to the robot clamp, flexible beyond it", fontsize=9)
    # legends outside the data: builds and clamp marks above the panels, the modes below them
    entries = len(builds) + len(marks)
    fig.legend(*ax_ei.get_legend_handles_labels(), loc="outside upper center", ncol=min(entries, 3), fontsize=8,
               frameon=False)
    fig.legend(handles=mode_handles, loc="outside lower center", ncol=len(builds) if several else min(n_modes, 3),
               fontsize=8, frameon=False, title="natural frequencies in the robot", title_fontsize=8)
    return fig


def plot_club(builds, path, robot=None, n_modes: int = 3, labels: Sequence[str] | None = None,
              mode_scale: str = "peak") -> Path:
    """Draw one club or several (overlaid) along their length and save the figure to ``path``.

    Parameters
    ----------
    builds : a :class:`~flexswing.clubs.fitting.ClubBuild` or a list of them.
    path : the file to write (.png; .svg and .pdf work too).
    robot : the robot that holds the club (default: the paper's, Table 1).
    n_modes : how many mode shapes to draw.
    labels : one per build; default ``build.name``, or "club N".
    mode_scale : "peak" (largest |phi| 1, tip positive) or "tip" (unit tip deflection).

    Returns the path written. See :func:`club_figure` for the panels.

    Examples
    --------
    >>> import flexswing, tempfile, pathlib
    >>> from flexswing.clubs.fitting import build_from_club
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "club.png"
    >>> plot_club(build_from_club(flexswing.Club()), out).stat().st_size > 10_000
    True
    """
    return save_figure(club_figure(builds, robot, n_modes, labels, mode_scale), path)


# --- planned swings side by side ------------------------------------------------------------
_COMPARE_HISTORIES = ("time_s", "head_speed_mps", "tip_deflection_m", "torque_nm")


def swing_histories(swing) -> dict[str, np.ndarray]:
    """Time, head speed, tip deflection and torque histories of a swing, re-simulated when it kept events only.

    The swing is re-run from its own inputs (club, torque, robot, release rule, options and
    integrator), so the histories are those of the same swing.
    """
    h = swing.histories
    if not all(name in h for name in _COMPARE_HISTORIES):
        from flexswing.simulator.integrators import ExactEngine
        from flexswing.simulator.swing import simulate, simulate_exact_result

        if isinstance(swing.integrator, ExactEngine):
            e = swing.integrator
            swing = simulate_exact_result(swing.club, swing.torque, swing.robot, swing.release, swing.options,
                                          n_elements=e.n_elements, dt_s=e.dt_s, axial_stiffness_n=e.axial_stiffness_n)
        else:
            swing = simulate(swing.club, swing.torque, swing.robot, swing.release, swing.options,
                             integrator=swing.integrator)
        h = swing.histories
    return {name: np.asarray(h[name]) for name in _COMPARE_HISTORIES}


def compare_figure(plans: Sequence, labels: Sequence[str]):
    """The Figure of :func:`plot_compare` (not saved): three panels sharing time [ms].

    Head speed Hv [m/s], tip deflection [mm] and the planned shoulder torque [N m] of each
    plan's swing, from the start to its impact, one colour per club; a circle marks the
    release and a star the impact. A dashed line on the speed panel marks each distinct
    commanded speed.

    Lines per axes (``ax.lines``), for ``p`` plans with ``s`` distinct commanded speeds:
    3 per plan (the curve, its release and impact markers), plus ``s`` on the speed panel
    and a zero line on the deflection panel.
    """
    from matplotlib.lines import Line2D

    from flexswing.core.specs import SpecError

    plans = list(plans)
    labels = list(labels)
    if not plans:
        raise SpecError("plans", plans, "one SwingPlan or more")
    if len(labels) != len(plans):
        raise SpecError("labels", f"{len(labels)} labels", f"one per plan ({len(plans)})")

    fig = new_figure(8.0, 7.5)
    ax_v, ax_d, ax_t = fig.subplots(3, 1, sharex=True)
    panels = ((ax_v, "head_speed_mps", 1.0), (ax_d, "tip_deflection_m", 1.0e3), (ax_t, "torque_nm", 1.0))
    for k, (p, label) in enumerate(zip(plans, labels)):
        colour = COLOURS[k % len(COLOURS)]
        h = swing_histories(p.swing)
        t = h["time_s"]
        t_rel, t_imp = p.swing.release_time_s, p.swing.impact_time_s
        shown = t <= t_imp if math.isfinite(t_imp) else np.ones_like(t, dtype=bool)
        for ax, name, factor in panels:
            y = h[name] * factor
            ts, ys = t[shown], y[shown]
            if math.isfinite(t_imp):   # end the curve on the located impact, not the last step before it
                ts, ys = np.append(ts, t_imp), np.append(ys, np.interp(t_imp, t, y))
            if ax is ax_v:
                text = f"{label}: Hv {p.head_speed_mps:.2f} m/s"
            elif ax is ax_t:
                text = f"{label}: Tmax {p.tmax_nm:.1f} N m, Tu {1e3 * p.tu_s:.0f} ms"
            else:
                text = f"{label}: max |tip| {1e3 * p.swing.max_tip_deflection_m:.0f} mm"
            ax.plot(1e3 * ts, ys, "-", color=colour, lw=1.5, label=text)
            for t_ev, marker, size in ((t_rel, "o", 6), (t_imp, "*", 10)):
                if math.isfinite(t_ev):
                    ax.plot([1e3 * t_ev], [np.interp(t_ev, t, y)], marker, color=colour, ms=size, mec="k", mew=0.6,
                            zorder=5)
                else:   # keep one marker line per event and plan, so a figure's structure does not vary
                    ax.plot([], [], marker, color=colour)

    for speed in sorted({p.commanded_speed_mps for p in plans}):
        ax_v.axhline(speed, color="0.45", lw=0.8, ls="--")
    ax_d.axhline(0.0, color="0.6", lw=0.6)
    for ax in (ax_v, ax_d, ax_t):
        ax.grid(alpha=0.25)
    events = [Line2D([], [], ls="none", marker="o", color="0.7", mec="k", mew=0.6, ms=6, label="release"),
              Line2D([], [], ls="none", marker="*", color="0.7", mec="k", mew=0.6, ms=10, label="impact"),
              Line2D([], [], color="0.45", lw=0.8, ls="--", label="commanded Hv")]
    handles, texts = ax_v.get_legend_handles_labels()
    _legend_outside(ax_v, handles=handles + events, labels=texts + [e.get_label() for e in events])
    _legend_outside(ax_d)
    _legend_outside(ax_t)
    speeds = ", ".join(f"{s:g}" for s in sorted({p.commanded_speed_mps for p in plans}))
    ax_v.set_title(f"planned swings for a commanded head speed of {speeds} m/s", fontsize=10)
    ax_v.set_ylabel("head speed Hv [m/s]")
    ax_d.set_ylabel("tip deflection [mm] (+ lead)")
    ax_t.set_ylabel("shoulder torque [N m]")
    ax_t.set_xlabel("time [ms]")
    ax_t.set_xlim(left=0.0)
    return fig


def plot_compare(plans: Sequence, labels: Sequence[str], path, folder=None) -> Path:
    """Draw the planned swings of several clubs side by side and save the figure to ``path``.

    ``plans`` are :class:`~flexswing.SwingPlan` objects (usually one commanded speed),
    ``labels`` one per plan; with ``folder``, ``path`` is a name inside it (:func:`save_figure`). Returns
    the path written; see :func:`compare_figure` for the panels.
    """
    return save_figure(compare_figure(plans, labels), path, folder)


# --- an identification: measured against fitted ------------------------------------------
def identification_figure(identification):
    """The Figure of :func:`plot_identification` (not saved): time [ms] on every panel.

    Top: theta1 and theta2 [deg], measured (dots) and fitted (lines). Middle: their
    residuals, fitted minus measured [mrad]. Bottom: the tip deflection [mm], measured
    (dots, when the record has it) and fitted. A dotted line marks the logged release.
    The title gives each fitted parameter with its standard uncertainty.
    """
    ident = identification
    m, fit = ident.measured, ident.fitted
    t_ms = 1e3 * m.time_s
    fig = new_figure(8.0, 8.0)
    ax_a, ax_r, ax_d = fig.subplots(3, 1, sharex=True)
    size = max(1.0, min(6.0, 2000.0 / max(m.time_s.size, 1)))
    for k, (name, label) in enumerate((("theta1_rad", "theta1"), ("theta2_rad", "theta2"))):
        colour = COLOURS[k]
        data = getattr(m, name)
        ax_a.plot(t_ms, np.degrees(data), ".", color=colour, ms=size, alpha=0.5, label=f"{label} measured")
        ax_a.plot(t_ms, np.degrees(fit[name]), "-", color=colour, lw=1.2, label=f"{label} fitted")
        ax_r.plot(t_ms, 1e3 * (fit[name] - data), "-", color=colour, lw=0.8,
                  label=f"{label}: RMS {1e3 * ident.residual_rms[name]:.3g} mrad")
    if m.tip_deflection_m is not None:
        ax_d.plot(t_ms, 1e3 * m.tip_deflection_m, ".", color=COLOURS[2], ms=size, alpha=0.5, label="measured")
        ax_d.plot(t_ms, 1e3 * fit["tip_deflection_m"], "-", color=COLOURS[3], lw=1.2,
                  label=f"fitted: RMS {1e3 * ident.residual_rms['tip_deflection_m']:.3g} mm")
    else:
        ax_d.plot(t_ms, 1e3 * fit["tip_deflection_m"], "-", color=COLOURS[3], lw=1.2,
                  label="fitted (not measured)")
    for ax in (ax_a, ax_r, ax_d):
        if m.release_time_s is not None:
            ax.axvline(1e3 * m.release_time_s, color=RELEASE_COLOUR, lw=0.8, ls=":",
                       label="logged release" if ax is ax_a else None)
        ax.grid(alpha=0.25)
        _legend_outside(ax)
    ax_r.axhline(0.0, color="0.6", lw=0.6)
    ax_d.axhline(0.0, color="0.6", lw=0.6)
    units = {"ei": ("EI", 1.0, " N m^2"), "head_mass": ("head", 1e3, " g"), "ic": ("Ic", 1.0, " kg m^2"),
             "torque_gain": ("gain", 1.0, "")}
    parts = []
    for name in ident.parameters:
        label, f, unit = units[name]
        value, sigma = ident.estimates.get(name), ident.uncertainties.get(name)
        parts.append(f"{label} not determined" if value is None
                     else f"{label} {f * value:.4g} +/- {f * sigma:.2g}{unit}")
    ax_a.set_title("identified: " + ", ".join(parts), fontsize=9)
    ax_a.set_ylabel("angle [deg]")
    ax_r.set_ylabel("fitted - measured [mrad]")
    ax_d.set_ylabel("tip deflection [mm] (+ lead)")
    ax_d.set_xlabel("time [ms]")
    ax_d.set_xlim(left=0.0)
    return fig


def plot_identification(identification, path) -> Path:
    """Draw a measured swing against the identified model's and save the figure to ``path``.

    ``identification`` is a :class:`~flexswing.lab.identify.Identification`; returns the path
    written. See :func:`identification_figure` for the panels.
    """
    return save_figure(identification_figure(identification), path)


__all__ = ["COLOURS", "new_figure", "figure_bytes", "save_figure", "draw_stick_frames", "stick_axes", "stick_picture",
           "labelled_vline",
           "club_figure", "plot_club", "swing_histories", "compare_figure", "plot_compare", "identification_figure",
           "plot_identification"]


# --- a fit: the ball speed over a grid of clubs ------------------------------------------------
def _axis_text(key: str) -> str:
    """A fit axis's label: its club flag's description (``head_g`` -> "head mass [g]")."""
    from flexswing.clubs.entries import ENTRIES

    entry = {e.key: e for e in ENTRIES}.get(key)
    return entry.file_text if entry is not None and entry.file_text else key


MAP_SPAN = 0.10   # a fit's map colours the ball speeds within 10 % of each swinger's best (lower ones as the lowest)


def fit_figure(table, axes: Sequence[str], optima: Sequence[dict]):
    """The Figure of a fit (:func:`flexswing.sweeps.fit_summary`'s ``optima``), one panel per swinger.

    Two axes or more: the ball speed [m/s] as a colour map over the first two (the others at the
    optimum's values) over the top MAP_SPAN of the swinger's, the optimum a star, the clubs within
    the flat fraction of it inside a white line, the edge of the shaft model's validated range a
    red dotted line, iso-lines of swingweight (labelled D0, D2, ...). One axis: the ball speed against it, the
    optimum a star. A swinger with no planned club is an empty panel that says so.
    """
    from flexswing.clubs.units import swingweight_label
    from flexswing.sweeps import FLAT_FRACTION

    n = max(1, len(optima))
    fig = new_figure(max(5.5, 4.2 * n + 0.8), 4.4)
    panels = np.atleast_1d(fig.subplots(1, n, squeeze=False)[0])
    for ax, o in zip(panels, optima):
        rows = table[table["swinger"] == o["swinger"]]
        best = o["optimum"]
        ax.set_title(f"{o['swinger']}", fontsize=10)
        if best is None:
            ax.text(0.5, 0.5, "no club planned\nat this swinger's capacity", ha="center", va="center",
                    transform=ax.transAxes)
            continue
        ok = rows["status"] == "ok"
        if len(axes) == 1:
            x = rows[axes[0]].to_numpy(float)
            y = np.where(ok, rows["ball_speed_mps"].to_numpy(float), np.nan)
            ax.plot(x, y, "-o", ms=3, lw=1.2)
            ax.plot([best[axes[0]]], [best["ball_speed_mps"]], "*", ms=14, color="gold", mec="k", zorder=5)
            ax.set_xlabel(_axis_text(axes[0]))
            ax.set_ylabel("ball speed [m/s]")
            ax.grid(alpha=0.25)
            continue
        for other in axes[2:]:   # the map's slice through the optimum
            rows, ok = rows[rows[other] == best[other]], ok[rows[other] == best[other]]
        xs = np.unique(rows[axes[0]].to_numpy(float))
        ys = np.unique(rows[axes[1]].to_numpy(float))
        grid = {name: np.full((ys.size, xs.size), np.nan) for name in ("ball_speed_mps", "swingweight_gin", "beyond")}
        ix = np.searchsorted(xs, rows[axes[0]].to_numpy(float))
        iy = np.searchsorted(ys, rows[axes[1]].to_numpy(float))
        grid["ball_speed_mps"][iy, ix] = np.where(ok, rows["ball_speed_mps"].to_numpy(float), np.nan)
        grid["swingweight_gin"][iy, ix] = rows["swingweight_gin"].to_numpy(float)
        grid["beyond"][iy, ix] = (rows["warnings"].astype(str) != "").to_numpy(float)
        top = best["ball_speed_mps"]   # the colours span the top tenth: a far-off branch is not the scale
        mesh = ax.pcolormesh(xs, ys, grid["ball_speed_mps"], shading="nearest", cmap="viridis",
                             vmin=(1.0 - MAP_SPAN) * top, vmax=top)
        fig.colorbar(mesh, ax=ax, label="ball speed [m/s]", shrink=0.9, extend="min")
        if xs.size > 1 and ys.size > 1:
            level = (1.0 - FLAT_FRACTION) * top
            if np.nanmax(grid["ball_speed_mps"]) > level > np.nanmin(grid["ball_speed_mps"]):
                ax.contour(xs, ys, grid["ball_speed_mps"], levels=[level], colors="w", linewidths=1.4)
            if 0.0 < np.nanmax(grid["beyond"]) and np.nanmin(grid["beyond"]) < 1.0:
                ax.contour(xs, ys, grid["beyond"], levels=[0.5], colors="r", linewidths=1.0, linestyles=":")
            sw = grid["swingweight_gin"]
            if np.isfinite(sw).all() and np.ptp(sw) > 0:
                iso = ax.contour(xs, ys, sw, levels=6, colors="0.85", linewidths=0.7, linestyles="--")
                ax.clabel(iso, fmt=lambda v: swingweight_label(v), fontsize=7)
        ax.plot([best[axes[0]]], [best[axes[1]]], "*", ms=15, color="gold", mec="k", zorder=5)
        ax.set_title(f"{o['swinger']}: best {best['ball_speed_mps']:.1f} m/s at {best[axes[0]]:g}, {best[axes[1]]:g}",
                     fontsize=9)
        ax.set_xlabel(_axis_text(axes[0]))
        ax.set_ylabel(_axis_text(axes[1]))
    if len(axes) == 1:
        fig.suptitle("ball speed at each swinger's capacity (the star: the best)", fontsize=9)
    else:
        import textwrap

        key = (f"white: within {100 * FLAT_FRACTION:g} % of the best; dashed: swingweight; red dots: where the "
               "shaft model's validated range ends")
        width = int(12 * fig.get_figwidth())   # characters a line of 9 pt text holds
        fig.suptitle("ball speed at each swinger's capacity\n" + textwrap.fill(key, width), fontsize=9)
    return fig
