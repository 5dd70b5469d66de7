"""Times ``flexswing fit`` on issue 24's grid, and checks its optimum against a direct optimisation (scipy).

    python benchmarks/bench_fit.py [--head-g G] [--ei E] [--swinger NAME ...] [--no-dask] [--no-cli]
                                   [--check-optimum] [--json PATH]

The fit of issue 24: ``--club driver-R --head-g 185:215:2.5 --ei 40:140:5`` (13 x 21 = 273 clubs)
at the golfer swingers slow, average and fast (819 plans at capacity). Target: under 60 s
(issue 24). After a tiny fit that loads the compiled kernels:

1. serial, in this process: :func:`flexswing.sweeps.prepare_fit` (every club built) and
   :func:`flexswing.sweeps.run_sweep` in memory, the work the command line does;
2. on ``--dask-local 2`` (the ``[dask]`` extra; skipped with a note without it), cluster start-up
   and the workers' kernel loading included, as a user meets it; its rows must equal the serial ones;
3. the command line once, in a fresh interpreter (``flexswing fit ... --out DIR``: its files and
   figure included); its rows must equal the serial ones;
4. where the time goes: the first chunk profiled (cProfile) in a fresh interpreter (the kernels
   loaded, no club's modes cached, as in the fit), its time split into the shaft's mode solves
   (:func:`flexswing.core.modes.shaft_shapes`, the clamp's frequency and the modes in the swinger's
   hands), the swings (the posture scan on the batched loop, Brent's refinement, the planned swing)
   and the rest.

``--check-optimum`` (issue 24: "its optimum agrees with a direct optimisation on the same model to
within the grid's step"): for each swinger, :func:`direct_optimum` maximises the ball speed over
(head_g, ei) within the grid's bounds, continuously, and compares it with the grid's optimum
(:func:`flexswing.sweeps.fit_summary`): within one step on each axis, and the ball speed it finds
at most a little above the grid's best. tests/test_fit_optimum.py runs the same check on a small grid.

The machine is printed (CPU model, count); the figures move by 10-30 % on a shared machine.
Exit status 0 either way (each target PASS or MISS).
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import platform
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SRC = Path(__file__).resolve().parent.parent / "src"
TARGET_S = 60.0
CLUB = "driver-R"
GRID = {"head_g": "185:215:2.5", "ei": "40:140:5"}
SWINGERS = ("slow", "average", "fast")
WARM_GRID = {"head_g": "200", "ei": "60"}
# The surface's own flatness decides how far above the grid's best a continuous optimum may lie: the
# grid's step (2.5 g, 5 N m^2) off a smooth maximum costs a few mm/s (the check reports the figure).
MAX_GAIN_MPS = 0.1


def _flexswing_path() -> None:
    if SRC.is_dir() and str(SRC) not in sys.path:
        sys.path.insert(0, str(SRC))


def fit_work(axes: dict, swingers, chunk_size: int | None = None):
    """The fit's work as ``flexswing fit --club driver-R`` prepares it (the swingers by preset name)."""
    import flexswing.sweeps as sweeps
    from flexswing.clubs.files import read_preset
    from flexswing.clubs.swingerfiles import read_swinger_preset

    return sweeps.prepare_fit(axes, entries=read_preset(CLUB), swingers=[read_swinger_preset(n) for n in swingers],
                              chunk_size=chunk_size)


def ball_speed_at(swinger, values: dict, base: dict | None = None) -> float:
    """The ball speed of the club of ``base`` (driver-R's entries) with ``values`` on top, planned at the
    swinger's capacity: the fit's model at one point (NaN where the posture condition cannot be met)."""
    from flexswing.clubs.entries import club_from_entries, merge_entries
    from flexswing.clubs.files import read_preset
    from flexswing.planning.capacity import plan_at_capacity

    base = read_preset(CLUB) if base is None else base
    club = club_from_entries(merge_entries(base, values), swinger.robot).club
    return plan_at_capacity(club, swinger).ball_speed_mps


