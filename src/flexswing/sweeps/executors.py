"""Running a sweep's chunks: progress, the serial and Dask executors, and :func:`run_sweep` (resume, assemble, results files)."""

from __future__ import annotations

import math
import os
import time
import warnings
from pathlib import Path
from typing import Any, Callable, Mapping


from flexswing.common.files import write_inside
from flexswing.common.progress import Progress, progress_mode
from flexswing.core.specs import SpecError
from flexswing.sweeps.designs import MANIFEST, SweepError, checked_int
from flexswing.sweeps.chunks import compute_chunk, normalized_frame
from flexswing.sweeps.work import SweepWork
from flexswing.sweeps.store import (csv_text, locked_store, manifest_data, open_store, parquet_bytes, read_chunk,
                                    read_manifest, result_names, write_chunk, write_manifest)


# --- progress ---------------------------------------------------------------------------------------
def _chunk_progress(mode: str, work: SweepWork, done: int, label: str) -> Progress:
    """The sweep's chunks on the shared progress helper: a bar, or a line per finished chunk."""
    reused = f"; {done} already done" if done else ""
    total = len(work.chunks)
    return Progress(mode, total, desc=label, unit="chunk", done=done,
                    intro=f"{label}: {total} chunk{'s' if total != 1 else ''}, {work.rows} {work.unit}{reused}")


# --- executors --------------------------------------------------------------------------------------
def _require_dask() -> None:
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise SweepError("Dask is not installed: pip install flexswing[dask] "
                         "(or pip install \"dask[distributed]\")") from None


# A local Dask worker's least memory: a worker computing a chunk of 5,000 swings peaks at about
# 300 MiB resident (measured: 158 MiB after importing flexswing, numpy, numba and dask.distributed,
# 301 MiB at the chunk's end), and Dask's nanny pauses a worker at 80 % of its limit and kills it at
# 95 %; 512 MiB keeps the pause (410 MiB) above that peak. Below it the nannies restart the workers
# for ever.
WORKER_MIN_BYTES = 512 * 2**20


class WorkersCappedWarning(UserWarning):
    """A local Dask cluster was given fewer workers than asked: the cores or the memory this process has."""


def machine_resources() -> tuple[int, int]:
    """(cores this process may run on, bytes of memory it may use): the affinity mask, and the
    physical memory or the cgroup's limit where that is smaller (a container)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    try:
        memory = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        memory = 0
    for limit in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            with open(limit, encoding="ascii") as fh:   # a kernel file, never a FIFO
                text = fh.read(64).strip()
        except OSError:
            continue
        if text.isdigit() and (memory <= 0 or 0 < int(text) < memory):
            memory = int(text)
    return max(cores, 1), memory


def local_workers(asked: int, cores: int, memory: int) -> tuple[int, int, str | None]:
    """(workers, memory limit of each in bytes, what was capped or None) of a local cluster of ``asked``
    workers on ``cores`` and ``memory`` bytes: at most one worker per core and one per
    WORKER_MIN_BYTES. SweepError when even one worker would have less than WORKER_MIN_BYTES."""
    mib = 2**20
    if 0 < memory < WORKER_MIN_BYTES:
        raise SweepError(f"a local Dask cluster needs at least {WORKER_MIN_BYTES // mib} MiB a worker; this process "
                         f"may use {memory / mib:.0f} MiB in all: run without Dask")
    by_memory = memory // WORKER_MIN_BYTES if memory > 0 else asked
    workers = max(1, min(asked, cores, by_memory))
    note = None
    if workers < asked:
        why = (f"{cores} core{'s' if cores != 1 else ''}" if workers == cores else
               f"{memory / 2**30:.1f} GiB of memory, {WORKER_MIN_BYTES // mib} MiB a worker at least")
        note = (f"a local Dask cluster of {asked} workers capped at {workers}: this process may use {why} "
                "(one worker per core, threads_per_worker=1)")
    return workers, (memory // workers if memory > 0 else 0), note


class _DaskExecutor:
    """Chunks as tasks on a Dask cluster: a LocalCluster of N worker processes, or a scheduler's address or Client."""

    def __init__(self, dask_local: int | None, scheduler):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise SweepError("Dask is not installed: pip install flexswing[dask] "
                             "(or pip install \"dask[distributed]\")") from None
        self.cluster, self.own_client = None, True
        if dask_local is not None:
            asked = checked_int(dask_local, "dask_local", 1, 1024)
            n, memory_limit, note = local_workers(asked, *machine_resources())
            if note is not None:
                warnings.warn(note, WorkersCappedWarning, stacklevel=2)
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                        memory_limit=memory_limit or "auto")
            self.client = Client(self.cluster)
            self.name = f"a local Dask cluster of {n} worker{'s' if n != 1 else ''}" + (
                f" (capped from {asked})" if n < asked else "")
        elif isinstance(scheduler, Client):
            self.client, self.own_client = scheduler, False
            self.name = f"the Dask scheduler at {getattr(scheduler.scheduler, 'address', scheduler)}"
        else:
            try:
                self.client = Client(str(scheduler))
            except (OSError, TimeoutError, ValueError) as exc:
                raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
            self.name = f"the Dask scheduler at {scheduler}"

    def run(self, work: SweepWork, chunks: list, done: Callable) -> None:
        from dask.distributed import as_completed

        futures = [self.client.submit(compute_chunk, c, 1, key=f"flexswing-sweep-{work.digest[:16]}-{c.index:06d}",
                                      pure=False) for c in chunks]
        try:
            for future in as_completed(futures):
                frame, stats = future.result()
                done(frame, stats)
        except BaseException:
            for f in futures:
                f.cancel()
            raise

    def close(self) -> None:
        if self.own_client:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


