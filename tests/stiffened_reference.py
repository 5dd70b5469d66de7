"""Reference implementation (plain numpy) of the second-order, "stiffened" shaft model.

The derivation is in ``docs/stiffened-model.md``. The shaft is inextensible: a bent shaft's
points move inward along it by ``u(s) = -1/2 q^T S(s) q``, ``S_ij(s) = int_0^s phi_i' phi_j'``,
and the head centre sits ``Rp`` beyond the tip along the deflected tip tangent. The kinetic
and potential energies are kept exactly to second order in ``(q, q')`` jointly, the joint
angles and rates being of order one. Compared with the paper's (linear) model this adds
two modal matrices and nothing else:

    G = int rho A S(s) ds + Mp P                   [kg/m]   shortening mass
    H = int rho A (L2 + s) S(s) ds + Mp L_R P      [kg]     shortening moment about the wrist
    P = S(L) + Rp phi'(L) phi'(L)^T                [1/m]    head-centre shortening

With them (E1 = 1/2 q^T G q, E2 = 1/2 q^T H q, E1' = q^T G q', E2' = q^T H q'):

    J01 = (C2 - E1) Lc + D1 Ls,   J11 = C3 + D2 - 2 E2,   J0q = Lc A + Ls G q
    h1  = ((C2 - E1) Ls - D1 Lc) w2^2 + 2 D1' Ls w2 - 2 E1' Lc w2 + Ls q'^T G q'
    h2  = -((C2 - E1) Ls - D1 Lc) w1^2 + (D2' - 2 E2') w2
    hq  = -A Ls w1^2 - N q w2^2 + (Lc w1^2 G + w2^2 H) q
    g2  = (C2 - E1) gs cos th2 - gs D1 sin th2,   gq = K q + gs A cos th2 - gs sin th2 G q

``stiffened=False`` sets G = H = P = 0, which is the paper's model of ``docs/model.md``
term for term (checked against :func:`flexswing.simulator.dynamics.mass_matrix_and_forces`).

This module is a test oracle for the compiled kernels (``flexswing.core.kernels`` with
``shaft_model="stiffened"``), not a fast path: it imports only numpy, scipy and the
package's specs and modes, solves the full mass matrix densely, and runs the swing
protocol on scipy's own DOP853 (:func:`reference_swing`).
State vector as in :mod:`flexswing.core.kernels`:
``y = [theta1, theta2, q_1..q_n, omega1, omega2, qdot_1..qdot_n, W]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
from scipy.integrate import solve_ivp

from flexswing.core.modes import ShaftModes
from flexswing.core.specs import Club, Robot

N_NODES = 128  # Gauss-Legendre nodes for the shortening integrals (as modes.py uses)


@dataclass(frozen=True, eq=False)
class ShorteningIntegrals:
    """The modal integrals of the foreshortening, for one shaft (the grip length not included).

    tip_shortening_per_m : S(L)_ij = int_0^L phi_i' phi_j' ds [1/m]; the tip moves inward by 1/2 q^T S(L) q
    head_shortening_per_m : P_ij = S(L)_ij + Rp phi_i'(L) phi_j'(L) [1/m]; the head centre's inward shift
    shortening_mass_kg_per_m : G_ij = int rho A S ds + Mp P
                               = int (mbar(s) + Mp) phi_i' phi_j' ds + Mp Rp phi_i'(L) phi_j'(L) [kg/m]
    shortening_moment_kg : H0_ij = int rho A s S ds + Mp (L + Rp) P
                           = int (sbar(s) + Mp (L + Rp)) phi_i' phi_j' ds + Mp (L + Rp) Rp phi_i'(L) phi_j'(L) [kg]
    (mbar(s) = int_s^L rho A dsigma, sbar(s) = int_s^L rho A sigma dsigma: the shaft mass outboard of s
    and its first moment about O'.)
    """

    tip_shortening_per_m: np.ndarray
    head_shortening_per_m: np.ndarray
    shortening_mass_kg_per_m: np.ndarray
    shortening_moment_kg: np.ndarray


def shortening_integrals(modes: ShaftModes, line_density: Optional[Callable[[np.ndarray], np.ndarray]] = None,
                         n_nodes: int = N_NODES) -> ShorteningIntegrals:
    """G, H0, S(L) and P of a shaft from its mode-shape slopes at Gauss-Legendre points.

    ``line_density(s)`` is rho A(s) [kg/m] (default: uniform, M3 / L). Uses the
    outboard-weight form (the order of the double integral swapped), so only phi' at the
    nodes is needed; any mode solver that can give phi'(s) supplies these.
    """
    L, n = modes.length_m, modes.n_modes
    mp, rp = modes.head_mass_kg, modes.head_radius_m
    if line_density is None:
        rho = modes.shaft_mass_kg / L
        line_density = lambda s: np.full_like(np.asarray(s, float), rho)  # noqa: E731
    xg, wg = np.polynomial.legendre.leggauss(n_nodes)
    s = 0.5 * L * (xg + 1.0)
    w = 0.5 * L * wg
    # Outboard mass and first moment: int_s^L rho A dsigma and int_s^L rho A sigma dsigma,
    # by Gauss-Legendre on [s_k, L] for every node (exact for a uniform or polynomial shaft).
    half = 0.5 * (L - s)[:, None]
    sig = s[:, None] + half * (xg[None, :] + 1.0)
    rho_sig = line_density(sig.ravel()).reshape(sig.shape)
    mbar = (half * wg[None, :] * rho_sig).sum(axis=1)
    sbar = (half * wg[None, :] * rho_sig * sig).sum(axis=1)
    dphi = modes.shape(s, derivative=1) if n else np.zeros((0, s.size))   # (n, nodes)
    slope = modes.shape([L], derivative=1)[:, 0] if n else np.zeros(0)
    ss = np.outer(slope, slope)
    s_tip = (dphi * w) @ dphi.T
    p = s_tip + rp * ss
    g = (dphi * (w * (mbar + mp))) @ dphi.T + mp * rp * ss
    h0 = (dphi * (w * (sbar + mp * (L + rp)))) @ dphi.T + mp * (L + rp) * rp * ss
    return ShorteningIntegrals(s_tip, p, g, h0)


@dataclass(frozen=True, eq=False)
class StiffenedSystem:
    """Constants and modal matrices of the stiffened model (G = H = P = 0: the linear model)."""

    L1: float
    L2: float
    LR: float          # L2 + L3 + Rp
    C1: float
    C2: float
    C3: float
    G1: float
    gs: float          # in-plane gravity [m/s^2]
    A: np.ndarray      # first moment [kg]
    B: np.ndarray      # L2 A + axial moment [kg m]
    N: np.ndarray      # translational mass [kg]
    Mq: np.ndarray     # modal mass [kg]
    K: np.ndarray      # modal stiffness [N/m]
    G: np.ndarray      # shortening mass [kg/m]
    H: np.ndarray      # L2 G + H0: shortening moment about the wrist [kg]
    P: np.ndarray      # head-centre shortening [1/m]
    tip: np.ndarray    # phi(L)
    psi: np.ndarray    # phi(L) + Rp phi'(L)
    stiffened: bool

    @property
    def n_modes(self) -> int:
        return int(self.A.shape[0])


def build(robot: Robot, club: Club, modes: ShaftModes, *, stiffened: bool = True,
          line_density: Optional[Callable[[np.ndarray], np.ndarray]] = None) -> StiffenedSystem:
    """The stiffened (or, with ``stiffened=False``, the linear) model of a robot and club."""
    L1, L2 = robot.arm_length_m, robot.grip_length_m
    M1, M2, Mp = robot.arm_mass_kg, robot.grip_mass_kg, club.head_mass_kg
    m3, s1, s2 = modes.shaft_mass_kg, modes.shaft_first_moment_kgm, modes.shaft_second_moment_kgm2
    LR = L2 + club.shaft_length_m + club.head_radius_m
    gs = robot.gravity_mps2 * math.sin(robot.plane_tilt_rad)
    C1 = robot.arm_inertia_kgm2 + (M2 + m3 + Mp) * L1**2
    C2 = 0.5 * M2 * L2 + m3 * L2 + s1 + Mp * LR
    C3 = robot.grip_inertia_kgm2 + m3 * L2**2 + 2.0 * L2 * s1 + s2 + Mp * LR**2 + club.head_inertia_kgm2
    G1 = (0.5 * M1 + M2 + m3 + Mp) * L1 * gs
    n = modes.n_modes
    A = np.array(modes.first_moment_kg, float)
    B = L2 * A + np.array(modes.axial_moment_kgm, float)
    if stiffened:
        si = shortening_integrals(modes, line_density)
        G, H, P = si.shortening_mass_kg_per_m, L2 * si.shortening_mass_kg_per_m + si.shortening_moment_kg, \
            si.head_shortening_per_m
    else:
        G = H = P = np.zeros((n, n))
    return StiffenedSystem(L1=L1, L2=L2, LR=LR, C1=C1, C2=C2, C3=C3, G1=G1, gs=gs, A=A, B=B,
                           N=np.array(modes.translational_mass_kg, float), Mq=np.array(modes.modal_mass_kg, float),
                           K=np.array(modes.modal_stiffness_n_per_m, float), G=G, H=H, P=P,
                           tip=np.array(modes.tip_deflection, float), psi=np.array(modes.head_deflection, float),
                           stiffened=stiffened)


def _split(sys: StiffenedSystem, y: np.ndarray):
    n = sys.n_modes
    m = 2 + n
    y = np.asarray(y, float)
    return y[0], y[1], y[2:m], y[m], y[m + 1], y[m + 2:2 * m]


def mass_matrix(sys: StiffenedSystem, y: np.ndarray) -> np.ndarray:
    """J(v) of  J v'' + h + g = p u  (only the positions in y are used)."""
    th1, th2, q, _, _, _ = _split(sys, y)
    n = sys.n_modes
    m = 2 + n
    d = th1 - th2
    lc, ls = sys.L1 * math.cos(d), sys.L1 * math.sin(d)
    gq, hq = sys.G @ q, sys.H @ q
    e1, e2 = 0.5 * q @ gq, 0.5 * q @ hq
    d1, d2 = sys.A @ q, q @ sys.N @ q
    J = np.empty((m, m))
    J[0, 0] = sys.C1
    J[0, 1] = J[1, 0] = (sys.C2 - e1) * lc + d1 * ls
    J[1, 1] = sys.C3 + d2 - 2.0 * e2
    J[0, 2:] = J[2:, 0] = lc * sys.A + ls * gq
    J[1, 2:] = J[2:, 1] = sys.B
    J[2:, 2:] = sys.Mq
    return J


def forces(sys: StiffenedSystem, y: np.ndarray, q1: float, q2: float = 0.0) -> np.ndarray:
    """f = p u - h - g at state y with shoulder torque q1 and wrist torque q2 [N m]."""
    th1, th2, q, w1, w2, qd = _split(sys, y)
    d = th1 - th2
    lc, ls = sys.L1 * math.cos(d), sys.L1 * math.sin(d)
    gq, hq, nq = sys.G @ q, sys.H @ q, sys.N @ q
    e1, e1dot, e2dot = 0.5 * q @ gq, gq @ qd, hq @ qd
    qgq = qd @ sys.G @ qd
    d1, d1dot, d2dot = sys.A @ q, sys.A @ qd, 2.0 * nq @ qd
    c2s = sys.C2 - e1                       # the club's first moment about the wrist along e2
    k = c2s * ls - d1 * lc
    c2, s2 = math.cos(th2), math.sin(th2)
    h1 = k * w2 * w2 + 2.0 * d1dot * ls * w2 - 2.0 * e1dot * lc * w2 + ls * qgq
    h2 = -k * w1 * w1 + (d2dot - 2.0 * e2dot) * w2
    hqv = -sys.A * ls * w1 * w1 - nq * w2 * w2 + lc * w1 * w1 * gq + w2 * w2 * hq
    g1 = sys.G1 * math.cos(th1)
    g2 = c2s * sys.gs * c2 - sys.gs * d1 * s2
    gqv = sys.K @ q + sys.gs * sys.A * c2 - sys.gs * s2 * gq
    f = np.empty(2 + sys.n_modes)
    f[0] = q1 - h1 - g1
    f[1] = q2 - h2 - g2
    f[2:] = -hqv - gqv
    return f


def mass_matrix_and_forces(sys: StiffenedSystem, y: np.ndarray, q1: float, q2: float = 0.0):
    """(J, f) at state y, wrist free."""
    return mass_matrix(sys, y), forces(sys, y, q1, q2)


def _lock_projection(n: int) -> np.ndarray:
    P = np.zeros((2 + n, 1 + n))
    P[0, 0] = P[1, 0] = 1.0
    P[2:, 1:] = np.eye(n)
    return P


def derivatives(sys: StiffenedSystem, t: float, y: np.ndarray, torque: Optional[Callable[[float], float]],
                locked: bool) -> np.ndarray:
    """dy/dt; ``torque(t)`` is the shoulder torque (None: zero); ``locked`` brakes the wrist.

    With the wrist locked, v = P [theta, q] and P^T J P a = P^T f (the brake torque does
    no work). The last entry is the shoulder power Q1 omega1.
    """
    n = sys.n_modes
    m = 2 + n
    y = np.asarray(y, float)
    q1 = 0.0 if torque is None else float(torque(t))
    J, f = mass_matrix_and_forces(sys, y, q1)
    if locked:
        P = _lock_projection(n)
        acc = P @ np.linalg.solve(P.T @ J @ P, P.T @ f)
    else:
        acc = np.linalg.solve(J, f)
    dy = np.empty_like(y)
    dy[:m] = y[m:2 * m]
    dy[m:2 * m] = acc
    dy[2 * m] = q1 * y[m]
    return dy


def energies(sys: StiffenedSystem, y: np.ndarray) -> tuple[float, float, float]:
    """(kinetic, gravitational potential, strain) energy [J] of the state y, to second order."""
    th1, th2, q, _, _, _ = _split(sys, y)
    m = 2 + sys.n_modes
    rates = np.asarray(y, float)[m:2 * m]
    kinetic = 0.5 * rates @ mass_matrix(sys, y) @ rates
    e1 = 0.5 * q @ sys.G @ q
    gravity = (sys.G1 * math.sin(th1) + sys.gs * (sys.C2 - e1) * math.sin(th2)
               + sys.gs * (sys.A @ q) * math.cos(th2))
    strain = 0.5 * q @ sys.K @ q
    return float(kinetic), float(gravity), float(strain)


def head_kinematics(sys: StiffenedSystem, y: np.ndarray) -> tuple[float, float, float, float]:
    """Head-centre (X, Y, vX, vY): W + (L_R - 1/2 q^T P q) e2 + (psi . q) n2 and its rate."""
    th1, th2, q, w1, w2, qd = _split(sys, y)
    pq = sys.P @ q
    along = sys.LR - 0.5 * q @ pq
    along_dot = -pq @ qd
    yp, ypdot = sys.psi @ q, sys.psi @ qd
    c1, s1, c2, s2 = math.cos(th1), math.sin(th1), math.cos(th2), math.sin(th2)
    L1 = sys.L1
    x = L1 * c1 + along * c2 - yp * s2
    yy = L1 * s1 + along * s2 + yp * c2
    # v = L1 w1 n1 + (along w2 + yp') n2 + (along' - yp w2) e2
    a, b = along * w2 + ypdot, along_dot - yp * w2
    vx = -L1 * w1 * s1 - a * s2 + b * c2
    vy = L1 * w1 * c1 + a * c2 + b * s2
    return x, yy, vx, vy


def static_deflection(sys: StiffenedSystem, theta2: float) -> np.ndarray:
    """The shaft bent by gravity with the club held still at theta2: (K - gs sin th2 G) q = -gs A cos th2."""
    if sys.n_modes == 0:
        return np.zeros(0)
    return np.linalg.solve(sys.K - sys.gs * math.sin(theta2) * sys.G, -sys.gs * sys.A * math.cos(theta2))


__all__ = ["ShorteningIntegrals", "shortening_integrals", "StiffenedSystem", "build", "mass_matrix", "forces",
           "mass_matrix_and_forces", "derivatives", "energies", "head_kinematics", "static_deflection"]


def reference_swing(sys: StiffenedSystem, torque, end_time=1.5, post_impact=0.3, rtol=1e-11, atol=1e-11):
    """The swing protocol (static start, release at the tip's rising zero crossing, impact at
    X = 0 with Y < 0, theta_im) on scipy's solve_ivp(DOP853), restarted at the torque corners."""
    n = sys.n_modes
    m = 2 + n
    y = np.zeros(2 * m + 1)
    y[0] = math.pi / 2
    y[2:m] = static_deflection(sys, 0.0)

    def release_event(t, y):
        return float(sys.tip @ y[2:m])
    release_event.terminal, release_event.direction = True, 1.0

    def impact_event(t, y):
        return head_kinematics(sys, y)[0]
    impact_event.terminal, impact_event.direction = False, 1.0

    def theta_im_event(t, y):
        return y[0] - y[1]
    theta_im_event.terminal, theta_im_event.direction = False, -1.0

    breaks = sorted(set(torque.corner_times_s))
    t, locked = 0.0, True
    ev = {}
    t_stop = end_time
    tip_max, tip_at = 0.0, 0.0
    free_max = 0.0
    while t < t_stop - 1e-13:
        later = [b for b in breaks if b > t + 1e-12]
        t_seg = min(t_stop, later[0]) if later else t_stop
        events = [impact_event] + ([release_event] if locked else [theta_im_event])
        sol = solve_ivp(lambda tt, yy: derivatives(sys, tt, yy, torque, locked), (t, t_seg), y,
                        method="DOP853", rtol=rtol, atol=atol, events=events, dense_output=True)
        assert sol.status >= 0, sol.message
        t_last, y_last = sol.t[-1], sol.y[:, -1]
        released = False
        for fn, tes, yes in zip(events, sol.t_events, sol.y_events):
            if fn is impact_event and "impact" not in ev:
                for te, ye in zip(tes, yes):
                    if head_kinematics(sys, ye)[1] < 0.0:
                        ev["impact"] = (te, ye)
                        t_stop = min(end_time, te + post_impact)
                        break
            elif fn is theta_im_event and "theta_im" not in ev and len(tes):
                ev["theta_im"] = (tes[0], yes[0])
            elif fn is release_event and len(tes):
                released = True
                t_last, y_last = tes[0], yes[0]
        # Largest |tip deflection| up to impact, on a 0.1 ms grid of the dense output.
        t_hi = min(t_last, ev["impact"][0]) if "impact" in ev else t_last
        if t_hi > t:
            grid = np.linspace(t, t_hi, max(2, int((t_hi - t) / 1e-4) + 2))
            tips = sys.tip @ sol.sol(grid)[2:m]
            k = int(np.argmax(np.abs(tips)))
            if abs(tips[k]) > abs(tip_max):
                tip_max, tip_at = float(tips[k]), float(grid[k])
            if not locked and abs(tips[k]) > abs(free_max):
                free_max = float(tips[k])
        t, y = t_last, np.array(y_last)
        if released and locked:
            locked = False
            ev["release"] = (t, y.copy())
        if "impact" in ev and "theta_im" in ev:
            break
    out = {"release_s": ev.get("release", (math.nan,))[0], "impact_s": ev.get("impact", (math.nan,))[0],
           "theta_im": float(ev["theta_im"][1][0]) if "theta_im" in ev else math.nan,
           "tip_max_m": tip_max, "tip_max_at_s": tip_at, "free_max_m": free_max, "hv": math.nan,
           "tip_impact_m": math.nan}
    if "impact" in ev:
        _, _, vx, vy = head_kinematics(sys, ev["impact"][1])
        out["hv"] = math.hypot(vx, vy)
        out["tip_impact_m"] = float(sys.tip @ ev["impact"][1][2:m])
    return out
