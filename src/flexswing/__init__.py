"""flexswing: a golf swing robot with a flexible shaft, and the shoulder torque that suits a club."""

from .specs import (Club, DeflectionSignal, InitialShaft, NeverRelease, ReleaseAtTime, ReleaseAtZeroCrossing,
                    Robot, SimulationOptions, SpecError, TrapezoidTorque)
from .modes import ShaftModes, uniform_shaft_modes
from .result import SwingEvent, SwingResult, SwingStatus
from .swing import largest_stable_step, simulate

__version__ = "0.1.0"

__all__ = [
    "Club", "DeflectionSignal", "InitialShaft", "NeverRelease", "ReleaseAtTime", "ReleaseAtZeroCrossing",
    "Robot", "SimulationOptions", "SpecError", "TrapezoidTorque", "ShaftModes", "uniform_shaft_modes",
    "SwingEvent", "SwingResult", "SwingStatus", "largest_stable_step", "simulate",
]
