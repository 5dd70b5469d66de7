"""Run the reproduction: pieces in parallel, a cache keyed by the inputs, atomic files.

Layout of the output folder::

    report.md, report.html, summary.json
    viewer-base-case.html       the base case's swing (Fig. 4) in the swing viewer (study.viewer), linked from the report
    figures/figNN.png, figures/figNN.svg
    data/figNN.csv (and figNN_*.csv)
    cache/<piece>.json          one computed piece: its key, parameters, tables and facts
    cache/<figure>.figure.json  the key its CSVs and images were made from
    stiffened/claims.csv        the claims on the linear and on the stiffened shaft model, side by side
    stiffened/validity.csv      per model and piece, its swings within the model's validated range, beyond, diverged
    cache/stiffened/<piece>.json  a piece computed on the stiffened shaft model

After the reproduction proper (the paper's linear shaft model), the pieces of the figures
the claims read are computed again with ``Grid(shaft_model="stiffened")``, in the same pool
and cache, and the claims are scored on them (:mod:`flexswing.study.stiffened`); nothing of
that run is drawn, and it goes into the report's section "Under the stiffened shaft model"
only (``stiffened=False`` skips it).

A piece's key is the SHA-256 of its name, function and parameters, the grid,
``flexswing.__version__`` and :func:`code_fingerprint` (a hash of the package's source, so
that a change to the physics, the analyses or the plots is never answered from a stale
cache); a figure's key adds the keys of its pieces. A piece or figure
whose stored key matches (and whose files all exist) is not redone. Every file is written to
a temporary ``.<name>.*.partial`` in its own folder and moved into place with
:func:`os.replace`, and a figure's record is written only after its files, so an interrupted
run leaves no half-written file and a rerun redoes only what was unfinished (stale
``.partial`` files are removed at the start).
"""

from __future__ import annotations

import contextlib
import csv
import functools
import hashlib
import io
import json
import os
import signal
import threading
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from flexswing.common.version import __version__
from flexswing.common.files import (FolderInUseError, atomic_write, folder_lock, inside, output_folder, read_inside,
                                    write_inside)
from flexswing.common.numerics import finite_or_none
from flexswing.simulator.result import csv_cell
from .base import FigureData, Piece, PieceSpec
from .claims import CRITERIA, Claim
from .figures import FIGURES, piece_specs, render
from .grid import Grid
from .stiffened import (VerdictChange, changes_sentence, changes_table, compare, evaluate_available, figures_asked,
                        figures_read,
                        stiffened_grid, validity_counts, validity_table)

DEFAULT_OUT = Path("flexswing-output") / "reproduction"
SUBDIRS = ("cache", "figures", "data")
STIFFENED_SUBDIRS = ("stiffened", "cache/stiffened")  # the stiffened model's claims and its pieces


class ReproduceError(ValueError):
    """Bad input to the reproduction (an output path that is a file, a worker count below 1)."""


@dataclass
class RunResult:
    """What one run did and found."""

    out_dir: Path
    quick: bool
    workers: int
    cpu_count: int
    wall_s: float
    pieces_computed: list[str] = field(default_factory=list)
    pieces_reused: list[str] = field(default_factory=list)
    figures_drawn: list[str] = field(default_factory=list)
    figures_reused: list[str] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)
    summary: dict = field(default_factory=dict)
    files: dict[str, list[str]] = field(default_factory=dict)  # figure -> files relative to out_dir
    # the claims on the stiffened shaft model (empty when skipped)
    stiffened_claims: list[Claim] = field(default_factory=list)
    stiffened: list[VerdictChange] = field(default_factory=list)
    stiffened_pieces_computed: list[str] = field(default_factory=list)
    stiffened_pieces_reused: list[str] = field(default_factory=list)
    stiffened_pieces_failed: dict[str, str] = field(default_factory=dict)  # piece -> error


