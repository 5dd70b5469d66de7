"""``--swinger NAME|FILE`` on simulate, plan, compare, sweep and the pictures' swings (flexswing.cli.common's
swinger helpers): the swinger's links are the robot, its peak torque bounds the torque and the planner, its
block is in the JSON and its line in the text, and a bad --swinger is one line, exit 2."""

from __future__ import annotations

import dataclasses
import json

import pandas as pd
import pytest

import flexswing as fs
from flexswing.cli.common import CliError, OneLineErrorParser
from flexswing.cli.main import main
from flexswing.clubs.swingerfiles import read_swinger_preset

SLOW, AVERAGE = read_swinger_preset("slow"), read_swinger_preset("average")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(capsys, *argv) -> str:
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


# --- simulate -------------------------------------------------------------------------------------------------
def test_simulate_swings_with_the_swingers_links_holding_the_club(capsys):
    code, out, err = run(capsys, "simulate", "--swinger", "average", "--club", "driver-R", "--tmax", 60, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["swinger"] == json.loads(json.dumps(AVERAGE.to_dict()))
    choice = fs.clubs.entries.club_from_entries(fs.clubs.files.read_preset("driver-R"), AVERAGE.robot)
    direct = fs.simulate(club=choice.club, torque=fs.TrapezoidTorque(60.0), robot=AVERAGE.robot)
    assert obj["head_speed_mps"] == pytest.approx(direct.head_speed_mps, rel=1e-12)
    # a robot flag on top of the swinger's links: that link changed, the others the swinger's
    code, out, _ = run(capsys, "simulate", "--swinger", "average", "--tmax", 60, "--arm-length", 0.65)
    assert code == 0
    assert "swinger: average (golfer), peak torque 112 N m" in out and "arm 0.65 m, 7.04 kg" in out


def test_simulate_without_a_swinger_says_none(capsys):
    code, out, _ = run(capsys, "simulate", "--tmax", 60)
    assert code == 0 and "swinger" not in out
    code, out, _ = run(capsys, "simulate", "--tmax", 60, "--json")
    assert "swinger" not in json.loads(out)


@pytest.mark.parametrize("argv, words", [
    ((), "--tmax = 100 N m (the default) is above swinger slow's peak torque, 64 N m: --tmax (--t1, --t2"),
    (("--tmax", 64.5), "--tmax = 64.5 N m is above swinger slow's peak torque, 64 N m"),
    (("--torque", "two-step", "--t1", 50), "--t2 = 100 N m (the default) is above swinger slow's peak torque"),
    (("--torque", "two-step", "--t1", 70, "--t2", 40), "--t1 = 70 N m is above"),
])
def test_simulate_refuses_a_torque_above_the_peak(capsys, argv, words):
    assert words in one_line_error(capsys, "simulate", "--swinger", "slow", *argv)


def test_simulate_swings_at_the_peak(capsys):
    code, _, err = run(capsys, "simulate", "--swinger", "slow", "--tmax", 64, "--json")
    assert code == 0, err


# --- bad --swinger ---------------------------------------------------------------------------------------------
def test_a_bad_swinger_is_one_line(capsys, tmp_path):
    assert "the presets are robot, slow, average, fast" in one_line_error(capsys, "simulate", "--swinger", "nosuch")
    missing = tmp_path / "missing.toml"
    assert f"--swinger {missing}: no such file" in one_line_error(capsys, "plan", "--head-speed", 40, "--swinger",
                                                                  missing)
    bad = tmp_path / "bad.toml"
    bad.write_text("peak_torque_nm = 'strong'\n", encoding="utf-8")
    err = one_line_error(capsys, "simulate", "--swinger", bad)
    assert str(bad) in err and "key 'peak_torque_nm'" in err
    assert "not a regular file" in one_line_error(capsys, "simulate", "--swinger", f"{tmp_path}/")


def test_a_swinger_file_drives_the_swing(capsys, tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text("name = 'mine'\npeak_torque_nm = 90\n[robot]\narm_length_m = 0.5\n", encoding="utf-8")
    code, out, err = run(capsys, "simulate", "--swinger", path, "--json")   # the default 100 N m: above 90
    assert code == 2 and "swinger mine's peak torque, 90 N m" in err
    code, out, err = run(capsys, "simulate", "--swinger", path, "--tmax", 90, "--json")
    assert code == 0, err
    assert json.loads(out)["swinger"]["robot"]["arm_length_m"] == 0.5


# --- plan ------------------------------------------------------------------------------------------------------
def test_plan_out_of_the_swingers_reach_names_the_range_it_gives(capsys):
    """slow's peak, 64 N m, bounds Tmax: the reachable top is its capacity with driver-R, near 35 m/s
    (docs/swingers.md), the posture curve's point at the peak itself."""
    code, out, err = run(capsys, "plan", "--swinger", "slow", "--head-speed", 45, "--club", "driver-R",
                         "--no-progress")
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1
    assert "out of reach" in err and "Tmax 20-64 N m" in err
    top = float(err.split("reaches Hv ")[1].split("-")[1].split(" ")[0])
    assert top == pytest.approx(35.0, abs=0.3)


def test_plan_within_the_swingers_peak(capsys):
    code, out, err = run(capsys, "plan", "--swinger", "average", "--head-speed", 40, "--club", "driver-R", "--json",
                         "--no-progress")
    assert code == 0, err
    obj = json.loads(out)
    assert obj["status"] == "ok" and obj["tmax_nm"] <= 112.0 and abs(obj["e_hv_percent"]) <= 0.05
    assert obj["te_s"] == AVERAGE.te_s and obj["swinger"]["name"] == "average"
    assert obj["family"]["bounds"]["tmax_nm"]["high"] == 112.0
    code, out, _ = run(capsys, "plan", "--swinger", "average", "--head-speed", 40, "--club", "driver-R",
                       "--no-progress")
    first = out.splitlines()[0]   # the swinger's own torque said, and that this plan is a trapezoid
    assert first.startswith("swinger: average (golfer), peak torque 112 N m, its torque two-step")
    assert first.endswith("planned here as a trapezoid (--torque two-step plans its family)")


def test_plan_two_step_within_the_peak(capsys):
    code, out, err = run(capsys, "plan", "--swinger", "slow", "--torque", "two-step", "--head-speed", 30, "--club",
                         "driver-R", "--json", "--no-progress")
    assert code == 0, err
    obj = json.loads(out)
    bounds = obj["family"]["bounds"]
    assert bounds["t1_nm"]["high"] == bounds["t2_nm"]["high"] == 64.0
    assert max(obj["t1_nm"], obj["t2_nm"]) <= 64.0 and obj["optimisation"]["trapezoid"]["tmax_nm"] <= 64.0


def test_plan_tmax_max_above_the_peak_is_refused(capsys):
    err = one_line_error(capsys, "plan", "--swinger", "slow", "--head-speed", 30, "--tmax-max", 100)
    assert "--tmax-max 100 is above swinger slow's peak torque, 64 N m" in err


# --- compare ---------------------------------------------------------------------------------------------------
def test_compare_plans_each_club_within_the_peak(capsys):
    code, out, err = run(capsys, "compare", "--swinger", "slow", "--club", "driver-R", "--head-speed", 34, "--json",
                         "--no-progress")
    assert code == 0, err
    (row,) = json.loads(out)
    assert row["status"] == "ok" and row["tmax [N m]"] <= 64.0 and row["hv [m/s]"] == pytest.approx(34.0, rel=5e-4)
    code, out, err = run(capsys, "compare", "--swinger", "slow", "--club", "driver-R", "--head-speed", 45,
                         "--no-progress")
    assert code == 1 and "swinger: slow (golfer)" in out and "Tmax 20-64 N m" in out


# --- sweep -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, words", [
    (("--grid", "tmax=20:100:10"), "--grid tmax=20:100:10 (up to 100 N m) is above swinger slow's peak torque"),
    (("--grid", "tu=0.1,0.2"), "tmax = 100 N m (the default) is above"),
    (("--grid", "tu=0.1,0.2", "--tmax", 70), "--tmax 70 N m is above"),
    (("--torque", "two-step", "--lhs", 4, "--range", "t1=10:50", "--range", "t2=10:90"),
     "--range t2=10:90 (up to 90 N m) is above"),
])
def test_sweep_refuses_torques_above_the_peak(capsys, tmp_path, argv, words):
    assert words in one_line_error(capsys, "sweep", "--swinger", "slow", *argv, "--out", tmp_path / "s")
    assert not (tmp_path / "s").exists()


