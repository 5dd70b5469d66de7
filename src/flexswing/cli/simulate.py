"""``flexswing simulate``: one swing, its headline figures as a table or JSON, its histories as CSV."""

from __future__ import annotations

import argparse
import sys

from flexswing.core.specs import ShaftModel

from flexswing.cli.common import (CliError, FLAG_FOR_FIELD, describes_more, add_club_arguments,
                                  add_options_arguments, add_swinger_arguments, add_torque_arguments,
                                  check_output_path, check_torque_within_peak, club_choice_from_args,
                                  describe_choice, format_summary, options_from_args, release_from_args,
                                  robot_from_args, summary_json, swinger_from_args, swinger_line, torque_from_args,
                                  warn_about_cost)


def add_simulate_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "simulate", help="simulate one swing (defaults: the paper's base case)",
        description="Simulate one swing of the robot with a flexible shaft and print Hv, the release and impact "
                    "times, theta_im and the shaft's natural frequencies. Every flag defaults to the specs' "
                    "defaults, the paper's base case (Tmax 100 N m, Tu 116 ms, Te 50 ms, EI 80 N m^2, RK4 at "
                    "1 ms, two modes). Units are SI.", allow_abbrev=False)
    add_swinger_arguments(p)
    add_club_arguments(p)
    add_torque_arguments(p, families=True)
    add_options_arguments(p)
    out = p.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="print one JSON object (the result's summary) instead of the table")
    out.add_argument("--csv", metavar="PATH", help="write every time history to PATH as CSV, units in the header")
    out.add_argument("--out-json", metavar="PATH", help="write the summary to PATH as JSON")
    p.set_defaults(func=cmd_simulate)
    return p


def cmd_simulate(args: argparse.Namespace) -> int:
    from flexswing.simulator.swing import simulate

    check_output_path("--csv", args.csv)
    check_output_path("--out-json", args.out_json)
    robot = robot_from_args(args)
    choice = club_choice_from_args(args, robot)
    club = choice.club
    torque = torque_from_args(args)
    check_torque_within_peak(args, torque)
    options = options_from_args(args)
    release = release_from_args(args, options)
    if options.shaft_model is ShaftModel.EXACT and args.method != "rk4":
        raise CliError("--method applies to the modal shaft models; the exact engine has its own integrator")
    if options.shaft_model is not ShaftModel.EXACT:
        warn_about_cost(robot, club, options, args.method)
    try:
        result = simulate(club=club, torque=torque, robot=robot, release=release, options=options,
                          method=args.method)
    except ImportError as exc:
        print(f"{args.prog}: error: {exc}", file=sys.stderr)
        return 2
    written = []
    try:
        if args.csv is not None:
            result.to_csv(args.csv)
            written.append(f"histories written to {args.csv}")
        if args.out_json is not None:
            result.to_json(args.out_json)
            written.append(f"summary written to {args.out_json}")
    except OSError as exc:
        print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
        return 1
    swinger = swinger_from_args(args)
    if args.json:
        print(summary_json(result, swinger=swinger.to_dict() if swinger is not None else None))
    else:
        if describes_more(choice):
            print(f"club: {describe_choice(choice)}")
        print(format_summary(result, swinger=swinger_line(args, robot)))
        for line in choice.warnings:
            print(f"warning: {line}")
        for line in written:
            print(line)
    return 0


FLAG_FOR_FIELD.update({
    "head_speed_mps": ("--head-speed", "head_speed"),
    "te_s": ("--te", "te"),
    "PlanBounds.tmax_max_nm": ("--tmax-max", "tmax_max"),
    "PlanBounds.tu_min_s": ("--tu-min", "tu_min"),
    "PlanBounds.tu_max_s": ("--tu-max", "tu_max"),
})
