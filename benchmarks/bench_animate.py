"""Time to animate a 0.5 s swing at 60 fps in slow motion x20 (some 600 frames), to GIF and to MP4.

    python benchmarks/bench_animate.py [--clubs N] [--keep DIR] [--json PATH]

The swing: the paper's club with --tmax 70 (the rest the base case), impact at 502 ms: 604
frames. Each writer's time is the whole animation as `flexswing animate` makes it, the scene
(every frame's geometry, the figure) built anew, then every frame rendered and encoded; the
swing itself (milliseconds) is run beforehand. ``--clubs 2`` overlays a second club (EI 200 N
m^2, the same torque). MP4 is skipped without ffmpeg. Target: each under 60 s.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import flexswing as fs
from flexswing import animation
from flexswing.core.kinematics import drawn_end_s

TARGET_S = 60.0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clubs", type=int, choices=(1, 2), default=1, help="clubs overlaid (default 1)")
    parser.add_argument("--keep", metavar="DIR", help="write the animations into DIR (default: a temporary folder)")
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)

    torque = fs.TrapezoidTorque(tmax_nm=70.0)
    clubs = [("EI 80", fs.Club()), ("EI 200", fs.Club(shaft_ei_nm2=200.0))][:args.clubs]
    swings = [(label, fs.simulate(club=club, torque=torque)) for label, club in clubs]
    end = max(drawn_end_s(r) for _, r in swings)
    fps, slow = animation.DEFAULT_FPS, animation.DEFAULT_SLOW_MOTION
    times = animation.frame_times(end, fps, slow)
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench_animate_"))
    folder.mkdir(parents=True, exist_ok=True)
    suffixes = [".gif"] + ([".mp4"] if animation.ffmpeg_available() else [])
    figures = {"frames": len(times), "swing_s": end, "clubs": args.clubs}
    print(f"{len(times)} frames: {end * 1e3:.0f} ms of swing at {fps:g} fps x{slow:g} slow motion, "
          f"{args.clubs} club{'s' if args.clubs > 1 else ''}")
    ok = True
    for suffix in suffixes:
        t0 = time.perf_counter()
        scene = animation.SwingScene(swings, times, slow_motion=slow)
        built = time.perf_counter() - t0
        info = animation.write_animation(scene, folder / f"swing{suffix}", fps)
        total = time.perf_counter() - t0
        figures[suffix[1:]] = {"scene_s": built, "total_s": total, "bytes": info["bytes"],
                               "width_px": info["width_px"], "height_px": info["height_px"]}
        verdict = "PASS" if total < TARGET_S else "MISS"
        ok &= total < TARGET_S
        print(f"{verdict}: {suffix[1:].upper()} {total:5.1f} s (scene {built:.1f} s), {info['bytes'] / 1e6:.2f} MB, "
              f"{info['width_px']}x{info['height_px']} px, {info['writer']} (target < {TARGET_S:g} s)")
    if ".mp4" not in suffixes:
        print("MP4 skipped: no ffmpeg (Debian: apt-get install ffmpeg)")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n", encoding="utf-8")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
