"""flexswing.lab.measured: a measured swing checks its columns when built and logs its torque as a profile.

The first test is moved unchanged from tests/test_virtual_robot.py (MeasuredSwing moved from
virtual_robot to lab/measured.py); the others are new.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flexswing.core.specs import SpecError
from flexswing.lab.measured import MeasuredSwing


def test_a_measured_swing_checks_its_columns_and_logs_a_profile():
    t = np.linspace(0.0, 0.1, 11)
    with pytest.raises(SpecError, match="at least 10 samples"):
        MeasuredSwing(t[:5], t[:5], t[:5], t[:5])
    with pytest.raises(SpecError, match="theta2_rad"):
        MeasuredSwing(t, t, t[:-1], t)
    with pytest.raises(SpecError, match="release_time_s"):
        MeasuredSwing(t, t, t, t, release_time_s=0.2)
    m = MeasuredSwing(t, t, t, 10.0 * t)
    profile = m.torque_profile(gain=2.0)
    assert profile(0.05) == pytest.approx(1.0, rel=1e-12)        # 2 x 10 x 0.05
    assert profile(0.2) == 0.0 and math.isclose(m.sample_hz, 100.0)


@pytest.mark.parametrize("change, field, words", [
    ({"time_s": np.r_[np.linspace(0.0, 0.1, 10), 0.1]}, "time_s", "strictly increasing"),
    ({"theta1_rad": np.r_[np.zeros(10), np.nan]}, "theta1_rad", "11 finite values, one per time"),
    ({"tip_deflection_m": np.zeros(11)[:-2]}, "tip_deflection_m", "11 finite values, one per time"),
    ({"release_time_s": -0.01}, "release_time_s", r"\[0, 0\.1\] s"),
])
def test_a_bad_column_or_release_names_its_field(change, field, words):
    t = np.linspace(0.0, 0.1, 11)
    columns = {"time_s": t, "theta1_rad": t, "theta2_rad": t, "torque_nm": t, **change}
    with pytest.raises(SpecError, match=words) as err:
        MeasuredSwing(**columns)
    assert err.value.field_name == f"MeasuredSwing.{field}"


def test_the_columns_become_float_arrays_and_the_swing_is_frozen():
    t = [0.01 * k for k in range(11)]
    m = MeasuredSwing(t, t, t, [1] * 11, tip_deflection_m=[0] * 11, release_time_s=0.05)
    for name in ("time_s", "theta1_rad", "theta2_rad", "torque_nm", "tip_deflection_m"):
        value = getattr(m, name)
        assert isinstance(value, np.ndarray) and value.dtype == np.float64 and value.shape == (11,)
    assert m.release_time_s == 0.05 and isinstance(m.release_time_s, float)
    assert MeasuredSwing(t, t, t, t).tip_deflection_m is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.release_time_s = 0.06
    profile = m.torque_profile()
    assert profile(0.005) == 1.0 and profile(0.1) == 1.0 and profile(0.1 + 2e-6) == 0.0
    assert profile(0.0) == 0.0              # the core's rule: zero outside the open interval of the knots
    assert math.isclose(m.sample_hz, 100.0, rel_tol=1e-12)
