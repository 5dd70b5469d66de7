"""``flexswing fit``'s command line: the grid from the club flags, the files it writes, and bad input in one line.

The fit's rows and summary are tests/test_sweeps_fits.py's; the plan at capacity tests/test_capacity.py's.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest
from PIL import Image

from flexswing.cli.main import main
from test_cli_swinger import run   # main() in this process: (exit status, stdout, stderr)

GRID = ("--club", "driver-R", "--head-g", "190:200:10", "--ei", "60,90")


def one_line_error(capsys, *argv) -> str:
    code, out, err = run(capsys, *argv)
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("flexswing fit: error: "), err
    return lines[0]


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    out = tmp_path_factory.mktemp("fit") / "two"
    code = main(["fit", *GRID, "--swinger", "slow", "--swinger", "fast", "--out", str(out), "--no-progress"])
    assert code == 0
    return out


def test_a_fit_writes_its_rows_map_and_summary(fitted):
    rows = pd.read_csv(fitted / "fit.csv")
    assert len(rows) == 2 * 2 * 2 and rows["swinger"].tolist()[:2] == ["slow", "fast"]
    assert list(rows.columns[:3]) == ["swinger", "head_g", "ei"]     # the flags' order: head_g is the map's x
    assert (rows["status"] == "ok").all() and pd.read_parquet(fitted / "fit.parquet").shape == rows.shape
    summary = json.loads((fitted / "fit.json").read_text())
    assert summary["format"] == "flexswing-fit/1" and [s["name"] for s in summary["swingers"]] == ["slow", "fast"]
    assert summary["axes"] == {"head_g": [190.0, 200.0], "ei": [60.0, 90.0]}
    for o in summary["optima"]:
        mine = rows[rows["swinger"] == o["swinger"]]
        assert o["optimum"]["ball_speed_mps"] == pytest.approx(mine["ball_speed_mps"].max(), rel=1e-12)
    with Image.open(fitted / "fit.png") as im:
        assert im.size[0] > 2 * im.size[1]          # two panels side by side
    assert (fitted / "sweep.json").is_file()        # the inputs, for resuming


def test_a_rerun_reuses_every_chunk_and_says_the_optima(capsys, fitted):
    code, out, err = run(capsys, "fit", *GRID, "--swinger", "slow", "--swinger", "fast", "--out", fitted,
                         "--no-progress")
    assert code == 0 and err == ""
    assert "0 computed" in out and out.count("best head_g") == 2 and "ball" in out


def test_the_json_summary(capsys, fitted):
    code, out, _ = run(capsys, "fit", *GRID, "--swinger", "slow", "--swinger", "fast", "--out", fitted,
                       "--no-progress", "--json")
    assert code == 0 and json.loads(out)["optima"][1]["swinger"] == "fast"


def test_a_grid_no_swinger_can_swing_is_exit_2_with_its_rows_kept(capsys, tmp_path):
    weak = tmp_path / "weak.toml"
    weak.write_text('name = "weak"\npeak_torque_nm = 2.0\n')
    line = one_line_error(capsys, "fit", *GRID, "--swinger", weak, "--out", tmp_path / "f", "--no-progress")
    assert "no club of the grid could be planned" in line and "posture_not_met 4" in line
    assert (pd.read_csv(tmp_path / "f" / "fit.csv")["status"] == "posture_not_met").all()


@pytest.mark.parametrize("argv, words", [
    (("--club", "driver-R", "--head-g", "200"), "give the grid"),
    ((*GRID, "--swinger", "nosuch"), "unknown swinger 'nosuch'"),
    ((*GRID, "--shaft-model", "exact"), "a fit runs 'linear' or 'stiffened'"),
    (("--club", "driver-R", "--head-g", "190:200:0"), "STEP must be above 0"),
    (("--club", "driver-R", "--cpm", "250,5000"), "at most 3000 cpm"),
    ((*GRID, "--swinger", "slow", "--swinger", "slow"), "given twice"),
    ((*GRID, "--chunk-size", "0"), "--chunk-size"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, argv, words):
    assert words in one_line_error(capsys, "fit", *argv, "--out", tmp_path / "bad", "--no-progress")
