"""flexswing.animation: each frame draws the model's swing (the head and the tip where the kernel puts
them, to a pixel), at the slowed frame rate, exaggerated only when asked and then said."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexswing
from flexswing.animation import SwingScene, frame_count, frame_times, gif_delay_cs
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


