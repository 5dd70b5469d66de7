"""flexswing.study.figures._calibration: what Figs. 7 and 8 share, the posture curves stacked and their fits."""

from __future__ import annotations

import math

import pytest

from flexswing.study.base import Piece
from flexswing.study.figures._calibration import calibration_table, paper_meta
from flexswing.study.paper import PAPER_SPEED_RANGE_MPS


def _piece(ei, slope, rising):
    """A posture curve Hv = slope Tmax + 5 at Tmax 60 ... 140 N m, fitted on the middle three points."""
    tm = [60.0, 80.0, 100.0, 120.0, 140.0]
    hv = [slope * t + 5.0 for t in tm]
    if not rising:
        hv[-1] = hv[-2] - 1.0          # past its top: the rising stretch ends at 120 N m
    curve = {"tmax [N m]": tm, "head_speed [m/s]": hv, "in_fit [-]": [False, True, True, True, False],
             "in_first_rising_stretch [-]": [True, True, True, True, rising]}
    club = {"shaft_ei_nm2": ei, "head_mass_kg": 0.2, "ic_kgm2": 0.25}
    meta = {"club": club, "tmax_line": {"slope": 1 / slope}, "tu_line": None, "fit_speed_range_mps": [33.0, 42.0],
            "reachable_speed_mps": max(hv)}
    return Piece(f"calibration_ei{ei:g}", {"curve": curve}, meta)


def test_the_curves_are_stacked_with_the_club_columns_and_each_is_fitted():
    table, per = calibration_table([_piece(70.0, 0.25, True), _piece(90.0, 0.3, False)], "ei [N m^2]", (70.0, 90.0))
    assert table["ei [N m^2]"] == [70.0] * 5 + [90.0] * 5
    assert table["ic [kg m^2]"] == [0.25] * 10 and table["head_mass [kg]"] == [0.2] * 10
    assert len(table["tmax [N m]"]) == 10
    a, b = per["70"], per["90"]
    assert a["hv_vs_tmax_fit"]["slope"] == pytest.approx(0.25, rel=1e-12)
    assert a["hv_vs_tmax_fit"]["intercept"] == pytest.approx(5.0, rel=1e-12)
    assert a["fit_points"] == 3 and a["fit_hv_range_mps"] == [25.0, 35.0]
    assert a["stretch_peak_tmax_nm"] == 140.0 and a["stretch_tmax_range_nm"] == [60.0, 140.0]
    assert b["stretch_peak_tmax_nm"] == 120.0 and b["stretch_peak_hv_mps"] == pytest.approx(41.0, rel=1e-12)
    assert b["hv_vs_tmax_stretch_fit"]["slope"] == pytest.approx(0.3, rel=1e-12)
    assert b["tmax_line"] == {"slope": 1 / 0.3} and b["club"]["shaft_ei_nm2"] == 90.0


def test_clubs_by_ic_get_the_ei_column_and_the_papers_range_rides_along():
    table, per = calibration_table([_piece(70.0, 0.25, True)], "ic [kg m^2]", (0.2525,))
    assert table["ic [kg m^2]"] == [0.2525] * 5 and table["ei [N m^2]"] == [70.0] * 5
    assert set(per) == {"0.2525"}
    assert paper_meta() == {"paper_speed_range_mps": list(PAPER_SPEED_RANGE_MPS)}
    assert not math.isnan(per["0.2525"]["stretch_peak_hv_mps"])
