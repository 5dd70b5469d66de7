"""A fit's work (flexswing.sweeps.fits, work.prepare_fit): the grid's clubs planned at each swinger's capacity."""

import math

import numpy as np
import pandas as pd
import pytest

from flexswing.clubs import files
from flexswing.clubs.entries import club_from_entries, merge_entries
from flexswing.core.specs import ShaftModel, SimulationOptions, SpecError
from flexswing.core.swingers import Swinger
from flexswing.planning.capacity import plan_at_capacity
from flexswing.sweeps import FLAT_FRACTION, GridSpecError, SweepError, compute_chunk, fit_summary, prepare_fit, run_sweep
from flexswing.sweeps.fits import fit_columns

DRIVER = files.read_preset("driver-R")
WEAK = Swinger(name="weak", peak_torque_nm=70.0)
STRONG = Swinger(name="strong", peak_torque_nm=110.0, family="two-step", t2_per_t1=1.5, switch_fraction=0.6)


@pytest.fixture(scope="module")
def small():
    work = prepare_fit({"head_g": "190:200:10", "ei": [60.0, 90.0]}, entries=DRIVER, swingers=[WEAK, STRONG],
                       chunk_size=3)
    frame, stats = zip(*(compute_chunk(c) for c in work.chunks))
    return work, pd.concat(frame, ignore_index=True), stats


def test_the_work_is_every_club_for_every_swinger_point_by_point(small):
    work, table, stats = small
    assert work.kind == "fit" and work.rows == 8 and work.unit == "plans" and len(work.chunks) == 3
    assert work.columns == fit_columns(("head_g", "ei")) and work.results_stem == "fit"
    assert table["swinger"].tolist() == ["weak", "strong"] * 4            # each point's clubs in turn
    assert table["head_g"].tolist() == [190.0] * 4 + [200.0] * 4          # the last axis varies fastest
    assert table["ei"].tolist() == [60.0, 60.0, 90.0, 90.0] * 2
    assert table["point"].tolist() == [0, 0, 1, 1, 2, 2, 3, 3]
    assert sum(s["rows"] for s in stats) == 8


def test_each_row_is_the_plan_at_capacity_of_its_club(small):
    _, table, _ = small
    row = table.iloc[5]   # strong, head 200 g, EI 60
    club = club_from_entries(merge_entries(DRIVER, {"head_g": 200.0, "ei": 60.0}), STRONG.robot).club
    p = plan_at_capacity(club, STRONG)
    assert row["swinger"] == "strong" and row["head_g"] == 200.0 and row["ei"] == 60.0
    assert row["head_speed_mps"] == p.head_speed_mps and row["tu_s"] == p.tu_s
    assert row["head_mass_kg"] == pytest.approx(0.2, rel=1e-12) and row["shaft_ei_nm2"] == pytest.approx(60.0)
    assert row["t2_nm"] == 110.0 and row["t1_nm"] == pytest.approx(110.0 / 1.5) and math.isnan(row["tmax_nm"])
    assert row["status"] == "ok" and row["simulations"] == p.simulations
    weak = table.iloc[4]
    assert weak["tmax_nm"] == 70.0 and math.isnan(weak["t1_nm"]) and weak["family"] == "trapezoid"


def test_a_run_writes_fit_files_and_resumes(tmp_path, small):
    work, table, _ = small
    out = tmp_path / "fit"
    first = run_sweep(work, out, progress="none")
    assert (out / "fit.parquet").is_file() and (out / "fit.csv").is_file() and not (out / "results.csv").exists()
    np.testing.assert_array_equal(first["head_speed_mps"], table["head_speed_mps"])
    hv, m = table["head_speed_mps"].to_numpy(), table["head_mass_kg"].to_numpy()
    np.testing.assert_allclose(first["ball_speed_mps"], hv * 1.83 * m / (m + 0.04593), rtol=1e-12)
    again = run_sweep(work, out, progress="none")
    assert again.attrs["sweep"]["run"]["chunks_computed"] == 0
    pd.testing.assert_frame_equal(first, again)
    other = prepare_fit({"head_g": "190:200:10", "ei": [60.0, 95.0]}, entries=DRIVER, swingers=[WEAK, STRONG])
    with pytest.raises(SweepError, match="holds another sweep"):
        run_sweep(other, out, progress="none")


