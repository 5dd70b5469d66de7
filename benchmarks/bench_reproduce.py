"""Wall time of the quick reproduction (``flexswing reproduce --quick``): a fresh run, then a rerun on its cache.

    python benchmarks/bench_reproduce.py [--workers N] [--json PATH]

Targets: the fresh quick run (the paper's reproduction and, for the stiffened section, its
pieces again) in at most 90 s with 2 workers and a warm numba cache; the rerun, which
recomputes nothing, in at most 2 s. (The tests check what the runs compute and reuse, not
how long they take: this machine's speed varies up to five times.) Exit status 0 either way.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"
TARGET_FRESH_S = 90.0
TARGET_RERUN_S = 2.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", metavar="PATH")
    args = ap.parse_args(argv)
    if SRC.is_dir() and str(SRC) not in sys.path:
        sys.path.insert(0, str(SRC))
    from flexswing.study import runner

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        t0 = time.perf_counter()
        fresh = runner.run_reproduction(out, quick=True, workers=args.workers, progress=False)
        fresh_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        again = runner.run_reproduction(out, quick=True, workers=args.workers, progress=False)
        rerun_s = time.perf_counter() - t0
    figures = {"fresh_s": fresh_s, "rerun_s": rerun_s, "pieces_computed": len(fresh.pieces_computed),
               "pieces_recomputed_on_rerun": len(again.pieces_computed), "workers": args.workers}
    for name, value, target in (("fresh quick run", fresh_s, TARGET_FRESH_S), ("rerun on its cache", rerun_s,
                                                                                 TARGET_RERUN_S)):
        print(f"{name:20s} {value:8.1f} s   target <= {target:.0f} s: {'PASS' if value <= target else 'MISS'}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
