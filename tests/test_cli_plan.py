"""`flexswing plan`: the planner through the command line."""

import json
import math

import pytest

import flexswing as fs
from flexswing.cli.main import main
from flexswing.cli.plan import parse_speeds


def run(capsys, *argv):
    code = main(["plan", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_json_has_the_documented_keys_and_matches_the_api(capsys):
    code, out, err = run(capsys, "--head-speed", "38", "--ei", "100", "--json")
    assert code == 0, err
    obj = json.loads(out)
    for key in ("status", "tmax_nm", "tu_s", "te_s", "head_speed_mps", "theta_im_rad", "e_hv_percent",
                "method", "simulations"):
        assert key in obj
    direct = fs.plan(fs.Club(shaft_ei_nm2=100.0), 38.0)
    assert obj["tmax_nm"] == direct.tmax_nm and obj["tu_s"] == direct.tu_s
    assert abs(obj["e_hv_percent"]) <= 0.05
    assert obj["method"] == "exact"
    # the planned swing's delivery at impact (issue 26, item 1), as the swing's own summary gives it
    delivery = json.loads(json.dumps(direct.swing.delivery.summary()))
    assert {k: obj[k] for k in delivery} == delivery
    assert delivery["lead_deflection_mm"] is not None and delivery["release_to_impact_s"] > 0


def test_plan_series_prints_a_table_and_a_json_list(capsys):
    code, out, _ = run(capsys, "--head-speed", "33:42:3", "--ei", "100", "--method", "paper")
    assert code == 0
    rows = [line for line in out.splitlines() if line.strip().startswith(("33.00", "36.00", "39.00", "42.00"))]
    assert len(rows) == 4
    code, out, _ = run(capsys, "--head-speed", "33:42:3", "--ei", "100", "--method", "paper", "--json")
    objs = json.loads(out)
    assert [o["commanded_speed_mps"] for o in objs] == [33.0, 36.0, 39.0, 42.0]
    assert all(o["method"] == "paper" and o["simulations"] == 5 for o in objs)


def test_plan_by_ic_solves_the_head_mass(capsys):
    code, out, _ = run(capsys, "--head-speed", "35", "--ic", "0.227", "--ei", "70", "--json")
    assert code == 0
    assert json.loads(out)["club_moment_of_inertia_kgm2"] == pytest.approx(0.227, rel=1e-12)


def test_out_of_reach_speed_names_the_range_and_exits_1(capsys):
    code, out, err = run(capsys, "--head-speed", "120")
    assert code == 1 and out == ""
    assert "out of reach" in err and "reaches Hv" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv, flag", [
    (["--head-speed", "-3"], "--head-speed"),
    (["--head-speed", "fast"], "--head-speed"),
    (["--head-speed", "40:30:1"], "--head-speed"),
    (["--head-speed", "35", "--ic", "0.001"], "--ic"),
    (["--head-speed", "35", "--tmax-max", "-1"], "--tmax-max"),
    (["--head-speed", "35", "--method", "newton"], "--method"),
    (["--head-speed", "35", "--cor", "1.5"], "--cor"),
    (["--head-speed", "35", "--cor", "x"], "--cor"),
])
def test_bad_plan_input_exits_2_naming_the_flag(capsys, argv, flag):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert flag in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_parse_speeds():
    assert parse_speeds("33:42:1") == [float(v) for v in range(33, 43)]
    assert parse_speeds("35") == [35.0]
    assert parse_speeds("33:34:0.5") == [33.0, 33.5, 34.0]
    assert all(math.isfinite(v) for v in parse_speeds("1:2:0.1"))


def test_plan_takes_the_model_flags(capsys):
    """--shaft-model, --modes, --initial-shaft, --head-inertia, --damping-ratio reach the plan
    (the planner had none of them); a default step too large for 6 modes is chosen and said."""
    code, out, err = run(capsys, "--head-speed", "38", "--ei", "100", "--json", "--shaft-model", "linear",
                         "--modes", "3", "--initial-shaft", "straight", "--head-inertia", "2e-4")
    assert code == 0, err
    data = json.loads(out)
    assert data["shaft_model"] == "linear" and data["status"] == "ok"
    p = fs.plan(fs.Club(shaft_ei_nm2=100.0, head_inertia_kgm2=2e-4), 38.0,
                options=fs.SimulationOptions(shaft_model="linear", n_modes=3, initial_shaft="straight"))
    assert data["tmax_nm"] == p.tmax_nm and data["tu_s"] == p.tu_s
    code, out, err = run(capsys, "--head-speed", "38", "--ei", "100", "--modes", "6")
    assert code == 0, err
    assert "dt = 0.00029 s was used" in out
    code, out, err = run(capsys, "--head-speed", "38", "--modes", "0")
    assert code == 2 and "--modes 0" in err


