"""The equations of motion as arrays: constants, modal matrices, and small helpers around them.

``J(v) v'' + h(v, v') + g(v) = p u`` with ``v = [theta1, theta2, q_1..q_n]``. The coefficients
follow the paper's notation (C1, C2, C3, G1, G2, D1, D2); the compiled evaluation is in
:mod:`flexswing.kernels`. This module turns specs and modes into the flat arrays the
kernels take, and offers the mass matrix, accelerations and energy at a state for tests
and analysis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels as K
from .modes import ShaftModes
from .specs import RK4_STABILITY_LIMIT, Club, Robot, TrapezoidTorque


@dataclass(frozen=True, eq=False)
class SystemArrays:
    """Everything the kernels need for one robot + club + torque, as float arrays."""

    constants: np.ndarray          # see kernels.I_* indices
    first_moment: np.ndarray       # A_i [kg]
    grip_coupling: np.ndarray      # B_i = L2 A_i + axial moment [kg m]
    translational_mass: np.ndarray  # N_ij [kg]
    modal_mass: np.ndarray         # M3 delta_ij [kg]
    modal_stiffness: np.ndarray    # K_ij [N/m]
    head_deflection: np.ndarray    # psi_i
    tip_deflection: np.ndarray     # phi_i(L)
    modal_mass_inverse: np.ndarray  # Mq^-1
    inverse_first_moment: np.ndarray  # Mq^-1 A
    inverse_grip_coupling: np.ndarray  # Mq^-1 B

    @property
    def n_modes(self) -> int:
        return int(self.first_moment.shape[0])

    @property
    def energy_args(self) -> tuple:
        """Arguments of the kernels that evaluate J and f (mass matrix, energies)."""
        return (self.constants, self.first_moment, self.grip_coupling, self.translational_mass,
                self.modal_mass, self.modal_stiffness)

    @property
    def kernel_args(self) -> tuple:
        """Arguments of the kernels that integrate (derivatives, the RK4 loop)."""
        return self.energy_args + (self.modal_mass_inverse, self.inverse_first_moment,
                                   self.inverse_grip_coupling)


def constants(robot: Robot, club: Club, modes: ShaftModes, torque: TrapezoidTorque) -> np.ndarray:
    """The constants vector: lengths, the paper's C1, C2, C3, G1, G2, in-plane gravity, torque."""
    L1, L2 = robot.arm_length_m, robot.grip_length_m
    M1, M2, Mp = robot.arm_mass_kg, robot.grip_mass_kg, club.head_mass_kg
    m3, s1, s2 = modes.shaft_mass_kg, modes.shaft_first_moment_kgm, modes.shaft_second_moment_kgm2
    LR = L2 + club.shaft_length_m + club.head_radius_m
    gs = robot.in_plane_gravity_mps2
    c1 = robot.arm_inertia_kgm2 + (M2 + m3 + Mp) * L1**2
    c2 = 0.5 * M2 * L2 + m3 * L2 + s1 + Mp * LR
    c3 = (robot.grip_inertia_kgm2 + m3 * L2**2 + 2.0 * L2 * s1 + s2 + Mp * LR**2
          + club.head_inertia_kgm2)
    g1 = (0.5 * M1 + M2 + m3 + Mp) * L1 * gs
    g2 = c2 * gs
    c = np.zeros(K.N_CONSTANTS)
    c[[K.I_L1, K.I_L2, K.I_LR, K.I_C1, K.I_C2, K.I_C3, K.I_G1, K.I_G2, K.I_GS]] = (
        L1, L2, LR, c1, c2, c3, g1, g2, gs)
    c[[K.I_TMAX, K.I_TU, K.I_TE]] = torque.tmax_nm, torque.tu_s, torque.te_s
    return c


