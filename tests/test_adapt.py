"""Correcting a plan from trial swings (flexswing.planning.adapt), against a VirtualRobot whose club and
motor differ from the model's: never against the model itself.

The corrections are run once per module (each is a few milliseconds of swings once the
model club is calibrated, about 1 s per club) and shared by the tests.
"""

import json
import math

import numpy as np
import pytest

import flexswing as fs
from flexswing.planning.adapt import HV_TOLERANCE, THETA_TOLERANCE_RAD, NextTrial, PlanCorrection, Trial, next_trial
from flexswing.cli.main import main
from flexswing.planning.planner import POSTURE_ANGLE_RAD, PlanBounds, PlanningError
from flexswing.lab.virtual_robot import VirtualRobot

# (model club, true club, true torque gain): the target, a 6 % gain and an 8 % EI error each way.
PAIRS = {
    "stiffer+hotter": (fs.Club(shaft_ei_nm2=100.0), fs.Club(shaft_ei_nm2=108.0), 1.06),
    "softer+weaker": (fs.Club(shaft_ei_nm2=80.0), fs.Club(shaft_ei_nm2=86.4), 0.94),
}
SPEEDS = (35.0, 40.0)
SEEDS = range(5)
HEADER = "tmax_nm,tu_s,head_speed_mps,theta_im_rad"


def lab(pair: str, seed: int, hv_noise: float = 0.002) -> VirtualRobot:
    _, true_club, gain = PAIRS[pair]
    return VirtualRobot(club=true_club, torque_gain=gain, hv_noise=hv_noise, theta_noise_rad=0.002, seed=seed)


def true_errors(robot: VirtualRobot, torque, speed: float) -> tuple[float, float]:
    """(Hv / Hvs - 1, theta_im - 3 pi/2) of the robot's true swing, without noise."""
    r = robot.true_swing(torque)
    return r.head_speed_mps / speed - 1.0, r.theta_im_rad - POSTURE_ANGLE_RAD


@pytest.fixture(scope="module")
def target_runs():
    """The issue's target: 0.2 % Hv and 0.002 rad noise, at most 4 trials; {(pair, speed, seed): (fix, robot)}."""
    runs = {}
    for pair, (model, _, _) in PAIRS.items():
        for speed in SPEEDS:
            for seed in SEEDS:
                robot = lab(pair, seed)
                runs[pair, speed, seed] = (fs.correct_plan(model, speed, robot.swing, max_trials=4), robot)
    return runs


# --- (a) the target ------------------------------------------------------------------
def test_true_swing_meets_the_command_within_four_trials(target_runs):
    for key, (fix, robot) in target_runs.items():
        e_hv, e_th = true_errors(robot, fix.torque, fix.commanded_speed_mps)
        assert len(fix.trials) <= 4, key
        assert abs(e_hv) <= 0.005 and abs(e_th) <= 0.01, (key, e_hv, e_th, fix.message)


def test_most_corrections_confirm_the_torque_within_four_trials(target_runs):
    converged = [fix.converged for fix, _ in target_runs.values()]
    assert sum(converged) >= 0.6 * len(converged)   # measured: 15 of 20 here, 87 % over 400 seeds
    for fix, _ in target_runs.values():
        if fix.converged:   # the kept torque is the last trial's, which measured within the tolerances
            last = fix.trials[-1]
            assert (fix.tmax_nm, fix.tu_s) == (last.tmax_nm, last.tu_s)
            e_hv, e_th = last.errors(fix.commanded_speed_mps)
            assert abs(e_hv) <= HV_TOLERANCE and abs(e_th) <= THETA_TOLERANCE_RAD


def test_the_first_trial_is_the_model_plan_and_misses_on_the_robot(target_runs):
    fix, robot = target_runs["stiffer+hotter", 40.0, 0]
    plan = fix.model_plan
    assert (fix.trials[0].tmax_nm, fix.trials[0].tu_s) == (plan.tmax_nm, plan.tu_s)
    assert abs(plan.e_hv_percent) <= 0.05                       # the model meets the command ...
    e_hv, e_th = true_errors(robot, plan.torque, 40.0)
    assert e_hv > 0.03 and abs(e_th) > 0.02                     # ... the robot does not
    assert len(fix.trials) >= 2


