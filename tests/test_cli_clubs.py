"""The club flags on every command, ``flexswing club`` and ``flexswing compare``, as a user runs them."""

from __future__ import annotations

import csv
import json
import math

import pytest

from flexswing.cli.main import main

from test_files import no_hang

JSON_KEYS = ("shaft_ei_nm2", "natural_frequencies_hz", "frequency_cpm", "swingweight", "swingweight_gin",
             "moi_butt_kgcm2", "balance_point_in", "total_mass_g")


def _run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def _club_json(capsys, *argv) -> dict:
    code, out, err = _run(capsys, "club", *argv, "--json")
    assert code == 0, err
    return json.loads(out)


def test_club_json_has_the_contract_keys(capsys):
    rep = _club_json(capsys, "--club", "driver-R")
    for key in JSON_KEYS:
        assert key in rep, key
    assert rep["frequency_cpm"] == pytest.approx(245.0, rel=1e-9)
    assert rep["swingweight"].startswith("D")
    assert len(rep["natural_frequencies_hz"]) == 3


def test_raw_shaft_example_of_the_issue(capsys):
    """--shaft-length-in 45 --shaft-g 60 --cpm 250 --tip-weight-g 205: the raw shaft's EI, read back at 250 cpm."""
    rep = _club_json(capsys, "--shaft-length-in", "45", "--shaft-g", "60", "--cpm", "250", "--tip-weight-g", "205")
    assert rep["frequency_cpm"] == pytest.approx(250.0, rel=1e-9)
    assert rep["frequency_tip_weight_g"] == 205.0
    assert rep["shaft_length_in"] == pytest.approx(45.0)
    assert 20.0 < rep["shaft_ei_nm2"] < 120.0


def test_every_fitting_entry_round_trips_through_the_command_line(capsys):
    entered = _club_json(capsys, "--length-in", "44.5", "--shaft-g", "62", "--grip-g", "48", "--cpm", "255",
                         "--swingweight", "D2")
    assert entered["frequency_cpm"] == pytest.approx(255.0, rel=1e-9)
    assert entered["swingweight"] == "D2.0"
    by_moi = _club_json(capsys, "--length-in", "44.5", "--shaft-g", "62", "--grip-g", "48", "--cpm", "255",
                        "--moi-kgcm2", str(entered["moi_butt_kgcm2"]))
    assert by_moi["head_g"] == pytest.approx(entered["head_g"], rel=1e-9)
    assert by_moi["swingweight_gin"] == pytest.approx(entered["swingweight_gin"], rel=1e-9)


def test_saved_club_file_reads_back_the_same_club(capsys, tmp_path):
    path = tmp_path / "mine.toml"
    code, _, err = _run(capsys, "club", "--club", "driver-R-profile", "--save", str(path))
    assert code == 0, err
    a = _club_json(capsys, "--club", "driver-R-profile")
    b = _club_json(capsys, "--club-file", str(path))
    for key in ("frequency_cpm", "swingweight_gin", "moi_butt_kgcm2", "total_mass_g"):
        assert b[key] == pytest.approx(a[key], rel=1e-9), key
    assert b["natural_frequencies_hz"] == pytest.approx(a["natural_frequencies_hz"], rel=1e-9)


def test_a_flag_replaces_the_presets_entry_for_the_same_quantity(capsys):
    rep = _club_json(capsys, "--club", "driver-R", "--cpm", "272")
    assert rep["frequency_cpm"] == pytest.approx(272.0, rel=1e-9)
    stiff = _club_json(capsys, "--club", "driver-X")
    assert rep["shaft_ei_nm2"] == pytest.approx(stiff["shaft_ei_nm2"], rel=1e-9)


def test_the_robot_holds_a_fitting_club_at_its_grip_part(capsys):
    default = _club_json(capsys, "--club", "driver-R")
    longer = _club_json(capsys, "--club", "driver-R", "--grip-part-length", "0.15")
    assert default["robot_clamp_in"] == pytest.approx(0.1 / 0.0254)
    assert longer["robot_clamp_in"] == pytest.approx(0.15 / 0.0254)
    assert longer["natural_frequencies_hz"][0] > default["natural_frequencies_hz"][0]   # shorter flexible part
    assert longer["frequency_cpm"] == pytest.approx(default["frequency_cpm"])          # the analyzer does not care
    paper = _club_json(capsys, "--club", "paper-ei80")
    assert paper["robot_clamp_in"] == 0.0


