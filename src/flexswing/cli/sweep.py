"""The ``flexswing sweep`` subcommand: a grid or a Latin hypercube of torques for one club, or a catalog of
clubs planned at many head speeds, written to DIR in resumable chunks, here or on a Dask cluster.

A thin layer over :func:`flexswing.sweep` (docs/sweeps.md); the club, robot and
shaft-model flags are :mod:`flexswing.cli.main`'s, so they read as on ``simulate`` and ``plan``.
Exit status: 0 when the sweep is complete (whatever each row's status), 2 for a bad flag,
value or catalog, a DIR that holds another sweep or that another sweep is writing (named by its
pid and host), 1 when an output file cannot be written (a link inside DIR included).
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings

from flexswing.cli.common import (ENTRY_FLAGS, FLAG_FOR_FIELD, TORQUES, CliError, number_or_text, add_club_arguments,
                                add_model_arguments, add_run_arguments, add_swinger_arguments, add_torque_arguments,
                                announce_compilation, club_choice_from_args, family_from_args, int_flag,
                                options_from_args, above_peak_error, plan_bounds_from_args, plan_te_from_args,
                                release_from_args, robot_from_args, run_arguments, swinger_from_args)
from flexswing.common.numerics import finite_or_none

FLAG_FOR_FIELD.update({
    "tmax_nm": ("--tmax", "tmax"),
    "tu_s": ("--tu", "tu"),
    "lhs": ("--lhs", "lhs"),
    "seed": ("--seed", "seed"),
    "chunk_size": ("--chunk-size", "chunk_size"),
    "dask_local": ("--dask-local", "dask_local"),
})

METHODS = ("rk4", "adaptive", "exact", "paper")


def add_sweep_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "sweep", help="many swings (a grid or a Latin hypercube of torques) or a catalog of clubs planned at many "
                      "speeds, into DIR: resumable, on Dask if asked",
        description="Simulate every combination of a grid of torques (--grid tmax=20:200:10 --grid tu=0.1:0.5:0.01), "
                    "a seeded Latin hypercube design (--lhs N --range tmax=20:200 --range tu=0.1:0.5), or plan every "
                    "club of a catalog at every head speed (--catalog clubs.csv --head-speed 35:45:1). Writes "
                    "DIR/results.parquet, DIR/results.csv (one row per swing or plan) and DIR/sweep.json (the inputs, "
                    "their digest, the package version, the cost). Work is done in chunks written as they finish: a "
                    "rerun with the same inputs computes only the missing ones. Units are SI (tmax N m; tu, te s). "
                    "See docs/sweeps.md.", allow_abbrev=False)
    w = p.add_argument_group("the work: a grid, a Latin hypercube or a catalog")
    w.add_argument("--grid", action="append", default=[], metavar="NAME=VALUES",
                   help="a swept torque parameter, NAME tmax [N m], tu or te [s] (--torque two-step: t1, t2 [N m], "
                        "switch, tu [s]); VALUES START:STOP:STEP (STOP included when on the grid), one value or a "
                        "comma list (tu=0.1,0.12). Repeat for each parameter: every combination is swung")
    w.add_argument("--torque", choices=TORQUES, default="trapezoid",
                   help="the torque family a grid, --lhs or --range sweeps: trapezoid (tmax, tu, te: the default) or "
                        "two-step (t1 until switch, then t2 until tu; the ramps 1 ms); a parameter not swept takes "
                        "the family's default")
    w.add_argument("--lhs", metavar="N", help="a Latin hypercube design of N swings over the --range's")
    w.add_argument("--range", action="append", default=[], metavar="NAME=LOW:HIGH",
                   help="a parameter's range for --lhs, e.g. tmax=20:200 or tu=0.1:0.5")
    w.add_argument("--seed", metavar="S", help="the Latin hypercube's seed, an integer (default 0)")
    w.add_argument("--catalog", metavar="CSV",
                   help="a CSV of clubs, one per row; the columns are the club flags' long names (name, ei, "
                        "shaft-mass, head-mass, ... or club, cpm, head-g, shaft-profile, ...), dashes or "
                        "underscores alike; an empty cell is not given")
    w.add_argument("--head-speed", metavar="MPS",
                   help="with --catalog: the commanded head speeds [m/s], START:STOP:STEP (35:45:1), one or a "
                        "comma list")
    add_swinger_arguments(p)
    add_club_arguments(p)
    add_torque_arguments(p)
    m = p.add_argument_group("release, shaft model and integration")
    m.add_argument("--release", metavar="RULE",
                   help="torque sweeps: 'zero' (the default), 'zero-head', 'never' or a time in seconds")
    add_model_arguments(m, rigid=True, adaptive=True, cor=True)
    m.add_argument("--end-time", type=number_or_text, metavar="S", help="longest simulated time [s] (default 1.5)")
    m.add_argument("--method", choices=METHODS, default=None,
                   help="torque sweeps: rk4 (default) or adaptive; catalogs: the planner, exact (default) or paper")
    g = p.add_argument_group("planner (catalogs)")
    g.add_argument("--tmax-max", type=number_or_text, metavar="NM",
                   help="largest Tmax searched [N m] (default 500, or the --swinger's peak torque)")
    g.add_argument("--tu-min", type=number_or_text, metavar="S", help="shortest Tu searched [s] (default 0.04)")
    g.add_argument("--tu-max", type=number_or_text, metavar="S", help="longest Tu searched [s] (default 0.6)")
    add_run_arguments(p, chunk_help="swings per chunk of a torque sweep (default 5000), clubs per chunk of a catalog "
                                    "(default 4)",
                      folder_help="the sweep's folder: results.parquet, results.csv, sweep.json and chunks/ (created "
                                  "if needed)")
    p.set_defaults(func=cmd_sweep)
    return p


def _club_flags_given(args: argparse.Namespace) -> list[str]:
    names = list(ENTRY_FLAGS) + ["club", "club_file", "shaft_profile"]
    return ["--" + n.replace("_", "-") for n in names if getattr(args, n, None) is not None]


def _fixed(args: argparse.Namespace, sweeps, family=None) -> dict:
    """--tmax, --tu, --te as numbers, each checked as a grid value is (a Tu of 116 is taken for ms);
    each must be a parameter of the swept family."""
    out = {}
    names = sweeps.sweep_parameters(family)
    for column, dest in (("tmax_nm", "tmax"), ("tu_s", "tu"), ("te_s", "te")):
        value = getattr(args, dest)
        if value is not None:
            if column not in names:
                raise CliError(f"--{dest} is a trapezoid's: --torque {args.torque} sweeps "
                               f"{', '.join(map(sweeps.short_name, names))} (a parameter not swept takes its default)")
            values = sweeps.parse_values(str(value), column, where=f"--{dest}", family=family)
            if values.size != 1:
                raise CliError(f"--{dest} {value}: give one value (sweep it with --grid {dest}=...)")
            out[column] = float(values[0])
    return out


def _check_within_peak(args: argparse.Namespace, sweeps, work, fixed: dict) -> None:
    """With --swinger, a torque sweep whose torque levels (tmax; t1, t2) reach above its peak torque is a
    CliError naming what set the level: the --grid or --range, the fixed flag, or the family's default."""
    swinger = swinger_from_args(args)
    if swinger is None or not work.chunks:
        return
    import numpy as np

    family = work.chunks[0].family
    ranges = {}   # a Latin hypercube's ranges: within the peak whatever the draws
    for text in args.range:
        column, (low, high) = sweeps.parse_range_spec(text, "--range", family)
        ranges[column] = (text, max(abs(low), abs(high)))
    for p in family.sweep_parameters:
        if p.unit != "N m":   # a torque's levels: its peak is the largest of them
            continue
        top = max(float(np.abs(chunk.values[p.name]).max()) for chunk in work.chunks)
        if p.name in ranges:
            text, top = ranges[p.name]
            if top > swinger.peak_torque_nm * (1.0 + 1e-12):
                raise above_peak_error(f"--range {text} (up to {top:g} N m)", swinger)
            continue
        if top <= swinger.peak_torque_nm * (1.0 + 1e-12):
            continue
        short = sweeps.short_name(p.name)
        given = [text for text in args.grid if sweeps.parse_grid_spec(text, "--grid", family)[0] == p.name]
        if given:
            raise above_peak_error(f"--grid {given[0]} (up to {top:g} N m)", swinger)
        if p.name in fixed:
            raise above_peak_error(f"--{short} {top:g} N m", swinger)
        raise above_peak_error(f"{short} = {top:g} N m (the default)", swinger,
                               f": sweep {short} within it (--grid {short}=...)"
                               + (" or set --tmax" if p.name == "tmax_nm" else ""))


