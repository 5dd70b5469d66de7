"""``flexswing animate``: one or more clubs' swings as an MP4 or a GIF (:mod:`flexswing.animation`).

The swings are :func:`flexswing.cli.swings.swings_from_args`'s (simulate's flags, ``--club``
repeatable, or a plan for ``--head-speed``); every flag of the animation is checked, and the
writer found, before any swing runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from flexswing.cli.common import CliError, check_output_path, number_or_text
from flexswing.cli.swings import add_swing_arguments

FFMPEG_MISSING = "MP4 needs ffmpeg (Debian: apt-get install ffmpeg)"


def add_animate_parser(subparsers) -> argparse.ArgumentParser:
    from flexswing import animation   # its limits and defaults (numpy and the plot's colours; matplotlib later)

    p = subparsers.add_parser(
        "animate", help="draw swings as an MP4 or GIF animation (arm, grip, bent shaft, head path)",
        description="Animate the swing of one club or several (--club repeated): the arm, the grip part, the shaft "
                    "bent as the model bends it at each frame (its real shape unless --exaggerate), the head and "
                    "its path so far, with the time and each club's head speed; release and impact are marked "
                    "when reached. Frames are 1/(fps x slow-motion) s of swing apart, from 0 to the impact (to the "
                    "run's end, the status written on the frames, when there is none). MP4 is written by "
                    "matplotlib's ffmpeg writer and needs ffmpeg; GIF by Pillow. Swing flags as in 'flexswing "
                    "simulate', or --head-speed for a plan as in 'flexswing plan'.", allow_abbrev=False)
    add_swing_arguments(p)
    g = p.add_argument_group("animation")
    g.add_argument("--out", metavar="PATH", help="the animation to write: NAME.mp4 (ffmpeg) or NAME.gif (Pillow)")
    g.add_argument("--fps", type=number_or_text, default=animation.DEFAULT_FPS, metavar="N",
                   help=f"frames per second of the video (default {animation.DEFAULT_FPS:g}; at most "
                        f"{animation.MAX_FPS:g}; a GIF's delays are "
                        "in 1/100 s, so it plays at 100/round(100/N), at most 50 fps)")
    g.add_argument("--slow-motion", type=number_or_text, default=animation.DEFAULT_SLOW_MOTION, metavar="X",
                   help="slow-motion factor: a second of video shows 1/X s of swing (default "
                        f"{animation.DEFAULT_SLOW_MOTION:g})")
    g.add_argument("--exaggerate", type=number_or_text, default=1.0, metavar="K",
                   help="draw the shaft's deflection K times larger, said on every frame (default 1: its real "
                        f"shape, to scale; at most {animation.MAX_EXAGGERATION:g})")
    g.add_argument("--layout", choices=("overlay", "side-by-side"), default="overlay",
                   help="several clubs from one shoulder in their colours (default) or one panel each, same scale")
    g.add_argument("--fallback-gif", action="store_true",
                   help="with --out NAME.mp4 and no ffmpeg, write NAME.gif instead (said on stderr) rather than stop")
    g.add_argument("--still", metavar="PATH",
                   help="also write one frame as a picture (.png or .svg): the last (the impact), or --still-at's")
    g.add_argument("--still-at", type=number_or_text, metavar="MS",
                   help="the still is the frame nearest this swing time [ms] (default: the last frame)")
    p.set_defaults(func=cmd_animate)
    return p


def _writer_path(args) -> Path | None:
    """The file the animation goes to, its writer available: one line and exit 2 otherwise."""
    from flexswing.animation import WRITERS, ffmpeg_available

    if args.out is None:
        if args.still is None:
            raise CliError("give --out NAME.mp4 or NAME.gif (or --still NAME.png for the last frame alone)")
        return None
    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in WRITERS:
        raise CliError(f"--out {args.out}: an animation is NAME.mp4 (ffmpeg) or NAME.gif (Pillow), not "
                       f"{suffix or 'a name without an extension'!r}")
    check_output_path("--out", args.out)
    if suffix == ".mp4" and not ffmpeg_available():
        if not args.fallback_gif:
            raise CliError(f"{FFMPEG_MISSING}; or give --out {out.with_suffix('.gif')} (or --fallback-gif)")
        out = out.with_suffix(".gif")
        print(f"{args.prog}: {FFMPEG_MISSING}, not found: writing {out} instead (Pillow GIF writer)", file=sys.stderr)
    return out


def cmd_animate(args: argparse.Namespace) -> int:
    from flexswing import animation
    from flexswing.cli.swings import describe_status, refuse_the_exact_engine, swings_from_args
    from flexswing.common.errors import check_number
    from flexswing.core.kinematics import drawn_end_s
    from flexswing.common.files import printable
    from flexswing.common.progress import Progress

    fps = check_number("--fps", args.fps, 0.0, animation.MAX_FPS, low_open=True, unit="frames per second")
    slow = check_number("--slow-motion", args.slow_motion, 0.0, low_open=True, unit="(x swing time)")
    exaggerate = check_number("--exaggerate", args.exaggerate, 1.0, animation.MAX_EXAGGERATION,
                              unit="(x the deflection)")
    if args.still is not None:
        check_output_path("--still", args.still)
        if Path(args.still).suffix.lower() not in (".png", ".svg"):
            raise CliError(f"--still {args.still}: a still is NAME.png or NAME.svg")
    if args.still_at is not None:
        if args.still is None:
            raise CliError("--still-at picks the frame of --still: give --still NAME.png too")
        check_number("--still-at", args.still_at, 0.0, unit="ms")
    refuse_the_exact_engine(args, "animate")
    out = _writer_path(args)

    shown = swings_from_args(args)
    end = max(drawn_end_s(s.result) for s in shown)
    n_frames = animation.frame_count(end, fps, slow)
    gif = out is not None and out.suffix.lower() == ".gif"
    limit = animation.MAX_GIF_FRAMES if gif else animation.MAX_FRAMES
    if n_frames > limit:   # (a still alone builds every frame's geometry too: the same limit as an MP4)
        raise CliError(f"{n_frames} frames ({end * 1e3:.0f} ms of swing at --fps {fps:g} x --slow-motion {slow:g}) "
                       f"is more than the {limit} a{' GIF' if gif else 'n animation'} takes: lower --slow-motion "
                       "or --fps" + (" (or write an MP4)" if gif else ""))
    statuses = [describe_status(s.result) for s in shown]
    for s, line in zip(shown, statuses):
        if line:
            print(f"{args.prog}: {printable(s.label)}: {line}; animated as far as it went", file=sys.stderr)
    scene = animation.SwingScene([(s.label, s.result) for s in shown], animation.frame_times(end, fps, slow),
                                 status_lines=statuses, layout=args.layout, exaggerate=exaggerate, slow_motion=slow)
    try:
        if args.still is not None:
            k = len(scene) - 1 if args.still_at is None else scene.frame_nearest(float(args.still_at) * 1e-3)
            scene.save_frame(k, args.still)
            print(f"wrote {printable(args.still)} (the frame at t = {scene.times_s[k] * 1e3:.1f} ms)")
        if out is None:
            return 0
        every = max(1, len(scene) // 10)   # lines mode: a line per tenth, not per frame
        with Progress("none" if args.no_progress else True, len(scene), desc="render", unit="frame",
                      intro=f"{args.prog}: rendering {len(scene)} frames to {printable(str(out))}") as progress:
            def on_frame(k: int) -> None:
                last = k + 1 == len(scene)
                progress.step(f"{args.prog}: frame {k + 1} of {len(scene)}" if (k + 1) % every == 0 or last else None)

            info = animation.write_animation(scene, out, fps, on_frame)
    except OSError as exc:
        print(f"{args.prog}: error: cannot write {printable(str(exc.filename or out))}: "
              f"{printable(exc.strerror or str(exc))}", file=sys.stderr)
        return 1
    played = (f"{info['fps']:.3g} fps" if info["fps"] == fps
              else f"{info['fps']:.3g} fps, GIF delays in 1/100 s, so slow motion x{slow * fps / info['fps']:.3g}")
    print(f"wrote {printable(str(info['path']))} ({info['frames']} frames, {info['width_px']}x{info['height_px']} px, "
          f"{info['frames'] / info['fps']:.1f} s at {played}; {info['writer']}, {info['bytes'] / 1e6:.2f} MB)")
    return 0
