"""flexswing.study.clubs: the reproduction's clubs as JSON-able specs (part of the cache keys) and their facts."""

from __future__ import annotations

import json

import pytest

import flexswing as fs
from flexswing.study.clubs import club_by_ic, club_by_masses, club_info, make_club


def test_a_club_by_its_masses_is_the_papers_lightest_club_with_that_ei():
    spec = club_by_masses(90)
    assert json.loads(json.dumps(spec)) == spec == {"kind": "masses", "shaft_ei_nm2": 90.0}
    club = make_club(spec)
    assert club == fs.Club(shaft_ei_nm2=90.0)
    assert (club.shaft_mass_kg, club.head_mass_kg) == (0.075, 0.2)


@pytest.mark.parametrize("ic", [0.227, 0.2525, 0.278])
def test_a_club_by_ic_has_that_moment_of_inertia(ic):
    """Fig. 8's clubs: Ic about the shaft root, the solid-sphere head solved for, heavier for a larger Ic."""
    club = make_club(club_by_ic(ic, 70.0))
    assert club.moment_of_inertia_kgm2 == pytest.approx(ic, rel=1e-9)
    assert club.shaft_ei_nm2 == 70.0 and club.shaft_mass_kg == 0.075
    info = club_info(club)
    assert info["ic_kgm2"] == club.moment_of_inertia_kgm2 and info["head_mass_kg"] == club.head_mass_kg
    assert make_club(club_by_ic(ic + 0.01, 70.0)).head_mass_kg > club.head_mass_kg


def test_an_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="unknown club spec kind 'wood'"):
        make_club({"kind": "wood"})
