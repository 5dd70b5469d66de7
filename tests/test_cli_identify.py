"""``flexswing identify``: a measured-swing file in, the fitted club and its uncertainties out (JSON, table, plot)."""

from __future__ import annotations

import json

import pytest

from flexswing.cli.main import main
from flexswing.lab.swingfiles import write_measured_csv
from test_identify import KEYS, measured
from test_swingfiles import GOOD_HEADER, _rows


def _run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_identify_json_and_plot(tmp_path, capsys):
    path = tmp_path / "swing.csv"
    write_measured_csv(path, measured("A: EI 86.4, stiffened"))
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
    write_measured_csv(path, measured("A: EI 86.4, stiffened"))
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
    write_measured_csv(path, measured("A: EI 86.4, stiffened"))
    code, out, err = _run(capsys, "identify", "--measured", str(path), *argv)
    assert code == 2
    assert what in err and err.count("\n") == 1, err


def test_example_file_refuses_the_flags_of_an_identification(tmp_path, capsys):
    for flag in (["--plot", str(tmp_path / "fit.png")], ["--json"]):
        code, out, err = _run(capsys, "identify", "--example-file", str(tmp_path / "s.csv"), *flag)
        assert code == 2 and out == "" and err.count("\n") == 1 and f"{flag[0]}: --example-file writes" in err, err
    assert not (tmp_path / "s.csv").exists()


def test_cli_identify_bad_files_are_one_line_errors(tmp_path, capsys):
    code, _, err = _run(capsys, "identify", "--measured", str(tmp_path / "missing.csv"))
    assert code == 2 and "no such file" in err and err.count("\n") == 1
    bad = tmp_path / "bad.csv"
    bad.write_text(GOOD_HEADER + "\n" + "\n".join(_rows(5)) + "\n0.005,1.5,oops,10\n" + "\n".join(_rows(6, 6)) + "\n")
    code, _, err = _run(capsys, "identify", "--measured", str(bad))
    assert code == 2 and "line 7, column 'theta2 [rad]'" in err and err.count("\n") == 1
    code, _, err = _run(capsys, "identify", "--measured", str(bad), "--plot", str(tmp_path / "no" / "fit.png"))
    assert code == 2 and "does not exist" in err


# --- the way into identify, implausible files (issue 21, items 4 and 5): as a user runs it -------
import math  # noqa: E402
import os  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402

from flexswing.core.specs import Club  # noqa: E402
from flexswing.lab.virtual_robot import EXAMPLE_ERRORS  # noqa: E402


def _flexswing(cwd, *argv):
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run([sys.executable, "-m", "flexswing", *argv], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=600)


@pytest.mark.slow
def test_the_example_file_is_identified_out_of_the_box(tmp_path):
    """identify --example-file s.csv && identify --measured s.csv: the stated hidden truth comes back."""
    made = _flexswing(tmp_path, "identify", "--example-file", "s.csv")
    assert made.returncode == 0 and made.stderr == "", made.stderr
    guess = Club()
    truth = {"ei_nm2": guess.shaft_ei_nm2 * EXAMPLE_ERRORS["ei"],
             "head_mass_kg": guess.head_mass_kg * EXAMPLE_ERRORS["head_mass"],
             "torque_gain": EXAMPLE_ERRORS["torque_gain"]}
    stated = f"hidden truth: EI {truth['ei_nm2']:.4g} N m^2"
    assert stated in made.stdout and "identify it: flexswing identify --measured s.csv" in made.stdout, made.stdout
    assert f"# {stated}" in (tmp_path / "s.csv").read_text()          # the file says so too
    done = _flexswing(tmp_path, "identify", "--measured", "s.csv", "--json")
    assert done.returncode == 0, done.stderr
    rep = json.loads(done.stdout)
    for key, value in truth.items():
        assert rep["status"][key] == "ok" and rep[key] == pytest.approx(value, rel=1e-3), (key, rep[key])
    assert rep["warnings"] == []


@pytest.mark.slow
def test_simulates_own_csv_is_a_measured_swing(tmp_path):
    """simulate --csv sim.csv, then identify --measured sim.csv: the extra columns are ignored with a note."""
    sim = _flexswing(tmp_path, "simulate", "--csv", "sim.csv")
    assert sim.returncode == 0, sim.stderr
    done = _flexswing(tmp_path, "identify", "--measured", "sim.csv")
    assert done.returncode == 0, done.stderr
    note = [ln for ln in done.stdout.splitlines() if ln.startswith("warning: sim.csv: ignored")]
    assert len(note) == 1 and "'omega1 [rad/s]'" in note[0], done.stdout
    rep = json.loads(_flexswing(tmp_path, "identify", "--measured", "sim.csv", "--json").stdout)
    assert rep["ei_nm2"] == pytest.approx(Club().shaft_ei_nm2, rel=1e-4)    # the model's own swing: the guess
    assert rep["torque_gain"] == pytest.approx(1.0, rel=1e-4)


def _swing_rows(tmp_path, name, scale_t=1.0, scale_angle=1.0, rows=None):
    """The example's swing (made here in-process) with its time or angles scaled, or cut to its first rows."""
    from flexswing.lab.virtual_robot import example_swing

    m, _ = example_swing()
    path = tmp_path / name
    keep = slice(None) if rows is None else slice(rows)
    cols = [m.time_s[keep] * scale_t, m.theta1_rad[keep] * scale_angle, m.theta2_rad[keep] * scale_angle,
            m.torque_nm[keep]]
    path.write_text("t [s],theta1 [rad],theta2 [rad],torque [N m]\n"
                    + "".join(",".join(repr(float(c[k])) for c in cols) + "\n" for k in range(len(cols[0]))))
    return path


@pytest.mark.slow
@pytest.mark.parametrize("scale, column, cause", [
    (dict(scale_angle=180.0 / math.pi), "theta1 [rad]", "looks like degrees: 1.571 rad?"),
    (dict(scale_t=1000.0), "t [s]", "looks like milliseconds"),
])
def test_implausible_files_are_one_line_errors_naming_file_and_column(tmp_path, scale, column, cause):
    """Degrees under theta1 [rad] (an exit 0 with nothing determined before), ms under t [s] (a TorqueProfile error)."""
    path = _swing_rows(tmp_path, "lab.csv", **scale)
    done = _flexswing(tmp_path, "identify", "--measured", "lab.csv")
    assert done.returncode == 2 and done.stdout == "", done.stdout
    assert done.stderr.startswith(f"flexswing identify: error: {path.name}, line ") and done.stderr.count("\n") == 1
    assert f", column '{column}': " in done.stderr and cause in done.stderr, done.stderr


@pytest.mark.slow
def test_an_identification_that_determines_nothing_exits_1(tmp_path):
    """The first 11 ms of a swing, angles only: the table still shows why, and the exit status is 1."""
    _swing_rows(tmp_path, "short.csv", rows=12)
    done = _flexswing(tmp_path, "identify", "--measured", "short.csv")
    assert done.returncode == 1, (done.stdout, done.stderr)
    assert done.stdout.count("not_determined") == 4 and "message" in done.stdout      # Ic with the head mass
    assert done.stderr == ("flexswing identify: error: short.csv: the swing determines none of ei, head_mass, "
                           "torque_gain (see the message)\n")
    rep = json.loads(_flexswing(tmp_path, "identify", "--measured", "short.csv", "--json").stdout)
    assert all(rep["status"][k] == "not_determined" for k in KEYS)
