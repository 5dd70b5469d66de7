"""flexswing.simulator.warmup: the background compile's process fills numba's cache under a lock.

The lock file holds the holder's pid and start time (compiled._lock_is_held reads its age);
a second process finding the lock held does nothing. Run here in this process, on a lock in
a temporary directory (test_compiled starts the real background process on an empty cache).
"""

from __future__ import annotations

import fcntl
import os
import time

import pytest

from flexswing.simulator import compiled, warmup


@pytest.fixture
def lock_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(warmup, "cache_directory", lambda: tmp_path)
    monkeypatch.setitem(compiled._state, "ready", compiled._state["ready"])   # restored after the test
    return tmp_path


def test_the_lock_file_holds_the_pid_and_the_start_time(lock_dir):
    (lock_dir / compiled.LOCK_NAME).write_text("4242 1\n")        # a stale holder's line is replaced
    before = time.time()
    assert warmup._main() == 0
    after = time.time()
    pid, started = (lock_dir / compiled.LOCK_NAME).read_text().split()
    assert int(pid) == os.getpid()
    assert before - 0.5 <= float(started) <= after + 0.5          # whole seconds, rounded
    assert compiled._state["ready"]                               # the kernels are taken as compiled
    with open(lock_dir / compiled.LOCK_NAME, "a") as handle:      # and the lock is free again
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)


def test_a_held_lock_means_another_process_compiles(lock_dir, monkeypatch):
    def compile_again():
        raise AssertionError("compiled although another process holds the lock")

    monkeypatch.setattr(warmup, "compile_single_swing_kernels", compile_again)
    path = lock_dir / compiled.LOCK_NAME
    path.write_text("4242 1700000000\n")
    with open(path, "a") as holder:
        fcntl.flock(holder, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert warmup._main() == 0
    assert path.read_text() == "4242 1700000000\n"              # the holder's line untouched


def test_no_cache_directory_no_compile(monkeypatch):
    monkeypatch.setattr(warmup, "cache_directory", lambda: None)
    assert warmup._main() == 1


def test_the_compile_runs_the_base_case(lock_dir):
    seconds = warmup.compile_single_swing_kernels()
    assert seconds > 0.0 and compiled._state["ready"]
