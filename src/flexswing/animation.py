"""The animation of one or more swings (``flexswing animate``): arm, grip part, bent shaft, head and
the head's path, frame by frame, written as MP4 (matplotlib's ffmpeg writer) or GIF (Pillow).

A thin layer over the core: every frame's geometry is :func:`flexswing.core.kinematics.frames_at`
(the shaft's real shape from the modes at that time, or K times its deflection with
``exaggerate=K``); nothing here computes physics. :func:`frame_times` says when the frames are,
:class:`SwingScene` builds the figure once and moves its artists to frame ``k``
(:meth:`SwingScene.show`), so that a test reads what a frame draws
(:meth:`SwingScene.drawn`), and :func:`write_animation` writes the frames. matplotlib and Pillow
are imported lazily, as in :mod:`flexswing.plot`, whose look (colours, axes) this reuses.
"""

from __future__ import annotations

import math
import os
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from flexswing.core import kinematics
from flexswing.core.kinematics import drawn_end_s, frames_at
from flexswing.plot import COLOURS, IMPACT_COLOUR, RELEASE_COLOUR, new_figure, save_figure, stick_axes

DEFAULT_FPS = 60.0
DEFAULT_SLOW_MOTION = 20.0
MAX_FPS = 240.0
MAX_FRAMES = 20_000        # an MP4's frames (some 10 min of video at 30 fps)
MAX_GIF_FRAMES = 3_000     # a GIF's: Pillow holds every frame (0.4 MB each at 800x480) until it writes the file
MAX_EXAGGERATION = 50.0
LAYOUTS = ("overlay", "side-by-side")
WRITERS = {".mp4": "ffmpeg MP4 writer (H.264)", ".gif": "Pillow GIF writer"}
PANEL_PX = (640, 480)      # one axes' part of a frame [px] at DPI; side by side, each further club adds SIDE_PANEL_PX
SIDE_PANEL_PX = 420
READOUT_PX = 160           # the readouts' column, right of the axes
DPI = 100


def frame_count(end_s: float, fps: float, slow_motion: float) -> int:
    """How many frames :func:`frame_times` gives (without building them)."""
    return kinematics.frame_count(end_s, 1.0 / (fps * slow_motion))


def frame_times(end_s: float, fps: float, slow_motion: float) -> np.ndarray:
    """The swing times of the frames [s], 1/(fps*slow_motion) apart up to ``end_s`` and ``end_s``
    itself (:func:`flexswing.core.kinematics.frame_times`): a 0.5 s swing at 60 fps in slow motion x20
    is 600 steps, 601 frames."""
    return kinematics.frame_times(end_s, 1.0 / (fps * slow_motion))


def gif_delay_cs(fps: float) -> int:
    """A GIF frame's delay in 1/100 s for ``fps``: GIF counts in centiseconds and browsers slow
    delays under 2 cs to 10 cs, so a GIF plays at 100 / this (50 fps for 60)."""
    return max(2, round(100.0 / fps))


@dataclass
class _ClubArtists:
    arm: object
    grip: object
    shaft: object
    head: object
    path: object
    release: object
    impact: object
    speed: object


