"""`flexswing reproduce`: figures, CSV data, report, cache, atomic files, bad input.

The quick reproduction runs once per module (into a temporary folder); the tests read
what it wrote, check a few points against direct simulate() calls, and rerun it on copies
to check the cache, stale partial files and an interrupted run.
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
import math
import re
import shutil
import subprocess
import sys
import time
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flexswing as fs

PAPER = fs.SimulationOptions(shaft_model="linear")  # the reproduction runs the paper's model
from flexswing.study import claims as C
from flexswing.study import cli_reproduce, figures, runner
from flexswing.study import stiffened as S
from flexswing.study.base import Piece
from flexswing.study.grid import Grid

UNIT_HEADER = re.compile(r"^\S.* \[[^\]]+\]$")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "out"
    t0 = time.perf_counter()
    res = runner.run_reproduction(out, quick=True, workers=2, progress=False)
    return out, res, time.perf_counter() - t0


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def _column(path: Path, name: str) -> list[str]:
    header, rows = _read_csv(path)
    j = header.index(name)
    return [r[j] for r in rows]


def _rows_as_dicts(path: Path) -> list[dict[str, str]]:
    header, rows = _read_csv(path)
    return [dict(zip(header, r)) for r in rows]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="flexswing")
    sub = p.add_subparsers(dest="command", required=True)
    cli_reproduce.add_reproduce_parser(sub)
    return p


def _copy(out: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "copy"
    shutil.copytree(out, dst)
    return dst


# --- what the run writes --------------------------------------------------------------------
def test_quick_run_is_fast_and_complete(quick):
    out, res, wall = quick
    assert wall < 90.0  # the paper's reproduction and, for the stiffened section, its pieces again (not drawn)
    assert sorted(res.pieces_computed) == sorted(s.name for s in figures.piece_specs(Grid.quick_grid()))
    assert sorted(res.figures_drawn) == sorted(figures.FIGURE_NAMES)
    for name in ("report.md", "report.html", "summary.json"):
        assert (out / name).stat().st_size > 0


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


def test_report_claims_table_covers_every_claim(quick):
    out, _, _ = quick
    md = (out / "report.md").read_text()
    section = md.split("## Claims", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("| id ")]
    cells = [re.split(r"(?<!\\)\|", r) for r in rows]  # cells split on unescaped pipes
    ids = [c[1].strip() for c in cells]
    assert sorted(ids) == sorted(C.CLAIM_IDS) and len(ids) == len(set(ids))
    assert all(len(c) == 10 for c in cells)  # 8 columns: id, paper, verdict, evidence, model, criterion, reason, figure
    verdicts = [c[3].strip() for c in cells]
    assert set(verdicts) <= {C.HOLDS, C.PARTLY, C.NOT}
    assert all(c[4].strip() and "\n" not in c[4] for c in cells)   # one line of evidence each


def test_report_html_is_self_contained(quick):
    out, _, _ = quick
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == len(figures.FIGURE_NAMES)
    assert 'src="figures/' not in html
    for cid in C.CLAIM_IDS:
        assert cid in html


def _significant_digits(cell: str) -> int:
    mantissa = re.split(r"[eE]", cell.lstrip("+-"))[0].replace(".", "").lstrip("0")
    return len(mantissa.rstrip("0")) if "." in cell or "e" in cell.lower() else len(mantissa)


def test_report_html_renders_code_links_and_details(quick):
    """Backticks become <code>, every file is a relative link that exists, every claim has a verdict, one
    line of evidence and its details on demand, the criteria have names, units and a meaning."""
    import html as html_lib
    from html.parser import HTMLParser

    out, res, _ = quick
    page = (out / "report.html").read_text()
    assert "<code>flexswing reproduce</code>" in page
    assert "`" not in re.sub(r"<code>.*?</code>", "", page)
    hrefs = re.findall(r'href="([^"]+)"', page)
    for files in res.files.values():
        assert set(files) <= set(hrefs)
    for h in hrefs:
        if h.startswith("#"):
            assert f'id="{h[1:]}"' in page, h
        else:
            assert "://" not in h and not h.startswith("/") and (out / h).is_file(), h
    assert {"summary.json", "report.md", "stiffened/claims.csv"} <= set(hrefs)

    class Rows(HTMLParser):
        """The cells of the first table (the claims): text before any <details>, and the details' text."""
        def __init__(self):
            super().__init__()
            self.tables, self.rows, self.cell, self.in_details = 0, [], None, 0

        def handle_starttag(self, tag, attrs):
            if tag == "table":
                self.tables += 1
            elif tag == "tr" and self.tables == 1:
                self.rows.append([])
            elif tag in ("td", "th") and self.tables == 1:
                self.cell = {"text": "", "details": "", "class": dict(attrs).get("class")}
                self.rows[-1].append(self.cell)
            elif tag == "details":
                self.in_details += 1

        def handle_endtag(self, tag):
            if tag == "details":
                self.in_details -= 1
            elif tag in ("td", "th"):
                self.cell = None

        def handle_data(self, data):
            if self.cell is not None:
                self.cell["details" if self.in_details else "text"] += data

    parser = Rows()
    parser.feed(page)
    header, *rows = parser.rows
    assert [c["text"] for c in header] == ["id", "the paper says", "verdict", "evidence", "figure"]
    assert [r[0]["text"] for r in rows] == list(C.CLAIM_IDS)
    by_id = {c.id: c for c in res.claims}
    for r in rows:
        claim = by_id[r[0]["text"]]
        assert r[2]["text"] == claim.verdict and r[2]["class"] == "verdict"
        evidence = r[3]["text"].strip()
        assert evidence == claim.evidence and re.search(r"\d", evidence) and len(evidence) < 200
        assert "details" in r[3]["details"] and claim.criterion.split(" ")[0] in r[3]["details"]
        assert r[4]["text"] == claim.figure
    assert page.count("<details>") == 2 * len(C.CLAIM_IDS)   # the claims table and the stiffened table
    # the criteria: human names, values with units, a meaning; the code's name as code
    crit = page.split("<h2>Criteria</h2>", 1)[1].split("</table>", 1)[0]
    for key, value in C.CRITERIA.items():
        t = C.CRITERIA_TEXT[key]
        assert html_lib.escape(t.name) in crit and t.value_text(value) in crit and f"<code>{key}</code>" in crit
    assert "5 %" in crit and "0.04 rad" in crit


