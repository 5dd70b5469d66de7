"""The compiled equations of motion against an independent symbolic derivation.

The reference is built here from the kinematics of docs/model.md alone: positions of
every mass in the fixed frame as sympy expressions of the generalised coordinates
v = [theta1, theta2, q_1..q_n], velocities by the chain rule, kinetic and potential
energies summed over the bodies, Lagrange's equations by sympy differentiation. The
shaft is a row of Gauss-Legendre point masses carrying the real mode shapes
(``ShaftModes.shape``) evaluated numerically at the nodes; nothing is taken from
kernels.py or dynamics.py except the function under test.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp

import flexswing as fs
from symbolic import lagrange, rel_err, sample_club, unit_along, unit_normal
from flexswing.simulator import dynamics
from flexswing.core.modes import uniform_shaft_modes

# The default robot and club, and an "odd" set where every parameter differs from the
# default (and from each other), so a coefficient that uses the wrong field cannot pass
# by coincidence.
ROBOTS_CLUBS = {
    "paper": (fs.Robot(), fs.Club()),
    "odd": (fs.Robot(arm_length_m=0.53, arm_mass_kg=4.3, arm_inertia_kgm2=0.31, grip_length_m=0.13,
                     grip_mass_kg=1.27, grip_inertia_kgm2=4.1e-3, plane_tilt_rad=1.1, gravity_mps2=9.7),
            fs.Club(shaft_length_m=1.07, shaft_mass_kg=0.093, shaft_ei_nm2=97.0, head_mass_kg=0.231,
                    head_radius_m=0.031, head_inertia_kgm2=1.7e-4)),
}
TORQUE = fs.TrapezoidTorque(tmax_nm=83.0, tu_s=0.131, te_s=0.047)

# Gauss-Legendre with 24 nodes integrates polynomials of degree 47 exactly; the mode
# shapes (lambda <= 4.7 for two modes) are entire functions whose products' Taylor
# tails beyond degree 47 are below 1e-20, so the point-mass shaft reproduces the modal
# integrals to rounding. The compiled code's 128-node integrals then agree with ours to
# ~1e-13 relative; 1e-9 leaves room for rounding in sums of terms of different sizes
# while any wrong coefficient (the smallest physical term in any row is > 1e-4 of the
# row's size at the random states below) is caught by orders of magnitude.
N_NODES = 24
RTOL = 1.0e-9








@functools.lru_cache(maxsize=None)
def _symbolic_bodies(n: int):
    """Lambdified Lagrange terms of each kind of body, with the body's data as parameters.

    Lagrange's equations are linear in T and V, so the system's J and f are the sums of
    the bodies' terms. A shaft node and the head are both point masses ``mm`` at
    ``W + a e(theta2) + (c . q) n(theta2)``; one symbolic point mass with symbolic
    ``mm, a, c`` serves all of them, which keeps the derivation a few seconds.
    """
    th1, th2 = sp.symbols("theta1 theta2")
    w1, w2 = sp.symbols("omega1 omega2")
    q = list(sp.symbols(f"q1:{n + 1}")) if n else []
    qd = list(sp.symbols(f"qd1:{n + 1}")) if n else []
    coords, rates = [th1, th2, *q], [w1, w2, *qd]
    rate_vec = sp.Matrix(rates)
    args = coords + rates

    def velocity(p):
        return p.jacobian(coords) * rate_vec

    half = sp.Rational(1, 2)
    L1, gs = sp.symbols("L1 g_s")
    W = L1 * unit_along(th1)                            # the wrist
    vW = velocity(W)

    # Arm: rigid, rotating about the fixed shoulder, CM at L1/2.
    M1, I1 = sp.symbols("M1 I1")
    arm = lagrange(half * I1 * w1**2, gs * M1 * (L1 / 2 * unit_along(th1))[1], coords, rates)
    # Grip part: rigid body, CM at L2/2 along e(theta2), inertia I2 about the wrist W:
    # T = 1/2 M v_W^2 + M v_W . (omega x r_cm) + 1/2 I_W omega^2.
    M2, I2, L2 = sp.symbols("M2 I2 L2")
    grip = lagrange(half * M2 * vW.dot(vW) + M2 * vW.dot(L2 / 2 * w2 * unit_normal(th2)) + half * I2 * w2**2,
                     gs * M2 * (W + L2 / 2 * unit_along(th2))[1], coords, rates)
    # A point mass mm at W + a e2 + y n2 with y = c . q; gravity along -Y0.
    mm, a = sp.symbols("m_pt a_pt")
    c = list(sp.symbols(f"c1:{n + 1}")) if n else []
    y = sp.Add(*[ci * qi for ci, qi in zip(c, q)])
    p = W + a * unit_along(th2) + y * unit_normal(th2)
    v = velocity(p)
    point = lagrange(half * mm * v.dot(v), gs * mm * p[1], coords, rates)
    # Head's own rotation: 1/2 Ip (theta2' + sum phi_i'(L) q_i')^2, with s_i = phi_i'(L).
    Ip = sp.Symbol("Ip")
    s = list(sp.symbols(f"s1:{n + 1}")) if n else []
    rot = lagrange(half * Ip * (w2 + sp.Add(*[si * qdi for si, qdi in zip(s, qd)])) ** 2, 0, coords, rates)
    # Strain energy at one node: 1/2 EIw (y'')^2 with y'' = d . q (EIw: EI times the weight).
    EIw = sp.Symbol("EI_w")
    d = list(sp.symbols(f"d1:{n + 1}")) if n else []
    strain = lagrange(sp.Integer(0) * w1, half * EIw * sp.Add(*[di * qi for di, qi in zip(d, q)]) ** 2,
                       coords, rates)

    def fn(params, JF):
        return sp.lambdify([params, args], [JF[0], JF[1]], "numpy")

    return {
        "arm": fn([L1, gs, M1, I1], arm),
        "grip": fn([L1, gs, M2, I2, L2], grip),
        "point": fn([L1, gs, mm, a, *c], point),
        "rot": fn([Ip, *s], rot),
        "strain": fn([EIw, *d], strain),
    }


def derive_equations(robot: fs.Robot, club: fs.Club, n: int):
    """(J(v), f(Q1, v, v')) for the wrist free, summed over the bodies of docs/model.md."""
    bodies = _symbolic_bodies(n)
    modes = uniform_shaft_modes(club, n)
    c = sample_club(robot, club, modes, N_NODES)

    terms = [(bodies["arm"], [c.L1, c.gs, c.M1, c.I1]), (bodies["grip"], [c.L1, c.gs, c.M2, c.I2, c.L2])]
    for k in range(N_NODES):                    # shaft: rho A w_k at axial L2 + x_k
        terms.append((bodies["point"], [c.L1, c.gs, c.rho_a * c.ws[k], c.L2 + c.xs[k], *c.phi[:, k]]))
        terms.append((bodies["strain"], [c.EI * c.ws[k], *c.phi2[:, k]]))
    # head centre: Rp beyond the tip along the tip tangent
    terms.append((bodies["point"], [c.L1, c.gs, c.Mp, c.L2 + c.L3 + c.Rp, *(c.phi_L + c.Rp * c.dphi_L)]))
    terms.append((bodies["rot"], [c.Ip, *c.dphi_L]))
    m = 2 + n

    def evaluate(Q1, state):
        J, f = np.zeros((m, m)), np.zeros(m)
        for fun, params in terms:
            Jb, fb = fun(params, list(state))
            J += np.array(Jb, dtype=float).reshape(m, m)
            f += np.array(fb, dtype=float).reshape(m)
        f[0] += Q1                              # shoulder torque; wrist free (Q2 = 0)
        return J, f

    return evaluate


@pytest.fixture(scope="module", params=[(name, n) for name in ROBOTS_CLUBS for n in (0, 2)],
                ids=lambda p: f"{p[0]}-n{p[1]}")
def system(request):
    name, n = request.param
    robot, club = ROBOTS_CLUBS[name]
    evaluate = derive_equations(robot, club, n)
    arrays = dynamics.modal_system(robot, club, uniform_shaft_modes(club, n), TORQUE)
    rng = np.random.default_rng(20240611 + n)
    states = []
    for _ in range(12):
        m = 2 + n
        y = np.zeros(2 * m + 1)
        y[0:2] = rng.uniform(-math.pi, math.pi, 2)
        y[2:m] = rng.uniform(-0.05, 0.05, n)        # metres of modal deflection
        y[m:m + 2] = rng.uniform(-30.0, 30.0, 2)     # rad/s, swing-like rates
        y[m + 2:2 * m] = rng.uniform(-5.0, 5.0, n)   # m/s of modal rate
        y[2 * m] = rng.uniform(-50, 50)              # accumulated work: must be ignored
        t = rng.uniform(0.0, TORQUE.tu_s)            # inside the pulse: Q1 != 0
        states.append((t, y))
    return {"n": n, "arrays": arrays, "evaluate": evaluate, "states": states}


def _reference(system, t, y):
    m = 2 + system["n"]
    return system["evaluate"](TORQUE(t), y[:2 * m])




def test_mass_matrix_and_forces_match_symbolic_derivation(system):
    worst_J = worst_f = 0.0
    for t, y in system["states"]:
        J_ref, f_ref = _reference(system, t, y)
        J, f = dynamics.mass_matrix_and_forces(system["arrays"], t, y)
        # Entries the physics makes zero (the modal block's off-diagonal, M3 * delta_ij) are
        # compared on the scale of the matrix.
        tiny = np.abs(J_ref) < 1e-12 * np.abs(J_ref).max()
        assert np.all(np.abs(J[tiny]) <= 1e-11 * np.abs(J_ref).max())
        worst_J = max(worst_J, rel_err(J[~tiny], J_ref[~tiny]).max())
        worst_f = max(worst_f, rel_err(f, f_ref).max())
    assert worst_J < RTOL, worst_J
    assert worst_f < RTOL, worst_f


def test_mass_matrix_symmetric_positive_definite_and_modal_block(system):
    # Physics: J is the Hessian of a positive kinetic energy, and eq. (7) normalises the
    # modal block to M3 * identity (to the modal integrals' rounding, 1e-12).
    n, arrays = system["n"], system["arrays"]
    for t, y in system["states"]:
        J, _ = dynamics.mass_matrix_and_forces(arrays, t, y)
        # Symmetric to rounding: the modal integrals are sums in floating point.
        np.testing.assert_allclose(J, J.T, rtol=0, atol=1e-14 * np.abs(J).max())
        assert np.linalg.eigvalsh(J).min() > 0.0
        if n:
            m3 = arrays.modal_mass[0, 0]
            np.testing.assert_allclose(J[2:, 2:], m3 * np.eye(n), rtol=0, atol=1e-12 * m3)


def test_free_wrist_accelerations_solve_the_symbolic_system(system):
    n, arrays = system["n"], system["arrays"]
    m = 2 + n
    for t, y in system["states"]:
        J_ref, f_ref = _reference(system, t, y)
        acc_ref = np.linalg.solve(J_ref, f_ref)
        dy = dynamics.derivatives(arrays, t, y, locked=False)
        np.testing.assert_array_equal(dy[:m], y[m:2 * m])
        # Solving amplifies the 1e-13 mismatch by cond(J) (< 1e4 here); 1e-8 of the
        # largest acceleration keeps a margin and still exposes any wrong term.
        np.testing.assert_allclose(dy[m:2 * m], acc_ref, rtol=1e-8, atol=1e-8 * np.abs(acc_ref).max())
        # Power of the shoulder torque: dW/dt = Q1 * omega1 (the wrist torque is zero).
        assert dy[2 * m] == pytest.approx(TORQUE(t) * y[m], rel=1e-14, abs=1e-14)


def test_locked_wrist_is_the_projected_system(system):
    """Brake on: theta1 - theta2 fixed, so v = P [theta, q] and P^T J P a = P^T f."""
    n, arrays = system["n"], system["arrays"]
    m = 2 + n
    P = np.zeros((m, m - 1))
    P[0, 0] = P[1, 0] = 1.0
    P[2:, 1:] = np.eye(n)
    for t, y in system["states"]:
        y = y.copy()
        y[m + 1] = y[m]                          # a locked wrist: both joints share one rate
        J_ref, f_ref = _reference(system, t, y)
        a = np.linalg.solve(P.T @ J_ref @ P, P.T @ f_ref)
        dy = dynamics.derivatives(arrays, t, y, locked=True)
        assert dy[m] == dy[m + 1]                # exactly: one acceleration for both joints
        np.testing.assert_array_equal(dy[:m], y[m:2 * m])
        np.testing.assert_allclose(dy[m + 1:2 * m], a, rtol=1e-8, atol=1e-8 * np.abs(a).max())
        assert dy[2 * m] == pytest.approx(TORQUE(t) * y[m], rel=1e-14, abs=1e-14)


def test_energy_matches_the_kinematics(system):
    """total_energy(): kinetic 1/2 v'^T J v' plus a potential whose gradient is the symbolic g.

    The kinetic part is isolated as E(y) - E(y at rest); the potential's gradient is taken
    by central differences at rest, where h = 0 and, with Q1 = 0, f = -g.
    """
    n, arrays = system["n"], system["arrays"]
    m = 2 + n
    for t, y in system["states"]:
        J_ref, _ = _reference(system, t, y)
        rest = y.copy()
        rest[m:2 * m] = 0.0
        ke = dynamics.total_energy(arrays, y) - dynamics.total_energy(arrays, rest)
        ke_ref = 0.5 * y[m:2 * m] @ J_ref @ y[m:2 * m]
        # Same 1e-13 quadrature agreement as J; the subtraction of the potential (of the
        # order of the kinetic energy here) costs at most a few ulps more.
        assert ke == pytest.approx(ke_ref, rel=1e-10)
        _, f_rest = system["evaluate"](0.0, rest[:2 * m])
        grad = np.empty(m)
        step = 1e-6
        for i in range(m):
            yp, ym = rest.copy(), rest.copy()
            yp[i] += step
            ym[i] -= step
            grad[i] = (dynamics.total_energy(arrays, yp) - dynamics.total_energy(arrays, ym)) / (2 * step)
        # Central differences: truncation V''' step^2 / 6 ~ 1e-10 relative, rounding
        # eps E / step ~ 1e-9 J; 1e-6 relative to the largest component covers both and
        # still catches a wrong gravity or stiffness term (>= 1e-4 of the row).
        np.testing.assert_allclose(-grad, f_rest, rtol=1e-6, atol=1e-6 * np.abs(f_rest).max())


@pytest.mark.parametrize("n", range(1, 7))
@pytest.mark.parametrize("locked", [False, True])
def test_accelerations_solve_the_mass_matrix_for_every_mode_count(n, locked):
    """The Schur-complement solve in the kernels equals a dense solve of J (checked above
    against the symbolic derivation for 0 and 2 modes) for 1 to 6 modes, free and locked:
    a wrong coupling entry at 3+ modes once went unseen by 2-mode tests."""
    robot, club = ROBOTS_CLUBS["odd"]
    arrays = dynamics.modal_system(robot, club, uniform_shaft_modes(club, n), TORQUE)
    m = 2 + n
    P = np.eye(m) if not locked else np.vstack([np.r_[1.0, np.zeros(n)], np.eye(m - 1)])
    rng = np.random.default_rng(7 + n)
    for _ in range(5):
        y = np.zeros(2 * m + 1)
        y[0:2] = rng.uniform(-math.pi, math.pi, 2)
        y[2:m] = rng.uniform(-0.05, 0.05, n)
        y[m:m + 2] = rng.uniform(-30.0, 30.0, 2)
        y[m + 2:2 * m] = rng.uniform(-5.0, 5.0, n)
        if locked:
            y[m + 1] = y[m]
        t = rng.uniform(0.0, TORQUE.tu_s)
        J, f = dynamics.mass_matrix_and_forces(arrays, t, y)
        a = P @ np.linalg.solve(P.T @ J @ P, P.T @ f)
        dy = dynamics.derivatives(arrays, t, y, locked=locked)
        # cond(J) grows with the mode count (to ~1e6 at 6 modes): 1e-7 of the largest term.
        np.testing.assert_allclose(dy[m:2 * m], a, rtol=1e-7, atol=1e-7 * np.abs(a).max())
