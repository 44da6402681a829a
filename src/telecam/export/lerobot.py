"""Records as a LeRobot v3.0 dataset, laid out as ``lerobot`` 0.4.x's writer lays it out.

``lerobot`` pins torch below this project's, so the layout is written here with ``pyarrow``
(read from ``lerobot/datasets/lerobot_dataset.py`` and ``utils.py`` of v0.4.4)::

    OUT/meta/info.json                                codebase_version v3.0, fps, features, totals
    OUT/meta/stats.json                               the dataset's feature statistics
    OUT/meta/tasks.parquet                            the task texts (the index) and task_index
    OUT/meta/episodes/chunk-000/file-000.parquet      one row per episode: its tasks, length,
                                                      data file and index range, stats/*
    OUT/data/chunk-000/file-000.parquet               one row per frame

    OUT/videos/observation.images.operator/chunk-000/file-000.mp4   the operator's video (below)

One episode per record. Where every record has the operator's recorded video (``videos``: the
folder its ``meta["video"]`` paths start from, the database's), the episode has a frame per video
frame and ``observation.images.operator`` (:mod:`telecam.export.video`); otherwise one frame per
trajectory row (:mod:`telecam.export.episode`) and no video (``info.json``'s ``video_path`` null,
as LeRobot writes a dataset without cameras). Each episode row also keeps ``telecam/record_id``
and ``telecam/success``, which LeRobot's loader carries along.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from telecam.data.record import ControlSequence
from telecam.data.video import RecordedVideo, recorded_video
from telecam.errors import ConfigError, DataError
from telecam.export.episode import STATE_NAMES, EpisodeFrames, action_names, episode_frames, frame_rate
from telecam.export.stats import aggregate_stats, feature_stats, to_json
from telecam.export.video import IMAGE_KEY, VIDEO_PATH, VideoFiles, channel_first, image_feature, video_episode

__all__ = ["CODEBASE_VERSION", "ExportSummary", "export_lerobot", "features"]

CODEBASE_VERSION = "v3.0"
CHUNKS_SIZE = 1000
"""Files per chunk folder (LeRobot's ``DEFAULT_CHUNK_SIZE``)."""
DATA_FILE_MB = 100
"""A data file is closed once it holds this many megabytes (``DEFAULT_DATA_FILE_SIZE_IN_MB``)."""
VIDEO_FILE_MB = 200
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
DEFAULT_FEATURES: dict[str, dict[str, Any]] = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}


def features(video: bool = False) -> dict[str, dict[str, Any]]:
    """The dataset's features as ``info.json`` lists them (the telecam ones, then LeRobot's own);
    ``video``: an export with the operator's video, whose ``action`` adds the operator's commands.

    >>> list(features())[:2], features()["observation.state"]["shape"], features(video=True)["action"]["shape"]
    (['observation.state', 'action'], [14], [11])
    """
    names = action_names(video)
    own: dict[str, dict[str, Any]] = {
        "observation.state": {"dtype": "float32", "shape": [len(STATE_NAMES)], "names": list(STATE_NAMES)},
        "action": {"dtype": "float32", "shape": [len(names)], "names": list(names)},
        "next.done": {"dtype": "bool", "shape": [1], "names": None},
        "next.success": {"dtype": "bool", "shape": [1], "names": None},
    }
    return {**own, **DEFAULT_FEATURES}


@dataclass(frozen=True)
class ExportSummary:
    """What :func:`export_lerobot` wrote: the folder, episodes, frames, frames per second, tasks;
    ``videos``: the records whose recorded video it holds, ``without_video`` those that had none."""

    out: Path
    episodes: int
    frames: int
    fps: int
    tasks: int
    videos: int = 0
    without_video: int = 0

    @property
    def video_note(self) -> str:
        """What became of the operator's video, in a few words.

        >>> ExportSummary(Path("d"), 3, 30, 30, 1, 0, 1).video_note
        'no video: 1 of 3 records have none'
        """
        if self.videos:
            return f"the operator's video of all {self.videos}"
        if 0 < self.without_video < self.episodes:
            return f"no video: {self.without_video} of {self.episodes} records have none"
        return "no video"


