"""Bending modes of the shaft: a clamped beam carrying the head on its tip.

The dynamics only ever sees a :class:`ShaftModes`: natural frequencies and the modal
integrals of a mass and stiffness description. :func:`uniform_shaft_modes` builds one
for the paper's uniform Euler-Bernoulli shaft from the exact characteristic equation;
a tapered shaft would build the same object another way.

Boundary conditions at the tip x = L (head of mass Mp, centre Rp beyond the tip along the
tangent, own inertia Ip), from the weak form of the beam equation:

    -EI phi'''(L) = w^2 Mp (phi(L) + Rp phi'(L))
     EI phi''(L)  = w^2 [Mp Rp (phi(L) + Rp phi'(L)) + Ip phi'(L)]

Modes are normalised by the paper's eq. (7): the mass inner product (shaft, head
translation and head rotation) of mode i with mode j equals M3 * delta_ij.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .specs import Club

# Gauss-Legendre nodes on [0, 1]: exact enough (1e-15) for modes up to lambda ~ 30.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(128)
_XI = 0.5 * (_GL_NODES + 1.0)
_WXI = 0.5 * _GL_WEIGHTS


@dataclass(frozen=True, eq=False)
class ShaftModes:
    """A truncated modal description of the shaft with the head, as the dynamics needs it.

    All arrays are indexed by mode. Integrals run over the shaft (density rho*A) and include
    the head where stated; ``x`` is measured from the shaft root O' along the shaft.

    Attributes
    ----------
    omega_rad_s : natural angular frequencies of the clamped shaft with the head [rad/s]
    tip_deflection : phi_i(L), tip deflection per unit modal coordinate [-]
    tip_slope_per_m : phi_i'(L) [1/m]
    head_deflection : psi_i = phi_i(L) + Rp phi_i'(L), head-centre deflection per unit q_i [-]
    first_moment_kg : A_i = int rho A phi_i dx + Mp psi_i [kg]
    axial_moment_kgm : int rho A x phi_i dx + Mp (L + Rp) psi_i + Ip phi_i'(L) [kg m]
    translational_mass_kg : N_ij = int rho A phi_i phi_j dx + Mp psi_i psi_j [kg]
    modal_mass_kg : N_ij + Ip phi_i'(L) phi_j'(L) (= M3 delta_ij by eq. 7) [kg]
    modal_stiffness_n_per_m : int EI phi_i'' phi_j'' dx [N/m]
    shaft_mass_kg, shaft_first_moment_kgm, shaft_second_moment_kgm2 : int rho A x^k dx, k = 0, 1, 2
    """

    length_m: float
    head_mass_kg: float
    head_radius_m: float
    head_inertia_kgm2: float
    shaft_mass_kg: float
    shaft_first_moment_kgm: float
    shaft_second_moment_kgm2: float
    omega_rad_s: np.ndarray
    tip_deflection: np.ndarray
    tip_slope_per_m: np.ndarray
    head_deflection: np.ndarray
    first_moment_kg: np.ndarray
    axial_moment_kgm: np.ndarray
    translational_mass_kg: np.ndarray
    modal_mass_kg: np.ndarray
    modal_stiffness_n_per_m: np.ndarray
    eigenvalues: np.ndarray  # lambda_i = beta_i L of the uniform beam
    shape_coefficients: np.ndarray  # (n, 4) coefficients of the stable basis, see _basis

    @property
    def n_modes(self) -> int:
        return int(self.omega_rad_s.shape[0])

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2.0 * math.pi)

    @property
    def frequencies_cpm(self) -> np.ndarray:
        """Natural frequencies in cycles per minute, the unit club fitters use."""
        return self.frequencies_hz * 60.0

    def shape(self, x_m: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Mode shapes phi_i(x) (or their derivative of the given order), shape (n_modes, len(x))."""
        xi = np.atleast_1d(np.asarray(x_m, dtype=float)) / self.length_m
        out = np.empty((self.n_modes, xi.size))
        for i, (lam, coef) in enumerate(zip(self.eigenvalues, self.shape_coefficients)):
            out[i] = _basis(lam, xi, derivative).T @ coef / self.length_m**derivative
        return out


def _basis(lam: float, xi: np.ndarray, derivative: int) -> np.ndarray:
    """The bounded basis cos, sin, exp(-lam xi), exp(-lam (1 - xi)) and its xi-derivatives.

    Using decaying exponentials instead of cosh/sinh avoids the cancellation that costs
    cosh/sinh forms about e^lam in accuracy for the higher modes. Shape (4, len(xi)).
    """
    c, s = np.cos(lam * xi), np.sin(lam * xi)
    e1, e2 = np.exp(-lam * xi), np.exp(-lam * (1.0 - xi))
    rows = {
        0: (c, s, e1, e2),
        1: (-s, c, -e1, e2),
        2: (-c, -s, e1, e2),
        3: (s, -c, -e1, e2),
    }[derivative]
    return lam**derivative * np.array(rows)


