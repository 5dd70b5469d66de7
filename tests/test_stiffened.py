"""The stiffened (second-order) shaft model against an independent symbolic derivation.

As in tests/test_dynamics.py, the reference is built from the positions of every mass
element alone, as sympy expressions of v = [theta1, theta2, q_1..q_n]:

- a shaft element at arc length s (Gauss-Legendre point mass rho A w_k) sits at
  ``W + (L2 + s + u(s)) e2 + y(s) n2`` with the inextensible shaft's foreshortening
  ``u(s) = -1/2 int_0^s y'^2``, evaluated here as ``-1/2 q^T S_k q`` with S_k computed
  by a separate Gauss-Legendre rule on [0, s_k] (the reference implementation instead
  swaps the double integral into outboard-mass weights: a different route);
- the head centre sits Rp beyond the tip along the inextensible tip tangent
  ``sqrt(1 - y'(L)^2) e2 + y'(L) n2``, and the head turns by ``theta2 + asin(y'(L))``;
- arm and grip part as in test_dynamics.

The energies are truncated to total degree 2 in (q, q') by sympy (q -> eps q,
q' -> eps q', Taylor to eps^2), and Lagrange's equations are taken of the truncated
Lagrangian by sympy differentiation. Nothing is taken from stiffened_reference.py except
the functions under test. Then, numerically with the reference implementation: energy is
conserved with no torque (wrist free and wrist locked), and the energy gained equals the
shoulder's work with a torque.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import flexswing as fs
from symbolic import lagrange, rel_err, sample_club, unit_along, unit_normal
from flexswing.core import kernels as K
from flexswing.simulator import dynamics
import stiffened_reference as sr
from flexswing.core.modes import uniform_shaft_modes

ROBOTS_CLUBS = {
    "paper": (fs.Robot(), fs.Club()),
    "odd": (fs.Robot(arm_length_m=0.53, arm_mass_kg=4.3, arm_inertia_kgm2=0.31, grip_length_m=0.13,
                     grip_mass_kg=1.27, grip_inertia_kgm2=4.1e-3, plane_tilt_rad=1.1, gravity_mps2=9.7),
            fs.Club(shaft_length_m=1.07, shaft_mass_kg=0.093, shaft_ei_nm2=97.0, head_mass_kg=0.231,
                    head_radius_m=0.031, head_inertia_kgm2=1.7e-4)),
}
TORQUE = fs.TrapezoidTorque(tmax_nm=83.0, tu_s=0.131, te_s=0.047)
N_NODES = 24   # see test_dynamics: exact to rounding for the first two modes' products
RTOL = 1.0e-9








def _second_order(expr, eps):
    """Taylor polynomial of expr to eps^2 at eps = 0, evaluated at eps = 1."""
    out = expr.subs(eps, 0)
    d = expr
    for k in (1, 2):
        d = sp.diff(d, eps)
        out += d.subs(eps, 0) / math.factorial(k)
    return sp.expand(out)


@functools.lru_cache(maxsize=None)
def _symbolic_bodies(n: int):
    """Lambdified (J, f, T, V) of each kind of body, with the body's data as parameters."""
    th1, th2 = sp.symbols("theta1 theta2")
    w1, w2 = sp.symbols("omega1 omega2")
    q = list(sp.symbols(f"q1:{n + 1}"))
    qd = list(sp.symbols(f"qd1:{n + 1}"))
    eps = sp.Symbol("epsilon")
    coords, rates = [th1, th2, *q], [w1, w2, *qd]
    args = coords + rates
    # The deflection ordering: q and q' carry eps, the joint angles and rates do not.
    scaled = {**{qi: eps * qi for qi in q}, **{qdi: eps * qdi for qdi in qd}}
    rate_vec = sp.Matrix(rates)

    def velocity(p):
        return p.jacobian(coords) * rate_vec

    half = sp.Rational(1, 2)
    L1, gs = sp.symbols("L1 g_s")
    W = L1 * unit_along(th1)
    vW = velocity(W)

    def body(T, V, params):
        T2 = _second_order(sp.sympify(T).subs(scaled, simultaneous=True), eps)
        V2 = _second_order(sp.sympify(V).subs(scaled, simultaneous=True), eps)
        J, f = lagrange(T2, V2, coords, rates)
        return sp.lambdify([params, args], [J, f, T2, V2], "numpy")

    M1, I1 = sp.symbols("M1 I1")
    arm = body(half * I1 * w1**2, gs * M1 * (L1 / 2 * unit_along(th1))[1], [L1, gs, M1, I1])
    M2, I2, L2 = sp.symbols("M2 I2 L2")
    grip = body(half * M2 * vW.dot(vW) + M2 * vW.dot(L2 / 2 * w2 * unit_normal(th2)) + half * I2 * w2**2,
                gs * M2 * (W + L2 / 2 * unit_along(th2))[1], [L1, gs, M2, I2, L2])

    def quad(Ssym):
        return sp.Add(*[Ssym[i, j] * q[i] * q[j] for i in range(n) for j in range(n)])

    # A shaft element: mass mm at W + (a - 1/2 q^T S q) e2 + (c . q) n2 (S symmetric).
    mm, a = sp.symbols("m_pt a_pt")
    c = list(sp.symbols(f"c1:{n + 1}"))
    S = sp.Matrix(n, n, lambda i, j: sp.Symbol(f"S{min(i, j) + 1}_{max(i, j) + 1}"))
    s_params = [S[i, j] for i in range(n) for j in range(i, n)]
    y = sp.Add(*[ci * qi for ci, qi in zip(c, q)])
    p = W + (a - half * quad(S)) * unit_along(th2) + y * unit_normal(th2)
    v = velocity(p)
    point = body(half * mm * v.dot(v), gs * mm * p[1], [L1, gs, mm, a, *c, *s_params])

    # The head: centre Rp beyond the tip along the inextensible tip tangent; own inertia Ip
    # turning with the tip's slope angle asin(y'(L)).
    Mp, Ip, Rp = sp.symbols("M_p I_p R_p")
    sl = list(sp.symbols(f"sl1:{n + 1}"))       # phi_i'(L)
    slope = sp.Add(*[si * qi for si, qi in zip(sl, q)])
    tip = W + (a - half * quad(S)) * unit_along(th2) + y * unit_normal(th2)
    tangent = sp.sqrt(1 - slope**2) * unit_along(th2) + slope * unit_normal(th2)
    ph = tip + Rp * tangent
    vh = velocity(ph)
    angle = th2 + sp.asin(slope)
    angle_rate = sp.Matrix([angle]).jacobian(coords).dot(rate_vec)
    head_params = [L1, gs, Mp, Ip, Rp, a, *c, *sl, *s_params]
    head = body(half * Mp * vh.dot(vh) + half * Ip * angle_rate**2, gs * Mp * ph[1], head_params)
    # The head centre's position and velocity, to second order, for the kinematics check.
    ph2 = [_second_order(comp.subs(scaled, simultaneous=True), eps) for comp in ph]
    vh2 = [_second_order(comp.subs(scaled, simultaneous=True), eps) for comp in vh]
    head_kin = sp.lambdify([head_params, args], [*ph2, *vh2], "numpy")

    # Strain: 1/2 EI y''^2 is exactly quadratic; the curvature's y'^2 correction is 4th order.
    EIw = sp.Symbol("EI_w")
    d = list(sp.symbols(f"d1:{n + 1}"))
    strain = body(sp.Integer(0) * w1, half * EIw * sp.Add(*[di * qi for di, qi in zip(d, q)]) ** 2, [EIw, *d])
    return {"arm": arm, "grip": grip, "point": point, "head": head, "strain": strain, "head_kin": head_kin}


