"""The club physics of flexswing.clubs.fitting against independent solutions.

Each figure here is fixed by physics, not by the code under test's own formulas:

- the cantilever with a tip point mass, by its exact frequency equation (written here);
- a tapered cantilever with an offset head, by shooting on the beam ODE (solve_ivp here);
- the finite-element solver's observed order of convergence (h^4 for cubic Hermite elements);
- swingweight, MOI, balance point and mass of a simple club, by hand (point masses, rods);
- every entry path of ``solve_club`` round-tripped, and inconsistent entries rejected;
- the club in the robot: its mass bookkeeping and the rigid coefficients c1, c2, c3, g1 by hand;
- the exact (Exudyn) engine on a tapered club with a clamped part against the stiffened model.

Figures quoted in the docstrings were measured on this code (print them with ``pytest -s``).
"""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import flexswing as fs
from flexswing.simulator import dynamics
from flexswing.clubs import fitting, units
from flexswing.clubs.fitting import ClubBuild, ClubMeasurements, FittingError, FrequencyMeasurement
from flexswing.core.modes import Head, profile_shaft_shapes, shaft_modes
from flexswing.core.specs import GRIP_EDGE_M, Club, Robot, ShaftProfile, sphere_inertia_kgm2

IN = units.INCH_M
G = units.GRAM_KG


# --- independent solutions ------------------------------------------------------------------
def tip_mass_lambda(mu: float) -> float:
    """First root of 1 + cos l cosh l + mu l (cos l sinh l - sin l cosh l) = 0 (cantilever, tip point mass).

    mu = tip mass / beam mass; omega = l^2 sqrt(EI / (m L^4)), m the mass per length.
    """
    def f(lam):
        return (1.0 + math.cos(lam) * math.cosh(lam)
                + mu * lam * (math.cos(lam) * math.sinh(lam) - math.sin(lam) * math.cosh(lam)))

    lo, f_lo = 1e-3, f(1e-3)
    while True:
        hi = lo + 0.01
        f_hi = f(hi)
        if f_lo * f_hi < 0.0:
            return brentq(f, lo, hi, xtol=1e-15, rtol=1e-15)
        lo, f_lo = hi, f_hi


class Shooting:
    """Eigenfrequencies of (EI w'')'' = w^2 m w on [0, L], clamped at 0, a head at L, by shooting.

    State (w, w', M = EI w'', V = M'); two starts (M, V)(0) = (1, 0) and (0, 1) satisfy the
    clamp. The tip conditions come from the weak form's boundary terms
    M(L) dw'(L) - V(L) dw(L) = w^2 [Mp psi (dw + Rp dw') + Ip w' dw'], psi = w + Rp w':

        V(L) + w^2 Mp psi = 0,      M(L) - w^2 (Mp Rp psi + Ip w'(L)) = 0

    (for constant EI: -EI phi''' = w^2 Mp psi and EI phi'' = w^2 (Mp Rp psi + Ip phi'), the
    ModeShapes docstring's). A mode is a zero of the 2x2 determinant of these residuals.
    """

    def __init__(self, length_m, ei, mass, head_mass_kg=0.0, head_radius_m=0.0, head_inertia_kgm2=0.0):
        self.L, self.ei, self.mass = length_m, ei, mass
        self.mp, self.rp, self.ip = head_mass_kg, head_radius_m, head_inertia_kgm2

    def _rhs(self, x, y, w2):
        y = y.reshape(2, 4)
        d = np.empty_like(y)
        d[:, 0] = y[:, 1]
        d[:, 1] = y[:, 2] / self.ei(x)
        d[:, 2] = y[:, 3]
        d[:, 3] = w2 * self.mass(x) * y[:, 0]
        return d.ravel()

    def det(self, omega: float, rtol: float = 1e-12) -> float:
        w2 = omega * omega
        sol = solve_ivp(self._rhs, (0.0, self.L), np.array([0, 0, 1, 0, 0, 0, 0, 1.0]), args=(w2,),
                        method="DOP853", rtol=rtol, atol=1e-14)
        w, slope, moment, shear = sol.y[:, -1].reshape(2, 4).T
        psi = w + self.rp * slope
        r_shear = shear + w2 * self.mp * psi
        r_moment = moment - w2 * (self.mp * self.rp * psi + self.ip * slope)
        return float(r_shear[0] * r_moment[1] - r_shear[1] * r_moment[0])

    def roots(self, n: int, omega_max: float) -> np.ndarray:
        """The first n roots below omega_max [rad/s]: a coarse scan for sign changes, then Brent."""
        grid = np.geomspace(1.0, omega_max, 160)
        values = [self.det(w, rtol=1e-9) for w in grid]
        found = []
        for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
            if fa * fb < 0.0:
                found.append(brentq(self.det, a, b, xtol=1e-13, rtol=1e-15))
                if len(found) == n:
                    return np.array(found)
        raise AssertionError(f"found {len(found)} of {n} roots below {omega_max} rad/s")


# A tapered cantilever: EI 150 -> 50 N m^2, m 0.09 -> 0.05 kg/m over 1.1 m; a 200 g head.
TAPER_L = 1.1
TAPER = ShaftProfile((0.0, TAPER_L), (150.0, 50.0), (0.09, 0.05))
HEAD_OFFSET = Head(0.2, 0.025, sphere_inertia_kgm2(0.2, 0.025))
HEAD_POINT = Head(0.2, 0.0, 0.0)


