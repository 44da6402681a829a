"""A real ``telecam serve`` subprocess on a free port of 127.0.0.1, for the station's benchmarks.

:func:`launch` starts it with a random token and a database (a throw-away one unless given),
waits until ``/api/health`` answers and yields a :class:`ServedStation`: its address, token,
process, database and log file (the server's stdout and stderr go to a file, never to a pipe
that nobody reads: a long run would fill the pipe and stall the server). Leaving the context
ends the server (SIGTERM, then SIGKILL after :data:`STOP_TIMEOUT_S`).
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import secrets
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from telecam.errors import ConfigError

__all__ = ["STARTUP_TIMEOUT_S", "STOP_TIMEOUT_S", "ServedStation", "cpu_name", "get_json", "launch", "seed_database"]

STARTUP_TIMEOUT_S = 120.0
STOP_TIMEOUT_S = 20.0
"""Seconds a served station gets to end after SIGTERM before it is killed."""


def get_json(url: str, token: str, timeout: float) -> Any:
    """``GET url`` with the token (as a Bearer header); the decoded JSON body."""
    request = urllib.request.Request(url, headers={"Authorization": f"Bearer {token}"})
    with urllib.request.urlopen(request, timeout=timeout) as response:
        return json.loads(response.read())


@dataclass(frozen=True)
class ServedStation:
    """A running ``telecam serve``: ``base`` URL, ``token``, ``process``, ``db`` file and ``log`` file."""

    base: str
    token: str
    process: subprocess.Popen[bytes]
    db: Path
    log: Path

    def get(self, route: str, timeout: float = 5.0) -> Any:
        """``GET route`` (``/api/stats``) with the token; the decoded JSON body."""
        return get_json(f"{self.base}{route}", self.token, timeout)

    def output(self) -> str:
        """What the server printed and logged so far."""
        return self.log.read_text(errors="replace") if self.log.exists() else ""

    def rss_mib(self) -> float | None:
        """The server process's resident set size (``/proc/PID/status``, MiB), or ``None`` when it is gone."""
        try:
            for line in Path(f"/proc/{self.process.pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    return round(int(line.split()[1]) / 1024, 1)
        except OSError:
            return None
        return None

    def stop(self, timeout_s: float = STOP_TIMEOUT_S) -> float:
        """SIGTERM, and SIGKILL if it has not ended within ``timeout_s``; the seconds it took to end
        (``process.returncode`` then says how: 0, or -9 when it had to be killed)."""
        start = time.monotonic()
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(5)
        return time.monotonic() - start


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), or what :mod:`platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _wait_healthy(station: ServedStation) -> None:
    deadline = time.monotonic() + STARTUP_TIMEOUT_S
    while time.monotonic() < deadline:
        if station.process.poll() is not None:
            out = station.output()
            raise ConfigError(f"telecam serve exited with code {station.process.returncode}: {out[-400:]}")
        with contextlib.suppress(OSError, ValueError):
            if station.get("/api/health", 1.0).get("status") == "ok":
                return
        time.sleep(0.2)
    raise ConfigError(f"telecam serve did not answer within {STARTUP_TIMEOUT_S:g} s")


def seed_database(db: Path, n: int = 50) -> None:
    """Store ``n`` simulated records in ``db`` (the online trainer then has a round to train at once)."""
    from telecam.data.sqlite import SequenceStore
    from telecam.operators import generate

    with SequenceStore(db) as store:
        for seq in generate(n, seed=1):
            store.add(seq)


@contextlib.contextmanager
def launch(args: Sequence[str], *, model: str | None, trainer: bool, db: Path | None = None,
           seed_records: int = 0) -> Iterator[ServedStation]:  # fmt: skip
    """``telecam serve ARGS`` on a free port with ``model`` (``None``: the default model, made if
    needed) and a random token; the database ``db`` (default: a throw-away one), seeded with
    ``seed_records`` simulated records; online training only with ``trainer`` (with the default
    model, its 400 demonstrations are the base data). Yields the :class:`ServedStation`; ends it."""
    from telecam.lifecycle.default_model import DEMONSTRATIONS_FILE, ensure_default_model
    from telecam.station.server import free_port

    folder = model or str(ensure_default_model(say=lambda m: print(m, file=sys.stderr)))
    token = secrets.token_urlsafe(24)
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="telecam-bench-") as tmp:
        db = Path(tmp) / "bench.db" if db is None else Path(db)
        if seed_records:
            seed_database(db, seed_records)
        cmd = [sys.executable, "-m", "telecam", "serve", "--port", str(port), "--db", str(db), "--model", folder,
               f"--token={token}", *args]  # fmt: skip
        if trainer and model is None:
            cmd += ["--train-data", str(Path(folder) / DEMONSTRATIONS_FILE)]
        elif not trainer:
            cmd.append("--no-train")
        env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
        log = Path(tmp) / "serve.log"
        with log.open("wb") as sink:
            proc = subprocess.Popen(cmd, stdout=sink, stderr=subprocess.STDOUT, env=env)
        station = ServedStation(f"http://127.0.0.1:{port}", token, proc, db, log)
        try:
            _wait_healthy(station)
            yield station
        finally:
            station.stop()
