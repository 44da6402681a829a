"""A real camera as a :class:`~telecam.robots.interface.VideoSource`: a V4L2 device through PyAV.

:class:`AVVideo` opens ``/dev/videoN`` with FFmpeg's ``v4l2`` input at the asked size and rate
(the RealSense's colour stream shows up as such a device), or any file or URL FFmpeg opens (a
recorded video: the tests). A thread decodes frames as they come and keeps the latest, so that
:meth:`AVVideo.read` never waits behind the device and never hands out a stale queue; the time
stamp is the frame's presentation time, seconds. PyAV (``pip install 'telecam[robots]'``) is
imported only when a source is made. A device that cannot be opened is a one-line
:class:`~telecam.errors.ConfigError`; one that fails, or gives no new frame for
:data:`FRAME_STALE_S`, a :class:`~telecam.errors.RobotError` (a file that ended keeps its last frame).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from typing import Any, Final

import numpy as np

from telecam.errors import ConfigError, RobotError
from telecam.robots.interface import Frame, reason_of

__all__ = ["FIRST_FRAME_TIMEOUT_S", "FRAME_STALE_S", "AVVideo"]

FIRST_FRAME_TIMEOUT_S: Final = 5.0
"""Longest :meth:`AVVideo.read` waits for a source's first frame, seconds."""
FRAME_STALE_S: Final = 1.0
"""Longest a running source may go without a new frame, seconds (30 frames at 30 fps): after that
it has stopped, and the operator must not steer the arms by a frozen picture (telecam's)."""


def _import_av() -> Any:
    try:
        import av
    except ImportError:
        raise ConfigError("video: --video needs PyAV: .venv/bin/pip install -e '.[robots]'") from None
    return av


class AVVideo:
    """Frames from ``source`` (a V4L2 device such as ``/dev/video0``, or a video file), ``width`` x
    ``height`` at ``fps`` (asked of a device; a file gives what it holds). ``start=False``: no
    reading thread (:meth:`frames` decodes in the caller's thread)."""

    def __init__(
        self, source: str, *, width: int = 1280, height: int = 720, fps: float = 30.0, start: bool = True
    ) -> None:
        av = _import_av()
        self.source = str(source)
        device = self.source.startswith("/dev/")
        options = {"video_size": f"{int(width)}x{int(height)}", "framerate": f"{fps:g}"} if device else {}
        try:
            self._container = av.open(self.source, format="v4l2" if device else None, options=options)
        except (av.error.FFmpegError, OSError) as e:
            what = "a V4L2 device such as /dev/video0" if device else "a video file"
            raise ConfigError(f"video: cannot open {self.source!r} ({reason_of(e)}); --video names {what}") from None
        if not self._container.streams.video:
            self._container.close()
            raise ConfigError(f"video: {self.source!r} has no video stream")
        self._latest: Frame | None = None
        self._received = 0.0
        """``time.monotonic()`` when the latest frame came."""
        self._error: str | None = None
        self._ended = False
        self._ready = threading.Condition()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if start:
            self._thread = threading.Thread(target=self._run, name="telecam-video", daemon=True)
            self._thread.start()

    def frames(self) -> Iterator[Frame]:
        """Decode the source's frames in order (RGB, with their presentation times)."""
        av = _import_av()
        stream = self._container.streams.video[0]
        try:
            for frame in self._container.decode(stream):
                t = float(frame.time) if frame.time is not None else time.monotonic()
                yield Frame(np.ascontiguousarray(frame.to_ndarray(format="rgb24")), t)
                if self._stop.is_set():
                    return
        except (av.error.FFmpegError, OSError) as e:
            raise RobotError(f"video: {self.source!r} stopped giving frames ({reason_of(e)})") from None

    def read(self) -> Frame:
        with self._ready:
            if self._latest is None and self._error is None and not self._ended:
                self._ready.wait(FIRST_FRAME_TIMEOUT_S)
            if self._error is not None:
                raise RobotError(self._error)
            if self._latest is None:
                raise RobotError(f"video: no frame from {self.source!r} in {FIRST_FRAME_TIMEOUT_S:g} s")
            if not self._ended and time.monotonic() - self._received > FRAME_STALE_S:
                raise RobotError(f"video: no new frame from {self.source!r} in {FRAME_STALE_S:g} s")
            return self._latest

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(2.0)
        self._container.close()

    def _run(self) -> None:
        try:
            for frame in self.frames():
                with self._ready:
                    self._latest, self._received = frame, time.monotonic()
                    self._ready.notify_all()
        except RobotError as e:
            with self._ready:
                self._error = str(e)
                self._ready.notify_all()
        with self._ready:
            self._ended = True  # a file ends: its last frame stays the latest
            self._ready.notify_all()
