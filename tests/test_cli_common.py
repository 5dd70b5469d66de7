"""flexswing.cli.common: the shared flags reach the specs, a SpecError is one line naming the flag behind it.

Moved unchanged from tests/test_cli.py (the flag helpers and the error text now live in
cli/common.py); the direct tests of spec_error_text, number_or_text and check_output_path
below are new.
"""

from __future__ import annotations

import argparse

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pytest

import flexswing

from flexswing import Club, SimulationOptions, SpecError
from flexswing.cli.common import (CliError, FLAG_FOR_FIELD, check_output_path, club_from_args, number_or_text,
                                  spec_error_text)
from flexswing.cli.main import build_parser, main

from test_files import make_input, no_hang


@pytest.mark.parametrize("argv, flag, allowed", [
    (["--ei", "-5"], "--ei", "[1, 100000] N m^2"),
    (["--ei", "abc"], "--ei", "[1, 100000] N m^2"),
    (["--ei", "nan"], "--ei", "[1, 100000] N m^2"),
    (["--shaft-mass", "0"], "--shaft-mass", "[0.001, 5] kg"),
    (["--head-mass", "9"], "--head-mass", "[0, 5] kg"),
    (["--ic", "0.01"], "--ic", "kg m^2"),
    (["--tmax", "-1"], "--tmax", "[0, 5000] N m"),
    (["--tu", "0.01"], "--tu", "at least --te"),
    (["--te", "-0.1"], "--te", "[0, 5] s"),
    (["--release", "soon"], "--release", "'zero', 'zero-head', 'never'"),
    (["--release", "11"], "--release", "[0, 10] s"),
    (["--modes", "7"], "--modes", "an integer in [0, 6]"),
    (["--modes", "1.5"], "--modes", "an integer in [0, 6]"),
    (["--dt", "0.005"], "--dt", "RK4 is unstable"),
    (["--dt", "0"], "--dt", "[1e-07, 0.01] s"),
    (["--end-time", "0"], "--end-time", "(0, 20] s"),
    (["--initial-shaft", "bent"], "--initial-shaft", "'straight', 'static'"),
    (["--method", "euler"], "--method", "'rk4', 'adaptive'"),
    (["--rigid"], "--rigid", "--release SECONDS"),
    (["--modes", "0"], "--modes 0", "--release never"),
    (["--rigid", "--modes", "2"], "--rigid", "not allowed"),
    (["--head-mass", "0.2", "--ic", "0.23"], "--ic", "not allowed"),
    (["--csv", "/no/such/dir/h.csv"], "--csv", "does not exist"),
])
def test_bad_values_exit_2_naming_the_flag(capsys, argv, flag, allowed):
    assert main(["simulate", *argv]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith("flexswing simulate: error: ")
    assert err.count("\n") == 1, err  # one line
    assert flag in err and allowed in err
    assert "Traceback" not in err


def test_the_documented_error_message(capsys):
    assert main(["simulate", "--ei", "-5"]) == 2
    assert capsys.readouterr().err == (
        "flexswing simulate: error: --ei = -5.0 is out of range: allowed [1, 100000] N m^2\n")


def test_every_spec_field_the_flags_set_maps_to_a_flag():
    parser = build_parser()
    flags = set()
    for sub in parser._subparsers._group_actions[0].choices.values():
        for action in sub._actions:
            flags.update(action.option_strings)
    assert {flag for flag, _ in FLAG_FOR_FIELD.values()} <= flags


def test_club_from_args_is_reusable():
    parser = build_parser()
    args = parser.parse_args(["simulate", "--ei", "100", "--head-mass", "0.25"])
    assert club_from_args(args) == Club(shaft_ei_nm2=100.0, head_mass_kg=0.25)


@pytest.mark.parametrize("argv, needle", [
    (["--damping-ratio", "2"], "--damping-ratio = 2.0 is out of range"),
    (["--head-inertia", "-1"], "--head-inertia = -1.0 is out of range"),
    (["--shaft-model", "exact", "--method", "adaptive"], "--method applies to the modal"),
    (["--ic", "0.25", "--head-inertia", "1e-4"], "--ic solves the head mass"),
])
def test_bad_model_flags_are_one_line_errors(capsys, argv, needle):
    assert main(["simulate", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_run_too_costly_to_finish_is_refused_up_front(capsys):
    """Issue 10: an adaptive 20 s swing of a very stiff club with 6 modes ran for minutes in silence."""
    code = main(["simulate", "--method", "adaptive", "--modes", "6", "--ei", "100000", "--end-time", "20",
                 "--release", "never"])
    err = capsys.readouterr().err
    assert code == 2 and "--method adaptive would take about" in err and "--end-time" in err
    steps, seconds = flexswing.simulator.swing.estimated_cost(flexswing.Robot(), Club(), SimulationOptions(), "rk4")
    assert steps == 1500 and seconds < 0.01



def test_spec_error_text_names_the_flag_and_rewrites_sibling_fields():
    """The field becomes its flag; a sibling field in the allowed text ("at least te_s") becomes its flag too."""
    err = SpecError("TrapezoidTorque.tu_s", 0.01, "[te_s, 5] s, at least te_s")
    assert spec_error_text(err) == "--tu = 0.01 is out of range: allowed [--te, 5] s, at least --te"
    args = argparse.Namespace(tu=None)
    assert spec_error_text(err, args) == "--tu = 0.01 (the default) is out of range: allowed [--te, 5] s, at least --te"
    assert spec_error_text(SpecError("Club.shaft_ei_nm2", "abc", "[1, 100000] N m^2")) == (
        "--ei = 'abc' is not a number: allowed [1, 100000] N m^2")
    assert spec_error_text(SpecError("SimulationOptions.initial_shaft", "bent", "'straight', 'static'")) == (
        "--initial-shaft = 'bent' is not valid: allowed 'straight', 'static'")
    assert spec_error_text(SpecError("NoSuch.field", 1.0, "[0, 1]")) == (
        "NoSuch.field = 1.0 is out of range: allowed [0, 1]")      # a field without a flag keeps its name


def test_number_or_text_leaves_non_numbers_to_the_spec():
    assert number_or_text("1e-3") == 1e-3 and number_or_text("-5") == -5.0
    assert number_or_text("soon") == "soon"


def test_check_output_path(tmp_path):
    check_output_path("--csv", None)
    check_output_path("--csv", str(tmp_path / "h.csv"))
    with pytest.raises(CliError, match="give a file name"):
        check_output_path("--csv", "")
    with pytest.raises(CliError, match="does not exist"):
        check_output_path("--csv", str(tmp_path / "no" / "h.csv"))
    with pytest.raises(CliError, match="is a directory"):
        check_output_path("--out-json", str(tmp_path))


# --- input files: regular files only (issue 20, item 7) ----------------------------------------------
INPUT_COMMANDS = (("club", "--club-file"), ("club", "--shaft-profile"), ("identify", "--measured"),
                  ("plan --head-speed 40", "--trials"), ("sweep --head-speed 40 --out {out}", "--catalog"))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(command=st.sampled_from(INPUT_COMMANDS), kind=st.sampled_from(("fifo", "symlink_to_fifo", "directory", "device")))
def test_every_input_flag_refuses_a_fifo_or_device_at_once(tmp_path_factory, capsys, command, kind):
    """A FIFO given as an input file blocked the command for ever: now one line naming the file, exit 2."""
    base = tmp_path_factory.mktemp("in")
    path = make_input(kind, base)
    words, flag = command
    argv = [w.format(out=base / "out") for w in words.split()] + [flag, str(path)]
    with no_hang(20):
        code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert f"{path}: is a" in err and "not a regular file" in err


# --- issue 21, item 8: small things a newcomer met (each a command line, run as a user runs it) ---------
def _flexswing(*argv: str):
    import os
    import subprocess
    import sys

    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run([sys.executable, "-m", "flexswing", *argv], capture_output=True, text=True, env=env,
                          timeout=300)


@pytest.mark.slow
@pytest.mark.parametrize("command, adaptive", [("plan", False), ("identify", False), ("compare", False),
                                               ("simulate", True), ("sweep", True)])
def test_dt_help_names_method_adaptive_only_where_the_command_has_it(command, adaptive):
    done = _flexswing(command, "--help")
    assert done.returncode == 0, done.stderr
    text = " ".join(done.stdout.split())
    dt = text.split("--dt S ", 1)[1].split(" --initial-shaft", 1)[0]
    assert "the exact engine" in dt
    assert ("--method adaptive" in dt) == adaptive, dt


@pytest.mark.slow
@pytest.mark.parametrize("argv, needle", [
    (["club", "--club-file", "missing.toml"], "--club-file missing.toml: no such file"),
    (["club", "--shaft-profile", "missing.csv"], "--shaft-profile missing.csv: no such file"),
    (["identify", "--measured", "missing.csv"], "--measured missing.csv: no such file"),
])
def test_a_missing_input_file_is_named_with_its_flag(tmp_path, argv, needle):
    done = _flexswing(*argv)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and needle in done.stderr and "Errno" not in done.stderr, done.stderr


@pytest.mark.slow
@pytest.mark.parametrize("argv, flag", [
    (["club", "--length-in", "45", "--length-in", "46"], "--length-in"),
    (["simulate", "--ei=80", "--ei", "90"], "--ei"),
    (["plan", "--head-speed", "38", "--head-speed", "40"], "--head-speed"),
])
def test_a_flag_given_twice_is_refused_not_the_last_kept(argv, flag):
    done = _flexswing(*argv)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and f"{flag} is given twice" in done.stderr, done.stderr


def test_a_flag_given_once_leaves_no_trace_in_the_namespace():
    args = build_parser().parse_args(["club", "--length-in", "45"])
    assert args.length_in == 45.0 and not any(k.startswith("_") for k in vars(args))


@pytest.mark.slow
def test_the_robot_club_line_says_what_its_mass_is_at_four_digits():
    """Issue 21, item 8: "shaft 0.0859459 kg, EI 52.6548" did not say that the mass is the shaft's and
    the grip's beyond the clamp (and the EI a profile's tip-equivalent), at excess precision."""
    import re

    from flexswing.clubs.entries import club_from_entries

    entries = {"length_in": 45.5, "head_g": 200.0, "shaft_g": 60.0, "cpm": 250.0}
    club = club_from_entries(entries).club
    done = _flexswing("simulate", *[f"--{k.replace('_', '-')}={v:g}" for k, v in entries.items()], "--end-time", "0.01")
    assert done.returncode == 0, done.stderr
    line = next(x for x in done.stdout.splitlines() if x.startswith("inputs"))
    found = re.search(r"EI (\S+) N m\^2 \(tip-equivalent\), flexible part (\S+) kg \(shaft and grip beyond the "
                      r"robot's clamp\), head", line)
    assert found, line
    assert found.groups() == (f"{club.shaft_ei_nm2:.4g}", f"{club.shaft_mass_kg:.4g}")
    paper = _flexswing("simulate", "--end-time", "0.01")   # the paper's club reads as it did
    assert "inputs               EI 80 N m^2, shaft 0.075 kg, head 0.2 kg;" in paper.stdout
