"""``telecam camera-bench``: the planner's and the modes' measured figures (see docs/camera.md)."""

from __future__ import annotations

import argparse
import json
from typing import Any

from telecam.errors import ConfigError

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add ``camera-bench`` to the ``telecam`` command."""
    p = subparsers.add_parser(
        "camera-bench",
        help="measure the camera path planner (60 deg move time, speed limit, region, re-plans)",
        description="Measure the camera path planner over random pairs of feasible views, for each time profile.",
    )
    p.add_argument("--pairs", type=int, default=300, help="random view pairs per profile (default 300)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random pairs (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.set_defaults(func=_bench)


def _bench(args: argparse.Namespace) -> int:
    from telecam.camera.bench import run_bench

    if args.pairs < 1:
        raise ConfigError(f"--pairs must be >= 1, got {args.pairs}")
    result = run_bench(pairs=args.pairs, seed=args.seed)
    if args.json:
        print(json.dumps(result))
        return 0
    s = result["settings"]
    print(f"camera planner: top speed {s['max_speed_deg_s']:g} deg/s, top accel {s['max_accel_deg_s2']:g} deg/s^2")
    for key, value in result.items():
        if key.startswith("manual_"):
            print(f"  {key}: {value}")
    for name, figures in result["profiles"].items():
        default = " (default)" if name == s["default_profile"] else ""
        print(f"profile {name}{default}, {s['pairs']} random pairs (seed {s['seed']}):")
        for key, value in figures.items():
            print(f"  {key}: {value:.6g}")
    return 0
