"""Who may drive the station: the access token, the Host check and the websocket Origin check.

Rules (checked by :class:`AccessMiddleware` on every HTTP request and websocket handshake,
before any route runs):

- With a token set, every request must carry it: the ``token`` query parameter (the link
  ``telecam serve`` prints), an ``Authorization: Bearer`` header, or the ``telecam_token``
  cookie the station sets when a page was opened with the query parameter. Missing or wrong:
  HTTP 401 (a websocket handshake is refused). Tokens are compared in constant time.
- Without a token (loopback only, see :class:`~telecam.station.config.StationConfig`), the
  ``Host`` header must name a loopback host, so a web page on another site cannot reach the
  station through DNS rebinding.
- A websocket's ``Origin`` must be present and be this station's own origin (its host and
  port equal the ``Host`` header): pages of other sites cannot open the control channel.
"""

from __future__ import annotations

import hmac
import json
import logging
from collections.abc import Awaitable, Callable, MutableMapping
from dataclasses import dataclass
from http.cookies import CookieError, SimpleCookie
from typing import Any
from urllib.parse import parse_qs, urlsplit

from telecam.station.config import is_loopback

__all__ = ["COOKIE_NAME", "AccessMiddleware", "AccessPolicy", "Refusal"]

COOKIE_NAME = "telecam_token"
log = logging.getLogger("telecam.station.auth")

Scope = MutableMapping[str, Any]
ASGIMessage = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[ASGIMessage]]
Send = Callable[[ASGIMessage], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]


@dataclass(frozen=True)
class Refusal:
    """Why a request is refused: the HTTP ``status`` (401 or 403) and a one-line ``reason``."""

    status: int
    reason: str


def _headers(scope: Scope) -> dict[str, str]:
    return {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}


def _host_name(host: str) -> str:
    """The name part of a ``Host`` header (``[::1]:8000`` -> ``::1``)."""
    host = host.strip()
    if host.startswith("["):
        return host[1 : host.find("]")] if "]" in host else host
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


@dataclass(frozen=True)
class AccessPolicy:
    """The station's access rules: ``token`` (``None``: no token, loopback hosts only)."""

    token: str | None = None

    def presented(self, scope: Scope) -> tuple[str | None, str]:
        """The token a request carries and where (``"query"``, ``"header"``, ``"cookie"`` or ``""``)."""
        values = parse_qs(scope.get("query_string", b"").decode("latin-1")).get("token")
        if values:
            return values[-1], "query"
        headers = _headers(scope)
        auth = headers.get("authorization", "")
        if auth[:7].lower() == "bearer ":
            return auth[7:].strip(), "header"
        if "cookie" in headers:
            try:
                jar = SimpleCookie(headers["cookie"])
            except CookieError:
                return None, ""
            if COOKIE_NAME in jar:
                return jar[COOKIE_NAME].value, "cookie"
        return None, ""

    def refusal(self, scope: Scope) -> Refusal | None:
        """``None`` when the request may go on, else why not.

        >>> p = AccessPolicy("s3cret-token-0123456789")
        >>> scope = {"type": "http", "headers": [(b"host", b"127.0.0.1:8000")], "query_string": b""}
        >>> p.refusal(scope).status
        401
        >>> p.refusal({**scope, "query_string": b"token=s3cret-token-0123456789"}) is None
        True
        """
        headers = _headers(scope)
        host = headers.get("host", "")
        if self.token is None:
            if not is_loopback(_host_name(host)):
                return Refusal(403, f"host {host!r} is not loopback; without a token only loopback hosts are served")
        else:
            token, _ = self.presented(scope)
            if token is None:
                return Refusal(401, "access token required (token query parameter, Bearer header or cookie)")
            if not hmac.compare_digest(token.encode("utf-8", "replace"), self.token.encode("utf-8")):
                return Refusal(401, "wrong access token")
        if scope.get("type") == "websocket":
            origin = headers.get("origin")
            if not origin:
                return Refusal(403, "websocket without an Origin header")
            parts = urlsplit(origin)
            if parts.scheme not in ("http", "https") or parts.netloc.lower() != host.lower():
                return Refusal(403, f"websocket from origin {origin!r}, not this station's ({host!r})")
        return None


class AccessMiddleware:
    """ASGI middleware enforcing an :class:`AccessPolicy` on HTTP and websocket requests.

    A page opened with a valid ``?token=`` gets it back as an ``HttpOnly``, ``SameSite=Strict``
    cookie, so its scripts, API calls and websocket carry it without putting it in more URLs.
    """

    def __init__(self, app: ASGIApp, policy: AccessPolicy) -> None:
        self.app = app
        self.policy = policy

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        kind = scope.get("type")
        if kind not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        refusal = self.policy.refusal(scope)
        if refusal is not None:
            client = scope.get("client") or ("?", 0)
            log.warning("refused %s %s from %s: %s", kind, scope.get("path", ""), client[0], refusal.reason)
            if kind == "websocket":
                await send({"type": "websocket.close", "code": 1008, "reason": refusal.reason[:120]})
            else:
                await _plain(send, refusal)
            return
        if kind == "http" and self.policy.token is not None and self.policy.presented(scope)[1] == "query":
            await self.app(scope, receive, _with_cookie(send, self.policy.token))
            return
        await self.app(scope, receive, send)


async def _plain(send: Send, refusal: Refusal) -> None:
    body = json.dumps({"error": refusal.reason}).encode("utf-8")
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    if refusal.status == 401:
        headers.append((b"www-authenticate", b'Bearer realm="telecam"'))
    await send({"type": "http.response.start", "status": refusal.status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


def _with_cookie(send: Send, token: str) -> Send:
    cookie = f"{COOKIE_NAME}={token}; Path=/; HttpOnly; SameSite=Strict".encode("latin-1")

    async def wrapped(message: ASGIMessage) -> None:
        if message["type"] == "http.response.start":
            message = dict(message)
            message["headers"] = [*message.get("headers", []), (b"set-cookie", cookie)]
        await send(message)

    return wrapped
