"""The atomic writer writes regular files only: a symlink's target, never a device, FIFO or directory.
Inputs are regular files (a FIFO or device refused at once, never opened to block); what is
written inside an output folder never goes through a link out of it; the folder's lock admits
one writer and names it to a second; a dangling-symlink folder is one clear line."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexswing.common.files import (LOCK_NAME, FolderInUseError, LocatedFileError, NotARegularFileError,
                                    atomic_write, folder_lock, open_input, output_folder, read_inside, write_inside)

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


# --- inputs: regular files only ----------------------------------------------------------------
@contextlib.contextmanager
def no_hang(seconds: int = 10):
    """Fail (not hang) when the block blocks: SIGALRM after ``seconds`` (a FIFO opened to read waits for ever)."""
    def stop(signum, frame):
        raise TimeoutError(f"blocked for {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


INPUT_KINDS = ("regular", "symlink_to_regular", "fifo", "symlink_to_fifo", "directory", "device", "missing")


def make_input(kind: str, base):
    """An input path of the given kind under base (``device``: /dev/null, the one device every POSIX system has)."""
    path = base / "in.csv"
    if kind in ("regular", "symlink_to_regular"):
        (base / "real.csv").write_text("a,b\n1,2\n")
    if kind in ("fifo", "symlink_to_fifo"):
        os.mkfifo(base / "pipe")
    if kind == "regular":
        os.replace(base / "real.csv", path)
    elif kind == "symlink_to_regular":
        os.symlink(base / "real.csv", path)
    elif kind == "fifo":
        os.replace(base / "pipe", path)
    elif kind == "symlink_to_fifo":
        os.symlink(base / "pipe", path)
    elif kind == "directory":
        path.mkdir()
    elif kind == "device":
        return "/dev/null"
    return path


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(INPUT_KINDS), text=st.booleans())
def test_an_input_is_opened_only_when_it_is_a_regular_file(tmp_path_factory, kind, text):
    """A FIFO (or a link to one), a device or a directory is refused at once, naming the file; never opened."""
    path = make_input(kind, tmp_path_factory.mktemp("in"))
    with no_hang(5):
        if kind == "missing":
            with pytest.raises(FileNotFoundError):
                open_input(path)
        elif kind in ("regular", "symlink_to_regular"):
            with open_input(path, text=text) as fh:
                assert fh.read() == ("a,b\n1,2\n" if text else b"a,b\n1,2\n")
        else:
            with pytest.raises(LocatedFileError) as err:
                open_input(path, text=text)
            what = {"fifo": "a FIFO", "symlink_to_fifo": "a FIFO", "directory": "a directory",
                    "device": "a character device"}[kind]
            assert str(err.value) == f"{path}: is {what}, not a regular file: give a file"


# --- outputs inside a folder ---------------------------------------------------------------------
TARGET_KINDS = ("missing", "regular", "link_out", "dangling_link", "fifo", "directory")
PARENT_KINDS = ("missing", "directory", "link_out", "file")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(parent=st.sampled_from(PARENT_KINDS), target=st.sampled_from(TARGET_KINDS), data=st.binary(max_size=64))
def test_a_write_inside_the_folder_never_leaves_it(tmp_path_factory, parent, target, data):
    """``DIR/sub/name``: written in place, or refused (a link, a FIFO, a directory there); what lies outside
    DIR is never changed, and a refused write leaves no temporary behind."""
    base = tmp_path_factory.mktemp("w")
    folder, outside = base / "out", base / "elsewhere"
    folder.mkdir()
    outside.mkdir()
    (outside / "name").write_bytes(b"precious")
    sub = folder / "sub"
    if parent == "directory":
        sub.mkdir()
    elif parent == "link_out":
        os.symlink(outside, sub)
    elif parent == "file":
        sub.write_bytes(b"x")
    if parent == "directory":
        path = sub / "name"
        if target == "regular":
            path.write_bytes(b"old")
        elif target == "link_out":
            os.symlink(outside / "name", path)
        elif target == "dangling_link":
            os.symlink(outside / "gone", path)
        elif target == "fifo":
            os.mkfifo(path)
        elif target == "directory":
            path.mkdir()
    refused = parent in ("link_out", "file") or (parent == "directory" and target not in ("missing", "regular"))
    with no_hang(5):
        if refused:
            with pytest.raises(NotARegularFileError, match="written in place, never through a link"):
                write_inside(folder, "sub/name", data)
            with pytest.raises(NotARegularFileError):
                read_inside(folder, "sub/name")
        else:
            assert write_inside(folder, "sub/name", data) == sub / "name"
            assert not (sub / "name").is_symlink() and read_inside(folder, "sub/name") == data
    assert (outside / "name").read_bytes() == b"precious" and sorted(p.name for p in outside.iterdir()) == ["name"]
    assert not [p for p in folder.rglob("*.partial")]


def test_read_inside_a_missing_file_is_none(tmp_path):
    assert read_inside(tmp_path, "chunks/none.parquet") is None
    with pytest.raises(ValueError, match="not a path inside"):
        write_inside(tmp_path, "../escape", b"x")


def test_a_dangling_symlink_folder_is_one_clear_line(tmp_path):
    """It was os.mkdir's '[Errno 17] File exists'; now it names the link and where it points."""
    os.symlink(tmp_path / "gone", tmp_path / "out")
    for path, start in ((tmp_path / "out", "is a symbolic link"), (tmp_path / "out" / "sub", "lies in ")):
        with pytest.raises(LocatedFileError) as err:
            output_folder(path)
        text = str(err.value)
        assert "\n" not in text and "Errno" not in text and text.startswith(f"{path}: {start}")
        assert repr(str(tmp_path / "gone")) in text
    (tmp_path / "file").write_text("x")
    with pytest.raises(LocatedFileError, match="exists and is not a directory"):
        output_folder(tmp_path / "file")
    assert output_folder(tmp_path / "a" / "b").is_dir()