def test_csvs_hold_numbers_without_float_noise(quick):
    """12 significant digits at most in every CSV cell: a time is 0.009, not 0.009000000000000001."""
    out, _, _ = quick
    for path in [*sorted((out / "data").glob("*.csv")), out / "stiffened" / "claims.csv"]:
        _, rows = _read_csv(path)
        for r in rows:
            for cell in r:
                if re.fullmatch(r"[+-]?(\d+\.\d*|\d*\.\d+)([eE][+-]?\d+)?", cell):
                    assert _significant_digits(cell) <= 12, (path.name, cell)
    times = _column(out / "data" / "fig04.csv", "time [s]")
    assert "0.009" in times and not any(len(t) > 16 for t in times)


def test_history_tables_end_on_the_impact_instant(quick):
    """fig04 and fig05's histories end on a row at the impact, whose Hv is the swing's."""
    out, _, _ = quick
    for hist, summary, key in (("fig04.csv", "fig04_summary.csv", "release [-]"),
                               ("fig05.csv", "fig05_summary.csv", "shaft [-]")):
        rows = _rows_as_dicts(out / "data" / hist)
        for s in _rows_as_dicts(out / "data" / summary):
            mine = [r for r in rows if r["case [-]"] == s["case [-]"] and r[key] == s[key]]
            assert mine and mine[-1]["time [s]"] == s["impact_time [s]"]
            assert mine[-1]["head_speed [m/s]"] == s["head_speed [m/s]"]
            assert float(mine[-2]["time [s]"]) < float(s["impact_time [s]"])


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


def test_summary_json_is_strict_and_has_claims(quick):
    out, res, _ = quick

    def no_nan(name):
        raise ValueError(f"{name} in summary.json")
    data = json.loads((out / "summary.json").read_text(), parse_constant=no_nan)
    assert set(data["headline"]["claims"]) == set(C.CLAIM_IDS)
    assert data["run"]["quick"] is True and data["run"]["workers"] == 2
    assert data["headline"]["base_case"]["release_time_s"] > 0


