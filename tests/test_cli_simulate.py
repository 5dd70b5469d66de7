"""flexswing.cli.simulate: ``flexswing simulate``'s flags reach the specs, its output equals the Python API.

Moved unchanged from tests/test_cli.py (``simulate`` is now cli/simulate.py).
"""

from __future__ import annotations

import csv
import json
import math

import pytest

import flexswing
from flexswing import Club, ReleaseAtTime, SimulationOptions, TrapezoidTorque
from flexswing.cli.main import main


SUMMARY_KEYS = {"status", "message", "method", "head_speed_mps", "ball_speed_mps", "release_time_s", "impact_time_s",
                "theta_im_rad", "theta_im_time_s", "head_position_m", "natural_frequencies_hz",
                "natural_frequencies_cpm", "inputs"}


def run_json(capsys, *argv) -> dict:
    code = main(["simulate", "--json", *argv])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)  # exactly one JSON object on stdout


def same_as_api(data: dict, result) -> None:
    expected = json.loads(json.dumps(result.summary()))
    for key in ("status", "head_speed_mps", "ball_speed_mps", "release_time_s", "impact_time_s", "theta_im_rad",
                "head_position_m", "natural_frequencies_hz"):
        assert data[key] == expected[key], key


def test_default_json_equals_a_direct_simulate_call(capsys):
    data = run_json(capsys)
    assert SUMMARY_KEYS <= set(data)
    assert data["status"] == "impact"
    same_as_api(data, flexswing.simulate())
    assert data["inputs"]["club"]["shaft_ei_nm2"] == Club().shaft_ei_nm2
    assert data["inputs"]["torque"] == {"tmax_nm": 100.0, "tu_s": 0.116, "te_s": 0.05}


DELIVERY_JSON_KEYS = ("lead_deflection_mm", "shaft_loft_change_deg", "kick_speed_mps", "max_lag_mm", "max_lag_time_s",
                      "release_to_impact_s")   # issue 26, item 1: a contract


def test_json_has_the_delivery_at_impact(capsys):
    data = run_json(capsys, "--shaft-model", "linear")
    r = flexswing.simulate(options=SimulationOptions(shaft_model="linear"))
    row = r.impact_row()
    assert set(DELIVERY_JSON_KEYS) <= set(data)
    assert data["lead_deflection_mm"] == pytest.approx(1e3 * row["tip_deflection_m"], rel=1e-12)
    assert data["shaft_loft_change_deg"] == pytest.approx(math.degrees(row["tip_slope_rad"]), rel=1e-12)
    assert data["kick_speed_mps"] == pytest.approx(row["tip_deflection_rate_mps"], rel=1e-12)
    assert data["max_lag_mm"] > 0 and 0 < data["max_lag_time_s"] <= data["release_time_s"]
    assert data["release_to_impact_s"] == pytest.approx(data["impact_time_s"] - data["release_time_s"], rel=1e-12)


def test_flags_reach_the_specs(capsys):
    argv = ["--ei", "95", "--shaft-mass", "0.1", "--head-mass", "0.22", "--tmax", "120", "--tu", "0.2",
            "--te", "0.06", "--release", "0.15", "--modes", "1", "--dt", "5e-4", "--end-time", "1.2",
            "--initial-shaft", "straight"]
    data = run_json(capsys, *argv)
    result = flexswing.simulate(
        club=Club(shaft_ei_nm2=95, shaft_mass_kg=0.1, head_mass_kg=0.22),
        torque=TrapezoidTorque(tmax_nm=120, tu_s=0.2, te_s=0.06), release=ReleaseAtTime(0.15),
        options=SimulationOptions(n_modes=1, dt_s=5e-4, end_time_s=1.2, initial_shaft="straight"))
    same_as_api(data, result)
    assert data["release_time_s"] == pytest.approx(0.15, abs=1e-12)
    assert data["inputs"]["options"]["n_modes"] == 1
    assert data["inputs"]["options"]["initial_shaft"] == "straight"


@pytest.mark.parametrize("text, rule", [("zero", "ReleaseAtZeroCrossing"), ("zero-head", "ReleaseAtZeroCrossing"),
                                        ("never", "NeverRelease"), ("0.14", "ReleaseAtTime")])
def test_release_rules(capsys, text, rule):
    data = run_json(capsys, "--release", text)
    assert data["inputs"]["release"]["rule"] == rule
    same_as_api(data, flexswing.simulate(release=flexswing.core.specs.release_from_text(text)))


