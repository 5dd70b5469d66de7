"""Swinger files (TOML, beside club files) and the shipped swinger presets: a robot and three golfer types.

A swinger file holds the :class:`~flexswing.core.swingers.Swinger` fields at its top level
(``name``, ``kind``, ``peak_torque_nm``, ``family``, ``te_s``, ``t2_per_t1``, ``switch_fraction``,
``ramp_s``, ``source``, ``description``) and the links in a ``[robot]`` table (the
:class:`~flexswing.core.specs.Robot` fields: ``arm_length_m``, ``arm_mass_kg``, ...). A key not
given takes the Swinger's (or Robot's) default. docs/swingers.md gives the presets' sources.
"""

from __future__ import annotations

import dataclasses
import re
from importlib import resources
from pathlib import Path
from typing import Any

from flexswing.common.errors import SpecError
from flexswing.clubs.files import read_toml
from flexswing.core.specs import Robot
from flexswing.core.swingers import Swinger

SWINGER_FILE_BYTES = 64 * 1024   # a swinger file is a few lines: anything longer is not one
SWINGER_KEYS = tuple(f.name for f in dataclasses.fields(Swinger))
ROBOT_KEYS = tuple(f.name for f in dataclasses.fields(Robot))


class SwingerFileError(ValueError):
    """A swinger file that cannot be read: the message names the file and the key."""

    def __init__(self, path, message: str, key: str | None = None):
        self.path, self.key = str(path), key
        super().__init__(f"{self.path}" + (f", key '{key}'" if key is not None else "") + f": {message}")


def _value(path, key: str, value: Any, text: bool) -> Any:
    if text:
        if not isinstance(value, str):
            raise SwingerFileError(path, f"{value!r} is not a string", key)
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SwingerFileError(path, f"{value!r} is not a number", key)
    return float(value)


def swinger_from_data(data: dict, path) -> Swinger:
    """A Swinger from a swinger file's parsed TOML; SwingerFileError naming the key at fault."""
    text_keys = {"name", "kind", "family", "source", "description"}
    fields: dict[str, Any] = {}
    for key, value in data.items():
        if key == "robot":
            continue
        if key not in SWINGER_KEYS:
            raise SwingerFileError(path, "unknown key: the keys are " + ", ".join(SWINGER_KEYS), key)
        fields[key] = _value(path, key, value, key in text_keys)
    robot_data = data.get("robot", {})
    if not isinstance(robot_data, dict):
        raise SwingerFileError(path, "must be a table ([robot]) of the links' fields", "robot")
    links = {}
    for key, value in robot_data.items():
        if key not in ROBOT_KEYS:
            raise SwingerFileError(path, "unknown key: the [robot] keys are " + ", ".join(ROBOT_KEYS), f"robot.{key}")
        links[key] = _value(path, f"robot.{key}", value, False)
    try:
        robot = Robot(**links)
        return Swinger(**fields, robot=robot)
    except SpecError as exc:
        key = exc.field_name.split(".", 1)[-1]
        key = f"robot.{key}" if exc.field_name.startswith("Robot.") else key
        raise SwingerFileError(path, f"{exc.value!r} is out of range: allowed {exc.allowed}", key) from None


def read_swinger_file(path) -> Swinger:
    """The Swinger a swinger file describes (UTF-8 TOML). Raises SwingerFileError naming the file and the key."""
    path = Path(path)
    return swinger_from_data(read_toml(path, SwingerFileError, SWINGER_FILE_BYTES, "a swinger file"), path)


def _presets_dir() -> Path:
    return Path(str(resources.files("flexswing.clubs").joinpath("presets", "swingers")))


PRESET_ORDER = ("robot", "slow", "average", "fast")   # the paper's robot first, then the golfers by speed


def swinger_names() -> list[str]:
    """The shipped swinger presets: the paper's robot, then the golfer types from slow to fast.

    >>> swinger_names()
    ['robot', 'slow', 'average', 'fast']
    """
    found = [p.stem for p in _presets_dir().glob("*.toml")]
    return sorted(found, key=lambda n: (PRESET_ORDER.index(n) if n in PRESET_ORDER else len(PRESET_ORDER), n))


def swinger_preset_path(name: str) -> Path:
    """The swinger file of a preset (names match without regard to case); ValueError listing the presets."""
    names = {n.lower(): n for n in swinger_names()}
    if str(name).lower() not in names:
        raise ValueError(f"unknown swinger {name!r}: the presets are {', '.join(names.values())}, or give a swinger "
                         f"file (.toml)")
    return _presets_dir() / f"{names[str(name).lower()]}.toml"


def read_swinger_preset(name: str) -> Swinger:
    """A preset swinger by name (case aside); ValueError listing the presets."""
    return read_swinger_file(swinger_preset_path(name))


def read_swinger(text: str) -> Swinger:
    """``--swinger NAME|FILE``: a preset's name, or the path of a swinger file (anything ending in .toml or
    holding a path separator is a file)."""
    text = str(text)
    if text.lower().endswith(".toml") or re.search(r"[/\\]", text):
        return read_swinger_file(text)
    return read_swinger_preset(text)


__all__ = ["SwingerFileError", "read_swinger_file", "read_swinger_preset", "swinger_preset_path", "read_swinger",
           "swinger_names", "swinger_from_data", "SWINGER_KEYS", "ROBOT_KEYS"]