def test_trials_stay_inside_the_bounds_and_the_summary_is_json(target_runs):
    b = PlanBounds()
    for fix, _ in target_runs.values():
        for t in fix.trials:
            assert b.tmax_min_nm <= t.tmax_nm <= b.tmax_max_nm and max(b.tu_min_s, fix.te_s) <= t.tu_s <= b.tu_max_s
    fix = next(iter(target_runs.values()))[0]
    s = json.loads(json.dumps(fix.summary(), allow_nan=False))
    assert s["converged"] == fix.converged and len(s["trials"]) == len(fix.trials)
    keys = {"tmax_nm", "tu_s", "head_speed_mps", "theta_im_rad", "e_hv_percent", "theta_im_error_rad"}
    assert keys <= set(s["trials"][0])
    assert s["model_plan"]["tmax_nm"] == fix.model_plan.tmax_nm and s["swings"] == len(fix.trials)


def test_an_exact_model_needs_one_trial():
    model = fs.Club(shaft_ei_nm2=100.0)
    robot = VirtualRobot(club=model)   # no error, no noise
    fix = fs.correct_plan(model, 38.0, robot.swing)
    assert fix.converged and len(fix.trials) == 1 and fix.torque == fix.model_plan.torque


# --- (b) a noisier robot: 0.5 % Hv noise, repeats averaged ---------------------------------------
@pytest.fixture(scope="module")
def noisy_runs():
    model = PAIRS["stiffer+hotter"][0]
    out = {}
    for repeats in (1, 4):
        out[repeats] = []
        for seed in range(10):
            robot = lab("stiffer+hotter", seed, hv_noise=0.005)
            fix = fs.correct_plan(model, 38.0, robot.swing, max_trials=6, repeats=repeats)
            out[repeats].append((fix, true_errors(robot, fix.torque, 38.0)))
    return out


def test_repeats_tame_a_noisy_robot(noisy_runs, record_property):
    figures = {}
    for repeats, runs in noisy_runs.items():
        figures[repeats] = {
            "converged": sum(f.converged for f, _ in runs), "runs": len(runs),
            "mean_trials": float(np.mean([len(f.trials) for f, _ in runs])),
            "mean_swings": float(np.mean([f.swings for f, _ in runs])),
            "max_true_e_hv_percent": 100 * max(abs(e[0]) for _, e in runs),
            "max_true_theta_error_rad": max(abs(e[1]) for _, e in runs)}
        record_property(f"repeats_{repeats}", figures[repeats])
    with4 = figures[4]
    assert with4["converged"] >= 8                      # measured: 10 of 10, 3.4 trials of 4 swings
    assert all(f.swings == 4 * len(f.trials) for f, _ in noisy_runs[4])
    assert with4["max_true_e_hv_percent"] <= 0.75 and with4["max_true_theta_error_rad"] <= 0.01
    assert with4["max_true_e_hv_percent"] < figures[1]["max_true_e_hv_percent"]   # single swings do worse


# --- (c) next_trial replays correct_plan ------------------------------------------------------------
@pytest.mark.parametrize("key", [("stiffer+hotter", 35.0, 2), ("softer+weaker", 40.0, 3), ("softer+weaker", 35.0, 0)])
def test_next_trial_replays_each_step_of_correct_plan(target_runs, key):
    fix, _ = target_runs[key]
    model = PAIRS[key[0]][0]
    rows = [(t.tmax_nm, t.tu_s, t.head_speed_mps, t.theta_im_rad) for t in fix.trials]
    for k in range(len(rows)):
        step = next_trial(model, key[1], rows[:k])
        assert step.status == "next" and (step.torque.tmax_nm, step.torque.tu_s) == rows[k][:2]
    final = next_trial(model, key[1], rows)
    assert final.torque == fix.torque and final.converged == fix.converged


