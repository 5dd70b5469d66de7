"""Wall time of the command line as a user meets it: start-up (--help, --version, a bad flag) and a
preset (profiled) club against the uniform club, each against ``python -c pass``.

    python benchmarks/bench_cli.py [--runs N] [--club-runs M] [--plan] [--against DIR] [--json PATH]

Every command runs in a fresh interpreter with OPENBLAS_NUM_THREADS (and MKL_NUM_THREADS)
unset, as a user's shell has them, ``--runs`` times (the club commands ``--club-runs`` times),
interleaved; each figure is the median. ``--plan`` adds the first plan of the uniform club and of
the preset (calibration included). ``--against DIR`` runs every command in that checkout too
(``DIR/src`` first on the path), interleaved with this one, and prints this/that ratios.

Targets (issue 21): ``--help``, ``--version`` and a bad flag answer in under 0.5 s; a preset
club's ``club`` command (and, with ``--plan``, its first plan) within 2x of the uniform club's.
Each target is printed as PASS or MISS; the exit status is 0 either way.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
START_TARGET_S = 0.5
PRESET_RATIO_TARGET = 2.0
PRESET = "driver-R"

# name -> (argv after the interpreter, kind): "start" answers at once, "club" and "plan" do work
COMMANDS = {
    "python -c pass": (["-c", "pass"], "start"),
    "flexswing --help": (["-m", "flexswing", "--help"], "start"),
    "flexswing --version": (["-m", "flexswing", "--version"], "start"),
    "flexswing club --lenght-in 45 (bad flag)": (["-m", "flexswing", "club", "--lenght-in", "45"], "start"),
    "flexswing club (uniform)": (["-m", "flexswing", "club"], "club"),
    f"flexswing club --club {PRESET}": (["-m", "flexswing", "club", "--club", PRESET], "club"),
}
PLAN = ["-m", "flexswing", "plan", "--head-speed", "40"]
PLANS = {
    "flexswing plan --head-speed 40 (uniform)": (PLAN, "plan"),
    f"flexswing plan --head-speed 40 --club {PRESET}": (PLAN + ["--club", PRESET], "plan"),
}
# (what, the uniform club's command, the preset's): the pairs whose ratio has a target
PAIRS = [("club", "flexswing club (uniform)", f"flexswing club --club {PRESET}"),
         ("first plan", *PLANS)]


def _env(src: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    env["PYTHONPATH"] = os.pathsep.join([str(src)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["PYTHONWARNINGS"] = "ignore"
    return env


def _time(argv: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *argv], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          timeout=1800)
    wall = time.perf_counter() - t0
    expected = 2 if "--lenght-in" in argv else 0
    if done.returncode != expected:
        raise SystemExit(f"{' '.join(argv)}: exit {done.returncode}: {done.stderr.decode()[-500:]}")
    return wall


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="runs of each start-up command (default 7)")
    parser.add_argument("--club-runs", type=int, default=3, help="runs of each club and plan command (default 3)")
    parser.add_argument("--plan", action="store_true", help="also time the first plan of each club")
    parser.add_argument("--against", metavar="DIR", help="another checkout to time interleaved with this one")
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)

    trees = {"this": HERE / "src"}
    if args.against:
        trees["against"] = Path(args.against).resolve() / "src"
    commands = dict(COMMANDS, **(PLANS if args.plan else {}))
    envs = {t: _env(src) for t, src in trees.items()}
    for env in envs.values():   # warm the numba disk cache and the file cache outside the timings
        _time(["-m", "flexswing", "simulate"], env)
    walls: dict[str, dict[str, list[float]]] = {t: {c: [] for c in commands} for t in trees}
    for r in range(max(args.runs, args.club_runs)):
        for name, (cmd, kind) in commands.items():
            if r >= (args.runs if kind == "start" else args.club_runs):
                continue
            for t in (list(trees) if r % 2 == 0 else list(trees)[::-1]):   # interleaved, alternating order
                walls[t][name].append(_time(cmd, envs[t]))
    med = {t: {c: statistics.median(v) for c, v in walls[t].items()} for t in trees}

    print(f"flexswing command line, {platform.python_version()}, {os.cpu_count()} CPUs, "
          f"{time.strftime('%Y-%m-%d %H:%M')}; median wall [s] (runs: start-up {args.runs}, clubs {args.club_runs})")
    head = f"{'command':44s} {'this':>8s} {'/pass':>7s}"
    if args.against:
        head += f" {'against':>8s} {'/pass':>7s} {'this/against':>12s}"
    print(head)
    for name in commands:
        row = f"{name:44s} {med['this'][name]:8.3f} {med['this'][name] / med['this']['python -c pass']:7.1f}"
        if args.against:
            a = med["against"][name]
            row += f" {a:8.3f} {a / med['against']['python -c pass']:7.1f} {med['this'][name] / a:12.2f}"
        print(row)
    verdicts = {}
    for t in trees:
        m = med[t]
        for name, (_, kind) in commands.items():
            if kind == "start" and name != "python -c pass":
                verdicts[f"{t}: {name} < {START_TARGET_S} s"] = m[name] < START_TARGET_S
        for what, uniform, preset in PAIRS if args.plan else PAIRS[:1]:
            ratio = m[preset] / m[uniform]
            verdicts[f"{t}: {PRESET} {what} / uniform = {ratio:.2f} <= {PRESET_RATIO_TARGET}"] = \
                ratio <= PRESET_RATIO_TARGET
    for text, ok in verdicts.items():
        print(f"  {'PASS' if ok else 'MISS'}  {text}")
    if args.json:
        Path(args.json).write_text(json.dumps({"walls_s": walls, "medians_s": med, "targets": verdicts,
                                               "python": platform.python_version(), "cpus": os.cpu_count(),
                                               "trees": {t: str(s) for t, s in trees.items()}}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
