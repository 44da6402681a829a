"""The telemanipulation station in the browser (``telecam serve``): teleoperate, correct the
camera, collect demonstrations, learn online. See ``docs/station.md``.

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
    from telecam.station.default_model import default_model_dir, ensure_default_model, reproduce_command
    from telecam.station.protocol import FrameHeader, ProtocolError, pack_frame, parse_message, unpack_frame
    from telecam.station.server import ThreadedServer, serve, station_url
    from telecam.station.service import Station
    from telecam.station.serving import ServingModel, VersionedPredictor
    from telecam.station.session import Session
    from telecam.station.supervisor import OnlineTrainer
    from telecam.station.trainer import TrainerSettings, latest_checkpoint

_WHERE = {
    "create_app": "app",
    "AccessMiddleware": "auth",
    "AccessPolicy": "auth",
    "StationConfig": "config",
    "is_loopback": "config",
    "default_model_dir": "default_model",
    "ensure_default_model": "default_model",
    "reproduce_command": "default_model",
    "FrameHeader": "protocol",
    "ProtocolError": "protocol",
    "pack_frame": "protocol",
    "parse_message": "protocol",
    "unpack_frame": "protocol",
    "ThreadedServer": "server",
    "serve": "server",
    "station_url": "server",
    "Station": "service",
    "ServingModel": "serving",
    "VersionedPredictor": "serving",
    "Session": "session",
    "OnlineTrainer": "supervisor",
    "TrainerSettings": "trainer",
    "latest_checkpoint": "trainer",
}

__all__ = [
    "AccessMiddleware",
    "AccessPolicy",
    "FrameHeader",
    "OnlineTrainer",
    "ProtocolError",
    "ServingModel",
    "Session",
    "Station",
    "StationConfig",
    "ThreadedServer",
    "TrainerSettings",
    "VersionedPredictor",
    "create_app",
    "default_model_dir",
    "ensure_default_model",
    "is_loopback",
    "latest_checkpoint",
    "pack_frame",
    "parse_message",
    "reproduce_command",
    "serve",
    "station_url",
    "unpack_frame",
]


__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