@pytest.mark.parametrize("argv, needle", [
    (("--club", "driver-Q"), "driver-R"),                       # unknown preset: the list
    (("--club", "driver-R", "--club-file", "x.toml"), "give one"),
    (("--head-g", "200", "--head-mass", "0.2"), "both give the same quantity"),
    (("--length-in", "45", "--ic", "0.3"), "--moi-kgcm2"),
    (("--length-in", "45", "--head-g", "200", "--shaft-g", "60", "--grip-g", "50", "--swingweight", "C5"),
     "swingweight C5.0"),
    (("--cpm", "250", "--ei", "80", "--length-in", "45"), "inconsistent stiffness"),
    (("--swingweight", "Z9", "--length-in", "45"), "--swingweight"),
    (("--head-g", "-3", "--length-in", "45"), "--head-g = -3.0 is out of range"),
    (("--shaft-profile", "missing.csv"), "missing.csv"),
    (("--moi-kgcm2", "5e-324"), "--moi-kgcm2 = 5e-324 is out of range"),   # found by the closing note's fuzzing
])
def test_bad_club_entries_are_one_line_errors(capsys, argv, needle):
    code, out, err = _run(capsys, "club", *argv)
    assert code == 2
    assert needle in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_profile_file_on_the_command_line(capsys, tmp_path):
    path = tmp_path / "shaft.csv"
    path.write_text("x [in],EI [lbf in^2],mass [g/in]\n0,30000,1.7\n20,20000,1.5\n40,9000,1.3\n")
    si = _club_json(capsys, "--shaft-profile", str(path))          # the paper's convention: flexible from x = 0
    assert si["robot_clamp_in"] == 0.0 and not si["shaft_uniform"]
    fit = _club_json(capsys, "--shaft-profile", str(path), "--cpm", "250", "--length-in", str(40 + 0.025 / 0.0254))
    assert fit["frequency_cpm"] == pytest.approx(250.0, rel=1e-9)
    assert fit["shaft_ei_butt_nm2"] / fit["shaft_ei_tip_nm2"] == pytest.approx(30000 / 9000, rel=1e-9)
    path.write_text("x [in],EI [lbf in^2],mass [g/in]\n0,30000,1.7\n20,-2,1.5\n")
    code, _, err = _run(capsys, "club", "--shaft-profile", str(path))
    assert code == 2 and "line 3" in err


def test_club_plot_is_written(capsys, tmp_path):
    path = tmp_path / "club.png"
    code, out, err = _run(capsys, "club", "--club", "driver-R-profile", "--plot", str(path))
    assert code == 0, err
    assert path.stat().st_size > 20_000 and "figure written" in out


def test_simulate_and_plan_take_the_same_club_flags(capsys):
    code, out, err = _run(capsys, "simulate", "--club", "driver-R", "--json")
    assert code == 0, err
    swing = json.loads(out)
    assert swing["status"] == "impact"
    assert swing["inputs"]["club"]["clamped_mass_kg"] > 0.0
    code, out, err = _run(capsys, "plan", "--club", "driver-R", "--head-speed", "38", "--json")
    assert code == 0, err
    assert json.loads(out)["head_speed_mps"] == pytest.approx(38.0, rel=5e-4)
    code, out, _ = _run(capsys, "simulate", "--club", "driver-R", "--arm-length", "0.5", "--json")
    assert json.loads(out)["head_speed_mps"] != pytest.approx(swing["head_speed_mps"], rel=1e-3)


def test_compare_writes_the_figure_and_the_table(capsys, tmp_path):
    out_dir = tmp_path / "cmp"
    code, out, err = _run(capsys, "compare", "--club", "driver-L", "--club", "driver-X", "--head-speed", "38",
                          "--out", str(out_dir))
    assert code == 0, err
    rows = list(csv.DictReader(open(out_dir / "compare.csv")))
    assert [r["club"] for r in rows] == ["driver-L", "driver-X"]
    for r in rows:
        assert float(r["hv [m/s]"]) == pytest.approx(38.0, rel=5e-4)
        assert float(r["theta_im [rad]"]) == pytest.approx(4.71239, abs=2e-3)
        assert r["lead or lag"] == ("lead" if float(r["deflection at impact [mm]"]) > 0 else "lag")
        # the delivery at impact appended under simulate --json's keys, the deflection from the same source
        assert float(r["lead_deflection_mm"]) == float(r["deflection at impact [mm]"])
        for key in ("shaft_loft_change_deg", "kick_speed_mps", "max_lag_mm", "max_lag_time_s"):
            assert math.isfinite(float(r[key])), key
        assert float(r["release_to_impact_s"]) * 1e3 == pytest.approx(
            float(r["impact [ms]"]) - float(r["release [ms]"]), rel=1e-4)
    header = open(out_dir / "compare.csv").readline().strip().split(",")
    assert header[-7:] == ["warnings", "lead_deflection_mm", "shaft_loft_change_deg", "kick_speed_mps", "max_lag_mm",
                           "max_lag_time_s", "release_to_impact_s"]
    lines = out.splitlines()
    table = lines.index(next(line for line in lines if line.startswith("delivery ")))
    assert lines[table].split() == ["delivery", "lead", "loft", "kick", "max", "lag", "at", "rel-imp"]
    assert [line.split()[0] for line in lines[table + 2:table + 4]] == ["driver-L", "driver-X"]
    assert (out_dir / "compare.png").stat().st_size > 20_000
    code, _, err = _run(capsys, "compare", "--head-speed", "38")
    assert code == 2 and "--club" in err


