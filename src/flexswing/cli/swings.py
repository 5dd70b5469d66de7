"""The swings a picture shows (``flexswing animate``, ``flexswing view``): one or more clubs, each
swung by simulate's torque flags or planned for ``--head-speed`` (the exact planner) and swung by its plan.

:func:`add_swing_arguments` registers simulate's flags with ``--club`` and ``--club-file``
repeatable (in the order given) and plan's ``--head-speed``; :func:`swings_from_args` builds every club
first (a bad one is an error before any swing runs), then swings each, with its histories kept.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flexswing.cli.common import (CLUBS_DEST, CliError, add_club_arguments, add_options_arguments,
                                  add_swinger_arguments, add_torque_arguments, announce_compilation,
                                  check_torque_within_peak, club_choice_from_args, number_or_text, options_from_args,
                                  plan_bounds_from_args, plan_te_from_args, release_from_args, robot_from_args,
                                  torque_from_args)
from flexswing.common.files import printable

@dataclass(frozen=True)
class ShownSwing:
    """One club's swing as a picture shows it: its label (the preset's name, the file's stem or its
    EI), the swing with its histories, and the plan behind it (None when the torque flags set it)."""

    label: str
    result: Any            # flexswing.SwingResult, keep="steps"
    plan: Any = None       # flexswing.planning.planner.SwingPlan


def add_swing_arguments(p: argparse.ArgumentParser) -> None:
    """simulate's swinger, club, torque and model flags (``--club``/``--club-file`` repeatable), ``--head-speed``
    and ``--no-progress``."""
    add_swinger_arguments(p)
    add_club_arguments(p, several=True)
    add_torque_arguments(p)
    g = p.add_argument_group("plan instead of --tmax/--tu")
    g.add_argument("--head-speed", type=number_or_text, metavar="MPS",
                   help="plan each club for this head speed [m/s] (the exact planner, as 'flexswing plan') and "
                        "show its planned swing; --te sets the plateau")
    add_options_arguments(p)
    p.add_argument("--no-progress", action="store_true",
                   help="no progress on stderr (a bar on a terminal, else a line per step)")


def _label(choice, flag: str | None, value: str | None) -> str:
    if choice.name:
        return choice.name
    if flag == "club_file":
        return Path(value).stem
    return f"EI {choice.club.shaft_ei_nm2:g} N m^2"


def swings_from_args(args: argparse.Namespace) -> list[ShownSwing]:
    """Every club the flags name (the flags' one club when none is named), swung with its histories.

    Raises CliError or SpecError for a bad flag, and CliError for a speed a club cannot be planned for.
    """
    from flexswing.common.progress import Progress
    from flexswing.simulator.swing import simulate

    robot = robot_from_args(args)
    options = options_from_args(args)
    release = release_from_args(args, options)
    if args.head_speed is not None and (args.tmax is not None or args.tu is not None):
        raise CliError("--head-speed plans the torque: drop --tmax and --tu (or drop --head-speed)")
    torque = torque_from_args(args) if args.head_speed is None else None
    if torque is not None:
        check_torque_within_peak(args, torque)
    else:
        from flexswing.planning.planner import check_head_speed
        check_head_speed(args.head_speed)   # before any club is built or said
    given = getattr(args, CLUBS_DEST, None) or [(None, None)]
    choices = []
    for flag, value in given:   # every club built before any swing: a bad one is an error at once
        ns = argparse.Namespace(**vars(args))
        ns.club = value if flag == "club" else None
        ns.club_file = value if flag == "club_file" else None
        choice = club_choice_from_args(ns, robot)
        choices.append((_label(choice, flag, value), choice))
    names = [label for label, _ in choices]
    labels = [f"{name} ({names[:k].count(name) + 1})" if name in names[:k] else name   # "driver-R (2)"
              for k, name in enumerate(names)]
    announce_compilation()
    shown = []
    verb = "planning" if torque is None else "swinging"
    with Progress("none" if args.no_progress else True, len(choices), desc=verb.removesuffix("ing"), unit="club",
                  intro=f"{args.prog}: {verb} {len(choices)} club{'s' if len(choices) != 1 else ''}") as progress:
        for label, (_, choice) in zip(labels, choices):
            plan = None
            if torque is None:
                plan = _plan(args, choice.club, robot, options, release, label)
            result = simulate(club=choice.club, torque=plan.torque if plan is not None else torque, robot=robot,
                              release=release, options=options, method=args.method)
            shown.append(ShownSwing(label, result, plan))
            progress.step(lambda k, total: f"{args.prog}: {printable(label)} done ({k} of {total})")
    return shown


def _plan(args, club, robot, options, release, label: str):
    """The exact plan of ``club`` for --head-speed (--te its plateau; with --swinger, within its peak torque, as
    plan's); CliError when it cannot be planned."""
    from flexswing.planning.planner import PlanningError, plan

    if options.n_modes == 0:
        raise CliError("--head-speed with a rigid shaft: the planner needs a flexible shaft (its release is the "
                       "shaft's zero crossing)")
    try:
        return plan(club, args.head_speed, robot, te_s=plan_te_from_args(args), bounds=plan_bounds_from_args(args),
                    options=options, release=release)
    except PlanningError as exc:
        raise CliError(f"{printable(label)}: cannot plan {float(args.head_speed):g} m/s: {exc}") from None


def refuse_the_exact_engine(args: argparse.Namespace, command: str) -> None:
    """A picture draws the modal shaft (its shape from the modes, core.kinematics.frames_at): the exact
    engine's results keep no modal shape, so ``--shaft-model exact`` is one line (CliError) before any swing."""
    from flexswing.core.specs import ShaftModel

    if options_from_args(args).shaft_model is ShaftModel.EXACT:
        raise CliError(f"--shaft-model exact: {command} draws the modal shaft (its shape from the modes); the exact "
                       "engine keeps no modal shape: use --shaft-model stiffened or linear")


def describe_status(result) -> str:
    """A line for the picture when the swing did not end in an impact (empty when it did); the
    viewer's own (:func:`flexswing.study.viewer.status_line`, which the report's viewer uses too)."""
    from flexswing.study.viewer import status_line
    return status_line(result)


__all__ = ["ShownSwing", "add_swing_arguments", "swings_from_args", "refuse_the_exact_engine", "describe_status",
           "CLUBS_DEST"]
