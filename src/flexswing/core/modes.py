"""Bending modes of the shaft: a clamped beam carrying the head on its tip.

The seam every shaft model goes through: a shaft *description* (:class:`UniformShaft`
today; a station table EI(x), m(x) next), a mode solver that returns its modes with the
head as a :class:`ModeShapes` (values and derivatives of each mode at quadrature points,
the form any solver, closed form or finite elements, can produce), and
:func:`modal_integrals`, which computes every modal integral of the equations of motion
from that one representation into a :class:`ShaftModes`. :func:`shaft_modes` is the one
entry point; for a uniform shaft it uses the exact characteristic equation
(:func:`uniform_shaft_shapes`).

Boundary conditions at the tip x = L (head of mass Mp, centre Rp beyond the tip along the
tangent, own inertia Ip), from the weak form of the beam equation:

    -EI phi'''(L) = w^2 Mp (phi(L) + Rp phi'(L))
     EI phi''(L)  = w^2 [Mp Rp (phi(L) + Rp phi'(L)) + Ip phi'(L)]

Modes are normalised by the paper's eq. (7): the mass inner product (shaft, head
translation and head rotation) of mode i with mode j equals M3 * delta_ij.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from flexswing.common.numerics import readonly
from flexswing.core.specs import Club, ShaftProfile

CLOSED_FORM_POINTS = 128   # Gauss-Legendre points of the closed form's rule: exact enough (1e-15) up to lambda ~ 30
FE_GAUSS_POINTS = 4        # per element piece of the finite-element solver


@functools.cache
def _gauss_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The n-point Gauss-Legendre nodes and weights on [0, 1] (computed on first use, not at import)."""
    nodes, weights = np.polynomial.legendre.leggauss(n)
    xi, wxi = 0.5 * (nodes + 1.0), 0.5 * weights
    xi.flags.writeable = wxi.flags.writeable = False
    return xi, wxi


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
    tip_shortening_per_m : S_ij(L) = int phi_i' phi_j' dx [1/m]: the tip moves inward by 1/2 q S q
    head_shortening_per_m : P_ij = S_ij(L) + Rp phi_i'(L) phi_j'(L) [1/m]: the head centre's inward shift
    shortening_mass_kg_per_m : G_ij = int (mbar(x) + Mp) phi_i' phi_j' dx + Mp Rp phi_i'(L) phi_j'(L) [kg/m]
    shortening_moment_kg : H0_ij = int (sbar(x) + Mp (L + Rp)) phi_i' phi_j' dx + Mp (L + Rp) Rp phi_i'(L) phi_j'(L)
        [kg], about O' (mbar, sbar: the shaft's mass outboard of x and its first moment about O';
        docs/stiffened-model.md)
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
    tip_shortening_per_m: np.ndarray
    head_shortening_per_m: np.ndarray
    shortening_mass_kg_per_m: np.ndarray
    shortening_moment_kg: np.ndarray
    shapes: "ModeShapes" = field(repr=False)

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

    @property
    def eigenvalues(self) -> np.ndarray:
        """lambda_i = beta_i L, the dimensionless roots of a uniform shaft's characteristic equation."""
        return np.sqrt(self.omega_rad_s * np.sqrt(self.shaft_mass_kg * self.length_m**3 /
                                                  np.mean(self.shapes.ei_nm2)))

    def shape(self, x_m: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Mode shapes phi_i(x) (or their derivative of the given order), shape (n_modes, len(x))."""
        return self.shapes.shape(x_m, derivative)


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
    from scipy.optimize import brentq   # here, not at the top: the command line parses without scipy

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


@dataclass(frozen=True)
class UniformShaft:
    """A uniform Euler-Bernoulli shaft: length, mass and bending stiffness (SI)."""

    length_m: float
    mass_kg: float
    ei_nm2: float

    @property
    def mass_per_length_kg_m(self) -> float:
        return self.mass_kg / self.length_m


@dataclass(frozen=True)
class Head:
    """The club head on the shaft tip: mass, centre offset beyond the tip, own inertia."""

    mass_kg: float
    radius_m: float
    inertia_kgm2: float


@dataclass(frozen=True, eq=False)
class ModeShapes:
    """Modes of a clamped shaft carrying the head, as values at quadrature points.

    ``x_m`` and ``weights_m`` are a quadrature rule on [0, L] (x from the clamp),
    ``mass_per_length_kg_m`` and ``ei_nm2`` the shaft's distributions there,
    ``outboard_mass_kg`` and ``outboard_moment_kgm`` the shaft's mass beyond each node and
    its first moment about the clamp (int_x^L rho A and int_x^L rho A sigma; the stiffened
    model's weights, which the solver knows exactly from its description); ``phi``,
    ``dphi`` (1/m) and ``ddphi`` (1/m^2) each mode's shape and derivatives there, shape
    (n, nodes); ``tip`` and ``tip_slope_per_m`` the tip values. Modes are normalised by
    eq. (7) (mass inner product with the head = shaft mass * delta_ij) with tip
    deflection > 0. ``shape`` evaluates a mode anywhere (for plots and stick figures).
    """

    length_m: float
    x_m: np.ndarray
    weights_m: np.ndarray
    mass_per_length_kg_m: np.ndarray
    ei_nm2: np.ndarray
    outboard_mass_kg: np.ndarray
    outboard_moment_kgm: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    tip: np.ndarray
    tip_slope_per_m: np.ndarray
    omega_rad_s: np.ndarray
    shape: Callable[[np.ndarray, int], np.ndarray] = field(repr=False)


def modal_integrals(shapes: ModeShapes, head: Head) -> "ShaftModes":
    """Every modal integral the equations of motion use, from one mode-shape representation."""
    w_mass = shapes.weights_m * shapes.mass_per_length_kg_m           # rho A dx
    x = shapes.x_m
    L, rp, mp, ip = shapes.length_m, head.radius_m, head.mass_kg, head.inertia_kgm2
    phi, ddphi = shapes.phi, shapes.ddphi
    slope = shapes.tip_slope_per_m
    head_defl = shapes.tip + rp * slope
    translational = (phi * w_mass) @ phi.T + mp * np.outer(head_defl, head_defl)
    # The foreshortening integrals (docs/stiffened-model.md, section 3), in the outboard-weight form.
    dphi, w = shapes.dphi, shapes.weights_m
    slopes = np.outer(slope, slope)
    tip_shortening = (dphi * w) @ dphi.T
    head_distance = L + rp
    return ShaftModes(
        length_m=L, head_mass_kg=mp, head_radius_m=rp, head_inertia_kgm2=ip,
        shaft_mass_kg=float(w_mass.sum()), shaft_first_moment_kgm=float(w_mass @ x),
        shaft_second_moment_kgm2=float(w_mass @ x**2),
        omega_rad_s=np.array(shapes.omega_rad_s), tip_deflection=np.array(shapes.tip), tip_slope_per_m=np.array(slope),
        head_deflection=head_defl,
        first_moment_kg=(phi * w_mass).sum(axis=1) + mp * head_defl,
        axial_moment_kgm=(phi * (w_mass * x)).sum(axis=1) + mp * (L + rp) * head_defl + ip * slope,
        translational_mass_kg=translational, modal_mass_kg=translational + ip * np.outer(slope, slope),
        modal_stiffness_n_per_m=(ddphi * (shapes.weights_m * shapes.ei_nm2)) @ ddphi.T,
        tip_shortening_per_m=tip_shortening, head_shortening_per_m=tip_shortening + rp * slopes,
        shortening_mass_kg_per_m=(dphi * (w * (shapes.outboard_mass_kg + mp))) @ dphi.T + mp * rp * slopes,
        shortening_moment_kg=((dphi * (w * (shapes.outboard_moment_kgm + mp * head_distance))) @ dphi.T
                              + mp * head_distance * rp * slopes),
        shapes=shapes,
    )


def uniform_shaft_shapes(shaft: UniformShaft, head: Head, n_modes: int) -> ModeShapes:
    """The first ``n_modes`` exact modes of a uniform shaft with the head (closed form)."""
    L, m3, ei = shaft.length_m, shaft.mass_kg, shaft.ei_nm2
    mu, r, kappa = head.mass_kg / m3, head.radius_m / L, head.inertia_kgm2 / (m3 * L**2)
    lams = characteristic_roots(n_modes, mu, r, kappa) if n_modes else np.zeros(0)
    xq, wq = _gauss_rule(CLOSED_FORM_POINTS)
    coefs = np.zeros((n_modes, 4))
    rp, mp, ip = head.radius_m, head.mass_kg, head.inertia_kgm2
    one = np.array([1.0])
    for i, lam in enumerate(lams):
        _, _, vt = np.linalg.svd(_boundary_matrix(lam, mu, r, kappa))
        c = vt[-1]
        # Normalise by eq. (7) in dimensionless form, then fix the sign: tip deflection > 0.
        p0, p1 = _basis(lam, one, 0)[:, 0] @ c, _basis(lam, one, 1)[:, 0] @ c
        phi = _basis(lam, xq, 0).T @ c
        mass = m3 * np.sum(wq * phi * phi) + mp * (p0 + rp * p1 / L) ** 2 + ip * (p1 / L) ** 2
        coefs[i] = c * math.sqrt(m3 / mass) * (1.0 if p0 >= 0 else -1.0)

    def shape(x_m: np.ndarray, derivative: int = 0) -> np.ndarray:
        xi = np.atleast_1d(np.asarray(x_m, dtype=float)) / L
        out = np.empty((n_modes, xi.size))
        for i, (lam, coef) in enumerate(zip(lams, coefs)):
            out[i] = _basis(lam, xi, derivative).T @ coef / L**derivative
        return out

    x = L * xq
    tip_values = shape(np.array([L]), 0)[:, 0], shape(np.array([L]), 1)[:, 0]
    return ModeShapes(
        length_m=L, x_m=x, weights_m=L * wq, mass_per_length_kg_m=np.full(x.size, m3 / L),
        ei_nm2=np.full(x.size, ei), outboard_mass_kg=m3 / L * (L - x), outboard_moment_kgm=0.5 * m3 / L * (L**2 - x**2),
        phi=shape(x, 0), dphi=shape(x, 1), ddphi=shape(x, 2),
        tip=tip_values[0], tip_slope_per_m=tip_values[1],
        omega_rad_s=lams**2 * math.sqrt(ei / (m3 / L * L**4)), shape=shape,
    )


FE_ELEMENTS = 240       # Hermite beam elements of the profile solver (frequencies converged to ~1e-10)


def _hermite(xi: np.ndarray, h: float, derivative: int) -> np.ndarray:
    """Cubic Hermite shape functions (w0, w0', w1, w1') on an element of length h, shape (4, len(xi))."""
    if derivative == 0:
        return np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
                         h * (-xi**2 + xi**3)])
    if derivative == 1:
        return np.array([-6 * xi + 6 * xi**2, h * (1 - 4 * xi + 3 * xi**2), 6 * xi - 6 * xi**2,
                         h * (-2 * xi + 3 * xi**2)]) / h
    return np.array([-6 + 12 * xi, h * (-4 + 6 * xi), 6 - 12 * xi, h * (-2 + 6 * xi)]) / h**2


SMALL_DENSE_DOFS = 4096   # a dense solve this small runs on one BLAS thread (the profile solver's: at most ~2,000)


def one_blas_thread(n_dofs: int):
    """A context in which BLAS (numpy's and scipy's OpenBLAS) runs on one thread, for a dense solve of
    ``n_dofs`` unknowns up to :data:`SMALL_DENSE_DOFS` (otherwise, and without threadpoolctl, no change).

    OpenBLAS starts a thread per core even for the profile solver's few-hundred-unknown matrices; on a
    busy machine the threads spin against other processes (``flexswing club --club driver-R`` ran 4.7
    times slower than on one thread). One thread rounds differently from several (the presets' figures
    move by at most 1.3e-13 relative) and gives what the test suite computes (tests/conftest.py runs on
    one thread). Only these solves are limited: numpy elsewhere keeps its threads.
    """
    if n_dofs > SMALL_DENSE_DOFS:
        return contextlib.nullcontext()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:    # a dependency (pyproject.toml); an environment without it solves as before
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _lowest_modes(K: np.ndarray, M: np.ndarray, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """The lowest eigenpairs of K v = w^2 M v, accurate to rounding for the low modes.

    A dense generalized eigensolver loses the lowest eigenvalues of a fine beam mesh to
    K's conditioning (1e-6 relative for the first mode at 240 elements); subspace
    iteration with K's Cholesky factor (K^-1 M favours the low modes) then Rayleigh-Ritz
    recovers them, started from the dense solver's vectors.
    """
    from scipy.linalg import cho_factor, cho_solve, eigh

    if n_modes == 0:
        return np.zeros(0), np.zeros((K.shape[0], 0))
    m = min(n_modes + 4, K.shape[0])
    with one_blas_thread(K.shape[0]):
        _, V = eigh(K, M, subset_by_index=[0, m - 1])
        factor = cho_factor(K)
        for _ in range(4):
            V = cho_solve(factor, M @ V)
            vals, Q = eigh(V.T @ K @ V, V.T @ M @ V)
            V = V @ Q
    return vals[:n_modes], V[:, :n_modes]


MERGE_FRACTION = 0.25   # stations (and mesh nodes) closer than this many elements are not both nodes


def _mesh_nodes(stations: np.ndarray, n_elements: int) -> np.ndarray:
    """The element boundaries of a station table: a uniform mesh, the stations, and no micro-elements.

    Stations within ``MERGE_FRACTION`` of an element of the first of a run are one cluster,
    whose node is the cluster's middle (a single station's node is the station itself); a
    node within that distance of the clamp or the tip gives way to that end, and a
    uniform-mesh node within it of a kept node gives way to that node. No element is then
    shorter than an eighth of the uniform one, so K's conditioning stays that of the mesh (a
    micrometre element made the stiffness matrix singular to rounding). A station that is
    not a node is not lost: the element integrals split at it (:func:`_element_rule`).
    """
    L = float(stations[-1])
    tol = MERGE_FRACTION * L / n_elements
    kept, first, last = [0.0], None, None       # the open cluster: its first and last station
    for s in map(float, stations[1:-1]):
        if first is not None and s - first < tol:
            last = s
            continue
        if first is not None:
            kept.append(0.5 * (first + last))
        first = last = s
    if first is not None:
        kept.append(0.5 * (first + last))
    kept = [k for k in kept if k == 0.0 or (k >= tol and L - k >= tol)]
    kept = np.array(kept + [L])
    base = np.linspace(0.0, L, n_elements + 1)
    gap = np.min(np.abs(base[:, None] - kept[None, :]), axis=1)
    return np.unique(np.concatenate([base[gap > tol], kept]))


def _element_rule(x0: float, h: float, inside: np.ndarray, xi: np.ndarray, wxi: np.ndarray):
    """Gauss points (as element coordinates t in [0, 1]) and weights [m] on one element.

    4-point Gauss on each piece between the stations inside the element: exact for the
    piecewise-linear EI and mass times the cubic shape functions (degree 7 on each piece).
    """
    if inside.size == 0:
        return xi, wxi * h
    cuts = np.concatenate([[0.0], (inside - x0) / h, [1.0]])
    lengths = np.diff(cuts)
    t = (cuts[:-1, None] + lengths[:, None] * xi[None, :]).ravel()
    return t, (lengths[:, None] * (wxi * h)[None, :]).ravel()


RAYLEIGH_TOLERANCE = 1e-3   # relative in w1^2: a missed or spurious first mode, not the rounding of a wild table (3e-5)


class ModeSolverError(ArithmeticError):
    """The finite-element modes failed their own checks (out of order, or the first mode missed)."""


def _rayleigh_first(K: np.ndarray, M: np.ndarray) -> float:
    """A Rayleigh quotient of the first mode, independent of the eigensolver (an upper bound on w1^2).

    The static deflection under a uniform acceleration, then one inverse iteration:
    u = K^-1 M u0, R = (u . M u0) / (u . M u), with no cancellation (K u = M u0 gives u K u
    as a sum of positive mass terms), within about (w1 / w2)^4 of w1^2.
    """
    from scipy.linalg import cho_factor, cho_solve

    with one_blas_thread(K.shape[0]):
        factor = cho_factor(K)
        u0 = np.zeros(K.shape[0])
        u0[0::2] = 1.0                      # w = 1, w' = 0 at every node
        u0 = cho_solve(factor, M @ u0)
        u = cho_solve(factor, M @ u0)
        return float((u @ M @ u0) / (u @ M @ u))


def _check_frequencies(omega: np.ndarray, rayleigh: float) -> None:
    """Raise ModeSolverError unless the frequencies ascend and the first is the Rayleigh quotient's."""
    if omega.size and not (np.all(np.isfinite(omega)) and np.all(np.diff(omega) > 0.0)):
        raise ModeSolverError(f"the profile's mode frequencies {omega / (2 * math.pi)} Hz are not ascending")
    if omega.size:
        gap = abs(omega[0] ** 2 / rayleigh - 1.0)
        if not gap <= RAYLEIGH_TOLERANCE:
            raise ModeSolverError(f"the first mode, {omega[0] / (2 * math.pi):.6g} Hz, differs from the Rayleigh "
                                  f"quotient's {math.sqrt(rayleigh) / (2 * math.pi):.6g} Hz by {gap:.2g} "
                                  f"(relative in w^2; at most {RAYLEIGH_TOLERANCE:g})")