def test_repeated_rows_of_one_torque_are_averaged(target_runs):
    fix, _ = target_runs["stiffer+hotter", 40.0, 1]
    model = PAIRS["stiffer+hotter"][0]
    rows = [(t.tmax_nm, t.tu_s, t.head_speed_mps, t.theta_im_rad) for t in fix.trials[:2]]
    a, b, hv, th = rows[1]
    split = rows[:1] + [(a, b, hv + 0.05, th - 0.001), (a, b, hv - 0.05, th + 0.001)]
    merged, averaged = next_trial(model, 40.0, split), next_trial(model, 40.0, rows)
    assert len(merged.trials) == 2 and merged.trials[1].swings == 2
    assert merged.torque.tmax_nm == pytest.approx(averaged.torque.tmax_nm, rel=1e-9)
    assert merged.torque.tu_s == pytest.approx(averaged.torque.tu_s, rel=1e-9)


def test_a_lost_swing_halves_the_step_and_the_correction_goes_on():
    model = PAIRS["stiffer+hotter"][0]
    robot = lab("stiffer+hotter", 0)
    calls = []

    def measure(tmax_nm, tu_s):
        calls.append(1)
        return (math.nan, math.nan) if len(calls) == 2 else robot.swing(tmax_nm, tu_s)

    fix = fs.correct_plan(model, 38.0, measure, max_trials=6)
    assert math.isnan(fix.trials[1].head_speed_mps)
    assert fix.converged
    e_hv, e_th = true_errors(robot, fix.torque, 38.0)
    assert abs(e_hv) <= 0.005 and abs(e_th) <= 0.01


def test_steps_are_clipped_to_the_bounds():
    """A motor 20 % weak needs some 100 N m; with Tmax bounded at 90 N m the correction stays there and says so."""
    model = PAIRS["stiffer+hotter"][0]
    robot = VirtualRobot(club=model, torque_gain=0.8, hv_noise=0.002, theta_noise_rad=0.002)
    fix = fs.correct_plan(model, 38.0, robot.swing, max_trials=4, bounds=PlanBounds(tmax_max_nm=90.0))
    assert not fix.converged and max(t.tmax_nm for t in fix.trials) == 90.0 and fix.tmax_nm <= 90.0
    assert "not converged" in fix.message and "clipped to the bounds" in fix.message


def test_bad_arguments_are_spec_errors():
    model = PAIRS["stiffer+hotter"][0]
    with pytest.raises(fs.SpecError, match="max_trials"):
        fs.correct_plan(model, 38.0, lambda a, b: (38.0, POSTURE_ANGLE_RAD), max_trials=0)
    with pytest.raises(fs.SpecError, match="repeats"):
        fs.correct_plan(model, 38.0, lambda a, b: (38.0, POSTURE_ANGLE_RAD), repeats=True)
    with pytest.raises(fs.SpecError, match="measure"):
        fs.correct_plan(model, 38.0, "robot")
    with pytest.raises(fs.SpecError, match="Trial.tu_s"):
        Trial(80.0, -0.3, 38.0, 4.7)
    with pytest.raises(fs.SpecError, match="trial"):
        next_trial(model, 38.0, [(80.0, 0.3, 38.0)])
    with pytest.raises(PlanningError, match="finite"):
        fs.correct_plan(model, 38.0, lambda a, b: (math.nan, math.nan), max_trials=2)