class _SerialExecutor:
    name = "this process"

    def run(self, work: SweepWork, chunks: list, done: Callable) -> None:
        for c in chunks:
            frame, stats = compute_chunk(c)
            done(frame, stats)

    def close(self) -> None:
        pass


def parallel_workers(dask_local: int | None, scheduler) -> int:
    """How many chunks a sweep's executor runs at once: 1 in this process (whose batched loop has its own
    threads), the workers of a local cluster as :func:`local_workers` caps them, or the threads of a
    scheduler's workers (asked of the scheduler; 1 when none has joined yet)."""
    if dask_local is not None:
        return local_workers(checked_int(dask_local, "dask_local", 1, 1024), *machine_resources())[0]
    if scheduler is None:
        return 1
    from dask.distributed import Client

    if isinstance(scheduler, Client):
        return max(1, sum(scheduler.nthreads().values()))
    try:
        with Client(str(scheduler)) as client:
            return max(1, sum(client.nthreads().values()))
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None


def chunked_for(work: SweepWork, out, force: bool, dask_local: int | None, scheduler) -> SweepWork:
    """The work cut as it will run. A chunk size given is kept. Otherwise a folder holding this very sweep
    cut another way resumes as it was cut (a sweep begun on Dask resumes here, and the other way round);
    a new sweep (or one forced afresh) on a Dask cluster is split evenly among its parallel workers
    (:meth:`SweepWork.default_chunk_size`), so that 5,000 swings on 2 workers are 2 chunks of 2,500, not
    one chunk on one worker while the other waits."""
    if work.chunk_size_given:
        return work
    if out is not None and not force:
        try:
            held = read_manifest(Path(out))
        except (SweepError, OSError):   # open_store says why, under the lock
            return work
        if held is not None:
            inputs, size = held["inputs"], held["inputs"].get("chunk_size") if isinstance(held["inputs"], dict) else None
            if (isinstance(size, int) and not isinstance(size, bool) and size >= 1
                    and {**inputs, "chunk_size": 0} == {**work.inputs, "chunk_size": 0}):
                return work.with_chunk_size(size)
            return work   # another sweep: refused by open_store
    if dask_local is None and scheduler is None:
        return work
    return work.with_chunk_size(work.default_chunk_size(parallel_workers(dask_local, scheduler)))


def run_sweep(work: SweepWork, out: str | os.PathLike | None = None, *, force: bool = False,
              dask_local: int | None = None, scheduler=None, progress="auto",
              on_compute: Callable[[], Any] | None = None):
    """Run a prepared sweep (see :func:`sweep`); returns the DataFrame of every row in chunk order.

    ``on_compute`` (the command line's note that the kernels compile) is called once, when a chunk
    is left to compute, before the first one: not for a rerun with nothing to do, nor a refusal.

    ``out`` is created and locked for the whole run, --force's clearing included: a second
    sweep into it meanwhile is a SweepError naming this one's pid and host.
    """
    if dask_local is not None and scheduler is not None:
        raise SweepError("give dask_local=N (a local cluster) or scheduler=ADDRESS, not both")
    mode = progress_mode(progress)
    if dask_local is not None or scheduler is not None:
        _require_dask()
    work = chunked_for(work, out, force, dask_local, scheduler)
    # The club's swing is built (SweepWork.check) before DIR is made or cleared for a new sweep, and only
    # after the comparison where DIR holds a sweep: a rerun with nothing to do, or a refusal, answers at once.
    checked = out is None or force or not os.path.lexists(Path(out) / MANIFEST)
    if checked:
        work.check()
    if out is None:
        return _run_sweep(work, None, force, dask_local, scheduler, mode, checked, on_compute)
    with locked_store(Path(out)):
        return _run_sweep(work, Path(out), force, dask_local, scheduler, mode, checked, on_compute)