# --- files ---------------------------------------------------------------------------------
def write_if_changed(out: Path, relative: str, data: bytes | str) -> bool:
    """Write ``out / relative`` in place (never through a link out of ``out``: write_inside) unless it
    already holds exactly ``data`` (keeps its mtime)."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        if read_inside(out, relative) == raw:
            return False
    except OSError:
        pass
    write_inside(out, relative, raw)
    return True


BASE_CASE_VIEWER = "viewer-base-case.html"


def base_case_viewer(grid: Grid) -> str:
    """The swing viewer's page of the base case (Fig. 4's solid line: released at the zero crossing),
    swung again here with its histories (one swing, some 0.1 s), as the release study swings it."""
    from flexswing.simulator.describe import describe_inputs
    from flexswing.simulator.swing import PreparedSwing
    from .figures.fig04 import case_title
    from .pieces import base_case
    from .viewer import ViewedSwing, viewer_html

    club, torque = base_case(grid)
    options = grid.options()
    swing = PreparedSwing(club, options=options).simulate(torque)
    label = case_title("base", {"tmax_nm": torque.tmax_nm, "tu_s": torque.tu_s})   # as Fig. 4's panel names it
    return viewer_html([ViewedSwing(label, swing, describe_inputs(swing))], title="flexswing: the base case's swing (Fig. 4)",
                       note="The paper's base case as the reproduction swings it: Fig. 4's solid line. "
                            "Move the slider or press play.")


def remove_partials(out_dir: Path) -> list[Path]:
    """Delete the ``*.partial`` files an interrupted run may have left in the output folders."""
    removed = []
    for folder in (out_dir, *(out_dir / d for d in (*SUBDIRS, *STIFFENED_SUBDIRS))):
        if folder.is_dir():
            for p in folder.glob("*.partial"):
                if p.is_file():
                    p.unlink()
                    removed.append(p)
            for p in folder.glob(".*.partial"):
                if p.is_file():
                    p.unlink()
                    removed.append(p)
    return removed


def _json_default(obj: Any) -> Any:
    if hasattr(obj, "item"):      # numpy scalars
        return obj.item()
    if hasattr(obj, "tolist"):    # numpy arrays
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


def to_json(obj: Any, *, strict: bool = False) -> str:
    """JSON text; ``strict`` turns NaN and infinities into null (for files others read)."""
    if strict:
        obj = finite_or_none(json.loads(json.dumps(obj, default=_json_default)))
        return json.dumps(obj, indent=2, sort_keys=False, allow_nan=False) + "\n"
    return json.dumps(obj, default=_json_default, separators=(",", ":"))


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 of every Python source file of the flexswing package (names and contents)."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def key_of(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=_json_default).encode()).hexdigest()


def csv_text(table: Mapping[str, list]) -> str:
    """A table as CSV: the header holds the column names with units ("tu [s]"); floats to 12
    significant digits, without float noise (:func:`flexswing.simulator.result.csv_number`: a time
    0.30000000000000004 is written 0.3). Every digit stays in the cache and in summary.json."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    cols = list(table)
    w.writerow(cols)
    w.writerows([csv_cell(v) for v in row] for row in zip(*(table[c] for c in cols)))
    return buf.getvalue()


# --- pieces --------------------------------------------------------------------------------
def piece_key(spec: PieceSpec, grid: Grid) -> str:
    return key_of({"piece": spec.name, "function": spec.function_name, "params": spec.params, "grid": grid.as_dict(),
                   "flexswing": __version__, "code": code_fingerprint()})


def _content_digest(tables: Any, meta: Any) -> str:
    """The hash of a piece's results as JSON reads them back (so a record checks itself on load)."""
    return key_of(json.loads(to_json({"tables": tables, "meta": meta})))


def _piece_record(spec: PieceSpec, key: str, piece: Piece, grid: Grid) -> dict:
    return {"key": key, "piece": spec.name, "function": spec.function_name, "params": spec.params,
            "flexswing": __version__, "code": code_fingerprint(), "grid": grid.as_dict(),
            "tables": piece.tables, "meta": piece.meta, "digest": _content_digest(piece.tables, piece.meta)}


