"""The delivery at impact in a fitter's words (flexswing.simulator.delivery): one function for one swing and many."""

import math

import numpy as np
import pytest

from flexswing.simulator.delivery import DELIVERY_COLUMNS, Delivery, delivery_cell, delivery_of


def test_one_swing_in_the_jsons_units():
    d = delivery_of({"tip_deflection_m": 0.012, "tip_slope_rad": 0.02, "tip_deflection_rate_mps": 1.5},
                    -0.08, 0.21, 0.30, 0.45)
    s = d.summary()
    assert tuple(s) == DELIVERY_COLUMNS
    assert s["lead_deflection_mm"] == pytest.approx(12.0) and s["shaft_loft_change_deg"] == pytest.approx(
        math.degrees(0.02))
    assert s["kick_speed_mps"] == 1.5 and s["max_lag_mm"] == pytest.approx(80.0) and s["max_lag_time_s"] == 0.21
    assert s["release_to_impact_s"] == pytest.approx(0.15)
    assert Delivery.from_summary(s) == d


def test_a_shaft_that_never_lags_and_a_swing_without_impact():
    never = delivery_of({"tip_deflection_m": -0.01}, 0.002, 0.1, 0.3, 0.4)
    assert never.max_lag_m == 0.0 and math.isnan(never.max_lag_time_s)
    assert never.lead_deflection_m == -0.01 and math.isnan(never.shaft_loft_change_rad)   # lagging at impact: -
    none = delivery_of({}, math.nan, math.nan, 0.3, math.nan)
    assert all(v is None for v in none.summary().values())
    assert delivery_cell("max_lag_time_s", 0.2104) == "210.4" and delivery_cell("kick_speed_mps", None) == "-"


def test_many_swings_at_once_equal_each_alone():
    impact = {"tip_deflection_m": np.array([0.01, -0.02, math.nan]), "tip_slope_rad": np.array([0.1, -0.2, math.nan]),
              "tip_deflection_rate_mps": np.array([1.0, 2.0, math.nan])}
    least, at = np.array([-0.05, 0.01, math.nan]), np.array([0.2, 0.25, math.nan])
    rel, imp = np.array([0.3, 0.31, 0.32]), np.array([0.45, 0.46, math.nan])
    many = delivery_of(impact, least, at, rel, imp).columns()
    for k in range(3):
        one = delivery_of({n: v[k] for n, v in impact.items()}, least[k], at[k], rel[k], imp[k]).summary()
        for key in DELIVERY_COLUMNS:
            assert (one[key] is None and np.isnan(many[key][k])) or one[key] == many[key][k], key