def profile_shaft_shapes(profile: ShaftProfile, head: Head, n_modes: int,
                         n_elements: int = FE_ELEMENTS) -> ModeShapes:
    """The first ``n_modes`` modes of a station-table shaft with the head, by finite elements.

    Euler-Bernoulli cubic Hermite elements, clamped at x = 0; the head (mass Mp, centre Rp
    beyond the tip along the tangent, own inertia Ip) adds Mp (w + Rp w')^2 + Ip w'^2 at the
    tip to the mass. The stations are element boundaries where they are at least a quarter
    element apart; closer stations are merged as nodes (:func:`_mesh_nodes`), and every
    element integral splits at the stations inside it, 4-point Gauss on each piece, exact
    for the piecewise-linear EI and mass, so a merged station changes nothing but rounding
    (merging rather than a station-blind mesh keeps every table's results as they were).
    The same points are the returned quadrature rule, so the modal stiffness is the
    eigenvalue's exactly. Normalised as the closed form (eq. 7, tip deflection > 0); the
    frequencies are checked to ascend and the first against an independent Rayleigh
    quotient (:func:`_rayleigh_first`, :data:`RAYLEIGH_TOLERANCE`).
    """
    L = profile.length_m
    stations = np.asarray(profile.x_m)
    nodes = _mesh_nodes(stations, n_elements)
    ne = nodes.size - 1
    ndof = 2 * (ne + 1)
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    xi, wxi = _gauss_rule(FE_GAUSS_POINTS)
    lo = np.searchsorted(stations, nodes[:-1], side="right")
    hi = np.searchsorted(stations, nodes[1:], side="left")
    widths = np.diff(nodes)
    rules = [_element_rule(nodes[e], widths[e], stations[lo[e]:hi[e]], xi, wxi) for e in range(ne)]
    ends = np.cumsum([t.size for t, _ in rules])
    t_all = np.concatenate([t for t, _ in rules])
    h_all = np.repeat(widths, [t.size for t, _ in rules])
    # Every element's points at once; each product below is the one a loop over the elements forms (same bits)
    x_all = np.repeat(nodes[:-1], [t.size for t, _ in rules]) + h_all * t_all
    w_all = np.concatenate([w for _, w in rules])
    N0, N2 = _hermite(t_all, h_all, 0), _hermite(t_all, h_all, 2)
    N2w, N0w = N2 * (w_all * profile.ei_at(x_all)), N0 * (w_all * profile.mass_at(x_all))
    for e, (a, b) in enumerate(zip(np.concatenate([[0], ends[:-1]]), ends)):
        sl = slice(2 * e, 2 * e + 4)
        K[sl, sl] += N2w[:, a:b] @ N2[:, a:b].T
        M[sl, sl] += N0w[:, a:b] @ N0[:, a:b].T
    mp, rp, ip = head.mass_kg, head.radius_m, head.inertia_kgm2
    M[-2:, -2:] += mp * np.array([[1.0, rp], [rp, rp * rp]]) + ip * np.array([[0.0, 0.0], [0.0, 1.0]])
    free = slice(2, ndof)   # clamped: w(0) = w'(0) = 0
    Kf, Mf = K[free, free], M[free, free]
    vals, vecs = _lowest_modes(Kf, Mf, n_modes)
    dofs = np.zeros((ndof, n_modes))
    dofs[2:] = vecs
    shaft_mass = float(w_all @ profile.mass_at(x_all))
    # eq. (7): mass inner product with the head = shaft mass; tip deflection positive
    norms = np.sqrt(np.einsum("ij,ik,kj->j", dofs, M, dofs) / shaft_mass) if n_modes else np.zeros(0)
    dofs = dofs / norms
    dofs = dofs * np.where(dofs[-2] >= 0.0, 1.0, -1.0)

    def shape(x_m: np.ndarray, derivative: int = 0) -> np.ndarray:
        x = np.atleast_1d(np.asarray(x_m, dtype=float))
        e = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, ne - 1)
        h = nodes[e + 1] - nodes[e]
        t = (x - nodes[e]) / h
        basis = _hermite(t, h, derivative)                    # (4, points): each point's element's functions
        local = dofs[2 * e[None, :] + np.arange(4)[:, None]]  # (4, points, modes): that element's dofs
        return np.matmul(basis.T[:, None, :], local.transpose(1, 0, 2))[:, 0, :].T   # each point's basis @ dofs

    mbar, sbar = profile.outboard(x_all)
    ddphi = shape(x_all, 2)
    # The frequencies as Rayleigh quotients in their sum-of-squares form, int EI phi''^2 / M3:
    # no cancellation (K's entries are ~1e9 times the first mode's stiffness), and an
    # eigenvector error eps costs only eps^2.
    omega = np.sqrt((ddphi**2 * (w_all * profile.ei_at(x_all))).sum(axis=1) / shaft_mass)
    _check_frequencies(omega, _rayleigh_first(Kf, Mf) if n_modes else 0.0)
    return ModeShapes(
        length_m=L, x_m=x_all, weights_m=w_all, mass_per_length_kg_m=profile.mass_at(x_all),
        ei_nm2=profile.ei_at(x_all), outboard_mass_kg=mbar, outboard_moment_kgm=sbar,
        phi=shape(x_all, 0), dphi=shape(x_all, 1), ddphi=ddphi,
        tip=dofs[-2].copy(), tip_slope_per_m=dofs[-1].copy(), omega_rad_s=omega, shape=shape,
    )