def _valid_record(rec: Any, key: str) -> bool:
    """A cache record that is whole: the right key, and a piece whose results match their digest
    (or an error record). Anything else (truncated, emptied, edited, not a dict) is recomputed."""
    if not isinstance(rec, dict) or rec.get("key") != key:
        return False
    if "error" in rec:
        return isinstance(rec["error"], str)
    if not (isinstance(rec.get("piece"), str) and isinstance(rec.get("tables"), dict)
            and isinstance(rec.get("meta"), dict)):
        return False
    try:
        return rec.get("digest") == _content_digest(rec["tables"], rec["meta"])
    except (TypeError, ValueError):
        return False


def _load_piece(path: Path, key: str) -> Piece | None:
    rec = _load_record(path, key)
    if rec is None or "error" in rec:
        return None
    return Piece(rec["piece"], rec["tables"], rec["meta"])


def file_digest(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def _compute_record(spec: PieceSpec, grid: Grid, key: str) -> str:
    """Worker task: compute one piece and return its cache record as JSON text."""
    piece = spec.compute(grid)
    return to_json(_piece_record(spec, key, piece, grid))


def _compute_record_or_error(spec: PieceSpec, grid: Grid, key: str) -> str:
    """Worker task of the stiffened run: as :func:`_compute_record`, but a piece that fails gives an error record.

    The error is cached like a piece (same key): the inputs determine it.
    """
    try:
        return _compute_record(spec, grid, key)
    except Exception as exc:
        return to_json({"key": key, "piece": spec.name, "function": spec.function_name, "params": spec.params,
                        "flexswing": __version__, "code": code_fingerprint(), "grid": grid.as_dict(),
                        "error": f"{type(exc).__name__}: {exc}"})


def _load_record(path: Path, key: str) -> dict | None:
    """A whole cache record (a piece or an error record) whose key matches, else None."""
    try:
        rec = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return rec if _valid_record(rec, key) else None


def _render(data: FigureData) -> dict[str, bytes]:
    """Worker task: draw one figure."""
    return render(data)


def _worker_init() -> None:
    # Ctrl-C goes to the whole process group: let the parent handle it and stop the pool.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _Executor:
    """A process pool, or in-process execution for one worker."""

    def __init__(self, workers: int):
        self.pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init) if workers > 1 else None

    def run(self, tasks: list[tuple[Callable, tuple, Any]], on_done: Callable[[Any, Any], None]) -> None:
        """Run ``fn(*args)`` for each (fn, args, tag); call on_done(tag, result) as each finishes."""
        if self.pool is None:
            for fn, args, tag in tasks:
                on_done(tag, fn(*args))
            return
        futures: dict[Future, Any] = {self.pool.submit(fn, *args): tag for fn, args, tag in tasks}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                on_done(futures[f], f.result())

    def close(self, cancel: bool = False) -> None:
        """Shut the pool down; ``cancel`` also stops the workers' running tasks (Ctrl-C, SIGTERM)."""
        if self.pool is not None:
            workers = list(getattr(self.pool, "_processes", {}).values()) if cancel else []
            self.pool.shutdown(wait=not cancel, cancel_futures=cancel)
            for p in workers:
                if p.is_alive():
                    p.terminate()
            for p in workers:
                p.join(timeout=5)


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    class _Bar(tqdm):
        monitor_interval = 0  # no monitor thread: the pool forks while the bar is alive

    return _Bar(total=total, desc="reproduce", unit="task", disable=not enabled or total == 0, leave=False,
                file=sys.stderr)


# --- the run -------------------------------------------------------------------------------
def check_inputs(out_dir: str | os.PathLike, workers: int | None) -> tuple[Path, int]:
    """Validate the output folder and the worker count; raise ReproduceError with one line."""
    out = Path(out_dir).expanduser()
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ReproduceError(f"--workers {workers!r}: must be a whole number >= 1")
    output_folder(out, lambda path, why: ReproduceError(f"--out {path}: {why}"), create=False)
    return out, workers