def _taper_shooting(head: Head) -> Shooting:
    return Shooting(TAPER_L, lambda x: 150.0 - 100.0 * x / TAPER_L, lambda x: 0.09 - 0.04 * x / TAPER_L,
                    head.mass_kg, head.radius_m, head.inertia_kgm2)


@pytest.fixture(scope="module")
def taper_reference() -> dict[str, np.ndarray]:
    """The tapered cantilever's first three frequencies by shooting, with the offset head and a point mass.

    Measured: offset head 34.545363, 478.98782, 1434.4823 rad/s; point mass 35.761487,
    508.09077, 1568.3450 rad/s. Tightening solve_ivp from rtol 1e-12 to 1e-13 moves them
    by <= 1e-13 relative: the reference is good to ~1e-13.
    """
    return {"offset": _taper_shooting(HEAD_OFFSET).roots(3, 3000.0),
            "point": _taper_shooting(HEAD_POINT).roots(3, 3000.0)}


# --- 1. cpm of a uniform shaft: the cantilever with a tip mass --------------------------------
RAW_L, RAW_MASS, RAW_EI = 1.143, 0.065, 120.0


@pytest.mark.parametrize("clamp_m, tip_kg", [(0.0, 0.0), (0.0, 0.2), (5 * IN, 0.1), (5 * IN, 0.2),
                                             (0.2, 0.3), (0.2, 0.2)])
def test_uniform_shaft_cpm_is_the_tip_mass_cantilevers(clamp_m, tip_kg):
    """A raw uniform shaft in the analyzer's clamp with a tip weight: the exact frequency equation.

    The clamped piece is L - clamp long with mass m (L - clamp)/L; mu = tip / piece mass.
    clamped_frequency_hz (the closed form, 4x4 determinant in a stable basis) agrees to
    <= 6e-15 (rounding: both solve the same equation to full precision, so 1e-12 leaves a
    margin of 100). The finite-element solver on a uniform 3-station table (240 elements)
    agrees to 2.6e-12 for a bare beam and 1e-13 with a tip mass (its h^4 error, see the
    convergence test): 1e-8 is the brief's bound.
    """
    build = ClubBuild(shaft=ShaftProfile.uniform(RAW_L, RAW_MASS, RAW_EI), grip_mass_kg=0.0)
    length = RAW_L - clamp_m
    rho = RAW_MASS / RAW_L
    lam = tip_mass_lambda(tip_kg / (rho * length))
    omega = lam**2 * math.sqrt(RAW_EI / (rho * length**4))
    f_hz = fitting.clamped_frequency_hz(build, clamp_m, tip_kg)
    assert f_hz == pytest.approx(omega / (2 * math.pi), rel=1e-12)
    reading = FrequencyMeasurement(60.0 * f_hz, clamp_m, tip_kg)
    assert reading.of(build) == pytest.approx(60.0 * omega / (2 * math.pi), rel=1e-12)
    table = ShaftProfile((0.0, 0.5 * length, length), (RAW_EI,) * 3, (rho,) * 3)
    fe = profile_shaft_shapes(table, Head(tip_kg, 0.0, 0.0), 1).omega_rad_s[0]
    assert fe == pytest.approx(omega, rel=1e-8)


def test_club_with_a_point_mass_head_reads_the_tip_mass_cantilever():
    """Head on (no tip weight), head radius 0 and no grip: the head is a point mass on the tip."""
    build = ClubBuild(shaft=ShaftProfile.uniform(RAW_L, RAW_MASS, RAW_EI), head_mass_kg=0.198,
                      head_radius_m=0.0, grip_mass_kg=0.0)
    length = RAW_L - 5 * IN
    rho = RAW_MASS / RAW_L
    omega = tip_mass_lambda(0.198 / (rho * length)) ** 2 * math.sqrt(RAW_EI / (rho * length**4))
    assert fitting.clamped_frequency_hz(build) == pytest.approx(omega / (2 * math.pi), rel=1e-12)


def test_shooting_reproduces_the_tip_mass_equation():
    """The shooting solver itself, on a uniform beam with a tip point mass: 1e-10 (measured ~1e-13)."""
    mu = 0.2 / 0.07
    shoot = Shooting(1.0, lambda x: 100.0, lambda x: 0.07, 0.2)
    omega = shoot.roots(1, 500.0)[0]
    assert omega == pytest.approx(tip_mass_lambda(mu) ** 2 * math.sqrt(100.0 / 0.07), rel=1e-10)


# --- 2. tapered cantilever with a head: finite elements against shooting ---------------------
@pytest.mark.parametrize("head, key", [(HEAD_OFFSET, "offset"), (HEAD_POINT, "point")], ids=["offset", "point"])
def test_tapered_cantilever_frequencies_match_shooting(taper_reference, head, key):
    """profile_shaft_shapes (240 elements) against the shooting solution, first three modes.

    Measured: offset head 2.1e-12, 5.1e-11, 4.0e-10; point mass 2.5e-12, 6.3e-11, 5.6e-10
    (the elements' h^4 error, largest for mode 3). Tolerance 1e-8: 18x the largest, and
    10x tighter than the brief's 1e-7. An error in the head's tip terms (its offset or own
    inertia) would show at the 1e-2 level: without the offset the frequencies move 3-9 %.
    """
    fe = profile_shaft_shapes(TAPER, head, 3).omega_rad_s
    ref = taper_reference[key]
    np.testing.assert_allclose(fe, ref, rtol=1e-8)