def club_shaft(club: Club) -> UniformShaft | ShaftProfile:
    """The shaft description of a club: its station table, or a uniform shaft."""
    if club.shaft_profile is not None:
        return club.shaft_profile
    return UniformShaft(club.shaft_length_m, club.shaft_mass_kg, club.shaft_ei_nm2)


def uniform_profile(shaft: UniformShaft) -> ShaftProfile:
    """The two-station table of a uniform shaft."""
    return ShaftProfile.uniform(shaft.length_m, shaft.mass_kg, shaft.ei_nm2)


SHAPES_CACHE_SIZE = 64   # shaft descriptions whose modes are kept (a catalog's clubs, each in its clamps)
_shapes_cache: OrderedDict[tuple, ModeShapes] = OrderedDict()
_shapes_lock = threading.Lock()


def _shapes_key(shaft: UniformShaft | ShaftProfile, head: Head, n_modes: int) -> tuple:
    """The cache key of a solve: the description's kind, the mode count and a digest of every number's
    bytes (a station table's arrays, the head), so equal inputs, and only they, share their modes."""
    if isinstance(shaft, ShaftProfile):
        arrays = (shaft.x_m, shaft.ei_nm2, shaft.mass_per_length_kg_m)
    elif isinstance(shaft, UniformShaft):
        arrays = ((shaft.length_m, shaft.mass_kg, shaft.ei_nm2),)
    else:
        raise TypeError(f"no mode solver for {type(shaft).__name__}")
    digest = hashlib.sha256()
    for values in arrays + ((head.mass_kg, head.radius_m, head.inertia_kgm2),):
        data = np.asarray(values, dtype=float).tobytes()
        digest.update(len(data).to_bytes(8, "little") + data)
    return type(shaft).__name__, int(n_modes), digest.digest()


