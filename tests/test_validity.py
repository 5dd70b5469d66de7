"""flexswing.core.validity: where each shaft model holds, and the warnings a swing beyond it gets."""

from __future__ import annotations

import math

import pytest

import flexswing as fs
from flexswing.core.specs import ShaftModel
from flexswing.core.validity import VALID_RANGES, validity_warnings

L = 1.0   # a shaft of 1 m: the deflection limits read as fractions


def test_every_model_has_a_range_and_they_widen_with_the_model():
    """docs/validation.md: linear to 1.1 % / 0.017 rad, stiffened to 15 % / 0.23 rad, the exact engine to 33 % / 0.51 rad."""
    assert set(VALID_RANGES) == set(ShaftModel)
    lin, stiff, ex = (VALID_RANGES[m] for m in (ShaftModel.LINEAR, ShaftModel.STIFFENED, ShaftModel.EXACT))
    assert (lin.max_tip_deflection_fraction, lin.max_tip_slope_rad) == (0.011, 0.017)
    assert (stiff.max_tip_deflection_fraction, stiff.max_tip_slope_rad) == (0.15, 0.23)
    assert (ex.max_tip_deflection_fraction, ex.max_tip_slope_rad) == (0.33, 0.51)
    assert all(r.shown_by for r in (lin, stiff, ex))
    with pytest.raises(TypeError):
        VALID_RANGES[ShaftModel.LINEAR] = lin      # read-only


@pytest.mark.parametrize("model", list(ShaftModel))
def test_inside_the_range_no_warning_beyond_it_one_per_limit(model):
    rng = VALID_RANGES[model]
    d, s = rng.max_tip_deflection_fraction * L, rng.max_tip_slope_rad
    assert validity_warnings(model, d, s, L) == ()                 # at the limit: still valid
    (w,) = validity_warnings(model, 1.01 * d, s, L)
    assert f"{100 * rng.max_tip_deflection_fraction:.3g} % the {model.value} model" in w
    assert ("--shaft-model exact" in w) == (model is not ShaftModel.EXACT)
    (w,) = validity_warnings(model, d, 1.01 * s, L)
    assert f"beyond the {s:g} rad the {model.value} model" in w
    assert len(validity_warnings(model.value, 2 * d, 2 * s, L)) == 2   # the model by its name works too


def test_deflection_is_judged_as_a_fraction_of_the_shaft_and_nan_is_no_warning():
    """0.24 m on a 1.1 m shaft is 21.8 %: beyond the stiffened model's 15 %, not 15 % of 2 m."""
    (w,) = validity_warnings(ShaftModel.STIFFENED, 0.24, 0.1, 1.1)
    assert "0.240 m (21.8 % of the shaft)" in w
    assert validity_warnings(ShaftModel.STIFFENED, 0.24, 0.1, 2.0) == ()
    assert validity_warnings(ShaftModel.LINEAR, math.nan, math.nan, L) == ()


def test_a_swing_carries_the_warnings_of_its_own_figures(base_rk4):
    """The paper's base case on its linear model bends the tip far beyond 1.1 %: both limits warn."""
    r = base_rk4
    assert r.warnings == validity_warnings(ShaftModel.LINEAR, r.max_tip_deflection_m, r.max_tip_slope_rad,
                                           r.club.shaft_length_m)
    assert len(r.warnings) == 2
