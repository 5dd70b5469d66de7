"""The swing viewer's page (flexswing.study.viewer): one self-contained file whose embedded frames are the
swing's own geometry. The command is tests/test_cli_view.py, the page in a real browser
tests/test_viewer_browser.py."""

from __future__ import annotations

import html
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from flexswing.cli.common import OneLineErrorParser
from flexswing.cli.swings import add_swing_arguments, swings_from_args
from flexswing.simulator.result import DELIVERY_KEYS, DELIVERY_SHOWN
from flexswing.study.viewer import (FRAME_S, POSITION_UNIT_M, SHAFT_POINTS, ViewedSwing,
                                    viewer_html)
from flexswing.core.kinematics import frame_times

PRESETS = ("driver-L", "driver-R", "driver-X")
SIZE_LIMIT = 2_000_000   # bytes, three clubs (issue 26)


@pytest.fixture(scope="module")
def three() -> list[ViewedSwing]:
    """The three presets of a driver's flex at the default torque, as flexswing view swings them."""
    p = OneLineErrorParser(prog="flexswing view")
    add_swing_arguments(p)
    args = p.parse_args(["--no-progress", *[a for name in PRESETS for a in ("--club", name)]])
    args.prog = "flexswing view"
    return [ViewedSwing(s.label, s.result, ("inputs of " + s.label,))
            for s in swings_from_args(args)]


def page_data(page: str) -> dict:
    m = re.search(r'<script type="application/json" id="swing-data">(.*?)</script>', page, re.S)
    assert m, "no embedded data"
    return json.loads(m.group(1))


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags: set[str] = set()
        self.refs: list[tuple[str, str, str]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.add(tag)
        self.refs += [(tag, k, v) for k, v in attrs if k in ("src", "href", "srcset", "action", "data", "poster")]


def test_three_clubs_make_one_small_page_that_names_nothing_outside(three):
    page = viewer_html(three)
    assert len(page.encode("utf-8")) < SIZE_LIMIT
    tags = _Tags()
    tags.feed(page)
    assert tags.refs == [] and not {"link", "img", "iframe", "object", "embed"} & tags.tags
    assert not re.search(r"https?://|url\(|@import", page)
    assert all(not re.search(r"<script[^>]*\ssrc=", s) for s in re.findall(r"<script[^>]*>", page))


def test_the_page_names_every_club_and_its_delivery_with_units(three):
    page = viewer_html(three)
    assert set(DELIVERY_SHOWN) == set(DELIVERY_KEYS)            # every delivery figure has its column
    for name, _, unit, _, _ in DELIVERY_SHOWN.values():
        assert f"<th>{name} [{unit}]</th>" in page
    rows = re.findall(r"<tr><td>(.*?)</tr>", page.split("<h2>Delivery at impact</h2>", 1)[1], re.S)
    assert len(rows) == len(three)
    for s, row in zip(three, rows):
        assert s.label in row and f"{s.result.head_speed_mps:.2f}" in row
        d = s.result.delivery.summary()
        for key, (_, _, _, scale, spec) in DELIVERY_SHOWN.items():
            assert html.escape(format(d[key] * scale, spec)) in row, (s.label, key)
    assert [c["label"] for c in page_data(page)["clubs"]] == list(PRESETS)


def test_the_frames_are_the_swings_geometry_to_the_rounding(three):
    data = page_data(viewer_html(three))
    tol = 0.5 * POSITION_UNIT_M + 1e-12                          # each coordinate rounded to 0.1 mm
    longest = max(s.result.impact_time_s for s in three)
    assert data["t_ms"] == pytest.approx(1e3 * frame_times(longest, FRAME_S), abs=1e-3)
    for s, club in zip(three, data["clubs"]):
        r = s.result
        n = club["frames"]
        assert n == int(np.ceil(r.impact_time_s / FRAME_S)) + 1 and club["t_ms"][-1] == pytest.approx(
            1e3 * r.impact_time_s, abs=1e-3)                      # 1 ms apart, the last one the impact
        head = np.array(club["head"]).reshape(n, 2) * POSITION_UNIT_M
        np.testing.assert_allclose(head[-1], r.head_position_m, atol=tol)
        # a frame at a stored step (every one up to the release: 1 ms steps from 0) has the head
        # where the histories put it; the later frames lie between steps (the steps restart at the release)
        t = np.array(club["t_ms"]) * 1e-3
        k = np.clip(np.searchsorted(r.time_s, t - 1e-9), 0, len(r.time_s) - 1)
        on_step = np.abs(r.time_s[k] - t) < 1e-9
        assert on_step[t < r.release_time_s].all() and on_step.sum() > 100
        np.testing.assert_allclose(head[on_step, 0], r.history("head_x_m")[k[on_step]], atol=tol)
        np.testing.assert_allclose(head[on_step, 1], r.history("head_y_m")[k[on_step]], atol=tol)
        shaft = np.array(club["shaft"]).reshape(n, SHAFT_POINTS, 2) * POSITION_UNIT_M
        wrist = np.array(club["wrist"]).reshape(n, 2) * POSITION_UNIT_M
        np.testing.assert_allclose(np.linalg.norm(shaft[:, 0] - wrist, axis=1), r.robot.grip_length_m, atol=3 * tol)
        # the drawn tip's offset from the straight shaft (along theta2) is the tip deflection
        th2 = r.history("theta2_rad")[k[on_step]]
        normal = np.stack([-np.sin(th2), np.cos(th2)], axis=1)
        offset = np.einsum("ij,ij->i", shaft[on_step, -1] - shaft[on_step, 0], normal)
        np.testing.assert_allclose(offset, r.history("tip_deflection_m")[k[on_step]], atol=3 * tol)
        assert club["speed_mps"][-1] == pytest.approx(r.head_speed_mps, abs=0.005)
        assert club["deflection_mm"][-1] == pytest.approx(r.delivery.lead_deflection_m * 1e3, abs=0.05)


def test_a_label_cannot_close_the_data_script(three):
    odd = [ViewedSwing('</script><script>alert(1)</script> & "x"', three[0].result)]
    page = viewer_html(odd)
    assert "<script>alert(1)" not in page
    assert page_data(page)["clubs"][0]["label"] == odd[0].label
