"""The telemanipulation station in the browser (``telecam serve``): teleoperate, correct the
camera, collect demonstrations. The model it serves and learns online: :mod:`telecam.lifecycle`.
See ``docs/station.md``.

The names below are imported on first use (the server stack, MuJoCo and torch are heavy), so
``telecam --help`` and ``telecam.station.config`` stay quick to import.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from telecam._lazy import lazy_exports

if TYPE_CHECKING:
    from telecam.station.app import create_app
    from telecam.station.auth import AccessMiddleware, AccessPolicy
    from telecam.station.config import StationConfig, is_loopback
    from telecam.station.extensions import Extension
    from telecam.station.protocol import FrameHeader, ProtocolError, pack_frame, parse_message, unpack_frame
    from telecam.station.rules import FreePlay, TrialRules
    from telecam.station.server import ThreadedServer, serve, station_url
    from telecam.station.service import Station
    from telecam.station.session import Session

_WHERE = {
    "create_app": "app",
    "AccessMiddleware": "auth",
    "AccessPolicy": "auth",
    "StationConfig": "config",
    "is_loopback": "config",
    "Extension": "extensions",
    "FreePlay": "rules",
    "TrialRules": "rules",
    "FrameHeader": "protocol",
    "ProtocolError": "protocol",
    "pack_frame": "protocol",
    "parse_message": "protocol",
    "unpack_frame": "protocol",
    "ThreadedServer": "server",
    "serve": "server",
    "station_url": "server",
    "Station": "service",
    "Session": "session",
}

__all__ = [
    "AccessMiddleware",
    "AccessPolicy",
    "Extension",
    "FrameHeader",
    "FreePlay",
    "ProtocolError",
    "Session",
    "Station",
    "StationConfig",
    "ThreadedServer",
    "TrialRules",
    "create_app",
    "is_loopback",
    "pack_frame",
    "parse_message",
    "serve",
    "station_url",
    "unpack_frame",
]


__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
