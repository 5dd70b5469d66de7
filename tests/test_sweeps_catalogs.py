"""flexswing.sweeps.catalogs: a catalog of clubs, each planned at every commanded speed.

Moved unchanged from tests/test_sweeps.py; the read_catalog test is new.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import flexswing as fs
from flexswing.cli.main import main
from flexswing.sweeps.catalogs import read_catalog

from test_sweeps import CATALOG_CONTRACT


# --- catalogs ----------------------------------------------------------------------------------
CATALOG = """name,ei,shaft-mass,head_mass,club,cpm,head-g
stiff,100,0.075,0.2,,,
soft,60,,0.21,,,
fitted,,,,driver-R,250,205
"""


@pytest.fixture(scope="module")
def catalog_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("catalog")
    (folder / "clubs.csv").write_text(CATALOG)
    code = main(["sweep", "--catalog", str(folder / "clubs.csv"), "--head-speed", "38:40:2", "--out",
                 str(folder / "out"), "--chunk-size", "2", "--no-progress"])
    assert code == 0
    return folder


def test_catalog_plans_every_club_at_every_speed(catalog_run):
    df = pd.read_parquet(catalog_run / "out" / "results.parquet")
    for col in CATALOG_CONTRACT:
        assert col in df.columns
    assert list(pd.read_csv(catalog_run / "out" / "results.csv").columns) == list(df.columns)
    assert df["name"].tolist() == ["stiff", "stiff", "soft", "soft", "fitted", "fitted"]
    assert df["head_speed_cmd_mps"].tolist() == [38.0, 40.0] * 3
    assert (df["status"] == "ok").all()
    assert (df["e_hv_percent"].abs() <= 0.1).all()
    assert np.allclose(df["e_hv_percent"], 100 * (df["head_speed_mps"] / df["head_speed_cmd_mps"] - 1), atol=1e-9)
    assert (df["simulations"] > 0).all() and (df["calibration_simulations"] > 1000).all()
    p = fs.plan(fs.Club(shaft_ei_nm2=60.0, head_mass_kg=0.21), 40.0)
    assert df["tmax_nm"].iloc[3] == p.tmax_nm and df["tu_s"].iloc[3] == p.tu_s
    from flexswing.clubs.entries import club_from_entries
    from flexswing.clubs.files import read_preset
    fitted = club_from_entries({**read_preset("driver-R"), "cpm": 250.0, "head_g": 205.0}).club
    assert fs.plan(fitted, 38.0).tmax_nm == df["tmax_nm"].iloc[4]
    manifest = json.loads((catalog_run / "out" / "sweep.json").read_text())
    assert manifest["chunks"] == 2 and manifest["cost"]["plans"] == 6 and manifest["cost"]["clubs"] == 3
    assert manifest["inputs"]["clubs"][2]["entries"] == {"name": "fitted", "club": "driver-R", "cpm": 250.0,
                                                         "head_g": 205.0}


def test_a_speed_out_of_reach_is_a_row_not_a_crash(catalog_run):
    df = fs.sweep(catalog=catalog_run / "clubs.csv", head_speeds_mps=[40.0, 140.0])
    far = df[df["head_speed_cmd_mps"] == 140.0]
    assert len(far) == 3 and (far["status"] == "out_of_reach").all()
    assert far["tmax_nm"].isna().all() and far["message"].str.contains("out of reach").all()
    assert (df[df["head_speed_cmd_mps"] == 40.0]["status"] == "ok").all()


def test_a_catalog_from_a_dataframe(catalog_run):
    frame = pd.DataFrame({"name": ["a"], "EI": [100.0], "head-mass": [0.2]})
    df = fs.sweep(catalog=frame, head_speeds_mps=40.0)
    ref = pd.read_parquet(catalog_run / "out" / "results.parquet").iloc[1]
    assert df["tmax_nm"].iloc[0] == ref["tmax_nm"] and df["name"].iloc[0] == "a"



def test_read_catalog_builds_each_row_as_the_club_flags_would(tmp_path):
    """Dashes or underscores, any case; rows are 1-based; a preset row takes the preset with the row on top."""
    (tmp_path / "clubs.csv").write_text(CATALOG)
    clubs = read_catalog(tmp_path / "clubs.csv")
    assert [(c.row, c.name) for c in clubs] == [(1, "stiff"), (2, "soft"), (3, "fitted")]
    assert clubs[0].club == fs.Club(shaft_ei_nm2=100.0, shaft_mass_kg=0.075, head_mass_kg=0.2)
    assert clubs[1].club == fs.Club(shaft_ei_nm2=60.0, head_mass_kg=0.21)
    assert clubs[2].club.head_mass_kg == pytest.approx(0.205, rel=1e-12)      # head-g 205
    frame = pd.DataFrame({"name": ["a"], "EI": [100.0], "head-mass": [0.2]})
    assert read_catalog(frame)[0].club == fs.Club(shaft_ei_nm2=100.0, head_mass_kg=0.2)


# --- validity (issue 20, item 4) ---------------------------------------------------------------
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def _assert_rows_warn_as_simulate(df, clubs) -> None:
    """Each planned row carries its final swing's extremes and warnings, as simulate gives them for that torque."""
    by_row = {c.row: c.club for c in clubs}
    for _, row in df.iterrows():
        if pd.isna(row["tmax_nm"]):
            assert row["warnings"] == "" and pd.isna(row["max_tip_deflection_m"])
            continue
        r = fs.simulate(by_row[row["catalog_row"]], fs.TrapezoidTorque(row["tmax_nm"], row["tu_s"], row["te_s"]))
        if r.warnings:
            assert row["warnings"] != "", (row["name"], row["head_speed_cmd_mps"], r.warnings)
        assert row["warnings"] == "; ".join(r.warnings)
        assert row["max_tip_deflection_m"] == pytest.approx(r.max_tip_deflection_m, rel=1e-12)
        assert row["max_tip_slope_rad"] == pytest.approx(r.max_tip_slope_rad, rel=1e-12)
        for key, want in r.delivery.summary().items():   # the delivery at impact (issue 26), simulate's
            assert row[key] == pytest.approx(want if want is not None else math.nan, rel=1e-12, nan_ok=True), key
    assert df.attrs["sweep"]["cost"]["beyond_validity"] == int((df["warnings"] != "").sum())