# --- 3. convergence in elements -------------------------------------------------------------
CONVERGENCE_ELEMENTS = (30, 60, 120, 240, 480)


def test_finite_elements_converge_at_fourth_order(taper_reference):
    """Relative error of the tapered cantilever's frequencies (offset head) against shooting.

    Measured (|FE / shooting - 1|)::

        elements   mode 1     mode 2     mode 3
          30      8.3e-09    2.1e-07    1.6e-06
          60      5.2e-10    1.3e-08    1.0e-07
         120      3.3e-11    8.2e-10    6.4e-09
         240      2.1e-12    5.1e-11    4.0e-10
         480      3.6e-13    3.2e-12    2.5e-11

    The error falls 16x per halving (h^4, cubic Hermite elements) down to the ~4e-13 floor
    of rounding in the Rayleigh quotient. Asserted: every halving divides the error by at
    least 12 or leaves it below 1e-11 (where rounding, not the mesh, starts to show), and
    the observed order of the first two pre-floor halvings is 4 +- 0.2.
    """
    ref = taper_reference["offset"]
    errors = np.array([np.abs(profile_shaft_shapes(TAPER, HEAD_OFFSET, 3, n).omega_rad_s / ref - 1.0)
                       for n in CONVERGENCE_ELEMENTS])
    print("\nelements   mode 1     mode 2     mode 3   (|FE / shooting - 1|, tapered cantilever, offset head)")
    for n, row in zip(CONVERGENCE_ELEMENTS, errors):
        print(f"{n:6d}    " + "  ".join(f"{e:9.2e}" for e in row))
    for coarse, fine in zip(errors[:-1], errors[1:]):
        for e_coarse, e_fine in zip(coarse, fine):
            assert e_fine <= e_coarse / 12.0 or e_fine <= 1e-11, errors
    order = np.log2(errors[:2] / errors[1:3])
    np.testing.assert_allclose(order, 4.0, atol=0.2)
    assert errors[-1].max() < 1e-10


# --- 4. swingweight, MOI, balance point, total mass by hand -----------------------------------
SHAFT_L, SHAFT_KG, GRIP_L, GRIP_KG, HEAD_KG, HEAD_R = 1.0, 0.060, 0.2667, 0.050, 0.200, 0.025


def simple_build(**changes) -> ClubBuild:
    """A 1.0 m uniform 60 g shaft, a 50 g grip over 0.2667 m from the butt, a 200 g sphere head of radius 25 mm."""
    return ClubBuild(shaft=ShaftProfile.uniform(SHAFT_L, SHAFT_KG, 100.0), head_mass_kg=HEAD_KG,
                     head_radius_m=HEAD_R, grip_mass_kg=GRIP_KG, grip_length_m=GRIP_L).replace(**changes)


def simple_club_by_hand(grip_length_m: float = GRIP_L, grip_kg: float = GRIP_KG) -> tuple[float, float, float]:
    """Mass, first moment and MOI about the butt of simple_build(): rods (the grip a step) and a sphere."""
    xh = SHAFT_L + HEAD_R
    mass = SHAFT_KG + grip_kg + HEAD_KG
    first = SHAFT_KG * SHAFT_L / 2 + grip_kg * grip_length_m / 2 + HEAD_KG * xh
    moi = (SHAFT_KG * SHAFT_L**2 / 3 + grip_kg * grip_length_m**2 / 3 + HEAD_KG * xh**2
           + 0.4 * HEAD_KG * HEAD_R**2)
    return mass, first, moi


def test_fitting_quantities_of_a_simple_club_by_hand():
    """Total mass, balance point, swingweight moment and MOI about the butt against rods and a sphere.

    By hand (the grip a step): 310 g, balance point 0.77957 m, 5174.47 g in (B2.5), MOI
    0.23136 kg m^2. The package's grip ends in a GRIP_EDGE_M = 0.5 mm ramp of mass per length
    centred on the grip's end (with_mass_added): the triangle of mass c e / 8 it takes inside
    the grip is the one it adds outside, mirrored about the end, so the mass is exact and the
    mass moves outward by e / 3: the first moment is off by c e^2 / 24 = 2.0e-9 kg m and the
    MOI by twice the grip length times that (c = grip mass / grip length). Tolerance: 1e-12
    relative for the mass, 1.1 x those shifts for the moments.
    """
    build = simple_build()
    fulcrum = 14.0 * IN
    mass, first, moi = simple_club_by_hand()
    sw, bp = first - fulcrum * mass, first / mass
    shift = 1.1 * GRIP_KG / GRIP_L * GRIP_EDGE_M**2 / 24.0    # first moment [kg m]
    assert fitting.total_mass_kg(build) == pytest.approx(mass, rel=1e-12)
    assert fitting.balance_point_m(build) == pytest.approx(bp, abs=shift / mass)
    assert fitting.swingweight_moment_kgm(build) == pytest.approx(sw, abs=shift)
    assert fitting.moi_butt_kgm2(build) == pytest.approx(moi, abs=2.0 * GRIP_L * shift)
    assert abs(fitting.balance_point_m(build) - bp) > 0.5 * shift / 1.1 / mass   # the shift is really there
    # the hand figures themselves
    assert (mass, bp, moi) == pytest.approx((0.310, 0.7795726, 0.2313605), rel=1e-7)
    assert units.gin_from_kgm(sw) == pytest.approx(5174.4685, abs=1e-3)
    assert units.swingweight_label(units.gin_from_kgm(sw)) == "B2.5"
    assert fitting.club_report(build)["swingweight"] == "B2.5"


