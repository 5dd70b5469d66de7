"""The swing viewer: one self-contained HTML page (``flexswing view``, and the report's base-case swing).

The page draws the stick figure and the bent shaft of one or more swings on a canvas, with a
time slider, play/pause, the tip deflection and head speed against time with a cursor, and each
club's delivery at impact. Nothing here computes a swing or its geometry: the points are
:func:`flexswing.core.kinematics.frames_at`'s, the curves the swing's histories and the table
:attr:`SwingResult.delivery`. The frames are precomputed every :data:`FRAME_S` of swing time on
:data:`SHAFT_POINTS` shaft points and embedded as integers of :data:`POSITION_UNIT_M` (0.1 mm),
so the page's script only draws; the template (``viewer_template.html``, package data) holds the
page's style and script, and no resource outside the file is named.
"""

from __future__ import annotations

import html
import json
import math
import re
from dataclasses import dataclass
from importlib import resources
from typing import Any, Sequence

import numpy as np

from flexswing.core.kinematics import drawn_end_s, frame_times, frames_at
from flexswing.plot import COLOURS
from flexswing.simulator.result import DELIVERY_SHOWN, delivery_cell

FRAME_S = 1.0e-3            # swing time between frames [s]
SHAFT_POINTS = 21           # points on each drawn shaft, butt to tip
POSITION_UNIT_M = 1.0e-4    # positions embedded as integers of 0.1 mm
CLUB_COLOURS = COLOURS   # one colour per club, in order: the figures' and the animations' (flexswing.plot)
TEMPLATE = "viewer_template.html"
_PLACEHOLDER = re.compile(r"\{\{(\w+)\}\}")

@dataclass(frozen=True)
class ViewedSwing:
    """One club as the viewer shows it: its label, its swing (histories kept) and the lines that
    say what was swung (club, torque, model: the caller's words)."""

    label: str
    result: Any                      # flexswing.SwingResult with histories
    inputs: Sequence[str] = ()

    @property
    def status(self) -> str:
        return status_line(self.result)


def status_line(result) -> str:
    """A line for a picture of a swing that did not end in an impact (empty when it did): its
    status, its message and how far it is shown."""
    if result.status == "impact":
        return ""
    t_end = drawn_end_s(result) if len(result.time_s) else math.nan
    return f"status {getattr(result.status, 'value', result.status)}: {result.message} (shown to t = {t_end * 1e3:.1f} ms)"


def _units(values, unit_m: float = POSITION_UNIT_M) -> list[int]:
    """Positions [m] as a flat list of integers of ``unit_m``."""
    return [int(v) for v in np.rint(np.asarray(values, float).ravel() / unit_m)]


def _finite(x: float, digits: int) -> float | None:
    return round(float(x), digits) if math.isfinite(x) else None


def club_data(swing: ViewedSwing, colour: str, every_s: float = FRAME_S, n_points: int = SHAFT_POINTS) -> dict:
    """The page's data for one club: frames (wrist, shaft, head in POSITION_UNIT_M), the curves at the
    frame times, the events [ms], the delivery and the text."""
    r = swing.result
    t = frame_times(drawn_end_s(r), every_s)
    frames = frames_at(r, t, n_points)
    curves = {name: r.history_at(name, t) for name in ("tip_deflection_m", "head_speed_mps")}
    return {
        "label": swing.label, "colour": colour, "status": swing.status, "inputs": list(swing.inputs),
        "frames": len(t), "t_ms": [round(1e3 * x, 3) for x in t],
        "wrist": _units([f["wrist"] for f in frames]),
        "shaft": _units([f["shaft"] for f in frames]),
        "head": _units([f["head_centre"] for f in frames]),
        "head_radius": r.club.head_radius_m / POSITION_UNIT_M,
        "deflection_mm": [round(v, 1) for v in curves["tip_deflection_m"] * 1e3],
        "speed_mps": [round(v, 2) for v in curves["head_speed_mps"]],
        "release_ms": _finite(1e3 * r.release_time_s, 3), "impact_ms": _finite(1e3 * r.impact_time_s, 3),
        "hv_mps": _finite(r.head_speed_mps, 3), "max_lag_ms": _finite(1e3 * r.delivery.max_lag_time_s, 3),
    }