def _upper(Smat):
    n = Smat.shape[0]
    return [Smat[i, j] for i in range(n) for j in range(i, n)]


def derive_equations(robot: fs.Robot, club: fs.Club, n: int):
    """(J, f, T, V) of the stiffened model for the wrist free, summed over the mass elements."""
    bodies = _symbolic_bodies(n)
    modes = uniform_shaft_modes(club, n)
    c = sample_club(robot, club, modes, N_NODES)

    def S_at(s):
        """S(s) = int_0^s phi' phi'^T by Gauss-Legendre on [0, s]."""
        sig, wsig = 0.5 * s * (c.xg + 1.0), 0.5 * s * c.wg
        dp = modes.shape(sig, derivative=1)
        return (dp * wsig) @ dp.T

    terms = [(bodies["arm"], [c.L1, c.gs, c.M1, c.I1]), (bodies["grip"], [c.L1, c.gs, c.M2, c.I2, c.L2])]
    for k in range(N_NODES):
        terms.append((bodies["point"], [c.L1, c.gs, c.rho_a * c.ws[k], c.L2 + c.xs[k], *c.phi[:, k], *_upper(S_at(c.xs[k]))]))
        terms.append((bodies["strain"], [c.EI * c.ws[k], *c.phi2[:, k]]))
    head_params = [c.L1, c.gs, c.Mp, c.Ip, c.Rp, c.L2 + c.L3, *c.phi_L, *c.dphi_L, *_upper(S_at(c.L3))]
    terms.append((bodies["head"], head_params))
    m = 2 + n

    def evaluate(Q1, state):
        J, f, T, V = np.zeros((m, m)), np.zeros(m), 0.0, 0.0
        for fun, params in terms:
            Jb, fb, Tb, Vb = fun(params, list(state))
            J += np.array(Jb, dtype=float).reshape(m, m)
            f += np.array(fb, dtype=float).reshape(m)
            T += float(Tb)
            V += float(Vb)
        f[0] += Q1
        return J, f, T, V

    def head(state):
        return np.array(bodies["head_kin"](head_params, list(state)), dtype=float).ravel()

    return evaluate, head


