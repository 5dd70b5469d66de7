"""Identification of a club from a measured swing, against the virtual robot (a hidden true club and motor).

Never the model with its own parameters: the truth's EI is 8 % off the guess, its head
mass 5 % off, its torque gain 0.95 or 1.06, and one club swings on the geometrically exact
engine while the identification runs on the stiffened modal model. Run with ``-s`` to see
the figures (truth, estimate, standard uncertainty) that docs/identification.md quotes.
"""

from __future__ import annotations

import functools
import json
import math
import warnings

import numpy as np
import pytest

from flexswing.cli.main import main
from flexswing.lab.identify import Status, club_with, identify, residual_whiteness
from flexswing.core.specs import Club, ReleaseAtZeroCrossing, ShaftProfile, SimulationOptions, SpecError
from flexswing.lab.swingfiles import LowSampleRateWarning, SwingFileError, read_measured_csv, write_measured_csv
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
@pytest.mark.parametrize("name", list(CLUBS))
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


# --- measured-swing CSV files -------------------------------------------------------------------
def test_csv_round_trip_is_exact(tmp_path):
    m = measured("A: EI 86.4, stiffened")
    path = tmp_path / "swing.csv"
    write_measured_csv(m, path)
    back = read_measured_csv(path)
    for name in ("time_s", "theta1_rad", "theta2_rad", "torque_nm", "tip_deflection_m"):
        np.testing.assert_array_equal(getattr(back, name), getattr(m, name))
    assert back.release_time_s == m.release_time_s
    bare = MeasuredSwing(m.time_s, m.theta1_rad, m.theta2_rad, m.torque_nm)
    write_measured_csv(bare, path)
    again = read_measured_csv(path)
    assert again.tip_deflection_m is None and again.release_time_s is None
    assert "release_time" not in path.read_text()


def test_csv_units_are_converted_to_si(tmp_path):
    rows = "\n".join(f"{k},{90.0 + k},{2.0 * k},{10.0 * k},{0.5 * k}" for k in range(12))
    path = tmp_path / "lab.csv"
    path.write_text("# a lab log\n# release_time [ms] = 5.5\n"
                    f"time [ms], Theta1 [deg], theta2 [deg], torque [Nm], tip-deflection [mm]\n{rows}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error", LowSampleRateWarning)   # 1 kHz: no warning
        m = read_measured_csv(path)
    assert m.time_s[3] == pytest.approx(3e-3)
    assert m.theta1_rad[0] == pytest.approx(math.pi / 2)
    assert m.theta2_rad[2] == pytest.approx(math.radians(4.0))
    assert m.torque_nm[4] == 40.0
    assert m.tip_deflection_m[2] == pytest.approx(1e-3)
    assert m.release_time_s == pytest.approx(5.5e-3)


def test_a_record_below_500_hz_warns(tmp_path):
    rows = "\n".join(f"{k * 0.004},{1.57},{0.0},{1.0}" for k in range(20))
    path = tmp_path / "slow.csv"
    path.write_text(f"t [s],theta1 [rad],theta2 [rad],torque [N m]\n{rows}\n")
    with pytest.warns(LowSampleRateWarning, match="250 Hz"):
        m = read_measured_csv(path)
    assert m.sample_hz == pytest.approx(250.0)


GOOD_HEADER = "t [s],theta1 [rad],theta2 [rad],torque [N m]"


def _rows(n=12, start=0):
    return [f"{k * 0.001},1.5,0.1,10" for k in range(start, start + n)]


@pytest.mark.parametrize("lines, where, what", [
    (["t [s],theta1 [rad],theta2 [rad],force [N]"] + _rows(), "line 1, column 'force [N]'", "unknown column"),
    (["t [s],theta1,theta2 [rad],torque [N m]"] + _rows(), "line 1, column 'theta1'", "unit in brackets"),
    (["t [min],theta1 [rad],theta2 [rad],torque [N m]"] + _rows(), "line 1, column 't [min]'", "unknown unit"),
    (["t [s],theta1 [rad],theta2 [rad]"] + [r.rsplit(",", 1)[0] for r in _rows()], "line 1", "no torque column"),
    (["t [s],theta1 [rad],theta1 [deg],theta2 [rad],torque [N m]"], "line 1, column 'theta1 [deg]'", "second"),
    ([GOOD_HEADER] + _rows(5) + ["0.005,1.5,x,10"] + _rows(6, 6), "line 7, column 'theta2 [rad]'", "not a finite"),
    ([GOOD_HEADER] + _rows(5) + ["0.003,1.5,0.1,10"] + _rows(6, 6), "line 7, column 't [s]'", "increase strictly"),
    ([GOOD_HEADER] + _rows(4) + ["0.004,1.5,0.1"] + _rows(7, 5), "line 6", "3 values where the header has 4"),
    ([GOOD_HEADER] + _rows(5), None, "5 data row(s)"),
    (["# release_time = 0.1", GOOD_HEADER] + _rows(), "line 1", "needs its unit"),
    (["# release_time [s] = 0.5", GOOD_HEADER] + _rows(), "line 1", "after the record's end"),
    (["# release_time [s] = soon", GOOD_HEADER] + _rows(), "line 1", "not a time"),
    (["# only comments"], None, "no header row"),
])
def test_bad_files_name_the_line_and_the_column(tmp_path, lines, where, what):
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SwingFileError) as err:
        read_measured_csv(path)
    text = str(err.value)
    assert text.startswith(str(path)), text
    assert what in text, text
    if where is not None:
        assert where in text, text


