"""flexswing.clubs.swingerfiles: the presets read (the golfers' links as Winter's segment table gives them), a
written file reads back, and every hostile file is a SwingerFileError naming the file (and the key)."""

from __future__ import annotations

import dataclasses
import json
import re
import tomllib

import pytest

from flexswing.clubs.swingerfiles import (SWINGER_FILE_BYTES, SwingerFileError, read_swinger, read_swinger_file,
                                          read_swinger_preset, swinger_from_data, swinger_names)
from flexswing.core.specs import Robot
from flexswing.core.swingers import Swinger

# Winter (2009), Table 4.1, per arm: segment mass / body mass, length / height, and the centre of mass and the
# radii of gyration as fractions of the segment's length (upper arm: about its proximal end; forearm: its centre
# of mass at 0.430 from the elbow, gyration 0.303 about it; hand: about the wrist, 0.587 of 0.108 H).
UPPER_ARM = {"mass": 0.028, "length": 0.186, "gyration_proximal": 0.542}
FOREARM = {"mass": 0.016, "length": 0.146, "com": 0.430, "gyration_com": 0.303}
HAND = {"mass": 0.006, "length": 0.108, "gyration_proximal": 0.587}

# The presets write two or three significant digits (slow's hands 0.0088 kg m^2 for 0.00885, fast's 0.0148 for
# 0.01486): within 1 %, which any other reading of the table (an inertia about the centre of mass, one arm) misses
# by far more.
ROUNDED = 1e-2


def _body(swinger: Swinger) -> tuple[float, float]:
    """(height m, mass kg) from the preset's description, '(1.78 m, 80 kg)'."""
    height, mass = re.search(r"\(([\d.]+) m, ([\d.]+) kg\)", swinger.description).groups()
    return float(height), float(mass)


def test_the_presets_are_the_robot_then_the_golfers_by_speed():
    assert swinger_names() == ["robot", "slow", "average", "fast"]
    presets = [read_swinger_preset(n) for n in swinger_names()]
    assert [s.kind for s in presets] == ["robot", "golfer", "golfer", "golfer"]
    assert presets[0].robot == Robot() and presets[0].family == "trapezoid"   # the paper's links, Table 1
    peaks = [s.peak_torque_nm for s in presets[1:]]
    assert peaks == sorted(peaks) and all(s.source for s in presets)
    assert read_swinger("AVERAGE") == presets[2]   # a preset's name, case aside


@pytest.mark.parametrize("name", ["slow", "average", "fast"])
def test_a_golfers_links_are_both_arms_and_hands_from_winters_table(name):
    """The arm: both upper arms and forearms, shoulder to wrist, its inertia about the shoulder (parallel
    axes); the grip part: both hands about the wrist."""
    s = read_swinger_preset(name)
    height, mass = _body(s)
    l_upper, l_fore = UPPER_ARM["length"] * height, FOREARM["length"] * height
    m_upper, m_fore = UPPER_ARM["mass"] * mass, FOREARM["mass"] * mass
    inertia = (m_upper * (UPPER_ARM["gyration_proximal"] * l_upper) ** 2
               + m_fore * ((FOREARM["gyration_com"] * l_fore) ** 2 + (l_upper + FOREARM["com"] * l_fore) ** 2))
    r = s.robot
    assert r.arm_length_m == pytest.approx(l_upper + l_fore, rel=ROUNDED)
    assert r.arm_mass_kg == pytest.approx(2 * (m_upper + m_fore), rel=ROUNDED)
    assert r.arm_inertia_kgm2 == pytest.approx(2 * inertia, rel=ROUNDED)
    assert r.grip_mass_kg == pytest.approx(2 * HAND["mass"] * mass, rel=ROUNDED)
    assert r.grip_inertia_kgm2 == pytest.approx(
        2 * HAND["mass"] * mass * (HAND["gyration_proximal"] * HAND["length"] * height) ** 2, rel=ROUNDED)


def _toml(swinger: Swinger) -> str:
    """A swinger file written from a Swinger's fields (strings as JSON strings, which TOML reads alike)."""
    d = swinger.to_dict()
    robot = d.pop("robot")
    lines = [f"{k} = {json.dumps(v) if isinstance(v, str) else repr(v)}" for k, v in d.items()]
    return "\n".join(lines + ["", "[robot]"] + [f"{k} = {v!r}" for k, v in robot.items()]) + "\n"


def test_a_written_file_reads_back_equal(tmp_path):
    s = dataclasses.replace(read_swinger_preset("fast"), name="mine \"quoted\"", te_s=0.035,
                            robot=Robot(arm_length_m=0.61, plane_tilt_rad=1.0))
    text = _toml(s)
    assert swinger_from_data(tomllib.loads(text), "mine.toml") == s
    path = tmp_path / "mine.toml"
    path.write_text(text, encoding="utf-8")
    assert read_swinger_file(path) == s and read_swinger(str(path)) == s


def test_keys_not_given_take_the_defaults(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text("peak_torque_nm = 80\n[robot]\narm_mass_kg = 6\n", encoding="utf-8")
    assert read_swinger(str(path)) == Swinger(peak_torque_nm=80.0, robot=Robot(arm_mass_kg=6.0))


@pytest.mark.parametrize("content, key, words", [
    (b"peak_torque_nm = = 3\n", None, "not valid TOML"),
    (b"peak = 100\n", "peak", "unknown key"),
    (b"[robot]\narm_len = 0.5\n", "robot.arm_len", "unknown key"),
    (b'peak_torque_nm = "lots"\n', "peak_torque_nm", "is not a number"),
    (b"peak_torque_nm = true\n", "peak_torque_nm", "is not a number"),
    (b"name = 5\n", "name", "is not a string"),
    (b"peak_torque_nm = -10\n", "peak_torque_nm", "out of range"),
    (b"family = 'sine'\n", "family", "out of range"),
    (b"[robot]\narm_length_m = 0\n", "robot.arm_length_m", "out of range"),
    (b"robot = 5\n", "robot", "must be a table"),
    (b"name = 'x'\x00\x01\x02\n", None, "binary"),
    (b"\xff\xfename = 'x'\n", None, "UTF-16"),
    (b"name = '\xe9'\n", None, "UTF-8"),
    (b"# " + b"x" * SWINGER_FILE_BYTES + b"\n", None, "not a swinger file"),
])
def test_a_hostile_file_is_one_error_naming_the_file_and_key(tmp_path, content, key, words):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(SwingerFileError) as info:
        read_swinger_file(path)
    message = str(info.value)
    assert message.startswith(str(path)) and words.lower() in message.lower() and "\n" not in message
    assert info.value.key == key and (key is None or f"key '{key}'" in message)


def test_a_folder_or_a_missing_file(tmp_path):
    with pytest.raises(SwingerFileError, match="not a regular file"):
        read_swinger_file(tmp_path)
    with pytest.raises(FileNotFoundError):   # open()'s own error: the command line says "no such file"
        read_swinger(str(tmp_path / "missing.toml"))


def test_an_unknown_preset_lists_the_presets():
    with pytest.raises(ValueError, match="the presets are robot, slow, average, fast"):
        read_swinger("nosuch")