def _hf_features(feats: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The ``datasets`` features (schema metadata ``huggingface``) of the data files."""
    out: dict[str, Any] = {}
    for key, ft in feats.items():
        value = {"dtype": ft["dtype"], "_type": "Value"}
        out[key] = value if ft["shape"] == [1] else {"feature": value, "length": ft["shape"][0], "_type": "List"}
    return out


def _arrow_schema(feats: dict[str, dict[str, Any]]) -> Any:
    import pyarrow as pa

    types = {"float32": pa.float32(), "int64": pa.int64(), "bool": pa.bool_()}
    fields = [
        pa.field(k, types[ft["dtype"]] if ft["shape"] == [1] else pa.list_(types[ft["dtype"]], ft["shape"][0]))
        for k, ft in feats.items()
    ]
    meta = {"huggingface": json.dumps({"info": {"features": _hf_features(feats)}})}
    return pa.schema(fields, metadata=meta)


def _frame_table(ep: EpisodeFrames, episode_index: int, start: int, task_index: int, schema: Any) -> Any:
    import pyarrow as pa

    n = len(ep)
    columns = {
        "observation.state": pa.FixedSizeListArray.from_arrays(pa.array(ep.state.ravel()), ep.state.shape[1]),
        "action": pa.FixedSizeListArray.from_arrays(pa.array(ep.action.ravel()), ep.action.shape[1]),
        "next.done": pa.array(ep.done),
        "next.success": pa.array(ep.success),
        "timestamp": pa.array(ep.timestamp),
        "frame_index": pa.array(np.arange(n, dtype=np.int64)),
        "episode_index": pa.array(np.full(n, episode_index, dtype=np.int64)),
        "index": pa.array(np.arange(start, start + n, dtype=np.int64)),
        "task_index": pa.array(np.full(n, task_index, dtype=np.int64)),
    }
    return pa.Table.from_arrays([columns[f.name] for f in schema], schema=schema)


def _episode_stats(table: Any) -> dict[str, dict[str, np.ndarray]]:
    import pyarrow as pa

    out = {}
    for name in table.column_names:
        column = table.column(name).combine_chunks()
        if pa.types.is_fixed_size_list(column.type):
            values = column.flatten().to_numpy(zero_copy_only=False).reshape(len(column), -1)
        else:
            values = column.to_numpy(zero_copy_only=False)
        out[name] = feature_stats(values)
    return out


def _next_file(chunk: int, file: int) -> tuple[int, int]:
    return (chunk + 1, 0) if file == CHUNKS_SIZE - 1 else (chunk, file + 1)


def export_lerobot(
    sequences: Sequence[ControlSequence],
    out: str | Path,
    *,
    robot_type: str = "telecam",
    fps: int | None = None,
    videos: str | Path | None = None,
) -> ExportSummary:
    """Write ``sequences`` (one episode each, in order) to the new folder ``out`` as a LeRobot
    v3.0 dataset; ``fps`` defaults to the records' median rate (:func:`frame_rate`), or with
    video to the recording's. ``videos``: the folder the records' video paths start from (the
    database's; ``None``: no video). With video only when every record has one.

    The folder is written beside ``out`` and moved there at the end, so a failed export leaves
    nothing half-written; an existing ``out`` is refused (LeRobot refuses one too).
    """
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(out)
    seqs = list(sequences)
    if not seqs:
        raise DataError("no records to export")
    if out.exists():
        raise ConfigError(f"{out}: already exists; give a new folder for the LeRobot dataset")
    found = [recorded_video(s, videos) if videos is not None else None for s in seqs]
    clips = [v for v in found if v is not None] if all(v is not None for v in found) else []
    rate = (round(clips[0].ref.fps) if clips else frame_rate(seqs)) if fps is None else int(fps)
    if rate < 1:
        raise ConfigError(f"fps must be >= 1, got {fps}")
    schema = _arrow_schema(features(video=bool(clips)))  # the data files' columns: a video is not one
    feats = features(video=bool(clips))
    if clips:
        feats = {IMAGE_KEY: image_feature(clips[0].ref.width, clips[0].ref.height, rate), **feats}
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        tasks: dict[str, int] = {}
        rows: list[dict[str, Any]] = []
        all_stats = []
        chunk, file, file_bytes, total = 0, 0, 0, 0
        writer: Any = None
        films = VideoFiles(tmp, clips[0].ref.width, clips[0].ref.height, rate, _next_file) if clips else None
        for i, seq in enumerate(seqs):
            clip: RecordedVideo | None = clips[i] if clips else None
            ep = video_episode(seq, clip, rate) if clip is not None else episode_frames(seq)
            task_index = tasks.setdefault(ep.task, len(tasks))
            table = _frame_table(ep, i, total, task_index, schema)
            if writer is not None and file_bytes + table.nbytes >= DATA_FILE_MB * 2**20:
                writer.close()
                writer, file_bytes = None, 0
                chunk, file = _next_file(chunk, file)
            if writer is None:
                path = tmp / DATA_PATH.format(chunk_index=chunk, file_index=file)
                path.parent.mkdir(parents=True, exist_ok=True)
                writer = pq.ParquetWriter(path, schema=schema, compression="snappy", use_dictionary=True)
            writer.write_table(table)
            file_bytes += table.nbytes
            stats = _episode_stats(table)
            shots: dict[str, Any] = {}
            if films is not None and clip is not None:
                shots, stats[IMAGE_KEY] = films.add(seq, clip)
            all_stats.append(stats)
            row: dict[str, Any] = {
                "episode_index": i, "tasks": [ep.task], "length": len(ep), "data/chunk_index": chunk,
                "data/file_index": file, "dataset_from_index": total, "dataset_to_index": total + len(ep),
            }  # fmt: skip
            row.update(shots)
            for key, s in stats.items():
                for name, value in (channel_first(s) if key == IMAGE_KEY else s).items():
                    row[f"stats/{key}/{name}"] = value.tolist()
            row.update({"meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0,
                        "telecam/record_id": seq.id, "telecam/success": bool(seq.success)})  # fmt: skip
            rows.append(row)
            total += len(ep)
        if writer is not None:
            writer.close()
        if films is not None:
            films.close()
        episodes = pa.Table.from_pydict({k: [r[k] for r in rows] for k in rows[0]})
        path = tmp / EPISODES_PATH.format(chunk_index=0, file_index=0)
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(episodes, path, compression="snappy", use_dictionary=True)
        pd.DataFrame({"task_index": list(tasks.values())}, index=list(tasks)).to_parquet(tmp / "meta/tasks.parquet")
        info = {
            "codebase_version": CODEBASE_VERSION, "robot_type": robot_type, "total_episodes": len(seqs),
            "total_frames": total, "total_tasks": len(tasks), "chunks_size": CHUNKS_SIZE,
            "data_files_size_in_mb": DATA_FILE_MB, "video_files_size_in_mb": VIDEO_FILE_MB, "fps": rate,
            "splits": {"train": f"0:{len(seqs)}"}, "data_path": DATA_PATH,
            "video_path": VIDEO_PATH if clips else None, "features": feats,
        }  # fmt: skip
        _write_json(info, tmp / "meta/info.json")
        totals = aggregate_stats(all_stats)
        if clips:
            totals[IMAGE_KEY] = channel_first(totals[IMAGE_KEY])
        _write_json(to_json(totals), tmp / "meta/stats.json")
        tmp.replace(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ExportSummary(out, len(seqs), total, rate, len(tasks), len(clips), found.count(None))


def _write_json(data: dict[str, Any], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", encoding="utf-8") as f:
        json.dump(data, f, indent=4, ensure_ascii=False)
