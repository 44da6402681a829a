"""Access rules: token on every request once set, loopback hosts without one, websocket Origin."""

from __future__ import annotations

import asyncio

import pytest

from telecam.errors import ConfigError
from telecam.station.auth import COOKIE_NAME, AccessMiddleware, AccessPolicy
from telecam.station.config import StationConfig

TOKEN = "t0ken-for-the-tests-0123456789"


def scope(kind="http", host="127.0.0.1:8000", query=b"", **headers) -> dict:
    hs = [(b"host", host.encode())] + [(k.replace("_", "-").encode(), v.encode()) for k, v in headers.items()]
    return {"type": kind, "headers": hs, "query_string": query}


def test_without_a_token_only_loopback_hosts_are_served() -> None:
    p = AccessPolicy(None)
    for host in ("127.0.0.1:8000", "localhost:8000", "[::1]:8000", "127.0.0.1"):
        assert p.refusal(scope(host=host)) is None
    refused = p.refusal(scope(host="evil.example:8000"))  # DNS rebinding
    assert refused is not None and refused.status == 403


@pytest.mark.parametrize(
    ("query", "headers", "ok"),
    [
        (b"", {}, False),
        (b"token=wrong-token-000000000000", {}, False),
        (f"token={TOKEN}".encode(), {}, True),
        (b"", {"authorization": f"Bearer {TOKEN}"}, True),
        (b"", {"authorization": "Bearer nope"}, False),
        (b"", {"cookie": f"{COOKIE_NAME}={TOKEN}"}, True),
        (b"", {"cookie": f"other=1; {COOKIE_NAME}=bad"}, False),
    ],
)
def test_with_a_token_every_request_must_carry_it(query, headers, ok) -> None:
    refused = AccessPolicy(TOKEN).refusal(scope(host="10.1.2.3:8000", query=query, **headers))
    assert (refused is None) == ok
    if not ok:
        assert refused is not None and refused.status == 401


@pytest.mark.parametrize(
    ("origin", "ok"),
    [(None, False), ("http://127.0.0.1:8000", True), ("http://127.0.0.1:9999", False), ("https://evil.example", False),
     ("file://", False)],
)  # fmt: skip
def test_websockets_must_come_from_the_station_s_own_origin(origin, ok) -> None:
    headers = {"origin": origin} if origin else {}
    refused = AccessPolicy(None).refusal(scope("websocket", **headers))
    assert (refused is None) == ok


def test_binding_off_loopback_needs_a_strong_token() -> None:
    with pytest.raises(ConfigError, match="needs an access token"):
        StationConfig(host="0.0.0.0")
    with pytest.raises(ConfigError, match="at least 16 characters"):
        StationConfig(host="0.0.0.0", token="short")
    with pytest.raises(ConfigError, match="at least 16 characters"):
        StationConfig(token="has spaces in it, 1234567")
    assert StationConfig(host="0.0.0.0", token=TOKEN).token == TOKEN


async def _inner(scope, receive, send) -> None:
    """A stand-in app: 200 "hi" over HTTP; a websocket is accepted."""
    if scope["type"] == "http":
        await send({"type": "http.response.start", "status": 200, "headers": [(b"content-type", b"text/plain")]})
        await send({"type": "http.response.body", "body": b"hi"})
    else:
        await send({"type": "websocket.accept"})


def call(policy: AccessPolicy, s: dict) -> list[dict]:
    """What the middleware sends for one request ``s``."""
    sent: list[dict] = []

    async def receive() -> dict:
        return {"type": "http.request", "body": b""} if s["type"] == "http" else {"type": "websocket.connect"}

    async def send(message: dict) -> None:
        sent.append(message)

    asyncio.run(AccessMiddleware(_inner, policy)(s, receive, send))
    return sent


def test_middleware_refuses_http_and_websockets_without_the_token_and_sets_a_cookie() -> None:
    policy = AccessPolicy(TOKEN)
    refused = call(policy, scope())
    assert refused[0]["status"] == 401 and b"token" in refused[1]["body"]
    assert (b"www-authenticate", b'Bearer realm="telecam"') in refused[0]["headers"]
    ok = call(policy, scope(query=f"token={TOKEN}".encode()))
    assert ok[0]["status"] == 200 and ok[1]["body"] == b"hi"
    cookie = dict(ok[0]["headers"])[b"set-cookie"].decode()
    assert cookie.startswith(f"{COOKIE_NAME}={TOKEN};") and "HttpOnly" in cookie and "SameSite=Strict" in cookie
    assert call(policy, scope(cookie=f"{COOKIE_NAME}={TOKEN}"))[0]["status"] == 200
    origin = {"origin": "http://127.0.0.1:8000"}
    assert call(policy, scope("websocket", **origin))[0]["type"] == "websocket.close"
    assert call(policy, scope("websocket", query=f"token={TOKEN}".encode(), **origin))[0]["type"] == "websocket.accept"
    evil = call(policy, scope("websocket", query=f"token={TOKEN}".encode(), origin="http://evil.example"))
    assert evil[0]["type"] == "websocket.close" and evil[0]["code"] == 1008
