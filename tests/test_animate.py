"""flexswing animate (flexswing.cli.animate): the files written read back with the frames and size they
should have; bad input is one line and exit 2; a swing without impact is animated with its status."""

from __future__ import annotations

import shutil
import subprocess

import pytest

import flexswing
from flexswing import animation
from flexswing.animation import SwingScene, frame_count, frame_times, gif_delay_cs
from flexswing.core.kinematics import drawn_end_s
from flexswing.cli.main import main
from flexswing.cli.swings import describe_status

FEW = ["--no-progress", "--fps", "30", "--slow-motion", "1"]   # the base case's 368 ms in 12 frames


@pytest.fixture(scope="module")
def base():
    return flexswing.simulate()


def test_a_gif_reads_back_with_its_frames_size_and_delay(tmp_path, capsys, base):
    from PIL import Image

    out = tmp_path / "swing.gif"
    assert main(["animate", *FEW, "--out", str(out)]) == 0
    line = capsys.readouterr().out.strip()
    n = frame_count(drawn_end_s(base), 30, 1)
    assert line.startswith(f"wrote {out} ({n} frames, 800x480 px") and "Pillow GIF writer" in line
    with Image.open(out) as im:
        assert im.n_frames == n == 13 and im.size == (800, 480)
        assert im.info["duration"] == 10 * gif_delay_cs(30) == 30
    assert not list(tmp_path.glob(".*partial*"))


@pytest.mark.slow   # ffmpeg and ffprobe run as subprocesses
@pytest.mark.skipif(not animation.ffmpeg_available(), reason="no ffmpeg: the MP4 writer needs it")
def test_an_mp4_reads_back_with_its_frames_and_size(tmp_path, capsys, base):
    out = tmp_path / "swing.mp4"
    still = tmp_path / "impact.png"
    assert main(["animate", *FEW, "--out", str(out), "--still", str(still)]) == 0
    assert "ffmpeg MP4 writer" in capsys.readouterr().out
    probe = shutil.which("ffprobe")
    if probe is None:
        pytest.skip("no ffprobe to read the MP4 back")
    shown = subprocess.run([probe, "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames,width,height,codec_name", "-of", "csv=p=0", str(out)],
                           capture_output=True, text=True, check=True).stdout.strip().split(",")
    assert shown == ["h264", "800", "480", str(frame_count(drawn_end_s(base), 30, 1))]
    from PIL import Image

    with Image.open(still) as im:
        assert im.size == (800, 480)


@pytest.mark.parametrize("flags, message", [
    (["--out", "swing.avi"], "--out swing.avi: an animation is NAME.mp4 (ffmpeg) or NAME.gif (Pillow), not '.avi'"),
    (["--out", "swing"], "not 'a name without an extension'"),
    (["--out", "s.gif", "--fps", "0"], "--fps = 0.0 is out of range: allowed (0, 240] frames per second"),
    (["--out", "s.gif", "--fps", "500"], "--fps = 500.0 is out of range"),
    (["--out", "s.gif", "--slow-motion", "-2"], "--slow-motion = -2.0 is out of range"),
    (["--out", "s.gif", "--exaggerate", "0.5"], "--exaggerate = 0.5 is out of range: allowed [1, 50]"),
    ([], "give --out NAME.mp4 or NAME.gif"),
    (["--out", "s.gif", "--shaft-model", "exact"], "--shaft-model exact: animate draws the modal shaft"),
    (["--out", "s.gif", "--slow-motion", "200"], "frames (368 ms of swing at --fps 60 x --slow-motion 200) is more "
                                                 "than the 3000 a GIF takes"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch, flags, message):
    monkeypatch.chdir(tmp_path)
    assert main(["animate", "--no-progress", *flags]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not list(tmp_path.iterdir())


def test_mp4_without_ffmpeg_asks_for_it_or_falls_back_when_allowed(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(animation, "ffmpeg_available", lambda: False)
    out = tmp_path / "swing.mp4"
    assert main(["animate", *FEW, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "MP4 needs ffmpeg (Debian: apt-get install ffmpeg); or give --out" in err
    assert main(["animate", *FEW, "--out", str(out), "--fallback-gif"]) == 0
    captured = capsys.readouterr()
    assert "not found: writing" in captured.err and "Pillow GIF writer" in captured.out
    assert not out.exists() and (tmp_path / "swing.gif").is_file()


def test_a_swing_without_impact_is_animated_to_its_end_with_its_status(tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "weak.gif"
    flags = ["--tmax", "5", "--end-time", "0.3"]
    assert main(["animate", *FEW, *flags, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "status no_impact" in err and "animated as far as it went" in err
    with Image.open(out) as im:
        assert im.n_frames == frame_count(0.3, 30, 1) == 10
    weak = flexswing.simulate(torque=flexswing.TrapezoidTorque(tmax_nm=5.0),
                              options=flexswing.SimulationOptions(end_time_s=0.3))
    line = describe_status(weak)
    scene = SwingScene([("weak", weak)], frame_times(drawn_end_s(weak), 30, 1), status_lines=[line])
    assert drawn_end_s(weak) == 0.3 and line.startswith("status no_impact")
    assert any(" ".join(t.get_text().split()) == line for t in scene.axes[0].texts)   # wrapped in its column
