"""The ``flexswing fit`` subcommand: the virtual performance test. A grid of clubs, each planned at each
swinger's capacity; the ball speed over the grid, each swinger's optimum club and how flat it is.

A thin layer over :func:`flexswing.sweeps.prepare_fit` and :func:`flexswing.sweeps.run_sweep` (so
chunks, resume and Dask as ``sweep``), :func:`flexswing.sweeps.fit_summary` and
:func:`flexswing.plot.fit_figure` (docs/fit.md). A club flag given as ``START:STOP:STEP`` or a comma
list is a grid axis; given as one number it is the base club's. Exit status: 0 when the fit is
complete and some club was planned, 2 for a bad flag or value, a DIR that holds another sweep, or a
grid that no swinger can swing (its rows are still written), 1 when an output cannot be written.
"""

from __future__ import annotations

import argparse
import json

from flexswing.cli.common import (CliError, ENTRY_FLAGS, add_club_arguments, add_model_arguments, add_run_arguments,
                                  add_swinger_arguments, club_entries_from_args,
                                  options_from_args, run_arguments, swingers_from_args, with_robot_flags)
from flexswing.cli.sweep import run_in_folder, run_work

FIT_JSON = "fit.json"
FIT_PNG = "fit.png"
FORMAT = "flexswing-fit/1"


def add_fit_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "fit", help="the virtual performance test: a grid of clubs planned at each swinger's capacity; the best "
                    "ball speed, its club and how flat the optimum is",
        description="Plan every club of a grid at each swinger's capacity (its torque at the peak, the posture "
                    "condition met: the fastest head speed the swinger reaches with that club) and write "
                    "DIR/fit.parquet and DIR/fit.csv (one row per club and swinger), DIR/fit.png (the ball speed "
                    "over the grid, the optimum marked, swingweight iso-lines) and DIR/fit.json (each swinger's "
                    "optimum club and the clubs within 0.5 %% of its ball speed). A club flag given as "
                    "START:STOP:STEP or a comma list is a grid axis (--head-g 185:215:2.5 --ei 40:140:5); the "
                    "others give the base club (--club driver-R). Resumable chunks and Dask as 'flexswing sweep'. "
                    "See docs/fit.md.", allow_abbrev=False)
    add_club_arguments(p)
    s = p.add_argument_group("swingers")
    add_swinger_arguments(s, several=True)
    m = p.add_argument_group("shaft model and integration")
    add_model_arguments(m, rigid=False, cor=True)
    add_run_arguments(p, chunk_help="clubs per chunk (default 32, each club once per swinger)",
                      folder_help="the fit's folder: fit.parquet, fit.csv, fit.png, fit.json, sweep.json (its "
                                  "inputs, for resuming) and chunks/ (created if needed)")
    p.set_defaults(func=cmd_fit)
    return p


def _axes(args: argparse.Namespace) -> dict[str, str]:
    """The club flags given as a range or a list: the grid's axes, in the order they were given (the first
    the map's x axis, the last varying fastest in the rows)."""
    given = [k for k in ENTRY_FLAGS
             if isinstance(getattr(args, k, None), str) and (":" in getattr(args, k) or "," in getattr(args, k))]
    words = [w.split("=", 1)[0] for w in getattr(args, "argv", [])]

    def position(key: str) -> int:
        flag = "--" + key.replace("_", "-")
        return words.index(flag) if flag in words else len(words)

    return {k: getattr(args, k) for k in sorted(given, key=position)}


def cmd_fit(args: argparse.Namespace) -> int:
    return run_in_folder(args, _run)


def _swingers(args: argparse.Namespace) -> list:
    """The --swinger's (default: the preset robot, the paper's), each with the robot flags' links on top."""
    import dataclasses

    from flexswing.clubs.swingerfiles import read_swinger_preset

    return [dataclasses.replace(s, robot=with_robot_flags(args, s.robot))
            for s in (swingers_from_args(args) or [read_swinger_preset("robot")])]


