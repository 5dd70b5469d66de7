"""``flexswing plan``: the shoulder torque for a club at one or more commanded head speeds."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys

from flexswing.common.files import open_input
from flexswing.common.numerics import finite_or_none as _finite_or_none
from flexswing.core.torque import DEFAULT_TE_S
from flexswing.core.specs import SpecError
from flexswing.planning.objectives import OBJECTIVES
from flexswing.cli.common import (CliError, FLAG_FOR_FIELD, TORQUES, add_two_step_arguments, check_family_flags,
                                  describes_more, add_club_arguments, add_model_arguments, add_swinger_arguments,
                                  announce_compilation, check_output_path, club_choice_from_args, describe_choice,
                                  number_or_text, options_from_args, plan_bounds_from_args, plan_te_from_args,
                                  robot_from_args, swinger_from_args, swinger_line, two_step_bounds_from_args)


def parse_speeds(text: str) -> list[float]:
    """'35' -> [35.0]; 'START:STOP:STEP' -> START, START+STEP, ... up to STOP inclusive."""
    parts = str(text).split(":")
    if len(parts) == 1:
        return [number_or_text(parts[0])]
    if len(parts) != 3:
        raise CliError(f"--head-speed {text}: give one speed (35) or START:STOP:STEP (33:42:1), in m/s")
    try:
        start, stop, step = (float(x) for x in parts)
    except ValueError:
        raise CliError(f"--head-speed {text}: START, STOP and STEP must be numbers in m/s") from None
    if not (step > 0.0 and stop >= start and (stop - start) / step <= 1000):
        raise CliError(f"--head-speed {text}: need STEP > 0, STOP >= START and at most 1000 speeds")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return [round(start + k * step, 10) for k in range(count)]


def add_plan_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "plan", help="plan the shoulder torque for a club and a commanded head speed",
        description="Find the trapezoid shoulder torque (Tmax, Tu) that swings the club at the commanded head "
                    "speed with the impact posture theta_im = 3 pi/2: by the paper's method (fitted lines and five "
                    "trial swings, +/-3 %) or exactly (|e_hv| <= 0.05 %); or, with --torque two-step, a two-step "
                    "torque whose shape maximises the efficiency (or --objective min-peak-torque). The club's "
                    "calibration (~1 s) is done once per run and reused for every speed of a series.",
        allow_abbrev=False)
    p.add_argument("--head-speed", required=True, metavar="MPS",
                   help="commanded head speed Hvs [m/s], or a series START:STOP:STEP (e.g. 33:42:1)")
    add_swinger_arguments(p)
    add_club_arguments(p)
    g = p.add_argument_group("planner")
    g.add_argument("--method", choices=("paper", "exact"), default="exact",
                   help="the paper's lines-and-five-trials method, or the exact solver (default)")
    g.add_argument("--te", type=number_or_text, metavar="S",
                   help=f"torque plateau Te [s] (default {DEFAULT_TE_S:g}, or the --swinger's)")
    g.add_argument("--torque", choices=TORQUES, default="trapezoid",
                   help="the torque's family: trapezoid (Tmax and Tu fixed by the speed and the posture: the default) "
                        "or two-step (t1, t2, switch, tu: the conditions fix t1 and tu for each shape, t2/t1 and the "
                        "switch are chosen by --objective; it starts from the trapezoid's plan; docs/planning.md)")
    g.add_argument("--objective", choices=OBJECTIVES, default=None,
                   help="--torque two-step: what the shape optimises: 'efficiency' (the head's kinetic energy at "
                        "impact over the shoulder's work up to impact, maximised: the default) or 'min-peak-torque'")
    g.add_argument("--tmax-max", type=number_or_text, metavar="NM",
                   help="largest Tmax searched [N m] (default 500, or the --swinger's peak torque)")
    g.add_argument("--tu-min", type=number_or_text, metavar="S", help="shortest Tu searched [s] (default 0.04)")
    g.add_argument("--tu-max", type=number_or_text, metavar="S", help="longest Tu searched [s] (default 0.6)")
    g.add_argument("--trials", metavar="CSV",
                   help="correct the plan from trial swings on the robot: a CSV with the header "
                        "'tmax [N m],tu [s],head_speed [m/s],theta_im [rad]' (or tmax_nm,tu_s,head_speed_mps,"
                        "theta_im_rad), one row per trial in the order swung (just the "
                        "header: none yet); prints the next torque to try, or that the last trial met the command "
                        "(docs/plan-correction.md). One --head-speed only")
    add_two_step_arguments(p, names=("ramp_s",))
    add_model_arguments(p.add_argument_group("shaft model and integration"), rigid=False, cor=True)
    out = p.add_argument_group("output")
    out.add_argument("--json", action="store_true",
                     help="print one JSON object (a list of objects for a series) instead of the table")
    out.add_argument("--no-progress", action="store_true", help="no progress bar, even on a terminal")
    out.add_argument("--csv", metavar="PATH", help="write the planned swing's time histories to PATH as CSV "
                                                     "(one speed only)")
    out.add_argument("--out-json", metavar="PATH", help="write the planned swing's summary and the plan to PATH "
                                                          "as JSON (one speed only)")
    p.set_defaults(func=cmd_plan)
    return p


def _two_step_row(plan) -> str:
    v = plan.parameters
    return (f"{plan.commanded_speed_mps:8.2f} {plan.status:>8s} {v['t1_nm']:8.2f} {v['t2_nm']:8.2f} "
            f"{v['switch_s'] * 1e3:8.2f} {v['tu_s'] * 1e3:8.2f} {v['ramp_s'] * 1e3:6.2f} {plan.head_speed_mps:8.3f} "
            f"{plan.e_hv_percent:+8.3f} {plan.theta_im_rad:9.4f} {plan.swing.efficiency:10.4f} {plan.simulations:6d}")


TWO_STEP_HEADER = (f"{'Hvs':>8s} {'status':>8s} {'t1':>8s} {'t2':>8s} {'switch':>8s} {'tu':>8s} {'ramp':>6s} "
                   f"{'Hv':>8s} {'e_hv':>8s} {'theta_im':>9s} {'efficiency':>10s} {'swings':>6s}\n"
                   f"{'[m/s]':>8s} {'':>8s} {'[N m]':>8s} {'[N m]':>8s} {'[ms]':>8s} {'[ms]':>8s} {'[ms]':>6s} "
                   f"{'[m/s]':>8s} {'[%]':>8s} {'[rad]':>9s} {'':>10s} {'':>6s}")


def _optimisation_text(plan) -> str:
    """One line: the objective's value at the plan, at its start (t1 = t2) and the trapezoid plan's."""
    o = plan.optimisation
    unit = "" if o["objective"] == "efficiency" else " N m"
    trap = o["trapezoid"]
    trap_value = trap["efficiency"] if o["objective"] == "efficiency" else trap["peak_torque_nm"]
    return (f"{o['objective']}: {o['value']:.4g}{unit} at t2/t1 {o['t2_per_t1']:.3f}, switch at "
            f"{o['switch_fraction']:.3f} tu{' (at a bound of the search)' if o['at_bounds'] else ''}; "
            f"{o['start']['value']:.4g}{unit} with t1 = t2; the trapezoid plan (Tmax {trap['tmax_nm']:.2f} N m, "
            f"Tu {trap['tu_s'] * 1e3:.2f} ms, Te {trap['te_s'] * 1e3:g} ms): {trap_value:.4g}{unit}")


def _plan_row(plan) -> str:
    return (f"{plan.commanded_speed_mps:8.2f} {plan.method:>6s} {plan.status:>16s} {plan.tmax_nm:9.2f} "
            f"{plan.tu_s * 1e3:8.2f} {plan.te_s * 1e3:6.1f} {plan.head_speed_mps:8.3f} {plan.e_hv_percent:+8.3f} "
            f"{plan.theta_im_rad:9.4f} {plan.simulations:6d}")


PLAN_HEADER = (f"{'Hvs':>8s} {'method':>6s} {'status':>16s} {'Tmax':>9s} {'Tu':>8s} {'Te':>6s} {'Hv':>8s} "
               f"{'e_hv':>8s} {'theta_im':>9s} {'swings':>6s}\n"
               f"{'[m/s]':>8s} {'':>6s} {'':>16s} {'[N m]':>9s} {'[ms]':>8s} {'[ms]':>6s} {'[m/s]':>8s} "
               f"{'[%]':>8s} {'[rad]':>9s} {'':>6s}")


@contextlib.contextmanager
def calibration_progress(args: argparse.Namespace | None):
    """Within the block, a club's calibration (:func:`flexswing.planning.planner.calibrate`, the long part of
    one plan) shows a bar over its Tmax values on a terminal, else a line as it starts and as it ends;
    nothing with ``--no-progress``, with ``args`` None, or for a calibration already made (cached)."""
    from flexswing.common.progress import Progress, listening
    from flexswing.planning.planner import CALIBRATION_STAGE

    if args is None or args.no_progress:
        yield
        return
    shown: list = []

    def listen(stage: str, done: int, total: int) -> None:
        if stage != CALIBRATION_STAGE:
            return
        if done == 0:   # it starts: the total is known before the bar
            shown[:] = [Progress(True, total, desc="calibrating", unit="Tmax",
                                 intro=f"{args.prog}: calibrating the club: posture roots at {total} Tmax values")]
            return
        if shown:
            shown[0].step(f"{args.prog}: calibrated ({done} of {total} Tmax values)" if done == total else None)
            if done == total:
                shown.pop().close()

    try:
        with listening(listen):
            yield
    finally:
        for bar in shown:
            bar.close()


def cmd_plan(args: argparse.Namespace) -> int:
    from flexswing.planning.planner import PlanningError, plan
    from flexswing.simulator.describe import robot_club_text

    speeds = parse_speeds(args.head_speed)
    check_output_path("--csv", args.csv)
    check_output_path("--out-json", args.out_json)
    if (args.csv is not None or args.out_json is not None) and len(speeds) > 1:
        raise CliError("--csv and --out-json write one planned swing: give one --head-speed")
    robot = robot_from_args(args)
    choice = club_choice_from_args(args, robot)
    club = choice.club
    options = options_from_args(args)
    if options.n_modes == 0:
        raise CliError("--modes 0: the planner needs a flexible shaft (its release is the shaft's zero crossing)")
    bounds = plan_bounds_from_args(args)   # with --swinger: Tmax up to its peak torque
    te = plan_te_from_args(args)
    two_step = args.torque == "two-step"
    ramp = check_family_flags(args, allowed=("ramp_s",) if two_step else None).get("ramp_s")
    if args.objective is not None and not two_step:
        raise CliError(f"--objective {args.objective} goes with --torque two-step: the speed and the posture fix "
                       "the trapezoid's Tmax and Tu")
    if two_step:
        for flag, given in (("--method paper", args.method == "paper"), ("--trials", args.trials is not None),
                            ("--te", args.te is not None)):
            if given:
                raise CliError(f"{flag} is the trapezoid's: --torque two-step plans by the exact method from the "
                               "trapezoid's plan (Te default)")
        from flexswing.core.torque import TwoStepFamily
        from flexswing.planning.optimise import plan_optimised

        settings = two_step_bounds_from_args(args)   # with --swinger: t1 and t2 up to its peak torque
        family = TwoStepFamily(**settings, **({} if ramp is None else {"ramp_bounds_s": (ramp, ramp)}))
        objective = args.objective or "efficiency"

        def planner(club, speed, robot, method, te_s, bounds, options):
            return plan_optimised(club, speed, robot, family=family, objective=objective, te_s=te_s, bounds=bounds,
                                  options=options)
    else:
        planner = plan
    announce_compilation()
    if args.trials is not None:   # correct the plan from trial swings on the robot (flexswing.planning.adapt)
        from flexswing.planning.adapt import Trial, next_trial

        def read_trials(path: str) -> list:
            """The trials of a CSV file; a bad file is a CliError naming the file and the line."""
            import csv

            from flexswing.simulator.result import csv_column
            fields = ("tmax_nm", "tu_s", "head_speed_mps", "theta_im_rad")   # Trial's fields, its first four
            header = tuple(csv_column(f, u) for f, u in zip(fields, ("N m", "s", "m/s", "rad")))
            try:
                with open_input(path, lambda _, why: CliError(f"--trials {path}: {why}"), text=True) as f:
                    rows = [(n, r) for n, r in enumerate(csv.reader(f), 1) if any(c.strip() for c in r)]
            except (OSError, UnicodeDecodeError, csv.Error) as exc:
                raise CliError(f"--trials {path}: cannot read the file ({getattr(exc, 'strerror', None) or exc})") from None
            given = tuple(c.strip() for c in rows[0][1]) if rows else ()
            if given not in (header, fields):   # "name [unit]" as every CSV, or the SI names of old
                found = f"not {','.join(rows[0][1])!r}" if rows else "the file is empty"
                raise CliError(f"--trials {path}, line {rows[0][0] if rows else 1}: the header must be "
                               f"{','.join(header)} (or {','.join(fields)}; {found})")
            header, column_of = given, dict(zip(fields, given))   # errors name the file's own columns
            trials = []
            for line, row in rows[1:]:
                where = f"--trials {path}, line {line} (trial {len(trials) + 1})"
                if len(row) != len(header):
                    raise CliError(f"{where}: {len(row)} columns, expected {len(header)} ({','.join(header)})")
                values = []
                for name, cell in zip(header, row):
                    try:
                        values.append(float(cell))
                    except ValueError:
                        raise CliError(f"{where}: {name} = {cell.strip()!r} is not a number") from None
                    if not math.isfinite(values[-1]):
                        raise CliError(f"{where}: {name} = {cell.strip()!r} is not a finite number")
                try:
                    trials.append(Trial(*values))
                except SpecError as exc:   # in the file's words: its column (a Trial field's name)
                    column = column_of.get(exc.field_name.removeprefix("Trial."), exc.field_name)
                    raise CliError(f"{where}: {column} = {exc.value!r} is out of range: allowed {exc.allowed}") from None
            return trials

        if len(speeds) != 1:
            raise CliError("--trials corrects one plan: give one --head-speed, not a series")
        if args.method != "exact":
            raise CliError("--trials corrects the exact plan: drop --method paper")
        trials = read_trials(args.trials)
        try:
            with calibration_progress(args):
                advice = next_trial(club, speeds[0], trials, robot=robot, options=options, te_s=te, bounds=bounds)
        except ImportError as exc:
            print(f"{args.prog}: error: {exc}", file=sys.stderr)
            return 2
        except PlanningError as exc:
            print(f"{args.prog}: cannot plan: {exc}", file=sys.stderr)
            return 1
        if args.json:
            print(json.dumps(_finite_or_none(advice.summary()), indent=2))
            return 0
        mp = advice.model_plan
        line = swinger_line(args, robot, planned="trapezoid")
        if line is not None:
            print(line)
        print(f"club: {robot_club_text(club)}, "
              f"Ic {club.moment_of_inertia_kgm2:.4g} kg m^2; {options.shaft_model.value} shaft model")
        print(f"model plan for {mp.commanded_speed_mps:g} m/s: Tmax {mp.tmax_nm:.3f} N m, Tu {mp.tu_s * 1e3:.3f} ms, "
              f"Te {mp.te_s * 1e3:.1f} ms (the model: Hv {mp.head_speed_mps:.3f} m/s, theta_im {mp.theta_im_rad:.4f} rad)")
        print(f"trials ({len(advice.trials)}; tolerances: Hv {100 * advice.hv_tolerance:g} %, "
              f"theta_im {advice.theta_tolerance_rad:g} rad):")
        if advice.trials:
            print(f"{'#':>4s} {'Tmax':>9s} {'Tu':>9s} {'Hv':>8s} {'e_hv':>8s} {'theta_im':>9s} {'error':>9s} {'swings':>6s}\n"
                  f"{'':>4s} {'[N m]':>9s} {'[ms]':>9s} {'[m/s]':>8s} {'[%]':>8s} {'[rad]':>9s} {'[rad]':>9s}")
            for k, t in enumerate(advice.trials, 1):
                e_hv, e_th = t.errors(advice.commanded_speed_mps)
                print(f"{k:4d} {t.tmax_nm:9.3f} {t.tu_s * 1e3:9.3f} {t.head_speed_mps:8.3f} {100 * e_hv:+8.3f} "
                      f"{t.theta_im_rad:9.4f} {e_th:+9.4f} {t.swings:6d}")
        tq = advice.torque
        if advice.converged:
            print(f"converged: {advice.message}; keep Tmax {tq.tmax_nm:.3f} N m, Tu {tq.tu_s * 1e3:.3f} ms, "
                  f"Te {tq.te_s * 1e3:.1f} ms")
        else:
            print(f"next trial: Tmax {tq.tmax_nm:.3f} N m, Tu {tq.tu_s * 1e3:.3f} ms, Te {tq.te_s * 1e3:.1f} ms")
            print(f"  {advice.message}")
            print(f"  then add the row {tq.tmax_nm:.3f},{tq.tu_s:.6f},HV,THETA_IM to {args.trials}")
        return 0
    from flexswing.common.progress import Progress

    # Several speeds: a step each (the first calibrates the club); one speed: its calibration's steps.
    several = len(speeds) > 1
    plans, failures = [], []
    with Progress("none" if args.no_progress or not several else True, len(speeds), desc="planning", unit="speed",
                  intro=f"{args.prog}: planning {len(speeds)} speeds") as progress, \
            calibration_progress(args if not several else None):
        for speed in speeds:
            try:
                plans.append(planner(club, speed, robot, method=args.method, te_s=te, bounds=bounds, options=options))
            except ImportError as exc:
                print(f"{args.prog}: error: {exc}", file=sys.stderr)
                return 2
            except PlanningError as exc:
                if not several:
                    print(f"{args.prog}: cannot plan: {exc}", file=sys.stderr)
                    return 1
                failures.append((speed, str(exc)))
                plans.append(None)
            progress.step(lambda k, total, v=speed: f"{args.prog}: planned {v:g} m/s ({k} of {total})")
    written = _write_planned_swing(args, plans[0] if len(plans) == 1 else None, robot)
    if written is None:
        return 1
    swinger = swinger_from_args(args)
    if args.json:
        objs = []
        for speed, pl in zip(speeds, plans):
            objs.append(pl.summary() if pl is not None else
                        {"status": "error", "commanded_speed_mps": speed, "method": args.method,
                         "message": dict(failures)[speed]})
            if swinger is not None:
                objs[-1]["swinger"] = swinger.to_dict()
        print(json.dumps(_finite_or_none(objs[0] if len(objs) == 1 else objs), indent=2))
    else:
        line = swinger_line(args, robot, planned="two_step" if two_step else "trapezoid")
        if line is not None:
            print(line)
        if describes_more(choice):
            print(f"club: {describe_choice(choice)}")
        print(f"club: {robot_club_text(club)}, "
              f"Ic {club.moment_of_inertia_kgm2:.4g} kg m^2; {options.shaft_model.value} shaft model, "
              f"{options.n_modes} modes")
        print(TWO_STEP_HEADER if two_step else PLAN_HEADER)
        for speed, pl in zip(speeds, plans):
            if pl is not None:
                print(_two_step_row(pl) if two_step else _plan_row(pl))
            else:
                print(f"{speed:8.2f} {'error':>8s}  " + dict(failures)[speed] if two_step else
                      f"{speed:8.2f} {args.method:>6s} {'error':>16s}  " + dict(failures)[speed])
        if len(plans) == 1 and plans[0] is not None:
            print(plans[0].message)
        for speed, pl in zip(speeds, plans):
            if pl is not None and pl.optimisation is not None:
                print((f"{speed:g} m/s: " if several else "") + _optimisation_text(pl))
        for speed, pl in zip(speeds, plans):
            for w in (pl.swing.warnings if pl is not None else ()):
                print(f"warning ({speed:g} m/s): {w}")
        for line in written:
            print(line)
        done = [pl for pl in plans if pl is not None]
        if args.method == "paper" and done:
            cal = done[0].calibration
            print(f"paper's lines over {cal.fit_speed_range_mps[0]:g}-{cal.fit_speed_range_mps[1]:g} m/s: "
                  f"Tmax = {cal.tmax_line.slope:.3f} Hv {cal.tmax_line.intercept:+.2f} N m (R^2 {cal.tmax_line.r_squared:.4f}), "
                  f"Tu = {cal.tu_line.slope * 1e3:.3f} Hv {cal.tu_line.intercept * 1e3:+.1f} ms "
                  f"(R^2 {cal.tu_line.r_squared:.4f}), {cal.tmax_line.n_points} points")
    return 1 if failures else 0


def _write_planned_swing(args: argparse.Namespace, plan, robot) -> list[str] | None:
    """--csv / --out-json of ``plan``: the planned swing with its histories. None when a write failed."""
    if getattr(args, "csv", None) is None and getattr(args, "out_json", None) is None:
        return []
    if plan is None:
        return []
    from flexswing.simulator.swing import simulate

    swing = plan.swing
    if swing.method != "exact" and swing.stored_histories is None and swing.history_source is None:
        swing = simulate(club=swing.club, torque=plan.torque, robot=robot, release=swing.release,
                         options=swing.options)   # the planner keeps events only: the same swing, with histories
    written = []
    try:
        if args.csv is not None:
            swing.to_csv(args.csv)
            written.append(f"histories of the planned swing written to {args.csv}")
        if args.out_json is not None:
            data = {"plan": plan.summary(), "swing": swing.summary()}
            swinger = swinger_from_args(args)
            if swinger is not None:
                data["swinger"] = swinger.to_dict()
            from flexswing.common.files import atomic_write
            atomic_write(args.out_json, json.dumps(_finite_or_none(data), indent=2, allow_nan=False) + "\n")
            written.append(f"plan and swing written to {args.out_json}")
    except OSError as exc:
        print(f"{args.prog}: error: cannot write output: {exc}", file=sys.stderr)
        return None
    return written


FLAG_FOR_FIELD.update({
    "TwoStepFamily.ramp_bounds_s[0]": ("--ramp", "ramp"),
    "TwoStepFamily.ramp_bounds_s[1]": ("--ramp", "ramp"),
    "objective": ("--objective", "objective"),
})
