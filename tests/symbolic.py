"""Helpers shared by the symbolic derivations of the equations of motion (test_dynamics, test_stiffened)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp


def unit_along(a):
    """e(a) = (cos a, sin a): the unit vector at angle a."""
    return sp.Matrix([sp.cos(a), sp.sin(a)])


def unit_normal(a):
    """n(a) = (-sin a, cos a): e(a) turned by +90 degrees."""
    return sp.Matrix([-sp.sin(a), sp.cos(a)])


def lagrange(T, V, coords, rates):
    """Mass matrix and -(h + g) of Lagrange's equations for energies T(v, v'), V(v).

    d/dt dT/dv' - dT/dv + dV/dv = Q with d/dt dT/dv' = J v'' + (d(dT/dv')/dv) v' (chain rule).
    """
    Tv = sp.Matrix([T]).jacobian(rates).T       # dT/dv'
    J = Tv.jacobian(rates)
    h = Tv.jacobian(coords) * sp.Matrix(rates) - sp.Matrix([T]).jacobian(coords).T
    g = sp.Matrix([V]).jacobian(coords).T
    return J, -(h + g)


def rel_err(a, b):
    """Component-wise relative error, guarded for entries that are exactly zero in both."""
    scale = np.maximum(np.abs(b), 1e-300)
    return np.where((a == 0) & (b == 0), 0.0, np.abs(a - b) / scale)


@dataclass(frozen=True, eq=False)
class SampledClub:
    """What a symbolic derivation is fed: the robot's and the club's constants (SI, the
    paper's names) and the club's modes at Gauss-Legendre nodes (xs, ws) on the shaft."""

    L1: float
    M1: float
    I1: float
    L2: float
    M2: float
    I2: float
    gs: float        # in-plane gravity, from the tilt (not the spec's own property: independent)
    L3: float
    M3: float
    EI: float
    Mp: float
    Rp: float
    Ip: float
    xg: np.ndarray   # nodes and weights on [-1, 1]
    wg: np.ndarray
    xs: np.ndarray   # nodes and weights on the shaft [0, L3]
    ws: np.ndarray
    phi: np.ndarray  # (n, nodes): the modes and their second derivatives at xs
    phi2: np.ndarray
    phi_L: np.ndarray   # phi(L3) and phi'(L3)
    dphi_L: np.ndarray

    @property
    def rho_a(self) -> float:
        return self.M3 / self.L3


def sample_club(robot, club, modes, n_nodes: int) -> SampledClub:
    """The constants of robot and club, and ``modes`` sampled at ``n_nodes`` Gauss-Legendre nodes."""
    L3 = club.shaft_length_m
    xg, wg = np.polynomial.legendre.leggauss(n_nodes)
    xs, ws = 0.5 * L3 * (xg + 1.0), 0.5 * L3 * wg
    return SampledClub(
        L1=robot.arm_length_m, M1=robot.arm_mass_kg, I1=robot.arm_inertia_kgm2,
        L2=robot.grip_length_m, M2=robot.grip_mass_kg, I2=robot.grip_inertia_kgm2,
        gs=robot.gravity_mps2 * math.sin(robot.plane_tilt_rad),
        L3=L3, M3=club.shaft_mass_kg, EI=club.shaft_ei_nm2,
        Mp=club.head_mass_kg, Rp=club.head_radius_m, Ip=club.head_inertia_kgm2,
        xg=xg, wg=wg, xs=xs, ws=ws, phi=modes.shape(xs), phi2=modes.shape(xs, derivative=2),
        phi_L=modes.shape([L3])[:, 0], dphi_L=modes.shape([L3], derivative=1)[:, 0])
