"""flexswing.lab.swingfiles: measured-swing CSVs (units in the header, SI inside), exact round trips, errors by line and column.

The record written and read back is the virtual robot's swing of tests/test_identify.py.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from flexswing.lab.swingfiles import LowSampleRateWarning, SwingFileError, read_measured_csv, write_measured_csv
from flexswing.lab.virtual_robot import MeasuredSwing
from test_identify import measured


def test_csv_round_trip_is_exact(tmp_path):
    m = measured("A: EI 86.4, stiffened")
    path = tmp_path / "swing.csv"
    write_measured_csv(path, m)
    back = read_measured_csv(path)
    for name in ("time_s", "theta1_rad", "theta2_rad", "torque_nm", "tip_deflection_m"):
        np.testing.assert_array_equal(getattr(back, name), getattr(m, name))
    assert back.release_time_s == m.release_time_s
    bare = MeasuredSwing(m.time_s, m.theta1_rad, m.theta2_rad, m.torque_nm)
    write_measured_csv(path, bare)
    again = read_measured_csv(path)
    assert again.tip_deflection_m is None and again.release_time_s is None
    assert "release_time" not in path.read_text()


def test_csv_units_are_converted_to_si(tmp_path):
    rows = "\n".join(f"{k},{90.0 + k},{2.0 * k},{10.0 * k},{0.5 * k}" for k in range(12))
    path = tmp_path / "lab.csv"
    path.write_text("# a lab log\n# release_time [ms] = 5.5\n"
                    f"time [ms], Theta1 [deg], theta2 [deg], torque [Nm], tip-deflection [mm]\n{rows}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error", LowSampleRateWarning)   # 1 kHz: no warning
        m = read_measured_csv(path)
    assert m.time_s[3] == pytest.approx(3e-3)
    assert m.theta1_rad[0] == pytest.approx(math.pi / 2)
    assert m.theta2_rad[2] == pytest.approx(math.radians(4.0))
    assert m.torque_nm[4] == 40.0
    assert m.tip_deflection_m[2] == pytest.approx(1e-3)
    assert m.release_time_s == pytest.approx(5.5e-3)


def test_a_record_below_500_hz_warns(tmp_path):
    rows = "\n".join(f"{k * 0.004},{1.57},{0.0},{1.0}" for k in range(20))
    path = tmp_path / "slow.csv"
    path.write_text(f"t [s],theta1 [rad],theta2 [rad],torque [N m]\n{rows}\n")
    with pytest.warns(LowSampleRateWarning, match="250 Hz"):
        m = read_measured_csv(path)
    assert m.sample_hz == pytest.approx(250.0)


GOOD_HEADER = "t [s],theta1 [rad],theta2 [rad],torque [N m]"


def _rows(n=12, start=0):
    return [f"{k * 0.001},1.5,0.1,10" for k in range(start, start + n)]


@pytest.mark.parametrize("lines, where, what", [
    (["t [s],theta1 [rad],theta2 [rad],force [N]"] + _rows(), "line 1", "no torque column"),
    (["t [s],theta1 [rad],theta2 [rad],force [N]"] + _rows(), "line 1", "(the others, 'force [N]', are not read)"),
    (["t [s],theta1,theta2 [rad],torque [N m]"] + _rows(), "line 1, column 'theta1'", "unit in brackets"),
    (["t [min],theta1 [rad],theta2 [rad],torque [N m]"] + _rows(), "line 1, column 't [min]'", "unknown unit"),
    (["t [s],theta1 [rad],theta2 [rad]"] + [r.rsplit(",", 1)[0] for r in _rows()], "line 1", "no torque column"),
    (["t [s],theta1 [rad],theta1 [deg],theta2 [rad],torque [N m]"], "line 1, column 'theta1 [deg]'", "second"),
    ([GOOD_HEADER] + _rows(5) + ["0.005,1.5,x,10"] + _rows(6, 6), "line 7, column 'theta2 [rad]'", "not a finite"),
    ([GOOD_HEADER] + _rows(5) + ["0.003,1.5,0.1,10"] + _rows(6, 6), "line 7, column 't [s]'", "increase strictly"),
    ([GOOD_HEADER] + _rows(4) + ["0.004,1.5,0.1"] + _rows(7, 5), "line 6", "3 values where the header has 4"),
    ([GOOD_HEADER] + _rows(5), None, "5 data row(s)"),
    (["# release_time = 0.1", GOOD_HEADER] + _rows(), "line 1", "needs its unit"),
    (["# release_time [s] = 0.5", GOOD_HEADER] + _rows(), "line 1", "after the record's end"),
    (["# release_time [s] = soon", GOOD_HEADER] + _rows(), "line 1", "not a time"),
    (["# only comments"], None, "no header row"),
])
def test_bad_files_name_the_line_and_the_column(tmp_path, lines, where, what):
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SwingFileError) as err:
        read_measured_csv(path)
    text = str(err.value)
    assert text.startswith(str(path)), text
    assert what in text, text
    if where is not None:
        assert where in text, text


# --- hostile files (issue 20, items 6 and 11) ---------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402

from flexswing.lab.swingfiles import MAX_SAMPLES  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(data=st.binary(min_size=1, max_size=400), prefix=st.sampled_from([b"", b"\xff\xfe", b"\xef\xbb\xbf"]))
def test_any_bytes_as_a_measured_swing_give_a_swing_or_an_error_naming_the_file(tmp_path_factory, data, prefix):
    """Property: binary, UTF-16 or garbled bytes give a SwingFileError naming the file, never a codec error."""
    path = tmp_path_factory.mktemp("bytes") / "m.csv"
    path.write_bytes(prefix + data)
    try:
        read_measured_csv(path)
    except SwingFileError as exc:
        assert str(exc).startswith(str(path))


def test_a_long_field_and_too_many_rows_name_file_and_line(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("\n".join([GOOD_HEADER] + _rows(3) + ["0.003," + "1" * 140_000 + ",0.1,10"]) + "\n")
    with pytest.raises(SwingFileError, match=r"m\.csv, line 5: a field longer than 131,072 characters"):
        read_measured_csv(path)
    assert MAX_SAMPLES == 200_000
    rows = (f"{k * 1e-4!r},1.5,0.1,10\n" for k in range(MAX_SAMPLES + 5))
    path.write_text(GOOD_HEADER + "\n" + "".join(rows))
    with pytest.raises(SwingFileError, match=rf"line {MAX_SAMPLES + 2}: more than 200,000 samples"):
        read_measured_csv(path)


def _synthetic(n: int = 200, dt: float = 1e-3) -> MeasuredSwing:
    t = np.arange(n) * dt
    return MeasuredSwing(t, math.pi / 2 + 3 * t**2, 2 * t**2, 100 * np.sin(20 * t) ** 2, 1e-3 * t)


@settings(max_examples=40, deadline=None)
@given(pre=st.integers(1, 120), shift=st.floats(0.0, 0.999))
def test_pre_trigger_samples_are_dropped_and_the_record_starts_at_the_trigger(tmp_path_factory, pre, shift):
    """A logger's record from -0.1 s: read from t = 0 (it raised 'TorqueProfile.times_s[0]' when identified)."""
    m, dt = _synthetic(), 1e-3
    path = tmp_path_factory.mktemp("pre") / "swing.csv"
    t = np.concatenate([(np.arange(-pre, 0) + shift) * dt, m.time_s + shift * dt])   # the trigger between samples
    f = lambda a, lead: np.concatenate([np.full(pre, lead), np.interp(t[pre:], m.time_s, a)])  # noqa: E731
    cols = [t, f(m.theta1_rad, m.theta1_rad[0]), f(m.theta2_rad, 0.0), f(m.torque_nm, 0.0),
            f(m.tip_deflection_m, 0.0)]
    rows = "".join(",".join(repr(float(c[k])) for c in cols) + "\n" for k in range(len(t)))
    path.write_text("t [s],theta1 [rad],theta2 [rad],torque [N m],tip_deflection [m]\n" + rows)
    back = read_measured_csv(path)
    assert back.time_s[0] == 0.0 and np.all(back.time_s >= 0.0)
    kept = t[t >= 0.0]
    assert len(back.time_s) == len(kept) + (0 if kept[0] == 0.0 else 1)
    # the sample at the trigger lies on the line between its neighbours (rounding: 1e-15 of the values)
    for got, col in ((back.theta1_rad, cols[1]), (back.torque_nm, cols[3])):
        assert got[0] == pytest.approx(np.interp(0.0, t, col), rel=1e-12, abs=1e-12)
    assert back.time_s[1:] == pytest.approx(kept[1:] if kept[0] == 0.0 else kept, rel=1e-15)
    assert back.torque_profile().times_s[0] == 0.0            # what an identification swings


