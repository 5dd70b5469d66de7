"""flexswing.clubs.entries: what the user entered (flags, a club file, a preset) -> the club in the robot.

The whole-club arithmetic is tests/test_fitting.py's; here: which entries give an SI club and
which a fitted one, which entries replace which, and the errors that name the flags.
"""

from __future__ import annotations

import pytest

import flexswing as fs
from flexswing.clubs.entries import CLUB_KEYS, EntryError, club_from_entries, flag, merge_entries
from flexswing.clubs.files import read_preset
from flexswing.clubs.fitting import clamped_frequency_hz
from flexswing.core.specs import SpecError
from flexswing.clubs.units import GRAM_KG, INCH_M


def test_si_entries_give_the_papers_club_with_the_shaft_from_the_clamp():
    choice = club_from_entries({"ei": 100.0, "head_mass": 0.21, "name": "light"})
    assert choice.club == fs.Club(shaft_ei_nm2=100.0, head_mass_kg=0.21)
    assert not choice.fitting_units and choice.fitted is None and choice.name == "light"
    assert club_from_entries({}).club == fs.Club()


def test_ic_gives_the_head_mass_and_warns_when_it_is_no_club_head():
    ic = fs.Club().moment_of_inertia_kgm2
    assert club_from_entries({"ic": ic}).club.head_mass_kg == pytest.approx(fs.Club().head_mass_kg, rel=1e-9)
    light = club_from_entries({"ic": 0.05})
    assert light.warnings and "club heads weigh 180 to 320 g" in light.warnings[0]


def test_fitting_units_are_solved_and_the_robot_holds_the_grip_part():
    """45 in, a 60 g shaft, a 205 g head at 250 cpm: the solved club has the entered head and length."""
    choice = club_from_entries({"shaft_length_in": 45.0, "shaft_g": 60.0, "cpm": 250.0, "tip_weight_g": 205.0,
                                "head_g": 205.0})
    assert choice.fitting_units
    assert choice.build.head_mass_kg == pytest.approx(205.0 * GRAM_KG, rel=1e-12)
    assert choice.club.head_mass_kg == pytest.approx(205.0 * GRAM_KG, rel=1e-12)
    # the robot swings the part beyond its clamp: shorter than the 45 in shaft
    assert choice.club.shaft_length_m < 45.0 * INCH_M
    r = choice.reading
    assert r.frequency_cpm == 250.0 and r.tip_weight_kg == pytest.approx(0.205, rel=1e-12)
    # the solved shaft reads the entered 250 cpm in the analyzer's clamp with the 205 g tip weight
    hz = clamped_frequency_hz(choice.build, r.clamp_m, r.tip_weight_kg)
    assert hz * 60.0 == pytest.approx(250.0, rel=1e-6)


def test_an_entry_on_top_of_a_preset_replaces_the_presets_entries_of_its_group():
    preset = read_preset("driver-R")
    merged = merge_entries(preset, {"ei": 90.0, "head_mass": None})
    assert merged["ei"] == 90.0 and "cpm" not in merged          # --ei replaces the preset's cpm
    assert all(merged[k] == v for k, v in preset.items() if k not in ("cpm", "ei", "clamp_in", "tip_weight_g"))
    assert merge_entries({"head_g": 200.0, "swingweight": "D2"}, {"head_mass": 0.2}) == {"head_mass": 0.2}
    assert "clamp_in" not in merge_entries({"cpm": 250.0, "clamp_in": 5.0}, {"cpm": 260.0})


@pytest.mark.parametrize("entries, error, needle", [
    ({"colour": "red"}, EntryError, "unknown club entry 'colour'"),
    ({"head_g": 200.0, "head_mass": 0.2}, EntryError, "--head-g and --head-mass both give the same quantity"),
    ({"ic": 0.3, "cpm": 250.0}, EntryError, "--moi-kgcm2"),
    ({"ic": 0.3, "head_mass": 0.2}, EntryError, "--head-mass and --ic both give the head"),
    ({"cpm": 20.0, "shaft_g": 60.0}, SpecError, "cpm"),
    ({"swingweight": "Z9", "shaft_g": 60.0}, SpecError, "swingweight"),
    ({"shaft_profile": "a.csv"}, EntryError, "shaft_profile must be a ShaftProfile"),
])
def test_bad_entries_name_the_flag(entries, error, needle):
    with pytest.raises(error, match=needle):
        club_from_entries(entries)


def test_every_key_has_its_flag():
    assert flag("tip_weight_g") == "--tip-weight-g"
    assert len(set(CLUB_KEYS)) == len(CLUB_KEYS)


