"""One websocket session of ``telecam station-soak``: it drives attempts as an operator would and counts.

A :class:`SoakSession` connects to the station's ``/ws`` (the token in the query, the station's
own ``Origin``), acknowledges every frame as the page does, and loops until its deadline:

1. two gripper presses (trigger held, full input right, then left, 0.15 s each), each timed
   from the message sent to the first frame whose header says the station applied it
   (the *input-to-frame* delay, the page's own measure);
2. the trigger released and :data:`SETTLE_S` waited (view requests need a still gripper);
3. a view request, and :data:`FLIGHT_S` for the camera's flight;
4. the final action, then the outcome awaited; a trial that is over is restarted.

Every attempt the station says it recorded (``trial`` with a ``record`` id) is *made*; every
``recorded`` message *acknowledges* one (``late``: stored after the database had refused it).
Times are monotonic seconds; delays are milliseconds.
"""

from __future__ import annotations

import asyncio
import json
import time
from typing import Any

import numpy as np

from telecam.station.protocol import unpack_frame

__all__ = ["FLIGHT_S", "SETTLE_S", "SoakSession", "longest_below"]

PRESS_S = 0.15
SETTLE_S = 0.6
"""Seconds after the gripper's release before a view request (the gripper must be still)."""
FLIGHT_S = 1.2
"""Seconds left to the camera's flight before the final action."""
OUTCOME_TIMEOUT_S = 5.0
DRAIN_S = 10.0
"""Seconds a session waits after its deadline for the acknowledgements of its last records."""
MAX_SIZE = 2**24


def longest_below(times: list[float], start: float, end: float, rate: float = 25.0, step: float = 0.05) -> float:
    """The longest stretch (s) within ``[start, end]`` during which the frames that arrived in the
    trailing second (arrival ``times``, s) numbered fewer than ``rate``; looked at every ``step`` s
    from ``start + 1``. At 30 frames/s a pause of ``g`` seconds reads as about ``g + 0.67`` s: the
    trailing second needs 0.17 s to fall below 25 frames and 0.83 s to fill up again.

    >>> steady = [i / 30 for i in range(300)]
    >>> longest_below(steady, 0.0, 10.0)
    0.0
    >>> gap = [t for t in steady if not 4.0 <= t < 6.0]   # no frame for 2 s
    >>> round(longest_below(gap, 0.0, 10.0), 1)
    2.6
    """
    t = np.sort(np.asarray(times, dtype=np.float64))
    grid = np.arange(start + 1.0, end + 1e-9, step)
    if grid.size == 0:
        return 0.0
    counts = np.searchsorted(t, grid, side="right") - np.searchsorted(t, grid - 1.0, side="right")
    longest = run = 0
    for below in counts < rate:
        run = run + 1 if below else 0
        longest = max(longest, run)
    return float(longest * step)


class SoakSession:
    """Session ``index`` of a soak against the station at ``base`` (``http://host:port``) with ``token``."""

    def __init__(self, base: str, token: str, index: int) -> None:
        self.url = base.replace("http://", "ws://") + f"/ws?token={token}"
        self.origin = base
        self.index = index
        self.session_id = ""
        self.frames: list[float] = []
        self.delays_ms: list[float] = []
        self.made: list[str] = []
        self.acknowledged: set[str] = set()
        self.late = 0
        self.told: list[str] = []  # the station's error messages to this page
        self.rejected = 0
        self.failures: list[str] = []  # what went wrong in this client (a closed socket, a timeout)
        self._seq = 0
        self._timed: dict[int, float] = {}
        self._outcome: asyncio.Queue[dict[str, Any]] = asyncio.Queue()

    async def run(self, deadline: float) -> None:
        """Drive attempts until ``deadline`` (monotonic s), wait for the last acknowledgements, close."""
        from websockets.asyncio.client import connect
        from websockets.exceptions import WebSocketException
        from websockets.typing import Origin

        try:
            async with connect(self.url, origin=Origin(self.origin), max_size=MAX_SIZE, open_timeout=60) as ws:
                receiver = asyncio.create_task(self._receive(ws))
                try:
                    await self._drive(ws, deadline)
                    await self._drain()
                finally:
                    receiver.cancel()
                    await asyncio.gather(receiver, return_exceptions=True)
        except (OSError, TimeoutError, WebSocketException) as e:
            self.failures.append(f"session {self.index}: {type(e).__name__}: {e}")

    # -- what the station sends ---------------------------------------------------------------------
    async def _receive(self, ws: Any) -> None:
        async for data in ws:
            now = time.monotonic()
            if isinstance(data, bytes):
                header, _ = unpack_frame(data)
                self.frames.append(now)
                await ws.send(json.dumps({"type": "ack", "frame": header.frame}))
                for seq in [s for s in self._timed if s <= header.seq]:
                    self.delays_ms.append((now - self._timed.pop(seq)) * 1e3)
                continue
            message = json.loads(data)
            kind = message.get("type")
            if kind == "hello":
                self.session_id = message["session"]
            elif kind == "trial":
                if message.get("record"):
                    self.made.append(message["record"])
                self._outcome.put_nowait(message)
            elif kind == "recorded":
                self.acknowledged.add(message["id"])
                self.late += bool(message.get("late"))
            elif kind == "error":
                self.told.append(str(message.get("message")))
            elif kind == "rejected":
                self.rejected += 1

    # -- what the operator does -----------------------------------------------------------------------
    async def _send(self, ws: Any, kind: str, timed: bool = False, **fields: Any) -> None:
        self._seq += 1
        if timed:
            self._timed[self._seq] = time.monotonic()
        await ws.send(json.dumps({"type": kind, "seq": self._seq, **fields}))

    async def _press(self, ws: Any, direction: float) -> None:
        await self._send(ws, "control", timed=True, gripper={"hold": True, "move": [direction, 0.0, 0.0], "yaw": 0.0})
        await asyncio.sleep(PRESS_S)
        await self._send(ws, "control", gripper={"hold": True, "move": [0.0, 0.0, 0.0], "yaw": 0.0})

    async def _drive(self, ws: Any, deadline: float) -> None:
        while time.monotonic() < deadline:
            for direction in (1.0, -1.0):
                await self._press(ws, direction)
                await asyncio.sleep(PRESS_S)
            await self._send(ws, "control", gripper={"hold": False, "move": [0.0, 0.0, 0.0], "yaw": 0.0})
            await asyncio.sleep(SETTLE_S)
            await self._send(ws, "request")
            await asyncio.sleep(FLIGHT_S)
            await self._send(ws, "toggle")
            try:
                outcome = await asyncio.wait_for(self._outcome.get(), OUTCOME_TIMEOUT_S)
            except TimeoutError:
                self.failures.append(f"session {self.index}: no outcome {OUTCOME_TIMEOUT_S:g} s after a final action")
                continue
            if outcome.get("done"):
                await self._send(ws, "reset")

    @property
    def unanswered(self) -> int:
        """Timed presses that no frame has answered yet."""
        return len(self._timed)

    async def _drain(self) -> None:
        end = time.monotonic() + DRAIN_S
        while set(self.made) - self.acknowledged and time.monotonic() < end:
            await asyncio.sleep(0.1)
