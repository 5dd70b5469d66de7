"""report.html in a real browser: headless Chromium (the Debian package, installed by .ci/run).

The quick reproduction writes a report; the page must load with no request to another host,
draw every image, open its details on demand and give a screenshot that is not blank. The
product page carries no test hook: the checks that need a script run on an instrumented copy
that this test writes beside it (the same page with a probe script appended). Skips, saying
why, where Chromium is not installed.
"""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from flexswing.study import figures, runner

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (Debian: apt-get install "
                                                          "chromium; .ci/run installs it): the browser test skips")]

# appended to a copy of the page: after load, what the browser made of it, as JSON in a <pre>
PROBE = """<script>
window.addEventListener("load", function () {
  var details = document.querySelector("details");
  var closed = details.getBoundingClientRect().height;
  details.open = true;
  var opened = details.getBoundingClientRect().height;
  var out = {
    images: Array.prototype.map.call(document.images, function (i) {
      return {complete: i.complete, width: i.naturalWidth, height: i.naturalHeight,
              shown: i.getBoundingClientRect().width};
    }),
    resources: performance.getEntriesByType("resource").map(function (e) { return e.name; }),
    details: document.querySelectorAll("details").length, closed: closed, opened: opened,
    title: document.title
  };
  var pre = document.createElement("pre");
  pre.id = "probe-result";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("browser") / "out"
    runner.run_reproduction(out, quick=True, workers=2, progress=False)
    return out / "report.html"


def _chromium(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
           f"--user-data-dir={tmp / 'profile'}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


class _Refs(HTMLParser):
    """Every URL the page names: (tag, attribute, value)."""

    def __init__(self):
        super().__init__()
        self.refs: list[tuple[str, str, str]] = []
        self.tags: set[str] = set()

    def handle_starttag(self, tag, attrs):
        self.tags.add(tag)
        for name, value in attrs:
            if name in ("src", "href", "srcset", "action", "data", "poster") and value is not None:
                self.refs.append((tag, name, value))


def test_the_page_names_no_other_host_and_every_file_it_links_exists(report):
    page = report.read_text()
    refs = _Refs()
    refs.feed(page)
    assert not {"script", "link", "iframe", "object", "embed"} & refs.tags   # nothing to fetch but its images
    assert not re.search(r"url\(|@import", page.split("</style>", 1)[0])   # nor from the style sheet
    images = [v for tag, name, v in refs.refs if tag == "img"]
    assert len(images) == len(figures.FIGURE_NAMES) and all(v.startswith("data:image/png;base64,") for v in images)
    for tag, name, value in refs.refs:
        if tag == "img":
            continue
        assert tag == "a" and name == "href", (tag, name, value)
        assert "://" not in value and not value.startswith(("/", "//")), value     # relative, local
        if value.startswith("#"):
            assert f'id="{html.escape(value[1:])}"' in page, value
        else:
            assert (report.parent / value).is_file(), value


def test_chromium_loads_the_page_draws_every_image_and_opens_details(report, tmp_path):
    probe = report.parent / "report.probe.html"      # beside the report, so its relative links resolve the same
    probe.write_text(report.read_text().replace("</body>", PROBE + "</body>"))
    run = _chromium(tmp_path, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri())
    m = re.search(r'<pre id="probe-result">(.*?)</pre>', run.stdout, re.S)
    assert m, f"no probe result: rc {run.returncode}, stderr {run.stderr[-2000:]}"
    got = json.loads(html.unescape(m.group(1)))
    assert got["title"].startswith("flexswing")
    assert got["resources"] == []                              # no request at all beyond the page itself
    assert len(got["images"]) == len(figures.FIGURE_NAMES)
    for img in got["images"]:                                  # decoded, of a figure's size, and laid out
        assert img["complete"] and img["width"] > 500 and img["height"] > 300 and img["shown"] > 300, img
    assert got["details"] >= 13 and got["opened"] > got["closed"] + 50   # a claim's details open on demand


def test_a_screenshot_of_the_page_is_not_blank(report, tmp_path):
    import matplotlib.image

    shot = tmp_path / "report.png"
    run = _chromium(tmp_path, "--window-size=1280,3000", f"--screenshot={shot}", report.as_uri())
    assert shot.is_file(), f"no screenshot: rc {run.returncode}, stderr {run.stderr[-2000:]}"
    img = matplotlib.image.imread(shot)[..., :3]
    assert img.shape[0] >= 2900 and img.shape[1] >= 1200
    grey = img.mean(axis=2)
    assert (grey < 0.9).mean() > 0.02                          # text, tables and figures, not a white page
    colours = np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 200                                  # the verdict colours, the figures' curves
    # the verdict colours of the claims table are on screen (its cells are drawn, not only the text)
    for hexcol in ("#d9f2d9", "#f8d7da"):
        rgb = np.array([int(hexcol[k:k + 2], 16) for k in (1, 3, 5)])
        assert (np.abs((img * 255).astype(int) - rgb).sum(axis=2) <= 3).sum() > 500, hexcol
