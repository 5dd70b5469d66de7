"""flexswing.study.figures.fig04b: the tip deflection of Fig. 4's zero-crossing swings, released where it crosses zero."""

from __future__ import annotations

import numpy as np

from flexswing.study.figures import BY_NAME
from flexswing.study.grid import Grid

from reproduction import _rows_as_dicts


def test_each_swing_is_released_where_its_tip_deflection_crosses_zero_upwards(quick):
    """The release rule of these swings: the first negative-to-positive zero crossing of y(L3, t)."""
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig04b.csv")
    releases = {r["case [-]"]: float(r["release_time [s]"]) for r in _rows_as_dicts(out / "data" / "fig04_summary.csv")
                if r["release [-]"] == "zero_crossing"}
    assert set(releases) == {"base", "posture"} == {r["case [-]"] for r in rows}
    for case, tr in releases.items():
        mine = [r for r in rows if r["case [-]"] == case]
        t = np.array([float(r["time [s]"]) for r in mine])
        tip = np.array([float(r["tip_deflection [m]"]) for r in mine])
        locked = np.array([float(r["wrist_locked [-]"]) for r in mine])
        assert tip[0] < 0.0                                        # bent by gravity at the start
        assert np.all(locked[t < tr] == 1.0) and np.all(locked[t > tr] == 0.0)
        before, after = tip[t < tr][-1], tip[t > tr][0]
        assert before <= 0.0 <= after, (case, before, after)
        assert abs(np.interp(tr, t, tip)) < 2e-3 * np.abs(tip).max()
        pre = tip[t < tr]
        assert not np.any((pre[:-1] < 0.0) & (pre[1:] >= 0.0)), case   # no earlier upward crossing: the first


def test_the_figure_reads_fig04s_release_piece():
    fig = BY_NAME["fig04b"]
    assert fig.name == "fig04b" and fig.piece_names(Grid.quick_grid()) == ["release"]