# --- the folder's lock -------------------------------------------------------------------------------
def test_the_folder_lock_admits_one_writer_and_names_it_to_a_second(tmp_path):
    with folder_lock(tmp_path, "a test sweep") as info:
        held = json.loads((tmp_path / LOCK_NAME).read_text())
        assert held == info and held["pid"] == os.getpid() and held["host"] == socket.gethostname()
        with pytest.raises(FolderInUseError) as err:   # another open file description: refused, not waited for
            with folder_lock(tmp_path, "another"):
                pass
        text = str(err.value)
        assert "\n" not in text and f"a test sweep (pid {os.getpid()} on {socket.gethostname()}, since " in text
        assert err.value.holder["pid"] == os.getpid()
    assert not (tmp_path / LOCK_NAME).exists()            # released: the file goes
    with folder_lock(tmp_path):                            # and the folder is free again
        pass


def test_a_stale_lock_file_is_taken_over(tmp_path):
    """A lock file left by a holder that died (kill -9: no cleanup) holds no lock: the next writer takes it."""
    (tmp_path / LOCK_NAME).write_text(json.dumps({"pid": 2**22 + 12345, "host": socket.gethostname()}))
    with folder_lock(tmp_path) as info:
        assert json.loads((tmp_path / LOCK_NAME).read_text())["pid"] == os.getpid() == info["pid"]


@pytest.mark.slow   # a subprocess
def test_a_lock_held_by_a_killed_process_is_free_at_once(tmp_path):
    code = ("import sys, time; from flexswing.common.files import folder_lock\n"
            f"with folder_lock({str(tmp_path)!r}, 'victim'):\n    print('held', flush=True); time.sleep(60)\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (os.path.join(os.path.dirname(__file__), "..", "src"),
                                                                    os.environ.get("PYTHONPATH", "")) if p))
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout.readline().strip() == "held"
        with pytest.raises(FolderInUseError, match=f"victim \\(pid {proc.pid} on "):
            with folder_lock(tmp_path):
                pass
    finally:
        proc.kill()
        proc.wait()
    assert (tmp_path / LOCK_NAME).exists()                 # the file stays behind, stale
    with folder_lock(tmp_path) as info:
        assert info["pid"] == os.getpid()


def test_a_lock_file_that_is_a_link_is_refused(tmp_path):
    (tmp_path / "target").write_text("keep")
    os.symlink(tmp_path / "target", tmp_path / LOCK_NAME)
    with pytest.raises(NotARegularFileError, match="symbolic link"):
        with folder_lock(tmp_path):
            pass
    assert (tmp_path / "target").read_text() == "keep"
@settings(max_examples=50, deadline=None)
@given(st.text(max_size=60))
def test_printable_text_has_no_control_character_and_keeps_printable_text(text):
    from flexswing.common.files import printable

    out = printable(text)
    assert out.isprintable() or out == ""
    assert (out == text) == text.isprintable()
    assert printable("driver\x1b[31m\n") == "driver\\x1b[31m\\n"


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(["\x1b[2J", "\x07", "\u202e", "\x9b"]))
def test_a_header_cell_with_a_control_character_is_named_escaped_by_every_reader(tmp_path_factory, control):
    """The fuzz's last class (issue 20, item 12): a column the reader names in its error is shown
    escaped, by the profile, measured-swing and catalog readers alike."""
    from flexswing.clubs.files import read_profile_csv
    from flexswing.lab.swingfiles import read_measured_csv
    from flexswing.sweeps.catalogs import read_catalog

    folder = tmp_path_factory.mktemp("control")
    files = {
        read_profile_csv: ("shaft.csv", f"x [in],EI [N m^2],mass [g/in]{control}\n0,80,1.3\n44,80,1.3\n"),
        read_measured_csv: ("swing.csv", f"t [s],theta1 [rad]{control},theta2 [rad]\n0,0,0\n0.1,0.1,0.1\n"),
        read_catalog: ("clubs.csv", f"name,shaft-profile{control}\na,x.csv\n"),
    }
    for reader, (name, text) in files.items():
        path = folder / name
        path.write_text(text, encoding="utf-8", newline="")
        with pytest.raises(ValueError) as err:
            reader(path)
        assert str(err.value).isprintable(), (reader.__name__, str(err.value))
        assert repr(control)[1:-1] in str(err.value), (reader.__name__, str(err.value))
