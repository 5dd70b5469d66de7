"""A swing's inputs in words: the club as the robot swings it, the torque, the release rule and the model.

One wording for every place that says what was swung: simulate's table, plan's club line, the
swing viewer's page (the command's and the report's), so that they never drift apart.
"""

from __future__ import annotations

from flexswing.core.specs import ReleaseRule, SpecError
from flexswing.core.torque import TrapezoidTorque, TwoStepFamily


def describe_torque(torque) -> str:
    """A torque in words: a trapezoid's Tmax, Tu, Te; a two-step's steps; else a table's knots and peak."""
    if isinstance(torque, TrapezoidTorque):
        return f"Tmax {torque.tmax_nm:g} N m, Tu {torque.tu_s * 1e3:g} ms, Te {torque.te_s * 1e3:g} ms"
    try:
        t1, t2, switch, tu, ramp = TwoStepFamily().values_of(torque)
    except SpecError:
        p = torque.profile()
        return (f"torque table of {len(p.times_s)} knots, peak {max(p.values_nm, key=abs):g} N m, "
                f"until {p.times_s[-1] * 1e3:g} ms")
    return (f"two steps: t1 {t1:g} N m until {switch * 1e3:g} ms, t2 {t2:g} N m until {tu * 1e3:g} ms, "
            f"ramps {ramp * 1e3:g} ms")


def describe_release(rule) -> str:
    """The release rule in words (its own :meth:`~flexswing.core.specs.ReleaseRule.describe`)."""
    return rule.describe() if isinstance(rule, ReleaseRule) else repr(rule)


def robot_club_text(club) -> str:
    """The club as the robot swings it, in one clause: EI, the flexible mass, the head (4 digits).

    A club held beyond its butt (fitting units: the part inside the robot's clamp is rigid)
    swings a flexible part that is the shaft and the grip beyond the clamp, not the shaft
    alone, and a profiled one an EI that is its tip-equivalent; both are said. The paper's
    club reads as before: ``EI 80 N m^2, shaft 0.075 kg, head 0.2 kg``.
    """
    ei = f"EI {club.shaft_ei_nm2:.4g} N m^2" + (" (tip-equivalent)" if club.shaft_profile is not None else "")
    mass = (f"flexible part {club.shaft_mass_kg:.4g} kg (shaft and grip beyond the robot's clamp)"
            if club.clamped_mass_kg > 0.0 else f"shaft {club.shaft_mass_kg:.4g} kg")
    return f"{ei}, {mass}, head {club.head_mass_kg:.4g} kg"


def describe_swinger(swinger, robot=None) -> str:
    """A swinger in one clause: its name and kind, its peak torque, its torque, and the links it swings with
    (``robot``: its own, or the robot flags' on top of them)."""
    from flexswing.common.files import printable

    r = swinger.robot if robot is None else robot
    return (f"{printable(swinger.name)} ({swinger.kind}), peak torque {swinger.peak_torque_nm:g} N m, its torque "
            f"{swinger.describe_torque()}; arm {r.arm_length_m:g} m, {r.arm_mass_kg:g} kg, "
            f"{r.arm_inertia_kgm2:g} kg m^2; grip part {r.grip_length_m:g} m, {r.grip_mass_kg:g} kg, "
            f"{r.grip_inertia_kgm2:g} kg m^2")


def describe_inputs(result) -> tuple[str, str]:
    """Two lines: the club and the torque a swing had, then its release rule and model (shaft model,
    modes, integrator, initial shaft, damping)."""
    club, torque, opts = result.club, result.torque, result.options
    step = {"rk4": f"dt {opts.dt_s * 1e3:g} ms", "adaptive": "adaptive DOP853"}.get(result.method)
    if step is None:
        step = f"{result.integrator.n_elements} ANCF elements, dt {result.integrator.dt_s * 1e3:g} ms"
    shaft = "rigid shaft" if opts.n_modes == 0 else f"{opts.n_modes} shaft modes"
    if result.method == "exact":
        shaft = "exact shaft"
    damping = f", damping ratio {opts.damping_ratio:g}" if opts.damping_ratio else ""
    return (f"{robot_club_text(club)}; {describe_torque(torque)}",
            f"release {describe_release(result.release)}; {opts.shaft_model.value} shaft model, {shaft}, {step}, "
            f"{opts.initial_shaft.value} initial shaft{damping}")


__all__ = ["describe_torque", "describe_release", "robot_club_text", "describe_swinger", "describe_inputs"]