def test_claims_have_reasons_and_criteria(quick):
    _, res, _ = quick
    assert [c.id for c in res.claims] == list(C.CLAIM_IDS)
    for c in res.claims:
        assert c.verdict in (C.HOLDS, C.PARTLY, C.NOT)
        assert c.criterion and c.model and c.paper
        assert c.figure in figures.FIGURE_NAMES
        if c.verdict != C.HOLDS:
            assert c.reason


# --- registries: one module per figure, one function per claim ---------------------------------
def test_every_figure_module_is_registered_under_its_own_name():
    folder = Path(figures.__file__).parent
    modules = sorted(p.stem for p in folder.glob("*.py") if not p.stem.startswith("_"))
    assert sorted(figures.MODULES) == modules
    assert figures.FIGURE_NAMES == figures.MODULES
    assert len({s.name for s in figures.piece_specs(Grid.full())}) == len(figures.piece_specs(Grid.full()))


def test_every_claim_is_one_registered_function_on_a_known_figure():
    assert C.CLAIM_IDS == tuple(c.check.__name__ for c in C.CLAIMS)
    assert {c.figure for c in C.CLAIMS} <= set(figures.FIGURE_NAMES)
    with pytest.raises(ValueError, match="twice"):
        C.claim(C.CLAIM_IDS[0], "fig04", "again")(lambda figs: None)


def test_drawing_code_takes_the_papers_numbers_from_the_paper_module():
    """116 ms, 140 ms, 150 N m and the 33-42 m/s band are written once, in flexswing.study.paper."""
    sources = [Path(fs.__file__).parent / "plot.py", *sorted(Path(figures.__file__).parent.glob("*.py"))]
    paper_values = re.compile(r"\b116\b|\b140\b|\b150\b|33-42|\b33\b.*\b42\b")
    for path in sources:
        for i, line in enumerate(path.read_text().splitlines(), 1):
            assert not paper_values.search(line), f"{path.name}:{i}: {line.strip()}"


def _assembled(out: Path) -> dict:
    """The figures of the quick run, assembled again from its cached pieces."""
    grid = Grid.quick_grid()
    pieces = {}
    for spec in figures.piece_specs(grid):
        rec = json.loads((out / "cache" / f"{spec.name}.json").read_text())
        pieces[spec.name] = Piece(rec["piece"], rec["tables"], rec["meta"])
    return {f.name: f.assemble({p: pieces[p] for p in f.piece_names(grid)}, grid) for f in figures.FIGURES}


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


# --- the data are the model's ------------------------------------------------------------------
def test_fig09_points_equal_direct_simulations(quick):
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig09.csv")
    picked = [r for r in rows if float(r["ei [N m^2]"]) == 90.0][::17][:3]
    assert picked
    for r in picked:
        club = fs.Club(shaft_ei_nm2=float(r["ei [N m^2]"]))
        assert float(r["head_mass [kg]"]) == club.head_mass_kg
        tu = float(r["tu [s]"])
        res = fs.simulate(club, fs.TrapezoidTorque(100.0, tu, 0.05), options=PAPER)
        theta = float(r["theta_im [rad]"])
        if math.isnan(theta):
            assert math.isnan(res.theta_im_rad)
        else:
            assert abs(theta - res.theta_im_rad) <= 1e-9
        assert abs(float(r["head_speed [m/s]"]) - res.head_speed_mps) <= 1e-9


def test_fig07_points_meet_the_posture_condition(quick):
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig07.csv")
    for r in [r for r in rows if r["in_fit [-]"] == "True"][::4][:3]:
        club = fs.Club(shaft_ei_nm2=float(r["ei [N m^2]"]))
        res = fs.simulate(club, fs.TrapezoidTorque(float(r["tmax [N m]"]), float(r["tu [s]"]), 0.05), options=PAPER)
        assert abs(res.head_speed_mps - float(r["head_speed [m/s]"])) <= 1e-9
        assert abs(res.theta_im_rad - 1.5 * math.pi) <= 1e-6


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


