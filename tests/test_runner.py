"""flexswing.study.runner: the quick reproduction's files, its cache (reuse, stale partial files, interruption,
damage, a changed source), the stiffened pieces beside the linear ones, and SIGTERM.
"""

from __future__ import annotations

from pathlib import Path
import json
import os
import re
import shutil
import time

from hypothesis import HealthCheck
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
import pytest

from flexswing.study import claims as C
from flexswing.study import figures
from flexswing.study import runner
from flexswing.study import stiffened as S
from flexswing.study.grid import Grid

from reproduction import _read_csv, _column, _rows_as_dicts, _copy, _significant_digits, _mtimes, _section, _section_rows, DAMAGES, _damage


# --- what the run writes --------------------------------------------------------------------
def test_quick_run_is_complete(quick):
    out, res, _ = quick   # (its wall time is a benchmark: benchmarks/bench_reproduce.py)
    assert sorted(res.pieces_computed) == sorted(s.name for s in figures.piece_specs(Grid.quick_grid()))
    assert sorted(res.figures_drawn) == sorted(figures.FIGURE_NAMES)
    for name in ("report.md", "report.html", "summary.json"):
        assert (out / name).stat().st_size > 0

def test_the_base_case_viewer_beside_the_report_swings_fig04s_base_case(quick):
    """viewer-base-case.html: linked from both reports under Fig. 4, its swing the release study's base case."""
    out, res, _ = quick
    page = (out / runner.BASE_CASE_VIEWER).read_text()
    assert f'href="{runner.BASE_CASE_VIEWER}"' in (out / "report.html").read_text()
    assert f"]({runner.BASE_CASE_VIEWER})" in (out / "report.md").read_text()
    data = json.loads(re.search(r'<script type="application/json" id="swing-data">(.*?)</script>', page, re.S).group(1))
    (club,) = data["clubs"]
    base = res.summary["headline"]["base_case"]
    assert club["hv_mps"] == round(base["head_speed_mps"], 3) and club["label"].startswith("base case")
    assert club["release_ms"] == round(1e3 * base["release_time_s"], 3)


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

def test_second_run_reuses_the_cache(quick, tmp_path):
    out, _, _ = quick
    out = _copy(out, tmp_path)
    before = _mtimes(out)
    res = runner.run_reproduction(out, quick=True, workers=2, progress=False)
    assert res.pieces_computed == [] and res.figures_drawn == []
    assert res.stiffened_pieces_computed == [] and len(res.stiffened_pieces_reused) == len(figures.piece_specs(Grid()))
    assert _mtimes(out) == before

def test_the_count_of_done_tasks_has_its_total_from_the_start(quick, tmp_path):
    """Issue 21, item 3: the log's counter jumped from "(16 of 25)" to "(17 of 41)" when the stiffened
    pieces were added after the figures; now every line has the same total and the last reaches it."""
    out = _copy(quick[0], tmp_path)
    linear = figures.piece_specs(Grid.quick_grid())[0].name
    (out / "cache" / f"{linear}.json").unlink()                           # a piece, so its figures redraw
    for path in sorted((out / "cache" / "stiffened").glob("*.json"))[:2]:  # and two stiffened pieces
        path.unlink()
    lines = []
    runner.run_reproduction(out, quick=True, workers=1, progress=False, log=lines.append)
    counts = [tuple(map(int, m.groups())) for m in (re.search(r"\((\d+) of (\d+)\)$", x) for x in lines) if m]
    assert len(counts) >= 3, lines
    assert {total for _, total in counts} == {counts[-1][1]}, lines
    assert [n for n, _ in counts] == sorted(n for n, _ in counts) and counts[-1][0] == counts[-1][1], lines


def test_the_figures_asked_for_up_front_are_those_the_claims_read(quick):
    """The stiffened pieces are counted from :func:`figures_asked` before any figure exists; the figures
    the claims read once assembled add none (or the count would grow during the run)."""
    from reproduction import _assembled

    _, read = S.figures_read(_assembled(quick[0]))
    assert S.figures_asked() == read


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

@pytest.mark.parametrize("link", ["data", "cache", "figures"])
def test_a_subfolder_that_is_a_link_out_of_the_folder_is_refused_before_any_piece(tmp_path, link, monkeypatch):
    """Issue 20, item 7 for reproduce: nothing is written through a link out of --out (the run stops
    before it computes a piece, and the folder the link points to stays empty)."""
    elsewhere, out = tmp_path / "elsewhere", tmp_path / "out"
    elsewhere.mkdir()
    out.mkdir()
    os.symlink(elsewhere, out / link)
    monkeypatch.setattr(runner, "_compute_record", lambda *a: pytest.fail("a piece was computed"))
    with pytest.raises(OSError, match="symbolic link"):
        runner.run_reproduction(out, quick=True, workers=1, progress=False, stiffened=False)
    assert list(elsewhere.iterdir()) == []


def test_a_report_file_that_is_a_link_is_not_written_through(tmp_path):
    target, out = tmp_path / "keep.md", tmp_path / "out"
    target.write_text("keep")
    out.mkdir()
    os.symlink(target, out / "report.md")
    with pytest.raises(OSError, match="symbolic link"):
        runner.write_if_changed(out, "report.md", "new")
    assert target.read_text() == "keep"
    assert runner.write_if_changed(out, "summary.json", "{}") and not runner.write_if_changed(out, "summary.json", "{}")


def test_a_second_run_into_a_folder_in_use_is_refused_naming_the_holder(tmp_path, monkeypatch):
    """Two reproductions into one folder would interleave their files: the second is refused at once."""
    from flexswing.common.files import folder_lock

    monkeypatch.setattr(runner, "_compute_record", lambda *a: pytest.fail("a piece was computed"))
    with folder_lock(tmp_path, "another run"):
        with pytest.raises(runner.ReproduceError, match=f"pid {os.getpid()}"):
            runner.run_reproduction(tmp_path, quick=True, workers=1, progress=False, stiffened=False)
    assert not (tmp_path / "report.md").exists()

def test_cache_keys_cover_the_package_source(monkeypatch):
    """A change to any source file of the package changes every key: no stale reuse."""
    grid = Grid.quick_grid()
    spec = figures.piece_specs(grid)[0]
    before = runner.piece_key(spec, grid)
    monkeypatch.setattr(runner, "code_fingerprint", lambda: "another source")
    assert runner.piece_key(spec, grid) != before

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
    before = _section_rows((out / "report.md").read_text())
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
        else:   # the other claims as before (some not evaluated there too: their swings are beyond the model)
            assert rows[cid] == before[cid]
    # the failure is cached with its key: a rerun does not retry it
    monkeypatch.setattr(runner, "_compute_record", real)
    again = runner.run_reproduction(out, quick=True, workers=1, progress=False)
    assert again.stiffened_pieces_computed == [] and again.stiffened_pieces_failed == res.stiffened_pieces_failed

@pytest.mark.slow   # a reproduction in a subprocess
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

@pytest.mark.slow   # fuzzing: eight damaged copies, each rerun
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