class SwingScene:
    """The figure of an animation and its artists, built once; :meth:`show` moves them to frame ``k``.

    ``swings`` are ``(label, result)`` pairs (results with histories); ``times_s`` the frames'
    swing times (:func:`frame_times`), the same for every club: a club whose swing ended earlier
    holds its last frame. ``status_lines`` (one per club, "" for none) are written on the
    figure (a swing that did not reach impact says so). ``layout`` "overlay" draws every club
    from one shoulder, "side-by-side" one axes per club on the same scale. ``exaggerate`` K
    multiplies the shaft's deflection (1: its real shape) and the figure says so.
    """

    def __init__(self, swings: Sequence[tuple[str, object]], times_s: Sequence[float], *,
                 status_lines: Sequence[str] | None = None, layout: str = "overlay", exaggerate: float = 1.0,
                 slow_motion: float | None = None, n_points: int = 31):
        from matplotlib.patches import Circle

        if layout not in LAYOUTS:
            raise ValueError(f"layout {layout!r}: one of {', '.join(LAYOUTS)}")
        self.labels = [label for label, _ in swings]
        self.results = [result for _, result in swings]
        self.times_s = np.asarray(times_s, float)
        self.exaggerate = float(exaggerate)
        self.layout = layout
        self.frames, self.speeds, self.events = [], [], []
        for result in self.results:
            end = drawn_end_s(result)
            clipped = np.minimum(self.times_s, end)
            self.frames.append(frames_at(result, clipped, n_points, deflection_scale=self.exaggerate))
            self.speeds.append(result.history_at("head_speed_mps", clipped))
            events = []
            for name in ("release", "impact"):
                t = float(getattr(result, f"{name}_time_s"))
                if math.isfinite(t) and t <= end:
                    (at,) = frames_at(result, [t], 2, deflection_scale=self.exaggerate)
                    events.append((name, t, at["head_centre"]))
            self.events.append(events)
        self.heads = [np.array([f["head_centre"] for f in frames]) for frames in self.frames]

        n_clubs = len(self.results)
        n_axes = n_clubs if layout == "side-by-side" else 1
        width_px = PANEL_PX[0] + SIDE_PANEL_PX * (n_axes - 1) + READOUT_PX
        self.figure = fig = new_figure(width_px / DPI, PANEL_PX[1] / DPI, dpi=DPI)
        axes = fig.subplots(1, n_axes, sharex=True, sharey=True, squeeze=False)[0]
        self.axes = [axes[c] if n_axes > 1 else axes[0] for c in range(n_clubs)]
        for c, ax in enumerate(axes):
            stick_axes(ax, self.labels[c] if n_axes > 1 else ("swing" if n_clubs == 1 else "swings overlaid"))
            ax.set_aspect("equal", adjustable="box")   # fixed limits, the axes' box to scale
            if ax is not axes[0]:
                ax.set_ylabel("")
        lo, hi = self._extent()
        axes[0].set_xlim(lo[0], hi[0])
        axes[0].set_ylim(lo[1], hi[1])

        self.artists: list[_ClubArtists] = []
        for c, ax in enumerate(self.axes):
            colour = COLOURS[c % len(COLOURS)]
            arm, = ax.plot([], [], "-", color=colour, lw=3.2, solid_capstyle="round", zorder=4, alpha=0.8)
            grip, = ax.plot([], [], "-", color=colour, lw=2.4, solid_capstyle="round", zorder=4, alpha=0.8)
            shaft, = ax.plot([], [], "-", color=colour, lw=1.6, zorder=5)
            head = Circle((0.0, 0.0), self.results[c].club.head_radius_m, fc=colour, ec="k", lw=0.6, zorder=6)
            ax.add_patch(head)
            path, = ax.plot([], [], "-", color=colour, lw=0.8, alpha=0.55, zorder=3)
            release, = ax.plot([], [], "o", ms=5, mfc="none", mec=RELEASE_COLOUR, mew=1.4, zorder=7)
            impact, = ax.plot([], [], "o", ms=6, mfc="none", mec=IMPACT_COLOUR, mew=1.6, zorder=7)
            self.artists.append(_ClubArtists(arm, grip, shaft, head, path, release, impact, None))
        # the readouts, in a column right of the (last) axes, never over the drawing: the clock, each club's
        # head speed and the events it reached, a swing's status when it did not reach impact; at its foot,
        # the drawing's scale and the slow motion
        shape = ("shaft drawn to scale (its real deflection)" if self.exaggerate == 1.0
                 else f"shaft deflection exaggerated x{self.exaggerate:g}")
        note = "\n".join(textwrap.fill(part, 34) for part in [shape] + ([f"slow motion x{slow_motion:g}"]
                                                                       if slow_motion else []))
        status_lines = list(status_lines or [""] * n_clubs)
        column = axes[-1]
        text_at = {"transform": column.transAxes, "ha": "left", "clip_on": False, "zorder": 8}
        self.clocks = [column.text(1.04, 1.0, "", va="top", fontsize=9, family="monospace", **text_at)]
        y = 1.0 - 0.08
        for c in range(n_clubs):
            self.artists[c].speed = column.text(1.04, y, "", va="top", fontsize=8, family="monospace",
                                                color=COLOURS[c % len(COLOURS)], **text_at)
            y -= 0.16
            if status_lines[c]:
                text = column.text(1.04, y, textwrap.fill(status_lines[c], 30), va="top", fontsize=7,
                                   color=IMPACT_COLOUR, **text_at)
                y -= 0.045 * (text.get_text().count("\n") + 1) + 0.02
        column.text(1.04, 0.0, note, va="bottom", fontsize=7, color="0.35", **text_at)
        self.moving = self.clocks + [artist for a in self.artists for artist in vars(a).values()]
        self.show(len(self.times_s) - 1)
        fig.canvas.draw()                  # the constrained layout settles once, on the last frame ...
        fig.set_layout_engine("none")      # ... and stays: every frame has the same axes and scale
        for artist in self.moving:         # what moves is drawn over a background drawn once (blitting)
            artist.set_animated(True)
        fig.canvas.draw()
        self._background = fig.canvas.copy_from_bbox(fig.bbox)

    def _extent(self):
        """The lower-left and upper-right corners [m] holding every club's every frame, with a margin."""
        pts = [np.zeros((1, 2))]
        for result, frames in zip(self.results, self.frames):
            r = result.club.head_radius_m
            for f in frames:
                pts.append(np.vstack([f["wrist"], f["shaft_root"], f["shaft"], f["head_centre"] - r,
                                      f["head_centre"] + r]))
        pts = np.vstack(pts)
        margin = 0.06 * float(np.max(pts.max(axis=0) - pts.min(axis=0)))
        return pts.min(axis=0) - margin, pts.max(axis=0) + margin

    def __len__(self) -> int:
        return len(self.times_s)

    def show(self, k: int) -> list:
        """Move every artist to frame ``k``; returns the artists changed."""
        t = float(self.times_s[k])
        changed = list(self.clocks)
        for clock in self.clocks:
            clock.set_text(f"t = {t * 1e3:6.1f} ms")
        for c, a in enumerate(self.artists):
            f = self.frames[c][k]
            a.arm.set_data([f["shoulder"][0], f["wrist"][0]], [f["shoulder"][1], f["wrist"][1]])
            a.grip.set_data([f["wrist"][0], f["shaft_root"][0]], [f["wrist"][1], f["shaft_root"][1]])
            a.shaft.set_data(f["shaft"][:, 0], f["shaft"][:, 1])
            a.head.set_center(tuple(f["head_centre"]))
            a.path.set_data(self.heads[c][:k + 1, 0], self.heads[c][:k + 1, 1])
            reached = {name: (te, p) for name, te, p in self.events[c] if te <= t}
            for name, marker in (("release", a.release), ("impact", a.impact)):
                marker.set_data(*(([reached[name][1][0]], [reached[name][1][1]]) if name in reached else ([], [])))
            tags = ", ".join(name for name in ("release", "impact") if name in reached)
            a.speed.set_text(f"{self.labels[c]}\n head {self.speeds[c][k]:5.1f} m/s\n {tags}")
            changed += [a.arm, a.grip, a.shaft, a.head, a.path, a.release, a.impact, a.speed]
        return changed

    def drawn(self, k: int, club: int = 0) -> dict[str, np.ndarray]:
        """What frame ``k`` draws for a club, read back from its artists: the shaft polyline and the head
        circle's centre in data coordinates [m] and in pixels of the written frame (origin bottom left)."""
        self.show(k)
        a, ax = self.artists[club], self.axes[club]
        shaft = np.asarray(a.shaft.get_xydata(), float)
        head = np.asarray(a.head.center, float)
        to_px = ax.transData.transform
        return {"time_s": float(self.times_s[k]), "shaft": shaft, "head_centre": head,
                "shaft_px": to_px(shaft), "head_centre_px": to_px(head[None, :])[0],
                "m_per_px": 1.0 / float(to_px([[1.0, 0.0]])[0, 0] - to_px([[0.0, 0.0]])[0, 0])}

    def render(self, k: int) -> memoryview:
        """Frame ``k`` drawn: the figure's RGBA pixels (rows from the top), the background restored and
        the moving artists drawn over it (a tenth of a whole figure's drawing)."""
        self.show(k)
        canvas = self.figure.canvas
        canvas.restore_region(self._background)
        for artist in self.moving:
            artist.axes.draw_artist(artist) if artist.axes is not None else self.figure.draw_artist(artist)
        return canvas.buffer_rgba()

    def frame_size_px(self) -> tuple[int, int]:
        w, h = self.figure.canvas.get_width_height()
        return int(w), int(h)

    def frame_nearest(self, time_s: float) -> int:
        """The frame whose time is nearest ``time_s`` [s]."""
        return int(np.argmin(np.abs(self.times_s - time_s)))

    def save_frame(self, k: int, path) -> Path:
        """Frame ``k`` as a still (PNG, or any format :func:`flexswing.plot.save_figure` writes)."""
        self.show(k)
        for artist in self.moving:
            artist.set_animated(False)
        try:
            return save_figure(self.figure, path)
        finally:
            for artist in self.moving:
                artist.set_animated(True)