def test_fig11_e_hv_is_consistent(quick):
    out, _, _ = quick
    for r in _rows_as_dicts(out / "data" / "fig11.csv"):
        if r["status [-]"] == "planning_error":
            continue
        v, hv, e = float(r["commanded_speed [m/s]"]), float(r["head_speed [m/s]"]), float(r["e_hv [%]"])
        assert abs(100 * (hv - v) / v - e) <= 1e-9
        if r["method [-]"] == "exact":
            assert abs(e) <= 0.05


def test_fig12_impact_frame_is_on_the_y0_axis(quick):
    out, _, _ = quick
    rows = _rows_as_dicts(out / "data" / "fig12.csv")
    head = [r for r in rows if r["kind [-]"] == "impact" and r["point [-]"] == "head_centre"]
    assert len(head) == 1
    assert abs(float(head[0]["x [m]"])) <= 1e-9  # impact: the head centre passes the Y0 axis
    shaft = [r for r in rows if r["kind [-]"] == "impact" and r["point [-]"] == "shaft"]
    assert len(shaft) == Grid.quick_grid().shaft_points


def test_verdicts_follow_the_data(quick):
    out, _, _ = quick
    grid = Grid.quick_grid()
    pieces = {}
    for s in figures.piece_specs(grid):
        rec = json.loads((out / "cache" / f"{s.name}.json").read_text())
        pieces[s.name] = Piece(rec["piece"], rec["tables"], rec["meta"])
    figs = {f.name: f.assemble({p: pieces[p] for p in f.piece_names(grid)}, grid) for f in figures.FIGURES}
    before = {c.id: c.verdict for c in C.evaluate_claims(figs)}
    changed = copy.deepcopy(figs)
    changed["fig04"].meta["cases"]["base"]["swings"]["zero_crossing"]["release_time_s"] = 0.140
    changed["fig04"].meta["cases"]["base"]["swings"]["zero_crossing"]["theta_im_rad"] = 1.5 * math.pi + 0.01
    for d in changed["fig07"].meta["per_ei"].values():
        d["hv_vs_tmax_fit"]["r_squared"] = 0.5
    after = {c.id: c.verdict for c in C.evaluate_claims(changed)}
    assert after["base_release_time"] == C.HOLDS and after["base_posture"] == C.HOLDS
    assert after["hv_linear_tmax"] == C.NOT
    assert before["base_posture"] == C.NOT  # theta_im = 2.93 rad in the model's base case


# --- cache, partial files, interruption -------------------------------------------------------
def _mtimes(out: Path) -> dict[str, int]:
    return {str(p.relative_to(out)): p.stat().st_mtime_ns
            for d in ("data", "cache", "figures", "stiffened") for p in sorted((out / d).rglob("*"))}


def test_second_run_reuses_the_cache(quick, tmp_path):
    out, _, first_wall = quick
    out = _copy(out, tmp_path)
    before = _mtimes(out)
    t0 = time.perf_counter()
    res = runner.run_reproduction(out, quick=True, workers=2, progress=False)
    wall = time.perf_counter() - t0
    assert res.pieces_computed == [] and res.figures_drawn == []
    assert res.stiffened_pieces_computed == [] and len(res.stiffened_pieces_reused) == len(figures.piece_specs(Grid()))
    assert wall < max(0.3 * first_wall, 1.0) or wall < 2.0
    assert _mtimes(out) == before


def test_stale_partial_files_do_not_break_a_rerun(quick, tmp_path):
    out, _, _ = quick
    out = _copy(out, tmp_path)
    csv_before = (out / "data" / "fig09.csv").read_bytes()
    stale = [out / "data" / ".fig09.csv.k3j2.partial", out / "cache" / ".tu_sweep_ei90.json.x1.partial",
             out / "figures" / ".fig09.png.q7.partial", out / "report.md.partial"]
    for p in stale:
        p.write_text("half-written garbage")
    (out / "cache" / "tu_sweep_ei90.json").unlink()       # the piece an interrupted run did not finish
    (out / "figures" / "fig09.png").unlink()
    res = runner.run_reproduction(out, quick=True, workers=2, progress=False)
    assert res.pieces_computed == ["tu_sweep_ei90"]
    assert "fig09" in res.figures_drawn and "fig07" in res.figures_reused
    assert not any(p.exists() for p in stale)
    assert not list(out.rglob("*.partial"))
    assert (out / "data" / "fig09.csv").read_bytes() == csv_before


