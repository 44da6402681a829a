"""``telecam arms-bench``: the two-arm rig's figures (IK per tick, the scripted trials, the camera arm's reach)."""

from __future__ import annotations

import argparse
import json
import os

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``arms-bench`` subcommand."""
    bench = subparsers.add_parser("arms-bench", help="IK milliseconds per control tick; the camera arm's reach")
    bench.add_argument("--ticks", type=int, default=1000, help="control ticks per window (default 1000)")
    bench.add_argument("--repeats", type=int, default=3, help="windows; the best is reported (default 3)")
    bench.add_argument("--no-trials", action="store_true", help="skip the scripted pick-and-place on both rigs")
    bench.add_argument("--no-occlusion", action="store_true", help="skip the occlusion figures")
    bench.add_argument("--no-reach", action="store_true", help="skip the reach figures")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.set_defaults(func=_bench)


def _bench(args: argparse.Namespace) -> int:
    from telecam.sim.arms.bench import run_arms_bench

    result = run_arms_bench(
        args.ticks, args.repeats, trials=not args.no_trials, occlusion=not args.no_occlusion, reach=not args.no_reach
    )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    if args.json:
        print(json.dumps({**result.to_dict(), "cpus": os.cpu_count(), "load_average_1min": round(load, 2)}))
        return 0
    print(
        f"IK, both arms, one tick: {result.ik_ms_median:.3f} ms median, {result.ik_ms_p90:.3f} ms p90 "
        f"(best of {result.repeats} windows of {result.ticks}; {os.cpu_count()} CPUs, load {load:.2f})"
    )
    for t in result.trials:
        iou = "" if t.iou is None else f", IoU {t.iou:.3f}"
        print(
            f"scripted {t.rig:8s} {t.task:15s} {'success' if t.success else 'FAILED'}{iou}, "
            f"{t.seconds:.2f} s simulated, real-time factor {t.realtime_factor:.1f}"
        )
    for o in result.occlusion:
        views = ", ".join(f"({t:.0f}, {p:.0f})" for t, p in o.views)
        start = " ".join(f"{v:.2f}" for v in o.at_start)
        grasp = " ".join(f"{v:.2f}" for v in o.at_grasp)
        print(f"visible red cube {o.rig:8s} {o.task:15s} views {views}: start {start}; at the grasp {grasp}")
    for f in result.reach:
        by = ", ".join(f"r={r:.1f}: {v:.1%}" for r, v in zip(f.radii, f.by_radius, strict=True))
        print(f"reach {f.task:15s} {f.target:12s} {by}; any r: {f.any_radius:.1%} ({f.seconds:.2f} s)")
    return 0
