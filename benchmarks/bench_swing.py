"""Speed of one swing, in one run: compiled vs pure Python, warm vs cold, and the import.

    python benchmarks/bench_swing.py [--json PATH] [--repeats N] [--pure-repeats N]

Measures the paper's base case (RK4 at 1 ms, two shaft modes, release at the zero
crossing), all on this machine and in this run, so the ratios are like for like:

(a) warm, compiled: the protocol loop alone (``flexswing.simulator.integrators.integrate`` on a
    prebuilt modal system, as ``simulate`` builds it), keeping every step with its
    interpolant and keeping the events only, and the whole ``flexswing.simulate()`` call;
    median of many;
(b) the same kernel loop in pure Python: a subprocess with ``NUMBA_DISABLE_JIT=1`` runs the
    very same kernel code uncompiled; the ratio pure / compiled;
(c) cold: a fresh interpreter with an empty numba cache (``NUMBA_CACHE_DIR`` a new temp
    dir) timing ``import flexswing`` and the first ``simulate()``, which starts the
    background compile and runs interpreted (flexswing.simulator.compiled), and when that compile
    was done; then a second fresh interpreter on the same cache dir (loads the compiled
    code from disk); and a third on another empty cache with
    ``FLEXSWING_BACKGROUND_COMPILE=0``, whose first ``simulate()`` compiles in the process
    (the compile's own cost). The import must compile nothing: the cache dir must still be
    empty after it and no kernel may have a compiled signature.

(d) the stiffened shaft model's loop against the linear one's on the same case, in
    interleaved rounds (the median of the per-round ratios).

Targets: warm loop <= 0.5 ms per swing; compiled >= 100x faster than pure Python; import
under 1 s and compiling nothing; the first swing on an empty cache (import and simulate)
in at most 5 s; a stiffened swing at most 1.5x a linear one. The exit status is 0 even when a target is
missed; each target is printed as PASS or MISS.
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

SRC = Path(__file__).resolve().parent.parent / "src"
TARGET_LOOP_US = 500.0
TARGET_RATIO = 100.0
TARGET_IMPORT_S = 1.0
TARGET_STIFFENED_RATIO = 1.5
TARGET_FIRST_SWING_S = 5.0


def _ensure_importable() -> None:
    if SRC.is_dir() and str(SRC) not in sys.path:
        sys.path.insert(0, str(SRC))


def base_case(shaft_model: str = "linear"):
    """The arguments simulate() hands to the integrator driver for the base case (paper's linear model by default)."""
    import numpy as np

    import flexswing
    from flexswing.simulator.dynamics import modal_system
    from flexswing.core.modes import shaft_modes
    from flexswing.simulator.protocol import swing_protocol
    from flexswing.simulator.swing import initial_state

    club, torque, robot = flexswing.Club(), flexswing.TrapezoidTorque(), flexswing.Robot()
    options, release = flexswing.SimulationOptions(dt_s=1e-3, n_modes=2), flexswing.ReleaseAtZeroCrossing()
    modes = shaft_modes(club, options.n_modes)
    system = modal_system(robot, club, modes, torque, shaft_model=shaft_model)
    y0 = initial_state(system, options)
    breaks = np.array(sorted(b for b in torque.corner_times_s if b < options.end_time_s), dtype=float)
    return (system, swing_protocol(release, modes), flexswing.RK4(options.dt_s), y0, options.end_time_s, breaks,
            options.post_impact_s)


def time_loop(repeats: int, keep_steps: bool = True) -> dict:
    """Median and min wall time [us] of the compiled protocol loop on a prebuilt system, and what it found.

    ``keep_steps`` True keeps every step with its interpolant (what ``simulate()`` does);
    False keeps the events only (the planner's and sweeps' path).
    """
    from flexswing.simulator.integrators import integrate

    from flexswing.core.kernels import pack_system

    args = base_case()
    packed = pack_system(args[0])   # part of the prebuilt system (as a PreparedSwing holds it)
    raw = integrate(*args, keep_steps=keep_steps, packed=packed)  # warm-up (compiles or loads from the cache)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        integrate(*args, keep_steps=keep_steps, packed=packed)
        times.append((time.perf_counter_ns() - t0) / 1e3)
    return {"median_us": statistics.median(times), "min_us": min(times), "repeats": repeats,
            "steps": int(raw.steps), "event_times_s": [float(t) for t in raw.event_times_s]}


def time_shaft_models(repeats: int, rounds: int = 10) -> dict:
    """The stiffened model's loop against the linear one's, interleaved in rounds on the same machine.

    Each round times ``repeats // rounds`` swings of each model (events only, the planner's
    path, and every step kept); the figure is the median over rounds of the per-round
    ratio stiffened / linear, so that drifts in the machine's speed cancel.
    """
    from flexswing.simulator.integrators import integrate

    cases = {m: base_case(m) for m in ("linear", "stiffened")}
    steps = {m: int(integrate(*a).steps) for m, a in cases.items()}   # warm-up (compiles or loads)
    per_round = max(repeats // rounds, 5)
    out = {}
    for keep in (False, True):
        ratios, medians = [], {m: [] for m in cases}
        for _ in range(rounds):
            for m, a in cases.items():
                times = []
                for _ in range(per_round):
                    t0 = time.perf_counter_ns()
                    integrate(*a, keep_steps=keep)
                    times.append((time.perf_counter_ns() - t0) / 1e3)
                medians[m].append(statistics.median(times))
            ratios.append(medians["stiffened"][-1] / medians["linear"][-1])
        out["steps_kept" if keep else "events_only"] = {
            "ratio_median": statistics.median(ratios), "ratio_min": min(ratios), "ratio_max": max(ratios),
            "linear_us": statistics.median(medians["linear"]), "stiffened_us": statistics.median(medians["stiffened"])}
    out["steps"] = steps
    out["rounds"] = rounds
    return out


def time_simulate(repeats: int) -> dict:
    import flexswing

    flexswing.simulate()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        flexswing.simulate()
        times.append((time.perf_counter_ns() - t0) / 1e3)
    return {"median_us": statistics.median(times), "min_us": min(times), "repeats": repeats}


def time_prepared(repeats: int) -> dict | None:
    """The planner's path: PreparedSwing.head_speed_and_theta_im (no SwingResult built)."""
    from flexswing.simulator import swing

    if not hasattr(swing, "PreparedSwing"):
        return None
    import flexswing

    prepared, torque = swing.PreparedSwing(), flexswing.TrapezoidTorque()
    prepared.head_speed_and_theta_im(torque)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        prepared.head_speed_and_theta_im(torque)
        times.append((time.perf_counter_ns() - t0) / 1e3)
    return {"median_us": statistics.median(times), "min_us": min(times), "repeats": repeats}


def _files_under(path: str) -> int:
    return sum(len(files) for _, _, files in os.walk(path))


def worker_import(cache_dir: str) -> dict:
    """In a fresh interpreter: time ``import flexswing`` alone and check that it compiled nothing."""
    t0 = time.perf_counter()
    import flexswing  # noqa: F401
    t_import = time.perf_counter() - t0
    from flexswing.core import kernels
    from numba.core.registry import CPUDispatcher

    dispatchers = [v for v in vars(kernels).values() if isinstance(v, CPUDispatcher)]
    return {"import_s": t_import, "signatures_compiled_by_import": sum(len(d.signatures) for d in dispatchers),
            "cache_files_after_import": _files_under(cache_dir)}


def worker_cold(cache_dir: str) -> dict:
    """In a fresh interpreter: time the import, check it compiled nothing, time two simulate() calls."""
    t0 = time.perf_counter()
    import flexswing
    t_import = time.perf_counter() - t0
    from flexswing.core import kernels
    from numba.core.registry import CPUDispatcher

    dispatchers = [v for v in vars(kernels).values() if isinstance(v, CPUDispatcher)]
    compiled_at_import = sum(len(d.signatures) for d in dispatchers)
    files_after_import = _files_under(cache_dir)
    t1 = time.perf_counter()
    flexswing.simulate()
    t_first = time.perf_counter() - t1
    compiled_by_first = sum(len(d.signatures) for d in dispatchers)
    t2 = time.perf_counter()
    flexswing.simulate()
    t_second = time.perf_counter() - t2
    out = {"import_s": t_import, "first_simulate_s": t_first, "second_simulate_s": t_second,
           "kernels": len(dispatchers), "signatures_compiled_by_import": compiled_at_import,
           "signatures_compiled_by_first_simulate": compiled_by_first,
           "cache_files_after_import": files_after_import}
    try:   # the background compile a first single swing starts (flexswing.simulator.compiled)
        from flexswing.simulator import compiled
    except ImportError:
        compiled = None
    process = compiled._state["process"] if compiled is not None else None
    out["background_compile"] = process is not None
    if process is not None:
        process.wait()
        out["background_compile_done_s"] = time.perf_counter() - t1   # from the first simulate() call
    t3 = time.perf_counter()
    flexswing.simulate()
    out["compiled_simulate_after_s"] = time.perf_counter() - t3
    out["cache_files_after_run"] = _files_under(cache_dir)
    return out


def _run_worker(kind: str, env_extra: dict, extra_args: list[str], timeout: float = 1800.0) -> dict:
    env = dict(os.environ)
    env.pop("NUMBA_DISABLE_JIT", None)
    env.update(env_extra)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    proc = subprocess.run([sys.executable, __file__, "--worker", kind, *extra_args], capture_output=True,
                          text=True, env=env, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"{kind} worker failed ({proc.returncode}):\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _tree_worker(tree: Path, kind: str, env_extra: dict, extra_args: list[str], timeout: float = 1800.0) -> dict:
    """A worker of the bench_swing.py in another checkout ``tree``, on that tree's own sources."""
    env = dict(os.environ)
    env.pop("NUMBA_DISABLE_JIT", None)
    env.update(env_extra)
    env["PYTHONPATH"] = str(tree / "src")
    proc = subprocess.run([sys.executable, str(tree / "benchmarks" / "bench_swing.py"), "--worker", kind, *extra_args],
                          capture_output=True, text=True, env=env, timeout=timeout, cwd=str(tree))
    if proc.returncode != 0:
        raise RuntimeError(f"{kind} worker of {tree} failed ({proc.returncode}):\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def compare_against(other: Path, repeats: int, rounds: int = 10, cold_rounds: int = 2) -> dict:
    """This checkout's compiled loop and cold compile against another checkout's (e.g. the commit before a change).

    The loop: each tree's own ``time_loop`` (its ``--worker pure`` with the JIT on) in
    fresh processes, ``rounds`` interleaved rounds (the order alternating), the median of
    the per-round ratios this / other. The compile: each tree's first ``simulate()`` on an
    empty cache, compiling in its process (this tree with FLEXSWING_BACKGROUND_COMPILE=0),
    ``cold_rounds`` times each, interleaved; the median of the per-round ratios.
    """
    here = SRC.parent
    for tree in (here, other):   # compile (or load) each tree's kernels before the timed rounds
        _tree_worker(tree, "pure", {}, ["--repeats", "1"])
    loops = {"this": [], "other": []}
    ratios = []
    for r in range(rounds):
        order = ("other", "this") if r % 2 == 0 else ("this", "other")
        got = {}
        for which in order:
            tree = here if which == "this" else other
            got[which] = _tree_worker(tree, "pure", {}, ["--repeats", str(repeats)])["median_us"]
            loops[which].append(got[which])
        ratios.append(got["this"] / got["other"])
    cold = {"this": [], "other": []}
    cold_ratios = []
    for r in range(cold_rounds):
        got = {}
        for which in (("other", "this") if r % 2 == 0 else ("this", "other")):
            tree = here if which == "this" else other
            with tempfile.TemporaryDirectory(prefix="flexswing-numba-cache-") as cache:
                got[which] = _tree_worker(tree, "cold", {"NUMBA_CACHE_DIR": cache,
                                                         "FLEXSWING_BACKGROUND_COMPILE": "0"},
                                          ["--cache-dir", cache])["first_simulate_s"]
            cold[which].append(got[which])
        cold_ratios.append(got["this"] / got["other"])
    return {"other": str(other), "rounds": rounds, "repeats": repeats, "cold_rounds": cold_rounds,
            "loop_this_us": statistics.median(loops["this"]), "loop_other_us": statistics.median(loops["other"]),
            "loop_ratio_median": statistics.median(ratios), "loop_ratio_min": min(ratios),
            "loop_ratio_max": max(ratios), "cold_compile_this_s": cold["this"], "cold_compile_other_s": cold["other"],
            "cold_ratio_median": statistics.median(cold_ratios)}


def report_against(c: dict) -> str:
    return "\n".join([
        f"against {c['other']} ({c['rounds']} interleaved rounds of {c['repeats']} swings):",
        f"  compiled loop, this / other   {c['loop_ratio_median']:.3f} x   (min {c['loop_ratio_min']:.3f}, max "
        f"{c['loop_ratio_max']:.3f}; {c['loop_this_us']:.1f} vs {c['loop_other_us']:.1f} us)",
        f"  cold compile, first simulate() {statistics.median(c['cold_compile_this_s']):.1f} s vs "
        f"{statistics.median(c['cold_compile_other_s']):.1f} s: {c['cold_ratio_median']:.2f} x (median of "
        f"{c['cold_rounds']} interleaved rounds)",
        f"  {_verdict(c['loop_ratio_median'] <= 1.10)}  loop within 10 % of the other's",
        f"  {_verdict(c['cold_ratio_median'] <= 1.0)}  cold compile no longer than the other's"])


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def run(repeats: int, pure_repeats: int) -> dict:
    _ensure_importable()
    import numba
    import numpy as np

    import flexswing

    loop = time_loop(repeats)
    loop_events = time_loop(repeats, keep_steps=False)
    sim = time_simulate(repeats)
    prepared = time_prepared(repeats)
    models = time_shaft_models(repeats)
    pure = _run_worker("pure", {"NUMBA_DISABLE_JIT": "1"}, ["--repeats", str(pure_repeats)])
    same_events = float(np.nanmax(np.abs(np.array(pure["event_times_s"]) - np.array(loop["event_times_s"]))))
    with tempfile.TemporaryDirectory(prefix="flexswing-numba-cache-") as cache:
        imports = [_run_worker("import", {"NUMBA_CACHE_DIR": cache}, ["--cache-dir", cache]) for _ in range(5)]
        cold = _run_worker("cold", {"NUMBA_CACHE_DIR": cache}, ["--cache-dir", cache])
        cached = _run_worker("cold", {"NUMBA_CACHE_DIR": cache}, ["--cache-dir", cache])
    with tempfile.TemporaryDirectory(prefix="flexswing-numba-cache-") as cache:
        # the compile itself, in the process (no background compile, no interpreted swing)
        in_process = _run_worker("cold", {"NUMBA_CACHE_DIR": cache, "FLEXSWING_BACKGROUND_COMPILE": "0"},
                                 ["--cache-dir", cache])
    ratio = pure["median_us"] / loop["median_us"]
    import_s = [w["import_s"] for w in imports]
    import_alone = {"median_s": statistics.median(import_s), "max_s": max(import_s), "runs": len(import_s),
                    "signatures_compiled_by_import": max(w["signatures_compiled_by_import"] for w in imports),
                    "cache_files_after_import": max(w["cache_files_after_import"] for w in imports)}
    targets = {
        "warm kernel loop <= 0.5 ms per swing": loop["median_us"] <= TARGET_LOOP_US,
        "compiled >= 100x faster than pure Python": ratio >= TARGET_RATIO,
        "import flexswing < 1 s (median of fresh interpreters)": import_alone["median_s"] < TARGET_IMPORT_S,
        "stiffened swing <= 1.5x a linear one (median of interleaved rounds)": (
            max(models["events_only"]["ratio_median"], models["steps_kept"]["ratio_median"]) <= TARGET_STIFFENED_RATIO),
        "first swing on an empty cache <= 5 s (import + simulate())": (
            cold["import_s"] + cold["first_simulate_s"] <= TARGET_FIRST_SWING_S),
        "import compiles nothing (empty cache dir, no signatures)": (
            import_alone["cache_files_after_import"] == 0 and import_alone["signatures_compiled_by_import"] == 0
            and cold["cache_files_after_import"] == 0 and cold["signatures_compiled_by_import"] == 0
            and cached["signatures_compiled_by_import"] == 0),
    }
    return {
        "case": "paper base case: RK4 dt 1 ms, 2 modes, zero-crossing release, static initial shaft",
        "machine": {"python": platform.python_version(), "numba": numba.__version__, "numpy": np.__version__,
                    "flexswing": flexswing.__version__, "platform": platform.platform(),
                    "processor": cpu_name(), "cpu_count": os.cpu_count()},
        "compiled_loop": loop, "compiled_loop_events_only": loop_events, "compiled_simulate": sim, "compiled_prepared_swing": prepared, "pure_python_loop": pure,
        "stiffened_over_linear": models,
        "pure_over_compiled": ratio, "pure_vs_compiled_event_time_difference_s": same_events,
        "import_alone": import_alone, "cold_empty_cache": cold, "cold_with_disk_cache": cached,
        "cold_compile_in_process": in_process,
        "targets": {k: _verdict(v) for k, v in targets.items()},
    }


def cpu_name() -> str:
    """The processor's model name (Linux's /proc/cpuinfo), for the benchmarks' reports."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def report(r: dict) -> str:
    loop, sim, pure = r["compiled_loop"], r["compiled_simulate"], r["pure_python_loop"]
    cold, cached, imp = r["cold_empty_cache"], r["cold_with_disk_cache"], r["import_alone"]
    m = r["machine"]
    rows = [
        ("compiled kernel loop, warm", f"{loop['median_us']:10.1f} us/swing",
         f"median of {loop['repeats']}, min {loop['min_us']:.1f} us, {loop['steps']} steps"),
        ("compiled loop, events only", f"{r['compiled_loop_events_only']['median_us']:10.1f} us/swing",
         "keep_steps=False: no histories, no dense output (planners, sweeps)"),
        ("simulate(), warm", f"{sim['median_us']:10.1f} us/swing", f"median of {sim['repeats']}"),
    ]
    if r.get("compiled_prepared_swing"):
        p = r["compiled_prepared_swing"]
        rows.append(("PreparedSwing, Hv and theta_im", f"{p['median_us']:10.1f} us/swing",
                     f"median of {p['repeats']}; the planner's path, no SwingResult"))
    if r.get("stiffened_over_linear"):
        sm = r["stiffened_over_linear"]
        for key, label in (("events_only", "events only"), ("steps_kept", "every step kept")):
            x = sm[key]
            rows.append((f"stiffened / linear, {label}", f"{x['ratio_median']:10.2f} x",
                         f"median of {sm['rounds']} interleaved rounds (min {x['ratio_min']:.2f}, max "
                         f"{x['ratio_max']:.2f}); {x['stiffened_us']:.1f} vs {x['linear_us']:.1f} us, "
                         f"{sm['steps']['stiffened']} vs {sm['steps']['linear']} steps"))
    rows += [
        ("pure-Python kernel loop", f"{pure['median_us']:10.0f} us/swing",
         f"NUMBA_DISABLE_JIT=1, median of {pure['repeats']}"),
        ("pure / compiled", f"{r['pure_over_compiled']:10.0f} x",
         f"event times agree to {r['pure_vs_compiled_event_time_difference_s']:.1e} s"),
        ("import flexswing alone", f"{imp['median_s']:10.3f} s",
         f"median of {imp['runs']} fresh interpreters (max {imp['max_s']:.3f} s); empty cache: "
         f"{imp['cache_files_after_import']} cache files, {imp['signatures_compiled_by_import']} "
         "compiled signatures after import"),
        ("cold: import + first simulate()", f"{cold['import_s'] + cold['first_simulate_s']:10.2f} s",
         f"empty cache: import {cold['import_s']:.3f} s, simulate() {cold['first_simulate_s']:.2f} s"),
        ("", "", f"it compiles {cold['signatures_compiled_by_first_simulate']} kernels itself (runs interpreted); the "
                 f"background compile was done {cold.get('background_compile_done_s', float('nan')):.1f} s after it "
                 f"and wrote {cold['cache_files_after_run']} cache files"),
        ("cold, compiling in the process", f"{r['cold_compile_in_process']['first_simulate_s']:10.2f} s",
         "empty cache, FLEXSWING_BACKGROUND_COMPILE=0: the first simulate() compiles its kernels"),
        ("cached: import + first simulate()", f"{cached['import_s'] + cached['first_simulate_s']:10.2f} s",
         f"next fresh interpreter, same cache dir: import {cached['import_s']:.3f} s, "
         f"simulate() {cached['first_simulate_s']:.3f} s"),
    ]
    w0 = max(len(a) for a, _, _ in rows)
    w1 = max(len(b) for _, b, _ in rows)
    lines = [f"flexswing {m['flexswing']} swing benchmark: {r['case']}",
             f"python {m['python']}, numba {m['numba']}, numpy {m['numpy']}; {m['processor']}, "
             f"{m['cpu_count']} CPUs", ""]
    lines += [f"{a:<{w0}}  {b:<{w1}}   {c}" for a, b, c in rows]
    lines += ["", "targets:"]
    lines += [f"  {v}  {k}" for k, v in r["targets"].items()]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", metavar="PATH", help="also write the figures to PATH as JSON")
    p.add_argument("--repeats", type=int, default=500, help="repetitions of the warm compiled timings (default 500)")
    p.add_argument("--pure-repeats", type=int, default=5, help="repetitions of the pure-Python loop (default 5)")
    p.add_argument("--worker", choices=("pure", "cold", "import"), help=argparse.SUPPRESS)
    p.add_argument("--cache-dir", help=argparse.SUPPRESS)
    p.add_argument("--against", metavar="DIR",
                   help="only compare this checkout's compiled loop and cold compile with another checkout's, e.g. "
                        "the commit before a change (git worktree add ../before COMMIT)")
    p.add_argument("--rounds", type=int, default=10, help="interleaved rounds of --against's loop (default 10)")
    p.add_argument("--cold-rounds", type=int, default=2, help="interleaved cold compiles of --against (default 2)")
    args = p.parse_args(argv)
    if args.against:
        other = Path(args.against).resolve()
        if not (other / "benchmarks" / "bench_swing.py").is_file():
            p.error(f"--against {args.against}: no benchmarks/bench_swing.py there (a flexswing checkout?)")
        result = compare_against(other, args.repeats, args.rounds, args.cold_rounds)
        print(report_against(result))
        if args.json:
            Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
        return 0
    if args.worker == "pure":
        _ensure_importable()
        print(json.dumps(time_loop(args.repeats)))
        return 0
    if args.worker == "import":
        print(json.dumps(worker_import(args.cache_dir)))
        return 0
    if args.worker == "cold":
        print(json.dumps(worker_cold(args.cache_dir)))
        return 0
    result = run(args.repeats, args.pure_repeats)
    print(report(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
        print(f"\nwritten to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