def test_interrupted_run_resumes_without_redoing_work(quick, tmp_path, monkeypatch):
    out, _, _ = quick
    out = _copy(out, tmp_path)
    for name in ("tu_sweep_ei70", "tu_sweep_ei110", "tu_sweep_ic0p227"):
        (out / "cache" / f"{name}.json").unlink()
    real = runner._compute_record
    calls = []

    def interrupt_second(spec, grid, key):
        calls.append(spec.name)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(spec, grid, key)
    monkeypatch.setattr(runner, "_compute_record", interrupt_second)
    with pytest.raises(KeyboardInterrupt):
        runner.run_reproduction(out, quick=True, workers=1, progress=False)
    assert (out / "cache" / f"{calls[0]}.json").is_file()  # the finished piece was kept
    assert not list(out.rglob("*.partial"))
    monkeypatch.setattr(runner, "_compute_record", real)
    res = runner.run_reproduction(out, quick=True, workers=1, progress=False)
    assert sorted(res.pieces_computed) == sorted({"tu_sweep_ei70", "tu_sweep_ei110", "tu_sweep_ic0p227"} - {calls[0]})


def test_atomic_write_replaces_whole_files(tmp_path):
    target = tmp_path / "a.csv"
    runner.atomic_write(target, "x [m]\n1\n")
    runner.atomic_write(target, "x [m]\n2\n")
    assert target.read_text() == "x [m]\n2\n"
    assert [p.name for p in tmp_path.iterdir()] == ["a.csv"]


# --- command line ----------------------------------------------------------------------------------
@pytest.mark.parametrize("flags, needle", [
    (["--workers", "0"], "--workers"), (["--workers", "-3"], "--workers"), (["--workers", "two"], "--workers")])