def system_arrays(robot: Robot, club: Club, modes: ShaftModes, torque: TrapezoidTorque) -> SystemArrays:
    """Bundle the constants and the modal matrices for the kernels."""
    L2 = robot.grip_length_m
    first_moment = np.ascontiguousarray(modes.first_moment_kg, dtype=float)
    grip_coupling = np.ascontiguousarray(L2 * modes.first_moment_kg + modes.axial_moment_kgm, dtype=float)
    minv = np.ascontiguousarray(np.linalg.inv(modes.modal_mass_kg)) if modes.n_modes else np.zeros((0, 0))
    ma, mb = minv @ first_moment, minv @ grip_coupling
    c = constants(robot, club, modes, torque)
    c[[K.I_AA, K.I_AB, K.I_BB]] = first_moment @ ma, first_moment @ mb, grip_coupling @ mb
    return SystemArrays(
        constants=c,
        first_moment=first_moment,
        grip_coupling=grip_coupling,
        translational_mass=np.ascontiguousarray(modes.translational_mass_kg, dtype=float),
        modal_mass=np.ascontiguousarray(modes.modal_mass_kg, dtype=float),
        modal_stiffness=np.ascontiguousarray(modes.modal_stiffness_n_per_m, dtype=float),
        head_deflection=np.ascontiguousarray(modes.head_deflection, dtype=float),
        tip_deflection=np.ascontiguousarray(modes.tip_deflection, dtype=float),
        modal_mass_inverse=minv, inverse_first_moment=np.ascontiguousarray(ma),
        inverse_grip_coupling=np.ascontiguousarray(mb),
    )


def state_size(n_modes: int) -> int:
    """Length of the state vector: positions, rates, and the work done by the torque."""
    return 2 * (2 + n_modes) + 1


def mass_matrix_and_forces(arrays: SystemArrays, t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J(v) and p u - h - g at time t and state y, wrist free."""
    m = 2 + arrays.n_modes
    J, f = np.zeros((m, m)), np.zeros(m)
    K.mass_matrix_and_forces(t, np.asarray(y, float), *arrays.energy_args, J, f)
    return J, f


def derivatives(arrays: SystemArrays, t: float, y: np.ndarray, locked: bool) -> np.ndarray:
    """dy/dt; ``locked`` brakes the wrist."""
    m = 2 + arrays.n_modes
    dy = np.zeros_like(np.asarray(y, float))
    K.derivatives(t, np.asarray(y, float), locked, *arrays.kernel_args, dy, np.zeros(m))
    return dy


def total_energy(arrays: SystemArrays, y: np.ndarray) -> float:
    """Kinetic + gravitational + strain energy of state y [J]."""
    return float(sum(K.energies(np.asarray(y, float), *arrays.energy_args)))


def static_deflection(arrays: SystemArrays, theta2_rad: float) -> np.ndarray:
    """Modal coordinates of the shaft bent by gravity with the club held still at theta2."""
    if arrays.n_modes == 0:
        return np.zeros(0)
    gs = arrays.constants[K.I_GS]
    return np.linalg.solve(arrays.modal_stiffness, -gs * arrays.first_moment * np.cos(theta2_rad))


def highest_frequency_rad_s(arrays: SystemArrays) -> float:
    """Highest natural frequency of the linearised robot-plus-shaft, over wrist states and postures.

    With the joints free the shaft's modes stiffen (the grip part and arm move with them),
    so this exceeds the clamped-shaft frequency; the RK4 step limit is set from it.
    """
    n = arrays.n_modes
    if n == 0:
        return 0.0
    m = 2 + n
    stiffness = np.zeros((m, m))
    stiffness[2:, 2:] = arrays.modal_stiffness
    highest = 0.0
    y = np.zeros(state_size(n))
    for delta in np.linspace(-np.pi, np.pi, 25):
        y[0] = delta
        J, _ = mass_matrix_and_forces(arrays, 0.0, y)
        # Free wrist: all coordinates; locked: theta1 = theta2 + const.
        P = np.zeros((m, m - 1))
        P[0, 0] = P[1, 0] = 1.0
        P[2:, 1:] = np.eye(n)
        for mass, stiff in ((J, stiffness), (P.T @ J @ P, P.T @ stiffness @ P)):
            w2 = np.linalg.eigvals(np.linalg.solve(mass, stiff)).real
            highest = max(highest, float(np.sqrt(max(w2.max(), 0.0))))
    return highest


def largest_stable_step_s(arrays: SystemArrays) -> float:
    """The largest RK4 step that keeps the highest retained mode stable (omega dt <= 2.8)."""
    w = highest_frequency_rad_s(arrays)
    return np.inf if w == 0.0 else RK4_STABILITY_LIMIT / w