def ffmpeg_available() -> bool:
    """Whether matplotlib finds ffmpeg (``animation.ffmpeg_path``, default: on PATH)."""
    from matplotlib.animation import writers

    return writers.is_available("ffmpeg")


class _GifWriter:
    """Frames as one GIF through Pillow, on one palette (the scene's last frame, which shows every
    colour the animation uses), each frame quantised as it comes (a third of an RGB frame's memory),
    delays exact in 1/100 s (matplotlib's PillowWriter rounds 1000/fps ms down, which browsers slow)."""

    def __init__(self, delay_cs: int, palette_source):
        from PIL import Image

        self.delay_cs = int(delay_cs)
        self.palette = palette_source.convert("RGB").quantize(colors=255, method=Image.Quantize.MEDIANCUT)
        self.frames = []

    def add(self, rgb) -> None:
        from PIL import Image

        self.frames.append(rgb.quantize(palette=self.palette, dither=Image.Dither.NONE))

    def write(self, path) -> None:
        self.frames[0].save(path, format="GIF", save_all=True, append_images=self.frames[1:],
                            duration=10 * self.delay_cs, loop=0)


def _rgb_frame(scene: SwingScene, k: int):
    """Frame ``k`` of ``scene`` as a Pillow RGB image."""
    from PIL import Image

    return Image.frombuffer("RGBA", scene.frame_size_px(), scene.render(k), "raw", "RGBA", 0, 1).convert("RGB")