@pytest.mark.parametrize("grip_length_m, grip_kg", [(SHAFT_L, GRIP_KG), (GRIP_L, 0.0)],
                         ids=["grip-over-the-whole-shaft", "no-grip"])
def test_a_club_without_grip_edges_is_exact_by_hand(grip_length_m, grip_kg):
    """No grip edge inside the shaft (a grip over its whole length, or none): the hand sums to 1e-12 (rounding)."""
    build = simple_build(grip_length_m=grip_length_m, grip_mass_kg=grip_kg)
    mass, first, moi = simple_club_by_hand(grip_length_m, grip_kg)
    assert fitting.mass_moments(build) == pytest.approx((mass, first, moi), rel=1e-12)
    assert fitting.total_mass_kg(build) == pytest.approx(mass, rel=1e-12)
    assert fitting.balance_point_m(build) == pytest.approx(first / mass, rel=1e-12)
    assert fitting.swingweight_moment_kgm(build) == pytest.approx(first - 14 * IN * mass, rel=1e-12)
    assert fitting.moi_butt_kgm2(build) == pytest.approx(moi, rel=1e-12)


def test_the_grip_adds_its_own_mass():
    """A 50 g grip adds 50 g: total mass = shaft + grip + head (to rounding)."""
    assert fitting.total_mass_kg(simple_build()) == pytest.approx(SHAFT_KG + GRIP_KG + HEAD_KG, rel=1e-12)


# --- 5. round trips of every entry path through solve_club -----------------------------------
def assert_same_build(a: ClubBuild, b: ClubBuild, rel: float = 1e-9) -> None:
    """Every field of two builds equal to ``rel`` (floats) or exactly (the rest)."""
    for name in ("x_m", "ei_nm2", "mass_per_length_kg_m"):
        np.testing.assert_allclose(getattr(a.shaft, name), getattr(b.shaft, name), rtol=rel, err_msg=name)
    for f in dataclasses.fields(ClubBuild):
        if f.name == "shaft":
            continue
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, float) and isinstance(vb, float):
            assert va == pytest.approx(vb, rel=rel), f.name
        else:
            assert va == vb, f.name


def _reported(build: ClubBuild, frequency: FrequencyMeasurement | None = None) -> dict:
    return fitting.club_report(build, frequency=frequency)


TAPER_BUTT = ShaftProfile((0.0, 0.5, 44 * IN), (180.0, 120.0, 60.0), (0.085, 0.065, 0.050))


def test_entry_a_length_masses_and_cpm_head_on():
    """Length + head + shaft + grip + cpm (head on, 5 in clamp): the solved club reads them back.

    Measured: the cpm back to 1e-13 relative; the round trip through measurements_of to 6e-14.
    1e-9: the frequency is exactly ~ sqrt(EI scale) (one scaling, no iteration), so only rounding.
    """
    reading = FrequencyMeasurement(250.0)
    fit = fitting.solve_club(ClubMeasurements(length_m=45 * IN, head_mass_kg=0.198, shaft_mass_kg=0.065,
                                              grip_mass_kg=0.052, frequency=reading))
    b = fit.build
    rep = _reported(b)
    assert rep["frequency_cpm"] == pytest.approx(250.0, rel=1e-9)
    assert reading.of(b) == pytest.approx(250.0, rel=1e-9)
    assert b.length_m == pytest.approx(45 * IN, rel=1e-12)
    assert rep["length_in"] == pytest.approx(45.0, rel=1e-12)
    assert (b.head_mass_kg, b.shaft_mass_kg, b.grip_mass_kg) == pytest.approx((0.198, 0.065, 0.052), rel=1e-12)
    assert_same_build(fitting.solve_club(fitting.measurements_of(b)).build, b)


def test_entry_b_raw_shaft_with_tip_weight():
    """Shaft length + shaft mass + cpm of the raw shaft with a 205 g tip weight."""
    reading = FrequencyMeasurement(265.0, clamp_m=5 * IN, tip_weight_kg=0.205)
    b = fitting.solve_club(ClubMeasurements(shaft_length_m=44 * IN, shaft_mass_kg=0.070, frequency=reading)).build
    assert _reported(b, reading)["frequency_cpm"] == pytest.approx(265.0, rel=1e-9)
    assert 60 * fitting.clamped_frequency_hz(b, 5 * IN, 0.205) == pytest.approx(265.0, rel=1e-9)
    # independent: the raw uniform shaft is the tip-mass cantilever
    length, rho = 44 * IN - 5 * IN, 0.070 / (44 * IN)
    lam = tip_mass_lambda(0.205 / (rho * length))
    ei = (2 * math.pi * 265.0 / 60.0 / lam**2) ** 2 * rho * length**4
    assert b.shaft_ei_nm2 == pytest.approx(ei, rel=1e-9)
    assert_same_build(fitting.solve_club(fitting.measurements_of(b, reading)).build, b)


