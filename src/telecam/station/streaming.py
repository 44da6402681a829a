"""Video and messages from a session's thread to its websocket: pacing, encoding, dropping.

A session's simulation thread renders at the stream rate (:class:`FramePacer`), encodes each
frame to JPEG (:func:`encode_jpeg`) and leaves it in a :class:`LatestFrame` slot; the
websocket task sends the newest frame whenever the page has room for one. A frame nobody
took before the next one arrived is dropped, never queued, so a slow page sees fewer frames,
not older ones. Text messages go through an :class:`Outbox` (status messages replace their
predecessor; events queue, bounded).
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np
import simplejpeg
from numpy.typing import NDArray

from telecam.errors import ConfigError

__all__ = ["FramePacer", "LatestFrame", "Outbox", "RateMeter", "encode_jpeg"]

MAX_EVENTS = 256
"""Queued text events kept for a page that does not read them (the oldest are dropped)."""


def encode_jpeg(frame: NDArray[np.uint8], quality: int = 80) -> bytes:
    """JPEG of an RGB frame ``(H, W, 3)`` uint8 (4:2:0 chroma, fast DCT).

    >>> data = encode_jpeg(np.zeros((18, 32, 3), np.uint8))
    >>> data[:2] == b"\\xff\\xd8"
    True
    """
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ConfigError(f"encode_jpeg: expected an (H, W, 3) uint8 frame, got {frame.shape} {frame.dtype}")
    return bytes(
        simplejpeg.encode_jpeg(
            np.ascontiguousarray(frame), quality=int(quality), colorspace="RGB", colorsubsampling="420", fastdct=True
        )
    )


class FramePacer:
    """Ticks at ``fps`` frames per second on a monotonic clock.

    :meth:`wait` sleeps until the next tick is due. A tick that is late by more than a period
    is not made up for (no bursts after a stall). ``wake`` lets an input start the next tick
    early, but never sooner than ``min_gap`` seconds (default half a period) after the last one,
    which cuts the time an input waits for a frame without letting a flood of inputs raise the
    frame rate above ``2 * fps``.
    """

    def __init__(
        self, fps: float, *, min_gap: float | None = None, clock: Callable[[], float] = time.monotonic
    ) -> None:
        if not (isinstance(fps, int | float) and 0 < fps <= 1000):
            raise ConfigError(f"frame pacer: fps must be in (0, 1000], got {fps!r}")
        self.period = 1.0 / float(fps)
        self.min_gap = self.period / 2 if min_gap is None else float(min_gap)
        self.clock = clock
        self._last = clock() - self.period
        self._next = clock()

    def wait(self, wake: threading.Event | None = None, stop: threading.Event | None = None) -> float:
        """Block until the next tick (an early one when ``wake`` is set; at once on ``stop``);
        returns the clock at the tick."""
        while True:
            now = self.clock()
            if stop is not None and stop.is_set():
                return now
            woken = wake is not None and wake.is_set()
            due = min(self._next, self._last + self.min_gap) if woken else self._next
            if now >= due:
                if wake is not None:
                    wake.clear()
                early = now < self._next
                self._next = now + self.period if early else self._next + self.period
                if self._next <= now:  # late by more than a period: start afresh, no burst
                    self._next = now + self.period
                self._last = now
                return now
            timeout = due - now
            if wake is not None and not woken:
                wake.wait(timeout)
            elif stop is not None:
                stop.wait(timeout)
            else:
                time.sleep(timeout)


class RateMeter:
    """Events per second over the last ``window`` seconds (e.g. frames sent).

    >>> m = RateMeter(window=1.0, clock=iter([0.0, 0.25, 0.5, 0.75, 1.0, 1.0]).__next__)
    >>> for _ in range(5): m.tick()
    >>> m.total, m.rate()
    (5, 5.0)
    """

    def __init__(self, window: float = 2.0, clock: Callable[[], float] = time.monotonic) -> None:
        self.window = float(window)
        self.clock = clock
        self.total = 0
        self._times: deque[float] = deque()
        self._lock = threading.Lock()

    def tick(self) -> None:
        now = self.clock()
        with self._lock:
            self.total += 1
            self._times.append(now)
            self._trim(now)

    def _trim(self, now: float) -> None:
        while self._times and self._times[0] < now - self.window:
            self._times.popleft()

    def rate(self) -> float:
        """Events per second in the window (0 when there were none)."""
        now = self.clock()
        with self._lock:
            self._trim(now)
            return len(self._times) / self.window


class _LoopSignal:
    """An :class:`asyncio.Event` that other threads may set (once bound to a running loop)."""

    def __init__(self) -> None:
        self._loop: asyncio.AbstractEventLoop | None = None
        self._event: asyncio.Event | None = None

    def bind(self, loop: asyncio.AbstractEventLoop | None) -> None:
        self._loop = loop
        self._event = asyncio.Event() if loop is not None else None

    def notify(self) -> None:
        loop, event = self._loop, self._event
        if loop is not None and event is not None and not loop.is_closed():
            with contextlib.suppress(RuntimeError):  # the loop closed meanwhile
                loop.call_soon_threadsafe(event.set)

    async def wait(self) -> None:
        if self._event is None:
            raise ConfigError("signal: not bound to an event loop")
        await self._event.wait()
        self._event.clear()


class LatestFrame:
    """A one-frame mailbox from a producer thread to an asyncio consumer; newer frames replace older."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._id = 0
        self._data = b""
        self._signal = _LoopSignal()
        self.dropped = 0
        """Frames replaced before anyone took them."""
        self._taken = 0

    def bind(self, loop: asyncio.AbstractEventLoop | None) -> None:
        """Attach to the consumer's running loop (``None``: detach)."""
        self._signal.bind(loop)

    def put(self, data: bytes) -> int:
        """Leave a frame (any thread); returns its number."""
        with self._lock:
            if self._id > self._taken:
                self.dropped += 1
            self._id += 1
            self._data = data
            n = self._id
        self._signal.notify()
        return n

    def latest(self) -> tuple[int, bytes]:
        with self._lock:
            return self._id, self._data

    async def next(self, after: int) -> tuple[int, bytes]:
        """The newest frame numbered above ``after`` (waits for one)."""
        while True:
            with self._lock:
                if self._id > after:
                    self._taken = self._id
                    return self._id, self._data
            await self._signal.wait()


class Outbox:
    """Text messages from a session's thread to its page.

    :meth:`post` with a ``key`` keeps only the newest message of that key (e.g. ``"status"``);
    without one, messages queue in order (at most :data:`MAX_EVENTS`, oldest dropped).
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._events: deque[dict[str, Any]] = deque(maxlen=MAX_EVENTS)
        self._keyed: dict[str, dict[str, Any]] = {}
        self._signal = _LoopSignal()

    def bind(self, loop: asyncio.AbstractEventLoop | None) -> None:
        self._signal.bind(loop)

    def post(self, message: dict[str, Any], key: str | None = None) -> None:
        with self._lock:
            if key is None:
                self._events.append(message)
            else:
                self._keyed[key] = message
        self._signal.notify()

    def drain(self) -> list[dict[str, Any]]:
        """Everything waiting: events in order, then the newest keyed messages."""
        with self._lock:
            out = [*self._events, *self._keyed.values()]
            self._events.clear()
            self._keyed.clear()
        return out

    async def get(self) -> list[dict[str, Any]]:
        """Wait for messages and take them all."""
        while True:
            out = self.drain()
            if out:
                return out
            await self._signal.wait()
