"""The grids and settings of the reproduction (:class:`Grid`), part of every cache key."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexswing.planning.planner import PlanBounds
from flexswing.core.specs import SimulationOptions
from .paper import PAPER_BASE_TU_S, PAPER_RELEASE_OFFSET_S, PAPER_TE_S, PAPER_TMAX_NM


@dataclass(frozen=True)
class Grid:
    """Every grid and setting of the reproduction; part of each cache key.

    ``full()`` is the reproduction proper, ``quick()`` a coarse version for CI. Tu sweeps
    start at 50 ms, not 40 ms: with the paper's plateau Te = 50 ms a trapezoid cannot be
    shorter than its plateau. ``shaft_model`` is the paper's linear model for the figures
    and claims; the changed-verdicts section reruns the claims with ``"stiffened"``.
    """

    quick: bool = False
    te_s: float = PAPER_TE_S
    tmax_nm: float = PAPER_TMAX_NM      # Figs. 4, 5, 9, 10
    base_tu_s: float = PAPER_BASE_TU_S
    tu_min_s: float = 0.050
    tu_max_s: float = 0.600
    tu_step_s: float = 0.002
    tu_fit_half_window_s: float = 0.030  # Fig. 10: Hv(Tu) line fitted within +-30 ms of the posture root
    calibration_tmax_step_nm: float = 10.0
    release_offset_s: float = PAPER_RELEASE_OFFSET_S
    release_sweep_step_s: float = 0.005
    rigid_tmax_scan_step_nm: float = 5.0
    rigid_tmax_scan_max_nm: float = 500.0
    ei_values_nm2: tuple[float, ...] = (70.0, 90.0, 110.0)
    ic_values_kgm2: tuple[float, ...] = (0.227, 0.2525, 0.278)
    ic_shaft_ei_nm2: float = 70.0
    ic_shaft_mass_kg: float = 0.075
    planner_ei_nm2: float = 100.0
    speeds_mps: tuple[float, ...] = tuple(float(v) for v in range(33, 43))
    stick_speed_mps: float = 35.0
    stick_frame_s: float = 0.010
    shaft_points: int = 31
    shaft_model: str = "linear"

    @classmethod
    def full(cls) -> "Grid":
        return cls()

    @classmethod
    def quick_grid(cls) -> "Grid":
        return cls(quick=True, tu_step_s=0.010, calibration_tmax_step_nm=20.0, release_sweep_step_s=0.010,
                   rigid_tmax_scan_step_nm=10.0, speeds_mps=(33.0, 37.0, 42.0), shaft_points=21)

    def bounds(self) -> PlanBounds:
        """The planner's search bounds, with this grid's calibration step."""
        return PlanBounds(tmax_step_nm=self.calibration_tmax_step_nm)

    def options(self, **changes) -> SimulationOptions:
        """The simulation options of every swing of the reproduction (this grid's shaft model)."""
        return SimulationOptions(shaft_model=self.shaft_model, **changes)

    def tu_values_s(self) -> np.ndarray:
        n = int(math.floor((self.tu_max_s - self.tu_min_s) / self.tu_step_s + 1e-9)) + 1
        return np.round(self.tu_min_s + self.tu_step_s * np.arange(n), 9)

    def as_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


__all__ = ["Grid"]