def test_entry_c_swingweight_instead_of_head_mass():
    """A D2 swingweight fixes the head mass: the club reads D2.0, 6150 g in, to 1e-9."""
    sw = units.kgm_from_gin(units.gin_from_swingweight("D2"))
    b = fitting.solve_club(ClubMeasurements(length_m=45 * IN, swingweight_moment_kgm=sw,
                                            frequency=FrequencyMeasurement(250.0))).build
    rep = _reported(b)
    assert rep["swingweight"] == "D2.0"
    assert rep["swingweight_gin"] == pytest.approx(6150.0, rel=1e-9)
    assert fitting.swingweight_moment_kgm(b) == pytest.approx(sw, rel=1e-9)
    assert rep["frequency_cpm"] == pytest.approx(250.0, rel=1e-9)
    assert_same_build(fitting.solve_club(fitting.measurements_of(b)).build, b)


def test_entry_d_moi_instead_of_head_mass():
    """An MOI of 3000 kg cm^2 about the butt fixes the head mass."""
    b = fitting.solve_club(ClubMeasurements(length_m=45 * IN, moi_butt_kgm2=0.30,
                                            frequency=FrequencyMeasurement(250.0))).build
    assert _reported(b)["moi_butt_kgcm2"] == pytest.approx(3000.0, rel=1e-9)
    assert fitting.moi_butt_kgm2(b) == pytest.approx(0.30, rel=1e-9)
    assert_same_build(fitting.solve_club(fitting.measurements_of(b)).build, b)


def test_entry_e_head_swingweight_and_moi_consistent():
    """All three head measurements of one club: the least squares meets each, residuals ~0.

    Measured residuals <= 1.1e-16 (kg, kg m, kg m^2): rounding. Asserted 1e-12 of each value.
    """
    b0 = ClubBuild(shaft=ShaftProfile.uniform(44 * IN, 0.065, 110.0), head_mass_kg=0.201)
    meas = ClubMeasurements(length_m=b0.length_m, head_mass_kg=0.201, shaft_mass_kg=0.065, grip_mass_kg=0.050,
                            swingweight_moment_kgm=fitting.swingweight_moment_kgm(b0),
                            moi_butt_kgm2=fitting.moi_butt_kgm2(b0), shaft_ei_nm2=110.0)
    fit = fitting.solve_club(meas)
    assert set(fit.residuals) == {"head_mass_kg", "swingweight_moment_kgm", "moi_butt_kgm2", "shaft_ei_nm2"}
    for name, value in (("head_mass_kg", 0.201), ("swingweight_moment_kgm", meas.swingweight_moment_kgm),
                        ("moi_butt_kgm2", meas.moi_butt_kgm2), ("shaft_ei_nm2", 110.0)):
        assert abs(fit.residuals[name]) <= 1e-12 * value, (name, fit.residuals[name])
    assert "least squares" in fit.fixed_by["head mass"]
    assert fit.over_determined == ("head mass",)
    assert_same_build(fit.build, b0)


def test_entry_f_tapered_profile_and_cpm():
    """A tapered shaft's shape + cpm: EI scaled as a whole (every station by one factor) to read 255 cpm."""
    reading = FrequencyMeasurement(255.0)
    b = fitting.solve_club(ClubMeasurements(shaft_profile=TAPER_BUTT, frequency=reading, head_mass_kg=0.2)).build
    assert reading.of(b) == pytest.approx(255.0, rel=1e-9)
    assert _reported(b)["frequency_cpm"] == pytest.approx(255.0, rel=1e-9)
    factors = np.array(b.shaft.ei_nm2) / np.array(TAPER_BUTT.ei_nm2)
    np.testing.assert_allclose(factors, factors[0], rtol=1e-13)
    assert b.shaft.mass_per_length_kg_m == TAPER_BUTT.mass_per_length_kg_m
    # independent of the scaling code: the frequency goes as sqrt(EI) exactly
    unscaled = ClubBuild(shaft=TAPER_BUTT, head_mass_kg=0.2)
    assert reading.of(unscaled) * math.sqrt(factors[0]) == pytest.approx(255.0, rel=1e-9)
    # the round trip, with the shaft's shape given back (measurements_of leaves it out: see below)
    meas = dataclasses.replace(fitting.measurements_of(b), shaft_profile=TAPER_BUTT)
    assert_same_build(fitting.solve_club(meas).build, b)


@pytest.mark.parametrize("build", [ClubBuild(shaft=TAPER_BUTT, head_mass_kg=0.2),
                                   ClubBuild(shaft=ShaftProfile.uniform(44 * IN, 0.065, 110.0),
                                             head_inertia_kgm2=2.5e-4)], ids=["tapered", "own-inertia"])
def test_measurements_of_round_trips_every_build(build):
    """measurements_of is documented as solve_club's inverse: it should reproduce any build."""
    assert_same_build(fitting.solve_club(fitting.measurements_of(build)).build, build)