def _random_states(n, seed, count=10):
    rng = np.random.default_rng(seed)
    m = 2 + n
    out = []
    for _ in range(count):
        y = np.zeros(2 * m + 1)
        y[0:2] = rng.uniform(-math.pi, math.pi, 2)
        y[2:m] = rng.uniform(-0.05, 0.05, n)
        y[m:m + 2] = rng.uniform(-30.0, 30.0, 2)
        y[m + 2:2 * m] = rng.uniform(-5.0, 5.0, n)
        y[2 * m] = rng.uniform(-50, 50)
        out.append((rng.uniform(0.0, TORQUE.tu_s), y))
    return out


@pytest.fixture(scope="module", params=[(name, n) for name in ROBOTS_CLUBS for n in (1, 2)],
                ids=lambda p: f"{p[0]}-n{p[1]}")
def system(request):
    name, n = request.param
    robot, club = ROBOTS_CLUBS[name]
    evaluate, head = derive_equations(robot, club, n)
    modes = uniform_shaft_modes(club, n)
    return {"n": n, "robot": robot, "club": club, "evaluate": evaluate, "head": head,
            "stiff": sr.build(robot, club, modes), "linear": sr.build(robot, club, modes, stiffened=False),
            "arrays": dynamics.modal_system(robot, club, modes, TORQUE),
            "kernel": dynamics.modal_system(robot, club, modes, TORQUE, shaft_model="stiffened"),
            "states": _random_states(n, 20240612 + n + 7 * len(name))}




# The two implementations under test: the plain-numpy reference and the compiled kernels.
IMPLEMENTATIONS = {
    "reference": (lambda sy, t, y: sr.mass_matrix_and_forces(sy["stiff"], y, TORQUE(t)),
                  lambda sy, y: sr.energies(sy["stiff"], y), lambda sy, y: sr.head_kinematics(sy["stiff"], y),
                  lambda sy, t, y, locked: sr.derivatives(sy["stiff"], t, y, TORQUE, locked)),
    "kernels": (lambda sy, t, y: dynamics.mass_matrix_and_forces(sy["kernel"], t, y),
                lambda sy, y: K.energies(y, sy["kernel"]),
                lambda sy, y: dynamics.head_kinematics(sy["kernel"], y),
                lambda sy, t, y, locked: dynamics.derivatives(sy["kernel"], t, y, locked)),
}


