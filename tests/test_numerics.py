"""numerics: each shared helper against a case worked out by hand."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from flexswing.common import numerics as N
from flexswing.planning import planner

NAN, INF = float("nan"), float("inf")


# --- strict JSON ----------------------------------------------------------------------------
def test_finite_float():
    assert N.finite_float(3) == 3.0 and isinstance(N.finite_float(3), float)
    assert N.finite_float(np.float64(0.5)) == 0.5 and type(N.finite_float(np.float64(0.5))) is float
    for bad in (None, NAN, INF, -INF):
        assert N.finite_float(bad) is None


def test_finite_or_none_cleans_nested_values():
    obj = {"a": [1.0, NAN, (INF, 2)], "b": {"c": -INF, "d": "text"}, "e": np.float64("nan"), "f": 7, "g": True}
    out = N.finite_or_none(obj)
    assert out == {"a": [1.0, None, [None, 2]], "b": {"c": None, "d": "text"}, "e": None, "f": 7, "g": True}
    json.dumps(out, allow_nan=False)  # strict JSON now


# --- roots ----------------------------------------------------------------------------------
def test_sign_changes():
    # 1 -> -1: change; -1 -> nan, nan -> 2: skipped; 2 -> 0 and 0 -> 3: a zero touches both
    assert list(N.sign_changes([1.0, -1.0, NAN, 2.0, 0.0, 3.0])) == [0, 3, 4]
    assert list(N.sign_changes([1.0, 2.0, 3.0])) == []


def test_scan_roots_refines_each_sign_change():
    roots = list(N.scan_roots(lambda x: x * x - 2.0, np.array([-2.0, -1.0, 0.0, 1.0, 2.0]), xtol=1e-13))
    assert [r.x for r in roots] == pytest.approx([-math.sqrt(2.0), math.sqrt(2.0)], abs=1e-12)
    assert [(r.a, r.b) for r in roots] == [(-2.0, -1.0), (1.0, 2.0)]
    assert [r.rising for r in roots] == [False, True]      # x^2 - 2 falls through -sqrt 2, rises through +sqrt 2
    assert (roots[0].f_a, roots[0].f_b) == (2.0, -1.0)


def test_scan_roots_takes_a_zero_on_the_grid_as_it_is():
    roots = list(N.scan_roots(lambda x: x - 1.0, [0.0, 1.0, 2.0], xtol=1e-12))
    assert [r.x for r in roots] == pytest.approx([1.0, 1.0])   # from both brackets around the grid point
    assert roots[1].x == 1.0 and roots[1].a == 1.0             # exactly the grid point, no iteration


def test_scan_roots_is_lazy_after_the_scan():
    calls = []

    def f(x):
        calls.append(x)
        return x - 0.25
    it = N.scan_roots(f, [0.0, 0.5, 1.0], xtol=1e-12)
    assert calls == []
    first = next(it)
    assert calls[:3] == [0.0, 0.5, 1.0] and first.x == pytest.approx(0.25)


def test_scan_roots_holds_nonfinite_values_at_the_left_value():
    # -1 below 0.5, undefined on [0.5, 0.6), +1 from 0.6: with NaN taken as -1 the sign changes at 0.6
    def f(x):
        return -1.0 if x < 0.5 else NAN if x < 0.6 else 1.0
    (root,) = N.scan_roots(f, [0.0, 1.0], xtol=1e-12, hold_nonfinite=True)
    assert root.x == pytest.approx(0.6, abs=1e-9)


def test_crossing_prefers_the_first_upward_crossing():
    # 3 -> 1 crosses 1.5 downward at x = 0.75; 1 -> 2 upward at x = 1.5 with slope 1
    assert N.crossing([0.0, 1.0, 2.0, 3.0], [3.0, 1.0, 2.0, 4.0], 1.5) == {"x": 1.5, "slope": 1.0, "index": 1,
                                                                            "upward": True}
    down = N.crossing([0.0, 2.0], [2.0, 0.0], 1.0)
    assert down == {"x": 1.0, "slope": -1.0, "index": 0, "upward": False}


def test_crossing_skips_gaps_and_segments_on_the_level():
    assert N.crossing([0.0, 1.0, 2.0], [1.0, 1.0, 1.0], 1.0) is None
    assert N.crossing([0.0, 1.0, 2.0, 3.0], [0.0, NAN, 2.0, 4.0], 3.0) == {"x": 2.5, "slope": 2.0, "index": 2,
                                                                           "upward": True}
    assert N.crossing([0.0, 1.0], [0.0, 1.0], 5.0) is None


# --- lines ----------------------------------------------------------------------------------
def test_fitted_line_by_hand():
    # x = 0, 1, 2; y = 0, 2, 1: slope = sum dx dy / sum dx^2 = 1/2, intercept 1/2,
    # residuals -1/2, 1, -1/2; R^2 = 1 - 1.5 / 2 = 0.25
    fl = N.FittedLine.fit(np.array([0.0, 1.0, 2.0]), np.array([0.0, 2.0, 1.0]))
    assert (fl.slope, fl.intercept) == pytest.approx((0.5, 0.5))
    assert fl.residuals == pytest.approx((-0.5, 1.0, -0.5))
    assert fl.r_squared == pytest.approx(0.25) and fl.n_points == 3
    assert fl(4.0) == pytest.approx(2.5)
    assert fl.as_dict() == pytest.approx({"slope": 0.5, "intercept": 0.5, "r_squared": 0.25, "n_points": 3})


def test_fitted_line_through_constant_data_has_r2_one():
    fl = N.FittedLine.fit(np.array([0.0, 1.0, 2.0]), np.array([4.0, 4.0, 4.0]))
    assert fl.slope == pytest.approx(0.0, abs=1e-12) and fl.intercept == pytest.approx(4.0) and fl.r_squared == 1.0


def test_fit_line_drops_non_finite_pairs():
    fl = N.fit_line([0.0, 1.0, NAN, 2.0, 3.0], [1.0, 3.0, 100.0, 5.0, INF])
    assert (fl.slope, fl.intercept, fl.n_points) == pytest.approx((2.0, 1.0, 3))
    assert N.fit_line([0.0, 1.0, 2.0], [1.0, NAN, 5.0]) is None          # two points left
    assert N.fit_line([0.0, 1.0], [1.0, 2.0], min_points=2).slope == pytest.approx(1.0)


def test_the_planner_uses_the_shared_line():
    assert planner.FittedLine is N.FittedLine


# --- rising stretches -----------------------------------------------------------------------
def test_rising_runs():
    assert N.rising_runs([1, 2, 3, 2, 5, 1]) == [[0, 1, 2], [3, 4], [5]]
    assert N.rising_runs([2, 2, 2]) == [[0], [1], [2]]      # equal is not rising
    assert N.rising_runs([]) == []


def test_first_rising_stretch():
    assert N.first_rising_stretch([1, 2, 1, 2, 3, 4]) == [2, 3, 4, 5]     # the first run of >= 3 points
    assert N.first_rising_stretch([1, 2, 1, 2, 0]) == [0, 1]              # none that long: the longest, first of ties
    assert N.first_rising_stretch([]) == []
    # keep drops points from the runs, it does not join them: [0, 1, 2] keeps [0, 1]; [3, 4, 5] keeps all
    y = [1, 2, 3, 0, 1, 2]
    assert N.first_rising_stretch(y, keep=[True, True, False, True, True, True]) == [3, 4, 5]
    assert N.first_rising_stretch(y, keep=[True] * 6, min_points=4) == [0, 1, 2]
