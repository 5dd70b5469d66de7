"""The file formats of real clubs: profile CSVs, club files, presets (flexswing.clubs.files)."""

from __future__ import annotations

import math

import pytest

from flexswing.clubs import units
from flexswing.clubs.files import (CLUB_KEYS, ClubFileError, ProfileFileError, preset_names, preset_path,
                                 read_club_file, read_preset, read_profile_csv, write_club_file, write_profile_csv)
from flexswing.clubs.fitting import ClubMeasurements, FrequencyMeasurement, club_report, solve_club
from flexswing.core.specs import Club, ShaftProfile

from test_files import no_hang

REL = 1e-12
# Hand values of every accepted unit, from the definitions (not from flexswing.clubs.units).
LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254}
_LBF_IN2 = 4.4482216152605 * 0.0254**2
EI = {"N m^2": 1.0, "N m2": 1.0, "Nm^2": 1.0, "Nm2": 1.0, "lbf in^2": _LBF_IN2, "lbf in2": _LBF_IN2,
      "kgf mm^2": 9.80665e-6, "kgf mm2": 9.80665e-6, "kgf m^2": 9.80665, "kgf m2": 9.80665}
MASS = {"kg/m": 1.0, "g/m": 1e-3, "g/mm": 1.0, "g/in": 1e-3 / 0.0254, "g/cm": 0.1}

X_SI = (0.0, 0.3, 1.1)
EI_SI = (120.0, 80.0, 35.0)
MASS_SI = (0.065, 0.06, 0.05)