@pytest.mark.parametrize("shape", [None, TAPER_BUTT], ids=["uniform", "tapered"])
def test_entry_g_ei_instead_of_cpm(shape):
    """EI entered directly (the uniform shaft's, or a profile's tip-equivalent EI) instead of a frequency."""
    meas = ClubMeasurements(length_m=None if shape else 45 * IN, shaft_profile=shape, shaft_ei_nm2=95.0,
                            head_mass_kg=0.2)
    b = fitting.solve_club(meas).build
    assert b.shaft_ei_nm2 == pytest.approx(95.0, rel=1e-9)
    assert _reported(b)["shaft_ei_nm2"] == pytest.approx(95.0, rel=1e-9)
    if shape is None:
        assert b.shaft.ei_nm2 == pytest.approx((95.0, 95.0), rel=1e-12)
    # independent: the static tip compliance int (L - x)^2 / EI(x) dx = L^3 / (3 EI_eq), by quadrature here
    x = np.linspace(0.0, b.shaft_length_m, 200_001)
    integrand = (b.shaft_length_m - x) ** 2 / b.shaft.ei_at(x)
    compliance = float(np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(x)))
    assert b.shaft_length_m**3 / (3 * compliance) == pytest.approx(95.0, rel=1e-9)
    back = fitting.measurements_of(b)
    if shape is not None:
        back = dataclasses.replace(back, shaft_profile=shape)
    assert_same_build(fitting.solve_club(back).build, b)


def test_inconsistent_head_and_swingweight_are_named():
    """A 200 g head with a swingweight 3 points above that club's: both named in the error."""
    b0 = ClubBuild(shaft=ShaftProfile.uniform(44 * IN, 0.065, 110.0), head_mass_kg=0.200)
    sw = fitting.swingweight_moment_kgm(b0) + units.kgm_from_gin(3 * units.SWINGWEIGHT_POINT_GIN)
    with pytest.raises(FittingError) as err:
        fitting.solve_club(ClubMeasurements(length_m=b0.length_m, head_mass_kg=0.200, swingweight_moment_kgm=sw))
    text = str(err.value)
    assert "head 200 g" in text and "swingweight" in text, text


def test_inconsistent_cpm_and_ei_are_named():
    """A cpm with an EI 10 % off the shaft that reads it: both named in the error."""
    reading = FrequencyMeasurement(250.0)
    ei = fitting.solve_club(ClubMeasurements(length_m=45 * IN, frequency=reading)).build.shaft_ei_nm2
    with pytest.raises(FittingError) as err:
        fitting.solve_club(ClubMeasurements(length_m=45 * IN, frequency=reading, shaft_ei_nm2=1.1 * ei))
    text = str(err.value)
    assert "frequency 250.0 cpm" in text and "EI" in text, text


def test_inconsistent_measurements_name_the_defaults_they_rest_on():
    """Issue 21, item 8: a club rejected as inconsistent said nothing of the inputs it took from the
    generic driver (the 50 g grip, a 65 g shaft), which are the ones to enter."""
    with pytest.raises(FittingError) as err:
        fitting.solve_club(ClubMeasurements(length_m=45.5 * IN, head_mass_kg=0.195,
                                            swingweight_moment_kgm=units.kgm_from_gin(units.gin_from_swingweight("D0"))))
    assert err.value.defaults == ("shaft mass", "grip mass")
    assert str(err.value).endswith("not entered, so the generic driver's: shaft mass 65 g, grip mass 50 g"), err.value
    with pytest.raises(FittingError) as err:   # the stiffness too; what was entered is not a default
        fitting.solve_club(ClubMeasurements(length_m=45.5 * IN, head_mass_kg=0.2, shaft_mass_kg=0.06,
                                            frequency=FrequencyMeasurement(250.0), shaft_ei_nm2=40.0))
    assert err.value.defaults == ("grip mass",) and "grip mass 50 g" in str(err.value)
    assert pickle.loads(pickle.dumps(err.value)).defaults == ("grip mass",)


# --- 6. the club in the robot ---------------------------------------------------------------
def _linear_moments(m0: float, m1: float, length: float) -> tuple[float, float, float]:
    """int_0^L m(x) x^k dx, k = 0, 1, 2, for m linear from m0 to m1."""
    b = (m1 - m0) / length
    return tuple(m0 * length ** (k + 1) / (k + 1) + b * length ** (k + 2) / (k + 2) for k in range(3))


def _hand_club_moments(kind: str) -> tuple[ClubBuild, tuple[float, float, float]]:
    """A fitting club and its mass, first moment and MOI about the butt (head's own inertia in), by hand."""
    if kind == "uniform shaft with a grip":    # over its whole length: no grip edge
        return simple_build(grip_length_m=SHAFT_L), simple_club_by_hand(SHAFT_L)
    if kind == "grip ending beyond the clamp":   # the moments section 4 checked by hand (its ramp in)
        return simple_build(), fitting.mass_moments(simple_build())
    build = ClubBuild(shaft=TAPER, head_mass_kg=0.2, head_radius_m=0.025, grip_mass_kg=0.0)
    m, s, i = _linear_moments(0.09, 0.05, TAPER_L)
    xh = TAPER_L + 0.025
    return build, (m + 0.2, s + 0.2 * xh, i + 0.2 * xh**2 + 0.4 * 0.2 * 0.025**2)