@pytest.mark.parametrize("kind", ["link_out", "fifo", "dangling_out"])
def test_compare_never_writes_through_a_link_or_into_a_fifo(capsys, tmp_path, kind):
    """DIR/compare.csv a FIFO hung compare, a link there overwrote a file outside --out, a dangling-link
    --out was '[Errno 17] File exists': each is one line, exit 2, before any planning."""
    import os

    out_dir, outside = tmp_path / "cmp", tmp_path / "precious.csv"
    outside.write_text("keep")
    if kind == "dangling_out":
        os.symlink(tmp_path / "gone", out_dir)
    else:
        out_dir.mkdir()
        if kind == "fifo":
            os.mkfifo(out_dir / "compare.csv")
        else:
            os.symlink(outside, out_dir / "compare.csv")
    with no_hang(20):
        code, out, err = _run(capsys, "compare", "--club", "driver-L", "--head-speed", "38", "--out", str(out_dir))
    assert code == 2 and out == "" and err.count("\n") == 1 and "Errno" not in err, err
    assert err.startswith(f"flexswing compare: error: --out {out_dir}: ")
    assert ("a folder that does not exist" if kind == "dangling_out" else "never through a link") in err
    assert outside.read_text() == "keep"


def test_a_second_compare_into_a_folder_in_use_is_refused_before_planning(capsys, tmp_path):
    """Two compares into one --out would leave one's table beside the other's figure: the second is
    refused at once, in one line naming the holder, before it plans a club."""
    import os

    from flexswing.common.files import folder_lock

    with folder_lock(tmp_path, "compare"):
        code, out, err = _run(capsys, "compare", "--club", "driver-L", "--head-speed", "38", "--out", str(tmp_path))
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert f"is in use: compare (pid {os.getpid()}" in err and "planning" not in err
    assert not (tmp_path / "compare.csv").exists()


def test_a_saved_si_club_loads_as_the_same_club_in_the_robot(capsys, tmp_path):
    """paper-ei80 was saved in fitting units and came back clamped at 3.94 in: 5.981 Hz for 5.107, Ic 0.1894."""
    path = tmp_path / "F.toml"
    code, _, err = _run(capsys, "club", "--club", "paper-ei80", "--save", str(path))
    assert code == 0, err
    a = _club_json(capsys, "--club", "paper-ei80")
    b = _club_json(capsys, "--club-file", str(path))
    assert b["robot_clamp_in"] == a["robot_clamp_in"] == 0.0
    assert b["natural_frequencies_hz"] == pytest.approx(a["natural_frequencies_hz"], rel=1e-9)
    assert b["club_ic_kgm2"] == pytest.approx(a["club_ic_kgm2"], rel=1e-9)


@pytest.mark.slow   # two plans
def test_a_saved_club_plans_the_same_torque(capsys, tmp_path):
    """The 40 m/s plan of paper-ei80 (Tmax 89.03 N m) and of its saved file (91.96 N m before the fix) agree."""
    import flexswing as fs
    from flexswing.clubs.entries import club_from_entries
    from flexswing.clubs.files import read_club_file, read_preset

    path = tmp_path / "F.toml"
    code, _, err = _run(capsys, "club", "--club", "paper-ei80", "--save", str(path))
    assert code == 0, err
    a = fs.plan(club_from_entries(read_preset("paper-ei80")).club, 40.0)
    b = fs.plan(club_from_entries(read_club_file(path)).club, 40.0)
    # the same club to rounding (1e-15) and the same deterministic planner: 1e-9 is a wide margin
    assert b.tmax_nm == pytest.approx(a.tmax_nm, rel=1e-9)
    assert b.tu_s == pytest.approx(a.tu_s, rel=1e-9)