# --- (d) the command line ---------------------------------------------------------------------
def run_plan(capsys, *argv):
    code = main(["plan", "--head-speed", "38", "--ei", "100", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def write_trials(path, rows):
    path.write_text(HEADER + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
    return str(path)


def test_cli_without_trials_yet_gives_the_model_plan(capsys, tmp_path):
    path = write_trials(tmp_path / "trials.csv", [])
    code, out, err = run_plan(capsys, "--trials", path, "--json")
    assert code == 0, err
    obj = json.loads(out)
    model = fs.plan(fs.Club(shaft_ei_nm2=100.0), 38.0)
    assert obj["status"] == "next" and obj["trials"] == []
    assert (obj["next_tmax_nm"], obj["next_tu_s"], obj["te_s"]) == (model.tmax_nm, model.tu_s, model.te_s)


def test_cli_prints_the_trials_and_the_next_torque(capsys, tmp_path):
    robot = lab("stiffer+hotter", 4)
    model = PAIRS["stiffer+hotter"][0]
    rows = []
    for _ in range(2):   # two trials done on the robot, as a lab would: ask, swing, record
        tq = next_trial(model, 38.0, rows).torque
        rows.append((tq.tmax_nm, tq.tu_s, *robot.swing(tq.tmax_nm, tq.tu_s)))
    path = write_trials(tmp_path / "trials.csv", rows)
    code, out, err = run_plan(capsys, "--trials", path, "--json")
    assert code == 0, err
    obj = json.loads(out)
    api = next_trial(model, 38.0, rows)
    assert obj["status"] == api.status == "next"
    assert (obj["next_tmax_nm"], obj["next_tu_s"]) == (api.torque.tmax_nm, api.torque.tu_s)
    assert len(obj["trials"]) == 2 and obj["trials"][0]["e_hv_percent"] > 3.0
    code, out, err = run_plan(capsys, "--trials", path)
    assert code == 0, err
    assert "model plan for 38 m/s" in out and f"Tmax {api.torque.tmax_nm:.3f} N m" in out
    assert "next trial:" in out and f"{api.torque.tu_s * 1e3:.3f} ms" in out
    assert len([line for line in out.splitlines() if line.strip().startswith(("1 ", "2 "))]) == 2


def test_cli_says_when_the_last_trial_met_the_command(capsys, tmp_path, target_runs):
    fix, _ = next((f, r) for (pair, _, _), (f, r) in target_runs.items() if pair == "stiffer+hotter" and f.converged)
    rows = [(t.tmax_nm, t.tu_s, t.head_speed_mps, t.theta_im_rad) for t in fix.trials]
    speed = fix.commanded_speed_mps
    path = write_trials(tmp_path / "trials.csv", rows)
    code = main(["plan", "--head-speed", f"{speed:g}", "--ei", "100", "--trials", path, "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    obj = json.loads(out)
    assert obj["status"] == "converged" and (obj["next_tmax_nm"], obj["next_tu_s"]) == (fix.tmax_nm, fix.tu_s)
    main(["plan", "--head-speed", f"{speed:g}", "--ei", "100", "--trials", path])
    assert "converged: trial" in capsys.readouterr().out


@pytest.mark.parametrize("text, where", [
    ("a,b,c,d\n", "line 1"),
    ("", "empty"),
    (HEADER + "\n80,0.33,fast,4.7\n", "line 2"),
    (HEADER + "\n80,0.33,38.1,4.7\n80,0.33,38.1\n", "line 3"),
    (HEADER + "\n80,0.33,38.1,nan\n", "line 2"),
    (HEADER + "\n-80,0.33,38.1,4.7\n", "line 2"),
])
def test_cli_bad_trials_file_is_one_line_error(capsys, tmp_path, text, where):
    path = tmp_path / "lab.csv"
    path.write_text(text)
    code, out, err = run_plan(capsys, "--trials", str(path))
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert str(path) in err and where in err


@pytest.mark.parametrize("row, needle", [
    ("80,327.934,38.1,4.7", "tu_s = 327.934 is out of range: allowed (0, 5] s; 327.934 looks like milliseconds: "
                            "0.327934 s?"),                      # a trials file in ms, not 'Trial.tu_s = 327.934'
    ("-80,0.33,38.1,4.7", "tmax_nm = -80.0 is out of range"),
    ("80,0.33,3000,4.7", "head_speed_mps = 3000.0 is out of range"),
])
def test_cli_a_bad_trial_names_the_files_column(capsys, tmp_path, row, needle):
    path = tmp_path / "lab.csv"
    path.write_text(HEADER + "\n" + row + "\n")
    code, out, err = run_plan(capsys, "--trials", str(path))
    assert code == 2 and needle in err and "Trial." not in err, err


def test_a_trial_in_milliseconds_says_so():
    with pytest.raises(fs.SpecError, match="looks like milliseconds: 0.3 s"):
        Trial(80.0, 300.0, 38.0, 4.7)


def test_cli_missing_trials_file_and_series_are_errors(capsys, tmp_path):
    missing = str(tmp_path / "nope.csv")
    code, out, err = run_plan(capsys, "--trials", missing)
    assert code == 2 and missing in err and len(err.strip().splitlines()) == 1
    code = main(["plan", "--head-speed", "35:38:1", "--trials", missing])
    out, err = capsys.readouterr()
    assert code == 2 and "one --head-speed" in err


def test_next_trial_without_trials_and_the_package_export():
    step = next_trial(PAIRS["stiffer+hotter"][0], 38.0)
    assert isinstance(step, NextTrial) and step.trials == () and not step.converged
    import flexswing.planning.adapt
    assert fs.correct_plan is flexswing.planning.adapt.correct_plan and "correct_plan" in fs.__all__
    assert PlanCorrection.__dataclass_params__.frozen


# --- a torque family other than the trapezoid ---------------------------------------------
# Two-step torques with the level t1 and the switch time varied, the second level (20 N m)
# and the end (0.4 s, after the impact) fixed by equal bounds.
TWO_STEP = fs.TwoStepFamily(t2_bounds_nm=(20.0, 20.0), tu_bounds_s=(0.4, 0.4))


ROUGH_START = (75.0, 20.0, 0.2, 0.4, 1e-3)   # (t1_nm, t2_nm, switch_s, tu_s, ramp_s): Hv 40 m/s on the model


@pytest.fixture(scope="module")
def two_step_runs():
    """The model's two-step plan (from a rough start) and its correction on the stiffer, hotter lab robot."""
    model_club, true_club, gain = PAIRS["stiffer+hotter"]
    on_model = fs.plan(model_club, 38.0, family=TWO_STEP, start=ROUGH_START)
    robot = VirtualRobot(club=true_club, torque_gain=gain, hv_noise=0.002, theta_noise_rad=0.002, seed=1)
    on_lab = fs.correct_plan(model_club, 38.0, robot.measure_of(TWO_STEP), family=TWO_STEP, start=ROUGH_START,
                             max_trials=8)
    return on_model, on_lab, robot


def test_a_two_step_torque_is_corrected_on_the_robot(two_step_runs):
    """The correction works on any family with two free parameters: the model's two-step plan
    misses the command on the lab robot (6 % more torque, 8 % stiffer shaft: Hv some 4 %
    high), and a few trials bring the robot's true swing within the tolerances; the robot
    then needs a lower first level than the model."""
    on_model, on_lab, robot = two_step_runs
    assert on_lab.converged and len(on_lab.trials) <= 5
    assert on_lab.model_plan.torque == on_model.torque and on_lab.torque_family is TWO_STEP
    first = on_lab.trials[0]
    assert first.values == TWO_STEP.values_of(on_model.torque) and first.head_speed_mps > 38.0 * 1.02
    e_hv, e_th = true_errors(robot, on_lab.torque, 38.0)
    assert abs(e_hv) <= 2 * HV_TOLERANCE and abs(e_th) <= 2 * THETA_TOLERANCE_RAD
    t1_model = TWO_STEP.values_of(on_model.torque)[0]
    t1_lab, t2, _, tu_lab, ramp_lab = TWO_STEP.values_of(on_lab.torque)
    assert t1_lab < t1_model and (t2, tu_lab, ramp_lab) == (20.0, 0.4, 1e-3)   # the fixed ones stay put
    s = json.loads(json.dumps(on_lab.summary()))
    assert s["family"] == "two_step" and s["parameters"]["t1_nm"] == t1_lab and s["tmax_nm"] is None
    assert s["model_plan"]["parameters"] == on_model.parameters
    assert s["trials"][0]["parameters"]["switch_s"] == first.values[2]


def test_next_trial_replays_a_two_step_correction(two_step_runs):
    """next_trial folds the recorded two-step trials (*values, Hv, theta_im) to the same torque."""
    on_model, on_lab, _ = two_step_runs
    model_club = PAIRS["stiffer+hotter"][0]
    rows = [(*t.values, t.head_speed_mps, t.theta_im_rad) for t in on_lab.trials]
    replay = next_trial(model_club, 38.0, rows, family=TWO_STEP, start=ROUGH_START)
    assert replay.converged and replay.torque == on_lab.torque
    assert next_trial(model_club, 38.0, rows[:1], family=TWO_STEP, start=ROUGH_START).torque == \
        TWO_STEP.build(*on_lab.trials[1].values)
    first = next_trial(model_club, 38.0, (), family=TWO_STEP, start=ROUGH_START)
    assert first.torque == on_model.torque and first.summary()["next_parameters"] == on_model.parameters


def test_a_family_needs_two_free_parameters_and_a_start():
    club = PAIRS["stiffer+hotter"][0]
    with pytest.raises(fs.SpecError, match="two free parameters"):
        next_trial(club, 38.0, family=fs.TwoStepFamily(), start=ROUGH_START)
    with pytest.raises(fs.SpecError, match="start"):
        next_trial(club, 38.0, family=TWO_STEP)
    with pytest.raises(fs.SpecError, match="two-step"):
        next_trial(club, 38.0, family=TWO_STEP, start=fs.TrapezoidTorque())


# --- hostile arguments (issue 20, item 8) -------------------------------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hostile import HOSTILE, raises_only_package_errors  # noqa: E402


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(returned=st.one_of(HOSTILE, st.tuples(HOSTILE, HOSTILE), st.tuples(st.floats(), st.floats(), st.floats())))
def test_a_measure_that_returns_anything_but_two_numbers_is_named(returned):
    """measure() must return (Hv, theta_im), each a number (NaN: not measured): None, a dict, three
    values, a string or an infinity is a SpecError naming ``measure`` and what it returned, never an
    IndexError or TypeError, and never accepted silently."""
    model = PAIRS["stiffer+hotter"][0]
    exc = raises_only_package_errors(lambda: fs.correct_plan(model, 38.0, lambda *v: returned, max_trials=2))
    pair = returned if isinstance(returned, (tuple, list)) else ()
    numbers = len(pair) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isinf(v)
                                     and (math.isnan(v) or i == 1 or 0 < v < 1000) for i, v in enumerate(pair))
    if not numbers:
        assert isinstance(exc, fs.SpecError) and exc.field_name == "measure", exc
        assert repr(returned)[:20] in str(exc)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trials=st.one_of(HOSTILE, st.lists(HOSTILE, min_size=1, max_size=2)))
def test_hostile_trials_are_spec_errors(trials):
    exc = raises_only_package_errors(lambda: next_trial(PAIRS["stiffer+hotter"][0], 38.0, trials))
    if not isinstance(trials, (list, tuple)) or any(not isinstance(t, (list, tuple)) or len(t) != 4 for t in trials):
        assert isinstance(exc, fs.SpecError) and exc.field_name in ("trials", "trial"), exc


UNITS_HEADER = "tmax [N m],tu [s],head_speed [m/s],theta_im [rad]"


@pytest.mark.slow
def test_cli_trials_file_with_units_in_brackets_as_every_other_csv(tmp_path):
    """Issue 21, item 8: the trials CSV took only 'tu_s' where every other CSV has 'name [unit]'; both are read."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, PYTHONWARNINGS="ignore")

    def plan_with(text):
        path = tmp_path / "trials.csv"
        path.write_text(text)
        return subprocess.run([sys.executable, "-m", "flexswing", "plan", "--head-speed", "38", "--ei", "100",
                               "--trials", str(path), "--json"], capture_output=True, text=True, env=env, timeout=600)

    done = plan_with(UNITS_HEADER + "\n")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["status"] == "next"
    bad = plan_with(UNITS_HEADER + "\n80,327.934,38.1,4.7\n")   # a bad cell is named by the file's own column
    assert bad.returncode == 2 and "tu [s] = 327.934 is out of range" in bad.stderr, bad.stderr
    wrong = plan_with("tmax,tu,hv,theta\n")
    assert wrong.returncode == 2 and UNITS_HEADER in wrong.stderr and HEADER in wrong.stderr, wrong.stderr
