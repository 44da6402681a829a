"""``telecam export-lerobot``: a station database or a JSONL file as a LeRobot v3.0 dataset."""

from __future__ import annotations

import argparse
from typing import Any

from telecam.errors import DataError

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add the ``export-lerobot`` subcommand."""
    p = sub.add_parser(
        "export-lerobot",
        help="write a station database's (or a JSONL file's) records as a LeRobot v3.0 dataset",
        description="One episode per record: observation.state (the gripper's pose and opening, the camera's "
        "position and viewpoint), action (the camera's next position, who moved it, the final action), the task "
        "as text; meta/info.json, meta/stats.json, meta/tasks.parquet, meta/episodes, data parquet files. "
        "With observation.images.operator when every record has the operator's recorded video "
        "(telecam serve records it beside the database). See docs/export.md.",
    )
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--db", metavar="FILE", help="a station database (telecam serve --db)")
    src.add_argument("--data", metavar="FILE.jsonl", help="telecam-sequence v1 records")
    p.add_argument("--out", required=True, metavar="DIR", help="the new dataset folder (must not exist)")
    p.add_argument("--fps", type=int, help="frames per second info.json declares (default: the records' median rate)")
    p.add_argument("--robot-type", default="telecam", help="info.json's robot_type (default telecam)")
    p.add_argument("--skip-invalid", action="store_true", help="skip bad JSONL records instead of stopping")
    p.set_defaults(func=cmd_export_lerobot)


def cmd_export_lerobot(args: argparse.Namespace) -> int:
    from pathlib import Path

    from telecam.export import export_lerobot, load_records

    source = args.db or args.data
    if args.db and args.skip_invalid:
        raise DataError("--skip-invalid applies to --data only (a database's records were validated when stored)")
    seqs = load_records(source, skip_invalid=args.skip_invalid)
    summary = export_lerobot(seqs, args.out, robot_type=args.robot_type, fps=args.fps, videos=Path(source).parent)
    print(f"wrote {summary.episodes} episodes ({summary.frames} frames, {summary.fps} frames/s, "
          f"{summary.tasks} tasks, {summary.video_note}) from {source} to {summary.out} (LeRobot v3.0)")  # fmt: skip
    return 0
