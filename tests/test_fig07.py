"""flexswing.study.figures.fig07: the planned points meet the posture condition.
"""

from __future__ import annotations

import math

import flexswing as fs

from reproduction import PAPER, _rows_as_dicts


def test_fig07_points_meet_the_posture_condition(quick):
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig07.csv")
    for r in [r for r in rows if r["in_fit [-]"] == "True"][::4][:3]:
        club = fs.Club(shaft_ei_nm2=float(r["ei [N m^2]"]))
        res = fs.simulate(club, fs.TrapezoidTorque(float(r["tmax [N m]"]), float(r["tu [s]"]), 0.05), options=PAPER)
        assert abs(res.head_speed_mps - float(r["head_speed [m/s]"])) <= 1e-9
        assert abs(res.theta_im_rad - 1.5 * math.pi) <= 1e-6
