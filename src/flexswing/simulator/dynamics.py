"""The equations of motion as a :class:`~flexswing.core.kernels.ModalSystem`, and helpers around them.

``J(v) v'' + h(v, v') + g(v) = p u`` with ``v = [theta1, theta2, q_1..q_n]``. The coefficients
follow the paper's notation (C1, C2, C3, G1, G2, D1, D2); the compiled evaluation is in
:mod:`flexswing.core.kernels`. This module is the one place that turns specs and modes into
the named terms the kernels take, and offers the mass matrix, accelerations and energy at
a state for tests and analysis.
"""

from __future__ import annotations

import numpy as np

from flexswing.core import kernels as K
from flexswing.simulator.compiled import call
from flexswing.core.kernels import ModalSystem
from flexswing.core.modes import ShaftModes, shaft_modes
from flexswing.core.specs import RK4_STABILITY_LIMIT, Club, Robot, ShaftModel, SimulationOptions, shaft_model_from
from flexswing.core.torque import TorqueProfile

_NO_TORQUE = TorqueProfile((0.0, 0.0), (0.0, 0.0))


def _array(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def torque_arrays(torque) -> tuple[np.ndarray, np.ndarray]:
    """The knots of a torque (a TrapezoidTorque or a TorqueProfile) as the kernels take them."""
    profile = torque.profile()
    return np.array(profile.times_s, dtype=float), np.array(profile.values_nm, dtype=float)


def modal_system(robot: Robot, club: Club, modes: ShaftModes, torque=None, *,
                 damping_ratio: float = 0.0, shaft_model: ShaftModel | str = ShaftModel.LINEAR) -> ModalSystem:
    """The named terms of the equations of motion for a robot, club (with its modes) and torque.

    ``damping_ratio`` adds modal damping C = 2 zeta omega_i Mq (zero: the paper's model).
    ``shaft_model`` "stiffened" adds the second-order foreshortening terms G, H, P
    (docs/stiffened-model.md); "linear" (the paper's) leaves them empty.
    """
    model = shaft_model_from(shaft_model)
    if model is ShaftModel.EXACT:
        raise ValueError("the exact shaft model is not modal: see flexswing.simulator.exact")
    L1, L2 = robot.arm_length_m, robot.grip_length_m
    M1, M2, Mp = robot.arm_mass_kg, robot.grip_mass_kg, club.head_mass_kg
    m3, s1, s2 = modes.shaft_mass_kg, modes.shaft_first_moment_kgm, modes.shaft_second_moment_kgm2
    # The club's part inside the grip part (fitting-unit clubs) is rigid with it: it adds to
    # the shaft's rigid-body mass moments about O' and to nothing modal.
    m3 += club.clamped_mass_kg
    s1 += club.clamped_first_moment_kgm
    s2 += club.clamped_second_moment_kgm2
    LR = L2 + club.shaft_length_m + club.head_radius_m
    gs = robot.in_plane_gravity_mps2
    c1 = robot.arm_inertia_kgm2 + (M2 + m3 + Mp) * L1**2
    c2 = 0.5 * M2 * L2 + m3 * L2 + s1 + Mp * LR
    c3 = (robot.grip_inertia_kgm2 + m3 * L2**2 + 2.0 * L2 * s1 + s2 + Mp * LR**2
          + club.head_inertia_kgm2)
    g1 = (0.5 * M1 + M2 + m3 + Mp) * L1 * gs
    g2 = c2 * gs
    first_moment = _array(modes.first_moment_kg)
    grip_coupling = _array(L2 * modes.first_moment_kg + modes.axial_moment_kgm)
    minv = _array(np.linalg.inv(modes.modal_mass_kg)) if modes.n_modes else np.zeros((0, 0))
    ma, mb = _array(minv @ first_moment), _array(minv @ grip_coupling)
    n = modes.n_modes
    damping = np.zeros((0, 0))
    if damping_ratio:
        damping = _array(2.0 * damping_ratio * np.diag(modes.omega_rad_s) @ modes.modal_mass_kg)
    empty = np.zeros((0, 0))
    shortening, grip_shortening, inverse_shortening, head_shortening = empty, empty, empty, empty
    if model is ShaftModel.STIFFENED and n:
        shortening = _array(modes.shortening_mass_kg_per_m)
        grip_shortening = _array(L2 * modes.shortening_mass_kg_per_m + modes.shortening_moment_kg)
        inverse_shortening = _array(minv @ shortening)
        head_shortening = _array(modes.head_shortening_per_m)
    times, values = torque_arrays(torque if torque is not None else _NO_TORQUE)
    system = ModalSystem(
        arm_length_m=float(L1), grip_length_m=float(L2), head_distance_m=float(LR),
        c1=float(c1), c2=float(c2), c3=float(c3), g1=float(g1), g2=float(g2), gravity_mps2=float(gs),
        first_moment=first_moment, grip_coupling=grip_coupling, modal_mass=_array(modes.modal_mass_kg),
        softening=_array(modes.translational_mass_kg), stiffness=_array(modes.modal_stiffness_n_per_m),
        damping=damping, stiffened=bool(shortening.shape[0]), shortening_mass=shortening, grip_shortening_moment=grip_shortening,
        inverse_shortening_mass=inverse_shortening, head_shortening=head_shortening,
        head_deflection=_array(modes.head_deflection),
        tip_deflection=_array(modes.tip_deflection), tip_slope=_array(modes.tip_slope_per_m), modal_mass_inverse=minv,
        inverse_first_moment=ma, inverse_grip_coupling=mb,
        aa=float(first_moment @ ma), ab=float(first_moment @ mb), bb=float(grip_coupling @ mb),
        torque_times_s=times, torque_values_nm=values, coefficients=np.zeros(0),
    )
    return system._replace(coefficients=K.model_coefficients(system))


def swing_system(robot: Robot, club: Club, options: SimulationOptions) -> tuple[ShaftModes, ModalSystem]:
    """The modes and the modal system (without a torque) that a modal swing of these specs integrates."""
    modes = shaft_modes(club, options.n_modes)
    return modes, modal_system(robot, club, modes, damping_ratio=options.damping_ratio,
                               shaft_model=options.shaft_model)


def with_torque(system: ModalSystem, torque) -> ModalSystem:
    """The same system driven by another torque (the modal terms are shared, not copied)."""
    times, values = torque_arrays(torque)
    return system._replace(torque_times_s=times, torque_values_nm=values)


def state_size(n_modes: int) -> int:
    """Length of the state vector: positions, rates, and the work done by the torque."""
    return 2 * (2 + n_modes) + 1


def n_modes_of(system: ModalSystem) -> int:
    return int(system.first_moment.shape[0])


def mass_matrix_and_forces(system: ModalSystem, t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J(v) and p u - h - g at time t and state y, wrist free."""
    n = n_modes_of(system)
    m = 2 + n
    J, f = np.zeros((m, m)), np.zeros(K.uncompiled(K.force_scratch_size)(n))
    call("mass_matrix_and_forces", float(t), np.array(y, dtype=float), system, J, f, single_swing=True)
    return J, f[:m]


def derivatives(system: ModalSystem, t: float, y: np.ndarray, locked: bool) -> np.ndarray:
    """dy/dt; ``locked`` brakes the wrist."""
    dy = np.zeros_like(np.asarray(y, float))
    call("derivatives_call", float(t), np.array(y, dtype=float), bool(locked), system, dy,
         np.zeros(K.uncompiled(K.force_scratch_size)(n_modes_of(system))), single_swing=True)
    return dy


def total_energy(system: ModalSystem, y: np.ndarray) -> float:
    """Kinetic + gravitational + strain energy of state y [J]."""
    return float(sum(call("energies", np.array(y, dtype=float), system, single_swing=True)))


def head_kinematics(system: ModalSystem, y: np.ndarray) -> tuple[float, float, float, float]:
    """Head-centre (X, Y, vX, vY) in the fixed frame at state y."""
    return call("head_kinematics_call", np.array(y, dtype=float), system, single_swing=True)


def static_deflection(system: ModalSystem, theta2_rad: float) -> np.ndarray:
    """Modal coordinates of the shaft bent by gravity with the club held still at theta2.

    (K - g_s sin(theta2) G) q = -g_s A cos(theta2): the stiffened model adds the tension
    (or compression) of gravity along the shaft; G is empty in the linear model.
    """
    if n_modes_of(system) == 0:
        return np.zeros(0)
    stiffness = system.stiffness
    if system.shortening_mass.shape[0]:
        stiffness = stiffness - system.gravity_mps2 * np.sin(theta2_rad) * system.shortening_mass
    return np.linalg.solve(stiffness, -system.gravity_mps2 * system.first_moment * np.cos(theta2_rad))


def highest_frequency_rad_s(system: ModalSystem) -> float:
    """Highest natural frequency of the linearised robot-plus-shaft, over wrist states and postures.

    With the joints free the shaft's modes stiffen (the grip part and arm move with them),
    so this exceeds the clamped-shaft frequency; the RK4 step limit is set from it. The
    stiffened model's geometric stiffness grows with the rotation: it is included at
    ``GEOMETRIC_RATE_RAD_S`` (both joints), beyond any swing's rates, and with a 2 g
    acceleration of gravity along the shaft.
    """
    n = n_modes_of(system)
    if n == 0:
        return 0.0
    m = 2 + n
    stiffness = np.zeros((m, m))
    stiffness[2:, 2:] = system.stiffness
    if system.shortening_mass.shape[0]:
        rate2 = GEOMETRIC_RATE_RAD_S**2
        geometric = ((system.arm_length_m * rate2 + 2.0 * abs(system.gravity_mps2)) * system.shortening_mass
                     + rate2 * (system.grip_shortening_moment - system.softening))
        stiffness[2:, 2:] += np.maximum(geometric, 0.0) if n == 1 else _positive_part(geometric)
    highest = 0.0
    y = np.zeros(state_size(n))
    for delta in np.linspace(-np.pi, np.pi, 25):
        y[0] = delta
        J, _ = mass_matrix_and_forces(system, 0.0, y)
        # Free wrist: all coordinates; locked: theta1 = theta2 + const.
        P = np.zeros((m, m - 1))
        P[0, 0] = P[1, 0] = 1.0
        P[2:, 1:] = np.eye(n)
        for mass, stiff in ((J, stiffness), (P.T @ J @ P, P.T @ stiffness @ P)):
            w2 = np.linalg.eigvals(np.linalg.solve(mass, stiff)).real
            highest = max(highest, float(np.sqrt(max(w2.max(), 0.0))))
    return highest


GEOMETRIC_RATE_RAD_S = 80.0  # the rate at which the stiffened model's step check takes its geometric stiffness


def _positive_part(matrix: np.ndarray) -> np.ndarray:
    """The positive semi-definite part of a symmetric matrix (its negative eigenvalues set to zero)."""
    w, v = np.linalg.eigh(0.5 * (matrix + matrix.T))
    return (v * np.maximum(w, 0.0)) @ v.T


def largest_stable_step_s(system: ModalSystem) -> float:
    """The largest RK4 step that keeps the highest retained mode stable (omega dt <= 2.8)."""
    w = highest_frequency_rad_s(system)
    return np.inf if w == 0.0 else RK4_STABILITY_LIMIT / w


__all__ = ["ModalSystem", "modal_system", "with_torque", "state_size", "mass_matrix_and_forces", "derivatives",
           "total_energy", "head_kinematics", "static_deflection", "highest_frequency_rad_s",
           "largest_stable_step_s"]
