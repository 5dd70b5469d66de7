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


# The public API: name -> the module that defines it. Each is imported on first use
# (``flexswing.simulate``, ``from flexswing import plan``), so that ``import flexswing`` and the
# command line, which parses its flags before it runs anything, import neither numba nor scipy.
PUBLIC_NAMES = {
    **{name: "core.specs" for name in ("Club", "DeflectionSignal", "InitialShaft", "NeverRelease", "ReleaseAtTime",
                                       "ReleaseAtZeroCrossing", "Robot", "ShaftModel", "SimulationOptions",
                                       "SpecError")},
    **{name: "core.torque" for name in ("TorqueFamily", "TorqueProfile", "TrapezoidFamily", "TrapezoidTorque",
                                        "TwoStepFamily")},
    **{name: "core.modes" for name in ("ShaftModes", "UniformShaft", "shaft_modes", "uniform_shaft_modes")},
    **{name: "simulator.integrators" for name in ("DOP853", "RK4", "ExactEngine")},
    **{name: "simulator.protocol" for name in ("EventRule", "Protocol", "swing_protocol")},
    **{name: "simulator.result" for name in ("Keep", "SwingEvent", "SwingResult", "SwingStatus")},
    **{name: "simulator.swing" for name in ("PreparedSwing", "largest_stable_step", "simulate")},
    **{name: "planning.planner" for name in ("Calibration", "PlanBounds", "PlanningError", "SwingPlan", "calibrate",
                                             "plan")},
    **{name: "core.impact" for name in ("BALL_MASS_KG", "DEFAULT_COR", "ball_speed_mps", "efficiency_index")},
    "correct_plan": "planning.adapt",
    "plan_optimised": "planning.optimise",
    "Swinger": "core.swingers",
    **{name: "planning.capacity" for name in ("CapacityPlan", "plan_at_capacity")},
    "read_swinger": "clubs.swingerfiles",
    "simulate_many": "simulator.batch",
    "sweep": "sweeps",
}


def __getattr__(name):
    """A public name (imported from its module on first use), or an old module path (``flexswing.kernels``)."""
    if name in PUBLIC_NAMES:
        value = getattr(_importlib.import_module("flexswing." + PUBLIC_NAMES[name]), name)
        globals()[name] = value
        return value
    if name in MOVED_MODULES:
        return _importlib.import_module("flexswing." + name)
    if name == "__version__":   # importlib.metadata costs a tenth of a second: read on first use
        from flexswing.common.version import __version__ as value
        globals()[name] = value
        return value
    raise AttributeError(f"module 'flexswing' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(PUBLIC_NAMES) | {"__version__"})

__all__ = [
    "Club", "DeflectionSignal", "InitialShaft", "NeverRelease", "ReleaseAtTime", "ReleaseAtZeroCrossing",
    "Robot", "ShaftModel", "SimulationOptions", "SpecError", "ExactEngine", "TrapezoidTorque", "TorqueProfile", "TrapezoidFamily",
    "ShaftModes", "UniformShaft", "shaft_modes", "uniform_shaft_modes", "RK4", "DOP853",
    "EventRule", "Protocol", "swing_protocol", "Keep",
    "SwingEvent", "SwingResult", "SwingStatus", "largest_stable_step", "simulate", "PreparedSwing",
    "Calibration", "PlanBounds", "PlanningError", "SwingPlan", "calibrate", "plan", "correct_plan",
    "plan_optimised", "simulate_many", "sweep",
    "TorqueFamily", "TwoStepFamily", "BALL_MASS_KG", "DEFAULT_COR", "ball_speed_mps", "efficiency_index",
    "Swinger", "CapacityPlan", "plan_at_capacity", "read_swinger",
]