def test_a_record_only_before_the_trigger_is_an_error_naming_the_file(tmp_path):
    path = tmp_path / "swing.csv"
    path.write_text("t [s],theta1 [rad],theta2 [rad],torque [N m]\n"
                    + "".join(f"{-0.1 + k * 1e-3!r},1.57,0,0\n" for k in range(30)))
    with pytest.raises(SwingFileError, match="0 sample\\(s\\) from the trigger"):
        read_measured_csv(path)
    from flexswing.core.specs import SpecError

    with pytest.raises(SpecError, match="times from the trigger"):
        MeasuredSwing(np.arange(20) * 1e-3 - 0.005, np.zeros(20), np.zeros(20), np.zeros(20))


# --- the way into identify and implausible files (issue 21, items 4 and 5) -----------------------
from flexswing.core.specs import SpecError  # noqa: E402
from flexswing.lab.swingfiles import IgnoredColumnsWarning  # noqa: E402


def _write(path, header: str, columns) -> None:
    """A CSV of ``columns`` (one array each) under ``header``, every digit."""
    rows = "".join(",".join(repr(float(c[k])) for c in columns) + "\n" for k in range(len(columns[0])))
    path.write_text(header + "\n" + rows)


def test_extra_columns_are_ignored_with_a_note_naming_them(tmp_path):
    """simulate --csv's histories (omega1, head_speed, ...) around the measured columns: read, with a note."""
    m = _synthetic()
    path = tmp_path / "sim.csv"
    _write(path, "time [s],theta1 [rad],theta2 [rad],omega1 [rad/s],omega2 [rad/s],tip_deflection [m],"
                 "head_speed [m/s],head_x [m],torque [N m],wrist_locked [-]",
           [m.time_s, m.theta1_rad, m.theta2_rad, 6 * m.time_s, 4 * m.time_s, m.tip_deflection_m, 3 * m.time_s,
            m.time_s, m.torque_nm, np.ones(m.time_s.size)])
    with pytest.warns(IgnoredColumnsWarning) as caught:
        back = read_measured_csv(path)
    note = str(caught[0].message)
    assert note.startswith(f"{path}: ignored 5 column(s)") and "'omega1 [rad/s]'" in note and "\n" not in note
    assert "'wrist_locked [-]'" not in note and "and 1 more" in note     # at most four named
    for name in ("time_s", "theta1_rad", "theta2_rad", "torque_nm", "tip_deflection_m"):
        np.testing.assert_array_equal(getattr(back, name), getattr(m, name))