def test_the_key_tuples_and_groups_come_from_the_one_table():
    """ENTRIES is the source: each kind's keys in table order, the profile with the SI keys, groups by unknown."""
    from flexswing.clubs.entries import ENTRIES, FITTING_KEYS, GROUPS, META_KEYS, READING_KEYS, SI_KEYS

    kinds = {e.key: e.kind for e in ENTRIES}
    assert set(CLUB_KEYS) == set(kinds) and len(ENTRIES) == len(kinds)
    assert FITTING_KEYS == tuple(k for k in kinds if kinds[k] == "fitting")
    assert READING_KEYS == ("clamp_in", "tip_weight_g") and META_KEYS[-1] == "profile_warnings"
    assert SI_KEYS[-1] == "shaft_profile" and {kinds[k] for k in SI_KEYS} == {"si", "profile"}
    assert {frozenset(g) for g in GROUPS} == {frozenset(("length_in", "shaft_length_in", "shaft_length")),
                                              frozenset(("head_g", "head_mass", "swingweight", "moi_kgcm2", "ic")),
                                              frozenset(("shaft_g", "shaft_mass")), frozenset(("cpm", "ei"))}
    # A preset's cpm gives way to --ei, and its head_g to --ic, through the derived groups.
    merged = merge_entries({"cpm": 250.0, "head_g": 200.0, "name": "x"}, {"ei": 90.0, "ic": 0.3})
    assert merged == {"ei": 90.0, "ic": 0.3, "name": "x"}


def test_every_entry_with_a_club_field_gives_its_flag_and_the_fields_default_in_the_help():
    from flexswing.cli.common import ENTRY_FLAGS, FLAG_FOR_FIELD
    from flexswing.cli.main import build_parser
    from flexswing.clubs.entries import ENTRIES

    sub = build_parser()._subparsers._group_actions[0].choices["simulate"]
    actions = {a.dest: a for a in sub._actions}
    for e in ENTRIES:
        if not e.help:
            assert e.kind == "meta" and e.key not in actions
            continue
        assert actions[e.key].option_strings == [flag(e.key)] and actions[e.key].metavar == e.metavar
        for field in e.spec_fields:
            assert FLAG_FOR_FIELD[field] == (flag(e.key), e.key)
    assert set(ENTRY_FLAGS) == {e.key for e in ENTRIES if e.help} - {"shaft_profile"}
    assert actions["ei"].help.endswith(f"(default {fs.Club().shaft_ei_nm2:g})")
    assert actions["shaft_length"].help.endswith(f"(default {fs.Club().shaft_length_m:g})")
    # --head-mass and --ic exclude one another, as the table's one_of says.
    [heads] = [g for g in sub._mutually_exclusive_groups if actions["ic"] in g._group_actions]
    assert [a.dest for a in heads._group_actions] == ["head_mass", "ic"]
    with pytest.raises(SystemExit):
        sub.parse_args(["--head-mass", "0.2", "--ic", "0.3"])


def test_each_entry_is_checked_against_its_rows_limits():
    """A value past a row's high end is refused with that row's range and unit, fitting mode or not."""
    from flexswing.clubs.entries import ENTRIES

    checked = [e for e in ENTRIES if e.limits is not None]
    assert {e.key for e in ENTRIES if e.kind in ("fitting", "reading") and not e.text} <= {e.key for e in checked}
    for e in checked:
        low, high, unit = e.limits
        other = {"head_g": 200.0} if e.key in ("shaft_g", "shaft_mass") else {"shaft_g": 60.0}
        with pytest.raises(SpecError) as info:
            club_from_entries({e.key: 2 * high, **other})
        assert str(info.value) == (f"{e.key} = {2 * high!r} is out of range: allowed "
                                   f"{'(' if e.low_open else '['}{low:g}, {high:g}] {unit}")


# --- saved clubs load as the same club (issue 20, item 2) ----------------------------------
def _robot_figures(choice):
    """The club as the robot sees it: its first three frequencies and Ic."""
    from flexswing.core.modes import shaft_modes

    return list(shaft_modes(choice.club, 3).frequencies_hz) + [choice.club.moment_of_inertia_kgm2]


def _saved_and_loaded(choice, folder):
    from flexswing.clubs.entries import saved_entries
    from flexswing.clubs.files import read_club_file, write_club_file

    path = folder / "saved.toml"
    write_club_file(saved_entries(choice), path)
    return club_from_entries(read_club_file(path))


