"""What a plan with parameters to spare optimises (:mod:`flexswing.planning.optimise`): the objectives by name
and their values of a plan. Light (no simulator): the command line reads the names from here."""

from __future__ import annotations

OBJECTIVES = ("efficiency", "min-peak-torque")


def peak_torque_nm(torque) -> float:
    """The largest |torque| [N m] of a torque (its knots: the profile is linear between them)."""
    return max(abs(v) for v in torque.profile().values_nm)


def objective_value(objective: str, plan) -> float:
    """The objective's value of a plan in its own sense: the efficiency index of its swing (to maximise), or
    its peak torque [N m] (to minimise)."""
    return plan.swing.efficiency if objective == "efficiency" else peak_torque_nm(plan.torque)


__all__ = ["OBJECTIVES", "peak_torque_nm", "objective_value"]