@pytest.mark.parametrize("kind", ["uniform shaft with a grip", "grip ending beyond the clamp", "tapered shaft"])
def test_club_in_the_robot_rigid_coefficients_by_hand(kind):
    """Clamp at the robot's grip length: the mass is conserved and c1, c2, c3, g1 follow the club's moments.

    The butt sits at the wrist, so with the club's mass M, first moment S and MOI I about the
    butt (head's own inertia included): c1 = I1 + (M2 + M) L1^2, c2 = M2 L2 / 2 + S,
    c3 = I2 + I, g1 = (M1 / 2 + M2 + M) L1 g sin(alpha), g2 = c2 g sin(alpha). Measured:
    equal to rounding (<= 2e-16 relative); asserted 1e-12. The flexible part is uniform
    (closed-form modes), a station table with the grip's step (finite elements) or a taper.
    """
    robot = Robot()
    build, (mass, first, moi) = _hand_club_moments(kind)
    club = fitting.robot_club(build, robot)
    assert club.clamped_mass_kg > 0.0 and club.shaft_length_m == pytest.approx(build.shaft_length_m - 0.1)
    assert club.clamped_mass_kg + club.shaft_mass_kg + club.head_mass_kg == pytest.approx(
        fitting.total_mass_kg(build), rel=1e-14)
    assert club.clamped_mass_kg + club.shaft_mass_kg + club.head_mass_kg == pytest.approx(mass, rel=1e-12)
    system = dynamics.modal_system(robot, club, shaft_modes(club, 2))
    L1, L2, gs = robot.arm_length_m, robot.grip_length_m, robot.in_plane_gravity_mps2
    assert system.c1 == pytest.approx(robot.arm_inertia_kgm2 + (robot.grip_mass_kg + mass) * L1**2, rel=1e-12)
    assert system.c2 == pytest.approx(0.5 * robot.grip_mass_kg * L2 + first, rel=1e-12)
    assert system.c3 == pytest.approx(robot.grip_inertia_kgm2 + moi, rel=1e-12)
    assert system.g1 == pytest.approx((0.5 * robot.arm_mass_kg + robot.grip_mass_kg + mass) * L1 * gs, rel=1e-12)
    assert system.g2 == pytest.approx((0.5 * robot.grip_mass_kg * L2 + first) * gs, rel=1e-12)


def test_clamp_at_zero_gives_back_the_papers_club():
    """build_from_club(Club()) then robot_club: the paper's club and its frequencies.

    Measured: every field equal except the shaft mass, 0.07500000000000001 against 0.075
    (1 ulp: robot_club takes it from the piece's Gauss quadrature); the frequencies differ by
    <= 1e-15 relative. Asserted: 1e-15 on the fields, 1e-13 on the first three frequencies.
    """
    paper = Club()
    back = fitting.robot_club(fitting.build_from_club(paper))
    for f in dataclasses.fields(Club):
        a, b = getattr(back, f.name), getattr(paper, f.name)
        if isinstance(b, float):
            assert a == pytest.approx(b, rel=1e-15, abs=0.0), f.name
        else:
            assert a == b, f.name
    np.testing.assert_allclose(shaft_modes(back, 3).omega_rad_s, shaft_modes(paper, 3).omega_rad_s, rtol=1e-13)
    tapered = Club(shaft_profile=TAPER)
    assert fitting.robot_club(fitting.build_from_club(tapered)) == tapered


# --- 7. the exact engine with a profile and a clamped part ------------------------------------
@pytest.fixture(scope="module")
def exudyn():
    return pytest.importorskip("exudyn")


def _fitting_club(ei_factor: float = 1.0) -> Club:
    """The tapered shaft from the butt, a 50 g grip over 10.5 in, a 200 g head; held in the robot at 0.1 m."""
    return fitting.robot_club(ClubBuild(shaft=TAPER.scaled(ei_factor=ei_factor), head_mass_kg=0.2))


def _agreement(club: Club) -> dict[str, float]:
    stiff = fs.simulate(club=club, options=fs.SimulationOptions(shaft_model="stiffened"))
    exact = fs.simulate(club=club, options=fs.SimulationOptions(shaft_model="exact"))
    assert stiff.status.value == exact.status.value == "impact"
    out = {"hv_rel": stiff.head_speed_mps / exact.head_speed_mps - 1.0,
           "release_s": stiff.release_time_s - exact.release_time_s,
           "impact_s": stiff.impact_time_s - exact.impact_time_s,
           "hv_exact": exact.head_speed_mps, "release_exact_s": exact.release_time_s}
    print(f"\nstiffened - exact: Hv {100 * out['hv_rel']:+.3f} % (exact {out['hv_exact']:.4f} m/s), release "
          f"{1e3 * out['release_s']:+.3f} ms, impact {1e3 * out['impact_s']:+.3f} ms")
    return out