def _assert_same_club(a, b):
    # the saved digits are every digit (repr); a fitted club's EI is solved back from its cpm,
    # exactly a power of the EI scale, so 1e-9 is rounding with a margin of 1e4
    assert _robot_figures(b) == pytest.approx(_robot_figures(a), rel=1e-9)
    assert b.fitting_units == a.fitting_units
    assert b.club.clamped_mass_kg == pytest.approx(a.club.clamped_mass_kg, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("name", __import__("flexswing.clubs.files", fromlist=["x"]).preset_names())
def test_every_preset_saved_and_loaded_is_the_same_club_in_the_robot(name, tmp_path):
    """paper-ei80 saved in fitting units loaded clamped at 3.94 in: 5.981 Hz for 5.107, Ic 0.1894 for 0.2352."""
    choice = club_from_entries(read_preset(name))
    _assert_same_club(choice, _saved_and_loaded(choice, tmp_path))


@pytest.mark.parametrize("entries", [
    {"ei": 65.0, "shaft_mass": 0.08, "head_mass": 0.19},                    # SI flags
    {"ic": 0.25, "ei": 90.0},                                               # SI, the head from Ic
    {"ei": 70.0, "head_mass": 0.2, "clamp_in": 6.0, "tip_weight_g": 205.0},  # SI with a reading
    {"length_in": 44.0, "head_g": 198.0, "cpm": 250.0, "tip_weight_g": 205.0, "clamp_in": 5.5},
    {"shaft_length_in": 44.0, "swingweight": "D3", "cpm": 240.0, "grip_g": 40.0},
])
def test_every_entry_form_saved_and_loaded_is_the_same_club(entries, tmp_path):
    choice = club_from_entries(entries)
    _assert_same_club(choice, _saved_and_loaded(choice, tmp_path))


def test_a_profile_club_saved_and_loaded_is_the_same_club(tmp_path):
    from flexswing.core.specs import ShaftProfile

    profile = ShaftProfile((0.0, 0.5, 1.1), (110.0, 70.0, 40.0), (0.08, 0.07, 0.06))
    for entries in ({"shaft_profile": profile, "head_mass": 0.21},                       # SI: flexible from x = 0
                    {"shaft_profile": profile, "cpm": 260.0, "head_g": 200.0}):          # fitting units
        choice = club_from_entries(entries)
        _assert_same_club(choice, _saved_and_loaded(choice, tmp_path))


from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402


@pytest.mark.slow   # fuzzing: 25 clubs, a mode solve each
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(si=st.booleans(), ei=st.floats(20.0, 300.0), shaft=st.floats(0.03, 0.12), head=st.floats(0.15, 0.32),
       length=st.floats(0.8, 1.2), cpm=st.floats(180.0, 330.0), grip=st.floats(0.0, 0.08))
def test_random_clubs_saved_and_loaded_are_the_same_club(tmp_path, si, ei, shaft, head, length, cpm, grip):
    entries = ({"ei": ei, "shaft_mass": shaft, "head_mass": head, "shaft_length": length} if si else
               {"shaft_length_in": length / INCH_M, "shaft_g": shaft / GRAM_KG, "head_g": head / GRAM_KG,
                "cpm": cpm, "grip_g": grip / GRAM_KG})
    choice = club_from_entries(entries)
    _assert_same_club(choice, _saved_and_loaded(choice, tmp_path))


# --- errors name the entry at fault (issue 20, item 9) -------------------------------------
def test_a_derived_value_is_blamed_on_the_entries_it_came_from():
    from flexswing.clubs.fitting import FittingError

    with pytest.raises(FittingError) as info:                     # not "--ei = 0.7337 (the default)"
        club_from_entries({"cpm": 30.0})
    assert str(info.value).startswith("--cpm 30 gives a club whose shaft EI would be 0.733739")
    with pytest.raises(FittingError) as info:                     # not "--clamp-in = 0.127 (the default)"
        club_from_entries({"length_in": 1.143}, names={"length_in": "F.toml, key 'length_in'"})
    assert str(info.value).startswith("F.toml, key 'length_in' = 1.143 gives a club whose frequency analyzer's clamp")
    assert "(--clamp-in, not given: 5 in)" in str(info.value) and "1.143 looks like metres: 45 in?" in str(info.value)


def test_an_entry_out_of_range_is_named_as_entered_with_a_unit_hint():
    with pytest.raises(SpecError) as info:
        club_from_entries({"cpm": 5.0, "length_in": 45.0}, names={"cpm": "F.toml, key 'cpm'"})
    assert str(info.value) == ("F.toml, key 'cpm' = 5.0 is out of range: allowed [30, 3000] cpm; "
                               "5 looks like Hz: 300 cpm?")
    with pytest.raises(SpecError) as info:                        # an SI entry: the spec's field, a hint
        club_from_entries({"head_mass": 200.0})
    assert info.value.field_name == "Club.head_mass_kg" and "200 looks like grams: 0.2 kg?" in info.value.allowed


@pytest.mark.parametrize("key, value, hint", [("length_in", 1.143, "metres: 45 in"), ("head_g", 0.2, "kilograms: 200 g"),
                                              ("cpm", 5.0, "Hz: 300 cpm"), ("shaft_length", 45.0, "inches: 1.143 m"),
                                              ("length_in", 45.0, ""), ("head_g", 200.0, ""), ("ei", 0.5, "")])
def test_a_value_that_looks_like_another_unit_is_hinted(key, value, hint):
    from flexswing.clubs.entries import ENTRIES

    [entry] = [e for e in ENTRIES if e.key == key]
    assert (hint in entry.unit_hint(value)) if hint else entry.unit_hint(value) == ""