def cmd_sweep(args: argparse.Namespace) -> int:
    return run_in_folder(args, _run)


def run_work(args: argparse.Namespace, sweeps, work, run: dict):
    """:func:`flexswing.sweeps.run_sweep` of prepared work with the run flags (:func:`run_arguments`' ``run``):
    a warning (a capped --dask-local) as one line as it happens, the compile's note when a serial run computes."""
    serial = run["dask_local"] is None and run["scheduler"] is None
    with warnings.catch_warnings():
        warnings.showwarning = lambda message, *_, **__: print(f"{args.prog}: warning: {message}", file=sys.stderr)
        return sweeps.run_sweep(work, run["out"], force=run["force"], dask_local=run["dask_local"],
                                scheduler=run["scheduler"], progress=run["progress"],
                                on_compute=announce_compilation if serial else None)   # not for nothing to do


def run_in_folder(args: argparse.Namespace, run) -> int:
    """``run(args, flexswing.sweeps)`` of a command whose work goes to a folder in chunks (``sweep``, ``fit``),
    its errors as the command line says them: a bad grid, catalog, club or DIR one line (exit 2), a missing
    extra (exit 2), an output that cannot be written (exit 1)."""
    import flexswing.sweeps as sweeps
    from flexswing.clubs.entries import EntryError
    from flexswing.common.files import LocatedFileError
    from flexswing.clubs.fitting import FittingError

    try:
        return run(args, sweeps)
    except (sweeps.GridSpecError, sweeps.SweepError, LocatedFileError, EntryError, FittingError) as exc:
        raise CliError(str(exc).replace(" (force=True)", "")) from None
    except ImportError as exc:
        print(f"{args.prog}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
        return 1


def _run(args: argparse.Namespace, sweeps) -> int:
    kinds = [flag for flag, given in (("--grid", bool(args.grid)), ("--lhs", args.lhs is not None),
                                      ("--catalog", args.catalog is not None)) if given]
    if len(kinds) != 1:
        raise CliError("give the work: --grid NAME=VALUES (repeat per parameter), --lhs N with --range NAME=LOW:HIGH, "
                       "or --catalog CSV with --head-speed" + (f" (not {' and '.join(kinds)})" if kinds else ""))
    if args.range and args.lhs is None:
        raise CliError("--range goes with --lhs N (a Latin hypercube design)")
    if args.seed is not None and args.lhs is None:
        raise CliError("--seed goes with --lhs N (a Latin hypercube design)")
    if args.head_speed is not None and args.catalog is None:
        raise CliError("--head-speed goes with --catalog: a torque sweep sets --tmax, --tu, --te or sweeps them")
    common = run_arguments(args)
    robot = robot_from_args(args)
    options = options_from_args(args)
    if args.catalog is not None:
        if args.torque != "trapezoid":
            raise CliError(f"--torque {args.torque} applies to torque sweeps: a catalog's plans are trapezoids")
        given = _club_flags_given(args)
        if given:
            raise CliError(f"{given[0]}: with --catalog the clubs come from the catalog; put club entries in its "
                           "columns")
        for flag, dest in (("--tmax", "tmax"), ("--tu", "tu"), ("--release", "release")):
            if getattr(args, dest) is not None:
                raise CliError(f"{flag} applies to torque sweeps: a catalog's plans find Tmax and Tu, and release "
                               "at the shaft's zero crossing")
        if args.method in ("rk4", "adaptive"):
            raise CliError(f"--method {args.method} is for torque sweeps; a catalog plans with --method exact "
                           "(default) or paper")
        if args.head_speed is None:
            raise CliError("--catalog needs --head-speed: the commanded head speeds to plan each club for "
                           "(e.g. 35:45:1)")
        if options.n_modes == 0:
            raise CliError("--modes 0: the planner needs a flexible shaft (its release is the shaft's zero crossing)")
        bounds = plan_bounds_from_args(args)   # with --swinger: Tmax up to its peak torque, as plan's
        speeds = sweeps.parse_values(args.head_speed, "head_speed_mps", where="--head-speed")
        fixed = _fixed(args, sweeps)
        te = fixed.get("te_s", plan_te_from_args(args) if swinger_from_args(args) is not None else None)
        work = sweeps.prepare_sweep(catalog=args.catalog, head_speeds_mps=speeds, robot=robot, options=options,
                                    te_s=te, method=args.method, bounds=bounds,
                                    chunk_size=common["chunk_size"])
    else:
        for flag, dest in (("--tmax-max", "tmax_max"), ("--tu-min", "tu_min"), ("--tu-max", "tu_max")):
            if getattr(args, dest) is not None:
                raise CliError(f"{flag} bounds the planner: it applies to --catalog")
        if args.method in ("exact", "paper"):
            raise CliError(f"--method {args.method} is the planner's: a torque sweep integrates with --method rk4 "
                           "(default) or adaptive")
        if options.shaft_model.value == "exact":
            raise CliError("--shaft-model exact swings one at a time on the exact engine: a torque sweep runs "
                           "'linear' or 'stiffened' (a catalog can plan on the exact engine)")
        club = club_choice_from_args(args, robot).club
        release = release_from_args(args, options)
        family = family_from_args(args)
        fixed = _fixed(args, sweeps, family)
        kw = dict(club=club, robot=robot, release=release, options=options, method=args.method,
                  chunk_size=common["chunk_size"], family=family, **fixed)
        if args.grid:
            axes = {}
            for text in args.grid:
                column, values = sweeps.parse_grid_spec(text, "--grid", family)
                if column in axes:
                    raise CliError(f"--grid {text}: {column} is swept twice; give each parameter once")
                if column in fixed:
                    flag = {"tmax_nm": "--tmax", "tu_s": "--tu", "te_s": "--te"}[column]
                    raise CliError(f"--grid {text} and {flag} both set {column}: give one")
                axes[column] = values
            work = sweeps.prepare_sweep(axes, **kw)
        else:
            ranges = {}
            for text in args.range:
                column, bounds = sweeps.parse_range_spec(text, "--range", family)
                if column in ranges:
                    raise CliError(f"--range {text}: {column} is given twice")
                ranges[column] = bounds
            if not ranges:
                raise CliError("--lhs N needs a --range NAME=LOW:HIGH for each parameter it draws (e.g. "
                               "--range tmax=20:200 --range tu=0.1:0.5)")
            seed = int_flag(args.seed, "--seed", 0, 2**63 - 1)
            work = sweeps.prepare_sweep(lhs=int_flag(args.lhs, "--lhs", 1, sweeps.MAX_SWINGS), ranges=ranges,
                                        seed=0 if seed is None else seed, **kw)
        _check_within_peak(args, sweeps, work, fixed)
    table = run_work(args, sweeps, work, common)
    summary = table.attrs["sweep"]
    if args.json:
        print(json.dumps(finite_or_none(summary), indent=2))
        return 0
    run, cost = summary["run"], summary["cost"]
    print(f"{summary['rows']} {summary['unit']} in {args.out}/results.parquet and {args.out}/results.csv "
          f"(inputs in {args.out}/{sweeps.MANIFEST})")
    print(f"chunks: {run['chunks_computed']} computed, {run['chunks_reused']} reused of {summary['chunks']}, "
          f"in {run['wall_seconds']:.1f} s on {run['executor']}")
    statuses = ", ".join(f"{k} {v}" for k, v in cost["statuses"].items())
    print(f"status: {statuses}")
    if cost.get("beyond_validity"):
        print(f"warning: {cost['beyond_validity']} of {summary['rows']} {summary['unit']} left the range where the "
              f"{work.inputs.get('options', {}).get('shaft_model', 'chosen')} shaft model was validated "
              "(column warnings; docs/validation.md)")
    if work.kind == "catalog":
        print(f"cost: {cost['clubs']} clubs x {cost['speeds']} speeds; {cost['calibration_swings_per_club']:.0f} "
              f"swings per club to calibrate, {cost['swings_per_plan']:.1f} per plan; {cost['compute_seconds']:.1f} s "
              f"of computation in all")
    return 0


__all__ = ["add_sweep_parser", "cmd_sweep", "run_in_folder", "run_work"]
