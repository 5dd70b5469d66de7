"""The club figure (EI, mass per length, mode shapes along the club) and the planned-swing comparison."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

import flexswing
import flexswing as fs
from flexswing import plot
from flexswing.clubs.fitting import ClubBuild, build_from_club
from flexswing.core.specs import ShaftProfile, SpecError


def _png_ok(path, min_bytes=20_000):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > min_bytes


@pytest.fixture(scope="module")
def builds():
    tapered = ClubBuild(shaft=ShaftProfile((0.0, 0.5, 1.1), (60.0, 45.0, 30.0), (0.070, 0.060, 0.050)),
                        name="tapered")
    return [build_from_club(flexswing.Club()), tapered]


@pytest.fixture(scope="module")
def plans():
    return [flexswing.plan(flexswing.Club(shaft_ei_nm2=ei), 38.0) for ei in (80.0, 100.0)]


def test_plot_club_overlays_builds(builds, tmp_path):
    out = plot.plot_club(builds, tmp_path / "club.png", n_modes=3)
    assert out == tmp_path / "club.png"
    _png_ok(out)
    fig = plot.club_figure(builds, n_modes=3)
    ax_ei, ax_m, ax_phi = fig.axes
    # two distinct robot clamps (0 for the SI club, the robot's grip length for the build) + the analyzer clamp
    assert [len(ax.lines) for ax in fig.axes] == [2 + 1 + 2, 2 + 1 + 2, 2 * 3 + 2 + 2]
    assert len(fig.legends) == 2
    assert "[in]" in ax_phi.get_xlabel() and "N m" in ax_ei.get_ylabel() and "g/in" in ax_m.get_ylabel()
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[:2] == ["club 1", "tapered"]
    mode_texts = [t.get_text() for t in fig.legends[1].get_texts()]
    assert sum("Hz" in t and "cpm" in t for t in mode_texts) == 6
    # the tapered build's modes start at the robot clamp (0.1 m from the butt), largest |phi| 1, tip positive
    curves = [ln for ln in ax_phi.lines if len(ln.get_xdata()) > 2][3:]
    for ln in curves:
        x, y = np.asarray(ln.get_xdata()), np.asarray(ln.get_ydata())
        assert x[0] == pytest.approx(0.1 / 0.0254)
        assert np.max(np.abs(y)) == pytest.approx(1.0) and y[-1] > 0.0


def test_plot_club_one_build_tip_scale(builds, tmp_path):
    out = plot.plot_club(builds[0], tmp_path / "one.png", n_modes=2, mode_scale="tip", labels=["base"])
    _png_ok(out)
    fig = plot.club_figure(builds[0], n_modes=2, mode_scale="tip")
    assert [len(ax.lines) for ax in fig.axes] == [1 + 2, 1 + 2, 2 + 2 + 1]
    for ln in fig.axes[2].lines[:2]:
        assert ln.get_ydata()[-1] == pytest.approx(1.0)
    with pytest.raises(SpecError, match="mode_scale"):
        plot.club_figure(builds[0], mode_scale="root")
    with pytest.raises(SpecError, match="labels"):
        plot.club_figure(builds, labels=["only one"])


def test_plot_compare(plans, tmp_path):
    out = plot.plot_compare(plans, ["EI 80", "EI 100"], tmp_path / "compare.png")
    _png_ok(out)
    fig = plot.compare_figure(plans, ["EI 80", "EI 100"])
    ax_v, ax_d, ax_t = fig.axes
    # per plan: curve + release marker + impact marker; the commanded speed; the zero deflection line
    assert [len(ax.lines) for ax in fig.axes] == [3 * 2 + 1, 3 * 2 + 1, 3 * 2]
    assert ax_t.get_xlabel() == "time [ms]"
    assert "mm" in ax_d.get_ylabel() and "m/s" in ax_v.get_ylabel() and "N m" in ax_t.get_ylabel()
    for k, p in enumerate(plans):
        curve, release, impact = ax_v.lines[3 * k: 3 * k + 3]
        assert curve.get_xdata()[-1] == pytest.approx(1e3 * p.swing.impact_time_s)
        assert curve.get_ydata()[-1] == pytest.approx(p.head_speed_mps, abs=0.05)
        assert release.get_xdata()[0] == pytest.approx(1e3 * p.swing.release_time_s)
        torque = ax_t.lines[3 * k]
        assert np.max(torque.get_ydata()) == pytest.approx(p.tmax_nm, rel=1e-6)


def test_compare_resimulates_a_swing_that_kept_events_only(plans):
    p = plans[0]
    full = p.swing
    events_only = flexswing.simulate(full.club, full.torque, full.robot, full.release, full.options,
                                     integrator=full.integrator, keep="events")
    assert not events_only.histories
    h = plot.swing_histories(events_only)
    np.testing.assert_allclose(h["head_speed_mps"], full.history("head_speed_mps"))
    fig = plot.compare_figure([dataclasses.replace(p, swing=events_only)], ["events only"])
    assert [len(ax.lines) for ax in fig.axes] == [3 + 1, 3 + 1, 3]


# --- the stick picture; plot imports matplotlib only when it draws (moved from test_reproduce.py) ---
def test_stick_picture_of_any_swing():
    from flexswing import plot

    fig = plot.stick_picture(fs.simulate())
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0 and len(ax.patches) > 10  # equal axes; one head circle per frame
    assert plot.figure_bytes(fig)["png"][:4] == b"\x89PNG"

@pytest.mark.slow   # a fresh interpreter
def test_importing_plot_and_study_loads_no_matplotlib():
    code = ("import sys, flexswing.plot, flexswing.core.kinematics, flexswing.study.figures, flexswing.study.claims, "
            "flexswing.study.runner, flexswing.study.report, flexswing.study.cli_reproduce; "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("side", ["right", "left"])
def test_a_line_label_near_the_edge_stays_inside_the_axes(side):
    """Issue 21, item 8: fig04 and fig04b clipped "Tu 324.7 ms" at the right edge (a fixed 4 % of the
    axis was taken as the label's room). On a narrow right-hand axes, the label of a line just inside
    either edge goes to the side with room: its box lies within the axes, off the spine."""
    fig = plot.new_figure(4.0, 3.0)
    ax = fig.subplots(1, 2)[1]
    ax.plot([0.0, 100.0], [0.0, 1.0])
    x = 97.0 if side == "right" else 3.0
    plot.labelled_vline(ax, x, "Tu 324.7 ms", side=side)
    fig.canvas.draw()
    box = ax.texts[0].get_bbox_patch().get_window_extent()
    assert ax.bbox.x0 + 1.0 < box.x0 and box.x1 < ax.bbox.x1 - 1.0, (box, ax.bbox)
