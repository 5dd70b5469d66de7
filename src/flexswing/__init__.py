"""flexswing: a golf swing robot with a flexible shaft, and the shoulder torque that suits a club."""

from .specs import (Club, DeflectionSignal, InitialShaft, NeverRelease, ReleaseAtTime, ReleaseAtZeroCrossing,
                    Robot, ShaftModel, SimulationOptions, SpecError)
from .torque import TorqueProfile, TrapezoidFamily, TrapezoidTorque
from .torque import TorqueFamily, TwoStepFamily
from .modes import ShaftModes, UniformShaft, shaft_modes, uniform_shaft_modes
from .integrators import DOP853, RK4, ExactEngine
from .protocol import EventRule, Protocol, swing_protocol
from .result import Keep, SwingEvent, SwingResult, SwingStatus
from .swing import PreparedSwing, largest_stable_step, simulate
from .planner import Calibration, PlanBounds, PlanningError, SwingPlan, calibrate, plan
from .adapt import correct_plan
from .batch import simulate_many
from .sweeps import sweep

__version__ = "0.1.0"

__all__ = [
    "Club", "DeflectionSignal", "InitialShaft", "NeverRelease", "ReleaseAtTime", "ReleaseAtZeroCrossing",
    "Robot", "ShaftModel", "SimulationOptions", "SpecError", "ExactEngine", "TrapezoidTorque", "TorqueProfile", "TrapezoidFamily",
    "ShaftModes", "UniformShaft", "shaft_modes", "uniform_shaft_modes", "RK4", "DOP853",
    "EventRule", "Protocol", "swing_protocol", "Keep",
    "SwingEvent", "SwingResult", "SwingStatus", "largest_stable_step", "simulate", "PreparedSwing",
    "Calibration", "PlanBounds", "PlanningError", "SwingPlan", "calibrate", "plan", "correct_plan",
    "simulate_many", "sweep",
    "TorqueFamily", "TwoStepFamily",
]
