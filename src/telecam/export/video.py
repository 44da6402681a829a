"""The operator's recorded video in a LeRobot export: ``observation.images.operator``.

When every record has its video (:mod:`telecam.data.video`), an episode has one frame per video
frame the operator saw, not per trajectory row: :func:`video_episode` takes the state and the
action of each frame from the frame table (the gripper's pose and opening and the camera's
position *at that frame*, its viewpoint about the target; the camera's position at the next
frame, whether the operator drove the camera then, the final action on the last frame, and the
operator's held commands at the next frame: :func:`~telecam.export.episode.action_names`), and
:class:`VideoFiles` writes the frames, decoded from the recorded JPEGs, to LeRobot's MP4 files
(``videos/observation.images.operator/chunk-000/file-000.mp4``; H.264, ``yuv420p``, every
episode after the one before at ``fps``, a new file past :data:`VIDEO_FILE_MB`). The frames'
``timestamp`` is ``frame_index / fps`` (LeRobot finds a frame in the MP4 by it); the recorded times
stay in ``ID.frames.json``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.data.record import ControlSequence
from telecam.data.video import RecordedVideo, read_jpegs
from telecam.errors import DataError
from telecam.export.episode import ACTION_NAMES, STATE_NAMES, TASK_TEXT, EpisodeFrames, action_names
from telecam.export.stats import feature_stats
from telecam.geometry.spherical import directions_to_spherical, unit

__all__ = ["IMAGE_KEY", "VIDEO_CODEC", "VIDEO_PATH", "VideoFiles", "channel_first", "image_feature", "video_episode"]

IMAGE_KEY = "observation.images.operator"
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
VIDEO_FILE_MB = 200
"""A video file is closed once it holds this many megabytes (LeRobot's ``DEFAULT_VIDEO_FILE_SIZE_IN_MB``)."""
VIDEO_CODEC = "h264"
STATS_FRAMES = 100
"""Frames per episode the image statistics sample (evenly), each cut to about 150 pixels high."""


def image_feature(width: int, height: int, fps: int) -> dict[str, Any]:
    """``info.json``'s entry of the operator's video, as LeRobot writes a video feature.

    >>> image_feature(64, 36, 30)["shape"]
    [36, 64, 3]
    """
    return {
        "dtype": "video", "shape": [height, width, 3], "names": ["height", "width", "channels"],
        "info": {"video.height": height, "video.width": width, "video.codec": VIDEO_CODEC,
                 "video.pix_fmt": "yuv420p", "video.is_depth_map": False, "video.fps": fps,
                 "video.channels": 3, "has_audio": False},
    }  # fmt: skip


def video_episode(seq: ControlSequence, video: RecordedVideo, fps: int) -> EpisodeFrames:
    """The frames of ``seq``'s episode, one per recorded video frame (see the module docstring)."""
    table = video.table
    n = len(table)
    grip, cam = table.array("gripper"), table.array("camera")
    offsets = cam - seq.target.position
    theta, phi, _ = directions_to_spherical(unit(offsets))
    state = np.empty((n, len(STATE_NAMES)), dtype=np.float64)
    state[:, :8] = grip
    state[:, 8:11] = cam
    state[:, 11], state[:, 12] = np.degrees(theta), np.degrees(phi)
    state[:, 13] = np.linalg.norm(offsets, axis=1)
    nxt = np.minimum(np.arange(n) + 1, n - 1)
    action = np.zeros((n, len(action_names(True))), dtype=np.float64)
    action[:, 0:3] = cam[nxt]
    action[:, 3] = np.array([1.0 if o == "camera" else 0.0 for o in table.owner])[nxt]
    action[-1, 4] = 1.0
    action[:, len(ACTION_NAMES) :] = table.array("command")[nxt]
    done = np.zeros(n, dtype=np.bool_)
    done[-1] = True
    stamps = (np.arange(n) / fps).astype(np.float32)
    success = done & bool(seq.success)
    return EpisodeFrames(seq.id, TASK_TEXT[seq.task], stamps, state.astype(np.float32), action.astype(np.float32),
                         done, success)  # fmt: skip


def _image_stats(frames: list[NDArray[np.uint8]]) -> dict[str, NDArray[np.float64]]:
    """Per-channel statistics ``(3,)`` of sampled frames in ``[0, 1]`` (LeRobot's image stats,
    kept ``(3, 1, 1)`` in the files: :func:`channel_first`)."""
    idx = np.unique(np.linspace(0, len(frames) - 1, min(STATS_FRAMES, len(frames))).round().astype(int))
    step = max(1, frames[0].shape[0] // 150)
    pixels = np.concatenate([frames[i][::step, ::step].reshape(-1, 3) for i in idx]) / 255.0
    stats = feature_stats(pixels)
    stats["count"] = np.array([len(idx)], dtype=np.int64)
    return stats


def channel_first(stats: dict[str, NDArray[Any]]) -> dict[str, NDArray[Any]]:
    """Image statistics ``(3,)`` as LeRobot keeps them, ``(3, 1, 1)`` (``count`` stays ``(1,)``)."""
    return {k: v if k == "count" else np.asarray(v).reshape(3, 1, 1) for k, v in stats.items()}


class VideoFiles:
    """LeRobot's MP4 files of the operator's video under ``root`` (see the module docstring);
    ``next_file``: the ``(chunk, file)`` indices after a full file's."""

    def __init__(
        self, root: Path, width: int, height: int, fps: int, next_file: Callable[[int, int], tuple[int, int]]
    ) -> None:
        self.root, self.width, self.height, self.fps, self._next_file = root, width, height, fps, next_file
        self.chunk, self.file, self._frames = 0, 0, 0
        self._container: Any = None
        self._stream: Any = None

    def _open(self) -> None:
        import av

        path = self.root / VIDEO_PATH.format(video_key=IMAGE_KEY, chunk_index=self.chunk, file_index=self.file)
        path.parent.mkdir(parents=True, exist_ok=True)
        self._path = path
        self._container = av.open(str(path), "w", format="mp4")
        self._stream = self._container.add_stream("libx264", rate=self.fps, options={"crf": "23", "g": "2"})
        self._stream.width, self._stream.height, self._stream.pix_fmt = self.width, self.height, "yuv420p"
        self._frames = 0

    def add(self, seq: ControlSequence, video: RecordedVideo) -> tuple[dict[str, Any], dict[str, NDArray[Any]]]:
        """Append ``seq``'s frames; its episode row's ``videos/...`` columns and its image statistics."""
        import av
        import simplejpeg

        if (video.ref.width, video.ref.height) != (self.width, self.height):
            raise DataError(f"the video is {video.ref.width}x{video.ref.height}, the dataset's {self.width}x"
                            f"{self.height}; export records of one frame size together", where=seq.id)  # fmt: skip
        if self._container is None:
            self._open()
        frames = [simplejpeg.decode_jpeg(jpeg, colorspace="RGB") for _, jpeg in read_jpegs(video.path)]
        if len(frames) != len(video.table):
            raise DataError(f"{video.path.name} holds {len(frames)} frames, its table {len(video.table)}", where=seq.id)
        start = self._frames
        for image in frames:
            frame = av.VideoFrame.from_ndarray(image, format="rgb24")
            frame.pts = self._frames
            self._frames += 1
            self._container.mux(self._stream.encode(frame))
        key = f"videos/{IMAGE_KEY}"
        row = {f"{key}/chunk_index": self.chunk, f"{key}/file_index": self.file,
               f"{key}/from_timestamp": start / self.fps, f"{key}/to_timestamp": self._frames / self.fps}  # fmt: skip
        if self._path.stat().st_size >= VIDEO_FILE_MB * 2**20:
            self.close()
            self.chunk, self.file = self._next_file(self.chunk, self.file)
        return row, _image_stats(frames)

    def close(self) -> None:
        if self._container is not None:
            self._container.mux(self._stream.encode(None))
            self._container.close()
            self._container = None
