"""The operator's recorded video of an attempt: where it lies, what a record's ``meta`` says of it.

The station (:mod:`telecam.station.video`) keeps, for every recorded attempt, two files in the
folder beside its database (:func:`videos_folder`, ``DB.videos/``):

- ``ID.mkv``: the frames the operator saw, the stream's own JPEGs as they were sent (Matroska,
  codec MJPEG, not re-encoded), each frame's presentation time in milliseconds from the first;
- ``ID.frames.json``: one row per frame (a :class:`FrameTable`): its time ``t`` (simulated
  seconds from the view request, the record's own clock, negative before it; two frames rendered
  between two physics steps share it), ``wall_ms`` (the
  Unix milliseconds stamped on the frame the page got), the gripper's pose ``[x, y, z, qw, qx,
  qy, qz, opening]`` (metres), the camera's position ``[x, y, z]`` (metres, world), the
  operator's commands ``[move right, up, back, yaw, camera right, up]`` (fractions of full input,
  the viewing frame) and who had control (``owner``).

The record's ``meta["video"]`` (a :class:`VideoRef`) names both files relative to the database's
folder, with the frame count, size and first and last time; :func:`recorded_video` validates it
and finds the files, and :func:`read_jpegs` reads the frames back.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from telecam.data.record import ControlSequence
from telecam.errors import DataError

__all__ = [
    "COMMAND_NAMES",
    "OWNERS",
    "FrameTable",
    "RecordedVideo",
    "VideoRef",
    "read_jpegs",
    "recorded_video",
    "relocate_video",
    "videos_folder",
]

OWNERS = ("none", "gripper", "camera")
"""Who had control at a frame (``owner``)."""
COMMAND_NAMES = ("move.right", "move.up", "move.back", "yaw", "camera.right", "camera.up")
"""The columns of a frame's ``command``: the page's held inputs, fractions of full input in [-1, 1]."""


def videos_folder(db: str | Path) -> Path:
    """The folder of a database's videos: ``DB.videos`` beside it.

    >>> videos_folder("runs/station.db").as_posix()
    'runs/station.db.videos'
    """
    p = Path(db)
    return p.with_name(p.name + ".videos")


class VideoRef(BaseModel):
    """``meta["video"]``: the attempt's video ``file`` and ``frames_file`` (paths relative to the
    database's folder), ``codec``, ``width`` x ``height`` pixels, the nominal ``fps``, how many
    ``frames``, their ``bytes`` (the JPEGs), and the first and last frame's time ``t0``, ``t1``
    (seconds from the request)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    file: str = Field(min_length=1)
    frames_file: str = Field(min_length=1)
    codec: Literal["mjpeg"] = "mjpeg"
    width: int = Field(ge=1)
    height: int = Field(ge=1)
    fps: float = Field(gt=0, allow_inf_nan=False)
    frames: int = Field(ge=1)
    bytes: int = Field(ge=0)
    t0: float = Field(allow_inf_nan=False)
    t1: float = Field(allow_inf_nan=False)


class FrameTable(BaseModel):
    """The rows of ``ID.frames.json``, one per frame (see the module docstring), all of one length."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    t: list[float]
    wall_ms: list[float]
    gripper: list[list[float]]
    camera: list[list[float]]
    command: list[list[float]]
    owner: list[Literal["none", "gripper", "camera"]]

    @model_validator(mode="after")
    def _same_length(self) -> FrameTable:
        n = len(self.t)
        widths = {"gripper": 8, "camera": 3, "command": len(COMMAND_NAMES)}
        for name in ("wall_ms", "owner", *widths):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} has {len(getattr(self, name))} rows, t has {n}")
        for name, width in widths.items():
            rows = getattr(self, name)
            if any(len(r) != width for r in rows):
                raise ValueError(f"{name}: every row has {width} numbers")
            if rows and not np.all(np.isfinite(np.asarray(rows, dtype=np.float64))):
                raise ValueError(f"{name}: values must be finite")
        if n > 1 and (np.any(np.diff(self.t) < 0) or np.any(np.diff(self.wall_ms) <= 0)):
            raise ValueError("t must not decrease and wall_ms must increase")
        return self

    def __len__(self) -> int:
        return len(self.t)

    def array(self, name: str) -> NDArray[np.float64]:
        """A column as an array (``t``, ``wall_ms``: ``(F,)``; the others ``(F, D)``)."""
        return np.asarray(getattr(self, name), dtype=np.float64)


@dataclass(frozen=True)
class RecordedVideo:
    """A record's video, found and validated: its ``ref``, the ``path`` of the MKV and the ``table``."""

    ref: VideoRef
    path: Path
    table: FrameTable


