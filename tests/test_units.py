"""flexswing.clubs.units: the fitting-shop units by their definitions, the swingweight scale, header cells."""

from __future__ import annotations

import math

import pytest

from flexswing.clubs import units


def test_the_units_are_their_definitions():
    """The inch is 25.4 mm, the pound 0.45359237 kg and g0 9.80665 m/s^2, exactly; a cpm is 1/60 Hz."""
    assert units.INCH_M == 0.0254
    assert units.KGF_N == 9.80665
    assert units.LBF_N == pytest.approx(0.45359237 * 9.80665, rel=1e-15)
    assert units.CPM_HZ * 60.0 == 1.0
    assert units.SWINGWEIGHT_FULCRUM_M == pytest.approx(0.3556, rel=1e-15)
    # 1 lbf in^2 = 4.4482216 N x 6.4516e-4 m^2 = 2.8696e-3 N m^2
    assert units.EI_UNITS["lbf in^2"] == pytest.approx(2.86979e-3, rel=1e-5)
    assert units.MASS_PER_LENGTH_UNITS["g/in"] == pytest.approx(1.0e-3 / 0.0254, rel=1e-15)


def test_swingweight_labels():
    """The Lorythmic scale: A0 = 4550 g in, 50 g in a point, ten points a letter (D2 = 6150 g in).
    """
    assert units.swingweight_label(6150.0) == "D2.0"
    assert units.swingweight_label(4550.0) == "A0.0"
    assert units.swingweight_label(6050.0 + 25.0) == "D0.5"
    assert units.gin_from_swingweight("D2") == 6150.0
    assert units.gin_from_swingweight("a0") == 4550.0
    # one g in is 1 g at 1 in: 6150 g in = 0.15621 kg m
    assert units.kgm_from_gin(6150.0) == pytest.approx(6150.0 * 1e-3 * 0.0254, rel=1e-15)


@pytest.mark.parametrize("label, gin", [("A0", 4550.0), ("C9.5", 4550.0 + 50 * 29.5), ("D0", 6050.0),
                                        ("d2.5", 6175.0), ("G9", 4550.0 + 50 * 69)])
def test_swingweight_round_trips_and_points(label, gin):
    assert units.gin_from_swingweight(label) == gin
    assert units.swingweight_points(gin) == pytest.approx((gin - 4550.0) / 50.0, abs=1e-12)
    assert units.gin_from_swingweight(units.swingweight_label(gin)) == pytest.approx(gin, abs=1e-9)
    assert units.gin_from_kgm(units.kgm_from_gin(gin)) == pytest.approx(gin, rel=1e-15)


def test_the_ends_of_the_scale_say_so():
    assert units.swingweight_label(4500.0) == "below A0 (-1.0 points)"
    assert units.swingweight_label(4550.0 + 50 * 71) == "above G9 (+2.0 points past G9)"
    assert units.swingweight_label(math.nan) == "n/a"
    for bad in ("H2", "D", "D10", "2D", ""):
        with pytest.raises(ValueError, match="not a swingweight"):
            units.gin_from_swingweight(bad)


def test_unit_names_are_normalised_and_unknown_ones_list_the_choices():
    assert units.factor("lbf·in²", units.EI_UNITS, "EI") == units.EI_UNITS["lbf in^2"]
    assert units.factor(" N*m^2 ", units.EI_UNITS, "EI") == 1.0
    assert units.factor("MM", units.LENGTH_UNITS, "length") == 1.0e-3
    with pytest.raises(ValueError, match=r"unknown unit \[ft\] for length: use one of \[m\], \[mm\], \[cm\], \[in\]"):
        units.factor("ft", units.LENGTH_UNITS, "length")


@pytest.mark.parametrize("cell, parsed", [("EI [lbf in^2]", ("ei", "lbf in^2")), ("from-tip [ in ]", ("from_tip", "in")),
                                          ("Mass per length", ("mass_per_length", None))])
def test_header_cells(cell, parsed):
    assert units.split_header_cell(cell) == parsed
