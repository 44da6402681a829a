"""The session registry: resume by id, a limit, takeover by a newer connection, expiry."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

from telecam.station.sessions import SessionHandle, SessionLimitError, SessionRegistry, valid_session_id
from tests.station.station_helpers import FakeClock


class FakeRunner:
    def __init__(self) -> None:
        self.events: list[str] = []

    def start(self) -> None:
        self.events.append("start")

    def stop(self, timeout: float = 5.0) -> None:
        self.events.append("stop")

    def attach(self) -> None:
        self.events.append("attach")

    def detach(self) -> None:
        self.events.append("detach")


def make(sid: str) -> SessionHandle:
    return SessionHandle(SimpleNamespace(id=sid), FakeRunner(), None, None)  # type: ignore[arg-type]


def test_a_known_id_resumes_and_the_limit_holds() -> None:
    reg = SessionRegistry(make, max_sessions=2, ttl_s=10.0)
    a, resumed = reg.open(None)
    assert not resumed and valid_session_id(a.id) and a.runner.events == ["start"]
    again, resumed = reg.open(a.id)
    assert again is a and resumed
    b, _ = reg.open("unknown-id-of-22-chars")
    assert b is not a
    with pytest.raises(SessionLimitError, match="2 session"):
        reg.open(None)


def test_a_newer_connection_takes_over_and_the_older_is_told() -> None:
    reg = SessionRegistry(make, max_sessions=2, ttl_s=10.0)
    h, _ = reg.open(None)
    told: list[Any] = []
    first, second = object(), object()
    reg.attach(h, first, lambda code, reason: told.append(("first", code, reason)))
    reg.attach(h, second, lambda code, reason: told.append(("second", code, reason)))
    assert told == [("first", 4409, "this session was taken over by another tab")]
    reg.detach(h, first)  # the older connection leaving does not pause the session
    assert h.connection is second and h.runner.events.count("detach") == 0
    reg.detach(h, second)
    assert h.connection is None and h.runner.events[-1] == "detach"


def test_sessions_left_alone_expire_attached_ones_do_not() -> None:
    clock = FakeClock()
    reg = SessionRegistry(make, max_sessions=3, ttl_s=10.0, clock=clock)
    kept, _ = reg.open(None)
    gone, _ = reg.open(None)
    never, _ = reg.open(None)  # opened, never attached
    reg.attach(kept, object(), lambda code, reason: None)
    conn = object()
    reg.attach(gone, conn, lambda code, reason: None)
    reg.detach(gone, conn)
    clock.now += 5.0
    assert reg.reap() == 0
    clock.now += 6.0
    assert reg.reap() == 2 and len(reg) == 1 and reg.handles() == [kept]
    assert gone.runner.events[-1] == "stop" and never.runner.events[-1] == "stop"
    reg.close_all()
    assert len(reg) == 0 and kept.runner.events[-1] == "stop"