def direct_optimum(swinger, bounds: dict, *, seed: int = 1, popsize: int = 6, maxiter: int = 10,
                   polish_evaluations: int = 60) -> dict:
    """The club entries in ``bounds`` (key -> (low, high)) of the largest ball speed at the swinger's
    capacity, found continuously: differential evolution (global and derivative-free: the surface
    has more than one hump and small steps where the posture root changes branch), then a bounded
    Nelder-Mead from its best (which reaches a bound, where the optimum often lies: EI's soft end)."""
    from flexswing.clubs.files import read_preset
    from scipy.optimize import differential_evolution, minimize

    base, keys, evaluations = read_preset(CLUB), tuple(bounds), [0]
    box = [tuple(map(float, bounds[k])) for k in keys]

    def loss(x) -> float:
        evaluations[0] += 1
        speed = ball_speed_at(swinger, dict(zip(keys, map(float, x))), base)
        return -speed if np.isfinite(speed) else 0.0      # a club it cannot swing at the posture: the worst

    t0 = time.perf_counter()
    found = differential_evolution(loss, box, seed=seed, popsize=popsize, maxiter=maxiter, tol=0.0, polish=False,
                                   init="latinhypercube")
    polished = minimize(loss, found.x, method="Nelder-Mead", bounds=box,
                        options={"xatol": 0.01, "fatol": 1e-5, "maxfev": polish_evaluations})
    best = polished if polished.fun <= found.fun else found
    return {**{k: float(v) for k, v in zip(keys, best.x)}, "ball_speed_mps": float(-best.fun),
            "evaluations": evaluations[0], "seconds": time.perf_counter() - t0}


def grid_steps(axes: dict) -> dict:
    """Each axis's step (its values' largest spacing)."""
    from flexswing.sweeps.fits import fit_axis_values

    return {k: float(np.max(np.diff(fit_axis_values(k, v)))) for k, v in axes.items()}


def compare_optima(grid_best: dict, direct: dict, steps: dict) -> dict:
    """The direct optimum against the grid's: the distance on each axis in steps, the ball speed gained."""
    off = {k: abs(direct[k] - grid_best[k]) / steps[k] for k in steps}
    gain = direct["ball_speed_mps"] - grid_best["ball_speed_mps"]
    return {"steps_off": off, "gain_mps": gain,
            "within_one_step": all(v <= 1.0 + 1e-9 for v in off.values()),
            "gain_small": -1e-9 <= gain <= MAX_GAIN_MPS}


def _cpu_name() -> str:
    """bench_swing.py's processor name (that file beside this one, the one reading of /proc/cpuinfo)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_swing import cpu_name

    return cpu_name()


def _same(a, b) -> bool:
    return list(a.columns) == list(b.columns) and len(a) == len(b) and all(
        a[c].to_numpy().tobytes() == b[c].to_numpy().tobytes() if a[c].dtype.kind == "f"
        else list(a[c]) == list(b[c]) for c in a.columns)


def _timed(fn):
    t0 = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t0


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def _cli_argv(axes: dict, swingers, out: Path) -> list[str]:
    argv = [sys.executable, "-m", "flexswing", "fit", "--club", CLUB]
    for k, v in axes.items():
        argv += [f"--{k.replace('_', '-')}", v]
    for s in swingers:
        argv += ["--swinger", s]
    return argv + ["--out", str(out), "--no-progress"]


def _cumulative(stats: pstats.Stats, path_end: str, name: str) -> tuple[float, int]:
    """(cumulative seconds, primitive calls) of a function in a profile, by its file's path end and name."""
    seconds, calls = 0.0, 0
    for (file, _, func), (cc, _, _, ct, _) in stats.stats.items():
        if func == name and file.replace(os.sep, "/").endswith(path_end):
            seconds, calls = seconds + ct, calls + cc
    return seconds, calls