@pytest.mark.parametrize("impl", list(IMPLEMENTATIONS))
def test_stiffened_equations_match_symbolic_derivation(system, impl):
    m = 2 + system["n"]
    worst_J = worst_f = worst_new = 0.0
    jf = IMPLEMENTATIONS[impl][0]
    for t, y in system["states"]:
        J_ref, f_ref, _, _ = system["evaluate"](TORQUE(t), y[:2 * m])
        J, f = jf(system, t, y)
        tiny = np.abs(J_ref) < 1e-12 * np.abs(J_ref).max()
        assert np.all(np.abs(J[tiny]) <= 1e-11 * np.abs(J_ref).max())
        worst_J = max(worst_J, rel_err(J[~tiny], J_ref[~tiny]).max())
        worst_f = max(worst_f, rel_err(f, f_ref).max())
        # The second-order terms are far above the tolerance: the linear model misses them.
        J_lin, f_lin = sr.mass_matrix_and_forces(system["linear"], y, TORQUE(t))
        worst_new = max(worst_new, rel_err(f_lin, f_ref).max())
    print(f"stiffened ({impl}) vs symbolic: J {worst_J:.2e}, f {worst_f:.2e} "
          f"(linear model's f differs by {worst_new:.2e})")
    assert worst_J < RTOL, worst_J
    assert worst_f < RTOL, worst_f
    assert worst_new > 1e-4


@pytest.mark.parametrize("impl", list(IMPLEMENTATIONS))
def test_stiffened_energies_and_head_match_symbolic_derivation(system, impl):
    m = 2 + system["n"]
    _, energies, head, _ = IMPLEMENTATIONS[impl]
    for _, y in system["states"]:
        _, _, T_ref, V_ref = system["evaluate"](0.0, y[:2 * m])
        ke, pg, ps = energies(system, y)
        assert ke == pytest.approx(T_ref, rel=1e-10)
        assert pg + ps == pytest.approx(V_ref, rel=1e-10, abs=1e-10 * (abs(pg) + ps))
        h_ref = system["head"](y[:2 * m])
        h = np.array(head(system, y))
        np.testing.assert_allclose(h, h_ref, rtol=1e-10, atol=1e-12 * np.abs(h_ref).max())


@pytest.mark.parametrize("impl", list(IMPLEMENTATIONS))
def test_accelerations_free_and_locked_solve_the_symbolic_system(system, impl):
    n = system["n"]
    derivatives = IMPLEMENTATIONS[impl][3]
    inside = outside = 0
    m = 2 + n
    P = np.zeros((m, m - 1))
    P[0, 0] = P[1, 0] = 1.0
    P[2:, 1:] = np.eye(n)
    for t, y in system["states"]:
        for locked in (False, True):
            y = y.copy()
            if locked:
                y[m + 1] = y[m]
            J_ref, f_ref, _, _ = system["evaluate"](TORQUE(t), y[:2 * m])
            acc = P @ np.linalg.solve(P.T @ J_ref @ P, P.T @ f_ref) if locked else np.linalg.solve(J_ref, f_ref)
            dy = derivatives(system, t, y, locked)
            if impl == "kernels" and np.linalg.eigvalsh(P.T @ J_ref @ P if locked else J_ref).min() <= 0.0:
                # Outside the truncated model's domain (its kinetic energy is not positive
                # definite there): the kernels refuse with NaN, which stops a swing as diverged.
                assert np.isnan(dy[m:2 * m]).all()
                outside += 1
                continue
            inside += 1
            np.testing.assert_array_equal(dy[:m], y[m:2 * m])
            np.testing.assert_allclose(dy[m:2 * m], acc, rtol=1e-8, atol=1e-8 * np.abs(acc).max())
            assert dy[2 * m] == pytest.approx(TORQUE(t) * y[m], rel=1e-14, abs=1e-14)
    assert inside >= 15, (inside, outside)   # most random states are inside the domain


def test_switched_off_is_the_linear_model(system):
    """stiffened=False reproduces the compiled linear model's J, f and energy to 1e-12."""
    for t, y in system["states"]:
        J, f = dynamics.mass_matrix_and_forces(system["arrays"], t, y)
        J_lin, f_lin = sr.mass_matrix_and_forces(system["linear"], y, TORQUE(t))
        np.testing.assert_allclose(J_lin, J, rtol=0, atol=1e-12 * np.abs(J).max())
        np.testing.assert_allclose(f_lin, f, rtol=0, atol=1e-12 * np.abs(f).max())
        e = dynamics.total_energy(system["arrays"], y)
        assert sum(sr.energies(system["linear"], y)) == pytest.approx(e, rel=1e-12, abs=1e-12)


