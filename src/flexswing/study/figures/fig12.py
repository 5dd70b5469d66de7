"""Fig. 12: stick picture of the exact-planned 35 m/s swing (the Fig. 11 club).

Piece ``stick`` (this figure's own): the plan and the stick figure
(:func:`flexswing.core.kinematics.stick_frames`) every grid.stick_frame_s, as point coordinates.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ... import plot
from flexswing.core.kinematics import STICK_POINTS, stick_frames
from flexswing.planning.planner import plan
from ..base import Figure, FigureData, Piece, PieceSpec, Table, floats
from ..clubs import club_by_masses, club_info, make_club
from ..grid import Grid
from ..pieces import validity_facts


def stick_piece(grid: Grid, club: dict, speed_mps: float) -> Piece:
    """Fig. 12: the exact-planned swing at ``speed_mps``, one stick frame every grid.stick_frame_s."""
    c = make_club(club)
    p = plan(c, speed_mps, method="exact", te_s=grid.te_s, bounds=grid.bounds(), options=grid.options())
    r = p.swing
    frames = stick_frames(r, grid.stick_frame_s, grid.shaft_points, events=("release", "theta_im", "impact"))
    tab = {k: [] for k in ("frame [-]", "kind [-]", "time [s]", "point [-]", "x [m]", "y [m]")}
    for k, g in enumerate(frames):
        points = [("shoulder", g["shoulder"]), ("wrist", g["wrist"]), ("shaft_root", g["shaft_root"])]
        points += [("shaft", xy) for xy in g["shaft"]]
        points += [("head_centre", g["head_centre"])]
        for point, xy in points:
            for col, v in (("frame [-]", k), ("kind [-]", g["kind"]), ("time [s]", g["time_s"]), ("point [-]", point),
                           ("x [m]", float(xy[0])), ("y [m]", float(xy[1]))):
                tab[col].append(v)
    meta = {"club": club_info(c), "plan": {k: v for k, v in p.summary().items() if k != "message"},
            "plan_message": p.message, "plan_validity": validity_facts(r), "head_radius_m": c.head_radius_m,
            "head_position_at_impact_m": list(r.head_position_m)}
    return Piece("stick", {"frames": tab}, meta)


def pieces(grid: Grid) -> list[PieceSpec]:
    return [PieceSpec("stick", stick_piece, {"club": club_by_masses(grid.planner_ei_nm2),
                                             "speed_mps": grid.stick_speed_mps}, 1.2)]


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    st = p["stick"]
    return FigureData("fig12", f"Stick picture of the exact-planned {grid.stick_speed_mps:g} m/s swing",
                      f"Arm, grip part, deflected shaft (two modes, drawn to scale) and head every "
                      f"{grid.stick_frame_s * 1e3:g} ms from the start to impact; the impact posture in red, the "
                      f"release in blue. Light club (0.075 kg shaft, 0.20 kg head), EI {grid.planner_ei_nm2:g} N m^2.",
                      {"fig12": st.tables["frames"]}, {**st.meta, "frame_s": grid.stick_frame_s})


def frames_from_table(tab: Table) -> list[dict]:
    """The stick frames back from the fig12 table (one row per point)."""
    frame = np.asarray(tab["frame [-]"], int)
    kind, point = np.asarray(tab["kind [-]"], dtype=object), np.asarray(tab["point [-]"], dtype=object)
    t, x, y = floats(tab["time [s]"]), floats(tab["x [m]"]), floats(tab["y [m]"])
    out = []
    for k in np.unique(frame):
        m = frame == k
        pts = {p: np.column_stack([x[m][point[m] == p], y[m][point[m] == p]]) for p in STICK_POINTS}
        out.append({"kind": kind[m][0], "time_s": float(t[m][0]), "shoulder": pts["shoulder"][0],
                    "wrist": pts["wrist"][0], "shaft_root": pts["shaft_root"][0], "shaft": pts["shaft"],
                    "head_centre": pts["head_centre"][0]})
    return out


def draw(data: FigureData) -> Any:
    fig = plot.new_figure(7.0, 7.0)
    ax = fig.subplots()
    plot.draw_stick_frames(ax, frames_from_table(data.tables["fig12"]), data.meta["head_radius_m"])
    pl = data.meta["plan"]
    ax.plot([], [], "-", color=plot.IMPACT_COLOUR, lw=2.2, label=f"impact {pl['impact_time_s'] * 1e3:.1f} ms, "
            f"Hv {pl['head_speed_mps']:.2f} m/s")
    ax.plot([], [], "-", color=plot.RELEASE_COLOUR, lw=1.6, label=f"release {pl['release_time_s'] * 1e3:.1f} ms")
    ax.plot([], [], "-", color="0.5", lw=0.8, label=f"every {data.meta['frame_s'] * 1e3:g} ms (light: early)")
    plot.stick_axes(ax, f"Fig. 12: exact plan for {pl['commanded_speed_mps']:g} m/s: Tmax {pl['tmax_nm']:.1f} N m, "
                        f"Tu {pl['tu_s'] * 1e3:.1f} ms, theta_im error {pl['theta_im_error_rad']:+.1e} rad")
    # lower right: the quarter the swing never enters (it starts to the right of the shoulder, goes up and over
    # to the left and down to the impact below the shoulder), so the legend covers no frame, early or late
    ax.legend(fontsize=8, loc="lower right")
    return fig


def notes(data: FigureData) -> list[str]:
    m = data.meta
    pl = m["plan"]
    return [f"Tmax {pl['tmax_nm']:.2f} N m, Tu {pl['tu_s'] * 1e3:.2f} ms, Hv {pl['head_speed_mps']:.3f} m/s, "
            f"theta_im error {pl['theta_im_error_rad']:+.2e} rad, release {pl['release_time_s'] * 1e3:.1f} ms, "
            f"impact {pl['impact_time_s'] * 1e3:.1f} ms (club Ic {m['club']['ic_kgm2']:.4f} kg m^2)."]


FIGURE = Figure("fig12", pieces, assemble, draw, notes)
