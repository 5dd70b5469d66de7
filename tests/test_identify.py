"""Identification of a club from a measured swing, against the virtual robot (a hidden true club and motor).

Never the model with its own parameters: the truth's EI is 8 % off the guess, its head
mass 5 % off, its torque gain 0.95 or 1.06, and one club swings on the geometrically exact
engine while the identification runs on the stiffened modal model. Run with ``-s`` to see
the figures (truth, estimate, standard uncertainty) that docs/identification.md quotes.
"""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest

from flexswing.lab.identify import Status, club_with, identify, residual_whiteness
from flexswing.core.specs import Club, ReleaseAtZeroCrossing, ShaftProfile, SimulationOptions, SpecError
from flexswing.core.torque import TrapezoidTorque
from flexswing.lab.virtual_robot import MeasuredSwing, VirtualRobot

KEYS = ("ei_nm2", "head_mass_kg", "torque_gain")


# name -> (guess, true club, true torque gain, commanded torque, engine, seed)
CLUBS = {
    "A: EI 86.4, stiffened": (Club(), Club(shaft_ei_nm2=86.4, head_mass_kg=0.21), 1.06, TrapezoidTorque(),
                              "stiffened", 1),
    "B: EI 70, stiffened": (Club(shaft_ei_nm2=76.0), Club(shaft_ei_nm2=76.0 * 0.92, head_mass_kg=0.19), 0.95,
                            TrapezoidTorque(80.0, 0.130, 0.050), "stiffened", 2),
    "C: EI 103, exact engine": (Club(shaft_ei_nm2=95.0, head_mass_kg=0.22),
                                Club(shaft_ei_nm2=95.0 * 1.08, head_mass_kg=0.22 * 0.95), 0.96,
                                TrapezoidTorque(100.0, 0.120, 0.050), "exact", 3),
}
ANGLE_NOISE_RAD, TIP_NOISE_M = 1.0e-4, 1.0e-4


@functools.lru_cache(maxsize=None)
def measured(name: str, deflection: bool = True) -> MeasuredSwing:
    guess, truth, gain, torque, engine, seed = CLUBS[name]
    if engine == "exact":
        pytest.importorskip("exudyn")
    robot = VirtualRobot(club=truth, torque_gain=gain, angle_noise_rad=ANGLE_NOISE_RAD, deflection_noise_m=TIP_NOISE_M,
                engine=engine, seed=seed)
    return robot.measure(torque, deflection=deflection)


@functools.lru_cache(maxsize=None)
def identified(name: str, deflection: bool = True):
    return identify(measured(name, deflection), CLUBS[name][0])


def _truth(name: str) -> dict[str, float]:
    _, truth, gain, _, _, _ = CLUBS[name]
    return {"ei_nm2": truth.shaft_ei_nm2, "head_mass_kg": truth.head_mass_kg, "torque_gain": gain}


def _report(label: str, rep: dict, truth: dict) -> None:
    cells = [f"{k} {truth[k]:.5g} -> {rep[k]:.5g} +/- {rep['uncertainty'][k]:.2g} "
             f"({(rep[k] - truth[k]) / rep['uncertainty'][k]:+.1f} sigma)" if rep[k] is not None else f"{k} n/d"
             for k in KEYS]
    print(f"\n{label}: " + "; ".join(cells) + f"; {rep['swings']} swings")


# --- the three virtual clubs ----------------------------------------------------------------
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.exact) if CLUBS[n][4] == "exact" else n
                                  for n in CLUBS])
def test_identifies_the_hidden_club_within_three_standard_uncertainties(name):
    rep = identified(name).summary()
    truth = _truth(name)
    _report(name, rep, truth)
    for key in KEYS:
        assert rep["status"][key] == Status.OK, rep["message"]
        err = rep[key] - truth[key]
        assert abs(err) <= 3.0 * rep["uncertainty"][key], (key, rep[key], truth[key], rep["uncertainty"][key])
        assert rep["relative_uncertainty"][key] < 0.02, (key, rep["relative_uncertainty"][key])
    # the guess was 5 to 8 % off: the estimate is far nearer the truth than the guess
    guess = CLUBS[name][0]
    assert abs(rep["ei_nm2"] / truth["ei_nm2"] - 1) < 0.25 * abs(guess.shaft_ei_nm2 / truth["ei_nm2"] - 1)
    assert rep["converged"]


