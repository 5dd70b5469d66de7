"""flexswing.study.base: the containers of the reproduction and the helpers on its tables (unit in each column name)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexswing.study.base import (BEYOND_MODEL, WITHIN_MODEL, Piece, PieceSpec, concat, floats, num_text, rows, scored,
                                  scored_flags, swing_validity, tag)

TAB = {"case [-]": ["base", "base", "posture"], "time [s]": [0.0, 0.001, 0.0], "hv [m/s]": [0.0, 1.5, None]}


def test_rows_selects_by_every_named_column():
    assert rows(TAB, **{"case [-]": "base"}) == {"case [-]": ["base", "base"], "time [s]": [0.0, 0.001],
                                                 "hv [m/s]": [0.0, 1.5]}
    assert rows(TAB, **{"case [-]": "base", "time [s]": 0.001})["hv [m/s]"] == [1.5]
    assert rows(TAB, **{"case [-]": "none"})["time [s]"] == []


def test_concat_prefixes_the_constant_columns_of_each_table():
    a, b = {"x [m]": [1.0, 2.0]}, {"x [m]": [3.0]}
    out = concat([a, b], [{"ei [N m^2]": 70.0}, {"ei [N m^2]": 90.0}])
    assert out == {"ei [N m^2]": [70.0, 70.0, 90.0], "x [m]": [1.0, 2.0, 3.0]}
    assert list(out) == ["ei [N m^2]", "x [m]"]          # the constant column first


def test_numbers_for_the_report_and_for_piece_names():
    assert np.isnan(floats(TAB["hv [m/s]"])[2]) and floats(TAB["hv [m/s]"]).dtype == float
    assert num_text(0.123456) == "0.123" and num_text(17.8027, ".4g") == "17.8"
    assert [num_text(v) for v in (None, math.nan, math.inf)] == ["n/a"] * 3
    assert tag(0.2525) == "0p2525" and tag(70.0) == "70"


def _piece(grid, scale=1.0):
    return Piece("ignored", {"t": {"x [m]": [scale * grid]}}, {"grid": grid})


def test_a_spec_names_its_piece_and_its_function():
    spec = PieceSpec("double", _piece, {"scale": 2.0}, cost=0.5)
    piece = spec.compute(3.0)
    assert piece.name == "double" and piece.tables["t"]["x [m]"] == [6.0] and piece.meta == {"grid": 3.0}
    assert spec.function_name == f"{__name__}._piece"     # part of the cache key
    with pytest.raises(Exception):
        spec.name = "other"                                # specs are frozen


def test_a_swing_beyond_its_model_or_diverged_is_scored_only_on_the_papers_model():
    assert swing_validity("impact", ()) == WITHIN_MODEL
    assert swing_validity("never_released", ()) == WITHIN_MODEL     # an outcome, not a failure of the model
    assert swing_validity("impact", ("the tip deflection reached 0.5 m",)) == BEYOND_MODEL
    assert swing_validity("diverged", ("the tip deflection reached 0.5 m",)) == "diverged"
    assert swing_validity("inaccurate", ()) == "inaccurate"
    assert scored(WITHIN_MODEL, "stiffened") and not scored(BEYOND_MODEL, "stiffened") and not scored("diverged", "exact")
    assert scored(BEYOND_MODEL, "linear") and scored("diverged", "linear")   # the paper's model: every swing, as before
    assert scored_flags(None, 2).tolist() == [True, True]
    assert scored_flags([{"scored": True}, None, {"scored": False}], 3).tolist() == [True, False, False]