def viewer_data(swings: Sequence[ViewedSwing], every_s: float = FRAME_S, n_points: int = SHAFT_POINTS) -> dict:
    """The page's data: every club's (:func:`club_data`, colours in order) on one time axis, frames
    ``every_s`` apart up to the latest end; a club that ended earlier holds its last frame."""
    clubs = [club_data(s, CLUB_COLOURS[k % len(CLUB_COLOURS)], every_s, n_points) for k, s in enumerate(swings)]
    t_end = max(drawn_end_s(s.result) for s in swings)
    return {"frame_ms": every_s * 1e3, "unit_m": POSITION_UNIT_M, "shaft_points": n_points,
            "t_ms": [round(1e3 * x, 3) for x in frame_times(t_end, every_s)], "clubs": clubs}


def _cell(value, unit_scale: float, spec: str) -> str:
    return "&ndash;" if value is None or not math.isfinite(value) else html.escape(format(value * unit_scale, spec))


def delivery_table(swings: Sequence[ViewedSwing]) -> str:
    """The delivery at impact of each club (:meth:`Delivery.summary`) as an HTML table, units in the heading."""
    head = "".join(f"<th>{html.escape(words)} [{html.escape(unit)}]</th>" for words, _, unit, _, _ in DELIVERY_SHOWN.values())
    rows = []
    for k, s in enumerate(swings):
        d = s.result.delivery.summary()
        hv = s.result.head_speed_mps
        cells = "".join(f"<td>{html.escape(delivery_cell(key, d[key]))}</td>" for key in DELIVERY_SHOWN)
        rows.append(f'<tr><td><span class="swatch" style="background:{CLUB_COLOURS[k % len(CLUB_COLOURS)]}"></span>'
                    f"{html.escape(s.label)}</td><td>{_cell(hv, 1.0, '.2f')}</td>{cells}</tr>")
    return (f"<table><thead><tr><th>club</th><th>Hv [m/s]</th>{head}</tr></thead><tbody>"
            + "".join(rows) + "</tbody></table>")


def inputs_list(swings: Sequence[ViewedSwing]) -> str:
    """What each club swung, as the caller words it, one item per club."""
    items = []
    for s in swings:
        lines = "<br>".join(html.escape(line) for line in s.inputs) or "&ndash;"
        items.append(f"<li><b>{html.escape(s.label)}</b>: {lines}</li>")
    return "<ul>" + "".join(items) + "</ul>"


def status_notes(swings: Sequence[ViewedSwing]) -> str:
    """A note per club whose swing did not end in an impact (empty when every one did)."""
    return "".join(f'<p class="status">{html.escape(s.label)}: {html.escape(s.status)}</p>' for s in swings if s.status)


def _script_json(data: dict) -> str:
    """JSON that can sit inside a <script> element: no '<', '>' or '&' (a label's '</script>' stays text)."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def viewer_html(swings: Sequence[ViewedSwing], title: str | None = None, note: str = "") -> str:
    """The viewer page of ``swings`` (at least one), one self-contained HTML file; ``note`` an extra
    paragraph of plain text under the title (e.g. which figure's case this is)."""
    if not swings:
        raise ValueError("the viewer needs at least one swing")
    title = title or "flexswing view: " + ", ".join(s.label for s in swings)
    data = viewer_data(swings)
    fields = {
        "title": html.escape(title),
        "note": f"<p>{html.escape(note)}</p>" if note else "",
        "status": status_notes(swings),
        "delivery": delivery_table(swings),
        "inputs": inputs_list(swings),
        "frame_ms": f"{data['frame_ms']:g}",
        "shaft_points": str(data["shaft_points"]),
        "unit_mm": f"{POSITION_UNIT_M * 1e3:g}",
        "data": _script_json(data),
    }
    page = resources.files("flexswing.study").joinpath(TEMPLATE).read_text(encoding="utf-8")
    return _PLACEHOLDER.sub(lambda m: fields[m.group(1)], page)   # one pass: no field's text is read again


__all__ = ["ViewedSwing", "status_line", "viewer_html", "viewer_data", "club_data",
           "delivery_table", "FRAME_S", "SHAFT_POINTS", "POSITION_UNIT_M", "CLUB_COLOURS"]
