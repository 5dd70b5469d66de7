"""Dask's cost per sweep task, and the same sweep on 1 and 2 local Dask workers (docs/sweeps.md).

    python benchmarks/bench_sweep.py [--swings N] [--chunk-size N] [--tasks N] [--json PATH]

1. serial: the sweep (a grid of ``--swings`` swings, ``--chunk-size`` per chunk) in this
   process, after a warm-up that loads the kernels;
2. overhead per task: ``--tasks`` one-swing chunks on one Dask worker process against the
   same chunks in this process, ((Dask wall) - (serial wall)) / tasks; and the round trip
   of as many no-op tasks (``client.map``), which is the scheduler's share alone;
3. scaling: the sweep on a LocalCluster of 1 and of 2 worker processes (one thread each,
   warmed up first, cluster start-up timed apart), and the speed-up 1 -> 2;
4. the README's example (``--lhs 5000 --seed 1 --range tmax=20:200 --range tu=0.1:0.5``) on
   the 2 workers, cut as before (one chunk of 5,000: one worker idle) and by default (split
   among the workers: 2 chunks of 2,500), ``--readme-rounds`` interleaved rounds, medians; and
   in this process.

Every run is in memory (``out=None``), so disk writes are not in the figures. Each Dask run
is checked to give the serial rows bit for bit.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np


def _grid(swings: int) -> dict:
    """A tmax x tu grid of about ``swings`` swings (tu 0.2 to 0.4 s in 20 values)."""
    n_tmax = max(1, round(swings / 20))
    return {"tmax": np.linspace(60.0, 160.0, n_tmax), "tu": np.linspace(0.2, 0.4, 20)}


def _same(a, b) -> bool:
    return all(a[c].to_numpy().tobytes() == b[c].to_numpy().tobytes() if a[c].dtype.kind == "f"
               else list(a[c]) == list(b[c]) for c in a.columns)


def _timed(fn):
    t0 = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--swings", type=int, default=40000, help="swings of the scaling sweep (default 40000)")
    parser.add_argument("--chunk-size", type=int, default=2500, help="swings per chunk (default 2500)")
    parser.add_argument("--tasks", type=int, default=200, help="one-swing tasks for the overhead (default 200)")
    parser.add_argument("--readme-rounds", type=int, default=3, help="rounds of the README's example (default 3)")
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)

    import flexswing as fs
    from dask.distributed import Client, LocalCluster

    grid = _grid(args.swings)
    n = len(grid["tmax"]) * len(grid["tu"])
    fs.sweep(grid={"tmax": [100.0], "tu": [0.2]}, progress="none")             # load the kernels
    serial, t_serial = _timed(lambda: fs.sweep(grid=grid, chunk_size=args.chunk_size, progress="none"))
    readme = dict(lhs=5000, seed=1, ranges={"tmax": "20:200", "tu": "0.1:0.5"}, progress="none")
    readme_serial = [_timed(lambda: fs.sweep(**readme))[1] for _ in range(args.readme_rounds)]
    tiny = {"tmax": np.linspace(80.0, 120.0, args.tasks), "tu": [0.3]}
    tiny_serial, t_tiny_serial = _timed(lambda: fs.sweep(grid=tiny, chunk_size=1, progress="none"))

    figures = {"swings": n, "chunk_size": args.chunk_size, "chunks": -(-n // args.chunk_size),
               "serial_s": t_serial, "serial_us_per_swing": 1e6 * t_serial / n, "tasks": args.tasks}
    for workers in (1, 2):
        (cluster, client), t_start = _timed(lambda: (lambda c: (c, Client(c)))(
            LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)))
        try:
            warm = lambda: fs.sweep(grid={"tmax": [100.0] * workers, "tu": [0.2]}, chunk_size=1,  # noqa: E731
                                    scheduler=client, progress="none")
            _, t_warm = _timed(warm)
            table, t_dask = _timed(lambda: fs.sweep(grid=grid, chunk_size=args.chunk_size, scheduler=client,
                                                    progress="none"))
            assert _same(table, serial), "the Dask rows differ from the serial ones"
            figures[f"workers_{workers}"] = {"cluster_start_s": t_start, "warm_up_s": t_warm, "sweep_s": t_dask}
            if workers == 2:
                cuts = {"one_chunk_s": dict(chunk_size=5000), "default_s": {}}
                walls = {k: [] for k in cuts}
                for r in range(args.readme_rounds):
                    for k in (list(cuts) if r % 2 == 0 else list(cuts)[::-1]):
                        table, wall = _timed(lambda: fs.sweep(**readme, **cuts[k], scheduler=client))
                        walls[k].append(wall)
                        chunks = table.attrs["sweep"]["chunks"]
                        assert chunks == (1 if k == "one_chunk_s" else 2), (k, chunks)
                figures["readme_example"] = {**{k: float(np.median(v)) for k, v in walls.items()},
                                             "serial_s": float(np.median(readme_serial)), "walls_s": walls}
            if workers == 1:
                tiny_dask, t_tiny = _timed(lambda: fs.sweep(grid=tiny, chunk_size=1, scheduler=client,
                                                            progress="none"))
                assert _same(tiny_dask, tiny_serial)
                _, t_noop = _timed(lambda: client.gather(client.map(lambda k: k, range(args.tasks), pure=False)))
                figures["overhead_ms_per_task"] = 1e3 * (t_tiny - t_tiny_serial) / args.tasks
                figures["noop_round_trip_ms_per_task"] = 1e3 * t_noop / args.tasks
                figures["tiny_serial_s"], figures["tiny_dask_s"] = t_tiny_serial, t_tiny
        finally:
            client.close()
            cluster.close()
    w1, w2 = figures["workers_1"]["sweep_s"], figures["workers_2"]["sweep_s"]
    figures["speedup_1_to_2"] = w1 / w2
    figures["machine"] = {"python": platform.python_version(), "cpus": os.cpu_count(), "platform": platform.platform(),
                          "flexswing": fs.__version__}

    print(f"sweep: {n} swings in {figures['chunks']} chunks of {args.chunk_size}")
    print(f"serial (this process)      {t_serial:8.2f} s  ({figures['serial_us_per_swing']:.0f} us per swing)")
    for workers in (1, 2):
        f = figures[f"workers_{workers}"]
        print(f"Dask, {workers} worker{'s' if workers > 1 else ' '}             {f['sweep_s']:8.2f} s  (cluster start "
              f"{f['cluster_start_s']:.2f} s, warm-up {f['warm_up_s']:.2f} s)")
    print(f"speed-up 1 -> 2 workers    {figures['speedup_1_to_2']:8.2f} x")
    print(f"overhead per task          {figures['overhead_ms_per_task']:8.2f} ms  ({args.tasks} one-swing chunks: "
          f"Dask {figures['tiny_dask_s']:.2f} s, serial {figures['tiny_serial_s']:.2f} s)")
    print(f"no-op task round trip      {figures['noop_round_trip_ms_per_task']:8.2f} ms")
    f = figures["readme_example"]
    print(f"README example, 5000 swings: serial {f['serial_s']:.2f} s; 2 workers, one chunk of 5000 "
          f"{f['one_chunk_s']:.2f} s, default (2 chunks of 2500) {f['default_s']:.2f} s: "
          f"{f['one_chunk_s'] / f['default_s']:.2f}x")
    print("the Dask rows equal the serial rows bit for bit")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(figures, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