def _run_sweep(work: SweepWork, out_dir: Path | None, force: bool, dask_local, scheduler, mode: str,
               checked: bool, on_compute):
    started = time.perf_counter()
    frames: list = [None] * len(work.chunks)
    stats: list = [None] * len(work.chunks)
    if out_dir is not None:
        open_store(out_dir, work, force)   # the folder's sweep compared first: a refusal costs no club
        for k in range(len(work.chunks)):
            found = read_chunk(out_dir, work, k)
            if found is not None:
                frames[k], stats[k] = found
    todo = [c for c in work.chunks if frames[c.index] is None]
    reused = len(work.chunks) - len(todo)
    if todo and not checked:   # DIR held this sweep: checked only when a chunk is left (the rest came from these inputs)
        work.check()
    if todo and on_compute is not None:
        on_compute()
    use_dask = (dask_local is not None or scheduler is not None) and bool(todo)   # no cluster for nothing to do
    executor = _DaskExecutor(dask_local, scheduler) if use_dask else _SerialExecutor()
    try:
        if out_dir is not None:
            run_info = {"executor": executor.name, "chunks_computed": 0, "chunks_reused": reused}
            write_manifest(out_dir, manifest_data(work, status="running", run=run_info))
        bar = _chunk_progress(mode, work, reused, f"sweep {out_dir}" if out_dir is not None else "sweep")

        def done(frame, st):
            if out_dir is not None:
                write_chunk(out_dir, work, frame, st)
            frames[st["index"]], stats[st["index"]] = frame, st
            bar.step(lambda n, total: f"chunk {n}/{total} done: {work.describe_chunk(st)} in {st['seconds']:.1f} s")

        try:
            executor.run(work, todo, done)
        finally:
            bar.close()
    finally:
        executor.close()
    import pandas as pd

    table = (pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(work.columns)))
    table = work.with_read_columns(normalized_frame(table, work.columns))
    cost = {"swings": int(sum(s["swings"] for s in stats)), "compute_seconds": float(sum(s["seconds"] for s in stats))}
    if work.kind == "catalog":
        n_plans = work.rows
        plan_swings = int(table["simulations"].sum())
        cal = int(table.drop_duplicates("catalog_row")["calibration_simulations"].sum())
        cost.update(clubs=len(work.inputs["clubs"]), speeds=len(work.inputs["head_speeds_mps"]), plans=n_plans,
                    plan_swings=plan_swings, calibration_swings=cal,
                    swings_per_plan=plan_swings / n_plans if n_plans else math.nan,
                    calibration_swings_per_club=cal / len(work.inputs["clubs"]) if work.inputs["clubs"] else math.nan,
                    statuses={str(k): int(v) for k, v in table["status"].value_counts().sort_index().items()})
    else:
        cost["statuses"] = {str(k): int(v) for k, v in table["status"].value_counts().sort_index().items()}
    if "warnings" in table:   # rows beyond the shaft model's validated range (simulate would warn)
        cost["beyond_validity"] = int((table["warnings"].astype(str) != "").sum())
    run_info = {"executor": executor.name, "chunks_computed": len(todo), "chunks_reused": reused,
                "wall_seconds": time.perf_counter() - started}
    summary = manifest_data(work, status="complete", run=run_info, cost=cost)
    if out_dir is not None:
        parquet, csv, _ = result_names(work)
        write_inside(out_dir, parquet, parquet_bytes(table))
        write_inside(out_dir, csv, csv_text(table))
        summary["results"] = [parquet, csv]
        write_manifest(out_dir, _clean_json(summary))
    table.attrs["sweep"] = {k: v for k, v in summary.items() if k != "inputs"}
    return table


def _clean_json(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Mapping):
        return {k: _clean_json(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean_json(v) for v in x]
    return x
