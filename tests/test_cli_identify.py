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