def run_reproduction(out_dir: str | os.PathLike = DEFAULT_OUT, *, quick: bool = False, workers: int | None = None,
                     progress: bool | None = None, log: Callable[[str], None] | None = None,
                     stiffened: bool = True) -> RunResult:
    """Regenerate every analysis, figure, CSV, the report and summary.json into ``out_dir``.

    Parameters
    ----------
    out_dir : output folder (created).
    quick : coarse grids (CI); see :meth:`flexswing.study.grid.Grid.quick_grid`.
    workers : processes for the sweeps (default: os.cpu_count()); 1 runs in-process.
    progress : show a tqdm bar (default: when stderr is a terminal).
    log : called with one line per notable step (default: silent).
    stiffened : also score the claims on the stiffened shaft model (the report's section "Under the
        stiffened shaft model", ``stiffened/claims.csv``); the figures and the claims table stay on the
        paper's linear model either way.
    """
    t0 = time.perf_counter()
    out, workers = check_inputs(out_dir, workers)
    if progress is None:
        progress = sys.stderr.isatty()
    say = log or (lambda s: None)
    if threading.current_thread() is threading.main_thread():
        # SIGTERM stops the run as Ctrl-C does: the pool's workers go with it (the except below).
        previous_term = signal.signal(signal.SIGTERM, _raise_on_sigterm)
    else:
        previous_term = None
    try:
        return _run(out, quick, workers, progress, say, t0, stiffened)
    finally:
        if previous_term is not None:
            signal.signal(signal.SIGTERM, previous_term)


def _raise_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)


def _run(out: Path, quick: bool, workers: int, progress: bool, say: Callable[[str], None], t0: float,
         stiffened: bool) -> "RunResult":
    """The body of :func:`run_reproduction` (which validates the inputs and handles SIGTERM)."""
    out.mkdir(parents=True, exist_ok=True)
    try:
        with folder_lock(out, "reproduce"):   # one run a folder: a second one is refused, naming this one
            return _run_locked(out, quick, workers, progress, say, t0, stiffened)
    except FolderInUseError as exc:
        raise ReproduceError(f"--out {out}: {exc}") from None


def _subfolder(out: Path, relative: str) -> None:
    """``out / relative`` made where missing, and checked to be a real folder, not a link out of ``out``."""
    with contextlib.suppress(FileExistsError):
        (out / relative).mkdir()
    inside(out, relative, directory=True)


