"""flexswing.study.figures: every figure registered once, drawn (PNG, SVG) with its CSV tables, from its own data
and the paper module's numbers.
"""

from __future__ import annotations

from pathlib import Path
import copy
import re

import pytest

from flexswing.study import figures
from flexswing.study.grid import Grid
import flexswing as fs

from reproduction import UNIT_HEADER, _read_csv, _assembled


@pytest.mark.parametrize("name", figures.FIGURE_NAMES)
def test_figure_png_and_svg(quick, name):
    import matplotlib.image

    out, res, _ = quick
    png, svg = out / "figures" / f"{name}.png", out / "figures" / f"{name}.svg"
    assert png.stat().st_size > 1000 and svg.stat().st_size > 1000
    img = matplotlib.image.imread(png)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    assert "<svg" in svg.read_text()[:2000]

@pytest.mark.parametrize("name", figures.FIGURE_NAMES)
def test_figure_csvs_have_units_and_rows(quick, name):
    out, res, _ = quick
    csvs = [f for f in res.files[name] if f.endswith(".csv")]
    assert f"data/{name}.csv" in csvs
    for rel in csvs:
        header, rows = _read_csv(out / rel)
        assert header and all(UNIT_HEADER.match(h) for h in header), header
        assert rows and all(len(r) == len(header) for r in rows)

# --- registries: one module per figure, one function per claim ---------------------------------
def test_every_figure_module_is_registered_under_its_own_name():
    folder = Path(figures.__file__).parent
    modules = sorted(p.stem for p in folder.glob("*.py") if not p.stem.startswith("_"))
    assert sorted(figures.MODULES) == modules
    assert figures.FIGURE_NAMES == figures.MODULES
    assert len({s.name for s in figures.piece_specs(Grid.full())}) == len(figures.piece_specs(Grid.full()))

def test_drawing_code_takes_the_papers_numbers_from_the_paper_module():
    """116 ms, 140 ms, 150 N m and the 33-42 m/s band are written once, in flexswing.study.paper."""
    sources = [Path(fs.__file__).parent / "plot.py", *sorted(Path(figures.__file__).parent.glob("*.py"))]
    paper_values = re.compile(r"\b116\b|\b140\b|\b150\b|33-42|\b33\b.*\b42\b")
    for path in sources:
        for i, line in enumerate(path.read_text().splitlines(), 1):
            assert not paper_values.search(line), f"{path.name}:{i}: {line.strip()}"

def test_figures_draw_the_papers_numbers_from_their_data(quick):
    """The drawing functions name no constant of flexswing.study.paper: assemble() passes the paper's
    numbers in (FigureData.meta), so a figure is drawn from its data alone."""
    import inspect

    from flexswing.study import paper
    from flexswing.study.figures import _calibration

    for fn in [f.draw for f in figures.FIGURES] + [_calibration.draw_calibration]:
        src = inspect.getsource(fn)
        assert "PAPER_" not in src and "POSTURE_ANGLE" not in src, fn.__module__
    assert "PAPER_" not in (Path(fs.__file__).parent / "plot.py").read_text()
    figs = _assembled(quick[0])
    assert figs["fig09"].meta["paper_tu_s"] == paper.PAPER_BASE_TU_S
    assert figs["fig11"].meta["paper_e_hv_band_percent"] == paper.PAPER_E_HV_BAND_PERCENT
    for name in ("fig07", "fig08"):
        assert figs[name].meta["paper_speed_range_mps"] == list(paper.PAPER_SPEED_RANGE_MPS)
    # what the data say is what is drawn: another "paper's Tu" moves the dotted line
    other = copy.deepcopy(figs["fig09"])
    other.meta["paper_tu_s"] = 0.2
    ax = figures.BY_NAME["fig09"].draw(other).axes[0]
    assert any(line.get_xdata()[0] == 200.0 for line in ax.lines if line.get_linestyle() == ":")
