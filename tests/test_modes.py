"""Shaft modes: the characteristic equation, boundary conditions, eq. (7) orthonormality.

Every reference figure is computed here independently of flexswing.core.modes' own
quadrature: closed-form cantilever roots, scipy's adaptive quadrature of the mode
shapes, finite differences, Rayleigh's estimate.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.integrate import quad_vec
from scipy.optimize import brentq

import flexswing as fs
from flexswing.core.modes import characteristic_function, characteristic_roots, uniform_shaft_modes

N_MODES = 6
CLUBS = {
    "paper": fs.Club(),
    "odd": fs.Club(shaft_length_m=1.07, shaft_mass_kg=0.093, shaft_ei_nm2=97.0, head_mass_kg=0.231,
                   head_radius_m=0.031, head_inertia_kgm2=1.7e-4),
}


@pytest.fixture(scope="module", params=list(CLUBS), ids=list(CLUBS))
def club_modes(request):
    club = CLUBS[request.param]
    return club, uniform_shaft_modes(club, N_MODES)


def _quad(fun, L):
    # Adaptive Gauss-Kronrod to 1e-14 absolute: independent of the module's 128-node rule.
    value, err = quad_vec(fun, 0.0, L, epsabs=1e-14, epsrel=1e-14, limit=400)
    return value


def test_bare_cantilever_roots():
    # Textbook roots of 1 + cos(l) cosh(l) = 0, and a fresh root-finding of that equation.
    lam = characteristic_roots(3, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(lam, [1.87510407, 4.69409113, 7.85475744], rtol=0, atol=1e-8)
    ref = [brentq(lambda x: 1.0 + math.cos(x) * math.cosh(x), a, b, xtol=1e-15)
           for a, b in ((1.5, 2.5), (4.5, 5.0), (7.5, 8.0))]
    # Brent's method stops at xtol 1e-14 in the module; 1e-12 is a safe joint tolerance.
    np.testing.assert_allclose(lam, ref, rtol=0, atol=1e-12)


def test_characteristic_function_vanishes_at_roots_and_changes_sign():
    mu, r, kappa = 0.2 / 0.075, 0.025, 5e-5 / 0.075
    lam = characteristic_roots(4, mu, r, kappa)
    assert np.all(np.diff(lam) > 0)
    for x in lam:
        # A simple root: opposite signs 1e-6 either side (a lost or doubled root fails here).
        assert characteristic_function(x - 1e-6, mu, r, kappa) * characteristic_function(x + 1e-6, mu, r, kappa) < 0


def test_vanishing_head_gives_the_bare_cantilever_frequencies():
    club = fs.Club(head_mass_kg=1e-9, head_radius_m=0.0)
    modes = uniform_shaft_modes(club, 3)
    L, m3, ei = club.shaft_length_m, club.shaft_mass_kg, club.shaft_ei_nm2
    lam0 = np.array([1.8751040687119611, 4.694091132974174, 7.854757438237613])
    bare = lam0**2 * math.sqrt(ei / (m3 / L * L**4))
    # A tip mass mu = Mp/M3 = 1.3e-8 lowers omega by O(mu) (first-order Rayleigh shift
    # mu phi(L)^2 / 2 <= 2 mu relative for these modes): 1e-6 relative is 40x that.
    np.testing.assert_allclose(modes.omega_rad_s, bare, rtol=1e-6)
    # Adding mass can only lower the frequencies (Rayleigh's principle).
    assert np.all(modes.omega_rad_s < bare)
    heavy = uniform_shaft_modes(fs.Club(), 3)
    assert np.all(heavy.omega_rad_s < bare)


def test_modal_mass_is_eq7_orthonormal(club_modes):
    club, modes = club_modes
    L, m3 = club.shaft_length_m, club.shaft_mass_kg
    mp, rp, ip = club.head_mass_kg, club.head_radius_m, club.head_inertia_kgm2
    rho_a = m3 / L
    shaft = _quad(lambda x: rho_a * np.outer(modes.shape(x)[:, 0], modes.shape(x)[:, 0]), L)
    p0, p1 = modes.shape([L])[:, 0], modes.shape([L], derivative=1)[:, 0]
    eq7 = shaft + mp * (np.outer(p0, p0) + rp * (np.outer(p0, p1) + np.outer(p1, p0))) \
        + (mp * rp**2 + ip) * np.outer(p1, p1)
    # Eq. (7): M3 * identity; the quadrature is good to 1e-14, the modes' normalisation to
    # the 128-node rule (1e-15): 1e-10 of M3 is a wide but meaningful margin.
    np.testing.assert_allclose(eq7, m3 * np.eye(N_MODES), rtol=0, atol=1e-10 * m3)
    np.testing.assert_allclose(modes.modal_mass_kg, m3 * np.eye(N_MODES), rtol=0, atol=1e-10 * m3)
    # The translational part (without the head's rotation), which the dynamics uses as N.
    psi = p0 + rp * p1
    np.testing.assert_allclose(modes.translational_mass_kg, shaft + mp * np.outer(psi, psi), rtol=0, atol=1e-10 * m3)


def test_modal_stiffness_is_m3_omega_squared(club_modes):
    club, modes = club_modes
    L, m3, ei = club.shaft_length_m, club.shaft_mass_kg, club.shaft_ei_nm2
    k = _quad(lambda x: ei * np.outer(modes.shape(x, 2)[:, 0], modes.shape(x, 2)[:, 0]), L)
    expected = np.diag(m3 * modes.omega_rad_s**2)
    scale = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))  # off-diagonals on sqrt(Kii Kjj)
    # Rayleigh quotient identity (integration by parts with the tip conditions): to 1e-9
    # relative, limited only by quadrature and root precision (1e-13 seen).
    assert np.all(np.abs(k - expected) <= 1e-9 * scale)
    assert np.all(np.abs(modes.modal_stiffness_n_per_m - expected) <= 1e-9 * scale)


def test_mode_shapes_satisfy_boundary_conditions(club_modes):
    club, modes = club_modes
    L, ei = club.shaft_length_m, club.shaft_ei_nm2
    mp, rp, ip = club.head_mass_kg, club.head_radius_m, club.head_inertia_kgm2
    w2 = modes.omega_rad_s**2
    lam = modes.eigenvalues
    d = [modes.shape([L], derivative=k)[:, 0] for k in range(4)]
    psi = d[0] + rp * d[1]
    # Each side is of the order EI (lambda/L)^k |phi|; the root (xtol 1e-14) and the null
    # vector (SVD, 1e-15) leave residuals of ~1e-13 of it; 1e-10 asserted.
    shear_scale = ei * (lam / L) ** 3
    moment_scale = ei * (lam / L) ** 2
    np.testing.assert_allclose(-ei * d[3], w2 * mp * psi, rtol=0, atol=1e-10 * shear_scale.max())
    assert np.all(np.abs(-ei * d[3] - w2 * mp * psi) <= 1e-10 * shear_scale)
    assert np.all(np.abs(ei * d[2] - w2 * (mp * rp * psi + ip * d[1])) <= 1e-10 * moment_scale)
    # Clamped root.
    assert np.all(np.abs(modes.shape([0.0])[:, 0]) <= 1e-12)
    assert np.all(np.abs(modes.shape([0.0], derivative=1)[:, 0]) <= 1e-12 * lam / L)
    # Sign convention: positive tip deflection.
    assert np.all(modes.tip_deflection > 0)
    np.testing.assert_allclose(modes.tip_deflection, d[0], rtol=1e-14)
    np.testing.assert_allclose(modes.tip_slope_per_m, d[1], rtol=1e-14)
    np.testing.assert_allclose(modes.head_deflection, psi, rtol=1e-14, atol=1e-15)


def test_mode_shapes_solve_the_beam_equation(club_modes):
    """EI phi'''' = omega^2 rho A phi inside the shaft, and shape(x, k) are true derivatives."""
    club, modes = club_modes
    L, m3, ei = club.shaft_length_m, club.shaft_mass_kg, club.shaft_ei_nm2
    x = np.linspace(0.05, 0.95, 19) * L
    h = 1e-4 * L
    lam = modes.eigenvalues[:, None]
    for k in range(3):
        fd = (modes.shape(x + h, k) - modes.shape(x - h, k)) / (2 * h)
        # Central difference: truncation (lam h / L)^2 / 6 <= 5e-7 relative to
        # (lam/L)^(k+1) for lambda <= 17; 1e-5 of that scale asserted.
        assert np.all(np.abs(fd - modes.shape(x, k + 1)) <= 1e-5 * (lam / L) ** (k + 1))
    fourth = (modes.shape(x + h, 3) - modes.shape(x - h, 3)) / (2 * h)
    rhs = modes.omega_rad_s[:, None] ** 2 * (m3 / L) * modes.shape(x) / ei
    assert np.all(np.abs(fourth - rhs) <= 1e-5 * (lam / L) ** 4)


def test_frequencies_units_and_truncation(club_modes):
    club, modes = club_modes
    np.testing.assert_allclose(modes.frequencies_hz, modes.omega_rad_s / (2 * math.pi), rtol=1e-15)
    np.testing.assert_allclose(modes.frequencies_cpm, 60.0 * modes.frequencies_hz, rtol=1e-15)
    # Fewer modes are the same lowest modes (the eigenproblem does not depend on truncation).
    two = uniform_shaft_modes(club, 2)
    np.testing.assert_allclose(two.omega_rad_s, modes.omega_rad_s[:2], rtol=1e-13)
    np.testing.assert_allclose(two.shape(np.linspace(0, club.shaft_length_m, 7)),
                               modes.shape(np.linspace(0, club.shaft_length_m, 7))[:2], rtol=0, atol=1e-12)


def test_first_moments_by_quadrature(club_modes):
    """The modal integrals the dynamics consumes, against adaptive quadrature."""
    club, modes = club_modes
    L, m3 = club.shaft_length_m, club.shaft_mass_kg
    mp, rp, ip = club.head_mass_kg, club.head_radius_m, club.head_inertia_kgm2
    rho_a = m3 / L
    int_phi = _quad(lambda x: rho_a * modes.shape(x)[:, 0], L)
    int_x_phi = _quad(lambda x: rho_a * x * modes.shape(x)[:, 0], L)
    psi = modes.head_deflection
    # Quadrature to 1e-14; moments are O(0.1 kg): 1e-12 absolute.
    np.testing.assert_allclose(modes.first_moment_kg, int_phi + mp * psi, rtol=0, atol=1e-12)
    np.testing.assert_allclose(modes.axial_moment_kgm,
                               int_x_phi + mp * (L + rp) * psi + ip * modes.tip_slope_per_m, rtol=0, atol=1e-12)


@pytest.mark.parametrize("radius_m, max_excess", [(0.0, 1e-3), (0.025, 0.05)])
def test_first_frequency_against_rayleigh(radius_m, max_excess):
    """Rayleigh's estimate with the static tip-load shape: omega^2 = 3 EI / L^3 / (Mp + 33/140 M3).

    The estimate is an upper bound (Rayleigh's principle). With the head centre on the tip
    (Rp = 0, Ip = 0) the cubic static shape is very close to the mode: measured 1e-4 above.
    With Rp = 25 mm the head sits beyond the tip and turns with the tip slope, adding
    inertia the formula ignores (and Ip): the exact frequency is 3.5 % lower, so the
    estimate is "within a few percent", still from above.
    """
    club = fs.Club(head_mass_kg=0.2, shaft_mass_kg=0.075, shaft_ei_nm2=80.0, shaft_length_m=1.0,
                   head_radius_m=radius_m)
    w1 = uniform_shaft_modes(club, 1).omega_rad_s[0]
    rayleigh = math.sqrt(3 * 80.0 / 1.0**3 / (0.2 + 33 / 140 * 0.075))
    assert 0.0 < rayleigh / w1 - 1.0 < max_excess


# --- station-table shafts, by finite elements --------------------------------------------

def _uniform_profile(club):
    from flexswing.core.modes import club_shaft, uniform_profile
    return uniform_profile(club_shaft(club))


def test_profile_solver_reproduces_the_closed_form_modes():
    """A uniform station table through the finite-element solver: the first six frequencies
    within 1e-8 relative of the characteristic equation's (measured <= 8.9e-9 at 240
    elements), converging at order 4 (16x per halving of the element), and every modal
    integral within 5e-8 of the closed form's."""
    from flexswing.core.modes import club_head, modal_integrals, profile_shaft_shapes, uniform_shaft_shapes, club_shaft
    club = fs.Club()
    head, prof = club_head(club), _uniform_profile(club)
    exact = uniform_shaft_shapes(club_shaft(club), head, 6)
    fe = profile_shaft_shapes(prof, head, 6)
    rel = np.abs(fe.omega_rad_s / exact.omega_rad_s - 1.0)
    assert rel.max() < 1e-8, rel
    coarse = [np.abs(profile_shaft_shapes(prof, head, 6, ne).omega_rad_s / exact.omega_rad_s - 1.0)
              for ne in (60, 120)]
    assert np.all(coarse[0][2:] / coarse[1][2:] > 12.0) and np.all(coarse[1][2:] / rel[2:] > 12.0)
    a, b = modal_integrals(fe, head), modal_integrals(exact, head)
    for name in ("first_moment_kg", "axial_moment_kgm", "translational_mass_kg", "modal_mass_kg",
                 "modal_stiffness_n_per_m", "head_deflection", "tip_deflection", "tip_slope_per_m",
                 "shortening_mass_kg_per_m", "shortening_moment_kg", "head_shortening_per_m"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.abs(x - y).max() <= 5e-8 * np.abs(y).max(), name


@pytest.mark.parametrize("model", ["linear", "stiffened"])
def test_profile_modes_swing_as_the_closed_form(model):
    """The base case swung on the finite-element modes of the uniform table: Hv within 1e-6."""
    from flexswing.simulator import dynamics, integrators
    from flexswing.core.modes import club_head, modal_integrals, profile_shaft_shapes
    from flexswing.simulator.protocol import IMPACT, swing_protocol
    from flexswing.simulator.swing import initial_state
    club, robot, torque = fs.Club(), fs.Robot(), fs.TrapezoidTorque()
    options = fs.SimulationOptions(shaft_model=model)
    modes = modal_integrals(profile_shaft_shapes(_uniform_profile(club), club_head(club), 2), club_head(club))
    system = dynamics.modal_system(robot, club, modes, torque, shaft_model=model)
    raw = integrators.integrate(system, swing_protocol(fs.ReleaseAtZeroCrossing(), modes), fs.RK4(1e-3),
                                initial_state(system, options), 1.5, np.array(torque.corner_times_s), 0.3)
    _, _, vx, vy = dynamics.head_kinematics(system, raw.event_state(IMPACT))
    ref = fs.simulate(options=options)
    assert math.hypot(vx, vy) == pytest.approx(ref.head_speed_mps, rel=1e-6)


def test_tapered_profile_converges_and_is_stiffer_than_its_tip():
    """A shaft three times stiffer at the butt than at the tip (as real shafts are): the
    frequencies converge (240 vs 480 elements within 1e-8) and lie between those of uniform
    shafts with the tip's and the butt's EI."""
    from flexswing.core.modes import ShaftProfile, club_head, profile_shaft_shapes
    head = club_head(fs.Club())
    taper = ShaftProfile((0.0, 0.5, 1.0), (150.0, 90.0, 50.0), (0.09, 0.075, 0.06))
    f240 = profile_shaft_shapes(taper, head, 3).omega_rad_s
    f480 = profile_shaft_shapes(taper, head, 3, 480).omega_rad_s
    assert np.abs(f240 / f480 - 1.0).max() < 1e-8
    soft = profile_shaft_shapes(ShaftProfile((0.0, 1.0), (50.0, 50.0), (0.075, 0.075)), head, 1).omega_rad_s[0]
    stiff = profile_shaft_shapes(ShaftProfile((0.0, 1.0), (150.0, 150.0), (0.075, 0.075)), head, 1).omega_rad_s[0]
    assert soft < f240[0] < stiff
    mbar, sbar = taper.outboard(np.array([0.0, 0.25, 1.0]))
    assert mbar[0] == pytest.approx(0.5 * 0.5 * (0.09 + 0.075) + 0.5 * 0.5 * (0.075 + 0.06), rel=1e-14)
    assert mbar[2] == 0.0 and sbar[2] == 0.0


@pytest.mark.parametrize("x, ei, mass, needle", [
    ((0.0, 0.5, 0.5), (80.0,) * 3, (0.075,) * 3, "x_m[2] = 0.5 is out of range: allowed more than x_m[1]"),
    ((0.1, 1.0), (80.0,) * 2, (0.075,) * 2, "x_m[0] = 0.1"),
    ((0.0, 1.0), (80.0, -1.0), (0.075,) * 2, "ei_nm2[1] = -1.0 is out of range: allowed (0, inf) N m^2"),
    ((0.0, 1.0), (80.0,) * 2, (0.075, float("nan")), "mass_per_length_kg_m[1] = nan is out of range: allowed a finite"),
])
def test_bad_profiles_name_the_station(x, ei, mass, needle):
    from flexswing.core.modes import ShaftProfile
    with pytest.raises(ValueError, match=re.escape(needle)):
        ShaftProfile(x, ei, mass)


# --- near-duplicate stations (issue 20, item 1) ---------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402


def _taper_modes(x, ei, mass, n=3):
    from flexswing.core.modes import ShaftProfile, club_head, profile_shaft_shapes
    return profile_shaft_shapes(ShaftProfile(tuple(x), tuple(ei), tuple(mass)), club_head(fs.Club()), n).omega_rad_s


@pytest.mark.parametrize("extra", [1e-10 * 0.0254, 1e-6, 1e-7 * 0.0254, 0.2e-3])
@pytest.mark.parametrize("where", ["mid", "tip"])
def test_a_near_duplicate_station_changes_nothing(extra, where):
    """The issue's tables: a station a fraction of a micrometre (or 0.2 mm) beside another, on a
    linear stretch, gives the frequencies of the table without it (it made 4.6 Hz into 70 Hz,
    put the modes out of order, or ended in a LinAlgError)."""
    x, ei, mass = [0.0, 0.5, 1.1], [105.0, 80.0, 50.0], [0.065, 0.059, 0.051]
    base = _taper_modes(x, ei, mass)
    xs = 1.1 - extra if where == "tip" else 0.5 + extra
    x2 = np.insert(x, 2, xs)
    ei2, m2 = np.interp(x2, x, ei), np.interp(x2, x, mass)
    near = _taper_modes(x2, ei2, m2)
    assert np.all(np.diff(near) > 0)
    assert np.abs(near / base - 1.0).max() < 1e-6


@settings(max_examples=40, deadline=None)
@given(n=st.integers(2, 6), seed=st.integers(0, 2**32 - 1), segment=st.floats(0.0, 1.0),
       offset=st.sampled_from([None, 1e-15, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3]), side=st.booleans())
def test_inserting_a_station_on_a_linear_segment_changes_no_frequency(n, seed, segment, offset, side):
    """Property: a station put on a linear segment of a table (its values interpolated), anywhere,
    close to a station or not, changes no frequency by more than 1e-6 relative."""
    rng = np.random.default_rng(seed)
    x = np.concatenate([[0.0], np.sort(rng.uniform(0.05, 1.0, n - 2)), [1.05]])
    x = np.unique(np.round(x, 3))
    ei = np.sort(rng.uniform(30.0, 150.0, x.size))[::-1]
    mass = rng.uniform(0.04, 0.09, x.size)
    k = min(int(segment * (x.size - 1)), x.size - 2)
    if offset is None:
        xs = x[k] + (segment * (x.size - 1) - k) * (x[k + 1] - x[k])
    else:
        xs = x[k + 1] - offset if side else x[k] + offset
    if not x[k] < xs < x[k + 1]:
        return
    base = _taper_modes(x, ei, mass)
    x2 = np.insert(x, k + 1, xs)
    more = _taper_modes(x2, np.interp(x2, x, ei), np.interp(x2, x, mass))
    assert np.all(np.diff(more) > 0)
    assert np.abs(more / base - 1.0).max() < 1e-6


def test_mode_check_refuses_disordered_or_non_rayleigh_frequencies():
    """The solver's own check: frequencies out of order, or a first frequency that is not the
    independent Rayleigh quotient's (the 70 Hz a micro-element gave a 4.6 Hz shaft), raise."""
    from flexswing.core.modes import ModeSolverError, _check_frequencies
    _check_frequencies(np.array([1.0, 2.0]), 1.0)
    with pytest.raises(ModeSolverError, match="not ascending"):
        _check_frequencies(np.array([2.0, 1.0]), 4.0)
    _check_frequencies(np.array([1.0, 2.0]), 1.0 / (1.0 + 2e-5))      # a wild table's rounding passes
    with pytest.raises(ModeSolverError, match="by 0.002"):
        _check_frequencies(np.array([1.0, 2.0]), 1.0 / (1.0 + 2e-3))
    with pytest.raises(ModeSolverError, match="differs from the Rayleigh"):
        _check_frequencies(np.array([70.15, 195.9]) * 2 * np.pi, (4.63 * 2 * np.pi) ** 2)


# --- issue 21, item 1: one BLAS thread in the profile solver's dense solves; each shaft solved once ---
_TAPER = ((0.0, 0.4, 1.0), (150.0, 90.0, 50.0), (0.09, 0.075, 0.06))


def test_the_profile_solver_runs_its_dense_solves_on_one_blas_thread(monkeypatch):
    """Every eigh and Cholesky factorisation of the profile solver runs inside threadpoolctl's limit of
    one BLAS thread (a stand-in threadpoolctl records the limit, so the test needs neither the package
    nor an unset OPENBLAS_NUM_THREADS, which tests/conftest.py sets to 1)."""
    import sys
    import types

    import scipy.linalg

    from flexswing.core.modes import ShaftProfile, club_head, profile_shaft_shapes

    active: list[dict] = []
    seen: list[tuple[str, list]] = []

    class Limit:
        def __init__(self, limits=None, user_api=None):
            self.limits = {"limits": limits, "user_api": user_api}

        def __enter__(self):
            active.append(self.limits)
            return self

        def __exit__(self, *exc):
            active.pop()

    monkeypatch.setitem(sys.modules, "threadpoolctl", types.SimpleNamespace(threadpool_limits=Limit))
    for name in ("eigh", "cho_factor"):
        real = getattr(scipy.linalg, name)
        monkeypatch.setattr(scipy.linalg, name,
                            lambda *a, _real=real, _name=name, **k: (seen.append((_name, list(active))), _real(*a, **k))[1])
    shapes = profile_shaft_shapes(ShaftProfile(*_TAPER), club_head(fs.Club()), 2)
    assert shapes.omega_rad_s.size == 2 and not active
    assert {name for name, _ in seen} == {"eigh", "cho_factor"}
    assert all(limits == [{"limits": 1, "user_api": "blas"}] for _, limits in seen), seen


def test_one_blas_thread_limits_the_real_blas_where_threadpoolctl_is_installed():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from flexswing.core.modes import SMALL_DENSE_DOFS, one_blas_thread

    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        with one_blas_thread(500):
            inside = [lib["num_threads"] for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"]
        with one_blas_thread(SMALL_DENSE_DOFS + 1):   # a large solve keeps its threads
            large = [lib["num_threads"] for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"]
    assert inside and set(inside) == {1}
    assert large == [min(2, n) for n in large]


def test_a_shaft_is_solved_once_and_its_cached_modes_are_read_only(monkeypatch):
    """Equal descriptions (new objects with the same numbers) share one solve; a different head, mode
    count or table does not; the cached arrays cannot be written; the cache is bounded; a failed solve
    is not kept. The cached modes are the solver's, bit for bit."""
    from flexswing.core import modes
    from flexswing.core.modes import Head, ShaftProfile, UniformShaft, profile_shaft_shapes, shaft_shapes

    calls = []
    real = modes.profile_shaft_shapes
    monkeypatch.setattr(modes, "profile_shaft_shapes", lambda *a, **k: (calls.append(a), real(*a, **k))[1])
    monkeypatch.setattr(modes, "_shapes_cache", type(modes._shapes_cache)())
    head = Head(0.2, 0.03, 1.5e-4)
    first = shaft_shapes(ShaftProfile(*_TAPER), head, 2)
    again = shaft_shapes(ShaftProfile(*(tuple(v) for v in _TAPER)), Head(0.2, 0.03, 1.5e-4), 2)
    assert again is first and len(calls) == 1
    fresh = real(ShaftProfile(*_TAPER), head, 2)
    for name in ("x_m", "weights_m", "phi", "dphi", "ddphi", "tip", "tip_slope_per_m", "omega_rad_s"):
        assert np.array_equal(getattr(first, name), getattr(fresh, name)), name
        assert not getattr(first, name).flags.writeable, name
    with pytest.raises(ValueError):
        first.omega_rad_s[0] = 0.0
    shaft_shapes(ShaftProfile(*_TAPER), Head(0.2, 0.03, 1.6e-4), 2)
    shaft_shapes(ShaftProfile(*_TAPER), head, 3)
    assert len(calls) == 3
    # a station table with the same values as a UniformShaft is another description (another key)
    assert modes._shapes_key(UniformShaft(1.0, 0.075, 50.0), head, 2) != modes._shapes_key(
        ShaftProfile.uniform(1.0, 0.075, 50.0), head, 2)
    monkeypatch.setattr(modes, "SHAPES_CACHE_SIZE", 2)
    shaft_shapes(UniformShaft(1.0, 0.075, 50.0), head, 1)
    assert len(modes._shapes_cache) == 2

    kept = list(modes._shapes_cache)

    def refuse(*a, **k):
        raise modes.ModeSolverError("refused")
    monkeypatch.setattr(modes, "profile_shaft_shapes", refuse)
    for _ in range(2):
        with pytest.raises(modes.ModeSolverError):
            shaft_shapes(ShaftProfile((0.0, 1.0), (60.0, 61.0), (0.07, 0.07)), head, 1)
    assert list(modes._shapes_cache) == kept