def test_a_catalog_row_carries_the_warnings_simulate_gives(catalog_run, tmp_path, capsys):
    """A soft club planned fast bends beyond the stiffened model's validated range: its row says so
    (the grid's columns, from the plan's final swing), the summary counts it, and the CLI warns."""
    df = pd.read_parquet(catalog_run / "out" / "results.parquet")
    for col in ("max_tip_deflection_m", "max_tip_slope_rad", "warnings"):
        assert col in df.columns
    (tmp_path / "two.csv").write_text("name,ei\nsoft,60\nstiff,300\n")
    code = main(["sweep", "--catalog", str(tmp_path / "two.csv"), "--head-speed", "36,44", "--out",
                 str(tmp_path / "out"), "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0 and "warning: 1 of 4 plans left the range where the stiffened shaft model was validated" in out
    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    table.attrs["sweep"] = json.loads((tmp_path / "out" / "sweep.json").read_text())
    _assert_rows_warn_as_simulate(table, read_catalog(tmp_path / "two.csv"))
    assert table["warnings"].iloc[0] == "" and table["warnings"].iloc[1].startswith("the tip deflection reached")


@pytest.mark.slow
@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ei=st.lists(st.sampled_from([30.0, 60.0, 100.0, 300.0, 1000.0]), min_size=1, max_size=2, unique=True),
       speeds=st.lists(st.floats(30.0, 50.0), min_size=1, max_size=2, unique=True))
@example(ei=[30.0, 1000.0], speeds=[48.0, 33.0])
def test_a_catalog_row_never_hides_a_warning_simulate_gives(ei, speeds):
    frame = pd.DataFrame({"name": [f"ei{e:g}" for e in ei], "ei": ei})
    table = fs.sweep(catalog=frame, head_speeds_mps=speeds, progress="none")
    _assert_rows_warn_as_simulate(table, read_catalog(frame))


def test_a_catalog_that_is_neither_a_path_nor_a_frame_is_a_spec_error():
    """sweep(catalog=5) ended in a TypeError from pathlib."""
    for value in (5, None, {"ei": [100.0]}, [1, 2], b"clubs.csv"):
        with pytest.raises(fs.SpecError) as err:
            read_catalog(value)
        assert err.value.field_name == "catalog"
    with pytest.raises(fs.SpecError, match="catalog"):
        fs.sweep(catalog=5, head_speeds_mps=40.0, progress="none")


def test_catalog_rows_carry_the_clubs_figures_as_club_json_names_them(catalog_run, capsys):
    """EI, cpm, swingweight and MOI of each row's club, under `flexswing club --json`'s keys and values
    (issue 21, item 6)."""
    from flexswing.clubs.fitting import SHOP_KEYS

    df = pd.read_parquet(catalog_run / "out" / "results.parquet")
    csv = pd.read_csv(catalog_run / "out" / "results.csv")
    assert list(df.columns[-len(SHOP_KEYS) - 1:-1]) == list(SHOP_KEYS) == [
        "shaft_ei_nm2", "frequency_cpm", "swingweight", "swingweight_gin", "moi_butt_kgcm2"]
    flags = {"stiff": ["--ei", "100", "--shaft-mass", "0.075", "--head-mass", "0.2"],
             "soft": ["--ei", "60", "--head-mass", "0.21"],
             "fitted": ["--club", "driver-R", "--cpm", "250", "--head-g", "205"]}
    for name, argv in flags.items():
        assert main(["club", *argv, "--json"]) == 0
        report = json.loads(capsys.readouterr().out)
        for rows in (df[df["name"] == name], csv[csv["name"] == name]):
            assert len(rows) == 2
            for key in SHOP_KEYS:
                assert rows[key].tolist() == [report[key]] * 2, (name, key)
    assert df["swingweight"].dtype == df["name"].dtype and df["frequency_cpm"].dtype == "float64"   # a label, a number


def test_a_catalog_club_given_without_its_build_reports_the_si_clubs_figures():
    from flexswing.clubs.fitting import SHOP_KEYS, build_from_club, club_report
    from flexswing.sweeps.catalogs import CatalogClub

    club = fs.Club(shaft_ei_nm2=80.0)
    shop = CatalogClub(row=1, name="a", club=club).shop_quantities()
    report = club_report(build_from_club(club))
    assert shop == {k: report[k] for k in SHOP_KEYS}


def test_catalog_rows_end_with_the_ball_speed_of_each_rows_club(catalog_run):
    """ball_speed_mps, appended after the other columns (issue 24, item 3), from each row's Hv and its club's head."""
    from flexswing.core.impact import ball_speed_mps

    df = pd.read_parquet(catalog_run / "out" / "results.parquet")
    assert df.columns[-1] == "ball_speed_mps"
    heads = {"stiff": 0.2, "soft": 0.21, "fitted": 0.205}
    for row in df.itertuples():
        assert row.ball_speed_mps == pytest.approx(ball_speed_mps(row.head_speed_mps, heads[row.name]), rel=1e-12)
    csv = pd.read_csv(catalog_run / "out" / "results.csv")
    assert np.allclose(csv["ball_speed_mps"], df["ball_speed_mps"], rtol=1e-11)
