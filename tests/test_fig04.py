"""flexswing.study.figures.fig04: the release study's histories and its drawing.
"""

from __future__ import annotations

import pytest

from flexswing.study import figures
import flexswing as fs

from reproduction import PAPER, _rows_as_dicts, _assembled


def test_fig04_tu_line_is_drawn_above_the_release_lines(quick):
    out, _, _ = quick
    fig04 = _assembled(out)["fig04"]
    fig = figures.BY_NAME["fig04"].draw(fig04)
    for ax, case in zip(fig.axes[:2], ("base", "posture")):
        tu_ms = fig04.meta["cases"][case]["torque"]["tu_s"] * 1e3
        tu = [ln for ln in ax.lines if list(ln.get_xdata()) == [tu_ms, tu_ms]]
        releases = [ln for ln in ax.lines if ln.get_linestyle() == ":" and len(ln.get_xdata()) == 2]
        assert len(tu) == 1 and tu[0].get_linestyle() == "--" and len(releases) == 3
        assert tu[0].get_zorder() > max(r.get_zorder() for r in releases)
        assert any(t.get_text().startswith("Tu ") for t in ax.texts)
        assert any("the torque ends" in t.get_text() for t in ax.get_legend().get_texts())

def test_fig04_base_case_is_simulate_on_the_papers_model(quick):
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig04_summary.csv")
    base = next(r for r in rows if r["case [-]"] == "base" and r["release [-]"] == "zero_crossing")
    res = fs.simulate(options=PAPER)
    # the CSVs hold 12 significant digits (runner.csv_text); the cache and summary.json every digit
    assert float(base["release_time [s]"]) == pytest.approx(res.release_time_s, rel=1e-11)
    assert float(base["head_speed [m/s]"]) == pytest.approx(res.head_speed_mps, rel=1e-11)
    early = next(r for r in rows if r["case [-]"] == "base" and r["release [-]"] == "early")
    res_e = fs.simulate(release=fs.ReleaseAtTime(res.release_time_s - 0.02), options=PAPER)
    assert float(early["head_speed [m/s]"]) == pytest.approx(res_e.head_speed_mps, rel=1e-11)