def test_rigid_with_a_fixed_release_is_modes_zero(capsys):
    rigid = run_json(capsys, "--rigid", "--release", "0.14")
    modes0 = run_json(capsys, "--modes", "0", "--release", "0.14")
    assert rigid == modes0
    assert rigid["natural_frequencies_hz"] == []
    same_as_api(rigid, flexswing.simulate(release=ReleaseAtTime(0.14), options=SimulationOptions(n_modes=0)))


def test_ic_gives_the_club_by_its_moment_of_inertia(capsys):
    data = run_json(capsys, "--ic", "0.25", "--ei", "90")
    assert data["inputs"]["club_moment_of_inertia_kgm2"] == pytest.approx(0.25, rel=1e-12)
    same_as_api(data, flexswing.simulate(club=Club.from_moment_of_inertia(0.25, shaft_ei_nm2=90.0)))


def test_adaptive_method(capsys):
    data = run_json(capsys, "--method", "adaptive")
    assert data["method"] == "adaptive"
    # The default (stiffened) model at RK4 1 ms is 0.11 % below DOP853 (its free phase is
    # stiffer than the linear model's, 0.02 %); 2e-3 asserted.
    assert data["head_speed_mps"] == pytest.approx(flexswing.simulate().head_speed_mps, rel=2e-3)


def test_table_output(capsys):
    assert main(["simulate"]) == 0
    out = capsys.readouterr().out
    r = flexswing.simulate()
    for label in ("status", "message", "release time", "impact time", "head speed Hv", "ball speed", "theta_im",
                  "head position", "natural frequencies", "club Ic"):
        assert label in out
    assert f"{r.head_speed_mps:.3f} m/s" in out
    assert f"{r.ball_speed_mps:.3f} m/s (collinear impact, e 0.83, ball 45.93 g)" in out
    assert f"{r.release_time_s * 1e3:.2f} ms" in out
    assert f"{r.theta_im_rad:.4f} rad = {math.degrees(r.theta_im_rad):.2f} deg" in out
    assert "cpm" in out and "Hz" in out


def test_csv_and_json_files(tmp_path, capsys):
    csv_path, json_path = tmp_path / "h.csv", tmp_path / "s.json"
    assert main(["simulate", "--csv", str(csv_path), "--out-json", str(json_path)]) == 0
    assert str(csv_path) in capsys.readouterr().out
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[0] == "time [s]"        # one convention: "name [unit]", as every CSV of the package
    assert "theta1 [rad]" in header and "head_speed [m/s]" in header and "torque [N m]" in header
    r = flexswing.simulate()
    assert len(rows) - 1 == r.time_s.shape[0] + 1      # every step and a row at the impact instant
    assert all(len(row) == len(header) for row in rows)
    times = [row[0] for row in rows[1:]]
    assert f"{r.impact_time_s:.12g}" in times and "0.009" in times   # no float noise (0.009000000000000001)
    saved = json.loads(json_path.read_text())
    assert saved["head_speed_mps"] == r.head_speed_mps


def test_json_flag_prints_only_json_even_with_files(tmp_path, capsys):
    assert main(["simulate", "--json", "--csv", str(tmp_path / "h.csv")]) == 0
    json.loads(capsys.readouterr().out)
    assert (tmp_path / "h.csv").exists()


def test_shaft_model_flag_and_validity_fields(capsys):
    """--shaft-model picks the model (default stiffened); the JSON carries the validity fields."""
    default = run_json(capsys)
    linear = run_json(capsys, "--shaft-model", "linear")
    assert default["shaft_model"] == "stiffened" and linear["shaft_model"] == "linear"
    same_as_api(linear, flexswing.simulate(options=flexswing.SimulationOptions(shaft_model="linear")))
    same_as_api(default, flexswing.simulate())
    for key in ("max_tip_deflection_m", "max_tip_deflection_fraction", "max_tip_slope_rad", "warnings"):
        assert key in default
    assert default["warnings"] and isinstance(default["warnings"][0], str)
    assert main(["simulate"]) == 0
    table = capsys.readouterr().out
    assert "stiffened shaft model" in table and table.count("\nwarning ") == len(default["warnings"])


def test_club_and_model_flags_reach_the_specs(capsys):
    data = run_json(capsys, "--head-inertia", "3e-4", "--damping-ratio", "0.02", "--shaft-model", "linear")
    assert data["inputs"]["club"]["head_inertia_kgm2"] == 3e-4
    assert data["inputs"]["options"]["damping_ratio"] == 0.02
    expected = flexswing.simulate(club=flexswing.Club(head_inertia_kgm2=3e-4),
                                  options=flexswing.SimulationOptions(shaft_model="linear", damping_ratio=0.02))
    same_as_api(data, expected)



