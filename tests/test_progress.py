"""flexswing.common.progress: the one progress helper (a bar on a terminal, a line per step otherwise), its
total known before it starts, and the reports a long computation (a calibration) makes to it.

Issue 21, item 3: ``compare`` printed nothing for 111 s and a single-speed ``plan`` was silent
through its calibration; the command-line tests run the commands as a user does, stderr a pipe
(lines) or a terminal (a bar).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

import flexswing as fs
from flexswing.common.progress import Progress, listening, progress_mode, report
from flexswing.core.specs import SpecError


def test_progress_mode_reads_the_argument(monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    assert [progress_mode(p) for p in ("auto", True, False, None, "none", "bar", "lines")] == \
        ["none", "lines", "none", "none", "none", "bar", "lines"]
    with pytest.raises(SpecError, match="progress"):
        progress_mode("loud")


def test_lines_say_the_total_first_then_a_line_per_step(progress_lines):
    with Progress("lines", 3, desc="x", unit="step", intro="3 steps to go") as p:
        p.step(lambda k, total: f"step {k} of {total}")
        p.step()                       # a step without a line of its own
        p.step("the last")
    assert progress_lines == ["3 steps to go", "step 1 of 3", "the last"]
    assert p.done == 3


def test_a_bar_has_its_total_from_the_start(capsys):
    with Progress("bar", 4, desc="compare", unit="club") as p:
        assert p.bar.total == 4
        p.step("not printed: the bar moves")
        assert p.bar.n == 1
    err = capsys.readouterr().err
    assert "compare" in err and "1/4" in err and "not printed" not in err


def test_a_calibration_reports_its_tmax_values_total_first():
    from flexswing.planning.planner import CALIBRATION_STAGE, PlanBounds, calibrate

    seen = []
    bounds = PlanBounds(tmax_min_nm=60.0, tmax_max_nm=120.0)
    with listening(lambda stage, done, total: seen.append((stage, done, total))):
        calibrate(fs.Club(shaft_ei_nm2=97.25), bounds=bounds)   # a club no other test calibrates (the cache)
    totals = {t for _, _, t in seen}
    assert len(totals) == 1 and seen[0] == (CALIBRATION_STAGE, 0, totals.pop())
    assert [d for _, d, _ in seen] == list(range(len(seen))) and seen[-1][1] == seen[-1][2] > 1
    report("nobody listens", 1, 2)   # outside a block: nothing happens


def _flexswing(*argv, stderr_tty: bool = False) -> tuple[int, str, str]:
    env = dict(os.environ, PYTHONWARNINGS="ignore", COLUMNS="100")
    cmd = [sys.executable, "-m", "flexswing", *argv]
    if not stderr_tty:
        done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
        return done.returncode, done.stdout, done.stderr
    import pty

    import fcntl
    import struct
    import termios

    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))   # a terminal 100 wide
    try:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=follower, env=env, text=True)
        os.close(follower)
        chunks = []
        while True:
            try:
                data = os.read(leader, 4096)
            except OSError:   # the terminal closed: the command ended
                break
            if not data:
                break
            chunks.append(data)
        out = proc.stdout.read()
        proc.wait(timeout=600)
    finally:
        os.close(leader)
    return proc.returncode, out, b"".join(chunks).decode(errors="replace")


@pytest.mark.slow
def test_compare_says_how_many_clubs_then_each_one_planned():
    code, out, err = _flexswing("compare", "--club", "driver-L", "--club", "driver-R", "--head-speed", "40")
    assert code == 0, err
    lines = err.splitlines()
    assert lines[0] == "flexswing compare: planning 2 clubs for 40 m/s", err
    assert lines[1:3] == ["flexswing compare: planned driver-L (1 of 2)", "flexswing compare: planned driver-R (2 of 2)"]
    assert "(1 of 2)" not in out
    code, _, err = _flexswing("compare", "--club", "driver-L", "--head-speed", "40", "--no-progress")
    assert code == 0 and "planned" not in err


@pytest.mark.slow
def test_a_single_speed_plan_says_its_calibration_starts_and_ends():
    code, out, err = _flexswing("plan", "--head-speed", "38", "--ei", "100")
    assert code == 0, err
    start = re.search(r"^flexswing plan: calibrating the club: posture roots at (\d+) Tmax values$", err, re.M)
    end = re.search(r"^flexswing plan: calibrated \((\d+) of (\d+) Tmax values\)$", err, re.M)
    assert start and end and start.group(1) == end.group(1) == end.group(2), err
    assert "calibrat" not in out


@pytest.mark.slow
def test_on_a_terminal_the_calibration_is_a_bar():
    code, out, err = _flexswing("plan", "--head-speed", "38", "--ei", "100", stderr_tty=True)
    assert code == 0, err
    assert re.search(r"calibrating: 100%\|.*\| (\d+)/\1 ", err), err
    assert "flexswing plan: calibrated" not in err   # the bar, not the lines
