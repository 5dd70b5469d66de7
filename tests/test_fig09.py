"""flexswing.study.figures.fig09: the points are direct simulate() calls.
"""

from __future__ import annotations

import math

import flexswing as fs

from reproduction import PAPER, _rows_as_dicts


# --- the data are the model's ------------------------------------------------------------------
def test_fig09_points_equal_direct_simulations(quick):
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig09.csv")
    picked = [r for r in rows if float(r["ei [N m^2]"]) == 90.0][::17][:3]
    assert picked
    for r in picked:
        club = fs.Club(shaft_ei_nm2=float(r["ei [N m^2]"]))
        assert float(r["head_mass [kg]"]) == club.head_mass_kg
        tu = float(r["tu [s]"])
        res = fs.simulate(club, fs.TrapezoidTorque(100.0, tu, 0.05), options=PAPER)
        theta = float(r["theta_im [rad]"])
        if math.isnan(theta):
            assert math.isnan(res.theta_im_rad)
        else:
            assert abs(theta - res.theta_im_rad) <= 1e-9
        assert abs(float(r["head_speed [m/s]"]) - res.head_speed_mps) <= 1e-9