def test_modal_integrals_carry_the_shortening_integrals():
    """modes.modal_integrals (outboard weights from the mode solver) gives the reference's G, H0, S(L), P."""
    club = ROBOTS_CLUBS["odd"][1]
    modes = uniform_shaft_modes(club, 4)
    si = sr.shortening_integrals(modes)
    for name in ("tip_shortening_per_m", "head_shortening_per_m", "shortening_mass_kg_per_m", "shortening_moment_kg"):
        ref = getattr(si, name)
        np.testing.assert_allclose(getattr(modes, name), ref, rtol=0, atol=1e-12 * np.abs(ref).max(), err_msg=name)


def test_stiffened_static_start_balances_gravity_along_and_across_the_shaft():
    """At rest in a tilted start posture the stiffened static deflection has zero acceleration."""
    robot, club = fs.Robot(), fs.Club()
    system = dynamics.modal_system(robot, club, uniform_shaft_modes(club, 3), shaft_model="stiffened")
    y = np.zeros(dynamics.state_size(3))
    y[0], y[1] = 1.2, 0.7
    y[2:5] = dynamics.static_deflection(system, 0.7)
    J, f = dynamics.mass_matrix_and_forces(system, 0.0, y)
    assert np.abs(f[2:]).max() < 1e-12 * np.abs(system.stiffness @ y[2:5]).max()
    linear = dynamics.modal_system(robot, club, uniform_shaft_modes(club, 3))
    assert np.abs(dynamics.static_deflection(linear, 0.7) - y[2:5]).max() > 1e-6  # the tension term matters


def test_shortening_integrals_two_routes():
    """G and H0 by the outboard-mass form equal int rho A S(s) ds (+ head) by nested quadrature,
    and a non-uniform line density that happens to be uniform gives the same."""
    club = ROBOTS_CLUBS["odd"][1]
    modes = uniform_shaft_modes(club, 4)
    si = sr.shortening_integrals(modes)
    L, m3, mp, rp = club.shaft_length_m, club.shaft_mass_kg, club.head_mass_kg, club.head_radius_m
    xg, wg = np.polynomial.legendre.leggauss(64)
    s, w = 0.5 * L * (xg + 1.0), 0.5 * L * wg
    def S_at(sk):
        sig, wsig = 0.5 * sk * (xg + 1.0), 0.5 * sk * wg
        dp = modes.shape(sig, derivative=1)
        return (dp * wsig) @ dp.T

    S = np.array([S_at(sk) for sk in s])
    sl = modes.shape([L], derivative=1)[:, 0]
    P = S_at(L) + rp * np.outer(sl, sl)
    G = m3 / L * np.einsum("k,kij->ij", w, S) + mp * P
    H0 = m3 / L * np.einsum("k,k,kij->ij", w, s, S) + mp * (L + rp) * P
    np.testing.assert_allclose(si.head_shortening_per_m, P, rtol=1e-12, atol=1e-12 * np.abs(P).max())
    np.testing.assert_allclose(si.shortening_mass_kg_per_m, G, rtol=1e-11, atol=1e-12 * np.abs(G).max())
    np.testing.assert_allclose(si.shortening_moment_kg, H0, rtol=1e-11, atol=1e-12 * np.abs(H0).max())
    si2 = sr.shortening_integrals(modes, line_density=lambda x: np.full_like(x, m3 / L))
    np.testing.assert_allclose(si2.shortening_mass_kg_per_m, si.shortening_mass_kg_per_m, rtol=1e-13)
    # Positive definite: a bent shaft always shortens.
    assert np.linalg.eigvalsh(si.tip_shortening_per_m).min() > 0


def _trajectory(sys, y0, torque, locked, t_end):
    """scipy DOP853 on the compiled stiffened kernels (``sys``: a ModalSystem with its torque)."""
    sol = solve_ivp(lambda t, y: dynamics.derivatives(sys, t, y, locked), (0.0, t_end), y0,
                    method="DOP853", rtol=1e-12, atol=1e-12, dense_output=False)
    assert sol.success
    parts = [K.energies(np.ascontiguousarray(y), sys) for y in sol.y.T]
    e = np.array([sum(p) for p in parts])
    scale = max(max(p[0] for p in parts), abs(e[0]))
    return sol, e, scale


