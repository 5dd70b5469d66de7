"""What a lab logs of one swing (:class:`MeasuredSwing`): sampled angles and torque, the release if known.

A measured swing is the input of an identification (:mod:`flexswing.lab.identify`) and
what the measured-swing CSVs hold (:mod:`flexswing.lab.swingfiles`); the virtual robot
(:mod:`flexswing.lab.virtual_robot`) makes them from a simulated swing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexswing.common.errors import SpecError, check_number as _check
from flexswing.core.torque import TorqueProfile


@dataclass(frozen=True)
class MeasuredSwing:
    """One measured swing: histories at the sample times (SI), and the release time if known.

    ``torque_nm`` is the shoulder torque as logged (the input of an identification);
    ``tip_deflection_m`` is optional (NaN-free when given). Histories run from t = 0 to
    at most the impact.
    """

    time_s: np.ndarray
    theta1_rad: np.ndarray
    theta2_rad: np.ndarray
    torque_nm: np.ndarray
    tip_deflection_m: np.ndarray | None = None
    release_time_s: float | None = None

    def __post_init__(self):
        t = np.asarray(self.time_s, dtype=float)
        if t.ndim != 1 or t.size < 10:
            raise SpecError("MeasuredSwing.time_s", f"{t.size} samples", "at least 10 samples")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
            raise SpecError("MeasuredSwing.time_s", "a time column", "finite, strictly increasing times")
        for name in ("theta1_rad", "theta2_rad", "torque_nm", "tip_deflection_m"):
            value = getattr(self, name)
            if value is None:
                continue
            a = np.asarray(value, dtype=float)
            if a.shape != t.shape or not np.all(np.isfinite(a)):
                raise SpecError(f"MeasuredSwing.{name}", f"{a.size} values", f"{t.size} finite values, one per time")
            object.__setattr__(self, name, a)
        if t[0] < 0.0:
            raise SpecError("MeasuredSwing.time_s", float(t[0]), "times from the trigger, t >= 0 s (drop the "
                            "pre-trigger samples, as read_measured_csv does)")
        object.__setattr__(self, "time_s", t)
        if self.release_time_s is not None:
            object.__setattr__(self, "release_time_s",
                               _check("MeasuredSwing.release_time_s", self.release_time_s, 0.0, float(t[-1]), unit="s"))

    @property
    def sample_hz(self) -> float:
        return 1.0 / float(np.median(np.diff(self.time_s)))

    def torque_profile(self, gain: float = 1.0) -> TorqueProfile:
        """The logged torque, times ``gain``, as a piecewise-linear profile (zero after the record)."""
        times = np.concatenate([self.time_s, [self.time_s[-1] + 1e-6]])
        values = np.concatenate([gain * self.torque_nm, [0.0]])
        return TorqueProfile.from_table(times, values)