def _boundary_matrix(lam: float, mu: float, r: float, kappa: float) -> np.ndarray:
    """4x4 boundary-condition matrix in the stable basis; its determinant vanishes at modes.

    mu = Mp/M3, r = Rp/L, kappa = Ip/(M3 L^2): the head's mass, offset and inertia ratios.
    """
    zero, one = np.array([0.0]), np.array([1.0])
    b0, b1 = _basis(lam, zero, 0)[:, 0], _basis(lam, zero, 1)[:, 0]
    t0, t1 = _basis(lam, one, 0)[:, 0], _basis(lam, one, 1)[:, 0]
    t2, t3 = _basis(lam, one, 2)[:, 0], _basis(lam, one, 3)[:, 0]
    l4 = lam**4
    shear = -t3 - l4 * mu * (t0 + r * t1)
    moment = t2 - l4 * (mu * r * (t0 + r * t1) + kappa * t1)
    scale = 1.0 / (1.0 + l4)
    return np.array([b0, b1 / max(lam, 1.0), shear * scale, moment * scale])


def characteristic_function(lam: float, mu: float, r: float, kappa: float) -> float:
    """The (scaled) characteristic determinant; its positive roots are the lambda_i = beta_i L."""
    return float(np.linalg.det(_boundary_matrix(lam, mu, r, kappa)))


def characteristic_roots(n: int, mu: float, r: float, kappa: float) -> np.ndarray:
    """The first n positive roots of the characteristic equation, by scanning and Brent's method."""
    roots: list[float] = []
    step = 0.02
    lo = 1.0e-3
    f_lo = characteristic_function(lo, mu, r, kappa)
    while len(roots) < n:
        hi = lo + step
        f_hi = characteristic_function(hi, mu, r, kappa)
        if f_lo == 0.0:
            roots.append(lo)
        elif f_lo * f_hi < 0.0:
            roots.append(brentq(characteristic_function, lo, hi, args=(mu, r, kappa), xtol=1e-14, rtol=1e-15))
        lo, f_lo = hi, f_hi
        if lo > 50.0 * (n + 1):
            raise RuntimeError(f"found only {len(roots)} of {n} shaft modes")
    return np.array(roots)


@functools.lru_cache(maxsize=256)
def uniform_shaft_modes(club: Club, n_modes: int) -> ShaftModes:
    """The first ``n_modes`` modes of the club's uniform shaft with its head (cached per club)."""
    L, m3, ei = club.shaft_length_m, club.shaft_mass_kg, club.shaft_ei_nm2
    mp, rp, ip = club.head_mass_kg, club.head_radius_m, club.head_inertia_kgm2
    mu, r, kappa = mp / m3, rp / L, ip / (m3 * L**2)
    lams = characteristic_roots(n_modes, mu, r, kappa) if n_modes else np.zeros(0)

    coefs = np.zeros((n_modes, 4))
    phi_q = np.zeros((n_modes, _XI.size))    # phi on quadrature nodes
    phi2_q = np.zeros((n_modes, _XI.size))   # d2phi/dxi2 on quadrature nodes
    tip, tip_slope_xi = np.zeros(n_modes), np.zeros(n_modes)
    for i, lam in enumerate(lams):
        _, _, vt = np.linalg.svd(_boundary_matrix(lam, mu, r, kappa))
        c = vt[-1]
        # Normalise by eq. (7) in dimensionless form, then fix the sign: tip deflection > 0.
        p0, p1 = _basis(lam, np.array([1.0]), 0)[:, 0] @ c, _basis(lam, np.array([1.0]), 1)[:, 0] @ c
        phi = _basis(lam, _XI, 0).T @ c
        mass = m3 * np.sum(_WXI * phi * phi) + mp * (p0 + rp * p1 / L) ** 2 + ip * (p1 / L) ** 2
        c = c * math.sqrt(m3 / mass) * (1.0 if p0 >= 0 else -1.0)
        coefs[i] = c
        phi_q[i] = _basis(lam, _XI, 0).T @ c
        phi2_q[i] = _basis(lam, _XI, 2).T @ c
        tip[i] = _basis(lam, np.array([1.0]), 0)[:, 0] @ c
        tip_slope_xi[i] = _basis(lam, np.array([1.0]), 1)[:, 0] @ c

    slope = tip_slope_xi / L
    head = tip + rp * slope
    rho_a_int = m3 * (phi_q * _WXI).sum(axis=1)               # int rho A phi dx
    rho_a_x_int = m3 * L * (phi_q * _WXI * _XI).sum(axis=1)    # int rho A x phi dx
    n_shaft = m3 * (phi_q * _WXI) @ phi_q.T
    translational = n_shaft + mp * np.outer(head, head)
    modal_mass = translational + ip * np.outer(slope, slope)
    stiffness = ei / L**3 * (phi2_q * _WXI) @ phi2_q.T
    omega = lams**2 * math.sqrt(ei / (m3 / L * L**4))
    return ShaftModes(
        length_m=L, head_mass_kg=mp, head_radius_m=rp, head_inertia_kgm2=ip,
        shaft_mass_kg=m3, shaft_first_moment_kgm=m3 * L / 2.0, shaft_second_moment_kgm2=m3 * L**2 / 3.0,
        omega_rad_s=omega, tip_deflection=tip, tip_slope_per_m=slope, head_deflection=head,
        first_moment_kg=rho_a_int + mp * head,
        axial_moment_kgm=rho_a_x_int + mp * (L + rp) * head + ip * slope,
        translational_mass_kg=translational, modal_mass_kg=modal_mass,
        modal_stiffness_n_per_m=stiffness, eigenvalues=lams, shape_coefficients=coefs,
    )


__all__ = ["ShaftModes", "uniform_shaft_modes", "characteristic_function", "characteristic_roots"]
