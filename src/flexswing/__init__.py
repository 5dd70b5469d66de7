"""flexswing: a golf swing robot with a flexible shaft, and the shoulder torque that suits a club."""

import importlib as _importlib
import importlib.abc as _importlib_abc
import importlib.util as _importlib_util
import sys as _sys

# The modules' paths before the package was split into folders (0.1.0): each old path
# imports the module at its new place (the same module object), for one release. New code
# imports the new paths; see docs/architecture.md.
MOVED_MODULES = {
    "numerics": "common.numerics",
    "files": "common.files",
    "specs": "core.specs",
    "torque": "core.torque",
    "modes": "core.modes",
    "kernels": "core.kernels",
    "validity": "core.validity",
    "kinematics": "core.kinematics",
    "compiled": "simulator.compiled",
    "dynamics": "simulator.dynamics",
    "protocol": "simulator.protocol",
    "integrators": "simulator.integrators",
    "result": "simulator.result",
    "swing": "simulator.swing",
    "batch": "simulator.batch",
    "exact": "simulator.exact",
    "units": "clubs.units",
    "fitting": "clubs.fitting",
    "clubfiles": "clubs.files",
    "club_entries": "clubs.entries",
    "planner": "planning.planner",
    "adapt": "planning.adapt",
    "swingfiles": "lab.swingfiles",
    "identify": "lab.identify",
    "virtual_robot": "lab.virtual_robot",
    "cli_clubs": "cli.clubs",
    "cli_identify": "cli.identify",
    "cli_sweep": "cli.sweep",
}


class _MovedModuleFinder(_importlib_abc.MetaPathFinder, _importlib_abc.Loader):
    """Resolves ``flexswing.<old>`` to the module at its new path (``sys.modules`` then holds that module)."""

    def find_spec(self, name, path=None, target=None):
        if name.startswith("flexswing.") and name[len("flexswing."):] in MOVED_MODULES:
            return _importlib_util.spec_from_loader(name, self)
        return None

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        new = _importlib.import_module("flexswing." + MOVED_MODULES[module.__name__[len("flexswing."):]])
        _sys.modules[module.__name__] = new


if not any(isinstance(f, _MovedModuleFinder) for f in _sys.meta_path):
    _sys.meta_path.append(_MovedModuleFinder())


def __getattr__(name):
    """``flexswing.kernels`` and the other old module attributes: the moved module (imported on first use)."""
    if name in MOVED_MODULES:
        return _importlib.import_module("flexswing." + name)
    raise AttributeError(f"module 'flexswing' has no attribute {name!r}")

from flexswing.core.specs import (Club, DeflectionSignal, InitialShaft, NeverRelease, ReleaseAtTime,
                                  ReleaseAtZeroCrossing, Robot, ShaftModel, SimulationOptions, SpecError)
from flexswing.core.torque import TorqueFamily, TorqueProfile, TrapezoidFamily, TrapezoidTorque, TwoStepFamily
from flexswing.core.modes import ShaftModes, UniformShaft, shaft_modes, uniform_shaft_modes
from flexswing.simulator.integrators import DOP853, RK4, ExactEngine
from flexswing.simulator.protocol import EventRule, Protocol, swing_protocol
from flexswing.simulator.result import Keep, SwingEvent, SwingResult, SwingStatus
from flexswing.simulator.swing import PreparedSwing, largest_stable_step, simulate
from flexswing.planning.planner import Calibration, PlanBounds, PlanningError, SwingPlan, calibrate, plan
from flexswing.planning.adapt import correct_plan
from flexswing.simulator.batch import simulate_many
from flexswing.sweeps import sweep

from flexswing.common.version import __version__  # noqa: E402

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
