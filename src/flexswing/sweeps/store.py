"""The chunk store: ``DIR/chunks/chunk-NNNNNN.parquet`` written atomically, ``DIR/sweep.json`` (inputs, digest, version), resume, and the refusal of other inputs.

DIR is locked while a sweep writes it (``DIR/.flexswing.lock``, :func:`locked_store`): a
second sweep there is refused at once, naming the first. Every file inside DIR is read and
written in place (``common.files.inside``), never through a symbolic link out of DIR.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
from pathlib import Path
from typing import Any, Mapping


from flexswing.common.files import (FolderInUseError, NotARegularFileError, folder_lock, inside, output_folder,
                                    read_inside, write_inside)
from flexswing.sweeps.designs import FORMAT, MANIFEST, META_KEY, SweepError
from flexswing.sweeps.chunks import normalized_frame
from flexswing.sweeps.work import SweepWork


# --- the chunk store ------------------------------------------------------------------------------------
def chunk_name(index: int) -> str:
    """``chunks/chunk-000123.parquet``, inside DIR."""
    return f"chunks/chunk-{index:06d}.parquet"


def chunk_path(out: str | os.PathLike, index: int) -> Path:
    """``DIR/chunks/chunk-000123.parquet``."""
    return Path(out) / chunk_name(index)


@contextlib.contextmanager
def locked_store(out: Path, task: str = "a flexswing sweep"):
    """DIR created (parents too) and locked for the block; SweepError (one line) for a DIR that is not a
    folder, a symlink to nothing, or one another sweep is writing (its pid and host named)."""
    output_folder(out, lambda path, message: SweepError(f"{path}: {message}"))
    try:
        with folder_lock(out, task):
            yield
    except FolderInUseError as exc:
        raise SweepError(str(exc)) from None


def parquet_bytes(frame, meta: Mapping[str, Any] | None = None) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(frame, preserve_index=False)
    if meta is not None:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                               META_KEY: json.dumps(dict(meta)).encode()})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


_NEEDS_QUOTES = re.compile(r'[",\n]')   # the csv module's minimal quoting, its line terminator "\n"


def _csv_field(text: str) -> str:
    """A CSV field as the csv module's minimal quoting writes it (pandas' writer, line terminator "\n"):
    quoted (quotes doubled) where it holds a comma, a quote or a newline; a carriage return alone is not."""
    return '"' + text.replace('"', '""') + '"' if _NEEDS_QUOTES.search(text) else text


def csv_text(frame) -> str:
    """``frame.to_csv(index=False, lineterminator="\n")``, the same text, some 2.5 times faster for a sweep's
    columns (float64: repr, NaN empty; int64; strings), a table of 100,000 rows in about a second instead of
    three; a frame with any other column (or a string column holding a non-string) goes through pandas."""
    import numpy as np

    if len(frame.columns) < 2:   # (the csv module writes a lone empty field as "")
        return frame.to_csv(index=False, lineterminator="\n")
    columns = []
    for name in frame.columns:
        values = frame[name]
        if values.dtype == np.float64:
            columns.append(["" if x != x else repr(x) for x in values.to_numpy().tolist()])
        elif values.dtype == np.int64:
            columns.append([str(x) for x in values.to_numpy().tolist()])
        else:
            items = values.tolist()
            if not all(type(x) is str for x in items):
                return frame.to_csv(index=False, lineterminator="\n")
            columns.append([_csv_field(x) for x in items])
    head = ",".join(_csv_field(str(name)) for name in frame.columns)
    return head + "\n" + "".join(line + "\n" for line in map(",".join, zip(*columns)))


def write_chunk(out: Path, work: SweepWork, frame, stats: Mapping[str, Any]) -> None:
    meta = {"digest": work.digest, **{k: stats[k] for k in ("index", "rows", "swings", "seconds")}}
    write_inside(out, chunk_name(stats["index"]), parquet_bytes(frame, meta))


def read_chunk(out: Path, work: SweepWork, index: int):
    """(frame, stats) of a stored chunk of this sweep, or None when it is missing, damaged or another sweep's."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        raw = read_inside(out, chunk_name(index))
    except NotARegularFileError:   # a link or FIFO there: refused, never followed or recomputed over
        raise
    except OSError:                # unreadable: computed again, as a damaged chunk is
        return None
    if raw is None:
        return None
    try:
        table = pq.read_table(pa.BufferReader(raw))
        meta = json.loads((table.schema.metadata or {})[META_KEY])
        if (meta.get("digest") != work.digest or meta.get("index") != index
                or meta.get("rows") != work.chunks[index].rows or table.num_rows != work.chunks[index].rows
                or table.column_names != list(work.columns)):
            return None
        frame = normalized_frame(table.to_pandas(), work.columns)
    except Exception:   # noqa: BLE001 - any file pandas/pyarrow cannot read is recomputed
        return None
    return frame, meta