@pytest.mark.exact
def test_the_exact_engine_leaves_model_error_the_uncertainty_carries():
    """On the exact engine the residual is the stiffened model's error, not the sensors' noise."""
    ident = identified("C: EI 103, exact engine")
    rep = ident.summary()
    assert rep["model_error_rms"]["theta2_rad"] > 3 * ANGLE_NOISE_RAD
    assert rep["noise"]["theta1_rad"] == pytest.approx(ANGLE_NOISE_RAD, rel=0.5)
    for key in KEYS:
        assert rep["relative_uncertainty"][key] > 5 * rep["noise_relative_uncertainty"][key]
    assert "model error" in rep["message"]
    # on the stiffened truth the residual is the noise: no model-error term
    rep_a = identified("A: EI 86.4, stiffened").summary()
    for key in KEYS:
        assert rep_a["relative_uncertainty"][key] == pytest.approx(rep_a["noise_relative_uncertainty"][key], rel=0.3)
    for s, rms in rep_a["residual_rms"].items():
        assert rms == pytest.approx(ANGLE_NOISE_RAD if s != "tip_deflection_m" else TIP_NOISE_M, rel=0.15)


# --- observability: what the angles alone determine -------------------------------------------
def test_angles_alone_determine_ei_and_the_tip_deflection_sharpens_it():
    name = "A: EI 86.4, stiffened"
    with_tip = identified(name).summary()
    angles = identified(name, deflection=False).summary()
    truth = _truth(name)
    print(f"\nEI relative uncertainty at 1 kHz, 0.1 mrad, 0.1 mm: angles only "
          f"{angles['relative_uncertainty']['ei_nm2']:.2e}, with the tip deflection "
          f"{with_tip['relative_uncertainty']['ei_nm2']:.2e}")
    assert angles["signals"] == ["theta1_rad", "theta2_rad"]
    for key in KEYS:
        assert angles["status"][key] == Status.OK
        assert abs(angles[key] - truth[key]) <= 3.0 * angles["uncertainty"][key]
    assert with_tip["relative_uncertainty"]["ei_nm2"] < angles["relative_uncertainty"]["ei_nm2"]
    assert angles["relative_uncertainty"]["ei_nm2"] < 1e-3


def test_a_record_before_the_shaft_bends_leaves_ei_not_determined():
    """The first 20 ms: the torque has barely begun, the shaft is straight to a fraction of a mm."""
    m = measured("A: EI 86.4, stiffened", False)
    n = 20
    short = MeasuredSwing(m.time_s[:n], m.theta1_rad[:n], m.theta2_rad[:n], m.torque_nm[:n])
    ident = identify(short, Club())
    rep = ident.summary()
    print(f"\nfirst {1e3 * short.time_s[-1]:.0f} ms: {rep['message']}")
    assert rep["status"]["ei_nm2"] == Status.NOT_DETERMINED
    assert rep["ei_nm2"] is None and rep["uncertainty"]["ei_nm2"] is None
    assert ident.estimates["ei"] is None
    assert "ei is not determined" in rep["message"]
    assert ident.club.shaft_ei_nm2 == Club().shaft_ei_nm2   # the club to plan with keeps the guess
    json.dumps(rep, allow_nan=False)


def test_ic_is_fitted_through_the_head_mass():
    name = "A: EI 86.4, stiffened"
    truth = CLUBS[name][1]
    rep = identify(measured(name), Club(), ("ic", "torque_gain")).summary()
    assert rep["status"]["ic_kgm2"] == Status.OK and rep["status"]["ei_nm2"] == Status.FIXED
    assert rep["ei_nm2"] == Club().shaft_ei_nm2 and rep["uncertainty"]["ei_nm2"] is None
    # EI held 8 % off: Ic and the gain absorb it, near the truth but not at it
    assert rep["ic_kgm2"] == pytest.approx(truth.moment_of_inertia_kgm2, rel=0.02)
    assert rep["torque_gain"] == pytest.approx(1.06, rel=0.02)
    assert rep["uncertainty"]["ic_kgm2"] > 0.0


