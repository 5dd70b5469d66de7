"""flexswing.study.figures.fig11: the planner's e_hv.
"""

from __future__ import annotations

from reproduction import _rows_as_dicts


def test_fig11_e_hv_is_consistent(quick):
    out, _, _ = quick
    for r in _rows_as_dicts(out / "data" / "fig11.csv"):
        if r["status [-]"] == "planning_error":
            continue
        v, hv, e = float(r["commanded_speed [m/s]"]), float(r["head_speed [m/s]"]), float(r["e_hv [%]"])
        assert abs(100 * (hv - v) / v - e) <= 1e-9
        if r["method [-]"] == "exact":
            assert abs(e) <= 0.05
