"""``telecam sim-bench`` and ``telecam sim-demo``: the simulated workplace from the command line."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from telecam.errors import ConfigError

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sim-*`` subcommands."""
    bench = subparsers.add_parser("sim-bench", help="render fps at 1280x720 and physics real-time factor")
    bench.add_argument("--task", default="top-place", help="pick, top-place, side-place or top-side-place")
    bench.add_argument("--width", type=int, default=1280, help="frame width, pixels (default 1280)")
    bench.add_argument("--height", type=int, default=720, help="frame height, pixels (default 720)")
    bench.add_argument("--frames", type=int, default=300, help="frames of the render-rate test (default 300)")
    bench.add_argument("--seconds", type=float, default=10.0, help="simulated seconds of each session (default 10)")
    bench.add_argument("--fps", type=float, default=30.0, help="video frames per simulated second (default 30)")
    bench.add_argument(
        "--repeats", type=int, default=3, help="windows of each measure; the best is reported (default 3)"
    )
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.set_defaults(func=_bench)

    demo = subparsers.add_parser("sim-demo", help="a scripted pick-and-place in one task; prints its measures")
    demo.add_argument("--task", default="top-place", help="pick, top-place, side-place or top-side-place")
    demo.add_argument("--seed", type=int, default=None, help="seed of a random layout (with --randomize)")
    demo.add_argument("--randomize", action="store_true", help="place the cubes at random (Study 2)")
    demo.add_argument("--offset", type=float, default=0.0, help="place this far (m) off the target, along its x")
    demo.add_argument("--frame", type=Path, default=None, help="write the final frame here (JPEG)")
    demo.add_argument("--records", type=Path, default=None, help="write the attempts here (telecam-sequence JSONL)")
    demo.add_argument("--json", action="store_true", help="print one JSON object")
    demo.set_defaults(func=_demo)


def _bench(args: argparse.Namespace) -> int:
    from telecam.sim.bench import run_bench

    result = run_bench(
        args.task,
        width=args.width,
        height=args.height,
        frames=args.frames,
        seconds=args.seconds,
        video_fps=args.fps,
        repeats=args.repeats,
    )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    out = {**result.to_dict(), "cpus": os.cpu_count(), "load_average_1min": round(load, 2)}
    if args.json:
        print(json.dumps(out))
        return 0
    best = f"best of {result.repeats}"
    print(
        f"render {result.width}x{result.height}: {result.render_fps:.1f} frames/s "
        f"({best} windows of {result.frames} frames; median {result.render_fps_median:.1f})"
    )
    print(
        f"physics while rendering {result.video_fps:g} frames per simulated s: "
        f"{result.realtime_factor_rendering:.2f}x real time "
        f"({best} sessions of {result.sim_seconds:g} s; median {result.realtime_factor_rendering_median:.2f})"
    )
    print(f"physics alone: {result.realtime_factor_physics:.1f}x real time")
    print(
        f"physics under a live video of {result.streamed_fps:.1f} frames per wall-clock s: "
        f"{result.realtime_factor_streaming:.1f}x real time"
    )
    print(f"({out['cpus']} CPUs, 1-minute load average {out['load_average_1min']})")
    return 0


def _demo(args: argparse.Namespace) -> int:
    from telecam.data import write_sequences
    from telecam.sim.scripted import pick_and_place
    from telecam.sim.workplace import Workplace

    if args.seed is not None and not args.randomize:
        raise ConfigError("sim-demo: --seed needs --randomize (the fixed layouts take no seed)")
    with Workplace(args.task) as wp:
        wp.reset(args.seed, randomize=args.randomize)
        trial = pick_and_place(wp, (args.offset, 0.0))
        if args.frame is not None:
            import simplejpeg

            args.frame.parent.mkdir(parents=True, exist_ok=True)
            args.frame.write_bytes(simplejpeg.encode_jpeg(wp.render(), quality=90))
        if args.records is not None:
            records = [wp.record_attempt(a, f"sim-demo-{args.task}-{i}") for i, a in enumerate(wp.attempts)]
            write_sequences(args.records, records)
    out = {**trial.__dict__, "manipulation_time": trial.manipulation_time}
    if args.json:
        print(json.dumps(out))
    else:
        iou = "-" if trial.iou is None else f"{trial.iou:.3f}"
        print(
            f"{trial.task}: success={trial.success} pick={trial.pick_success} iou={iou} "
            f"task={trial.task_time:.2f}s camera={trial.camera_time:.2f}s manipulation={trial.manipulation_time:.2f}s"
        )
    return 0