@pytest.mark.parametrize("argv, file_text, needle", [
    # a derived EI: blamed on --cpm, not on the --ei the user never set
    (("--cpm", "30"), None, "--cpm 30 gives a club whose shaft EI would be 0.733739"),
    # metres typed as inches: the length is blamed, with the unit hint, not the --clamp-in default
    (("--length-in", "1.143"), None, "--length-in 1.143 gives a club whose frequency analyzer's clamp"),
    (("--length-in", "1.143"), None, "1.143 looks like metres: 45 in?"),
    (("--cpm", "5"), None, "--cpm = 5.0 is out of range: allowed [30, 3000] cpm; 5 looks like Hz: 300 cpm?"),
    (("--club-file", "{f}"), "cpm = nan\n", "F.toml, key 'cpm': nan is not a finite number"),
    (("--club-file", "{f}"), "length_in = 45\ncpm = 5\n", "F.toml, key 'cpm' = 5.0 is out of range"),
    (("--club-file", "{f}"), "length_in = 1.143\n", "F.toml, key 'length_in' = 1.143 gives a club"),
    (("--swingweight", "Z9"), None, "--swingweight = 'Z9' is not valid: allowed a swingweight on the Lorythmic "
                                    "scale, A0 to G9.9"),
])
def test_club_errors_name_the_entry_at_fault(capsys, tmp_path, argv, file_text, needle):
    if file_text is not None:
        (tmp_path / "F.toml").write_text(file_text)
    code, _, err = _run(capsys, "club", *(a.format(f=tmp_path / "F.toml") for a in argv))
    assert code == 2, err
    assert needle in err
    assert "(the default)" not in err and len(err.strip().splitlines()) == 1


from hypothesis import HealthCheck, example, given, settings, strategies as st  # noqa: E402


@pytest.mark.slow   # fuzzing: 60 command lines, a mode solve each
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(entries=st.dictionaries(st.sampled_from(["length_in", "shaft_length_in", "head_g", "shaft_g", "cpm",
                                                "clamp_in", "grip_length_in", "tip_weight_g"]),
                               st.floats(0.001, 3000.0), min_size=1, max_size=4))
@example(entries={"cpm": 30.0})            # the issue's: an EI 0.7337 blamed on the --ei default
@example(entries={"length_in": 1.143})     # and a clamp blamed on the --clamp-in default
def test_no_club_error_blames_an_entry_not_given(capsys, entries):
    argv = [a for k, v in entries.items() for a in ("--" + k.replace("_", "-"), repr(v))]
    code, _, err = _run(capsys, "club", *argv)
    assert code in (0, 2), err
    if code == 2:
        assert len(err.strip().splitlines()) == 1 and "(the default)" not in err
        for named in __import__("re").findall(r"--[a-z][a-z-]*(?= |,|$)", err):
            assert named in argv or f"({named}, not given" in err, (named, err)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.text(min_size=1, max_size=30))
def test_a_club_name_is_printed_with_its_control_characters_escaped(capsys, tmp_path, name):
    """An ESC or a newline in a club file's name reached the terminal raw."""
    import json as _json

    path = tmp_path / "named.toml"
    path.write_text(f"name = {_json.dumps(name)}\nei = 80.0\n", encoding="utf-8")
    code, out, err = _run(capsys, "club", "--club-file", str(path))
    if code == 2:   # a name TOML refuses: an error line, itself printable
        assert err.rstrip("\n").isprintable(), err
        return
    assert code == 0, err
    assert all(line.isprintable() for line in out.splitlines()), out
    assert out.splitlines()[0].startswith("club")


def test_an_implausible_ei_is_warned_once(capsys, tmp_path):
    path = tmp_path / "imp.csv"
    path.write_text("x [in],EI [N m^2],mass [g/in]\n0,2000,1.65\n40,50,1.3\n")
    rep = _club_json(capsys, "--shaft-profile", str(path))
    assert rep["warnings"] == [f"{path}, line 2: EI 2000 N m^2 is outside the plausible 1 to 1000 N m^2"]


@pytest.mark.slow
def test_an_inconsistent_club_names_the_defaults_and_their_flags():
    """Issue 21, item 8: the error says which inputs were the generic driver's and which flags enter them."""
    import os
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "flexswing", "club", "--head-g", "195", "--swingweight", "D0",
                           "--length-in", "45.5"], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, PYTHONWARNINGS="ignore"))
    assert done.returncode == 2 and done.stdout == "" and done.stderr.count("\n") == 1, done.stderr
    assert "inconsistent measurements" in done.stderr
    assert ("not entered, so the generic driver's: shaft mass 65 g, grip mass 50 g (enter the club's own: "
            "--shaft-g, --grip-g)") in done.stderr, done.stderr


@pytest.mark.parametrize("speed", ["200", "nan", "0"])
def test_compare_refuses_a_bad_speed_before_it_says_anything(capsys, speed):
    """The fuzz (seed 24): the progress line 'planning 1 club for 200 m/s' came before the error."""
    from flexswing.cli.main import main

    assert main(["compare", "--head-speed", speed, "--club", "driver-R", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("flexswing compare: error: --head-speed = ")