# --- the command line ---------------------------------------------------------------------------
def _run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_identify_json_and_plot(tmp_path, capsys):
    path = tmp_path / "swing.csv"
    write_measured_csv(measured("A: EI 86.4, stiffened"), path)
    figure = tmp_path / "fit.png"
    code, out, err = _run(capsys, "identify", "--measured", str(path), "--fit", "ei,head_mass,torque_gain",
                          "--json", "--plot", str(figure))
    assert code == 0, err
    rep = json.loads(out)
    for key in ("ei_nm2", "head_mass_kg", "torque_gain", "uncertainty", "correlation", "residual_rms", "status",
                "message"):
        assert key in rep, key
    for key in KEYS:
        assert key in rep["uncertainty"] and rep["status"][key] == "ok"
    assert set(rep["residual_rms"]) == {"theta1_rad", "theta2_rad", "tip_deflection_m"}
    assert rep["correlation"]["ei_nm2"]["ei_nm2"] == 1.0
    assert rep["ei_nm2"] == pytest.approx(86.4, rel=1e-3)
    assert figure.stat().st_size > 10_000


def test_cli_identify_table_with_a_club_guess(tmp_path, capsys):
    path = tmp_path / "swing.csv"
    write_measured_csv(measured("A: EI 86.4, stiffened"), path)
    code, out, err = _run(capsys, "identify", "--measured", str(path), "--ei", "86.4", "--head-mass", "0.21",
                          "--fit", "torque_gain")
    assert code == 0, err
    assert "torque gain" in out and "(not fitted)" in out and "ok" in out
    assert "1.06" in out


@pytest.mark.parametrize("argv, what", [
    (["--fit", "ei,stiffness"], "--fit ei,stiffness: unknown parameter 'stiffness'"),
    (["--fit", "head_mass,ic"], "head_mass or ic, not both"),
    (["--shaft-model", "exact"], "--shaft-model exact"),
    (["--ei", "-5"], "--ei = -5.0 is out of range"),
])
def test_cli_identify_bad_flags_are_one_line_errors(tmp_path, capsys, argv, what):
    path = tmp_path / "swing.csv"
    write_measured_csv(measured("A: EI 86.4, stiffened"), path)
    code, out, err = _run(capsys, "identify", "--measured", str(path), *argv)
    assert code == 2
    assert what in err and err.count("\n") == 1, err


def test_cli_identify_bad_files_are_one_line_errors(tmp_path, capsys):
    code, _, err = _run(capsys, "identify", "--measured", str(tmp_path / "missing.csv"))
    assert code == 2 and "no such file" in err and err.count("\n") == 1
    bad = tmp_path / "bad.csv"
    bad.write_text(GOOD_HEADER + "\n" + "\n".join(_rows(5)) + "\n0.005,1.5,oops,10\n" + "\n".join(_rows(6, 6)) + "\n")
    code, _, err = _run(capsys, "identify", "--measured", str(bad))
    assert code == 2 and "line 7, column 'theta2 [rad]'" in err and err.count("\n") == 1
    code, _, err = _run(capsys, "identify", "--measured", str(bad), "--plot", str(tmp_path / "no" / "fit.png"))
    assert code == 2 and "does not exist" in err


def test_a_two_step_swing_identifies_the_club_as_a_trapezoid_does():
    """Identification takes any logged torque: a swing of a family's two-step torque (on the
    virtual robot, which swings any torque shape) gives the hidden EI, head mass and gain
    within three standard uncertainties, as the trapezoid swings do."""
    from flexswing.core.torque import TwoStepFamily

    truth, gain = Club(shaft_ei_nm2=86.4, head_mass_kg=0.21), 1.06
    torque = TwoStepFamily().build(90.0, 30.0, 0.12, 0.30, 1e-3)
    robot = VirtualRobot(club=truth, torque_gain=gain, angle_noise_rad=ANGLE_NOISE_RAD,
                         deflection_noise_m=TIP_NOISE_M, seed=4)
    m = robot.measure(torque)
    assert m.torque_nm[np.searchsorted(m.time_s, 0.05)] == 90.0    # logged as commanded, not as applied
    rep = identify(m, Club()).summary()
    values = {"ei_nm2": truth.shaft_ei_nm2, "head_mass_kg": truth.head_mass_kg, "torque_gain": gain}
    for key in KEYS:
        assert rep["status"][key] == Status.OK, rep["message"]
        assert abs(rep[key] - values[key]) <= 3.0 * rep["uncertainty"][key], (key, rep[key], values[key])
