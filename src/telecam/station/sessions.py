"""The station's sessions by id: one per browser tab, kept for a while after the tab leaves.

A tab keeps the id it was given (in its ``sessionStorage``), so reloading it or reconnecting
after a network hiccup finds its session again, with the trial where it was. A session left
alone for longer than the time to live is closed. When a second connection claims a session
that is still attached, the newer one takes it over and the older one is told so.
"""

from __future__ import annotations

import logging
import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from telecam.errors import TelecamError
from telecam.station.config import StationConfig
from telecam.station.runner import SessionRunner
from telecam.station.session import Session
from telecam.station.streaming import LatestFrame, Outbox, RateMeter

__all__ = ["SessionHandle", "SessionLimitError", "SessionRegistry", "new_handle", "valid_session_id"]

log = logging.getLogger("telecam.station.sessions")

ID_BYTES = 16
"""Random bytes in a session id (base64url: 22 characters)."""
TAKEN_OVER = (4409, "this session was taken over by another tab")
SHUTTING_DOWN = (1001, "the station is shutting down")

Kick = Callable[[int, str], None]
"""Ends a connection: called with a websocket close code and a reason for the page."""


class SessionLimitError(TelecamError):
    """No more sessions may be opened now."""


def valid_session_id(value: str | None) -> bool:
    """Whether ``value`` looks like an id this station hands out (22 base64url characters).

    >>> valid_session_id("A" * 22), valid_session_id("../x"), valid_session_id(None)
    (True, False, False)
    """
    if value is None or len(value) != 22:
        return False
    return all(c.isascii() and (c.isalnum() or c in "-_") for c in value)


@dataclass(eq=False)
class SessionHandle:
    """A session and what connects it to pages: its runner, frame slot, outbox, frame meter."""

    session: Session
    runner: SessionRunner
    frames: LatestFrame
    outbox: Outbox
    sent: RateMeter = field(default_factory=RateMeter)
    connection: object | None = None
    kick: Kick | None = None
    detached_at: float | None = None

    @property
    def id(self) -> str:
        return self.session.id


Factory = Callable[[str], SessionHandle]
"""Makes the handle of a new session, given its id."""
Build = Callable[[Outbox, int], Session]
"""Makes a session, given its outbox (its messages to the page) and its random seed."""


def new_handle(config: StationConfig, build: Build, *keys: int) -> SessionHandle:
    """The session of ``build(outbox, seed)`` with its runner (at ``config``'s frame rate and JPEG
    quality), frame slot and outbox; ``seed`` is drawn from ``config.seed`` and ``keys`` (e.g. how
    many sessions were made before it)."""
    seed = int(np.random.SeedSequence([config.seed, *keys]).generate_state(1)[0])
    frames, outbox = LatestFrame(), Outbox()
    session = build(outbox, seed)
    runner = SessionRunner(session, fps=config.fps, quality=config.quality, frames=frames, outbox=outbox)
    return SessionHandle(session, runner, frames, outbox)


class SessionRegistry:
    """Open, find, attach, detach and expire sessions (thread-safe). ``factory`` makes the new
    sessions (``None``: each :meth:`open` names its own)."""

    def __init__(
        self,
        factory: Factory | None = None,
        *,
        max_sessions: int,
        ttl_s: float,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._factory = factory
        self.max_sessions = max_sessions
        self.ttl_s = ttl_s
        self._clock = clock
        self._lock = threading.Lock()
        self._handles: dict[str, SessionHandle] = {}

    def __len__(self) -> int:
        with self._lock:
            return len(self._handles)

    def handles(self) -> list[SessionHandle]:
        with self._lock:
            return list(self._handles.values())

    def open(self, sid: str | None, factory: Factory | None = None) -> tuple[SessionHandle, bool]:
        """The session ``sid`` if it is known (``resumed`` True), else a new one made by ``factory``
        (``None``: the registry's); raises :class:`SessionLimitError` when ``max_sessions`` are open."""
        self.reap()
        with self._lock:
            if sid is not None and sid in self._handles:
                return self._handles[sid], True
            if len(self._handles) >= self.max_sessions:
                raise SessionLimitError(
                    f"the station is full: {self.max_sessions} session(s) are open; close a tab or wait"
                )
            make = factory if factory is not None else self._factory
            if make is None:
                raise TelecamError("session registry: no factory to make a new session with")
            new = secrets.token_urlsafe(ID_BYTES)
            handle = make(new)
            handle.detached_at = self._clock()  # until a page attaches
            self._handles[new] = handle
        handle.runner.start()
        log.info("session %s opened (%d open)", new[:8], len(self))
        return handle, False

    def attach(self, handle: SessionHandle, connection: object, kick: Kick) -> None:
        """``connection`` takes ``handle`` (any older connection is kicked off)."""
        with self._lock:
            old = handle.kick if handle.connection is not None and handle.connection is not connection else None
            handle.connection, handle.kick, handle.detached_at = connection, kick, None
        if old is not None:
            log.info("session %s taken over by a newer connection", handle.id[:8])
            old(*TAKEN_OVER)
        handle.runner.attach()

    def detach(self, handle: SessionHandle, connection: object) -> None:
        """``connection`` left; the session pauses unless a newer connection holds it."""
        with self._lock:
            if handle.connection is not connection:
                return
            handle.connection, handle.kick, handle.detached_at = None, None, self._clock()
        handle.runner.detach()

    def discard(self, handle: SessionHandle) -> None:
        """Forget a session that could not start (its thread has ended)."""
        with self._lock:
            self._handles.pop(handle.id, None)
        handle.runner.stop(timeout=0)

    def reap(self) -> int:
        """Close the sessions detached for longer than the time to live; returns how many."""
        now = self._clock()
        with self._lock:
            old = [h for h in self._handles.values() if h.detached_at is not None and now - h.detached_at > self.ttl_s]
            for h in old:
                del self._handles[h.id]
        for h in old:
            h.runner.stop(timeout=0)  # the thread closes the session itself; callers may be the event loop
            log.info("session %s expired", h.id[:8])
        return len(old)

    def close_all(self) -> None:
        with self._lock:
            handles, self._handles = list(self._handles.values()), {}
        for h in handles:
            if h.kick is not None:
                h.kick(*SHUTTING_DOWN)
            h.runner.stop()
