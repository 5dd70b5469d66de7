"""flexswing view's page in a real browser: headless Chromium (the Debian package, installed by .ci/run).

The page must load with no request at all, draw the swing where the slider says (two times, two
different drawings), play (time advances), name every club in its legend, and log no error. As
for report.html (tests/test_report_browser.py), the checks that need a script run on an
instrumented copy: an error recorder put first in the page's head, a probe appended after its
script. Skips, saying why, where Chromium is not installed.
"""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from flexswing.cli.main import main

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (Debian: apt-get install "
                                                          "chromium; .ci/run installs it): the browser test skips")]

CLUBS = ("driver-L", "driver-R", "driver-X")

# first in <head>: every error the page's own script or the browser reports, kept for the probe; and
# animation frames on a 16 ms timer (under a virtual time budget headless Chromium gives few or none, while
# timers and performance.now() run on the virtual clock), so that play runs as in a browser on screen
RECORDER = """<script>
window.requestAnimationFrame = function (callback) {
  return setTimeout(function () { callback(performance.now()); }, 16);
};
window.__errors = [];
window.addEventListener("error", function (e) { window.__errors.push("error: " + e.message); });
(function () {
  var original = console.error;
  console.error = function () { window.__errors.push("console: " + Array.prototype.join.call(arguments, " "));
                                return original.apply(console, arguments); };
})();
</script>"""

# after the page's script: move the slider to two frames, read the drawing at each, play, report as JSON
PROBE = """<script>
window.addEventListener("load", function () {
  var slider = document.getElementById("slider"), figure = document.getElementById("figure");
  var out = {title: document.title, last: +slider.max};
  function pixels(canvas) {
    return Array.prototype.slice.call(canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data);
  }
  function moveTo(k) { slider.value = String(k); slider.dispatchEvent(new Event("input")); }
  function differing(a, b) { var n = 0; for (var i = 0; i < a.length; i += 4)
    if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2] || a[i + 3] !== b[i + 3]) n++; return n; }
  function diffBox(a, b, w) { var box = null; for (var i = 0; i < a.length; i += 4) {
    if (a[i] === b[i] && a[i + 1] === b[i + 1] && a[i + 2] === b[i + 2] && a[i + 3] === b[i + 3]) continue;
    var x = (i / 4) % w, y = Math.floor(i / 4 / w);
    box = box ? [Math.min(box[0], x), Math.min(box[1], y), Math.max(box[2], x), Math.max(box[3], y)] : [x, y, x, y]; }
    return box; }
  var a = Math.round(0.3 * out.last), b = Math.round(0.8 * out.last);
  moveTo(a); var figA = pixels(figure), readA = document.getElementById("readout").textContent;
  var plotA = pixels(document.getElementById("deflection"));
  moveTo(a); var figA2 = pixels(figure);
  moveTo(b); var figB = pixels(figure), readB = document.getElementById("readout").textContent;
  var plotB = pixels(document.getElementById("deflection"));
  out.frames = [a, b]; out.readouts = [readA, readB];
  out.same_frame_differs = differing(figA, figA2);
  out.figure_differs = differing(figA, figB); out.figure_box = diffBox(figA, figB, figure.width);
  out.figure_size = [figure.width, figure.height];
  out.plot_differs = differing(plotA, plotB);
  out.inked = figB.filter(function (v, i) { return i % 4 === 3 && v > 0; }).length;
  out.legend = document.getElementById("legend").textContent;
  out.legend_items = document.querySelectorAll("#legend li").length;
  moveTo(0);
  var before = document.getElementById("readout").textContent;
  document.getElementById("play").click();
  setTimeout(function () {
    out.play = [before, document.getElementById("readout").textContent, +slider.value,
                document.getElementById("play").textContent];
    out.resources = performance.getEntriesByType("resource").map(function (e) { return e.name; });
    out.errors = window.__errors;
    var pre = document.createElement("pre");
    pre.id = "probe-result";
    pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }, 1000);
});
</script>"""


@pytest.fixture(scope="module")
def page(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("viewer") / "swing.html"
    assert main(["view", "--no-progress", *[a for c in CLUBS for a in ("--club", c)], "--out", str(out)]) == 0
    return out


def _chromium(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
           "--disable-background-networking", f"--user-data-dir={tmp / 'profile'}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def _ms(readout: str) -> float:
    return float(re.fullmatch(r"t = ([0-9.]+) ms", readout).group(1))


def test_chromium_draws_the_slider_s_time_plays_and_names_every_club(page, tmp_path):
    text = page.read_text()
    probe = page.with_name("swing.probe.html")
    probe.write_text(text.replace('<meta charset="utf-8">', '<meta charset="utf-8">' + RECORDER, 1)
                     .replace("</body>", PROBE + "</body>"))
    run = _chromium(tmp_path, "--virtual-time-budget=5000", "--dump-dom", probe.as_uri())
    m = re.search(r'<pre id="probe-result">(.*?)</pre>', run.stdout, re.S)
    assert m, f"no probe result: rc {run.returncode}, stderr {run.stderr[-2000:]}"
    got = json.loads(html.unescape(m.group(1)))
    assert got["errors"] == []                                   # no script error, nothing on console.error
    assert got["resources"] == []                                # no request beyond the page itself
    assert got["title"] == "flexswing view: " + ", ".join(CLUBS)
    # the slider moves the drawing: the same frame draws the same pixels, two frames differ ...
    assert got["same_frame_differs"] == 0 and got["inked"] > 2000
    assert got["figure_differs"] > 500 and got["plot_differs"] > 50
    a, b = got["frames"]
    assert _ms(got["readouts"][0]) == pytest.approx(a, abs=1e-6) and _ms(got["readouts"][1]) == pytest.approx(b)
    # ... where the club is: the changed pixels span most of the swing's drawing, not a corner or a label
    x0, y0, x1, y1 = got["figure_box"]
    w, h = got["figure_size"]
    assert (x1 - x0) > 0.3 * w and (y1 - y0) > 0.3 * h
    # play advances time: 1 s at x0.05 is 50 ms of swing (to a frame or two: the first tick only starts the
    # clock, the frames are 1 ms apart), and the button then offers a pause
    before, after, frame, button = got["play"]
    assert _ms(before) == 0.0 and 45.0 <= _ms(after) <= 51.0 and _ms(after) == frame and "pause" in button
    assert got["legend_items"] == len(CLUBS) and all(c in got["legend"] for c in CLUBS)


def test_a_screenshot_shows_every_club_s_colour(page, tmp_path):
    import matplotlib.image

    from flexswing.study.viewer import CLUB_COLOURS

    shot = tmp_path / "viewer.png"
    run = _chromium(tmp_path, "--window-size=1200,900", f"--screenshot={shot}", page.as_uri())
    assert shot.is_file(), f"no screenshot: rc {run.returncode}, stderr {run.stderr[-2000:]}"
    img = (matplotlib.image.imread(shot)[..., :3] * 255).astype(int)
    assert img.shape[:2] == (900, 1200)
    for colour in CLUB_COLOURS[:len(CLUBS)]:                     # each club drawn (shaft, curves, legend)
        rgb = np.array([int(colour[k:k + 2], 16) for k in (1, 3, 5)])
        assert (np.abs(img - rgb).sum(axis=2) <= 6).sum() > 300, colour