def test_the_axes_order_is_part_of_the_work():
    a = prepare_fit({"head_g": [190.0, 200.0], "ei": [60.0]}, entries=DRIVER, swingers=[WEAK])
    b = prepare_fit({"ei": [60.0], "head_g": [190.0, 200.0]}, entries=DRIVER, swingers=[WEAK])
    assert a.digest != b.digest


def _table(rows):
    base = {"status": "ok", "warnings": "", "head_mass_kg": 0.2, "head_speed_mps": 40.0, "efficiency": 0.9,
            "shaft_ei_nm2": 50.0, "frequency_cpm": 250.0, "swingweight": "D2", "swingweight_gin": 6100.0,
            "moi_butt_kgcm2": 2800.0, "club_moment_of_inertia_kgm2": 0.23, "tu_s": 0.3, "theta_im_error_rad": 0.0,
            "max_tip_deflection_m": 0.1}
    return pd.DataFrame([{**base, **r} for r in rows])


def test_the_summary_finds_the_optimum_and_how_flat_it_is():
    best = 60.0
    rows = [{"swinger": "a", "x": x, "y": y, "point": k,
             "ball_speed_mps": best * (1.0 - 0.001 * abs(x - 2) - 0.004 * abs(y - 1))}
            for k, (x, y) in enumerate((x, y) for x in range(5) for y in range(3))]
    rows[7]["warnings"] = "beyond"           # x 2, y 1: the optimum, beyond the model's validity
    rows.append({"swinger": "b", "x": 0, "y": 0, "point": 0, "ball_speed_mps": math.nan, "status": "posture_not_met"})
    (a, b) = fit_summary(_table(rows), ("x", "y"), ["a", "b"])
    assert a["optimum"]["x"] == 2.0 and a["optimum"]["y"] == 1.0 and a["optimum"]["ball_speed_mps"] == best
    assert a["at_grid_edge"] == []
    # within 0.5 %: |x - 2| <= 5 at y = 1 (0.1 % a step), and y 0 or 2 only with |x - 2| <= 1 (0.4 % + 0.1 %)
    assert a["flat"]["clubs"] == 5 + 3 + 3 and a["flat"]["x"] == [0.0, 4.0] and a["flat"]["y"] == [0.0, 2.0]
    assert a["flat"]["fraction"] == FLAT_FRACTION
    assert a["beyond_validity"] == 1
    assert a["optimum_within_validity"]["ball_speed_mps"] == pytest.approx(best * 0.999)
    assert b["optimum"] is None and b["statuses"] == {"posture_not_met": 1} and "no club" in b["reason"]


def test_bad_fits_are_refused_before_anything_runs():
    with pytest.raises(SweepError, match="at least one"):
        prepare_fit({}, entries=DRIVER)
    with pytest.raises(SweepError, match="cannot be gridded"):
        prepare_fit({"swingweight": [1.0]}, entries=DRIVER)
    with pytest.raises(SweepError, match="given twice"):
        prepare_fit({"head_g": [200.0]}, entries=DRIVER, swingers=[WEAK, WEAK])
    with pytest.raises(SpecError, match="shaft_model"):
        prepare_fit({"head_g": [200.0]}, entries=DRIVER, options=SimulationOptions(shaft_model=ShaftModel.EXACT))
    with pytest.raises(SpecError, match="n_modes"):
        prepare_fit({"head_g": [200.0]}, entries=DRIVER, options=SimulationOptions(n_modes=0))
    with pytest.raises(SpecError, match="head"):
        prepare_fit({"head_g": "190:-5:1"}, entries=DRIVER)
    with pytest.raises(GridSpecError, match="at most 3000 cpm"):   # the entry's own limits
        prepare_fit({"cpm": "250,5000"}, entries=DRIVER)
    with pytest.raises(SweepError, match=r"the club at moi_kgcm2 100 \(swinger weak\) cannot be built: no head mass"):
        prepare_fit({"moi_kgcm2": [2800.0, 100.0]}, entries=DRIVER, swingers=[WEAK])