def _problem(e: ValidationError) -> str:
    err = e.errors()[0]
    where = ".".join(str(p) for p in err["loc"])
    return f"{where}: {err['msg']}" if where else str(err["msg"])


def recorded_video(seq: ControlSequence, root: str | Path) -> RecordedVideo | None:
    """``seq``'s video, its files looked for under ``root`` (the database's folder), or ``None``
    when the record has none. A malformed reference, a missing file or a frame table that does not
    match the reference is a :class:`DataError` naming the record and the field."""
    raw = seq.meta.get("video")
    if raw is None:
        return None
    try:
        ref = VideoRef.model_validate(raw)
    except ValidationError as e:
        raise DataError(_problem(e), where=seq.id, field="meta.video") from None
    base = Path(root)
    path, frames = base / ref.file, base / ref.frames_file
    for p, name in ((path, "file"), (frames, "frames_file")):
        if not p.is_file():
            raise DataError(f"no such file {p}", where=seq.id, field=f"meta.video.{name}")
    try:
        table = FrameTable.model_validate(json.loads(frames.read_text(encoding="utf-8")))
    except (ValidationError, json.JSONDecodeError, UnicodeDecodeError) as e:
        reason = _problem(e) if isinstance(e, ValidationError) else f"not valid JSON ({e})"
        raise DataError(reason, where=str(frames)) from None
    if len(table) != ref.frames:
        raise DataError(f"{frames.name} has {len(table)} frames, the reference says {ref.frames}",
                        where=seq.id, field="meta.video.frames")  # fmt: skip
    return RecordedVideo(ref, path, table)


def read_jpegs(path: str | Path) -> list[tuple[int, bytes]]:
    """The frames of a recorded ``ID.mkv``: ``(pts in ms from the first frame, JPEG bytes)`` each, in order."""
    import av

    out: list[tuple[int, bytes]] = []
    try:
        with av.open(str(path)) as container:
            stream = container.streams.video[0]
            for packet in container.demux(stream):
                if packet.size:
                    out.append((int(packet.pts or 0), bytes(packet)))
    except (av.error.FFmpegError, IndexError) as e:
        raise DataError(f"cannot read the video ({e})", where=str(path)) from None
    return out


def relocate_video(seq: ControlSequence, root: str | Path, to: str | Path) -> ControlSequence:
    """``seq`` with its video's paths made relative to the folder ``to`` instead of ``root`` (a
    JSONL export elsewhere still finds the files); ``seq`` itself when it has no video.

    >>> from telecam.operators import generate
    >>> s = generate(1, seed=0)[0]
    >>> relocate_video(s, "a", "b") is s
    True
    """
    raw = seq.meta.get("video")
    if not isinstance(raw, dict):
        return seq
    moved: dict[str, Any] = dict(raw)
    for key in ("file", "frames_file"):
        if isinstance(moved.get(key), str):
            moved[key] = os.path.relpath(Path(root) / moved[key], Path(to))
    return ControlSequence(seq.id, seq.task, seq.success, seq.target, seq.gripper, seq.history, seq.trajectory,
                           seq.sources, {**seq.meta, "video": moved})  # fmt: skip