def _write(tmp_path, text: str, name: str = "shaft.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _table(header: str, rows) -> str:
    return header + "\n" + "".join(",".join(repr(v) for v in row) + "\n" for row in rows)


def _close(a, b, rel=REL):
    return len(a) == len(b) and all(math.isclose(x, y, rel_tol=rel, abs_tol=0.0) for x, y in zip(a, b))


def test_the_hand_tables_cover_every_accepted_unit():
    assert set(LENGTH) == set(units.LENGTH_UNITS)
    assert set(EI) == set(units.EI_UNITS)
    assert set(MASS) == set(units.MASS_PER_LENGTH_UNITS)


@pytest.mark.parametrize("unit", sorted(LENGTH))
def test_length_units(tmp_path, unit):
    rows = [(x / LENGTH[unit], e, m) for x, e, m in zip(X_SI, EI_SI, MASS_SI)]
    profile, warnings = read_profile_csv(_write(tmp_path, _table(f"x [{unit}],EI [N m^2],mass [kg/m]", rows)))
    assert _close(profile.x_m, [r[0] * LENGTH[unit] for r in rows]) and _close(profile.x_m, X_SI, 1e-15)
    assert profile.ei_nm2 == EI_SI and profile.mass_per_length_kg_m == MASS_SI and warnings == []


@pytest.mark.parametrize("unit", sorted(EI))
def test_ei_units(tmp_path, unit):
    rows = [(x, e / EI[unit], m) for x, e, m in zip(X_SI, EI_SI, MASS_SI)]
    profile, _ = read_profile_csv(_write(tmp_path, _table(f"x [m],EI [{unit}],mass [kg/m]", rows)))
    assert _close(profile.ei_nm2, [r[1] * EI[unit] for r in rows])


@pytest.mark.parametrize("unit", sorted(MASS))
def test_mass_per_length_units(tmp_path, unit):
    rows = [(x, e, m / MASS[unit]) for x, e, m in zip(X_SI, EI_SI, MASS_SI)]
    profile, _ = read_profile_csv(_write(tmp_path, _table(f"x [m],EI [N m^2],mass [{unit}]", rows)))
    assert _close(profile.mass_per_length_kg_m, [r[2] * MASS[unit] for r in rows])


def test_comments_blank_lines_and_loose_headers(tmp_path):
    text = "# a shaft\n# measured by hand\n\n  X [ IN ] ,ei[lbf in^2], Mass [G/IN]\n0, 20000, 1.6\n\n44, 8000, 1.3\n"
    profile, _ = read_profile_csv(_write(tmp_path, text))
    assert _close(profile.x_m, (0.0, 44 * 0.0254)) and _close(profile.ei_nm2, (20000 * _LBF_IN2, 8000 * _LBF_IN2))


@pytest.mark.parametrize("unit", ["in", "mm", "m"])
@pytest.mark.parametrize("order", ["tip first", "butt first"])
def test_from_tip_gives_the_from_butt_profile(tmp_path, unit, order):
    f = LENGTH[unit]
    butt = [(0.0, 120.0, 1.6), (10.0, 100.0, 1.5), (30.0, 60.0, 1.4), (44.0, 30.0, 1.3)]
    butt = [(x * 0.0254 / f, e, m) for x, e, m in butt]
    length = butt[-1][0]
    tip = [(length - x, e, m) for x, e, m in butt]
    tip = tip[::-1] if order == "tip first" else tip
    a, _ = read_profile_csv(_write(tmp_path, _table(f"x [{unit}],EI [N m^2],mass [g/in]", butt), "butt.csv"))
    b, _ = read_profile_csv(_write(tmp_path, _table(f"from_tip [{unit}],EI [N m^2],mass [g/in]", tip), "tip.csv"))
    assert _close(a.x_m, b.x_m) and a.ei_nm2 == b.ei_nm2 and a.mass_per_length_kg_m == b.mass_per_length_kg_m
    assert math.isclose(b.length_m, 44 * 0.0254, rel_tol=REL)


@pytest.mark.parametrize("unit", ["in", "m"])
def test_profile_round_trip(tmp_path, unit):
    profile = ShaftProfile((0.0, 0.1234567891234, 0.5, 1.117998), (131.23456789, 97.1, 60.000001, 31.7),
                           (0.0651234567, 0.06, 0.0577777777, 0.0512))
    path = tmp_path / "p.csv"
    write_profile_csv(profile, path, units=unit)
    assert path.read_text().splitlines()[1] == {"in": "x [in],EI [N m^2],mass [g/in]",
                                                "m": "x [m],EI [N m^2],mass [kg/m]"}[unit]
    back, warnings = read_profile_csv(path)
    assert warnings == []
    for name in ("x_m", "ei_nm2", "mass_per_length_kg_m"):
        assert _close(getattr(back, name), getattr(profile, name)), name
    with pytest.raises(ValueError, match="'in' or 'm'"):
        write_profile_csv(profile, tmp_path / "q.csv", units="ft")


HEAD = "x [in],EI [N m^2],mass [g/in]\n"
BAD_PROFILES = {
    "non-numeric": (HEAD + "0,80,1.5\n10,abc,1.5\n20,70,1.4\n", 3, "EI [N m^2]", "not a finite number"),
    "nan": (HEAD + "0,80,1.5\n10,80,nan\n", 3, "mass [g/in]", "not a finite number"),
    "empty cell": (HEAD + "0,80,1.5\n,80,1.4\n", 3, "x [in]", "not a finite number"),
    "zero EI": (HEAD + "0,80,1.5\n10,0,1.5\n", 3, "EI [N m^2]", "not positive"),
    "negative mass": (HEAD + "0,80,1.5\n10,80,1.5\n20,80,-1\n", 4, "mass [g/in]", "not positive"),
    "x decreasing": (HEAD + "0,80,1.5\n20,80,1.5\n10,80,1.5\n", 4, "x [in]", "increase strictly"),
    "duplicate station": (HEAD + "0,80,1.5\n10,80,1.5\n10,70,1.5\n", 4, "x [in]", "duplicate station"),
    "from_tip back and forth": ("from_tip [in],EI [N m^2],mass [g/in]\n40,80,1.5\n20,80,1.5\n30,80,1.5\n0,80,1.5\n",
                                4, "from_tip [in]", "monotone"),
    "from_tip duplicate": ("from_tip [in],EI [N m^2],mass [g/in]\n0,80,1.5\n20,80,1.5\n20,80,1.5\n",
                           4, "from_tip [in]", "duplicate station"),
    "first station not the butt": (HEAD + "2,80,1.5\n10,80,1.5\n", 2, "x [in]", "x = 0"),
    "from_tip misses the tip": ("from_tip [in],EI [N m^2],mass [g/in]\n40,80,1.5\n20,80,1.5\n1,80,1.5\n",
                                4, "from_tip [in]", "from_tip = 0"),
    "too few values": (HEAD + "0,80,1.5\n10,80\n", 3, None, "3 columns"),
    "too many values": (HEAD + "0,80,1.5\n10,80,1.5,7\n", 3, None, "3 columns"),
    "unknown column": ("x [in],EI [N m^2],mass [g/in],diameter [mm]\n0,80,1.5,15\n10,80,1.5,14\n",
                       1, "diameter [mm]", "unknown column"),
    "unknown unit": ("x [ft],EI [N m^2],mass [g/in]\n0,80,1.5\n1,80,1.5\n", 1, "x [ft]", "[in]"),
    "unknown EI unit": ("x [in],EI [psi],mass [g/in]\n0,80,1.5\n1,80,1.5\n", 1, "EI [psi]", "[lbf in^2]"),
    "no unit": ("x,EI [N m^2],mass [g/in]\n0,80,1.5\n1,80,1.5\n", 1, "x", "unit in brackets"),
    "no mass column": ("x [in],EI [N m^2]\n0,80\n10,80\n", 1, None, "mass per length is needed"),
    "no EI column": ("x [in],mass [g/in]\n0,1.5\n10,1.5\n", 1, None, "no EI column"),
    "two station columns": ("x [in],from_tip [in],EI [N m^2],mass [g/in]\n0,10,80,1.5\n10,0,80,1.5\n",
                            1, "from_tip [in]", "second column"),
    "one row": (HEAD + "0,80,1.5\n", None, None, "at least 2"),
    "comments shift the lines": ("# measured 2024\n\n# by hand\n" + HEAD + "0,80,1.5\n\n10,80,x\n", 7,
                                 "mass [g/in]", "not a finite number"),
    "too long": (HEAD + "0,80,1.5\n200,80,1.5\n", 3, "x [in]", "the shaft's length of 200 in (5.08 m) is out of range"),
}


@pytest.mark.parametrize("case", sorted(BAD_PROFILES))
def test_bad_profile_files_name_the_line_and_column(tmp_path, case):
    text, line, column, message = BAD_PROFILES[case]
    path = _write(tmp_path, text)
    with pytest.raises(ProfileFileError) as info:
        read_profile_csv(path)
    err = info.value
    assert str(path) in str(err) and message in str(err)
    assert err.line == line and err.column == column
    if line is not None:
        assert f"line {line}" in str(err)
    if column is not None:
        assert f"column '{column}'" in str(err)


def test_unknown_column_lists_the_accepted_ones(tmp_path):
    with pytest.raises(ProfileFileError, match=r"x \[m, mm, cm, in\].*from_tip.*EI \[N m\^2.*mass \[kg/m"):
        read_profile_csv(_write(tmp_path, "station [in],EI [N m^2],mass [g/in]\n0,80,1.5\n1,80,1.5\n"))


def test_implausible_ei_is_a_warning_naming_the_line(tmp_path):
    path = _write(tmp_path, "# comment\n" + HEAD + "0,80,1.5\n10,0.5,1.5\n20,2000,1.5\n30,50,1.5\n")
    profile, warnings = read_profile_csv(path)
    assert profile.ei_nm2 == (80.0, 0.5, 2000.0, 50.0)
    assert len(warnings) == 2 and "line 4" in warnings[0] and "line 5" in warnings[1]
    assert all(str(path) in w and "plausible" in w for w in warnings)


# --- club files ---------------------------------------------------------------------------------
def _all_entries(profile: ShaftProfile) -> dict:
    entries = {k: float(i + 1) for i, k in enumerate(CLUB_KEYS)}
    entries.update(name="test club", source='a "quoted" source\nwith a new line', description="déjà vu",
                   swingweight="D2.5", shaft_profile=profile)
    return entries


def test_club_file_round_trip(tmp_path):
    profile = ShaftProfile((0.0, 0.5, 1.1), (110.5, 70.25, 31.0), (0.066, 0.058, 0.0512))
    entries = _all_entries(profile)
    path = tmp_path / "my club.toml"
    write_club_file(entries, path)
    assert (tmp_path / "my club-profile.csv").is_file()
    back = read_club_file(path)
    assert set(back) == set(CLUB_KEYS) | {"profile_warnings"} and back["profile_warnings"] == []
    for key in CLUB_KEYS:
        if key != "shaft_profile":
            assert back[key] == entries[key], key
    for name in ("x_m", "ei_nm2", "mass_per_length_kg_m"):
        assert _close(getattr(back["shaft_profile"], name), getattr(profile, name))
    write_club_file(back, tmp_path / "again.toml")   # what read gives, writes (profile_warnings dropped)
    assert read_club_file(tmp_path / "again.toml")["cpm"] == entries["cpm"]


def test_club_file_integers_are_numbers_and_keys_optional(tmp_path):
    path = _write(tmp_path, "length_in = 45\nhead_g = 200\n", "c.toml")
    assert read_club_file(path) == {"length_in": 45.0, "head_g": 200.0}
    assert read_club_file(_write(tmp_path, "", "empty.toml")) == {}


def test_club_file_profile_is_relative_to_the_file(tmp_path):
    (tmp_path / "shafts").mkdir()
    (tmp_path / "shafts" / "s.csv").write_text(HEAD + "0,80,1.5\n10,0.2,1.5\n")
    (tmp_path / "clubs").mkdir()
    path = _write(tmp_path, 'shaft_profile = "../shafts/s.csv"\n', "clubs/c.toml")
    entries = read_club_file(path)
    assert isinstance(entries["shaft_profile"], ShaftProfile)
    assert len(entries["profile_warnings"]) == 1 and "line 3" in entries["profile_warnings"][0]


BAD_CLUBS = {
    "unknown key": ("lenght_in = 45\n", "lenght_in", "the keys are name, source, description, length_in"),
    "string for a number": ('cpm = "245"\n', "cpm", "not a number"),
    "boolean for a number": ("head_g = true\n", "head_g", "not a number"),
    "array for a number": ("ei = [80, 90]\n", "ei", "not a number"),
    "number for swingweight": ("swingweight = 2\n", "swingweight", "not a string"),
    "bad swingweight": ('swingweight = "Z9"\n', "swingweight", "not a swingweight"),
    "number for name": ("name = 3\n", "name", "not a string"),
    "table": ("[shaft]\nei = 80\n", "shaft", "unknown key"),
    "missing profile": ('shaft_profile = "nowhere.csv"\n', "shaft_profile", "no profile CSV"),
    "number for profile": ("shaft_profile = 1\n", "shaft_profile", "not a string"),
    "not TOML": ("cpm = = 3\n", None, "not valid TOML"),
}


@pytest.mark.parametrize("case", sorted(BAD_CLUBS))
def test_bad_club_files_name_the_key(tmp_path, case):
    text, key, message = BAD_CLUBS[case]
    path = _write(tmp_path, text, "club.toml")
    with pytest.raises(ClubFileError) as info:
        read_club_file(path)
    assert str(path) in str(info.value) and message in str(info.value) and info.value.key == key
    if key is not None:
        assert f"key '{key}'" in str(info.value)


def test_bad_profile_in_a_club_file_names_the_csv_line(tmp_path):
    (tmp_path / "s.csv").write_text(HEAD + "0,80,1.5\n10,-3,1.5\n")
    with pytest.raises(ProfileFileError, match=r"s\.csv, line 3, column 'EI \[N m\^2\]'"):
        read_club_file(_write(tmp_path, 'shaft_profile = "s.csv"\n', "c.toml"))


def test_writing_bad_entries_names_the_key(tmp_path):
    with pytest.raises(ClubFileError, match="key 'colour'"):
        write_club_file({"colour": "red"}, tmp_path / "c.toml")
    with pytest.raises(ClubFileError, match="key 'cpm'"):
        write_club_file({"cpm": "fast"}, tmp_path / "c.toml")
    assert not (tmp_path / "c.toml").exists()


# --- presets ----------------------------------------------------------------------------------------
PRESETS = ["driver-L", "driver-R", "driver-R-profile", "driver-S", "driver-X", "iron-5", "iron-7", "iron-PW",
           "paper-ei60", "paper-ei70", "paper-ei80", "paper-ei90", "paper-ei100"]


def test_preset_names():
    assert preset_names() == PRESETS
    assert preset_path("DRIVER-r") == preset_path("driver-R") and preset_path("driver-R").is_file()
    with pytest.raises(ValueError, match="unknown club preset 'driver-Q'.*driver-L, driver-R, .*paper-ei100"):
        preset_path("driver-Q")


@pytest.mark.parametrize("name", PRESETS)
def test_every_preset_loads_and_says_where_it_comes_from(name):
    entries = read_preset(name)
    assert entries["name"] == name
    assert all(isinstance(entries[k], str) and len(entries[k]) > 10 for k in ("source", "description"))
    assert entries.get("profile_warnings", []) == []


@pytest.mark.parametrize("ei", [60, 70, 80, 90, 100])
def test_paper_presets_are_the_papers_clubs(ei):
    e = read_preset(f"paper-ei{ei}")
    club = Club(shaft_length_m=e["shaft_length"], shaft_mass_kg=e["shaft_mass"], shaft_ei_nm2=e["ei"],
                head_mass_kg=e["head_mass"])
    assert club == Club(shaft_ei_nm2=float(ei)) and "Suzuki & Inooka" in e["source"]


def test_the_profile_preset_is_a_realistic_tapered_shaft():
    p = read_preset("driver-R-profile")["shaft_profile"]
    assert math.isclose(p.length_m / 0.0254, 44.0157, rel_tol=1e-12)
    assert all(math.isclose(b - a, 2 * 0.0254, rel_tol=1e-9) for a, b in zip(p.x_m[:-2], p.x_m[1:-1]))
    assert math.isclose(p.ei_nm2[0] / p.ei_nm2[-1], 3.5, rel_tol=0.05)
    assert all(30.0 <= e <= 150.0 for e in p.ei_nm2) and list(p.ei_nm2) == sorted(p.ei_nm2, reverse=True)
    assert p.mass_per_length_kg_m[0] > p.mass_per_length_kg_m[-1] and abs(p.mass_kg - 0.065) < 0.002


def _measurements(e: dict) -> ClubMeasurements:
    """A club file's fitting-unit entries as ClubMeasurements (the test's own mapping)."""
    tip = e.get("tip_weight_g")
    return ClubMeasurements(length_m=e["length_in"] * 0.0254, head_mass_kg=e["head_g"] / 1000,
                            shaft_mass_kg=e["shaft_g"] / 1000, grip_mass_kg=e["grip_g"] / 1000,
                            frequency=FrequencyMeasurement(e["cpm"], e["clamp_in"] * 0.0254,
                                                           None if tip is None else tip / 1000),
                            shaft_profile=e.get("shaft_profile"))


@pytest.mark.parametrize("name", [n for n in PRESETS if not n.startswith("paper")])
def test_fitting_presets_give_the_frequency_they_state(name):
    entries = read_preset(name)
    meas = _measurements(entries)
    report = club_report(solve_club(meas).build, frequency=meas.frequency)
    assert math.isclose(report["frequency_cpm"], entries["cpm"], rel_tol=1e-6)
    assert abs(report["length_in"] - entries["length_in"]) < 1e-4   # the profile ends at 44.0157 in
    assert math.isclose(report["head_g"], entries["head_g"], rel_tol=1e-9)


# --- hostile files (issue 20, items 6 and 11) ---------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402

from flexswing.clubs.files import read_club_file as _read_club  # noqa: E402
from flexswing.core.specs import MAX_PROFILE_STATIONS  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(data=st.binary(min_size=1, max_size=400), prefix=st.sampled_from([b"", b"\xff\xfe", b"\xfe\xff", b"\xef\xbb\xbf"]))
def test_any_bytes_as_a_profile_give_a_profile_or_an_error_naming_the_file(tmp_path_factory, data, prefix):
    """Property: whatever bytes a profile CSV holds (binary, UTF-16, NULs, stray quotes), reading
    it gives a profile or a ProfileFileError naming the file, never a codec or csv error."""
    path = tmp_path_factory.mktemp("bytes") / "p.csv"
    path.write_bytes(prefix + data)
    try:
        read_profile_csv(path)
    except ProfileFileError as exc:
        assert str(exc).startswith(str(path))


def test_utf16_and_binary_profiles_name_the_file(tmp_path):
    path = tmp_path / "u16.csv"
    path.write_text(HEAD + "0,80,1.5\n10,70,1.5\n", encoding="utf-16")
    with pytest.raises(ProfileFileError, match=r"u16\.csv: is UTF-16 text.*save it as UTF-8"):
        read_profile_csv(path)
    (tmp_path / "b.csv").write_bytes(HEAD.encode() + b"0,80,1.5\n\x89PNG\xff\xfe\n")
    with pytest.raises(ProfileFileError, match=r"b\.csv, line 3: is not UTF-8 text"):
        read_profile_csv(tmp_path / "b.csv")


@pytest.mark.parametrize("length", [131_073, 600_000])
def test_a_field_too_long_is_an_error_naming_file_and_line(tmp_path, length):
    """Over the csv module's 131,072 characters a field raised _csv.Error; a line over four
    times that is not read at all (no MemoryError from one endless line)."""
    path = _write(tmp_path, HEAD + "0,80,1.5\n" + "10," + "7" * length + ",1.5\n")
    with pytest.raises(ProfileFileError, match=r"shaft\.csv, line 3: a (field|line) longer than"):
        read_profile_csv(path)


def test_profile_rows_are_bounded(tmp_path):
    """2,000 stations read; the 2,001st is an error on its line, before the rest of the file is read."""
    rows = "".join(f"{k * 0.02!r},80,1.5\n" for k in range(MAX_PROFILE_STATIONS))
    profile, _ = read_profile_csv(_write(tmp_path, HEAD + rows))
    assert len(profile.x_m) == MAX_PROFILE_STATIONS == 2000
    more = "".join(f"{k * 0.02!r},80,1.5\n" for k in range(MAX_PROFILE_STATIONS, 3 * MAX_PROFILE_STATIONS))
    with pytest.raises(ProfileFileError, match=r"line 2002: more than 2,000 stations"):
        read_profile_csv(_write(tmp_path, HEAD + rows + more, "long.csv"))


@settings(max_examples=30, deadline=None)
@given(length=st.floats(30.0, 50.0), head=st.floats(150.0, 250.0))
def test_a_club_file_with_a_bom_reads_as_without(tmp_path_factory, length, head):
    """Property: a TOML club file saved with a BOM (as Windows editors do) reads as the same file
    without it, as CSVs with a BOM always did."""
    folder = tmp_path_factory.mktemp("bom")
    text = f"length_in = {length!r}\nhead_g = {head!r}\n"
    (folder / "plain.toml").write_text(text, encoding="utf-8")
    (folder / "bom.toml").write_text(text, encoding="utf-8-sig")
    assert _read_club(folder / "bom.toml") == _read_club(folder / "plain.toml") == {"length_in": length,
                                                                                    "head_g": head}


def test_binary_and_utf16_club_files_name_the_file(tmp_path):
    (tmp_path / "u.toml").write_text("length_in = 45.0\n", encoding="utf-16")
    with pytest.raises(ClubFileError, match=r"u\.toml: is UTF-16 text"):
        _read_club(tmp_path / "u.toml")
    (tmp_path / "b.toml").write_bytes(b"length_in = 45.0\n\xc3\x28\n")
    with pytest.raises(ClubFileError, match=r"b\.toml: line 2 is not UTF-8 text"):
        _read_club(tmp_path / "b.toml")


_SECRET = st.text(alphabet="abcdefghijklmnopqrstuvwxyz0123456789:/._-$ ", min_size=6, max_size=60)


@settings(max_examples=60, deadline=None)
@given(secret=_SECRET, second=_SECRET)
def test_a_club_files_profile_never_echoes_another_files_content(tmp_path_factory, secret, second):
    """Property: a club file's shaft_profile resolves against the club file's folder (even through
    '..'), and a file there that is not a profile gives an error quoting none of its text."""
    root = tmp_path_factory.mktemp("echo")
    (root / "clubs").mkdir()
    (root / "other.txt").write_text(f"s3{secret}\n{second}\n")
    (root / "clubs" / "c.toml").write_text('shaft_profile = "../other.txt"\n')
    with pytest.raises(ProfileFileError) as info:
        _read_club(root / "clubs" / "c.toml")
    message = str(info.value)
    assert message.startswith(str(root / "clubs" / ".." / "other.txt"))
    assert f"s3{secret}".strip() not in message and (len(second.strip()) < 6 or second.strip() not in message)


@pytest.mark.parametrize("kind", ["fifo", "symlink_to_fifo", "directory"])
def test_a_club_files_profile_that_is_a_fifo_is_refused_at_once(tmp_path, kind):
    """A club file's shaft_profile naming a FIFO blocked for ever (--club-file, --shaft-profile: test_cli_common)."""
    import os

    os.mkfifo(tmp_path / "pipe")
    target = tmp_path / "p.csv"
    if kind == "fifo":
        os.replace(tmp_path / "pipe", target)
    elif kind == "symlink_to_fifo":
        os.symlink(tmp_path / "pipe", target)
    else:
        target.mkdir()
    (tmp_path / "c.toml").write_text('shaft_profile = "p.csv"\nlength_in = 45.0\nhead_g = 200.0\n')
    what = "a directory" if kind == "directory" else "a FIFO"
    with no_hang(5), pytest.raises(ProfileFileError, match=f"p.csv: is {what}, not a regular file"):
        _read_club(tmp_path / "c.toml")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(unit=st.sampled_from(["in", "m", "mm", "cm"]), kind=st.sampled_from(["x", "from_tip"]),
       length_m=st.floats(3.0001, 50.0), stations=st.integers(2, 6))
def test_a_profile_the_spec_refuses_is_told_in_the_files_words(tmp_path, unit, kind, length_m, stations):
    """'ShaftProfile.x_m[-1] = 3.023' was the message: now the file's line, column and unit."""
    from flexswing.clubs.files import ProfileFileError, read_profile_csv
    from flexswing.clubs.units import LENGTH_UNITS

    f = LENGTH_UNITS[unit]
    xs = [length_m / f * k / (stations - 1) for k in range(stations)]
    rows = "".join(f"{x!r},{100 - k},1.5\n" for k, x in enumerate(xs))
    path = tmp_path / "long.csv"
    path.write_text(f"{kind} [{unit}],EI [N m^2],mass [g/in]\n" + rows)
    with pytest.raises(ProfileFileError) as info:
        read_profile_csv(path)
    text = str(info.value)
    assert "ShaftProfile" not in text and "x_m" not in text, text
    line = 2 + (stations - 1 if kind == "x" else stations - 1)   # the last x, or the butt's (largest) from_tip
    assert f"line {line}, column '{kind} [{unit}]': the shaft's length of {xs[-1]:g} {unit}" in text, text
