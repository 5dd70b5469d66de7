"""The atomic writer writes regular files only: a symlink's target, never a device, FIFO or directory."""

from __future__ import annotations

import os

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexswing.common.files import NotARegularFileError, atomic_write

KINDS = ("missing", "regular", "symlink_to_regular", "dangling_symlink", "fifo", "directory", "symlink_to_dir")


def _make(kind: str, base) -> tuple:
    """A path of the given kind under base, and what must be true of it afterwards."""
    path = base / "out.txt"
    if kind == "regular":
        path.write_text("old")
    elif kind in ("symlink_to_regular", "dangling_symlink", "symlink_to_dir"):
        target = base / ("target_dir" if kind == "symlink_to_dir" else "target.txt")
        if kind == "symlink_to_regular":
            target.write_text("old")
        if kind == "symlink_to_dir":
            target.mkdir()
        os.symlink(target, path)
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    return path


@pytest.mark.slow   # fuzzing
@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from(KINDS), text=st.text(max_size=200))
def test_atomic_write_writes_regular_files_and_refuses_the_rest(tmp_path_factory, kind, text):
    base = tmp_path_factory.mktemp("w")
    path = _make(kind, base)
    was_link = path.is_symlink()
    if kind in ("fifo", "directory", "symlink_to_dir"):
        with pytest.raises(NotARegularFileError, match="only regular files are written"):
            atomic_write(path, text)
        assert path.is_symlink() == was_link and not path.resolve().is_file()   # untouched
        return
    atomic_write(path, text)
    assert path.is_symlink() == was_link          # a link stays a link: its target is written
    assert path.resolve().read_bytes() == text.encode("utf-8")
    assert not [p for p in base.iterdir() if p.name.endswith(".partial")]


def test_devices_are_refused_not_replaced():
    if not os.path.exists("/dev/null"):
        pytest.skip("no /dev/null")
    with pytest.raises(NotARegularFileError, match="character device"):
        atomic_write("/dev/null", "x")
    assert os.path.exists("/dev/null") and not os.path.isfile("/dev/null")


def test_an_empty_path_is_refused():
    with pytest.raises(NotARegularFileError, match="empty path"):
        atomic_write("", "x")


@settings(max_examples=50, deadline=None)
@given(st.text(max_size=60))
def test_printable_text_has_no_control_character_and_keeps_printable_text(text):
    from flexswing.common.files import printable

    out = printable(text)
    assert out.isprintable() or out == ""
    assert (out == text) == text.isprintable()
    assert printable("driver\x1b[31m\n") == "driver\\x1b[31m\\n"