def _ffmpeg_writer(fps: float):
    """matplotlib's FFMpegWriter (H.264, yuv420p) taking the scene's rendered RGBA frames as they are:
    its own grab_frame redraws the whole figure through savefig, ten times the work of a blitted frame."""
    from matplotlib.animation import FFMpegWriter

    class _FramesFFMpegWriter(FFMpegWriter):
        def write_rgba(self, rgba: memoryview) -> None:
            self._proc.stdin.write(rgba)

    return _FramesFFMpegWriter(fps=fps, codec="h264")


def write_animation(scene: SwingScene, path, fps: float, on_frame: Callable[[int], None] | None = None) -> dict:
    """Write every frame of ``scene`` to ``path`` (.mp4: matplotlib's FFMpegWriter, H.264 at ``fps``;
    .gif: Pillow, :func:`gif_delay_cs`), through a temporary file beside it that replaces ``path``
    only once complete. ``on_frame(k)`` is called after each frame. Returns what was written:
    ``{"path", "frames", "width_px", "height_px", "writer", "fps", "bytes"}``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in WRITERS:
        raise ValueError(f"{path}: an animation is .mp4 or .gif")
    partial = path.with_name(f".{path.stem}.partial{suffix}")
    width, height = scene.frame_size_px()
    played_fps = fps
    try:
        if suffix == ".gif":
            gif = _GifWriter(gif_delay_cs(fps), _rgb_frame(scene, len(scene) - 1))
            played_fps = 100.0 / gif.delay_cs
            for k in range(len(scene)):
                gif.add(_rgb_frame(scene, k))
                if on_frame is not None:
                    on_frame(k)
            gif.write(partial)
        else:
            writer = _ffmpeg_writer(fps)
            with writer.saving(scene.figure, str(partial), DPI):
                for k in range(len(scene)):
                    writer.write_rgba(scene.render(k))
                    if on_frame is not None:
                        on_frame(k)
        os.replace(partial, path)
    finally:
        if partial.exists():
            partial.unlink()
    return {"path": path, "frames": len(scene), "width_px": width, "height_px": height, "writer": WRITERS[suffix],
            "fps": played_fps, "bytes": path.stat().st_size}


__all__ = ["SwingScene", "frame_times", "frame_count", "gif_delay_cs", "write_animation",
           "ffmpeg_available", "DEFAULT_FPS", "DEFAULT_SLOW_MOTION", "MAX_FPS", "MAX_FRAMES", "MAX_GIF_FRAMES",
           "MAX_EXAGGERATION", "LAYOUTS", "WRITERS"]