def result_names(work: SweepWork) -> tuple[str, str, str]:
    """The files a sweep writes in DIR beside its chunks: its rows (``results`` or a fit's ``fit``, as
    .parquet and .csv) and the manifest."""
    return (f"{work.results_stem}.parquet", f"{work.results_stem}.csv", MANIFEST)


def _clear(out: Path, names: tuple[str, ...]) -> None:
    """Remove what a sweep wrote in DIR (chunks, temporaries, results, manifest); nothing else, nothing
    outside DIR (a ``chunks`` link is refused, not followed)."""
    chunks = inside(out, "chunks", directory=True)
    if chunks.is_dir():
        for p in chunks.iterdir():
            if re.fullmatch(r"chunk-\d{6}\.parquet|\.chunk-\d{6}\.parquet\..*\.partial", p.name) and p.is_file():
                p.unlink()
    for name in names:
        for p in [out / name, *out.glob(f".{name}.*.partial")]:
            if p.is_file():
                p.unlink()


def _differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    return sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))


def read_manifest(out: Path) -> dict | None:
    """DIR's manifest (its ``digest`` and ``inputs`` at least), or None when DIR has none; SweepError (one
    line, pointing to --force) when it cannot be read."""
    manifest = out / MANIFEST
    if not os.path.lexists(manifest):
        return None
    try:
        held = json.loads(read_inside(out, MANIFEST).decode("utf-8"))
        held["digest"], held["inputs"]   # noqa: B018 - both there, or the manifest is not a sweep's
    except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as exc:
        raise SweepError(f"{manifest}: cannot read the sweep's manifest ({exc}); give --force (force=True) to "
                         f"start the sweep afresh in {out}") from None
    return held


def open_store(out: Path, work: SweepWork, force: bool) -> None:
    """Make DIR (created and locked: :func:`locked_store`) ready for this sweep: refuse another sweep's DIR
    unless ``force`` (which clears it). A link or anything but a regular file where the sweep writes
    (``chunks/``, its chunks, the results, the manifest) is NotARegularFileError, before anything is written."""
    names = result_names(work)
    for name in names:
        inside(out, name)
    inside(out, "chunks", directory=True)
    if force:
        _clear(out, names)
    elif (held := read_manifest(out)) is not None:
        old_digest, old_inputs = held["digest"], held["inputs"]
        if old_digest != work.digest:
            diff = _differences(old_inputs, work.inputs) if isinstance(old_inputs, dict) else []
            what = f" (they differ in: {', '.join(diff)})" if diff else ""
            raise SweepError(f"{out} holds another sweep: its inputs are not these{what}; rerun with the same "
                             f"inputs to resume it, choose another --out, or give --force (force=True) to discard it")
    elif (out / "chunks").is_dir() and any((out / "chunks").glob("chunk-*.parquet")):
        raise SweepError(f"{out}/chunks holds chunk files but {out} has no {MANIFEST}: give --force (force=True) "
                         f"to discard them, or choose another --out")
    (out / "chunks").mkdir(exist_ok=True)
    leftovers = list((out / "chunks").glob(".chunk-*.partial")) + [
        p for name in names for p in out.glob(f".{name}.*.partial")]
    for p in leftovers:   # left by a run killed while writing
        if p.is_file():
            p.unlink()


def manifest_data(work: SweepWork, **extra) -> dict:
    return {"format": FORMAT, "flexswing_version": work.inputs["flexswing_version"], "digest": work.digest,
            "kind": work.kind, "rows": work.rows, "unit": work.unit, "chunks": len(work.chunks),
            "columns": list(work.result_columns), "cor": work.cor, **work.about, **extra, "inputs": work.inputs}


def write_manifest(out: Path, data: Mapping[str, Any]) -> None:
    write_inside(out, MANIFEST, json.dumps(data, indent=2, allow_nan=False) + "\n")