def test_the_path_comes_first_as_in_to_csv_and_the_old_order_still_works(tmp_path):
    m = measured("A: EI 86.4, stiffened")
    new, old = tmp_path / "new.csv", tmp_path / "old.csv"
    write_measured_csv(new, m, notes=["a note", "another\nline"])
    write_measured_csv(m, old)
    text = new.read_text()
    assert "# a note\n" in text and "# another\\nline\n" in text    # a note is one comment line
    assert text.replace("# a note\n", "").replace("# another\\nline\n", "") == old.read_text()
    np.testing.assert_array_equal(read_measured_csv(new).theta2_rad, m.theta2_rad)
    with pytest.raises(SpecError, match="a MeasuredSwing"):
        write_measured_csv(new, "not a swing")


def _implausible(path, unit_t="s", unit_angle="rad", t=1.0, th1=1.0, th2=1.0, torque=1.0, swap=None):
    """The synthetic swing written with its numbers scaled (another unit than the header's) or two rows swapped."""
    m = _synthetic()
    club = 120.0 * m.time_s ** 2          # the club turns 4.75 rad, as a swing's does
    cols = [m.time_s * t, m.theta1_rad * th1, club * th2, m.torque_nm * torque]
    if swap is not None:
        cols[0] = cols[0].copy()
        cols[0][[swap, swap + 1]] = cols[0][[swap + 1, swap]]
    _write(path, f"t [{unit_t}],theta1 [{unit_angle}],theta2 [{unit_angle}],torque [N m]", cols)


DEG = 180.0 / math.pi


@pytest.mark.parametrize("change, line, column, what", [
    (dict(th1=DEG, th2=DEG), 2, "theta1 [rad]", "the swing starts at theta1 = 90 rad, where the robot starts at "
                                                "1.571 rad (within 0.2 rad); 90 looks like degrees: 1.571 rad?"),
    (dict(th2=DEG), None, "theta2 [rad]", "more than two turns (12.57 rad) in a swing; "),
    (dict(unit_angle="deg"), 2, "theta1 [deg]", "1.5708 looks like radians: 1.571 rad?"),
    (dict(t=1000.0), 201, "t [s]", "the record lasts 199 s from the trigger, where a swing lasts a fraction of a "
                                   "second (0.005 to 5 s); 199 looks like milliseconds: 0.199 s?"),
    (dict(unit_t="ms"), 201, "t [ms]", "0.199 looks like seconds: 0.199 s?"),
    (dict(swap=50), 53, "t [s]", "t 0.05 s after 0.051 s: times must increase strictly"),
    (dict(torque=100.0), None, "torque [N m]", "beyond the drive's range (the most the planner commands, 500 N m); "),
])
def test_implausible_files_name_the_file_the_column_and_the_likely_cause(tmp_path, change, line, column, what):
    """Degrees under [rad], milliseconds under [s], ...: one line naming the file, the line and the column."""
    path = tmp_path / "lab.csv"
    _implausible(path, **change)
    with pytest.raises(SwingFileError) as err:
        read_measured_csv(path)
    text = str(err.value)
    where = f"{path}, line {line if line is not None else ''}"
    assert text.startswith(where) and f", column '{column}': " in text and what in text and "\n" not in text, text
    if column == "theta2 [rad]":
        assert "looks like degrees" in text, text
    if column == "torque [N m]":
        assert "looks like N cm" in text, text


def test_the_start_posture_is_the_robots(tmp_path):
    """A robot that starts elsewhere says so (start_posture_rad): the check is against its start."""
    m = _synthetic()
    path = tmp_path / "low.csv"
    _write(path, "t [s],theta1 [rad],theta2 [rad],torque [N m]",
           [m.time_s, m.theta1_rad - 1.0, m.theta2_rad, m.torque_nm])
    with pytest.raises(SwingFileError, match="where the robot starts at 1.571 rad"):
        read_measured_csv(path)
    back = read_measured_csv(path, start_posture_rad=(math.pi / 2 - 1.0, 0.0))
    assert back.theta1_rad[0] == pytest.approx(math.pi / 2 - 1.0)