def _run(args: argparse.Namespace, sweeps) -> int:
    axes = _axes(args)
    if not axes:
        raise CliError("give the grid: one or more club flags as START:STOP:STEP or a comma list, e.g. "
                       "--head-g 185:215:2.5 --ei 40:140:5")
    run = run_arguments(args)
    options = options_from_args(args)
    if options.shaft_model.value == "exact":
        raise CliError("--shaft-model exact swings one at a time on the exact engine: a fit runs 'linear' or "
                       "'stiffened' (plan its optimum club with 'flexswing plan --shaft-model exact')")
    entries, _ = club_entries_from_args(args, skip=tuple(axes))
    swingers = _swingers(args)
    work = sweeps.prepare_fit(axes, entries=entries, swingers=swingers, options=options,
                              chunk_size=run["chunk_size"])
    table = run_work(args, sweeps, work, run)
    names = [s.name for s in swingers]
    optima = sweeps.fit_summary(table, tuple(axes), names)
    summary = {"format": FORMAT, "axes": {k: sorted(set(table[k].tolist())) for k in axes},
               "swingers": [s.to_dict() for s in swingers], "optima": optima,
               "flat_fraction": sweeps.FLAT_FRACTION, "cor": options.cor,
               "files": ["fit.parquet", "fit.csv", FIT_PNG, FIT_JSON],
               "run": table.attrs["sweep"]["run"], "cost": table.attrs["sweep"]["cost"],
               "flexswing_version": work.inputs["flexswing_version"]}
    from pathlib import Path

    from flexswing.common.files import write_inside
    from flexswing.common.numerics import finite_or_none
    from flexswing.plot import fit_figure, save_figure

    out = Path(run["out"])
    save_figure(fit_figure(table, tuple(axes), optima), FIT_PNG, folder=out)
    write_inside(out, FIT_JSON, (json.dumps(finite_or_none(summary), indent=2) + "\n").encode("utf-8"))
    if args.json:
        print(json.dumps(finite_or_none(summary), indent=2))
    else:
        _print_optima(args, optima, tuple(axes), summary)
    if all(o["optimum"] is None for o in optima):
        raise CliError(f"no club of the grid could be planned at any swinger's capacity (statuses: "
                       f"{', '.join(f'{k} {v}' for k, v in summary['cost']['statuses'].items())}); the rows are in "
                       f"{out}/fit.csv")
    return 0


def _print_optima(args, optima, axes, summary) -> None:
    run, cost = summary["run"], summary["cost"]
    print(f"{summary['cost'].get('swings', 0)} swings, {sum(o['clubs'] for o in optima)} plans in {args.out}/fit.parquet "
          f"and fit.csv; the map in {args.out}/{FIT_PNG}, the optima in {args.out}/{FIT_JSON}")
    print(f"chunks: {run['chunks_computed']} computed, {run['chunks_reused']} reused, on {run['executor']} (the time "
          f"in {FIT_JSON})")
    for o in optima:
        if o["optimum"] is None:
            print(f"{o['swinger']}: no club planned ({', '.join(f'{k} {v}' for k, v in o['statuses'].items())})")
            continue
        b, flat = o["optimum"], o["flat"]
        where = ", ".join(f"{k} {b[k]:g}" for k in axes)
        spans = ", ".join(f"{k} {flat[k][0]:g}-{flat[k][1]:g}" for k in axes)
        edge = f" (at the grid's edge in {', '.join(o['at_grid_edge'])})" if o["at_grid_edge"] else ""
        print(f"{o['swinger']}: best {where}{edge}: ball {b['ball_speed_mps']:.2f} m/s, head {b['head_speed_mps']:.2f} "
              f"m/s, efficiency {b['efficiency']:.3f}, {b['swingweight']}, MOI {b['moi_butt_kgcm2']:.0f} kg cm^2, "
              f"{b['frequency_cpm']:.0f} cpm; within {100 * summary['flat_fraction']:g} % of it: {flat['clubs']} clubs, "
              f"{spans}")
        v = o["optimum_within_validity"]
        if o["beyond_validity"] and v is not None:
            print(f"  {o['beyond_validity']} of its plans left the shaft model's validated range; the best within "
                  f"it: {', '.join(f'{k} {v[k]:g}' for k in axes)}, ball {v['ball_speed_mps']:.2f} m/s")
    if cost.get("beyond_validity"):
        print(f"warning: {cost['beyond_validity']} of {sum(o['clubs'] for o in optima)} plans left the range where the "
              "shaft model was validated (column warnings; docs/validation.md)")


__all__ = ["add_fit_parser", "cmd_fit"]