def test_bad_workers_exit_2_with_one_line(flags, needle, tmp_path, capsys):
    args = _parser().parse_args(["reproduce", "--out", str(tmp_path / "o"), *flags])
    assert args.func(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err
    assert not (tmp_path / "o").exists()


def test_out_that_is_a_file_exits_2(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    for out in (f, f / "sub"):
        args = _parser().parse_args(["reproduce", "--out", str(out), "--quick"])
        assert args.func(args) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--out" in err


def test_cli_reproduce_runs_and_prints_verdicts(quick, tmp_path, capsys):
    out, _, _ = quick
    out = _copy(out, tmp_path)
    args = _parser().parse_args(["reproduce", "--out", str(out), "--quick", "--workers", "1"])
    assert args.func(args) == 0
    printed = capsys.readouterr().out
    for cid in C.CLAIM_IDS:
        assert cid in printed


def test_default_out_and_workers():
    args = _parser().parse_args(["reproduce"])
    assert args.out == "flexswing-output/reproduction" and args.workers is None and not args.quick
    assert args.stiffened is True
    assert args.func is cli_reproduce.run_reproduce
    assert _parser().parse_args(["reproduce", "--no-stiffened"]).stiffened is False


def test_stick_picture_of_any_swing():
    from flexswing import plot

    fig = plot.stick_picture(fs.simulate())
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0 and len(ax.patches) > 10  # equal axes; one head circle per frame
    assert plot.figure_bytes(fig)["png"][:4] == b"\x89PNG"


def test_importing_plot_and_study_loads_no_matplotlib():
    code = ("import sys, flexswing.plot, flexswing.core.kinematics, flexswing.study.figures, flexswing.study.claims, "
            "flexswing.study.runner, flexswing.study.report, flexswing.study.cli_reproduce; "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_flexswing_command_line_runs_the_reproduction(quick, capsys):
    """Through the public CLI: a rerun into the same folder reuses every piece."""
    from flexswing.cli.main import main

    out, _, _ = quick
    assert main(["reproduce", "--quick", "--out", str(out), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert "(0 piece(s) computed, 16 reused; 0 figure(s) drawn, 9 reused)" in err
    assert main(["reproduce", "--workers", "0", "--out", str(out)]) == 2
    assert "--workers" in capsys.readouterr().err


def test_cache_keys_cover_the_package_source(monkeypatch):
    """A change to any source file of the package changes every key: no stale reuse."""
    grid = Grid.quick_grid()
    spec = figures.piece_specs(grid)[0]
    before = runner.piece_key(spec, grid)
    monkeypatch.setattr(runner, "code_fingerprint", lambda: "another source")
    assert runner.piece_key(spec, grid) != before


# --- the claims under the stiffened shaft model ----------------------------------------------------
STIFFENED = fs.SimulationOptions(shaft_model="stiffened")


def _section(md: str, title: str) -> str:
    return md.split(f"\n## {title}\n", 1)[1].split("\n## ", 1)[0]


def _section_rows(md: str) -> dict[str, list[str]]:
    """The rows of the stiffened section's table by claim id (cells split on unescaped pipes)."""
    lines = [line for line in _section(md, "Under the stiffened shaft model").splitlines()
             if line.startswith("| ") and not line.startswith("| id ")]
    cells = [[c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]] for line in lines]
    return {c[0]: c for c in cells}


def test_stiffened_section_lists_every_claim_after_the_claims_table(quick):
    out, res, _ = quick
    md = (out / "report.md").read_text()
    assert md.index("\n## Claims\n") < md.index("\n## Under the stiffened shaft model\n") < md.index("\n## Energy budget\n")
    rows = _section_rows(md)
    assert list(rows) == list(C.CLAIM_IDS)
    linear = {c.id: c.verdict for c in res.claims}
    verdicts = {C.HOLDS, C.PARTLY, C.NOT}
    for cid, cells in rows.items():
        assert len(cells) == 7
        _, _, lin_v, lin_model, st_v, st_model, changed = cells
        assert lin_v == linear[cid]                       # the linear verdict is the claims table's
        assert st_v in verdicts and st_model and re.search(r"\d", st_model)  # a verdict with its numbers
        assert changed == ("yes" if st_v != lin_v else "no")
    n_changed = sum(c[6] == "yes" for c in rows.values())
    text = _section(md, "Under the stiffened shaft model")
    assert (f"{n_changed} of the {len(C.CLAIM_IDS)} verdicts change" in text if n_changed
            else "None of the" in text)
    html = (out / "report.html").read_text()
    assert "<h2>Under the stiffened shaft model</h2>" in html and html.count("<table>") == md.count("\n|---|")
    # the same table as CSV, beside the paper's data (not in it)
    table = _rows_as_dicts(out / "stiffened" / "claims.csv")
    assert [r["id [-]"] for r in table] == list(C.CLAIM_IDS)
    assert {r["id [-]"]: r["stiffened_verdict [-]"] for r in table} == {k: v[4] for k, v in rows.items()}
    assert [c.stiffened_verdict for c in res.stiffened] == [c.verdict for c in res.stiffened_claims]


def test_stiffened_verdicts_equal_an_independent_evaluation(quick):
    """The base case on the stiffened model by simulate(), and the fig04 claims from a freshly computed piece."""
    out, res, _ = quick
    rows = _section_rows((out / "report.md").read_text())
    # base_release_time from one direct swing and the claim's criterion
    tr = fs.simulate(options=STIFFENED).release_time_s
    assert tr != fs.simulate(options=PAPER).release_time_s
    rel = abs(tr - 0.140) / 0.140
    expected = C.HOLDS if rel <= 0.05 else C.PARTLY if rel <= 0.15 else C.NOT
    assert rows["base_release_time"][4] == expected
    assert f"{tr * 1e3:.1f} ms" in rows["base_release_time"][5]
    # every claim that reads only fig04, from its piece computed here on the stiffened grid
    sgrid = S.stiffened_grid(Grid.quick_grid())
    assert sgrid.shaft_model == "stiffened" and sgrid.options().shaft_model.value == "stiffened"
    fig = figures.BY_NAME["fig04"]
    fig04 = fig.assemble({s.name: s.compute(sgrid) for s in fig.pieces(sgrid)}, sgrid)
    by_id = {c.id: c for c in res.stiffened_claims}
    for cid in ("base_release_time", "base_posture", "release_timing"):
        direct = next(c for c in C.CLAIMS if c.id == cid).evaluate({"fig04": fig04})
        assert (direct.verdict, direct.model) == (by_id[cid].verdict, by_id[cid].model)
        assert rows[cid][4] == direct.verdict


def test_the_section_leaves_the_linear_outputs_alone(quick, tmp_path):
    """The stiffened run writes no figure or data file; without it the report is the same less the section."""
    out, res, _ = quick
    on_disk = {str(p.relative_to(out)) for d in ("data", "figures") for p in (out / d).iterdir()}
    assert on_disk == {f for files in res.files.values() for f in files}
    for s in figures.piece_specs(Grid.quick_grid()):
        assert json.loads((out / "cache" / f"{s.name}.json").read_text())["grid"]["shaft_model"] == "linear"
        assert json.loads((out / "cache" / "stiffened" / f"{s.name}.json").read_text())["grid"]["shaft_model"] == "stiffened"
    copy_ = _copy(out, tmp_path)
    shutil.rmtree(copy_ / "cache" / "stiffened")
    before = {k: v for k, v in _mtimes(copy_).items() if not k.startswith("stiffened")}
    bare = runner.run_reproduction(copy_, quick=True, workers=1, progress=False, stiffened=False)
    assert bare.pieces_computed == [] and bare.figures_drawn == [] and bare.stiffened == []
    assert not (copy_ / "cache" / "stiffened").exists() or not list((copy_ / "cache" / "stiffened").iterdir())
    assert {k: v for k, v in _mtimes(copy_).items() if not k.startswith("stiffened")} == before
    assert [(c.id, c.verdict, c.model) for c in bare.claims] == [(c.id, c.verdict, c.model) for c in res.claims]

    def without_run_line(md: str) -> str:
        return re.sub(r"^Generated by .*$", "", md, count=1, flags=re.M)
    with_section = (out / "report.md").read_text()
    section = "\n## Under the stiffened shaft model\n" + _section(with_section, "Under the stiffened shaft model")
    assert section in with_section
    assert without_run_line(with_section.replace(section, "", 1)) == without_run_line((copy_ / "report.md").read_text())


def test_a_stiffened_piece_that_fails_leaves_its_claims_unevaluated(quick, tmp_path, monkeypatch):
    out, _, _ = quick
    out = _copy(out, tmp_path)
    (out / "cache" / "stiffened" / "rigid.json").unlink()
    real = runner._compute_record

    def fail_rigid(spec, grid, key):
        if spec.name == "rigid" and grid.shaft_model == "stiffened":
            raise RuntimeError("no rigid swing today")
        return real(spec, grid, key)
    monkeypatch.setattr(runner, "_compute_record", fail_rigid)
    res = runner.run_reproduction(out, quick=True, workers=1, progress=False)
    assert res.pieces_computed == [] and res.stiffened_pieces_computed == ["rigid"]
    assert res.stiffened_pieces_failed == {"rigid": "RuntimeError: no rigid swing today"}
    rows = _section_rows((out / "report.md").read_text())
    fig05_claims = [c.id for c in C.CLAIMS if c.figure == "fig05"]
    for cid in C.CLAIM_IDS:
        if cid in fig05_claims:
            assert rows[cid][4] == S.NOT_EVALUATED and rows[cid][6] == "n/a"
            assert "no rigid swing today" in rows[cid][5]
        else:
            assert rows[cid][4] != S.NOT_EVALUATED
    # the failure is cached with its key: a rerun does not retry it
    monkeypatch.setattr(runner, "_compute_record", real)
    again = runner.run_reproduction(out, quick=True, workers=1, progress=False)
    assert again.stiffened_pieces_computed == [] and again.stiffened_pieces_failed == res.stiffened_pieces_failed


def test_compare_and_sentence():
    lin = [C.Claim("a", "pa", "1 m/s", C.HOLDS, "", "", "fig04"), C.Claim("b", "pb", "2 m/s", C.NOT, "", "", "fig05"),
           C.Claim("c", "pc", "3 m/s", C.PARTLY, "", "", "fig07")]
    st = [C.Claim("a", "pa", "1.5 m/s", C.PARTLY, "", "", "fig04"), C.Claim("b", "pb", "2 m/s", C.NOT, "", "", "fig05"),
          C.Claim("c", "pc", "", S.NOT_EVALUATED, "", "fig07: piece failed", "fig07")]
    ch = S.compare(lin, st)
    assert [c.changed for c in ch] == [True, False, None]
    assert ch[2].stiffened_model == "fig07: piece failed"
    assert S.changes_sentence(ch) == ("1 of the 3 verdicts changes under the stiffened shaft model: a (holds -> "
                                      "partly); 1 could not be evaluated (c).")
    assert S.changes_sentence(ch[1:2]) == "None of the 1 verdicts changes under the stiffened shaft model."
    assert S.changes_table(ch)["changed [-]"] == ["yes", "no", "n/a"]
    with pytest.raises(ValueError):
        S.compare(lin, st[:2])


def test_sigterm_stops_the_run_and_its_workers(tmp_path):
    """Issue 10: SIGTERM to reproduce left its pool workers running."""
    import signal
    import subprocess
    import sys
    import time

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).resolve().parent.parent / "src"),
                                         env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    p = subprocess.Popen([sys.executable, "-m", "flexswing", "reproduce", "--quick", "--workers", "2",
                          "--no-stiffened", "--out", str(tmp_path / "out")], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, env=env)
    kids: list[str] = []
    deadline = time.time() + 60
    while time.time() < deadline and not kids and p.poll() is None:
        time.sleep(0.2)
        kids = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True).stdout.split()
    if p.poll() is not None:
        pytest.skip("the run finished before it could be stopped")
    p.send_signal(signal.SIGTERM)
    out, _ = p.communicate(timeout=60)
    assert p.returncode in (143, 0), out
    time.sleep(0.5)
    assert kids and not [k for k in kids if os.path.exists(f"/proc/{k}")]


DAMAGES = ("truncate", "empty", "garbage", "key_only", "list", "tables_emptied")


def _damage(path: Path, how: str) -> None:
    raw = path.read_bytes()
    if how == "truncate":
        path.write_bytes(raw[: len(raw) // 2])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "garbage":
        path.write_bytes(b"\x89PNG not really" if path.suffix == ".png" else b"garbage,1\n2,3\n")
    elif path.suffix == ".json":
        rec = json.loads(raw)
        if how == "key_only":
            path.write_text(json.dumps({"key": rec.get("key")}))
        elif how == "list":
            path.write_text("[1, 2]")
        else:
            if "tables" in rec:
                rec["tables"] = {k: {} for k in rec["tables"]}
            rec["files"] = []
            path.write_text(json.dumps(rec))
    else:
        path.write_bytes(raw[: len(raw) // 3])


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                HealthCheck.too_slow])
@given(which=st.sampled_from(["piece", "figure_record", "csv", "png"]), how=st.sampled_from(DAMAGES),
       pick=st.integers(0, 1000))
def test_a_damaged_cache_or_output_is_recomputed_not_trusted(quick, tmp_path_factory, which, how, pick):
    """Issue 10: damaged cache records crashed every rerun, damaged outputs were kept; now each is rebuilt."""
    src, _, _ = quick
    out = tmp_path_factory.mktemp("damaged") / "out"
    shutil.copytree(src, out)
    pools = {"piece": [p for p in (out / "cache").glob("*.json") if not p.name.endswith(".figure.json")],
             "figure_record": sorted((out / "cache").glob("*.figure.json")),
             "csv": sorted((out / "data").glob("*.csv")), "png": sorted((out / "figures").glob("*.png"))}
    files = sorted(pools[which])
    target = files[pick % len(files)]
    before = target.read_bytes()
    _damage(target, how)
    res = runner.run_reproduction(out, quick=True, workers=1, progress=False, stiffened=False)
    assert res.claims
    if which in ("csv", "png", "piece"):
        assert target.read_bytes() == before or which == "png"   # the PNG is redrawn (same pixels, maybe other bytes)
        assert target.stat().st_size > 0
    if which == "piece":
        assert target.stem in res.pieces_computed
    elif which in ("csv", "png"):
        assert res.figures_drawn   # the figure that owns the file was drawn again
    else:   # the record is whole again, and every output it vouches for is the one it hashed
        rec = json.loads(target.read_text())
        assert isinstance(rec, dict) and rec["digests"]
        assert all(runner.file_digest(out / f) == d for f, d in rec["digests"].items())
