"""Wall time of the command line as a user meets it: start-up (--help, --version, a bad flag) and a
preset (profiled) club against the uniform club, each against ``python -c pass``.

    python benchmarks/bench_cli.py [--runs N] [--club-runs M] [--plan] [--sweep] [--against DIR] [--json PATH]

Every command runs in a fresh interpreter with OPENBLAS_NUM_THREADS (and MKL_NUM_THREADS)
unset, as a user's shell has them, ``--runs`` times (the club commands ``--club-runs`` times),
interleaved; each figure is the median. ``--plan`` adds the first plan of the uniform club and of
the preset (calibration included). ``--sweep`` adds a sweep's answers that do no work: a rerun with
nothing to do and a refused other sweep, of a two-swing grid (the uniform club and ``driver-R``) and
of a one-club catalog, each folder made once per checkout before the timings. ``--against DIR`` runs every command in that checkout too
(``DIR/src`` first on the path), interleaved with this one, and prints this/that ratios.

Targets (issue 21): ``--help``, ``--version`` and a bad flag answer in under 0.5 s; a preset
club's ``club`` command (and, with ``--plan``, its first plan) within 2x of the uniform club's; with
``--sweep``, each rerun with nothing to do and each refusal in under 2 s.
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
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
START_TARGET_S = 0.5
PRESET_RATIO_TARGET = 2.0
SWEEP_TARGET_S = 2.0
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
# --sweep: name -> (argv with {dir} for a checkout's folder of sweeps, kind); the folders are made by SWEEP_SETUP
GRID = ["-m", "flexswing", "sweep", "--grid", "tmax=60,80", "--grid", "tu=0.3", "--no-progress", "--out"]
CATALOG = ["-m", "flexswing", "sweep", "--catalog", "{dir}/clubs.csv", "--head-speed", "40", "--no-progress", "--out"]
SWEEP_SETUP = [GRID + ["{dir}/grid"], GRID + ["{dir}/preset", "--club", PRESET], CATALOG + ["{dir}/catalog"]]
SWEEPS = {
    "sweep --grid: rerun, nothing to do": (GRID + ["{dir}/grid"], "sweep"),
    "sweep --grid: another grid, refused": (GRID[:4] + ["tmax=60,70"] + GRID[5:] + ["{dir}/grid"], "refused"),
    f"sweep --grid --club {PRESET}: rerun": (GRID + ["{dir}/preset", "--club", PRESET], "sweep"),
    f"sweep --grid --club {PRESET}: refused": (GRID + ["{dir}/grid", "--club", PRESET], "refused"),
    "sweep --catalog: rerun, nothing to do": (CATALOG + ["{dir}/catalog"], "sweep"),
    "sweep --catalog: another speed, refused": (CATALOG[:6] + ["41"] + CATALOG[7:] + ["{dir}/catalog"], "refused"),
}
CATALOG_CSV = f"name,club,cpm\nR,{PRESET},\nX,{PRESET},260\nS,driver-S,\n"
# (what, the uniform club's command, the preset's): the pairs whose ratio has a target
PAIRS = [("club", "flexswing club (uniform)", f"flexswing club --club {PRESET}"),
         ("first plan", *PLANS)]


def _env(src: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    env["PYTHONPATH"] = os.pathsep.join([str(src)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["PYTHONWARNINGS"] = "ignore"
    return env


def _time(argv: list[str], env: dict[str, str], expected: int | None = None) -> float:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, *argv], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          timeout=1800)
    wall = time.perf_counter() - t0
    expected = expected if expected is not None else 2 if "--lenght-in" in argv else 0
    if done.returncode != expected or (expected == 2 and "sweep" in argv and b"holds another sweep" not in done.stderr):
        raise SystemExit(f"{' '.join(argv)}: exit {done.returncode}: {done.stderr.decode()[-500:]}")
    return wall


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="runs of each start-up command (default 7)")
    parser.add_argument("--club-runs", type=int, default=3, help="runs of each club and plan command (default 3)")
    parser.add_argument("--plan", action="store_true", help="also time the first plan of each club")
    parser.add_argument("--sweep", action="store_true", help="also time a sweep's rerun with nothing to do and a "
                                                                 "refused other sweep (grid and catalog)")
    parser.add_argument("--against", metavar="DIR", help="another checkout to time interleaved with this one")
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)

    trees = {"this": HERE / "src"}
    if args.against:
        trees["against"] = Path(args.against).resolve() / "src"
    commands = dict(COMMANDS, **(PLANS if args.plan else {}), **(SWEEPS if args.sweep else {}))
    envs = {t: _env(src) for t, src in trees.items()}
    for env in envs.values():   # warm the numba disk cache and the file cache outside the timings
        _time(["-m", "flexswing", "simulate"], env)
    scratch = tempfile.TemporaryDirectory(prefix="bench_cli-")
    folders = {t: Path(scratch.name) / t for t in trees}
    if args.sweep:   # each checkout's sweeps, made once (a checkout's folder is its own: digests hold the version)
        for t, folder in folders.items():
            folder.mkdir()
            (folder / "clubs.csv").write_text(CATALOG_CSV)
            for cmd in SWEEP_SETUP:
                _time([a.replace("{dir}", str(folder)) for a in cmd], envs[t])
    walls: dict[str, dict[str, list[float]]] = {t: {c: [] for c in commands} for t in trees}
    for r in range(max(args.runs, args.club_runs)):
        for name, (cmd, kind) in commands.items():
            if r >= (args.runs if kind == "start" else args.club_runs):
                continue
            for t in (list(trees) if r % 2 == 0 else list(trees)[::-1]):   # interleaved, alternating order
                walls[t][name].append(_time([a.replace("{dir}", str(folders[t])) for a in cmd], envs[t],
                                            2 if kind == "refused" else None))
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
            if kind in ("sweep", "refused"):
                verdicts[f"{t}: {name} < {SWEEP_TARGET_S} s"] = m[name] < SWEEP_TARGET_S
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
