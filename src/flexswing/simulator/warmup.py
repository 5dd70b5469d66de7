"""The background compile's process: ``python -m flexswing.simulator.warmup`` fills numba's cache.

:mod:`flexswing.simulator.compiled` starts it on an empty cache; it runs the base case under
a file lock (the lock's content is the holder's pid and start time), so that every kernel a
single swing uses is compiled once and cached for the next process.
"""

from __future__ import annotations

import os
import time

from flexswing.simulator.compiled import LOCK_NAME, cache_directory, take_kernels_as_compiled
from flexswing.simulator.swing import simulate


def compile_single_swing_kernels() -> float:
    """Compile (or load) every kernel a single swing uses, by running the base case; returns the seconds taken."""
    t0 = time.perf_counter()
    take_kernels_as_compiled()
    simulate().history("head_speed_mps")
    return time.perf_counter() - t0


def _main() -> int:
    """Fill numba's cache under the lock (the background compile's process)."""
    where = cache_directory()
    if where is None:
        return 1
    try:
        import fcntl
    except ImportError:
        compile_single_swing_kernels()
        return 0
    where.mkdir(parents=True, exist_ok=True)
    with open(where / LOCK_NAME, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return 0          # another process compiles already
        handle.truncate(0)    # the lock's time is when this compile began (see _lock_is_held)
        handle.write(f"{os.getpid()} {time.time():.0f}\n")
        handle.flush()
        compile_single_swing_kernels()
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
