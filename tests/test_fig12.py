"""flexswing.study.figures.fig12: the stick picture of a planned swing.
"""

from __future__ import annotations

import numpy as np

from flexswing.study import figures
from flexswing.study.grid import Grid

from reproduction import _rows_as_dicts, _assembled


def test_fig12_legend_covers_no_frame(quick):
    """The legend sits where no stick frame (early or late) is drawn."""
    out, _, _ = quick
    fig = figures.BY_NAME["fig12"].draw(_assembled(out)["fig12"])
    fig.canvas.draw()
    ax = fig.axes[0]
    box = ax.get_legend().get_window_extent()
    for patch in ax.patches:   # the heads
        assert not box.overlaps(patch.get_window_extent()), patch
    for line in ax.lines:
        xy = ax.transData.transform(line.get_xydata()) if len(line.get_xdata()) else np.empty((0, 2))
        assert not any(box.contains(x, y) for x, y in xy), line

def test_fig12_impact_frame_is_on_the_y0_axis(quick):
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig12.csv")
    head = [r for r in rows if r["kind [-]"] == "impact" and r["point [-]"] == "head_centre"]
    assert len(head) == 1
    assert abs(float(head[0]["x [m]"])) <= 1e-9  # impact: the head centre passes the Y0 axis
    shaft = [r for r in rows if r["kind [-]"] == "impact" and r["point [-]"] == "shaft"]
    assert len(shaft) == Grid.quick_grid().shaft_points