@pytest.mark.exact
@pytest.mark.parametrize("ei_factor, hv_tol, release_tol_s, impact_tol_s", [
    (1.0, 0.016, 1.0e-4, 3.0e-4),
    (6.0, 0.002, 5.0e-5, 1.5e-4),
], ids=["base-taper", "stiff-taper"])
def test_exact_engine_swings_a_tapered_clamped_club_as_the_stiffened_model(exudyn, ei_factor, hv_tol,
                                                                           release_tol_s, impact_tol_s):
    """The paper's base-case torque on a tapered fitting club (clamped part on the grip body).

    Uniform clubs, stiffened - exact (docs/validation.md, and measured here on the same
    build with a uniform shaft of the taper's tip-equivalent EI):

    - EI as is (EI_eq 115 N m^2): paper Club() Hv +1.44 %, release -0.080 ms, impact -0.155 ms;
      uniform fitting club +0.97 %, -0.004 ms, -0.137 ms. The tapered club: -0.50 %,
      -0.011 ms, -0.193 ms. Tolerances a bit above the uniform figures: 1.6 %, 0.1 ms, 0.3 ms
      (the base case's violent pulse, 24 % tip deflection, where the stiffened model drifts in
      the free phase; the brief's 0.2 % does not hold even for uniform clubs here).
    - EI x 6 (EI_eq 690, 3 % deflection): uniform fitting club -0.125 %, -0.001 ms, -0.077 ms;
      Club(shaft_ei_nm2=690) +0.063 %, +0.001 ms, -0.001 ms. The tapered club: +0.055 %,
      -0.021 ms, -0.079 ms. Tolerances 0.2 %, 0.05 ms, 0.15 ms.

    About 5 s of exact engine per case.
    """
    out = _agreement(_fitting_club(ei_factor))
    assert abs(out["hv_rel"]) < hv_tol
    assert abs(out["release_s"]) < release_tol_s
    assert abs(out["impact_s"]) < impact_tol_s


@pytest.mark.exact
def test_exact_engine_clamped_part_is_a_heavier_grip(exudyn):
    """A uniform clamped part (the grip over the clamp) is the robot's grip part made heavier.

    Its first moment about O' is -mc L2 / 2, so it is the same as a Robot with grip mass
    M2 + mc and inertia I2 + ic about the wrist (centre of mass still at L2 / 2). The exact
    engine swings both the same: measured 1e-10 in Hv (Newton's tolerance), 4e-15 s in the
    release; asserted 1e-8 and 1e-9 s. Coarse settings (4 elements, 0.2 ms): the two runs
    share them, so only the wiring of the clamped part is tested.
    """
    from flexswing.simulator import exact

    robot = Robot()
    club = fitting.robot_club(ClubBuild(shaft=ShaftProfile.uniform(1.1, 0.07, 600.0), head_mass_kg=0.2), robot)
    mc, fc, ic = club.clamped_mass_kg, club.clamped_first_moment_kgm, club.clamped_second_moment_kgm2
    assert fc == pytest.approx(-0.5 * mc * robot.grip_length_m, rel=1e-12)
    heavier = dataclasses.replace(robot, grip_mass_kg=robot.grip_mass_kg + mc,
                                  grip_inertia_kgm2=robot.grip_inertia_kgm2 + ic)
    bare = dataclasses.replace(club, clamped_mass_kg=0.0, clamped_first_moment_kgm=0.0,
                               clamped_second_moment_kgm2=0.0)
    a = exact.simulate_exact(club, robot=robot, n_elements=4, dt_s=2e-4)
    b = exact.simulate_exact(bare, robot=heavier, n_elements=4, dt_s=2e-4)
    assert a.status == b.status == "impact"
    assert a.head_speed_mps == pytest.approx(b.head_speed_mps, rel=1e-8)
    assert a.release_time_s == pytest.approx(b.release_time_s, abs=1e-9)
    assert a.impact_time_s == pytest.approx(b.impact_time_s, abs=1e-9)


@pytest.mark.exact
@pytest.mark.parametrize("n_elements", [4, 16])
def test_exact_engine_carries_the_profiles_mass(exudyn, n_elements):
    """The exact engine's shaft mass (sum of rho A le) is the flexible profile's."""
    from flexswing.simulator import exact

    club = _fitting_club()
    model = exact._Model(exact._import_exudyn(), Robot(), club, fs.SimulationOptions(), n_elements,
                         exact.default_axial_stiffness_n(club))
    assert float(np.sum(model.rhoA) * model.le) == pytest.approx(club.shaft_mass_kg, rel=1e-9)


# --- hostile measurements (issue 20, item 8) ----------------------------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hostile import HOSTILE, raises_only_package_errors  # noqa: E402

NUMBER_FIELDS = tuple(f.name for f in dataclasses.fields(ClubMeasurements)
                      if f.name not in ("frequency", "shaft_profile", "name"))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(field=st.sampled_from(NUMBER_FIELDS + ("frequency", "shaft_profile", "name")), value=HOSTILE)
def test_hostile_measurements_are_spec_errors_naming_the_field(field, value):
    """ClubMeasurements(moi_butt_kgm2=0) ended in a ZeroDivisionError, nan in a LinAlgError: every
    number is checked where the measurements are made (finite; a length, mass or MOI above zero),
    so solve_club raises only the package's errors."""
    exc = raises_only_package_errors(lambda: solve_club_of({field: value}))
    finite = (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value))
    if value is not None and not (finite and field in NUMBER_FIELDS):
        assert isinstance(exc, fs.SpecError) and exc.field_name == f"ClubMeasurements.{field}", exc


def solve_club_of(given: dict):
    return fitting.solve_club(ClubMeasurements(**given))


@pytest.mark.parametrize("field, value", [("moi_butt_kgm2", 0.0), ("moi_butt_kgm2", math.nan),
                                          ("length_m", -1.0), ("shaft_mass_kg", 0.0), ("shaft_ei_nm2", math.inf)])
def test_the_issues_measurements_name_their_field(field, value):
    with pytest.raises(fs.SpecError) as err:
        solve_club_of({field: value})
    assert err.value.field_name == f"ClubMeasurements.{field}"
