"""Generic drawing helpers and the stick picture of a swing (matplotlib, Agg).

matplotlib is imported lazily, inside the functions, and only through
:class:`matplotlib.figure.Figure` on an Agg canvas: no pyplot, no global backend switch,
so importing :mod:`flexswing.plot` costs nothing and plotting works without a display.

:func:`new_figure` and :func:`figure_bytes` make and serialise a figure;
:func:`draw_stick_frames` draws the frames of :func:`flexswing.kinematics.stick_frames`
and :func:`stick_picture` draws any :class:`~flexswing.SwingResult`. The reproduction's
figures (:mod:`flexswing.study.figures`) draw with these. This module reads the core only
(:mod:`flexswing.kinematics`), never the study. Units are converted here, at the edge.
"""

from __future__ import annotations

import io
from typing import Sequence

import numpy as np

from .kinematics import stick_frames

COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
IMPACT_COLOUR = (0.85, 0.1, 0.1)
RELEASE_COLOUR = (0.1, 0.3, 0.9)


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


__all__ = ["COLOURS", "new_figure", "figure_bytes", "draw_stick_frames", "stick_axes", "stick_picture"]
