"""The operator's video, recorded: every attempt keeps the frames its operator saw.

The session's thread hands each frame it sends to the page, the stream's own JPEG (nothing is
encoded twice), to its :class:`VideoRecorder` with the gripper's pose, the camera's position and
the held commands at that frame (:func:`frame_row`). The recorder keeps the rows; one writer
thread for the whole station (:class:`VideoStore`) muxes the JPEGs into the attempt's file, so
the session thread never waits for the disk. At a final action the attempt's frames become
``DB.videos/ID.mkv`` and ``ID.frames.json`` (the format: :mod:`telecam.data.video`) and the
record's ``meta["video"]`` names them; an attempt the operator never finished (a new trial, a
closed tab) leaves no file, and neither does one whose record the database refused.

A size budget (``StationConfig.video_budget_mb``, the bytes of every file in the folder) stops
the recording when it is reached: the attempts under way lose their video, the log and every
page say so once, and the records go on being collected without video.
"""

from __future__ import annotations

import contextlib
import json
import logging
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from itertools import count
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from telecam.data.video import OWNERS, FrameTable, VideoRef
from telecam.errors import ConfigError

__all__ = ["MAX_QUEUED", "VideoRecorder", "VideoStore", "frame_row"]

log = logging.getLogger("telecam.station.video")

MAX_QUEUED = 600
"""Frames waiting for the writer thread, at most (20 s at 30 frames/s); past that a frame is not
recorded and its attempt loses its video (never the stream's frame)."""
PART = ".part"


def frame_row(session: Any, wall_ms: float) -> dict[str, Any]:
    """One frame's row (see :class:`~telecam.data.video.FrameTable`) from a session now: the
    workplace's clock (s), the gripper's pose and opening, the camera's position, the held
    commands and who has control; ``wall_ms`` the stamp on the frame the page got."""
    wp = session.workplace
    g = wp.gripper()
    held = session.control.held
    owner = session.control.owner
    return {
        "time": float(wp.time),
        "wall_ms": round(float(wall_ms), 3),
        "gripper": [round(float(v), 6) for v in (*g.position, *g.quaternion, g.opening)],
        "camera": [round(float(v), 6) for v in wp.camera_position],
        "command": [round(float(v), 4) for v in (*held.gripper.move, held.gripper.yaw, *held.camera.dir)],
        "owner": owner if owner is not None else OWNERS[0],
    }


@dataclass
class _Segment:
    """The frames of the attempt under way: their rows and the JPEG bytes handed to the writer."""

    key: int
    rows: list[dict[str, Any]] = field(default_factory=list)
    bytes: int = 0
    lost: bool = False


class VideoStore:
    """The station's recorded videos: the ``folder``, the size ``budget_bytes`` of everything in
    it, and the writer thread; ``notify`` tells every page (once) that the recording stopped."""

    def __init__(
        self, folder: Path, *, budget_bytes: int, fps: float, notify: Callable[[str], None] | None = None
    ) -> None:
        if budget_bytes < 0:
            raise ConfigError(f"video: the budget must be >= 0 bytes, got {budget_bytes}")
        self.folder = Path(folder)
        self.budget_bytes = int(budget_bytes)
        self.fps = float(fps)
        self.notify = notify
        self.folder.mkdir(parents=True, exist_ok=True)
        for stale in self.folder.glob(f"*{PART}"):  # an attempt under way when the station last stopped
            stale.unlink(missing_ok=True)
        self.used = sum(p.stat().st_size for p in self.folder.iterdir() if p.is_file())
        self.stopped: str | None = None
        """Why the recording stopped (``None`` while it records)."""
        self.written = 0
        """Videos finished in this run."""
        self._keys = count(1)
        self._lock = threading.Lock()
        self._queue: queue.Queue[tuple[Any, ...]] = queue.Queue(maxsize=MAX_QUEUED)
        self._thread = threading.Thread(target=self._run, name="telecam-video", daemon=True)
        self._thread.start()
        if self.used >= self.budget_bytes:
            self._stop(f"{self.folder} already holds {self.used / 2**20:.1f} MB")

    # -- the session threads ----------------------------------------------------------------------
    def recorder(self) -> VideoRecorder:
        """A new session's recorder."""
        return VideoRecorder(self)

    def _charge(self, n: int) -> bool:
        """Count ``n`` more bytes against the budget; whether they fit."""
        with self._lock:
            if self.stopped is not None:
                return False
            if self.used + n > self.budget_bytes:
                over = True
            else:
                self.used += n
                over = False
        if over:
            self._stop(f"the budget of {self.budget_bytes / 2**20:.3g} MB is reached")
        return not over

    def _stop(self, why: str) -> None:
        with self._lock:
            if self.stopped is not None:
                return
            self.stopped = why
        text = f"video recording stopped: {why} ({self.folder}); records are still collected, without video"
        log.warning(text)
        if self.notify is not None:
            self.notify(text)

    def _send(self, op: tuple[Any, ...], *, block: bool = False) -> bool:
        try:
            self._queue.put(op, block=block, timeout=5.0 if block else None)
        except queue.Full:
            return False
        return True

    def close(self, timeout: float = 10.0) -> None:
        """Finish the queued work and end the writer thread (the station's shutdown)."""
        if self._thread.is_alive():
            self._send(("stop",), block=True)
            self._thread.join(timeout)

    def discard(self, ref: dict[str, Any]) -> None:
        """Delete a finished video whose record the database refused (``meta["video"]``)."""
        self._send(("delete", [self.folder.parent / ref["file"], self.folder.parent / ref["frames_file"]]), block=True)

    def flush(self, timeout: float = 10.0) -> None:
        """Wait until the writer has done everything queued so far (tests, shutdown)."""
        done = threading.Event()
        self._send(("flush", done), block=True)
        done.wait(timeout)

    # -- the writer thread ---------------------------------------------------------------------------
    def _run(self) -> None:
        open_: dict[int, tuple[Any, Any, Path]] = {}
        while True:
            op = self._queue.get()
            try:
                if op[0] == "stop":
                    break
                self._do(op, open_)
            except Exception:
                log.exception("video writer: %s failed", op[0])
        for container, _, path in open_.values():
            with contextlib.suppress(Exception):
                container.close()
            path.unlink(missing_ok=True)

    def _do(self, op: tuple[Any, ...], open_: dict[int, tuple[Any, Any, Path]]) -> None:
        kind = op[0]
        if kind == "frame":
            _, key, jpeg, pts, size = op
            if key not in open_:
                open_[key] = self._open(key, size)
            container, stream, _ = open_[key]
            container.mux(_packet(jpeg, stream, pts))
        elif kind == "finish":
            _, key, name, table = op
            container, _, part = open_.pop(key)
            container.close()
            part.replace(self.folder / f"{name}.mkv")
            (self.folder / f"{name}.frames.json").write_text(json.dumps(table), encoding="utf-8")
            self.written += 1
        elif kind == "drop":
            entry = open_.pop(op[1], None)
            if entry is not None:
                entry[0].close()
                entry[2].unlink(missing_ok=True)
        elif kind == "delete":
            for path in op[1]:
                path.unlink(missing_ok=True)
        elif kind == "flush":
            op[1].set()

    def _open(self, key: int, size: tuple[int, int]) -> tuple[Any, Any, Path]:
        import av

        part = self.folder / f"attempt-{key}.mkv{PART}"
        container = av.open(str(part), "w", format="matroska")
        stream = container.add_stream("mjpeg", rate=round(self.fps))
        stream.width, stream.height = size
        stream.pix_fmt = "yuvj420p"
        stream.time_base = Fraction(1, 1000)
        return container, stream, part


