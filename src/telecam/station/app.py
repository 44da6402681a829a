"""The station's ASGI app (FastAPI): the page, the monitoring API and the websocket of each tab.

Routes: ``GET /`` (the page), ``/static/*`` (its script and style), ``GET /api/health``,
``GET /api/stats`` (see :meth:`telecam.station.service.Station.stats`) and the websocket
``/ws?session=ID``, and the routes of the parts given as ``extensions``
(:mod:`telecam.station.extensions`; the studies with people add ``/study``). Every request passes
:class:`~telecam.station.auth.AccessMiddleware` first.

Per websocket three tasks run: the receiver validates each message (junk is dropped with a
logged reason and a ``rejected`` reply, at most :data:`MAX_MESSAGES_PER_S` per second are
taken) and hands it to the session; the frame sender sends the newest frame whenever fewer
than :data:`FRAME_WINDOW` frames await the page's ``ack`` (older frames are dropped); the text
sender forwards the session's messages.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import time
from collections.abc import AsyncIterator, Callable, Sequence
from pathlib import Path
from typing import Any

from fastapi import FastAPI, WebSocket
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from starlette.websockets import WebSocketDisconnect

from telecam.camera.settings import MODES
from telecam.sim.tasks import TASKS
from telecam.station.auth import AccessMiddleware, AccessPolicy
from telecam.station.extensions import Extension
from telecam.station.outbound import Error, Hello, Rejected
from telecam.station.protocol import Ack, ProtocolError, parse_message
from telecam.station.service import Station
from telecam.station.sessions import SessionHandle, SessionLimitError, SessionRegistry, valid_session_id

__all__ = ["FRAME_WINDOW", "MAX_MESSAGES_PER_S", "create_app", "serve_session"]

log = logging.getLogger("telecam.station.app")

STATIC = Path(__file__).with_name("static")
FRAME_WINDOW = 3
"""Frames sent and not yet acknowledged by the page, at most."""
ACK_TIMEOUT_S = 1.0
"""An unacknowledged frame older than this no longer holds the window (a lost ack does not stall)."""
MAX_MESSAGES_PER_S = 100.0
"""Sustained rate of page messages taken per websocket (bursts of twice that)."""
REJECT_REPLIES_PER_S = 5.0
"""``rejected`` replies sent per second at most (the log counts the rest)."""
OPEN_TIMEOUT_S = 60.0
CLOSE_FULL = 4429
CLOSE_FAILED = 4500


class _Bucket:
    """A token bucket: ``rate`` events per second, bursts of ``burst``."""

    def __init__(self, rate: float, burst: float) -> None:
        self.rate, self.burst, self.level, self.t = rate, burst, burst, time.monotonic()

    def take(self) -> bool:
        now = time.monotonic()
        self.level = min(self.burst, self.level + (now - self.t) * self.rate)
        self.t = now
        if self.level >= 1.0:
            self.level -= 1.0
            return True
        return False


class _Window:
    """Frames in flight to the page (sent, not yet acknowledged)."""

    def __init__(self, size: int = FRAME_WINDOW) -> None:
        self.size = size
        self.unacked: dict[int, float] = {}
        self._event = asyncio.Event()

    def sent(self, frame: int) -> None:
        self.unacked[frame] = time.monotonic()

    def acked(self, frame: int) -> None:
        for n in [n for n in self.unacked if n <= frame]:
            del self.unacked[n]
        self._event.set()

    async def room(self) -> None:
        while True:
            stale = time.monotonic() - ACK_TIMEOUT_S
            for n in [n for n, t in self.unacked.items() if t < stale]:
                del self.unacked[n]
            if len(self.unacked) < self.size:
                return
            self._event.clear()
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._event.wait(), ACK_TIMEOUT_S / 4)


def _call_soon(loop: asyncio.AbstractEventLoop, callback: Callable[[], object]) -> None:
    """Run ``callback`` in ``loop`` (from any thread; nothing if the loop is gone)."""
    with contextlib.suppress(RuntimeError):
        loop.call_soon_threadsafe(callback)


def _hello(station: Station, handle: SessionHandle, resumed: bool) -> Hello:
    s, c = handle.session, station.config
    return Hello(session=handle.id, resumed=resumed, tasks=list(TASKS), modes=list(MODES), task=s.task,
                 mode=s.mode, width=c.width, height=c.height, fps=c.fps, motion_frame=c.motion_frame,
                 model_version=station.serving.version,
                 swap_every=c.swap_every, alternatives=c.alternatives,
                 training=station.trainer is not None)  # fmt: skip


async def _session_socket(station: Station, ws: WebSocket) -> None:
    sid = ws.query_params.get("session")
    await ws.accept()
    try:
        handle, resumed = station.registry.open(sid if valid_session_id(sid) else None)
    except SessionLimitError as e:
        await ws.send_text(json.dumps(Error(message=str(e)).dump()))
        await ws.close(CLOSE_FULL)
        return
    await serve_session(station, ws, station.registry, handle, resumed)


async def serve_session(
    station: Station,
    ws: WebSocket,
    registry: SessionRegistry,
    handle: SessionHandle,
    resumed: bool,
    hello: dict[str, Any] | None = None,
) -> None:
    """Connect the accepted websocket ``ws`` to ``handle`` (a session of ``registry``) until either
    side ends; ``hello``: fields added to (or replacing those of) the ``hello`` message (what an
    extension's session adds)."""
    ready = await asyncio.to_thread(handle.runner.ready.wait, OPEN_TIMEOUT_S)
    if not ready or handle.runner.error is not None:
        reason = f"the session could not start: {handle.runner.error}"
        registry.discard(handle)
        await ws.send_text(json.dumps(Error(message=reason).dump()))
        await ws.close(CLOSE_FAILED)
        return
    loop = asyncio.get_running_loop()
    kicked = asyncio.Event()
    ending: list[tuple[int, str]] = []

    def kick(code: int, reason: str) -> None:  # from any thread
        ending.append((code, reason))
        _call_soon(loop, kicked.set)

    connection = object()
    handle.frames.bind(loop)
    handle.outbox.bind(loop)
    registry.attach(handle, connection, kick)
    await ws.send_text(json.dumps({**_hello(station, handle, resumed).dump(), **(hello or {})}))
    window = _Window()
    tasks = [
        asyncio.create_task(_receive(ws, handle, window)),
        asyncio.create_task(_send_frames(ws, station, handle, window)),
        asyncio.create_task(_send_messages(ws, handle)),
        asyncio.create_task(kicked.wait()),
    ]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for t in tasks:
            t.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        registry.detach(handle, connection)
    if ending:
        code, reason = ending[0]
        with contextlib.suppress(Exception):
            await ws.send_text(json.dumps(Error(message=reason).dump()))
            await ws.close(code)


async def _receive(ws: WebSocket, handle: SessionHandle, window: _Window) -> None:
    bucket = _Bucket(MAX_MESSAGES_PER_S, 2 * MAX_MESSAGES_PER_S)
    replies = _Bucket(REJECT_REPLIES_PER_S, REJECT_REPLIES_PER_S)
    session = handle.session
    while True:
        try:
            msg = await ws.receive()
        except (WebSocketDisconnect, RuntimeError):
            return
        if msg["type"] == "websocket.disconnect":
            return
        data = msg.get("text") if msg.get("text") is not None else msg.get("bytes")
        try:
            if not bucket.take():
                raise ProtocolError(f"more than {MAX_MESSAGES_PER_S:g} messages per second; dropped")
            message = parse_message(data if data is not None else "")
        except ProtocolError as e:
            session.rejected += 1
            log.info("session %s: dropped a message: %s", session.id[:8], e)
            if replies.take():
                await ws.send_text(json.dumps(Rejected(reason=str(e)).dump()))
            continue
        if isinstance(message, Ack):
            window.acked(message.frame)
            continue
        session.submit(message)
        handle.runner.wake()


async def _send_frames(ws: WebSocket, station: Station, handle: SessionHandle, window: _Window) -> None:
    last = 0
    while True:
        await window.room()
        last, data = await handle.frames.next(last)
        window.sent(last)
        await ws.send_bytes(data)
        station.frames_sent.tick()
        handle.sent.tick()


async def _send_messages(ws: WebSocket, handle: SessionHandle) -> None:
    while True:
        for message in await handle.outbox.get():
            await ws.send_text(json.dumps(message))


def create_app(station: Station, extensions: Sequence[Extension] = ()) -> FastAPI:
    """The ASGI app of ``station`` (started and stopped with the app's lifespan), with the routes
    of ``extensions`` (each joins the station: :meth:`Station.extend`)."""

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        station.start()
        try:
            yield
        finally:
            await asyncio.to_thread(station.stop)

    app = FastAPI(title="telecam station", lifespan=lifespan, docs_url=None, redoc_url=None, openapi_url=None)
    app.add_middleware(AccessMiddleware, policy=AccessPolicy(station.config.token))
    for part in extensions:
        station.extend(part)
        part.add_routes(app)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")

    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", headers={"cache-control": "no-store"})

    @app.get("/api/health")
    async def health() -> JSONResponse:
        body = {"status": "ok", "sessions": len(station.registry), "model_version": station.serving.version}
        return JSONResponse(body)

    @app.get("/api/stats")
    async def stats() -> JSONResponse:
        return JSONResponse(await asyncio.to_thread(station.stats))

    @app.websocket("/ws")
    async def session_socket(ws: WebSocket) -> None:
        await _session_socket(station, ws)

    return app
