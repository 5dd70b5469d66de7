"""flexswing: a golf swing robot with a flexible shaft, and the shoulder torque that suits a club."""

from .specs import (Club, DeflectionSignal, InitialShaft, NeverRelease, ReleaseAtTime, ReleaseAtZeroCrossing,
                    Robot, SimulationOptions, SpecError, TrapezoidTorque)
from .modes import ShaftModes, uniform_shaft_modes
from .result import SwingEvent, SwingResult, SwingStatus
from .swing import PreparedSwing, largest_stable_step, simulate
from .planner import Calibration, PlanBounds, PlanningError, SwingPlan, calibrate, plan

__version__ = "0.1.0"

__all__ = [
    "Club", "DeflectionSignal", "InitialShaft", "NeverRelease", "ReleaseAtTime", "ReleaseAtZeroCrossing",
    "Robot", "SimulationOptions", "SpecError", "TrapezoidTorque", "ShaftModes", "uniform_shaft_modes",
    "SwingEvent", "SwingResult", "SwingStatus", "largest_stable_step", "simulate", "PreparedSwing",
    "Calibration", "PlanBounds", "PlanningError", "SwingPlan", "calibrate", "plan",
]
