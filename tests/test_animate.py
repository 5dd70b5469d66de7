"""flexswing animate (flexswing.animation, flexswing.cli.animate): what each frame draws is the model's
swing, and the files written read back with the frames and size they should have."""

from __future__ import annotations

import math
import shutil
import subprocess

import numpy as np
import pytest

import flexswing
from flexswing import animation
from flexswing.animation import SwingScene, frame_count, frame_times, gif_delay_cs, swing_end_s
from flexswing.cli.main import main
from flexswing.cli.swings import describe_status
from flexswing.plot import COLOURS

FEW = ["--no-progress", "--fps", "30", "--slow-motion", "1"]   # the base case's 368 ms in 12 frames


@pytest.fixture(scope="module")
def base():
    return flexswing.simulate()


@pytest.fixture(scope="module")
def stiff():
    return flexswing.simulate(club=flexswing.Club(shaft_ei_nm2=200.0))


def _stored_steps(result, n: int = 6) -> np.ndarray:
    """Indices of stored steps spread over the swing before impact (where the histories are the kernel's)."""
    before = np.flatnonzero(result.time_s < result.impact_time_s)
    return before[np.linspace(0, len(before) - 1, n).round().astype(int)]


def _tip_normal_offset_m(drawn_shaft: np.ndarray, theta2: float) -> float:
    """The drawn tip's distance from the undeflected shaft's line (through the drawn root, along theta2)."""
    normal = np.array([-math.sin(theta2), math.cos(theta2)])
    return float((drawn_shaft[-1] - drawn_shaft[0]) @ normal)


def test_frame_times_are_the_slowed_frame_rate_up_to_impact():
    t = frame_times(0.5, 60, 20)   # the case: a 0.5 s swing at 60 fps, x20: 600 steps of 1/1200 s
    assert len(t) == frame_count(0.5, 60, 20) == 601
    np.testing.assert_allclose(np.diff(t), 1.0 / 1200.0, rtol=1e-9)
    assert t[0] == 0.0 and t[-1] == 0.5
    t = frame_times(0.3684, 30, 1)   # an end between two frames is a last, shorter step
    assert len(t) == 13 and t[-1] == 0.3684 and t[-2] == pytest.approx(11 / 30)
    assert gif_delay_cs(60) == 2 and gif_delay_cs(30) == 3 and gif_delay_cs(240) == 2


@pytest.mark.parametrize("layout", ["overlay", "side-by-side"])
def test_each_frame_draws_the_head_and_the_tip_where_the_kernel_puts_them(base, stiff, layout):
    """At stored steps, the drawn head circle's centre is the kernel's head_x_m/head_y_m and the drawn
    shaft's tip is off the shaft's line by the kernel's tip_deflection_m: to a pixel of the written
    frame (in fact to 1e-6 px), and the rendered frame has the club's colour at that pixel."""
    swings = (base, stiff)
    times = np.union1d(*[r.time_s[_stored_steps(r)] for r in swings])   # each club's own steps (after release
    scene = SwingScene([("base", base), ("stiff", stiff)], times, layout=layout)   # they differ)
    width, height = scene.frame_size_px()
    assert (width, height) == ((800, 480) if layout == "overlay" else (1220, 480))
    for club, result in enumerate(swings):
        for i in _stored_steps(result):
            k = int(np.flatnonzero(times == result.time_s[i])[0])
            d = scene.drawn(k, club)
            to_px = scene.axes[club].transData.transform
            head_px = to_px([[result.history("head_x_m")[i], result.history("head_y_m")[i]]])[0]
            assert np.max(np.abs(d["head_centre_px"] - head_px)) < 1.0
            np.testing.assert_allclose(d["head_centre"], [result.history("head_x_m")[i],
                                                          result.history("head_y_m")[i]], atol=1e-9)
            offset = _tip_normal_offset_m(d["shaft"], result.history("theta2_rad")[i])
            assert abs(offset - result.history("tip_deflection_m")[i]) / d["m_per_px"] < 1.0
            assert offset == pytest.approx(result.history("tip_deflection_m")[i], abs=1e-9)
            if layout == "overlay" and club == 0:
                continue   # overlaid, the later club's head may cover this one's (at the start they coincide)
            rgba = np.asarray(scene.render(k)).reshape(height, width, 4)
            x, y = np.round(d["head_centre_px"]).astype(int)
            colour = tuple(int(COLOURS[club][j:j + 2], 16) for j in (1, 3, 5))
            assert np.max(np.abs(rgba[height - 1 - y, x, :3].astype(int) - colour)) <= 2
    if layout == "side-by-side":   # one scale: the same metres per pixel in both panels
        assert scene.axes[0].get_xlim() == scene.axes[1].get_xlim()
        assert scene.drawn(0, 0)["m_per_px"] == pytest.approx(scene.drawn(0, 1)["m_per_px"], rel=1e-12)


def test_exaggeration_multiplies_the_drawn_deflection_and_says_so(base):
    steps = _stored_steps(base, 3)[1:]
    scene = SwingScene([("base", base)], base.time_s[steps], exaggerate=3.0)
    texts = " ".join(t.get_text() for ax in scene.axes for t in ax.texts)
    assert "exaggerated x3" in texts
    for k, i in enumerate(steps):
        offset = _tip_normal_offset_m(scene.drawn(k)["shaft"], base.history("theta2_rad")[i])
        assert offset == pytest.approx(3.0 * base.history("tip_deflection_m")[i], rel=1e-9)
    assert "to scale" in " ".join(t.get_text() for t in SwingScene([("base", base)], [0.1]).axes[0].texts)


def test_a_gif_reads_back_with_its_frames_size_and_delay(tmp_path, capsys, base):
    from PIL import Image

    out = tmp_path / "swing.gif"
    assert main(["animate", *FEW, "--out", str(out)]) == 0
    line = capsys.readouterr().out.strip()
    n = frame_count(swing_end_s(base), 30, 1)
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
    assert shown == ["h264", "800", "480", str(frame_count(swing_end_s(base), 30, 1))]
    from PIL import Image

    with Image.open(still) as im:
        assert im.size == (800, 480)


@pytest.mark.parametrize("flags, message", [
    (["--out", "swing.avi"], "--out swing.avi: an animation is NAME.mp4 (ffmpeg) or NAME.gif (Pillow), not '.avi'"),
    (["--out", "swing"], "not 'a name without an extension'"),
    (["--out", "s.gif", "--fps", "0"], "--fps = 0 is out of range: allowed (0, 240] frames per second"),
    (["--out", "s.gif", "--fps", "500"], "--fps = 500 is out of range"),
    (["--out", "s.gif", "--slow-motion", "-2"], "--slow-motion = -2 is out of range"),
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
    scene = SwingScene([("weak", weak)], frame_times(swing_end_s(weak), 30, 1), status_lines=[line])
    assert swing_end_s(weak) == 0.3 and line.startswith("status no_impact")
    assert any(" ".join(t.get_text().split()) == line for t in scene.axes[0].texts)   # wrapped in its column
