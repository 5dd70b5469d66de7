"""flexswing.common.errors: one range check and one error for every bad input, naming the field, the value, the range."""

from __future__ import annotations

import dataclasses
import math
import pickle

import pytest

from flexswing import Club
from flexswing.common.errors import SpecError, check_instance, check_number, is_sequence, spec_from_mapping


def test_check_number_returns_a_float_inside_the_range():
    assert check_number("x", 5, 0, 10) == 5.0 and isinstance(check_number("x", 5, 0, 10), float)
    assert check_number("x", "2.5", 0, 10) == 2.5                       # a number's text is a number
    assert check_number("x", 0.0, 0.0, 1.0) == 0.0 and check_number("x", 1.0, 0.0, 1.0) == 1.0   # closed ends
    assert check_number("x", -1e300) == -1e300                           # no bounds: any finite number


@pytest.mark.parametrize("value, kwargs, message", [
    (11, {"low": 0, "high": 10, "unit": "m"}, "x = 11 is out of range: allowed [0, 10] m"),
    (-1e-9, {"low": 0, "high": 10}, "x = -1e-09 is out of range: allowed [0, 10]"),
    (0.0, {"low": 0, "high": 1, "low_open": True, "unit": "s"}, "x = 0.0 is out of range: allowed (0, 1] s"),
    (1.0, {"low": 0, "high": 1, "high_open": True}, "x = 1.0 is out of range: allowed [0, 1)"),
    (math.nan, {"low": 0, "high": 1}, "x = nan is out of range: allowed [0, 1]"),
    (math.inf, {}, "x = inf is out of range: allowed a finite number"),
    ("abc", {"low": 1, "high": 1e5, "unit": "N m^2"}, "x = 'abc' is out of range: allowed [1, 100000] N m^2"),
    (None, {"low": 0}, "x = None is out of range: allowed [0, inf)"),
    (True, {"low": 0, "high": 2}, "x = True is out of range: allowed [0, 2]"),   # a bool is not a number
    (2e-7, {"low": 1e-7, "high": 1e-7}, "x = 2e-07 is out of range: allowed [1e-07, 1e-07]"),
])
def test_check_number_names_the_field_the_value_and_the_range(value, kwargs, message):
    with pytest.raises(SpecError) as err:
        check_number("x", value, **kwargs)
    assert str(err.value) == message
    assert err.value.field_name == "x" and err.value.allowed == message.partition("allowed ")[2]
    assert isinstance(err.value, ValueError)


def test_a_spec_error_pickles_whole():
    """A worker process's SpecError reaches the parent with its field, value and range (Dask, process pools)."""
    err = SpecError("Club.shaft_ei_nm2", -5.0, "[1, 100000] N m^2")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is SpecError and str(back) == str(err) == (
        "Club.shaft_ei_nm2 = -5.0 is out of range: allowed [1, 100000] N m^2")
    assert (back.field_name, back.value, back.allowed) == ("Club.shaft_ei_nm2", -5.0, "[1, 100000] N m^2")


def test_spec_from_mapping_builds_the_spec_and_names_an_unknown_key():
    assert spec_from_mapping(Club, {"shaft_ei_nm2": 90.0, "head_mass_kg": 0.2}) == Club(shaft_ei_nm2=90.0,
                                                                                        head_mass_kg=0.2)
    with pytest.raises(SpecError) as err:
        spec_from_mapping(Club, {"shaft_stiffness": 90, "zeta": 1, "shaft_ei_nm2": 80.0})
    keys = ", ".join(f.name for f in dataclasses.fields(Club) if f.init)
    assert str(err.value) == f"Club.shaft_stiffness = 90 is out of range: allowed one of the keys {keys}"
    assert err.value.field_name == "Club.shaft_stiffness"           # the first unknown key, sorted
    with pytest.raises(SpecError, match="Club.shaft_ei_nm2"):        # a known key keeps the spec's own check
        spec_from_mapping(Club, {"shaft_ei_nm2": -5.0})


def test_is_sequence_takes_ordered_collections_only():
    import numpy as np

    for value in ((1, 2), [1], [], np.array([1.0, 2.0]), (x for x in "ab"), range(3)):
        assert is_sequence(value), value
    for value in (None, 5, 1.5, "ab", b"ab", {"a": 1}, {1, 2}, frozenset(), np.float64(1.0), np.array(3.0)):
        assert not is_sequence(value), value


def test_check_instance_names_the_argument_and_the_kinds():
    club = Club()
    assert check_instance("club", club, Club) is club
    with pytest.raises(SpecError) as err:
        check_instance("club", "driver", Club)
    assert err.value.field_name == "club" and err.value.allowed == "a Club"
    with pytest.raises(SpecError, match="allowed a float or a str"):
        check_instance("x", None, (float, str))
