"""flexswing.study.figures.fig08: Hv against Tmax for three Ic, and the spread of the Tmax they need."""

from __future__ import annotations

import pytest

from flexswing.study.figures.fig08 import tmax_spread


def _club(slope, lo, hi):
    return {"fit_hv_range_mps": [lo, hi], "tmax_line": {"slope": slope, "intercept": 0.0}}


def test_the_spread_is_taken_over_the_speeds_every_club_reaches():
    """Tmax = 2 Hv and 2.2 Hv: at every common speed the spread is 0.2 / 2.1 of the mean."""
    out = tmax_spread({"a": _club(2.0, 33.0, 40.0), "b": _club(2.2, 35.0, 42.0)})
    assert out["common_range_mps"] == [35.0, 40.0]
    assert out["speeds_mps"][0] == 35.0 and out["speeds_mps"][-1] == 40.0 and len(out["speeds_mps"]) == 5
    assert out["tmax_nm"][1][0] == pytest.approx(2.2 * 35.0, rel=1e-15)
    assert out["relative_spread"] == pytest.approx([0.2 / 2.1] * 5, rel=1e-12)
    assert out["max_relative_spread"] == pytest.approx(0.2 / 2.1, rel=1e-12)


def test_no_spread_without_a_common_range_or_a_line():
    assert tmax_spread({"a": _club(2.0, 33.0, 35.0), "b": _club(2.2, 36.0, 42.0)}) is None
    assert tmax_spread({"a": _club(2.0, 33.0, 40.0), "b": {"fit_hv_range_mps": [35.0, 42.0], "tmax_line": None}}) is None
    assert tmax_spread({"a": _club(2.0, 33.0, 40.0), "b": {"fit_hv_range_mps": None, "tmax_line": None}}) is None