def _readonly_shapes(shapes: ModeShapes) -> ModeShapes:
    """The same modes with read-only copies of every array: a cached solve that no caller can change."""
    return dataclasses.replace(shapes, **{f.name: readonly(getattr(shapes, f.name))
                                          for f in dataclasses.fields(shapes)
                                          if isinstance(getattr(shapes, f.name), np.ndarray)})


def shaft_shapes(shaft: UniformShaft | ShaftProfile, head: Head, n_modes: int) -> ModeShapes:
    """The modes of any shaft description with the head: the closed form for a uniform
    shaft, finite elements (:func:`profile_shaft_shapes`) for a station table.

    Cached (the last :data:`SHAPES_CACHE_SIZE` descriptions, keyed by :func:`_shapes_key`), with
    read-only arrays: a club is solved once however often a command asks (its clamp frequency when
    fitted and when reported, its modes in the robot; ``compare``, a catalog sweep, ``identify``).
    A solve that raises is not kept.
    """
    key = _shapes_key(shaft, head, n_modes)
    with _shapes_lock:
        if key in _shapes_cache:
            _shapes_cache.move_to_end(key)
            return _shapes_cache[key]
    if isinstance(shaft, UniformShaft):
        shapes = uniform_shaft_shapes(shaft, head, n_modes)
    else:
        shapes = profile_shaft_shapes(shaft, head, n_modes)
    shapes = _readonly_shapes(shapes)
    with _shapes_lock:
        _shapes_cache[key] = shapes
        while len(_shapes_cache) > SHAPES_CACHE_SIZE:
            _shapes_cache.popitem(last=False)
    return shapes


def club_head(club: Club) -> Head:
    return Head(club.head_mass_kg, club.head_radius_m, club.head_inertia_kgm2)


@functools.lru_cache(maxsize=256)
def shaft_modes(club: Club, n_modes: int) -> ShaftModes:
    """The first ``n_modes`` modes of the club's shaft with its head, and their modal integrals (cached).

    The one entry point for every shaft description (:func:`shaft_shapes`): a uniform
    shaft uses the exact closed form, a station table the finite-element solver.
    """
    return modal_integrals(shaft_shapes(club_shaft(club), club_head(club), n_modes), club_head(club))


def uniform_shaft_modes(club: Club, n_modes: int) -> ShaftModes:
    """The modes of the club's uniform shaft (the closed form); same as :func:`shaft_modes`."""
    return shaft_modes(club, n_modes)


__all__ = ["ModeSolverError", "MERGE_FRACTION", "ShaftModes", "ModeShapes", "UniformShaft", "ShaftProfile", "Head", "modal_integrals", "shaft_modes",
           "profile_shaft_shapes", "shaft_shapes", "uniform_profile", "club_shaft", "club_head",
           "uniform_shaft_shapes", "uniform_shaft_modes", "characteristic_function", "characteristic_roots"]