# --- the core's inputs ----------------------------------------------------------------------------
@pytest.mark.parametrize("fit, field", [(("ei", "mass"), "fit"), (("head_mass", "ic"), "fit"), ((), "fit"),
                                        ("ei", "fit"), (("ei", "ei"), "fit")])
def test_bad_fit_names_raise_spec_errors(fit, field):
    with pytest.raises(SpecError) as err:
        identify(measured("A: EI 86.4, stiffened"), Club(), fit)
    assert err.value.field_name == field


def test_the_exact_engine_is_not_an_identification_model():
    with pytest.raises(SpecError, match="dense output"):
        identify(measured("A: EI 86.4, stiffened"), Club(), options=SimulationOptions(shaft_model="exact"))


def test_club_with_scales_a_profiled_shaft_as_a_whole():
    profile = ShaftProfile((0.0, 0.5, 1.0), (120.0, 80.0, 40.0), (0.09, 0.075, 0.06))
    guess = Club(shaft_profile=profile, head_mass_kg=0.2, head_inertia_kgm2=1e-4)
    club = club_with(guess, 1.1, 0.22)
    assert club.shaft_ei_nm2 == pytest.approx(1.1 * guess.shaft_ei_nm2, rel=1e-12)
    assert club.shaft_profile.ei_nm2 == pytest.approx([132.0, 88.0, 44.0])
    assert club.head_inertia_kgm2 == pytest.approx(1.1e-4)
    assert club.shaft_mass_kg == guess.shaft_mass_kg


def test_residual_whiteness_separates_noise_from_a_smooth_error():
    rng = np.random.default_rng(0)
    noise = rng.standard_normal(400)
    smooth = np.sin(np.linspace(0.0, 6.0, 400))
    assert residual_whiteness(noise) == 0.0
    assert residual_whiteness(smooth) > 0.95
    assert residual_whiteness(smooth + 1.0 * noise) == pytest.approx(0.5 / 1.5, abs=0.15)


# --- hostile arguments (issue 20, items 8 and 12) ------------------------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hostile import HOSTILE, raises_only_package_errors  # noqa: E402
from flexswing.lab import identify as identify_module  # noqa: E402


def _valid_fit(fit) -> bool:
    return isinstance(fit, (list, tuple)) and all(isinstance(n, str) and n in identify_module.PARAMETERS for n in fit)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(fit=HOSTILE.filter(lambda f: not _valid_fit(f) or not f))
def test_a_hostile_fit_is_a_spec_error_naming_fit(fit):
    """identify(fit=None) raised a bare TypeError: any fit but a sequence of known names is a SpecError on fit."""
    exc = raises_only_package_errors(lambda: identify(measured("A: EI 86.4, stiffened"), Club(), fit))
    assert isinstance(exc, SpecError) and exc.field_name == "fit", exc


def test_an_ei_the_fitted_swing_cannot_show_says_so_without_nan(monkeypatch):
    """When the fitted swing gives no tip deflection (every model swing lost), the message says so
    instead of "the shaft bends at most nan mm"."""
    m = measured("A: EI 86.4, stiffened", False)
    n = 60
    short = MeasuredSwing(m.time_s[:n], m.theta1_rad[:n], m.theta2_rad[:n], m.torque_nm[:n])
    monkeypatch.setattr(identify_module._Model, "sample", lambda self, r: None)
    rep = identify(short, Club(), ("ei",)).summary()
    assert rep["status"]["ei_nm2"] == Status.NOT_DETERMINED
    assert "nan" not in rep["message"] and "no finite tip deflection" in rep["message"], rep["message"]


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(["measured", "club_guess", "robot", "options"]), value=HOSTILE)
def test_hostile_identify_arguments_are_spec_errors(name, value):
    """identify(robot=...) of the wrong type ended in an AttributeError: each argument is named."""
    given = {"measured": measured("A: EI 86.4, stiffened"), "club_guess": Club(), "fit": ("torque_gain",), name: value}
    if value is None and name in ("robot", "options"):
        return   # the defaults: a whole identification, not what this test is for
    exc = raises_only_package_errors(lambda: identify(**given))
    assert isinstance(exc, SpecError) and exc.field_name == name, exc