def profile_chunk(chunk) -> dict:
    """One chunk computed under cProfile: its seconds in the mode solves, the swings and the rest."""
    profile = cProfile.Profile()
    t0 = time.perf_counter()
    profile.enable()
    rows, swings = chunk.compute_rows()
    profile.disable()
    total = time.perf_counter() - t0
    stats = pstats.Stats(profile)
    modes, lookups = _cumulative(stats, "core/modes.py", "shaft_shapes")
    _, solves = _cumulative(stats, "core/modes.py", "profile_shaft_shapes")
    scan, _ = _cumulative(stats, "simulator/batch.py", "run_torques")
    refine, _ = _cumulative(stats, "simulator/swing.py", "head_speed_and_theta_im")
    planned, _ = _cumulative(stats, "simulator/swing.py", "simulate")
    return {"plans": chunk.rows, "swings": int(swings), "seconds": total, "mode_solves": solves,
            "mode_lookups": lookups, "modes_s": modes, "scan_swings_s": scan, "refinement_swings_s": refine,
            "planned_swing_s": planned, "rest_s": total - modes - scan - refine - planned}


def _env() -> dict:
    """This environment with this checkout's src first on PYTHONPATH (for the fresh interpreters)."""
    return {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(SRC), os.environ.get("PYTHONPATH")) if p)}


