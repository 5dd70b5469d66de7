"""The ball speed of a collinear impact (flexswing.core.impact): the formula, its limits, its inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.core.impact import BALL_MASS_KG, DEFAULT_COR, ball_speed_mps


def _free_head_on_ball(hv, head_mass, e, ball_mass):
    """Momentum kept (M hv = M V + m v) and restitution (v - V = e hv), solved for the ball's v."""
    a = np.array([[head_mass, ball_mass], [-1.0, 1.0]])
    _, v = np.linalg.solve(a, [head_mass * hv, e * hv])
    return v


def test_the_constants_are_the_rules_ball_and_limit():
    assert BALL_MASS_KG == 0.04593 and DEFAULT_COR == 0.83
    assert fs.SimulationOptions().cor == DEFAULT_COR and fs.ball_speed_mps is ball_speed_mps


@pytest.mark.parametrize("hv, mass, e", [(40.0, 0.2, 0.83), (18.0, 0.185, 0.7), (50.0, 0.3, 0.0), (30.0, 0.05, 1.0)])
def test_the_formula_is_momentum_and_restitution_of_a_free_head(hv, mass, e):
    assert ball_speed_mps(hv, mass, e) == pytest.approx(_free_head_on_ball(hv, mass, e, BALL_MASS_KG), rel=1e-12)


@pytest.mark.parametrize("e", [0.0, 0.5, 0.83, 1.0])
def test_the_limits_a_very_heavy_head_and_a_head_as_heavy_as_the_ball(e):
    hv = 40.0
    assert ball_speed_mps(hv, 1.0e6 * BALL_MASS_KG, e) == pytest.approx((1.0 + e) * hv, rel=1e-6)
    assert ball_speed_mps(hv, BALL_MASS_KG, e) == pytest.approx((1.0 + e) / 2.0 * hv, rel=1e-12)


def test_arrays_and_a_swing_without_impact():
    out = ball_speed_mps(np.array([40.0, math.nan]), np.array([0.2, 0.2]))
    assert out[0] == pytest.approx(40.0 * 1.83 * 0.2 / (0.2 + BALL_MASS_KG)) and math.isnan(out[1])
    assert isinstance(ball_speed_mps(40.0, 0.2), float)


@pytest.mark.parametrize("bad", [-0.1, 1.01, math.nan])
def test_the_options_cor_is_checked(bad):
    with pytest.raises(fs.SpecError, match="SimulationOptions.cor"):
        fs.SimulationOptions(cor=bad)