def _run_locked(out: Path, quick: bool, workers: int, progress: bool, say: Callable[[str], None], t0: float,
                stiffened: bool) -> "RunResult":
    grid = Grid.quick_grid() if quick else Grid.full()
    for d in SUBDIRS:
        _subfolder(out, d)
    stale = remove_partials(out)
    if stale:
        say(f"removed {len(stale)} stale partial file(s) from an interrupted run")
    result = RunResult(out, quick, workers, os.cpu_count() or 1, 0.0)

    specs = piece_specs(grid)
    keys = {s.name: piece_key(s, grid) for s in specs}
    pieces: dict[str, Piece] = {}
    todo = []
    for s in specs:
        cached = _load_piece(out / "cache" / f"{s.name}.json", keys[s.name])
        if cached is not None:
            pieces[s.name] = cached
            result.pieces_reused.append(s.name)
        else:
            todo.append(s)
    todo.sort(key=lambda s: -s.cost)

    fig_keys = {f.name: key_of({"figure": f.name, "pieces": [keys[p] for p in f.piece_names(grid)],
                                "code": code_fingerprint(), "flexswing": __version__})
                for f in FIGURES}

    def figure_files(name: str, data: FigureData) -> list[str]:
        return [f"figures/{name}.png", f"figures/{name}.svg"] + [f"data/{stem}.csv" for stem in data.tables]

    def figure_current(name: str, files: list[str]) -> bool:
        """Whether the figure's record matches and every output file is the one it wrote (by hash)."""
        try:
            rec = json.loads((out / "cache" / f"{name}.figure.json").read_text())
        except (OSError, ValueError):
            return False
        if not isinstance(rec, dict) or rec.get("key") != fig_keys[name] or not isinstance(rec.get("digests"), dict):
            return False
        return all(rec["digests"].get(f) is not None and rec["digests"].get(f) == file_digest(out / f) for f in files)

    # The stiffened pieces of the figures the claims ask for, counted before the bar starts (its total
    # known up front: "(16 of 25)" once jumped to "(17 of 41)" when they were added after the figures).
    s_specs: dict[str, PieceSpec] = {}
    s_pieces: dict[str, Piece] = {}
    s_todo: list[PieceSpec] = []
    s_figures: list = []
    if stiffened:
        sgrid = stiffened_grid(grid)
        for d in STIFFENED_SUBDIRS:
            _subfolder(out, d)

    def add_stiffened(names: set[str]) -> list[PieceSpec]:
        """The stiffened pieces of the figures ``names`` not yet counted, those from the cache loaded."""
        new = []
        for f in FIGURES:
            if f.name not in names or f in s_figures:
                continue
            s_figures.append(f)
            for s in f.pieces(sgrid):
                if s.name in s_specs:
                    continue
                s_specs[s.name] = s
                rec = _load_record(out / "cache" / "stiffened" / f"{s.name}.json", piece_key(s, sgrid))
                if rec is None:
                    new.append(s)
                    continue
                if "error" in rec:
                    result.stiffened_pieces_failed[s.name] = rec["error"]
                else:
                    s_pieces[s.name] = Piece(rec["piece"], rec["tables"], rec["meta"])
                result.stiffened_pieces_reused.append(s.name)
        new.sort(key=lambda s: -s.cost)
        s_todo.extend(new)
        return new

    if stiffened:
        add_stiffened(figures_asked())

    n_workers = max(1, min(workers, len(todo) or 1))
    executor = _Executor(n_workers)
    bar = _progress(len(todo) + len(FIGURES) + len(s_todo), progress)

    finished = [0]

    def tick(what: str) -> None:
        """One task done: the bar on a terminal, else a line (a log shows the run is alive)."""
        bar.update(1)
        finished[0] += 1
        if not progress:
            say(f"done: {what} ({finished[0]} of {bar.total})")
    try:
        def piece_done(spec: PieceSpec, text: str) -> None:
            write_inside(out, f"cache/{spec.name}.json", text)
            rec = json.loads(text)
            pieces[spec.name] = Piece(rec["piece"], rec["tables"], rec["meta"])
            result.pieces_computed.append(spec.name)
            tick(f"piece {spec.name}")

        if todo:
            say(f"computing {len(todo)} piece(s) on {n_workers} worker(s); {len(result.pieces_reused)} from the cache")
        executor.run([(_compute_record, (s, grid, keys[s.name]), s) for s in todo], piece_done)

        figs: dict[str, FigureData] = {}
        to_draw = []
        for f in FIGURES:
            data = f.assemble({p: pieces[p] for p in f.piece_names(grid)}, grid)
            figs[f.name] = data
            files = figure_files(f.name, data)
            result.files[f.name] = files
            if figure_current(f.name, files):
                result.figures_reused.append(f.name)
                finished[0] += 1   # counted as the bar counts it, so that the count ends at the total
                bar.update(1)
            else:
                to_draw.append(data)

        def figure_done(data: FigureData, images: dict[str, bytes]) -> None:
            for stem, table in data.tables.items():
                write_inside(out, f"data/{stem}.csv", csv_text(table))
            for fmt, raw in images.items():
                write_inside(out, f"figures/{data.name}.{fmt}", raw)
            write_inside(out, f"cache/{data.name}.figure.json",
                         to_json({"key": fig_keys[data.name], "files": result.files[data.name],
                                  "digests": {f: file_digest(out / f) for f in result.files[data.name]}}))
            result.figures_drawn.append(data.name)
            tick(f"figure {data.name}")

        # The claims are pure: scored now, they say which figures the stiffened run must rebuild.
        claims, read = figures_read(figs)
        s_tasks: list[tuple[Callable, tuple, Any]] = []
        if stiffened:
            extra = add_stiffened(read)   # a figure a claim reads after its first: counted now (none today)
            if extra:
                bar.total += len(extra)
                bar.refresh()
            if s_todo:
                say(f"stiffened shaft model: computing {len(s_todo)} piece(s) for the claims; "
                    f"{len(result.stiffened_pieces_reused)} from the cache")
            s_tasks = [(_compute_record_or_error, (s, sgrid, piece_key(s, sgrid)), ("piece", s)) for s in s_todo]

        def task_done(tag: tuple, value: Any) -> None:
            if tag[0] == "figure":
                figure_done(tag[1], value)
                return
            spec = tag[1]
            write_inside(out, f"cache/stiffened/{spec.name}.json", value)
            rec = json.loads(value)
            if "error" in rec:
                result.stiffened_pieces_failed[spec.name] = rec["error"]
            else:
                s_pieces[spec.name] = Piece(rec["piece"], rec["tables"], rec["meta"])
            result.stiffened_pieces_computed.append(spec.name)
            tick(f"stiffened piece {spec.name}")

        # The stiffened pieces (the heavier tasks) first, then the drawings, in one pool.
        tasks = s_tasks + [(_render, (d,), ("figure", d)) for d in to_draw]
        if tasks and executor.pool is None and workers > 1 and len(tasks) > 1:
            executor = _Executor(min(workers, len(tasks)))
        executor.run(tasks, task_done)
    except BaseException:
        bar.close()
        executor.close(cancel=True)
        raise
    bar.close()
    executor.close()

    result.claims = claims
    if stiffened:
        s_figs: dict[str, FigureData] = {}
        missing: dict[str, str] = {}
        for f in s_figures:
            need = f.piece_names(sgrid)
            failed = [n for n in need if n in result.stiffened_pieces_failed]
            if failed:
                missing[f.name] = "; ".join(f"piece {n} failed on the stiffened model: "
                                            f"{result.stiffened_pieces_failed[n]}" for n in failed)
                continue
            try:
                s_figs[f.name] = f.assemble({p: s_pieces[p] for p in need}, sgrid)
            except Exception as exc:  # numbers the assembler cannot handle: the claims reading it say so
                missing[f.name] = f"assembling it on the stiffened model failed: {type(exc).__name__}: {exc}"
        result.stiffened_claims = evaluate_available(s_figs, missing)
        result.stiffened = compare(claims, result.stiffened_claims)
        write_if_changed(out, "stiffened/claims.csv", csv_text(changes_table(result.stiffened)))
        say(changes_sentence(result.stiffened))
    result.wall_s = time.perf_counter() - t0
    from . import report
    run_info = {"flexswing": __version__, "quick": quick, "workers": workers, "cpu_count": result.cpu_count,
                "wall_s": result.wall_s, "pieces_computed": len(result.pieces_computed),
                "pieces_reused": len(result.pieces_reused), "figures_drawn": len(result.figures_drawn),
                "figures_reused": len(result.figures_reused), "grid": grid.as_dict()}
    summary = {"run": run_info, "headline": report.headline(figs, claims), "criteria": dict(CRITERIA),
               "claims": [asdict(c) for c in claims]}
    result.summary = summary
    s_run = {"pieces_computed": len(result.stiffened_pieces_computed),
             "pieces_reused": len(result.stiffened_pieces_reused),
             "pieces_failed": dict(result.stiffened_pieces_failed),
             "validity_linear": validity_counts({n: pieces[n] for n in s_specs}),
             "validity_stiffened": validity_counts({n: s_pieces[n] for n in s_specs if n in s_pieces}),
             } if stiffened else None
    if s_run is not None:
        write_if_changed(out, "stiffened/validity.csv",
                         csv_text(validity_table(s_run["validity_linear"], s_run["validity_stiffened"])))
    write_if_changed(out, BASE_CASE_VIEWER, base_case_viewer(grid))
    md, html = report.build_report(out, figs, claims, grid, run_info, result.files,
                                   stiffened=result.stiffened if stiffened else None, stiffened_run=s_run,
                                   viewer=BASE_CASE_VIEWER)
    write_if_changed(out, "report.md", md)
    write_if_changed(out, "report.html", html)
    write_if_changed(out, "summary.json", to_json(summary, strict=True))
    say(f"reproduction written to {out} in {result.wall_s:.1f} s "
        f"({len(result.pieces_computed)} piece(s) computed, {len(result.pieces_reused)} reused; "
        f"{len(result.figures_drawn)} figure(s) drawn, {len(result.figures_reused)} reused)")
    return result


__all__ = ["run_reproduction", "base_case_viewer", "BASE_CASE_VIEWER", "RunResult", "ReproduceError", "check_inputs", "atomic_write", "remove_partials",
           "DEFAULT_OUT"]
