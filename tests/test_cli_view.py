"""flexswing view (flexswing.cli.view): the page written and said, a swing without impact shown with its
status, bad outputs and models one line."""

from __future__ import annotations

import html
import os
import re

import pytest

from flexswing.cli.main import main
from test_viewer import page_data


def test_view_writes_the_page_and_says_so(tmp_path, capsys):
    out = tmp_path / "swing.html"
    assert main(["view", "--no-progress", "--tmax", "60", "--end-time", "0.15", "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert f"viewer written to {out}" in said and out.is_file()
    assert "<h1>flexswing view: EI 80 N m^2</h1>" in out.read_text()


def test_a_swing_that_never_reaches_impact_is_shown_with_its_status(tmp_path, capsys):
    out = tmp_path / "short.html"
    assert main(["view", "--no-progress", "--tmax", "5", "--end-time", "0.3", "--out", str(out)]) == 0
    page = out.read_text()
    status = re.search(r'<p class="status">(.*?)</p>', page)
    assert status and "status " in status.group(1) and "impact" not in status.group(1).split(":")[0]
    assert "shown to t = 300.0 ms" in html.unescape(status.group(1))
    (club,) = page_data(page)["clubs"]
    assert club["impact_ms"] is None and club["t_ms"][-1] == pytest.approx(300.0, abs=1e-3)
    assert "status" in capsys.readouterr().out


@pytest.mark.parametrize("argv, code, message", [
    (["--out", "swing.png"], 2, "must end in .html"),
    (["--out", "no-such-folder/swing.html"], 2, "does not exist"),
    (["--shaft-model", "exact", "--out", "swing.html"], 2, "exact engine"),
])
def test_bad_outputs_and_models_are_one_line(tmp_path, monkeypatch, capsys, argv, code, message):
    monkeypatch.chdir(tmp_path)
    assert main(["view", "--no-progress", *argv]) == code
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and message in err and err.startswith("flexswing view: error:")
    assert list(tmp_path.iterdir()) == []


def test_a_page_that_cannot_be_written_is_exit_1(tmp_path, capsys):
    (tmp_path / "swing.html").mkdir()                            # a folder where the page would go: said at once
    assert main(["view", "--no-progress", "--out", str(tmp_path / "swing.html")]) == 2
    target = tmp_path / "fifo.html"
    os.mkfifo(target)                                            # a FIFO: refused when written, not blocked on
    assert main(["view", "--no-progress", "--tmax", "60", "--end-time", "0.05", "--out", str(target)]) == 1
    err = capsys.readouterr().err
    assert "cannot write" in err