def _packet(jpeg: bytes, stream: Any, pts: int) -> Any:
    import av

    packet = av.Packet(jpeg)
    packet.stream = stream
    packet.pts = packet.dts = pts
    packet.time_base = Fraction(1, 1000)
    return packet


class VideoRecorder:
    """One session's recording: the frames of the attempt under way (see the module docstring).
    Belongs to the session's thread."""

    def __init__(self, store: VideoStore) -> None:
        self.store = store
        self._segment: _Segment | None = None

    @property
    def recording(self) -> bool:
        return self.store.stopped is None

    def frame(self, jpeg: bytes, row: dict[str, Any], size: tuple[int, int]) -> None:
        """The frame the page was sent (``jpeg``, ``size`` (width, height) pixels) and its ``row``
        (:func:`frame_row`)."""
        if self.store.stopped is not None:
            if self._segment is not None:
                self.restart()
            return
        seg = self._segment
        if seg is None:
            seg = self._segment = _Segment(next(self.store._keys))
        if seg.lost:
            return
        if not self.store._charge(len(jpeg)):
            self.restart()
            return
        t0 = seg.rows[0]["wall_ms"] if seg.rows else row["wall_ms"]
        pts = round(row["wall_ms"] - t0)
        if seg.rows and pts <= round(seg.rows[-1]["wall_ms"] - t0):
            return  # two frames in the same millisecond: the page can only have seen the later one
        if not self.store._send(("frame", seg.key, jpeg, pts, size)):
            seg.lost = True  # the writer fell behind: this attempt's video would miss frames
            log.warning("video: the writer is %d frames behind; this attempt is recorded without video", MAX_QUEUED)
            return
        seg.rows.append(row)
        seg.bytes += len(jpeg)

    def cut(self, name: str, request_time: float, size: tuple[int, int]) -> dict[str, Any] | None:
        """The attempt ended with the record ``name``: its frames become ``name.mkv`` and
        ``name.frames.json``; returns the record's ``meta["video"]`` (``None``: no video)."""
        seg, self._segment = self._segment, None
        if seg is None:
            return None
        if seg.lost or not seg.rows or self.store.stopped is not None:
            self.store._send(("drop", seg.key), block=True)
            return None
        try:
            return self._finish(seg, name, request_time, size)
        except ValidationError:  # never the final action's fault: the record goes on without video
            log.exception("video: the frames of %s do not make a valid table; recorded without video", name)
            self.store._send(("drop", seg.key), block=True)
            return None

    def _finish(self, seg: _Segment, name: str, request_time: float, size: tuple[int, int]) -> dict[str, Any]:
        rows = seg.rows
        table = FrameTable(
            t=[round(r["time"] - request_time, 6) for r in rows], wall_ms=[r["wall_ms"] for r in rows],
            gripper=[r["gripper"] for r in rows], camera=[r["camera"] for r in rows],
            command=[r["command"] for r in rows], owner=[r["owner"] for r in rows],
        )  # fmt: skip
        rel = Path(self.store.folder.name)
        ref = VideoRef(file=(rel / f"{name}.mkv").as_posix(), frames_file=(rel / f"{name}.frames.json").as_posix(),
                       width=size[0], height=size[1], fps=self.store.fps, frames=len(rows), bytes=seg.bytes,
                       t0=table.t[0], t1=table.t[-1])  # fmt: skip
        self.store._send(("finish", seg.key, name, table.model_dump()), block=True)
        return ref.model_dump()

    def restart(self) -> None:
        """The attempt under way is abandoned (a new trial, the budget): its frames are dropped."""
        seg, self._segment = self._segment, None
        if seg is not None:
            self.store._send(("drop", seg.key), block=True)
