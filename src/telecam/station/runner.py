"""The thread that runs one session: pace, step the simulation, render, encode, publish.

The simulation, its GL context and the camera mode all live in this one thread (a GL context
belongs to the thread that made it). While no page is attached the thread sleeps and the
simulated clock stands still; when a page comes back it goes on where it was.
"""

from __future__ import annotations

import logging
import threading
import time

import numpy as np

from telecam.station.outbound import Error
from telecam.station.protocol import FrameHeader, pack_frame
from telecam.station.session import Session
from telecam.station.streaming import FramePacer, LatestFrame, Outbox, RateMeter, encode_jpeg
from telecam.station.video import frame_row

__all__ = ["SessionRunner"]

log = logging.getLogger("telecam.station.runner")

STATUS_PERIOD_S = 0.2
"""Seconds between status messages to the page."""
MAX_FAILURES = 20
"""Consecutive failed ticks after which the session gives up."""
SMOOTHING = 0.1
"""Weight of the newest sample in the timing averages."""


class SessionRunner:
    """Runs ``session`` at ``fps`` in its own thread; frames go to ``frames``, messages to ``outbox``."""

    def __init__(self, session: Session, *, fps: float, quality: int, frames: LatestFrame, outbox: Outbox) -> None:
        self.session = session
        self.fps = fps
        self.quality = quality
        self.frames = frames
        self.outbox = outbox
        self.produced = RateMeter()
        self.ready = threading.Event()
        """Set once the session is open (or failed to open: see :attr:`error`)."""
        self.error: BaseException | None = None
        self.timing_ms = {"step": 0.0, "render": 0.0, "encode": 0.0, "record": 0.0}
        """Running averages of the time per tick, milliseconds."""
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._attached = threading.Event()
        self._frame = 0
        self._thread = threading.Thread(target=self._run, name=f"telecam-session-{session.id[:8]}", daemon=True)

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def start(self) -> None:
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """End the thread (it closes the session); wait up to ``timeout`` seconds (0: do not wait)."""
        self._stop.set()
        self._wake.set()
        self._attached.set()
        if timeout > 0 and self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def attach(self) -> None:
        """A page is here: run (its inputs start from a clean slate)."""
        self.session.release()
        self._attached.set()
        self._wake.set()

    def detach(self) -> None:
        """The page left: release its inputs and pause."""
        self.session.release()
        self._attached.clear()
        self._wake.set()

    def wake(self) -> None:
        """An input arrived: tick early (see :class:`FramePacer`)."""
        self._wake.set()

    def _run(self) -> None:
        session = self.session
        try:
            session.open()
        except BaseException as e:  # reported to the page by the websocket side
            self.error = e
            log.exception("session %s failed to open", session.id[:8])
            self.ready.set()
            return
        self.ready.set()
        black = encode_jpeg(np.zeros((session.config.height, session.config.width, 3), np.uint8), self.quality)
        pacer = FramePacer(self.fps)
        last = last_status = time.monotonic()
        failures = 0
        try:
            while not self._stop.is_set():
                if not self._attached.is_set():
                    self._attached.wait(0.25)
                    last = time.monotonic()
                    continue
                now = pacer.wait(self._wake, self._stop)
                if self._stop.is_set():
                    break
                try:
                    self.tick(now - last, black)
                    failures = 0
                except Exception:
                    failures += 1
                    log.exception("session %s: tick failed (%d in a row)", session.id[:8], failures)
                    self.outbox.post(Error(message="internal error in the simulation step").dump(), None)
                    if failures >= MAX_FAILURES:
                        self.outbox.post(Error(message="session stopped after repeated errors").dump(), None)
                        break
                last = now
                if now - last_status >= STATUS_PERIOD_S:
                    last_status = now
                    self.outbox.post(session.status(), "status")
        finally:
            session.close()

    def tick(self, elapsed: float, black: bytes) -> None:
        """One tick (the thread's, or a test's): step ``elapsed`` seconds, render, encode, publish
        the frame (``black`` while masked) and hand it to the session's video recorder."""
        t0 = time.perf_counter()
        self.session.step(elapsed)
        t1 = time.perf_counter()
        frame = self.session.render()
        t2 = time.perf_counter()
        jpeg = black if frame is None else encode_jpeg(frame, self.quality)
        t_enc = time.perf_counter()
        self._frame += 1
        header = FrameHeader(self._frame, self.session.applied_seq, frame is None, time.time() * 1e3)
        self.frames.put(pack_frame(header, jpeg))
        self.produced.tick()
        t3 = time.perf_counter()
        video = self.session.video
        if video is not None and video.recording:
            c = self.session.config
            video.frame(jpeg, frame_row(self.session, header.time_ms), (c.width, c.height))
        t4 = time.perf_counter()
        for key, ms in (("step", t1 - t0), ("render", t2 - t1), ("encode", t_enc - t2), ("record", t4 - t3)):
            self.timing_ms[key] += SMOOTHING * (1e3 * ms - self.timing_ms[key])