def test_plan_writes_the_planned_swing(capsys, tmp_path):
    """Issue 10: plan --csv / --out-json write the planned swing (with its histories) and the plan."""
    import csv as _csv
    import json as _json

    from flexswing.cli.main import main

    code = main(["plan", "--head-speed", "38", "--ei", "100", "--csv", str(tmp_path / "p.csv"),
                 "--out-json", str(tmp_path / "p.json")])
    assert code == 0, capsys.readouterr().err
    data = _json.loads((tmp_path / "p.json").read_text())
    assert data["swing"]["head_speed_mps"] == pytest.approx(data["plan"]["head_speed_mps"], rel=1e-12)
    rows = list(_csv.reader(open(tmp_path / "p.csv")))
    assert rows[0][0] == "time [s]" and "head_speed [m/s]" in rows[0] and len(rows) > 100
    assert main(["plan", "--head-speed", "35:37:1", "--csv", str(tmp_path / "q.csv")]) == 2


def test_plan_json_has_the_ball_speed_of_its_hv_and_cor(capsys):
    """plan --json's ball_speed_mps (issue 24, item 3): the collinear impact at the plan's Hv; --cor changes
    it and not the plan."""
    from flexswing.core.impact import ball_speed_mps

    code, out, err = run(capsys, "--head-speed", "38", "--ei", "100", "--json")
    assert code == 0, err
    base = json.loads(out)
    assert base["ball_speed_mps"] == ball_speed_mps(base["head_speed_mps"], 0.2, 0.83)
    code, out, err = run(capsys, "--head-speed", "38", "--ei", "100", "--json", "--cor", "0.78")
    assert code == 0, err
    other = json.loads(out)
    assert (other["tmax_nm"], other["tu_s"], other["head_speed_mps"]) == (base["tmax_nm"], base["tu_s"],
                                                                         base["head_speed_mps"])
    assert other["ball_speed_mps"] == ball_speed_mps(base["head_speed_mps"], 0.2, 0.78)


# --- the two-step torque (issue 24, item 1) -------------------------------------------------------------------
def test_two_step_plan_json_names_every_parameter_and_simulate_swings_it(capsys):
    code, out, err = run(capsys, "--torque", "two-step", "--head-speed", "40", "--json", "--no-progress")
    assert code == 0, err
    obj = json.loads(out)
    for key in ("t1_nm", "t2_nm", "switch_s", "tu_s", "ramp_s", "objective", "objective_value", "efficiency",
                "status", "simulations", "head_speed_mps", "theta_im_rad", "optimisation"):
        assert key in obj, key
    assert obj["status"] == "ok" and obj["objective"] == "efficiency" and obj["ramp_s"] == 0.001
    assert abs(obj["e_hv_percent"]) <= 0.05 and abs(obj["theta_im_error_rad"]) <= 1e-4
    code = main(["simulate", "--json", "--torque", "two-step", *(f"--{flag}={obj[key]!r}" for flag, key in (
        ("t1", "t1_nm"), ("t2", "t2_nm"), ("switch", "switch_s"), ("tu", "tu_s"), ("ramp", "ramp_s")))])
    swung = json.loads(capsys.readouterr().out)
    assert code == 0
    assert swung["head_speed_mps"] == pytest.approx(obj["head_speed_mps"], rel=1e-9)
    assert swung["efficiency"] == pytest.approx(obj["efficiency"], rel=1e-9)
    # the trapezoid's plan reports its efficiency too
    code, out, err = run(capsys, "--head-speed", "40", "--json", "--no-progress")
    assert code == 0 and 0.0 < json.loads(out)["efficiency"] <= obj["efficiency"]


def test_two_step_plan_table_and_objective(capsys):
    code, out, err = run(capsys, "--torque", "two-step", "--head-speed", "40", "--objective", "min-peak-torque",
                         "--ramp", "0.002", "--no-progress")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[1].split() == ["Hvs", "status", "t1", "t2", "switch", "tu", "ramp", "Hv", "e_hv", "theta_im",
                                "efficiency", "swings"]
    assert lines[3].split()[:2] == ["40.00", "ok"] and lines[3].split()[6] == "2.00"
    assert any(line.startswith("min-peak-torque: ") and "with t1 = t2; the trapezoid plan (Tmax" in line
               for line in lines)


@pytest.mark.parametrize("argv, words", [
    (("--head-speed", "40", "--objective", "efficiency"), "--objective efficiency goes with --torque two-step"),
    (("--head-speed", "40", "--ramp", "0.01"), "--ramp belongs to --torque two-step"),
    (("--head-speed", "40", "--torque", "two-step", "--te", "0.1"), "--te belongs to --torque trapezoid: "
                                                                    "--torque two-step takes --ramp"),
    (("--head-speed", "40", "--torque", "two-step", "--method", "paper"), "--method paper is the trapezoid's"),
    (("--head-speed", "40", "--torque", "two-step", "--ramp", "1"), "--ramp = 1.0 is out of range: allowed [1e-06, 0.1]"),
])
def test_two_step_plan_bad_input_is_one_line_exit_2(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2 and words in err and err.count("\n") == 1 and "Traceback" not in err


def test_two_step_plan_out_of_reach_names_the_range(capsys):
    code, out, err = run(capsys, "--torque", "two-step", "--head-speed", "140", "--no-progress")
    assert code == 1 and "cannot plan" in err and "it reaches Hv" in err and err.count("\n") == 1
