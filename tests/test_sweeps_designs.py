"""flexswing.sweeps.designs: the grid-spec parser and the seeded Latin hypercube.

Moved unchanged from tests/test_sweeps.py; the range-spec test is new.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexswing as fs
import flexswing.sweeps as sweeps

from test_sweeps import _run


# --- Latin hypercube ---------------------------------------------------------------------------
def test_latin_hypercube_is_seeded_and_stratified(tmp_path, capsys):
    a = sweeps.lhs_points(40, {"tmax": (20.0, 200.0), "tu": "0.1:0.5"}, seed=7)
    b = sweeps.lhs_points(40, {"tmax": (20.0, 200.0), "tu": "0.1:0.5"}, seed=7)
    c = sweeps.lhs_points(40, {"tmax": (20.0, 200.0), "tu": "0.1:0.5"}, seed=8)
    assert np.array_equal(a["tmax_nm"], b["tmax_nm"]) and not np.array_equal(a["tmax_nm"], c["tmax_nm"])
    for col, (lo, hi) in (("tmax_nm", (20.0, 200.0)), ("tu_s", (0.1, 0.5))):
        strata = np.floor((a[col] - lo) / (hi - lo) * 40).astype(int)
        assert sorted(strata) == list(range(40)), col          # one point in each of the 40 strata
    assert (a["te_s"] == 0.05).all()
    code, _, err = _run(capsys, "sweep", "--lhs", 12, "--seed", 7, "--range", "tmax=60:140", "--range", "tu=0.2:0.4",
                        "--out", tmp_path / "lhs", "--no-progress")
    assert code == 0, err
    df = pd.read_parquet(tmp_path / "lhs" / "results.parquet")
    want = sweeps.lhs_points(12, {"tmax": (60.0, 140.0), "tu": (0.2, 0.4)}, seed=7)
    assert df["tmax_nm"].to_numpy().tobytes() == want["tmax_nm"].tobytes()
    manifest = json.loads((tmp_path / "lhs" / "sweep.json").read_text())
    assert manifest["inputs"]["design"]["lhs"]["seed"] == 7


def test_grid_specs_by_example():
    assert sweeps.parse_grid_spec("tmax=20:200:10")[1].tolist() == [20.0 + 10 * k for k in range(19)]
    name, tu = sweeps.parse_grid_spec("tu=0.1:0.5:0.01")
    assert name == "tu_s" and len(tu) == 41 and tu[0] == 0.1 and tu[-1] == 0.5 and tu[7] == 0.17
    assert sweeps.parse_grid_spec("te=0.05") == ("te_s", pytest.approx(np.array([0.05])))
    assert sweeps.parse_grid_spec("tu=0.1,0.12")[1].tolist() == [0.1, 0.12]
    assert sweeps.parse_grid_spec("TMAX_NM = 100:100:5")[1].tolist() == [100.0]
    assert sweeps.parse_grid_spec("tmax=20:25:10")[1].tolist() == [20.0]       # 25 is not on the grid
    with pytest.raises(sweeps.GridSpecError, match=r"tu=0\.116"):
        sweeps.parse_grid_spec("tu=116")
    with pytest.raises(sweeps.GridSpecError, match=r"tu=0\.1:0\.5:0\.01"):
        sweeps.parse_grid_spec("tu=100:500:10")
    for bad, words in (("speed=1:2:1", "unknown name"), ("tmax", "NAME=VALUES"), ("tmax=20:200", "START:STOP:STEP"),
                       ("tmax=20:200:0", "STEP must be above 0"), ("tmax=200:20:10", "below START"),
                       ("tmax=a:2:1", "not a number"), ("tmax=1:nan:1", "not finite"), ("tmax=-5", "out of range"),
                       ("tmax=0:5000:1e-6", "more than"), ("tu=0", "above 0"), ("te=", "no values")):
        with pytest.raises(sweeps.GridSpecError, match=words):
            sweeps.parse_grid_spec(bad)


@pytest.mark.slow   # fuzzing
@settings(max_examples=300, deadline=None)
@given(start=st.floats(0.0, 5000.0), span=st.floats(0.0, 5000.0), step=st.floats(1e-3, 6000.0))
def test_any_valid_range_gives_sorted_values_within_it(start, span, step):
    stop = min(start + span, 5000.0)
    spec = f"tmax={start!r}:{stop!r}:{step!r}"
    try:
        column, values = sweeps.parse_grid_spec(spec)
    except sweeps.GridSpecError as exc:
        assert (stop - start) / step >= sweeps.MAX_AXIS_VALUES, (spec, exc)
        return
    assert column == "tmax_nm" and values.size >= 1
    assert np.all(np.diff(values) > 0)
    assert values[0] >= start and values[-1] <= stop
    assert values[0] == pytest.approx(start, rel=1e-11, abs=1e-9)
    assert len(values) <= math.floor((stop - start) / step + 1e-9) + 1


@pytest.mark.slow   # fuzzing
@settings(max_examples=300, deadline=None)
@given(text=st.one_of(st.text(max_size=30),
                      st.lists(st.sampled_from(["tmax", "tu", "te", "x", "=", ":", ",", "0", "1", ".5", "-", "e9",
                                                "nan", "inf", "116", " ", "20", "200", "0.01"]), max_size=10)
                      .map("".join)))
def test_malformed_specs_raise_value_errors_with_a_message(text):
    try:
        column, values = sweeps.parse_grid_spec(text)
    except ValueError as exc:
        assert isinstance(exc, fs.SpecError) and str(exc)
    else:
        assert column in sweeps.AXES and values.size >= 1 and np.all(np.isfinite(values))



def test_range_specs_by_example():
    assert sweeps.parse_range_spec("tmax=20:200") == ("tmax_nm", (20.0, 200.0))
    assert sweeps.parse_range_spec("TU = 0.2:0.4") == ("tu_s", (0.2, 0.4))
    for bad, words in (("tmax", "NAME=LOW:HIGH"), ("speed=1:2", "unknown name")):
        with pytest.raises(sweeps.GridSpecError, match=words):
            sweeps.parse_range_spec(bad)


def test_a_family_names_the_grid_and_an_unknown_name_lists_its_names():
    two = fs.TwoStepFamily()
    assert sweeps.axis_name("t1", family=two) == "t1_nm" and sweeps.axis_name("switch_s", family=two) == "switch_s"
    assert sweeps.axis_name("tmax") == "tmax_nm"                              # the trapezoid by default
    with pytest.raises(sweeps.GridSpecError) as err:
        sweeps.parse_grid_spec("tmax=80", "--grid", family=two)
    assert str(err.value) == "--grid: unknown name 'tmax': use t1 (N m), t2 (N m), switch (s), tu (s) or ramp (s)"
    with pytest.raises(sweeps.GridSpecError, match="use tmax \\(N m\\), tu \\(s\\) or te \\(s\\)"):
        sweeps.parse_grid_spec("t1=80")
    # each value within the family's bounds; a time beyond them is taken for milliseconds
    with pytest.raises(sweeps.GridSpecError, match="t1 600 N m is out of range: at most 500 N m"):
        sweeps.grid_points({"t1": [80, 600]}, family=two)
    with pytest.raises(sweeps.GridSpecError, match="for milliseconds give switch=0.058"):
        sweeps.parse_grid_spec("switch=58", family=two)
    with pytest.raises(sweeps.GridSpecError, match="ramp 0.002 s is out of range"):   # fixed at 1 ms
        sweeps.grid_points({"ramp": [0.002]}, family=two)


def test_a_family_grid_is_its_parameters_in_order_the_others_at_their_defaults():
    two = fs.TwoStepFamily(switch_bounds_s=(0.04, 0.04))                      # a fixed parameter: its bound
    pts = sweeps.grid_points({"t2": [40.0, 60.0], "t1": [80.0, 100.0]}, family=two)
    assert list(pts) == ["t1_nm", "t2_nm", "switch_s", "tu_s", "ramp_s"]
    assert pts["t1_nm"].tolist() == [80.0, 80.0, 100.0, 100.0] and pts["t2_nm"].tolist() == [40.0, 60.0] * 2
    assert set(pts["switch_s"]) == {0.04} and set(pts["tu_s"]) == {0.116} and set(pts["ramp_s"]) == {0.001}
    lhs = sweeps.lhs_points(8, {"t1": "80:120", "tu": (0.1, 0.2)}, seed=1, family=two)
    assert np.all((lhs["t1_nm"] >= 80.0) & (lhs["t1_nm"] <= 120.0)) and set(lhs["t2_nm"]) == {100.0}
    assert sorted(np.floor((lhs["tu_s"] - 0.1) / 0.1 * 8).astype(int)) == list(range(8))   # stratified
    one = sweeps.designs.points_from({"t1": [90.0], "switch_s": [0.04]}, family=two)
    assert {c: v.tolist() for c, v in one.items()} == {"t1_nm": [90.0], "t2_nm": [100.0], "switch_s": [0.04],
                                                        "tu_s": [0.116], "ramp_s": [0.001]}
    assert sweeps.grid_columns(two)[:5] == tuple(pts) and sweeps.grid_columns() == sweeps.GRID_COLUMNS


# --- hostile arguments (issue 20, item 8) -------------------------------------------------------
from hypothesis import HealthCheck  # noqa: E402

from flexswing.sweeps.designs import points_from  # noqa: E402

from hostile import HOSTILE, raises_only_package_errors  # noqa: E402


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ranges=st.one_of(HOSTILE, st.dictionaries(st.sampled_from(["tmax", "tu", "te", "x"]), HOSTILE, max_size=2)))
def test_hostile_hypercube_ranges_are_spec_errors(ranges):
    """A string ``ranges`` raised an AttributeError: ranges and their values give only the package's errors."""
    exc = raises_only_package_errors(lambda: sweeps.lhs_points(4, ranges, seed=1))
    if not isinstance(ranges, dict):
        assert isinstance(exc, fs.SpecError) and exc.field_name == "range", exc


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(points=st.one_of(HOSTILE, st.dictionaries(st.sampled_from(["tmax", "tu", "x"]), HOSTILE, max_size=2)))
def test_hostile_points_are_spec_errors(points):
    exc = raises_only_package_errors(lambda: points_from(points))
    if not isinstance(points, dict):
        assert isinstance(exc, fs.SpecError) and exc.field_name == "points", exc


def test_a_string_of_ranges_for_a_hypercube_says_to_give_a_mapping():
    with pytest.raises(fs.SpecError, match="range: give a mapping of names to values"):
        fs.sweep(lhs=4, ranges="tmax=20:200", progress="none")