def test_cor_sets_the_ball_speed_only(capsys):
    base = run_json(capsys)
    data = run_json(capsys, "--cor", "0.7")
    assert data["inputs"]["options"]["cor"] == 0.7 and base["inputs"]["options"]["cor"] == 0.83
    assert data["head_speed_mps"] == base["head_speed_mps"]
    assert data["ball_speed_mps"] == pytest.approx(base["ball_speed_mps"] * 1.7 / 1.83, rel=1e-12)


@pytest.mark.parametrize("value, words", [("1.2", "--cor = 1.2 is out of range: allowed [0, 1]"),
                                          ("-0.1", "--cor = -0.1 is out of range: allowed [0, 1]"),
                                          ("abc", "--cor = 'abc' is not a number")])
def test_a_bad_cor_is_one_line_naming_the_flag(capsys, value, words):
    assert main(["simulate", "--cor", value]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and "\n" not in err and "Traceback" not in err


# --- the two-step torque (issue 24, item 1) -------------------------------------------------------------------
TWO_STEP_FLAGS = ("--torque", "two-step", "--t1", "120", "--t2", "80", "--switch", "0.06", "--tu", "0.12")


def test_two_step_flags_swing_the_family_torque(capsys):
    data = run_json(capsys, *TWO_STEP_FLAGS)
    api = flexswing.simulate(torque=flexswing.TorqueProfile.two_step(120.0, 80.0, 0.06, 0.12, 0.001))
    same_as_api(data, api)
    assert data["efficiency"] == api.efficiency and data["inputs"]["torque"]["shape"] == "profile"
    # a parameter not given takes the family's default (TwoStepFamily's Parameter defaults)
    defaults = run_json(capsys, "--torque", "two-step")
    family = flexswing.TwoStepFamily()
    same_as_api(defaults, flexswing.simulate(torque=family.build(*(p.sweep_default for p in family.parameters))))
    main(["simulate", *TWO_STEP_FLAGS])
    out = capsys.readouterr().out
    assert "two steps: t1 120 N m until 60 ms, t2 80 N m until 120 ms, ramps 1 ms" in out
    assert f"efficiency           {api.efficiency:.4f} (the head's kinetic energy at impact" in out


@pytest.mark.parametrize("argv, words", [
    (("--t1", "120"), "--t1 belongs to --torque two-step: --torque trapezoid takes --tmax, --tu, --te"),
    (("--torque", "two-step", "--tmax", "120"), "--tmax belongs to --torque trapezoid: --torque two-step takes --t1"),
    (("--torque", "two-step", "--te", "0.05"), "--te belongs to --torque trapezoid"),
    (("--torque", "two-step", "--switch", "0.2"), "--tu = 0.116 (the default) is out of range: allowed [0.201, 20] s "
                                                  "(after --switch and its ramp)"),
    (("--torque", "two-step", "--ramp", "0"), "--ramp = 0.0 is out of range"),
    (("--torque", "two-step", "--t2", "x"), "--t2 = 'x' is not a number"),
    (("--torque", "two-step", "--tu", "116"), "116 looks like milliseconds"),
])
def test_a_torque_flag_of_another_family_or_a_bad_value_is_one_line(capsys, argv, words):
    assert main(["simulate", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and "\n" not in err and "Traceback" not in err


@pytest.mark.slow
@pytest.mark.exact
def test_a_two_step_swing_on_the_exact_engine_balances_its_energy(capsys, tmp_path):
    """One short exact swing (a strong two-step: impact at some 0.2 s): its efficiency is the head's kinetic energy
    over the work, and the work is the engine's kinetic + gravity + strain energy change (its balance, 1e-3)."""
    pytest.importorskip("exudyn")
    path = tmp_path / "exact.csv"
    data = run_json(capsys, "--torque", "two-step", "--t1", "200", "--t2", "150", "--switch", "0.05", "--tu", "0.1",
                    "--shaft-model", "exact", "--csv", str(path))
    assert data["status"] == "impact" and data["shaft_model"] == "exact"
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    at_impact = min(rows, key=lambda r: abs(float(r["time [s]"]) - data["impact_time_s"]))
    assert float(at_impact["time [s]"]) == pytest.approx(data["impact_time_s"], abs=1e-9)
    work = float(at_impact["work [J]"])
    change = sum(float(at_impact[k]) - float(rows[0][k]) for k in ("kinetic_energy [J]", "gravity_energy [J]",
                                                                   "strain_energy [J]"))
    assert change == pytest.approx(work, rel=1e-3)
    head_mass = data["inputs"]["club"]["head_mass_kg"]
    assert data["efficiency"] == pytest.approx(0.5 * head_mass * data["head_speed_mps"] ** 2 / work, rel=1e-9)