def _profile_in_fresh_interpreter(axes: dict, swingers) -> dict:
    """:func:`profile_chunk` of the fit's first chunk in a fresh interpreter, so that no club's modes are cached."""
    argv = [sys.executable, __file__, "--profile-chunk-only", "--head-g", axes["head_g"], "--ei", axes["ei"]]
    for s in swingers:
        argv += ["--swinger", s]
    proc = subprocess.run(argv, capture_output=True, text=True, env=_env())
    if proc.returncode != 0:
        raise SystemExit(f"the profiled chunk failed ({proc.returncode}): {proc.stderr.strip()}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--head-g", default=GRID["head_g"], help=f"the head mass axis (default {GRID['head_g']})")
    parser.add_argument("--ei", default=GRID["ei"], help=f"the EI axis, N m^2 (default {GRID['ei']})")
    parser.add_argument("--swinger", action="append", help="a swinger preset, repeatable (default slow, average, "
                                                           "fast)")
    parser.add_argument("--no-dask", action="store_true", help="skip the run on --dask-local 2")
    parser.add_argument("--no-cli", action="store_true", help="skip the command line's run")
    parser.add_argument("--check-optimum", action="store_true", help="also the direct optimisation per swinger")
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    parser.add_argument("--profile-chunk-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    _flexswing_path()
    if args.profile_chunk_only:     # the breakdown's own interpreter: the kernels loaded, no club's modes cached
        import flexswing.sweeps as sweeps

        swingers = tuple(args.swinger or SWINGERS)
        sweeps.run_sweep(fit_work(WARM_GRID, swingers[:1]), None, progress="none")
        print(json.dumps(profile_chunk(fit_work({"head_g": args.head_g, "ei": args.ei}, swingers).chunks[0])))
        return 0

    import flexswing
    import flexswing.sweeps as sweeps

    axes = {"head_g": args.head_g, "ei": args.ei}
    swingers = tuple(args.swinger or SWINGERS)
    figures: dict = {"club": CLUB, "axes": axes, "swingers": list(swingers), "target_s": TARGET_S,
                     "machine": {"processor": _cpu_name(), "cpu_count": os.cpu_count(),
                                 "python": platform.python_version(), "platform": platform.platform(),
                                 "flexswing": flexswing.__version__}}
    _, figures["warm_up_s"] = _timed(lambda: sweeps.run_sweep(fit_work(WARM_GRID, swingers[:1]), None,
                                                              progress="none"))
    work, prepare_s = _timed(lambda: fit_work(axes, swingers))
    table, run_s = _timed(lambda: sweeps.run_sweep(work, None, progress="none"))
    figures["plans"] = len(table)
    figures["clubs"] = len(table) // len(swingers)
    figures["chunks"] = len(work.chunks)
    figures["statuses"] = {str(k): int(v) for k, v in table["status"].value_counts().items()}
    figures["swings"] = int(table["simulations"].sum())
    figures["swings_per_plan"] = float(table["simulations"].mean())
    figures["serial"] = {"prepare_s": prepare_s, "run_s": run_s, "total_s": prepare_s + run_s,
                         "plans_per_s": len(table) / (prepare_s + run_s)}

    if args.no_dask:
        figures["dask_local_2"] = {"skipped": "--no-dask"}
    else:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            figures["dask_local_2"] = {"skipped": "dask is not installed (the [dask] extra)"}
        else:
            dask_work, d_prepare = _timed(lambda: fit_work(axes, swingers))
            dask_table, d_run = _timed(lambda: sweeps.run_sweep(dask_work, None, dask_local=2, progress="none"))
            assert _same(dask_table, table), "the Dask rows differ from the serial ones"
            figures["dask_local_2"] = {"prepare_s": d_prepare, "run_s": d_run, "total_s": d_prepare + d_run,
                                       "plans_per_s": len(table) / (d_prepare + d_run),
                                       "executor": dask_table.attrs["sweep"]["run"]["executor"]}

    if args.no_cli:
        figures["cli"] = {"skipped": "--no-cli"}
    else:
        import pandas as pd

        with tempfile.TemporaryDirectory() as tmp:
            argv_cli = _cli_argv(axes, swingers, Path(tmp) / "fit")
            proc, wall = _timed(lambda: subprocess.run(argv_cli, capture_output=True, text=True, env=_env()))
            if proc.returncode != 0:
                raise SystemExit(f"flexswing fit failed ({proc.returncode}): {proc.stderr.strip()}")
            cli_table = pd.read_parquet(Path(tmp) / "fit" / "fit.parquet")
            same = bool(np.array_equal(cli_table["ball_speed_mps"].to_numpy(), table["ball_speed_mps"].to_numpy(),
                                       equal_nan=True))
            assert same, "the command line's ball speeds differ from the in-process ones"
            figures["cli"] = {"wall_s": wall, "plans_per_s": len(table) / wall,
                              "command": "flexswing " + " ".join(argv_cli[3:-3] + ["--out", "DIR", "--no-progress"])}

    figures["profile_chunk_0"] = _profile_in_fresh_interpreter(axes, swingers)

    names = list(swingers)
    optima = sweeps.fit_summary(table, tuple(axes), names)
    figures["grid_optima"] = {o["swinger"]: (None if o["optimum"] is None else
                                             {k: o["optimum"][k] for k in (*axes, "ball_speed_mps")}
                                             | {"at_grid_edge": o["at_grid_edge"]}) for o in optima}
    if args.check_optimum:
        from flexswing.clubs.swingerfiles import read_swinger_preset
        from flexswing.sweeps.fits import fit_axis_values

        steps = grid_steps(axes)
        bounds = {k: (float(fit_axis_values(k, v).min()), float(fit_axis_values(k, v).max())) for k, v in axes.items()}
        checks = {}
        for o in optima:
            if o["optimum"] is None:
                checks[o["swinger"]] = {"skipped": "no club of the grid was planned"}
                continue
            direct = direct_optimum(read_swinger_preset(o["swinger"]), bounds)
            checks[o["swinger"]] = {"grid": figures["grid_optima"][o["swinger"]], "direct": direct,
                                    **compare_optima(o["optimum"], direct, steps)}
        figures["optimum_check"] = {"steps": steps, "bounds": bounds, "max_gain_mps": MAX_GAIN_MPS,
                                    "swingers": checks}

    targets = {f"serial fit under {TARGET_S:g} s": figures["serial"]["total_s"] < TARGET_S}
    if "total_s" in figures["dask_local_2"]:
        targets[f"--dask-local 2 under {TARGET_S:g} s"] = figures["dask_local_2"]["total_s"] < TARGET_S
    if "wall_s" in figures["cli"]:
        targets[f"the command line under {TARGET_S:g} s"] = figures["cli"]["wall_s"] < TARGET_S
    if "optimum_check" in figures:
        targets["direct optimum within one grid step, gain at most "
                f"{MAX_GAIN_MPS:g} m/s"] = all(c.get("within_one_step", False) and c.get("gain_small", False)
                                               for c in figures["optimum_check"]["swingers"].values())
    figures["targets"] = {k: _verdict(v) for k, v in targets.items()}
    print(report(figures))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(figures, fh, indent=2)
    return 0


def report(f: dict) -> str:
    m, s = f["machine"], f["serial"]
    lines = [f"flexswing {m['flexswing']}, Python {m['python']}, {m['cpu_count']} CPUs ({m['processor']})",
             f"fit --club {f['club']} " + " ".join(f"--{k.replace('_', '-')} {v}" for k, v in f["axes"].items())
             + "".join(f" --swinger {n}" for n in f["swingers"]),
             f"{f['clubs']} clubs x {len(f['swingers'])} swingers = {f['plans']} plans in {f['chunks']} chunks, "
             f"{f['swings']} swings ({f['swings_per_plan']:.1f} per plan); statuses "
             + ", ".join(f"{k} {v}" for k, v in f["statuses"].items()),
             f"kernels loaded (a tiny fit)   {f['warm_up_s']:7.2f} s",
             f"serial, in this process       {s['total_s']:7.2f} s  ({s['prepare_s']:.2f} s preparing, "
             f"{s['run_s']:.2f} s running; {s['plans_per_s']:.1f} plans/s)"]
    d = f["dask_local_2"]
    lines.append(f"--dask-local 2, in process    {d['total_s']:7.2f} s  ({d['plans_per_s']:.1f} plans/s, cluster "
                 f"start included; rows equal the serial ones)" if "total_s" in d else
                 f"--dask-local 2: skipped ({d['skipped']})")
    c = f["cli"]
    lines.append(f"the command line, serial      {c['wall_s']:7.2f} s  ({c['plans_per_s']:.1f} plans/s, a fresh "
                 f"interpreter, files and figure included)" if "wall_s" in c else
                 f"the command line: skipped ({c['skipped']})")
    p = f["profile_chunk_0"]
    share = {k: 100 * p[k] / p["seconds"] for k in ("modes_s", "scan_swings_s", "refinement_swings_s",
                                                    "planned_swing_s", "rest_s")}
    lines.append(f"chunk 0 profiled: {p['plans']} plans, {p['swings']} swings, {p['seconds']:.2f} s: mode solves "
                 f"{p['modes_s']:.2f} s ({share['modes_s']:.0f} %, {p['mode_solves']} finite-element solves), "
                 f"swings {p['scan_swings_s'] + p['refinement_swings_s'] + p['planned_swing_s']:.2f} s (scan "
                 f"{share['scan_swings_s']:.0f} %, refinement {share['refinement_swings_s']:.0f} %, planned swing "
                 f"{share['planned_swing_s']:.0f} %), the rest {share['rest_s']:.0f} %")
    for name, o in f["grid_optima"].items():
        if o is None:
            lines.append(f"{name}: no club planned")
            continue
        line = (f"{name}: grid optimum head_g {o['head_g']:g}, ei {o['ei']:g}, ball {o['ball_speed_mps']:.4f} m/s"
                + (f" (edge: {', '.join(o['at_grid_edge'])})" if o["at_grid_edge"] else ""))
        check = f.get("optimum_check", {}).get("swingers", {}).get(name)
        if check and "direct" in check:
            d = check["direct"]
            line += (f"; scipy head_g {d['head_g']:.2f}, ei {d['ei']:.2f}, ball {d['ball_speed_mps']:.4f} m/s "
                     f"({d['evaluations']} plans, {d['seconds']:.0f} s): off by "
                     + ", ".join(f"{v:.2f}" for v in check["steps_off"].values())
                     + f" steps, {1e3 * check['gain_mps']:+.1f} mm/s")
        lines.append(line)
    lines.append("targets: " + "; ".join(f"{k}: {v}" for k, v in f["targets"].items()))
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
