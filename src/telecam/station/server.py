"""Running the station: ``telecam serve`` in the foreground, or a server in a thread (tests, tools)."""

from __future__ import annotations

import logging
import socket
import threading
import time
from collections.abc import Callable, Sequence
from types import TracebackType

import uvicorn

from telecam.errors import ConfigError
from telecam.lifecycle.default_model import reproduce_command
from telecam.robots.bridge import RobotBridge
from telecam.station.app import create_app
from telecam.station.config import StationConfig
from telecam.station.extensions import Extension
from telecam.station.service import Station

__all__ = ["MAX_WS_MESSAGE_BYTES", "Parts", "ThreadedServer", "check_port", "free_port", "serve", "station_url"]

MAX_WS_MESSAGE_BYTES = 64 * 1024
"""Largest websocket message uvicorn accepts at all (the protocol refuses far smaller ones)."""


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port that is free on ``host`` now."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        s.bind((host.strip("[]"), 0))
        return int(s.getsockname()[1])


def station_url(config: StationConfig, port: int | None = None) -> str:
    """The page's address (with the token when one is set: the link to open).

    >>> station_url(StationConfig(port=8000))
    'http://127.0.0.1:8000/'
    """
    url = f"http://{config.url_host}:{config.port if port is None else port}/"
    return f"{url}?token={config.token}" if config.token else url


Parts = Callable[[Station], Sequence[Extension]]
"""Makes the parts served beside the station (:mod:`telecam.station.extensions`), given the station."""


def _uvicorn_config(station: Station, port: int, extensions: Sequence[Extension] = ()) -> uvicorn.Config:
    return uvicorn.Config(
        create_app(station, extensions), host=station.config.host.strip("[]"), port=port, log_level="warning",
        ws_max_size=MAX_WS_MESSAGE_BYTES, ws_ping_interval=20.0, ws_ping_timeout=20.0, lifespan="on",
    )  # fmt: skip


def check_port(host: str, port: int) -> None:
    """Raise :class:`ConfigError` unless ``port`` can be listened on at ``host`` now."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host.strip("[]"), port))
        except OSError as e:
            raise ConfigError(f"station: cannot listen on {host}:{port} ({e.strerror})") from None


def _say(message: str) -> None:
    print(message, flush=True)  # at once, also into a log file: the first start's progress is read live


def serve(
    config: StationConfig,
    *,
    say: Callable[[str], None] = _say,
    parts: Parts | None = None,
    fixed_model: bool = False,
    robot: RobotBridge | None = None,
) -> int:
    """Run the station until interrupted (the ``telecam serve`` command); returns an exit code.
    ``parts``: the extensions to serve beside it; ``fixed_model``: its model never swaps;
    ``robot``: the hardware bridge (``None``: the simulation), closed when the station stops."""
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    port = config.port or free_port(config.host)
    check_port(config.host, port)  # before the model is loaded (or made: minutes)
    station = Station.from_config(config, say=say, fixed_model=fixed_model, robot=robot)
    extensions = parts(station) if parts is not None else ()
    training = f"on (swap every {config.swap_every} records)" if station.trainer is not None else "off"
    say(f"telecam station: {station_url(config, port)}")
    say(f"  database {config.db} ({station.store.count()} records), model v{station.serving.version} "
        f"from {station.model_dir}, online training {training}")  # fmt: skip
    workplace = "the two UR arms (--rig floating: the ideal gripper and camera)" if config.rig == "ur" else (
        "the floating gripper and ideal camera (--rig ur: the two arms)")  # fmt: skip
    say(f"  workplace: {workplace}, {config.width}x{config.height} at {config.fps:g} frames/s")
    if config.model is None and station.model_dir is not None:
        say(f"  the default model is reproduced by: {reproduce_command(station.model_dir)}")
    server = uvicorn.Server(_uvicorn_config(station, port, extensions))
    server.run()
    return 0


class ThreadedServer:
    """A station served by uvicorn in a background thread (a context manager); :attr:`url` is
    its page (with the token), :attr:`base` the address without it; ``extensions`` are served
    beside the station (:func:`telecam.station.app.create_app`)."""

    def __init__(
        self,
        station: Station,
        *,
        port: int | None = None,
        extensions: Sequence[Extension] = (),
        startup_timeout: float = 60.0,
    ) -> None:
        self.station = station
        self.port = port or free_port(station.config.host)
        self.base = f"http://{station.config.url_host}:{self.port}"
        self.url = station_url(station.config, self.port)
        self._server = uvicorn.Server(_uvicorn_config(station, self.port, extensions))
        self._thread = threading.Thread(target=self._server.run, name="telecam-uvicorn", daemon=True)
        self._timeout = startup_timeout

    def __enter__(self) -> ThreadedServer:
        self._thread.start()
        deadline = time.monotonic() + self._timeout
        while not self._server.started:
            if not self._thread.is_alive() or time.monotonic() > deadline:
                raise ConfigError(f"station: the server on port {self.port} did not start")
            time.sleep(0.02)
        return self

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, traceback: TracebackType | None
    ) -> None:
        self._server.should_exit = True
        self._thread.join(30.0)