@pytest.mark.parametrize("locked", [False, True], ids=["free", "locked"])
def test_energy_conserved_without_torque(locked):
    robot, club = fs.Robot(), fs.Club()
    n = 2
    sys = dynamics.modal_system(robot, club, uniform_shaft_modes(club, n), shaft_model="stiffened")
    m = 2 + n
    y0 = np.zeros(2 * m + 1)
    # Locked: the club 0.37 rad behind the arm (the centrifugal load across the shaft is
    # moderate); free: the wrist whips through from 1.27 rad.
    y0[:m] = [math.pi / 2, 1.2 if locked else 0.3, 0.04, -0.004]
    y0[m:2 * m] = [25.0, 25.0 if locked else 35.0, 1.0, -0.5]
    sol, e, scale = _trajectory(sys, y0, None, locked, 0.25)
    drift = np.abs(e - e[0]).max() / scale
    q_max = np.abs(sol.y[2:m]).max()
    print(f"energy drift ({'locked' if locked else 'free'}): {drift:.2e} of {scale:.1f} J; max |q| {q_max:.3f} m")
    assert q_max > 0.02      # the shaft really bends: the second-order terms matter
    assert drift < 1e-8


@pytest.mark.parametrize("locked", [False, True], ids=["free", "locked"])
def test_energy_gained_equals_shoulder_work(locked):
    robot, club = fs.Robot(), fs.Club()
    n = 2
    sys = dynamics.modal_system(robot, club, uniform_shaft_modes(club, n), TORQUE, shaft_model="stiffened")
    m = 2 + n
    y0 = np.zeros(2 * m + 1)
    y0[0] = math.pi / 2
    y0[2:m] = dynamics.static_deflection(sys, 0.0)
    sol, e, scale = _trajectory(sys, y0, TORQUE, locked, 0.25)
    work = sol.y[2 * m]
    mismatch = np.abs(e - e[0] - work).max() / scale
    print(f"energy budget ({'locked' if locked else 'free'}): |E - E0 - W| {mismatch:.2e} of {scale:.1f} J, "
          f"W = {work[-1]:.2f} J")
    assert work[-1] > 10.0
    assert mismatch < 1e-8


# The same check on a second swing runs in the full suite (each integrates scipy's reference to 1e-12: some 8 s).
@pytest.mark.parametrize("case", ["base", pytest.param("ei100_38mps", marks=pytest.mark.slow)])
def test_compiled_stiffened_swing_matches_the_reference_protocol_on_scipy(case):
    """The whole stiffened swing: the compiled loop (DOP853 at 1e-11, the protocol table,
    events on the step interpolant) against the reference equations run by scipy's
    solve_ivp with its own event location. Measured: release and impact within 3e-16 s,
    Hv within 4e-13 and theta_im 2e-14 relative; 1e-7 asserted."""
    club, torque = {"base": (fs.Club(), fs.TrapezoidTorque()),
                    "ei100_38mps": (fs.Club(shaft_ei_nm2=100.0), fs.TrapezoidTorque(81.90, 0.33022))}[case]
    robot = fs.Robot()
    ref = sr.reference_swing(sr.build(robot, club, uniform_shaft_modes(club, 2)), torque)
    r = fs.simulate(club, torque, robot, method="adaptive", options=fs.SimulationOptions(shaft_model="stiffened"))
    print(f"{case}: release {r.release_time_s - ref['release_s']:.1e} s, impact {r.impact_time_s - ref['impact_s']:.1e} s, "
          f"Hv {r.head_speed_mps / ref['hv'] - 1:.1e}, theta_im {r.theta_im_rad - ref['theta_im']:.1e} rad")
    assert r.release_time_s == pytest.approx(ref["release_s"], abs=1e-7)
    assert r.impact_time_s == pytest.approx(ref["impact_s"], abs=1e-7)
    assert r.head_speed_mps == pytest.approx(ref["hv"], rel=1e-7)
    assert r.theta_im_rad == pytest.approx(ref["theta_im"], rel=1e-7)
    assert r.max_tip_deflection_m == pytest.approx(abs(ref["tip_max_m"]), rel=2e-3)  # samples vs a 0.1 ms grid
