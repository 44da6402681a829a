"""Demonstrations for other tools: telecam-sequence v1 records as a LeRobot v3.0 dataset."""

from telecam.export.episode import ACTION_NAMES, STATE_NAMES, TASK_TEXT, EpisodeFrames, episode_frames
from telecam.export.lerobot import CODEBASE_VERSION, ExportSummary, export_lerobot
from telecam.export.source import load_records

__all__ = [
    "ACTION_NAMES",
    "CODEBASE_VERSION",
    "STATE_NAMES",
    "TASK_TEXT",
    "EpisodeFrames",
    "ExportSummary",
    "episode_frames",
    "export_lerobot",
    "load_records",
]