def test_sweep_swings_with_the_swingers_links(capsys, tmp_path):
    code, _, err = run(capsys, "sweep", "--swinger", "slow", "--grid", "tmax=40,64", "--tu", 0.2, "--out",
                       tmp_path / "s", "--no-progress")
    assert code == 0, err
    df = pd.read_parquet(tmp_path / "s" / "results.parquet")
    direct = fs.simulate(torque=fs.TrapezoidTorque(64.0, 0.2), robot=SLOW.robot)
    assert df["head_speed_mps"].iloc[1] == pytest.approx(direct.head_speed_mps, rel=1e-9)


def test_a_catalog_is_planned_within_the_peak(capsys, tmp_path):
    catalog = tmp_path / "clubs.csv"
    catalog.write_text("name,club\nd,driver-R\n", encoding="utf-8")
    code, _, err = run(capsys, "sweep", "--swinger", "slow", "--catalog", catalog, "--head-speed", "30,45", "--out",
                       tmp_path / "c", "--no-progress")
    assert code == 0, err
    df = pd.read_parquet(tmp_path / "c" / "results.parquet")
    assert df["status"].tolist() == ["ok", "out_of_reach"] and df["tmax_nm"].iloc[0] <= 64.0
    assert "Tmax 20-64 N m" in df["message"].iloc[1]


# --- the pictures' swings (animate, view) ----------------------------------------------------------------------
def _swing_args(*argv):
    from flexswing.cli.swings import add_swing_arguments

    p = OneLineErrorParser(prog="flexswing test")
    add_swing_arguments(p)
    args = p.parse_args(["--no-progress", *map(str, argv)])
    args.prog = "flexswing test"
    return args


def test_the_pictures_swing_with_the_swinger():
    from flexswing.cli.swings import swings_from_args

    (shown,) = swings_from_args(_swing_args("--swinger", "slow", "--tmax", 60))
    assert shown.result.robot == SLOW.robot
    with pytest.raises(CliError, match="the default"):
        swings_from_args(_swing_args("--swinger", "slow"))
    (planned,) = swings_from_args(_swing_args("--swinger", "slow", "--club", "driver-R", "--head-speed", 30))
    assert planned.plan.tmax_nm <= 64.0 and planned.result.robot == SLOW.robot


def test_the_robot_flags_replace_the_swingers_links():
    from flexswing.cli.common import robot_from_args

    args = _swing_args("--swinger", "slow", "--grip-part-mass", 0.9)
    assert robot_from_args(args) == dataclasses.replace(SLOW.robot, grip_mass_kg=0.9)
