"""flexswing.study.figures.fig10: the Tu sweeps and their second posture branch.
"""

from __future__ import annotations

import pytest

from flexswing.study import figures

from reproduction import _rows_as_dicts, _assembled


def test_fig10b_labels_the_second_branch(quick):
    """Fig. 10 (b): the posture points past the first rising stretch are the curve's second Tu branch,
    drawn as crosses with a legend entry and explained in the caption."""
    out, _, _ = quick
    fig10 = _assembled(out)["fig10"]
    rows = _rows_as_dicts(out / "data" / "fig10_posture.csv")
    for ic, d in fig10.meta["per_ic"].items():
        sb = d["second_branch"]
        mine = [r for r in rows if float(r["ic [kg m^2]"]) == float(ic)]
        last = max(k for k, r in enumerate(mine) if r["in_first_rising_stretch [-]"] == "True")
        after = mine[last + 1:]
        assert len(after) == sb["n_points"] > 0 and all(r["in_fit [-]"] == "False" for r in after)
        assert float(after[0]["tmax [N m]"]) == sb["tmax_range_nm"][0]
        assert all(float(r["tu [s]"]) < sb["stretch_end_tu_s"] for r in after)   # the shorter-Tu branch
        falls = [float(a["tu [s]"]) - float(b["tu [s]"]) for a, b in zip(mine[last:], mine[last + 1:])]
        assert sb["jump_from_tu_s"] - sb["jump_to_tu_s"] == pytest.approx(max(falls))
        assert max(falls) > 2 * sorted(falls)[-2]                                   # a jump, not a slope
    assert "second branch" in fig10.caption and "not fitted" in fig10.caption
    bx = figures.BY_NAME["fig10"].draw(fig10).axes[1]
    assert any("second branch" in t.get_text() for t in bx.get_legend().get_texts())
    assert any(line.get_marker() == "x" and len(line.get_xdata()) for line in bx.lines)
